#include "skinaid/aid/ssm.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "ssm_fixtures.hpp"
#include "support/aid_fixtures.hpp"

using namespace skinaid;
using namespace skinaid::aid;
using skinaid::testing::one_sensor_layout;
using skinaid::testing::one_sensor_responses;

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
}  // namespace

TEST(Ssm, AllowedSpeedIsTheRootOfTheStoppingDistance) {
  // a (-T + sqrt(T^2 + 2 (d - Z) / a)), the textbook form, against the implementation.
  const double T = 0.05, a = 2.0, Z = 0.02;
  for (double d : {0.021, 0.05, 0.1, 0.4, 2.0}) {
    const double v = ssm_allowed_speed(d, T, a, Z);
    EXPECT_NEAR(v, a * (-T + std::sqrt(T * T + 2.0 * (d - Z) / a)), 1e-12) << d;
    EXPECT_NEAR(v * T + v * v / (2.0 * a), d - Z, 1e-12) << d;  // exactly at the limit
  }
  EXPECT_EQ(ssm_allowed_speed(Z, T, a, Z), 0.0);
  EXPECT_EQ(ssm_allowed_speed(0.0, T, a, Z), 0.0);
  EXPECT_EQ(ssm_allowed_speed(-1.0, T, a, Z), 0.0);
  EXPECT_EQ(ssm_allowed_speed(kInf, T, a, Z), kInf);
  EXPECT_TRUE(std::isnan(ssm_allowed_speed(std::nan(""), T, a, Z)));
  // No reaction time: the braking distance alone, v = sqrt(2 a (d - Z)).
  EXPECT_NEAR(ssm_allowed_speed(0.5, 0.0, a, 0.0), std::sqrt(2.0 * a * 0.5), 1e-12);
  SsmParams p;
  p.sensor_period = 0.01;
  p.loop_period = 0.02;
  p.latency = 0.02;
  p.stop_deceleration = a;
  p.uncertainty = Z;
  EXPECT_DOUBLE_EQ(ssm_allowed_speed(0.3, p), ssm_allowed_speed(0.3, T, a, Z));
}

TEST(Ssm, ScaleOnlyEverSlowsMotionTowardTheObstacle) {
  EXPECT_EQ(ssm_scale(-0.5, 0.0), 1.0);  // away
  EXPECT_EQ(ssm_scale(0.0, 0.0), 1.0);   // sideways
  EXPECT_EQ(ssm_scale(0.1, 0.2), 1.0);   // slow enough
  EXPECT_DOUBLE_EQ(ssm_scale(0.4, 0.1), 0.25);
  EXPECT_EQ(ssm_scale(0.4, 0.0), 0.0);
  EXPECT_TRUE(std::isnan(ssm_scale(std::nan(""), 0.1)));
}

TEST(Ssm, MeasuredDistanceInvertsTheResponseModel) {
  const skin::LayoutResponses r = one_sensor_responses();
  const skin::ResponseModel& m = r.models[0];
  EXPECT_NEAR(ssm_measured_distance(m, m.signal(0.3)), 0.3, 1e-9);
  EXPECT_EQ(ssm_measured_distance(m, m.signal_at_min()), 0.0);  // cannot tell how close
  EXPECT_EQ(ssm_measured_distance(m, m.signal_at_min() + 0.1), 0.0);
  EXPECT_EQ(ssm_measured_distance(m, m.far_signal()), kInf);  // nothing in range
  EXPECT_TRUE(std::isnan(ssm_measured_distance(m, std::nan(""))));
  // A shipped IR curve: GP2D120 volts.
  const skin::ResponseModel gp =
      skin::response_model_for_type("GP2D120", skinaid::testing::calib("sensors"));
  EXPECT_NEAR(ssm_measured_distance(gp, gp.signal(0.15)), 0.15, 1e-9);
}

