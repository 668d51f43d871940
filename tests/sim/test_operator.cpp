// The simulated operator on an ideal tip (the twist integrated exactly in the tip frame), with
// and without a command delay: reaching, Fitts timing, move-and-wait, noise, haptic yield,
// back-off and speed adaptation.
#define SKINAID_DEFINE_ALLOC_COUNTER
#include "skinaid/sim/operator.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <string>

#include "skinaid/sim/delay.hpp"
#include "skinaid/sim/geometry.hpp"
#include "skinaid/sim/scene.hpp"
#include "support/aid_fixtures.hpp"
#include "support/alloc_counter.hpp"

using namespace skinaid;
using namespace skinaid::sim;

namespace {

constexpr double kDt = 0.01;

Eigen::Isometry3d goal() {
  Eigen::Isometry3d g = Eigen::Isometry3d::Identity();
  g.translation() = Eigen::Vector3d(0.6, 0.1, 0.3);
  return g;
}

Eigen::Isometry3d start() {
  Eigen::Isometry3d s = Eigen::Isometry3d::Identity();
  s.translation() = Eigen::Vector3d(0.1, 0.0, 0.5);
  return s;
}

struct Outcome {
  double time = 0.0;  // until the tip rests within 1 cm of the goal [s]
  double error = 0.0;
  int submovements = 0;
};

// Drive an ideal tip with the operator through a constant command delay.
Outcome reach(OperatorModel& op, double delay, std::uint64_t seed, double r_max = 0.0,
              int collide_at = -1) {
  op.start_trial(goal(), seed);
  DelayLine<model::Vector6> line(2000);
  Eigen::Isometry3d wMe = start();
  model::Vector6 held = model::Vector6::Zero();
  Outcome out;
  int collisions = 0;
  for (int k = 0; k < 20000; ++k) {
    const double t = k * kDt;
    if (k == collide_at) collisions = 1;
    Percept p;
    p.wMe = wMe;
    p.collisions = collisions;
    p.r_max = r_max;
    model::Vector6 tw;
    Eigen::Vector3d stylus;
    EXPECT_EQ(op.command(t, p, r_max > 0.0, tw, stylus), Status::kOk);
    line.push(t, tw, delay);
    if (!line.latest(t, held)) held.setZero();
    // Exact integration of a tip-frame twist over one step (rotation about the tcp).
    Eigen::Isometry3d step = Eigen::Isometry3d::Identity();
    const Eigen::Vector3d w = held.tail<3>() * kDt;
    if (w.norm() > 0)
      step.linear() = Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix();
    step.translation() = held.head<3>() * kDt;
    wMe = wMe * step;
    out.error = (wMe.translation() - goal().translation()).norm();
    const double axis =
        std::acos(std::clamp(wMe.linear().col(0).dot(goal().linear().col(0)), -1.0, 1.0));
    if (std::string(op.phase()) == "hold" && out.error < 0.01 && axis < 0.1) {
      out.time = t;
      break;
    }
  }
  out.submovements = op.submovements();
  return out;
}

OperatorParams quiet_operator() {
  OperatorParams p;
  p.noise = 0.0;
  p.reaction = 0.0;
  p.delay_estimate = 0.0;
  return p;
}

ApproachPlan direct() {
  ApproachPlan plan;
  plan.standoffs.clear();
  plan.tolerances.clear();
  return plan;
}

}  // namespace

TEST(OperatorModel, ReachesTheGoalWithoutAndWithDelay) {
  OperatorParams p = quiet_operator();
  p.steer = 1.0;  // the ideal tip turns in place: sideways offsets are closed by steering
  OperatorModel op(p, ApproachPlan{}, aid::FeedbackParams{}, kDt);
  const Outcome fast = reach(op, 0.0, 1);
  ASSERT_GT(fast.time, 0.0);
  EXPECT_LT(fast.error, 0.01);
  // Ferrell: with a delay the operator moves and waits; each wait costs about the delay.
  p.delay_estimate = 0.6;
  OperatorModel slow_op(p, ApproachPlan{}, aid::FeedbackParams{}, kDt);
  const Outcome slow = reach(slow_op, 0.6, 1);
  ASSERT_GT(slow.time, 0.0);
  EXPECT_GT(slow.time, fast.time + 0.5 * slow.submovements * 0.6);
}

