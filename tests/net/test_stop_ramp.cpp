// Tests of net/stop_ramp.hpp: the controlled stop never exceeds the deceleration limit, reaches
// exactly zero by T_stop = max_i |v0_i| / a_i, and stays at rest.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <random>

#define SKINAID_DEFINE_ALLOC_COUNTER
#include "skinaid/core/diagnostics.hpp"
#include "skinaid/net/stop_ramp.hpp"
#include "support/alloc_counter.hpp"

namespace skinaid::net {
namespace {

StopRampParams params_of(std::vector<double> decel, std::vector<double> vmax = {1.0}) {
  StopRampParams p;
  p.deceleration = std::move(decel);
  p.max_velocity = std::move(vmax);
  return p;
}

TEST(StopRamp, StopTimeIsSlowestAxisAndProfileIsSynchronised) {
  StopRamp ramp(params_of({2.0, 1.0, 4.0}), 3);
  const double v0[3] = {1.0, -0.5, 0.2};  // stop times 0.5, 0.5, 0.05 s
  ASSERT_EQ(ramp.track(v0, 3, 10.0), Status::kOk);
  EXPECT_DOUBLE_EQ(ramp.stop_time(), 0.5);
  double out[3];
  ASSERT_EQ(ramp.velocity_at(10.0, out, 3), Status::kOk);
  EXPECT_TRUE(ramp.running());
  EXPECT_DOUBLE_EQ(ramp.stop_deadline(), 10.5);
  for (int i = 0; i < 3; ++i) EXPECT_DOUBLE_EQ(out[i], v0[i]);
  ASSERT_EQ(ramp.velocity_at(10.25, out, 3), Status::kOk);
  // Half way: every axis at half its start velocity (direction kept).
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(out[i], 0.5 * v0[i], 1e-12);
  ASSERT_EQ(ramp.velocity_at(10.5, out, 3), Status::kOk);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(out[i], 0.0);
  EXPECT_TRUE(ramp.at_rest());
  EXPECT_FALSE(ramp.running());
  // Over: later calls stay at zero (the ramp is not restarted from the old velocity).
  ASSERT_EQ(ramp.velocity_at(11.0, out, 3), Status::kOk);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(out[i], 0.0);
  EXPECT_FALSE(ramp.running());
}

// Seeded property test: random start velocities, limits and tick jitter; the sampled profile
// never changes faster than a_i per axis and is exactly zero from the bound on.
TEST(StopRamp, PropertyDecelerationLimitAndExactZeroByBound) {
  std::mt19937_64 rng(20261217);
  std::uniform_real_distribution<double> vel(-2.0, 2.0), acc(0.2, 5.0), tick(0.001, 0.03);
  for (int trial = 0; trial < 500; ++trial) {
    const std::size_t n = 1 + trial % kMaxRampAxes;
    std::vector<double> a(n);
    for (double& x : a) x = acc(rng);
    StopRamp ramp(params_of(a, {2.0}), n);
    std::array<double, kMaxRampAxes> v0{}, prev{}, out{};
    for (std::size_t i = 0; i < n; ++i) v0[i] = vel(rng);
    double t = 100.0 * std::uniform_real_distribution<double>(0.0, 1.0)(rng);
    ASSERT_EQ(ramp.track(v0.data(), n, t), Status::kOk);
    double T = 0.0;
    for (std::size_t i = 0; i < n; ++i) T = std::max(T, std::fabs(v0[i]) / a[i]);
    ASSERT_LE(ramp.stop_time(), ramp.stop_time_bound());
    const double t0 = t;
    prev = v0;
    double t_prev = t;
    bool reached = false;
    for (int k = 0; k < 100000 && t <= t0 + T + 0.1; ++k) {
      ASSERT_EQ(ramp.velocity_at(t, out.data(), n), Status::kOk);
      const double dt = t - t_prev;
      for (std::size_t i = 0; i < n; ++i) {
        // |dv| <= a dt (plus rounding); the first sample equals v0 (dt = 0, no jump).
        ASSERT_LE(std::fabs(out[i] - prev[i]), a[i] * dt + 1e-9) << "trial " << trial;
        ASSERT_LE(std::fabs(out[i]), std::fabs(v0[i]) + 1e-15);
        ASSERT_GE(out[i] * v0[i], 0.0) << "velocity reversed on axis " << i;
      }
      if (t >= t0 + T) {
        for (std::size_t i = 0; i < n; ++i) ASSERT_EQ(out[i], 0.0) << "not at rest by T_stop";
        reached = true;
      }
      prev = out;
      t_prev = t;
      t += tick(rng);
    }
    EXPECT_TRUE(reached);
    EXPECT_TRUE(ramp.at_rest());
  }
}

TEST(StopRamp, StaysAtRestAndNewTrackCancels) {
  StopRamp ramp(params_of({1.0}), 2);
  const double v0[2] = {0.3, 0.0};
  double out[2] = {9, 9};
  ramp.track(v0, 2, 0.0);
  ramp.velocity_at(0.0, out, 2);
  ramp.velocity_at(1.0, out, 2);
  EXPECT_EQ(out[0], 0.0);
  for (double t = 1.0; t < 5.0; t += 0.1) {
    ramp.velocity_at(t, out, 2);
    EXPECT_EQ(out[0], 0.0);
    EXPECT_EQ(out[1], 0.0);
  }
  // A new executed command cancels the ramp; the next stop starts from it.
  const double v1[2] = {0.0, -0.4};
  ramp.track(v1, 2, 5.0);
  EXPECT_FALSE(ramp.running());
  ramp.velocity_at(5.1, out, 2);
  EXPECT_DOUBLE_EQ(out[1], -0.4);
  EXPECT_DOUBLE_EQ(ramp.stop_deadline(), 5.5);
}

TEST(StopRamp, BeforeAnyTrackWritesZeros) {
  StopRamp ramp(params_of({1.0}), 3);
  double out[3] = {1, 2, 3};
  ASSERT_EQ(ramp.velocity_at(0.0, out, 3), Status::kOk);
  for (double x : out) EXPECT_EQ(x, 0.0);
}

TEST(StopRamp, BadInputGivesSafeStatus) {
  StopRamp ramp(params_of({1.0}), 2);
  const double v0[2] = {0.5, 0.5};
  double out[2] = {7, 7};
  EXPECT_EQ(ramp.track(v0, 3, 0.0), Status::kSizeMismatch);
  EXPECT_EQ(ramp.velocity_at(0.0, out, 1), Status::kSizeMismatch);
  EXPECT_EQ(out[0], 7.0);  // untouched
  const double bad[2] = {NAN, 0.5};
  EXPECT_EQ(ramp.track(bad, 2, 0.0), Status::kNonFinite);
  ASSERT_EQ(ramp.velocity_at(0.0, out, 2), Status::kOk);
  EXPECT_EQ(out[0], 0.0);  // a NaN velocity is never ramped from: immediate rest
  EXPECT_EQ(out[1], 0.0);
  ASSERT_EQ(ramp.track(v0, 2, 1.0), Status::kOk);
  EXPECT_EQ(ramp.velocity_at(NAN, out, 2), Status::kNonFinite);
  EXPECT_EQ(out[0], 0.0);
  EXPECT_EQ(out[1], 0.0);
  EXPECT_EQ(ramp.start(INFINITY), Status::kNonFinite);
}

TEST(StopRamp, TimeRunningBackwardsHoldsValue) {
  StopRamp ramp(params_of({1.0}), 1);
  const double v0 = 1.0;
  double out = 0.0;
  ramp.track(&v0, 1, 0.0);
  ramp.velocity_at(0.0, &out, 1);
  ramp.velocity_at(0.5, &out, 1);
  EXPECT_DOUBLE_EQ(out, 0.5);
  ramp.velocity_at(0.1, &out, 1);  // clock went back: no re-acceleration
  EXPECT_DOUBLE_EQ(out, 0.5);
}

TEST(StopRamp, WorstCaseBoundFormula) {
  StopRamp ramp(params_of({2.0, 0.5}, {1.0, 0.25}), 2);
  EXPECT_DOUBLE_EQ(ramp.stop_time_bound(), std::max(1.0 / 2.0, 0.25 / 0.5));
  EXPECT_DOUBLE_EQ(ramp.deceleration(1), 0.5);
}

TEST(StopRamp, SetupErrorsListEveryProblem) {
  StopRampParams p;
  p.deceleration = {1.0, -1.0, NAN};
  p.max_velocity = {};
  const Diagnostics d = p.validate(2);
  // count mismatch, [1] <= 0, [2] NaN, max_velocity empty
  EXPECT_EQ(d.size(), 4u) << d.to_string();
  EXPECT_THROW(StopRamp(p, 2), ConfigError);
  EXPECT_THROW(StopRamp(params_of({1.0}), 0), ConfigError);
  EXPECT_THROW(StopRamp(params_of({1.0}), kMaxRampAxes + 1), ConfigError);
  try {
    StopRamp(p, 2);
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("stop_ramp.deceleration[1]"), std::string::npos);
  }
}

TEST(StopRamp, LoopCallsDoNotAllocate) {
  StopRamp ramp(params_of({1.0}), 6);
  std::array<double, 6> v{0.1, 0.2, 0.3, 0.4, 0.5, 0.6}, out{};
  testing::AllocCounter counter;
  for (int k = 0; k < 200; ++k) {
    const double t = 0.01 * k;
    if (k % 50 < 10) {
      ramp.track(v.data(), 6, t);
    } else {
      ramp.velocity_at(t, out.data(), 6);
    }
  }
  ramp.reset();
  EXPECT_EQ(counter.count(), 0u);
}

// The aid scales the ramp's command by 1 / r_max; when it relaxes during a stop (r_max falling
// from 4 to 1 as the arm turns away), ramp(t) / r_max(t) rises. The envelope after the aid keeps
// the speed actually sent from rising, and the stop still ends by the ramp's bound.
TEST(StopEnvelope, AidRelaxingDuringAStopCannotSpeedTheArmUp) {
  StopRamp ramp(params_of({1.0}), 1);
  StopEnvelope env(1);
  const double v0 = 0.8, dt = 0.01;
  const auto r_max = [](double t) { return std::max(1.0, 4.0 - 10.0 * t); };  // relaxes
  double v = v0, sent = v0 / r_max(0.0);
  ASSERT_EQ(ramp.track(&v, 1, 0.0), Status::kOk);
  ASSERT_EQ(env.pass(&sent, 1), Status::kOk);
  double prev_sent = sent, prev_raw = sent;
  bool raw_rose = false;
  for (double t = dt; t < 1.0; t += dt) {
    ASSERT_EQ(ramp.velocity_at(t, &v, 1), Status::kOk);
    const double raw = v / r_max(t);  // what the arm got without the envelope
    raw_rose = raw_rose || raw > prev_raw + 1e-12;
    prev_raw = raw;
    sent = raw;
    ASSERT_EQ(env.limit(&sent, 1), Status::kOk);
    EXPECT_LE(sent, prev_sent + 1e-15) << "t " << t;
    EXPECT_GE(sent, 0.0);
    prev_sent = sent;
    if (t >= v0 / 1.0 + 1e-9) EXPECT_EQ(sent, 0.0);  // T_stop = v0 / a
  }
  EXPECT_TRUE(raw_rose);  // the case the envelope exists for did happen
}

TEST(StopEnvelope, NonFiniteIsSentAsZeroAndBadSizesAreRefused) {
  StopEnvelope env(3);
  std::array<double, 3> v{0.1, -0.2, 0.3};
  ASSERT_EQ(env.pass(v.data(), 3), Status::kOk);
  EXPECT_NEAR(env.envelope(), std::sqrt(0.14), 1e-15);
  v = {0.1, NAN, 0.3};
  EXPECT_EQ(env.limit(v.data(), 3), Status::kNonFinite);
  for (double x : v) EXPECT_EQ(x, 0.0);
  EXPECT_EQ(env.envelope(), 0.0);
  v = {0.1, 0.1, 0.1};
  EXPECT_EQ(env.limit(v.data(), 3), Status::kOk);  // envelope 0: everything stops
  for (double x : v) EXPECT_EQ(x, 0.0);
  EXPECT_EQ(env.limit(v.data(), 2), Status::kSizeMismatch);
  EXPECT_EQ(env.pass(nullptr, 3), Status::kSizeMismatch);
  EXPECT_THROW(StopEnvelope(0), ConfigError);
  EXPECT_THROW(StopEnvelope(kMaxRampAxes + 1), ConfigError);
  testing::AllocCounter counter;
  for (int k = 0; k < 100; ++k) {
    v = {0.01 * k, 0.0, -0.01 * k};
    (void)(k % 10 == 0 ? env.pass(v.data(), 3) : env.limit(v.data(), 3));
  }
  EXPECT_EQ(counter.count(), 0u);
}

}  // namespace
}  // namespace skinaid::net
