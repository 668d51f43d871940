#include "skinaid/aid/proximity_ratio.hpp"

#include <gtest/gtest.h>

#include "support/aid_fixtures.hpp"

using namespace skinaid;
using namespace skinaid::aid;

TEST(ProximityRatio, Algorithm1ByHand) {
  EXPECT_DOUBLE_EQ(proximity_ratio(0.0, 10.0, 0.3, 0.5), 6.0);
  EXPECT_DOUBLE_EQ(proximity_ratio(0.1, 10.0, 0.3, 0.5), 6.2);
  EXPECT_DOUBLE_EQ(proximity_ratio(0.0, 10.0, -0.3, 0.5), -6.0);
  LinkRatios lr(skinaid::testing::two_by_two());
  RatioParams p;
  p.alpha = 0.1;
  p.beta = 10.0;
  // v0 at the origin looking +x, v1 at z = 1 looking +x. Link twist: v = (0.1, 0, 0), w = (0, 0.2,
  // 0). v1's velocity: v + w x (0, 0, 1) = (0.1 + 0.2, 0, 0) -> proj 0.3.
  const Eigen::Vector2d e(0.5, 0.25);
  int best = -2;
  ASSERT_EQ(lr.evaluate({0.1, 0, 0}, {0, 0.2, 0}, e, p, best), Status::kOk);
  EXPECT_DOUBLE_EQ(lr.proj()[0], 0.1);
  EXPECT_DOUBLE_EQ(lr.proj()[1], 0.3);
  EXPECT_DOUBLE_EQ(lr.r()[0], (0.1 + 1.0) / 0.5);
  EXPECT_DOUBLE_EQ(lr.r()[1], (0.1 + 3.0) / 0.25);
  EXPECT_EQ(best, 1);
  EXPECT_EQ(lr.evaluate({0, 0, 0}, {0, 0, 0}, Eigen::Vector3d::Ones(), p, best),
            Status::kSizeMismatch);
}

TEST(ProximityRatio, TtcNeverSlowsMotionAwayAndAmplifiesShortTimes) {
  LinkRatios lr(skinaid::testing::two_by_two());
  RatioParams p;
  p.alpha = 2.0;  // alpha > 0 slows every motion near an obstacle in Algorithm 1
  p.beta = 10.0;
  const Eigen::Vector2d e(0.5, 0.5);
  int best = -1;
  lr.evaluate({-0.2, 0, 0}, {0, 0, 0}, e, p, best);  // both sensors move away (proj = -0.2)
  EXPECT_GT(lr.r()[0], -1.0);
  TtcParams ttc;
  ttc.enabled = true;
  ttc.tau_ref = 0.5;
  lr.apply_ttc(Eigen::Vector2d(0.1, 0.1), ttc, best);
  EXPECT_EQ(lr.r()[0], 0.0);
  EXPECT_EQ(lr.r()[1], 0.0);
  // Closing at 0.2 m/s from 0.05 m: TTC 0.25 s < tau_ref -> doubled.
  lr.evaluate({0.2, 0, 0}, {0, 0, 0}, e, p, best);
  const double alg1 = lr.r()[0];
  lr.apply_ttc(Eigen::Vector2d(0.05, std::numeric_limits<double>::infinity()), ttc, best);
  EXPECT_DOUBLE_EQ(lr.r()[0], alg1 * 2.0);
  EXPECT_DOUBLE_EQ(lr.r()[1], alg1);  // nothing measured: Algorithm 1 kept
}

TEST(ProximityRatio, NonFiniteRatioStopsInsteadOfBeingSkipped) {
  // e_k = 0 (an infinite network output) with no motion along d_k gives 0 / 0 = NaN; a NaN
  // never wins a `>` comparison, so the maximum used to skip it and report the other sensor.
  LinkRatios lr(skinaid::testing::two_by_two());
  RatioParams p;
  p.beta = 10.0;
  int best = -2;
  EXPECT_EQ(lr.evaluate({0, 0, 0}, {0, 0, 0}, Eigen::Vector2d(0.0, 0.5), p, best),
            Status::kNonFinite);
  EXPECT_EQ(best, 0);  // the offending sensor
  // e_k = 0 while closing: +inf is not a usable ratio either.
  EXPECT_EQ(lr.evaluate({0.1, 0, 0}, {0, 0, 0}, Eigen::Vector2d(0.5, 0.0), p, best),
            Status::kNonFinite);
  EXPECT_EQ(best, 1);
  // Extension B on a non-finite ratio reports it too.
  TtcParams ttc;
  ttc.enabled = true;
  EXPECT_EQ(lr.apply_ttc(Eigen::Vector2d(0.05, 0.05), ttc, best), Status::kNonFinite);
  // Finite again: kOk.
  EXPECT_EQ(lr.evaluate({0.1, 0, 0}, {0, 0, 0}, Eigen::Vector2d(0.5, 0.5), p, best), Status::kOk);
  EXPECT_EQ(lr.apply_ttc(Eigen::Vector2d(0.05, 0.05), ttc, best), Status::kOk);
}