TEST(OperatorModel, SubmovementDurationFollowsFitts) {
  // One noise-free sub-movement to a goal D away takes a + b log2(D/W + 1) when the preferred
  // speed does not bind.
  OperatorParams p = quiet_operator();
  p.speed = 10.0;
  p.rate = 100.0;
  p.undershoot = 1.0;
  for (double D : {0.05, 0.2, 0.4}) {
    ApproachPlan plan = direct();
    plan.final_tolerance = 0.01;
    OperatorModel op(p, plan, aid::FeedbackParams{}, kDt);
    Eigen::Isometry3d g = Eigen::Isometry3d::Identity();
    g.translation() = Eigen::Vector3d(D, 0, 0);
    op.start_trial(g, 1);
    Percept seen;  // stays at the origin: the first sub-movement is never cut short
    model::Vector6 tw;
    Eigen::Vector3d stylus;
    double moving = 0.0;
    for (int k = 0; k < 2000; ++k) {
      op.command(k * kDt, seen, false, tw, stylus);
      if (std::string(op.phase()) == "move") moving += kDt;
      if (std::string(op.phase()) == "wait") break;
    }
    EXPECT_NEAR(moving, p.fitts_a + p.fitts_b * std::log2(D / 0.01 + 1.0), 2 * kDt) << D;
  }
}

TEST(OperatorModel, FasterOperatorsAreLessAccurate) {
  // Signal-dependent noise: the spread of the first sub-movement's endpoint grows with speed.
  auto spread = [](double speed) {
    OperatorParams p = quiet_operator();
    p.noise = 0.1;
    p.speed = speed;
    double sum2 = 0.0;
    const int n = 200;
    for (int s = 0; s < n; ++s) {
      ApproachPlan plan = direct();
      OperatorModel op(p, plan, aid::FeedbackParams{}, kDt);
      op.start_trial(goal(), static_cast<std::uint64_t>(s + 1));
      Eigen::Isometry3d wMe = start();
      model::Vector6 tw;
      Eigen::Vector3d stylus;
      for (int k = 0; k < 3000; ++k) {
        Percept seen;
        seen.wMe = start();  // open loop: the first sub-movement as planned
        op.command(k * kDt, seen, false, tw, stylus);
        if (std::string(op.phase()) == "wait") break;
        wMe.translation() += tw.head<3>() * kDt;
      }
      sum2 += (wMe.translation() - goal().translation()).squaredNorm();
    }
    return std::sqrt(sum2 / n);
  };
  EXPECT_GT(spread(0.25), 1.3 * spread(0.08));
}

TEST(OperatorModel, YieldsToTheHapticForce) {
  OperatorParams p = quiet_operator();
  OperatorModel op(p, direct(), aid::FeedbackParams{}, kDt);
  double free_speed = 0.0, pushed_speed = 0.0;
  for (double r : {0.0, 4.0}) {
    op.start_trial(goal(), 1);
    Percept seen;
    seen.wMe = start();
    seen.r_max = r;
    model::Vector6 tw;
    Eigen::Vector3d stylus;
    double peak = 0.0;
    for (int k = 0; k < 300; ++k) {
      op.command(k * kDt, seen, true, tw, stylus);
      peak = std::max(peak, tw.head<3>().norm());
    }
    (r == 0.0 ? free_speed : pushed_speed) = peak;
  }
  EXPECT_GT(free_speed, 0.05);
  EXPECT_LT(pushed_speed, free_speed);
  EXPECT_GT(pushed_speed, 0.0);  // pushed back, not reversed
  EXPECT_GT(op.force().norm(), 0.0);
}

TEST(OperatorModel, BacksOffAfterACollision) {
  OperatorModel op(quiet_operator(), direct(), aid::FeedbackParams{}, kDt);
  op.start_trial(goal(), 1);
  Percept seen;
  seen.wMe = start();
  model::Vector6 tw;
  Eigen::Vector3d stylus;
  Eigen::Vector3d forward = Eigen::Vector3d::Zero();
  for (int k = 0; k < 50; ++k) {
    op.command(k * kDt, seen, false, tw, stylus);
    forward = tw.head<3>();
  }
  ASSERT_GT(forward.norm(), 0.0);
  seen.collisions = 1;
  bool backed = false;
  for (int k = 50; k < 150; ++k) {
    op.command(k * kDt, seen, false, tw, stylus);
    if (std::string(op.phase()) == "backoff" && tw.head<3>().dot(forward) < 0.0) backed = true;
  }
  EXPECT_TRUE(backed);
}

