#include "skinaid/aid/limiter.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <random>

#include "skinaid/model/urdf_loader.hpp"
#include "support/aid_fixtures.hpp"

using namespace skinaid;
using namespace skinaid::aid;

TEST(Limiter, GlobalPassesThroughBitIdenticallyAtOrBelowOne) {
  std::mt19937 rng(1);
  std::normal_distribution<double> n(0, 1);
  Eigen::VectorXd qd(5), out(5);
  for (int t = 0; t < 100; ++t) {
    for (int i = 0; i < 5; ++i) qd[i] = n(rng) * 1e-3 + 1e-310 * (t % 2);
    for (double r : {-3.0, 0.0, 0.5, 1.0}) {
      ASSERT_EQ(limit_global(qd, r, out), Status::kOk);
      EXPECT_EQ(std::memcmp(qd.data(), out.data(), sizeof(double) * 5), 0);
    }
  }
}

TEST(Limiter, GlobalDividesByRmaxAndKeepsDirection) {
  Eigen::VectorXd qd(4), out(4);
  qd << 0.3, -0.1, 0.05, 0.7;
  ASSERT_EQ(limit_global(qd, 2.5, out), Status::kOk);
  for (int i = 0; i < 4; ++i) EXPECT_DOUBLE_EQ(out[i], qd[i] / 2.5);
  EXPECT_NEAR(out.normalized().dot(qd.normalized()), 1.0, 1e-15);
  EXPECT_NEAR(qd.norm() / out.norm(), 2.5, 1e-14);
  EXPECT_EQ(limit_global(qd, std::nan(""), out), Status::kNonFinite);
  EXPECT_EQ(out.norm(), 0.0);
  Eigen::VectorXd small(2);
  EXPECT_EQ(limit_global(qd, 2.0, small), Status::kSizeMismatch);
}

TEST(Limiter, PerLinkLimitsOnlyTheJointsMovingThatLink) {
  const model::Model m =
      model::load_urdf_file(skinaid::testing::calib("robots/asibot5.urdf"), {"", "tcp"});
  Eigen::VectorXd qd(5), out(5);
  qd << 0.1, 0.2, 0.3, 0.4, 0.5;
  Eigen::VectorXd ratio = Eigen::VectorXd::Constant(static_cast<Eigen::Index>(m.links().size()),
                                                    -std::numeric_limits<double>::infinity());
  // A ratio of 4 sensed on the upper arm (link2, moved by joint1 and joint2).
  ratio[m.link_index("link2")] = 4.0;
  ASSERT_EQ(limit_per_link(m, qd, ratio, out), Status::kOk);
  EXPECT_DOUBLE_EQ(out[0], 0.1 / 4.0);
  EXPECT_DOUBLE_EQ(out[1], 0.2 / 4.0);
  EXPECT_EQ(out[2], 0.3);  // elbow and wrist joints do not move link2: untouched
  EXPECT_EQ(out[3], 0.4);
  EXPECT_EQ(out[4], 0.5);
  // A larger ratio on the gripper limits every joint by the largest ratio each one moves.
  ratio[m.link_index("link5")] = 2.0;
  ASSERT_EQ(limit_per_link(m, qd, ratio, out), Status::kOk);
  EXPECT_DOUBLE_EQ(out[0], 0.1 / 4.0);
  EXPECT_DOUBLE_EQ(out[1], 0.2 / 4.0);
  EXPECT_DOUBLE_EQ(out[2], 0.3 / 2.0);
  EXPECT_DOUBLE_EQ(out[4], 0.5 / 2.0);
  // Ratios <= 1 pass through exactly.
  ratio.setConstant(0.9);
  ASSERT_EQ(limit_per_link(m, qd, ratio, out), Status::kOk);
  EXPECT_EQ(std::memcmp(qd.data(), out.data(), sizeof(double) * 5), 0);
  ratio[1] = std::nan("");
  EXPECT_EQ(limit_per_link(m, qd, ratio, out), Status::kNonFinite);
  EXPECT_EQ(out.norm(), 0.0);
}

TEST(Limiter, InfiniteRatioIsAFaultNotAZeroVelocityWithOk) {
  const double inf = std::numeric_limits<double>::infinity();
  Eigen::VectorXd qd(3), out(3);
  qd << 0.3, -0.1, 0.05;
  out.setConstant(1.0);
  EXPECT_EQ(limit_global(qd, inf, out), Status::kNonFinite);
  EXPECT_EQ(out.norm(), 0.0);
  // -inf (no virtual sensor anywhere) is a ratio below one: pass through.
  EXPECT_EQ(limit_global(qd, -inf, out), Status::kOk);
  EXPECT_EQ(out, qd);
  const model::Model m =
      model::load_urdf_file(skinaid::testing::calib("robots/asibot5.urdf"), {"", "tcp"});
  Eigen::VectorXd q5(5), o5(5);
  q5 << 0.1, 0.2, 0.3, 0.4, 0.5;
  Eigen::VectorXd ratio =
      Eigen::VectorXd::Constant(static_cast<Eigen::Index>(m.links().size()), -inf);
  ratio[m.link_index("link2")] = inf;
  o5.setConstant(1.0);
  EXPECT_EQ(limit_per_link(m, q5, ratio, o5), Status::kNonFinite);
  EXPECT_EQ(o5.norm(), 0.0);
}