TEST(Ssm, EnvelopeBindsOnTheSensorClosingInAndSubtractsItsOwnMotion) {
  SsmParams p;
  p.enabled = true;
  p.sensor_period = 0.02;
  p.loop_period = 0.02;
  p.latency = 0.02;
  p.stop_deceleration = 1.0;
  p.uncertainty = 0.01;
  const skin::SkinLayout L = one_sensor_layout();
  const skin::LayoutResponses R = one_sensor_responses();
  SsmEnvelope env(L, R, p);
  EXPECT_GE(env.history_capacity(), 4);  // 0.04 s of history at 0.02 s ticks, plus slack
  const skin::ResponseModel& m = R.models[0];
  Eigen::Matrix<double, 6, Eigen::Dynamic> tw =
      Eigen::Matrix<double, 6, Eigen::Dynamic>::Zero(6, 1);
  tw(0, 0) = 1.0;  // 1 m/s along +x, the sensor's viewing direction
  const Eigen::VectorXd prox = Eigen::VectorXd::Constant(1, m.signal(0.2));
  const Eigen::VectorXd none = Eigen::VectorXd::Zero(1);  // one taxel, not touching
  SsmResult r;
  ASSERT_EQ(env.evaluate(tw, prox, none, 0.5, r), Status::kOk);
  const double v0 = ssm_allowed_speed(0.2, p);
  EXPECT_NEAR(r.scale, v0 / 1.0, 1e-9);
  EXPECT_EQ(r.link, 0);
  EXPECT_EQ(r.sensor, 0);
  EXPECT_FALSE(r.contact);
  EXPECT_NEAR(r.toward, 1.0, 1e-12);
  env.commit(r.scale, 0.02);
  // Same (stale) reading next tick: the envelope moved v0 * 0.02 m toward it meanwhile.
  EXPECT_NEAR(env.travelled(0, p.measurement_age()), v0 * 0.02, 1e-12);
  ASSERT_EQ(env.evaluate(tw, prox, none, 0.5, r), Status::kOk);
  EXPECT_NEAR(r.distance, 0.2 - v0 * 0.02, 1e-9);
  EXPECT_NEAR(r.scale, ssm_allowed_speed(0.2 - v0 * 0.02, p), 1e-9);
  // Moving away is never limited and is not credited as room.
  tw(0, 0) = -1.0;
  ASSERT_EQ(env.evaluate(tw, prox, none, 0.5, r), Status::kOk);
  EXPECT_EQ(r.scale, 1.0);
  EXPECT_EQ(r.link, -1);
  env.commit(1.0, 0.02);
  EXPECT_GT(env.travelled(0, p.measurement_age()), 0.0);  // the earlier approach still counts
  // Only the last measurement_age() counts.
  env.commit(1.0, 0.02);
  EXPECT_EQ(env.travelled(0, p.measurement_age()), 0.0);
  env.reset();
  EXPECT_EQ(env.travelled(0, 1.0), 0.0);
}

TEST(Ssm, TouchingTaxelStopsMotionIntoItOnly) {
  SsmParams p;
  p.enabled = true;
  const skin::SkinLayout L = one_sensor_layout();  // taxel at the origin, normal +y
  const skin::LayoutResponses R = one_sensor_responses();
  SsmEnvelope env(L, R, p);
  const skin::ResponseModel& m = R.models[0];
  const Eigen::VectorXd prox = Eigen::VectorXd::Constant(1, m.far_signal());
  const Eigen::VectorXd touch = Eigen::VectorXd::Constant(1, 2.0);
  Eigen::Matrix<double, 6, Eigen::Dynamic> tw =
      Eigen::Matrix<double, 6, Eigen::Dynamic>::Zero(6, 1);
  tw(1, 0) = 0.01;  // into the surface it touches
  SsmResult r;
  ASSERT_EQ(env.evaluate(tw, prox, touch, 0.5, r), Status::kOk);
  EXPECT_EQ(r.scale, 0.0);
  EXPECT_TRUE(r.contact);
  EXPECT_EQ(r.sensor, 0);
  tw(1, 0) = -0.01;  // away from it
  ASSERT_EQ(env.evaluate(tw, prox, touch, 0.5, r), Status::kOk);
  EXPECT_EQ(r.scale, 1.0);
  tw(1, 0) = 0.01;  // below the collision threshold: not a contact
  ASSERT_EQ(env.evaluate(tw, prox, Eigen::VectorXd::Constant(1, 0.4), 0.5, r), Status::kOk);
  EXPECT_EQ(r.scale, 1.0);
  p.contact = false;
  SsmEnvelope off(L, R, p);
  ASSERT_EQ(off.evaluate(tw, prox, touch, 0.5, r), Status::kOk);
  EXPECT_EQ(r.scale, 1.0);
}

TEST(Ssm, NonFiniteSpeedsAndSizeErrorsAreReported) {
  SsmParams p;
  const skin::SkinLayout L = one_sensor_layout();
  SsmEnvelope env(L, one_sensor_responses(), p);
  Eigen::Matrix<double, 6, Eigen::Dynamic> tw =
      Eigen::Matrix<double, 6, Eigen::Dynamic>::Zero(6, 1);
  tw(3, 0) = std::nan("");
  const Eigen::VectorXd prox = Eigen::VectorXd::Constant(1, 0.5);
  const Eigen::VectorXd none = Eigen::VectorXd::Zero(1);
  SsmResult r;
  EXPECT_EQ(env.evaluate(tw, prox, none, 0.5, r), Status::kNonFinite);
  tw.setZero();
  EXPECT_EQ(env.evaluate(tw, Eigen::VectorXd::Zero(2), none, 0.5, r), Status::kSizeMismatch);
  EXPECT_EQ(env.evaluate(Eigen::Matrix<double, 6, Eigen::Dynamic>::Zero(6, 2), prox, none, 0.5, r),
            Status::kSizeMismatch);
}