TEST(OperatorModel, AdaptsItsSpeedAcrossTrials) {
  OperatorParams p = quiet_operator();
  p.speed = 0.1;
  OperatorModel op(p, direct(), aid::FeedbackParams{}, kDt);
  op.end_trial(0);
  EXPECT_NEAR(op.speed(), 0.1 * (1 + p.adapt_up), 1e-12);
  op.end_trial(2);
  EXPECT_NEAR(op.speed(), 0.1 * (1 + p.adapt_up) * (1 - p.adapt_down), 1e-12);
  for (int i = 0; i < 100; ++i) op.end_trial(0);
  EXPECT_DOUBLE_EQ(op.speed(), p.speed_max);
}

TEST(OperatorModel, ExploringTheAidMovesFasterByTheExploreFactor) {
  // Paper 5.4: while the aid learns, the operator moves "slightly above what they could
  // normally control". The same noise-free reach, with the preferred speed binding, takes
  // less time while exploring, and the peak commanded speed grows by the explore factor.
  OperatorParams p = quiet_operator();
  p.speed = 0.05;
  p.explore = 1.5;
  auto peak = [&](bool exploring, double& time) {
    OperatorModel op(p, direct(), aid::FeedbackParams{}, kDt);
    op.set_exploring(exploring);
    EXPECT_EQ(op.exploring(), exploring);
    op.start_trial(goal(), 1);
    Percept seen;
    seen.wMe = start();  // open loop: the first sub-movement as planned
    model::Vector6 tw;
    Eigen::Vector3d stylus;
    double v = 0.0;
    time = 0.0;
    for (int k = 0; k < 5000; ++k) {
      op.command(k * kDt, seen, false, tw, stylus);
      if (std::string(op.phase()) == "wait") break;
      v = std::max(v, tw.head<3>().norm());
      time += kDt;
    }
    return v;
  };
  double t_normal = 0.0, t_explore = 0.0;
  const double v_normal = peak(false, t_normal);
  const double v_explore = peak(true, t_explore);
  ASSERT_GT(v_normal, 0.0);
  EXPECT_NEAR(v_explore / v_normal, p.explore, 0.05);
  EXPECT_LT(t_explore, t_normal / 1.3);
}

TEST(OperatorModel, ExploreAndComfortAreValidated) {
  OperatorParams p = quiet_operator();
  p.explore = 0.9;
  EXPECT_NE(p.validate().to_string().find("operator.explore must be >= 1"), std::string::npos);
  p.explore = 1.0;
  p.comfort = -1.0;
  EXPECT_NE(p.validate().to_string().find("comfort"), std::string::npos);
  p.comfort = 0.5;
  EXPECT_TRUE(p.validate().empty());
}

TEST(OperatorModel, NonFinitePerceptGivesAZeroCommand) {
  OperatorModel op(quiet_operator(), direct(), aid::FeedbackParams{}, kDt);
  op.start_trial(goal(), 1);
  Percept seen;
  seen.wMe.translation().x() = NAN;
  model::Vector6 tw = model::Vector6::Ones();
  Eigen::Vector3d stylus;
  EXPECT_EQ(op.command(0.0, seen, false, tw, stylus), Status::kNonFinite);
  EXPECT_EQ(tw.norm(), 0.0);
}

TEST(OperatorPopulation, ShippedPopulationLoadsAndDrawsValidOperators) {
  const OperatorPopulation pop =
      load_population(skinaid::testing::calib("operators/population.yaml"));
  std::mt19937_64 rng(3);
  double lo = 1e9, hi = 0.0;
  for (int i = 0; i < 100; ++i) {
    const OperatorParams p = pop.draw(rng);
    EXPECT_TRUE(p.validate().empty());
    lo = std::min(lo, p.speed);
    hi = std::max(hi, p.speed);
  }
  EXPECT_LT(lo, hi);  // operators differ
  std::mt19937_64 a(5), b(5);
  EXPECT_DOUBLE_EQ(pop.draw(a).fitts_b, pop.draw(b).fitts_b);
}

