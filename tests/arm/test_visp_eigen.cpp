// ViSP <-> Eigen conversions: round trips, zero-copy views, loop-safe copies, and the pose /
// twist helpers against ViSP's own classes (vpVelocityTwistMatrix, vpRxyzVector,
// vpRotationMatrix, vpThetaUVector) and ViSP's vpEigenConversion.h.

#include "skinaid/arm/visp_eigen.hpp"

#include <gtest/gtest.h>

#include <visp3/core/vpEigenConversion.h>
#include <visp3/core/vpRotationMatrix.h>
#include <visp3/core/vpRxyzVector.h>
#include <visp3/core/vpThetaUVector.h>
#include <visp3/core/vpTranslationVector.h>

#include <cmath>
#include <cstring>
#include <random>

using namespace skinaid;
using namespace skinaid::arm;

namespace {

Eigen::MatrixXd random_matrix(std::mt19937& rng, Eigen::Index rows, Eigen::Index cols) {
  std::uniform_real_distribution<double> u(-10.0, 10.0);
  Eigen::MatrixXd m(rows, cols);
  for (Eigen::Index r = 0; r < rows; ++r) {
    for (Eigen::Index c = 0; c < cols; ++c) m(r, c) = u(rng);
  }
  return m;
}

vpHomogeneousMatrix random_pose(std::mt19937& rng) {
  std::uniform_real_distribution<double> t(-1.0, 1.0), a(-3.0, 3.0);
  return vpHomogeneousMatrix(vpTranslationVector(t(rng), t(rng), t(rng)),
                             vpThetaUVector(a(rng) / 1.8, a(rng) / 1.8, a(rng) / 1.8));
}

bool same_bits(const double* a, const double* b, std::size_t n) {
  // memcmp's pointers must not be null even for n = 0 (an empty vector's data() may be).
  return n == 0 || std::memcmp(a, b, n * sizeof(double)) == 0;
}

}  // namespace

TEST(VispEigen, ColVectorRoundTripIsBitIdenticalAndMatchesViSP) {
  std::mt19937 rng(11);
  for (int n : {0, 1, 5, 6, 17}) {
    const Eigen::VectorXd e = random_matrix(rng, n, 1);
    const vpColVector v = to_visp_vector(e);
    ASSERT_EQ(v.getRows(), static_cast<unsigned>(n));
    for (int i = 0; i < n; ++i) EXPECT_EQ(v[static_cast<unsigned>(i)], e[i]);
    const Eigen::VectorXd back = to_eigen(v);
    ASSERT_EQ(back.size(), n);
    EXPECT_TRUE(same_bits(back.data(), e.data(), static_cast<std::size_t>(n)));
    // ViSP's own conversion agrees.
    vpColVector oracle;
    vp::eigen2visp(e, oracle);
    ASSERT_EQ(oracle.getRows(), v.getRows());
    if (n > 0) {
      EXPECT_TRUE(same_bits(oracle.data, v.data, static_cast<std::size_t>(n)));
    }
  }
}

TEST(VispEigen, MatrixRoundTripKeepsRowsAndColumns) {
  std::mt19937 rng(12);
  const Eigen::MatrixXd e = random_matrix(rng, 4, 7);  // not square: catches a transpose
  const vpMatrix m = to_visp_matrix(e);
  ASSERT_EQ(m.getRows(), 4u);
  ASSERT_EQ(m.getCols(), 7u);
  for (unsigned r = 0; r < 4; ++r) {
    for (unsigned c = 0; c < 7; ++c) EXPECT_EQ(m[r][c], e(r, c)) << r << "," << c;
  }
  EXPECT_EQ(to_eigen(m), e);
  Eigen::MatrixXd oracle;
  vp::visp2eigen(m, oracle);
  EXPECT_EQ(oracle, e);
}

TEST(VispEigen, ViewsShareStorage) {
  vpColVector v(3);
  view(v) << 1.0, 2.0, 3.0;
  EXPECT_EQ(v[0], 1.0);
  EXPECT_EQ(v[2], 3.0);
  vpMatrix m(2, 3);
  view(m)(1, 2) = 5.0;  // row 1, column 2
  EXPECT_EQ(m[1][2], 5.0);
  const vpMatrix& cm = m;
  EXPECT_EQ(view(cm).data(), m.data);
}