TEST(OperatorPopulation, BadFilesAreReportedWithTheirLine) {
  const std::string path = std::string(SKINAID_BINARY_DIR) + "/bad_population.yaml";
  auto expect_error = [&](const std::string& text, const std::string& what) {
    {
      std::ofstream f(path);
      f << text;
    }
    try {
      load_population(path);
      ADD_FAILURE() << "accepted: " << text;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("bad_population.yaml:"), std::string::npos) << e.what();
    }
  };
  expect_error("parameters:\n  sped: {dist: normal, mean: 1, sd: 0}\n",
               "unknown operator parameter");
  expect_error("parameters:\n  speed: {dist: gamma, mean: 1}\n", "dist must be");
  expect_error("parameters:\n  speed: {dist: normal, mean: 0.1, sd: 0.01, min: 0.2, max: 0.1}\n",
               "min must not exceed max");
  expect_error("parameters:\n  speed: {dist: normal, mean: -0.1, sd: 0.01}\n", "do not validate");
}

// ---- The decision model (docs/operator-model.md) ----

namespace {

OperatorModel decision_operator(const OperatorParams& p) {
  return OperatorModel(p, ApproachPlan{}, aid::FeedbackParams{}, kDt, OperatorKind::kDecision);
}

}  // namespace

TEST(DecisionOperator, ExpectedCostSpeedFallsAsClearanceFalls) {
  // An 8 cm sub-movement near an obstacle. (For long sub-movements into a clearance far below the
  // motor noise the expected-cost optimum turns fast again: the collision is likely at any
  // affordable speed, so time wins; docs/operator-model.md, "what it predicts".)
  OperatorModel op = decision_operator(OperatorParams{});
  op.begin_condition(1, false);
  double previous = 1e9;
  const double clearances[] = {0.20, 0.08, 0.04, 0.02, 0.01};
  for (double c : clearances) {
    const double v = op.optimal_speed(0.08, 0.03, c, 0.003, 0.3);
    EXPECT_LE(v, previous) << "clearance " << c;
    previous = v;
  }
  EXPECT_LT(op.optimal_speed(0.08, 0.03, 0.01, 0.003, 0.3),
            0.75 * op.optimal_speed(0.08, 0.03, 0.20, 0.003, 0.3));
  // Larger perceptual uncertainty about the clearance: slower too.
  EXPECT_LT(op.optimal_speed(0.08, 0.03, 0.03, 0.008, 0.3),
            op.optimal_speed(0.08, 0.03, 0.03, 0.001, 0.3));
}

TEST(DecisionOperator, ExpectedCostSpeedFallsAsMotorNoiseRises) {
  OperatorParams steady, shaky;
  steady.noise = 0.04;
  shaky.noise = 0.12;
  OperatorModel a = decision_operator(steady), b = decision_operator(shaky);
  a.begin_condition(1, false);
  b.begin_condition(1, false);
  const double va = a.optimal_speed(0.08, 0.03, 0.02, 0.003, 0.3);
  const double vb = b.optimal_speed(0.08, 0.03, 0.02, 0.003, 0.3);
  EXPECT_LT(vb, va);
  // Free space: both at the cap, noise does not matter.
  EXPECT_DOUBLE_EQ(a.optimal_speed(0.15, 0.02, 0.3, 0.003, 0.2), 0.2);
  EXPECT_DOUBLE_EQ(b.optimal_speed(0.15, 0.02, 0.3, 0.003, 0.2), 0.2);
}

TEST(DecisionOperator, DepthErrorAlongTheCameraAxisIsLargerThanLateral) {
  OperatorParams p;
  OperatorModel op = decision_operator(p);
  // Only the end-effector camera (looking along tip x, here world x): a point 0.5 m ahead.
  const Eigen::Isometry3d wMe = Eigen::Isometry3d::Identity();
  const Eigen::Isometry3d wMc = wMe * OperatorPerception::default_hand_camera();
  const Eigen::Vector3d axis = wMc.linear().col(2);
  const Eigen::Vector3d point = wMc.translation() + 0.5 * axis;
  const Eigen::Matrix3d cov = op.perceptual_covariance(point, wMe);
  const Eigen::Vector3d side = wMc.linear().col(0);
  const double along = axis.dot(cov * axis), across = side.dot(cov * side);
  EXPECT_NEAR(std::sqrt(along / across), p.depth_ratio, 1e-6 * p.depth_ratio);
  EXPECT_NEAR(std::sqrt(across), p.percept_lateral * 0.5, 1e-9);
  // The error grows with distance.
  EXPECT_GT(axis.dot(op.perceptual_covariance(wMc.translation() + 1.0 * axis, wMe) * axis), along);
  // A second camera looking across the first one's axis: fused by inverse variance, the depth
  // error along the first axis shrinks to about the second camera's lateral error.
  OperatorPerception two;
  two.has_scene_camera = true;
  two.wMc_scene.linear() =
      Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
      wMc.linear();  // its z is perpendicular to the hand camera's
  two.wMc_scene.translation() = point - 0.5 * two.wMc_scene.linear().col(2);
  op.set_perception(two);
  const Eigen::Matrix3d fused = op.perceptual_covariance(point, wMe);
  EXPECT_LT(axis.dot(fused * axis), 0.05 * along);
  EXPECT_LE(axis.dot(fused * axis), std::pow(p.percept_lateral * 0.5, 2) * (1 + 1e-9));
}

TEST(DecisionOperator, TrustRisesAfterWarnedNearMissesAndFallsMoreAfterAnUnwarnedCollision) {
  OperatorParams p;
  OperatorModel op = decision_operator(p);
  op.begin_condition(2, true);
  const double t0 = op.trust(2);
  EXPECT_DOUBLE_EQ(t0, p.trust0);
  op.start_trial(goal(), 1);
  op.observe(0.2, true, true, false);  // the aid warned, the near-miss did not become contact
  op.end_trial(0);
  const double t1 = op.trust(2);
  EXPECT_GT(t1, t0);
  op.start_trial(goal(), 2);
  op.observe(0.2, true, false, true);  // a collision without a warning
  op.end_trial(1);
  const double t2 = op.trust(2);
  EXPECT_LT(t2, t1);
  EXPECT_GT(t1 - t2, t1 - t0);  // failures move trust more than successes
  // Without an aid there is nothing to trust: the same events leave trust alone.
  op.begin_condition(1, false);
  op.start_trial(goal(), 3);
  op.observe(0.2, true, true, false);
  op.observe(0.2, true, false, true);
  op.end_trial(1);
  EXPECT_DOUBLE_EQ(op.trust(1), p.trust0);
}

TEST(DecisionOperator, PerConditionRiskEstimatesAreIndependent) {
  OperatorModel op = decision_operator(OperatorParams{});
  op.begin_condition(1, false);
  op.begin_condition(2, true);
  const double prior = op.risk(2);
  EXPECT_DOUBLE_EQ(prior, 1.0);  // no evidence: the operator believes its own noise model
  op.begin_condition(1, false);
  for (int i = 0; i < 5; ++i) op.observe(0.05, true, false, true);  // riskier than predicted
  EXPECT_GT(op.risk(1), 2.0);
  EXPECT_DOUBLE_EQ(op.risk(2), prior);
  op.begin_condition(2, true);
  for (int i = 0; i < 5; ++i) op.observe(0.3, false, false, false);  // safer than predicted
  EXPECT_LT(op.risk(2), 1.0);
  EXPECT_GT(op.risk(1), 2.0);
  // Riskier belief: slower near obstacles in that condition.
  op.begin_condition(1, false);
  const double v1 = op.optimal_speed(0.08, 0.03, 0.02, 0.003, 0.3);
  op.begin_condition(3, false);
  EXPECT_LT(v1, op.optimal_speed(0.08, 0.03, 0.02, 0.003, 0.3));
}

TEST(DecisionOperator, NewConditionsStartFromTheFamiliarizationAndForget) {
  OperatorParams p;
  OperatorModel op = decision_operator(p);
  op.begin_condition(0, false);
  for (int i = 0; i < 3; ++i) op.observe(0.1, true, false, true);
  const double fam = op.risk(0);
  EXPECT_GT(fam, 1.0);
  op.begin_condition(4, true);
  EXPECT_DOUBLE_EQ(op.risk(4), fam);
  EXPECT_DOUBLE_EQ(op.trust(4), p.trust0);
  // Clean trials discount the evidence: the estimate relaxes towards the prior.
  for (int k = 0; k < 20; ++k) {
    op.start_trial(goal(), static_cast<std::uint64_t>(k));
    op.end_trial(0);
  }
  EXPECT_LT(op.risk(4), fam);
  EXPECT_GT(op.risk(4), 1.0 - 1e-12);
}