TEST(VispEigen, LoopSafeCopiesCheckSizesAndLeaveOutputsAlone) {
  std::mt19937 rng(13);
  const Eigen::VectorXd e = random_matrix(rng, 6, 1);
  vpColVector v(6);
  ASSERT_EQ(copy(e, v), Status::kOk);
  EXPECT_TRUE(same_bits(v.data, e.data(), 6));
  Eigen::VectorXd back(6);
  ASSERT_EQ(copy(v, back), Status::kOk);
  EXPECT_EQ(back, e);

  vpColVector small(5);
  small = 7.0;
  EXPECT_EQ(copy(e, small), Status::kSizeMismatch);
  EXPECT_EQ(small.getRows(), 5u);
  EXPECT_EQ(small[4], 7.0);
  Eigen::VectorXd wrong = Eigen::VectorXd::Constant(4, 7.0);
  EXPECT_EQ(copy(v, wrong), Status::kSizeMismatch);
  EXPECT_EQ(wrong, Eigen::VectorXd::Constant(4, 7.0));

  const Eigen::MatrixXd me = random_matrix(rng, 3, 5);
  vpMatrix mv(3, 5);
  ASSERT_EQ(copy(me, mv), Status::kOk);
  Eigen::MatrixXd mback(3, 5);
  ASSERT_EQ(copy(mv, mback), Status::kOk);
  EXPECT_EQ(mback, me);
  vpMatrix mt(5, 3);  // transposed shape
  EXPECT_EQ(copy(me, mt), Status::kSizeMismatch);
  Eigen::MatrixXd mtb(5, 3);
  EXPECT_EQ(copy(mv, mtb), Status::kSizeMismatch);
}

TEST(VispEigen, HomogeneousMatrixRoundTrip) {
  std::mt19937 rng(14);
  for (int s = 0; s < 100; ++s) {
    const vpHomogeneousMatrix M = random_pose(rng);
    const Eigen::Isometry3d T = to_eigen(M);
    Eigen::Matrix4d oracle;
    vp::visp2eigen(M, oracle);
    EXPECT_EQ(T.matrix(), oracle);
    const vpHomogeneousMatrix back = to_visp_pose(T);
    for (unsigned r = 0; r < 4; ++r) {
      for (unsigned c = 0; c < 4; ++c) EXPECT_EQ(back[r][c], M[r][c]);
    }
    // Composition agrees: (aMb bMc) in both libraries.
    const vpHomogeneousMatrix N = random_pose(rng);
    EXPECT_LE(((to_eigen(M) * to_eigen(N)).matrix() - to_eigen(M * N).matrix()).norm(), 1e-14);
  }
}

TEST(VispEigen, VelocityTwistMatchesViSP) {
  std::mt19937 rng(15);
  for (int s = 0; s < 100; ++s) {
    const vpHomogeneousMatrix M = random_pose(rng);
    const vpVelocityTwistMatrix V(M);
    const Matrix6 ours = velocity_twist(to_eigen(M));
    EXPECT_LE((ours - to_eigen(V)).cwiseAbs().maxCoeff(), 1e-14);
    const vpVelocityTwistMatrix back = to_visp_twist(ours);
    EXPECT_EQ(to_eigen(back), ours);
  }
}

TEST(VispEigen, RxyzMatchesViSP) {
  std::mt19937 rng(16);
  for (int s = 0; s < 200; ++s) {
    const vpHomogeneousMatrix M = random_pose(rng);
    vpRotationMatrix R;
    M.extract(R);
    const Eigen::Matrix3d Re = to_eigen(M).linear();
    const vpRxyzVector rxyz(R);
    const Eigen::Vector3d ours = to_rxyz(Re);
    for (unsigned i = 0; i < 3; ++i) EXPECT_NEAR(ours[i], rxyz[i], 1e-15) << s;
    const vpRotationMatrix Rback(rxyz);
    const Eigen::Matrix3d back = from_rxyz(ours);
    for (unsigned r = 0; r < 3; ++r) {
      for (unsigned c = 0; c < 3; ++c) EXPECT_NEAR(back(r, c), Rback[r][c], 1e-14);
    }
    EXPECT_LE((back - Re).cwiseAbs().maxCoeff(), 1e-14);
  }
  // Gimbal lock (theta = +-90 deg): phi is set to 0, the rotation is still reproduced.
  const Eigen::Matrix3d lock = from_rxyz(Eigen::Vector3d(0.3, M_PI / 2, -0.2));
  EXPECT_LE((from_rxyz(to_rxyz(lock)) - lock).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(VispEigen, PoseVectorRoundTrip) {
  std::mt19937 rng(17);
  for (int s = 0; s < 100; ++s) {
    const Eigen::Isometry3d T = to_eigen(random_pose(rng));
    const Vector6 p = to_pose_rxyz(T);
    EXPECT_EQ(p.head<3>(), T.translation());
    EXPECT_LE((from_pose_rxyz(p).matrix() - T.matrix()).cwiseAbs().maxCoeff(), 1e-14);
  }
}

TEST(VispEigen, ThetaUMatchesViSP) {
  std::mt19937 rng(18);
  for (int s = 0; s < 100; ++s) {
    const vpHomogeneousMatrix M = random_pose(rng);
    const vpThetaUVector tu(M);
    const Eigen::Vector3d ours = theta_u(to_eigen(M).linear());
    for (unsigned i = 0; i < 3; ++i) EXPECT_NEAR(ours[i], tu[i], 1e-12) << s;
  }
  EXPECT_EQ(theta_u(Eigen::Matrix3d::Identity()), Eigen::Vector3d::Zero());
}