// The experiment runs an operator's conditions on separate workers from the familiarization's
// memory: a model restored from another's memory must go on exactly as that one does.
TEST(OperatorModel, RestoredMemoryGoesOnLikeTheOriginal) {
  for (OperatorKind kind : {OperatorKind::kDecision, OperatorKind::kFixedSpeed}) {
    OperatorParams p;
    OperatorModel a = kind == OperatorKind::kDecision
                          ? decision_operator(p)
                          : OperatorModel(p, direct(), aid::FeedbackParams{}, kDt);
    OperatorModel b = a;  // same parameters, fresh memory
    a.begin_condition(0, false);
    for (int k = 0; k < 3; ++k) {
      (void)reach(a, 0.3, 40 + static_cast<std::uint64_t>(k), 0.0, k == 1 ? 50 : -1);
      a.end_trial(k == 1 ? 1 : 0);
      a.observe(0.1, k == 1, false, k == 1);
    }
    b.restore(a.memory());
    EXPECT_DOUBLE_EQ(b.speed(), a.speed());
    EXPECT_DOUBLE_EQ(b.risk(0), a.risk(0));
    for (OperatorModel* m : {&a, &b}) m->begin_condition(3, true);
    EXPECT_DOUBLE_EQ(b.risk(3), a.risk(3));
    EXPECT_DOUBLE_EQ(b.trust(3), a.trust(3));
    const Outcome oa = reach(a, 0.3, 99, 0.5), ob = reach(b, 0.3, 99, 0.5);
    EXPECT_EQ(oa.time, ob.time);
    EXPECT_EQ(oa.error, ob.error);
    EXPECT_EQ(oa.submovements, ob.submovements);
    // A fresh model (no restore) does not, after the collision the first one learned from.
    if (kind == OperatorKind::kFixedSpeed) {
      OperatorModel fresh(p, direct(), aid::FeedbackParams{}, kDt);
      EXPECT_NE(fresh.speed(), a.speed());
    } else {
      OperatorModel fresh = decision_operator(p);
      fresh.begin_condition(3, true);
      EXPECT_NE(fresh.risk(3), a.risk(3));
    }
  }
}

TEST(DecisionOperator, TrustLowersThePerceivedRiskAndRaisesTheSpeed) {
  OperatorParams p;
  p.trust0 = 0.0;
  OperatorModel none = decision_operator(p);
  p.trust0 = 1.0;
  OperatorModel trusting = decision_operator(p);
  none.begin_condition(2, true);
  trusting.begin_condition(2, true);
  EXPECT_GT(trusting.optimal_speed(0.08, 0.03, 0.02, 0.003, 0.3),
            none.optimal_speed(0.08, 0.03, 0.02, 0.003, 0.3));
}

TEST(DecisionOperator, ReachesTheGoalWithinTheDeviceSpeedLimit) {
  OperatorParams p = quiet_operator();
  p.steer = 1.0;
  p.speed = 5.0;  // would go very fast; the stylus range x gain caps it
  OperatorModel op = decision_operator(p);
  op.begin_condition(1, false);
  const Outcome out = reach(op, 0.3, 4);
  ASSERT_GT(out.time, 0.0);
  EXPECT_LT(out.error, 0.01);
  EXPECT_GT(op.mean_speed(), 0.0);
  EXPECT_LE(op.mean_speed(), p.gain * std::max(p.stylus_x, p.stylus_z) + 1e-9);
  // Same seed, same trial.
  OperatorModel again = decision_operator(p);
  again.begin_condition(1, false);
  const Outcome twice = reach(again, 0.3, 4);
  EXPECT_DOUBLE_EQ(twice.time, out.time);
}

TEST(DecisionOperator, ARisingAidCueStopsTheSubmovement) {
  OperatorParams q = quiet_operator();
  q.delay_estimate = 0.3;  // so the wait after the stop lasts
  OperatorModel op = decision_operator(q);
  op.begin_condition(2, true);
  op.start_trial(goal(), 5);
  Percept p;
  p.wMe = start();
  model::Vector6 tw;
  Eigen::Vector3d stylus;
  double t = 0.0;
  for (; t < 0.2; t += kDt) ASSERT_EQ(op.command(t, p, true, tw, stylus), Status::kOk);
  ASSERT_STREQ(op.phase(), "move");
  p.r_max = 2.0;
  p.r_cue = 2.0;  // the cue noticed
  ASSERT_EQ(op.command(t, p, true, tw, stylus), Status::kOk);
  EXPECT_STREQ(op.phase(), "wait");
  EXPECT_DOUBLE_EQ(tw.head<3>().norm(), 0.0);
  // The fixed-speed model ignores the cue.
  OperatorModel fixed(q, ApproachPlan{}, aid::FeedbackParams{}, kDt);
  fixed.start_trial(goal(), 5);
  p.r_cue = 0.0;
  p.r_max = 0.0;
  for (t = 0.0; t < 0.2; t += kDt) fixed.command(t, p, true, tw, stylus);
  p.r_cue = 2.0;
  fixed.command(t, p, true, tw, stylus);
  EXPECT_STREQ(fixed.phase(), "move");
}

TEST(DecisionOperator, DecisionParametersAreValidatedAndDroppedForFixedSpeed) {
  OperatorParams p;
  p.depth_ratio = 0.5;
  p.trust_up = 0.0;
  const std::string all = p.validate().to_string();
  EXPECT_NE(all.find("depth_ratio"), std::string::npos) << all;
  EXPECT_NE(all.find("trust_up"), std::string::npos) << all;
  const OperatorPopulation pop =
      load_population(skinaid::testing::calib("operators/population.yaml"));
  const OperatorPopulation fixed = without_decision_params(pop);
  const auto& names = decision_param_names();
  EXPECT_LT(fixed.params.size(), pop.params.size());
  for (const auto& [name, d] : fixed.params)
    EXPECT_EQ(std::find(names.begin(), names.end(), name), names.end()) << name;
  // Every shipped parameter names its source.
  for (const auto& [name, d] : pop.params) EXPECT_FALSE(d.source.empty()) << name;
}

TEST(DecisionOperator, CommandAllocatesNothingInTheFridgeScene) {
  // The deciding operator in the fridge scene (clearances from the geometry, both cameras),
  // through cues and a collision: command() never allocates.
  const Scene scene = load_scene(std::string(SKINAID_SOURCE_DIR) + "/scenes/fridge/scene.yaml");
  const SceneGeometry geometry(scene);
  const SceneObject* target = scene.target(3);
  ASSERT_NE(target, nullptr);
  OperatorPerception perception;
  perception.geometry = &geometry;
  ASSERT_TRUE(scene.cameras.count("behind_user"));
  perception.wMc_scene = scene.cameras.at("behind_user");
  perception.has_scene_camera = true;
  OperatorModel op = decision_operator(OperatorParams{});
  op.set_perception(perception);
  op.set_target_object(scene.find(target->id));
  op.begin_condition(2, true);
  op.start_trial(target->wMpregrasp, 9);
  Percept p;
  // Start 0.3 m back along the approach axis.
  p.wMe = target->wMpregrasp;
  p.wMe.translation() -= 0.3 * target->wMpregrasp.linear().col(0);
  model::Vector6 tw;
  Eigen::Vector3d stylus;
  std::size_t allocations = 0;
  int moves = 0;
  {
    skinaid::testing::AllocCounter counter;
    for (int k = 0; k < 1500; ++k) {
      const double t = k * kDt;
      p.r_cue = (k / 100) % 2 == 1 ? 1.5 : 0.0;
      p.r_max = p.r_cue;
      if (k == 900) p.collisions = 1;
      if (op.command(t, p, true, tw, stylus) != Status::kOk) break;
      moves += tw.head<3>().norm() > 0.0 ? 1 : 0;
      p.wMe.translation() += p.wMe.linear() * tw.head<3>() * kDt;  // an ideal tip
    }
    allocations = counter.count();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_GT(moves, 0);
  EXPECT_GT(op.submovements(), 1);
}
