#define SKINAID_DEFINE_ALLOC_COUNTER
#include "skinaid/aid/controller.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include "skinaid/model/kinematics.hpp"
#include "skinaid/model/urdf_loader.hpp"
#include "skinaid/skin/layout_io.hpp"
#include "support/aid_fixtures.hpp"
#include "support/alloc_counter.hpp"

using namespace skinaid;
using namespace skinaid::aid;
using skinaid::testing::calib;

namespace {

struct Rig {
  model::RobotConfig robot = model::load_robot_config(calib("robots/asibot5.yaml"));
  model::Model model = model::load_urdf_file(robot.urdf, robot.chain);
  skin::SkinLayout layout;
  AidParams params;
  std::unique_ptr<AidController> aid;
  Eigen::VectorXd q = (Eigen::VectorXd(5) << 0.0, 0.6, 1.2, -0.25, 0.0).finished();
  Eigen::VectorXd taxels, prox;

  explicit Rig(const char* exp = "exp1", LimiterMode mode = LimiterMode::kGlobal, bool ttc = false,
               double alpha = 0.0) {
    layout = skin::load_layout(calib(std::string("skins/asibot5-") + exp + ".yaml"));
    params = load_aid_params(calib(std::string("aid/paper-") + exp + ".yaml"));
    params.limiter.mode = mode;
    params.ttc.enabled = ttc;
    params.ratio.alpha = alpha;
    aid = std::make_unique<AidController>(model, robot, layout, params, calib("sensors"));
    taxels = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(aid->taxel_count()));
    prox = background();
  }
  // Every proximity sensor reading "nothing in range".
  Eigen::VectorXd background() const {
    Eigen::VectorXd p(static_cast<Eigen::Index>(aid->proximity_count()));
    int j = 0;
    for (const auto& l : layout.links) {
      for (const auto& s : l.proximity) {
        p[j++] = skin::response_model_for_type(s.type, calib("sensors")).far_signal();
      }
    }
    return p;
  }
  int prox_index(const std::string& id) const {
    const auto& n = aid->proximity_names();
    return static_cast<int>(std::find(n.begin(), n.end(), id) - n.begin());
  }
  double near_signal(const std::string& id) const {
    for (const auto& l : layout.links) {
      for (const auto& s : l.proximity) {
        if (s.id == id)
          return skin::response_model_for_type(s.type, calib("sensors")).signal_at_min();
      }
    }
    return 0.0;
  }
  // Rebuild the controller after changing params.
  void rebuild() {
    aid = std::make_unique<AidController>(model, robot, layout, params, calib("sensors"));
  }
  // Joint velocities moving virtual sensor k of layout link li along +d_k at `speed` [m/s].
  Eigen::VectorXd towards(int li, int k, double speed) const {
    const auto& v =
        layout.links[static_cast<std::size_t>(li)].virtual_sensors[static_cast<std::size_t>(k)];
    return towards_point(li, v.position, v.direction, speed);
  }
  // Joint velocities moving a point of layout link li along `dir` (link frame) at `speed`.
  Eigen::VectorXd towards_point(int li, const Eigen::Vector3d& pos, const Eigen::Vector3d& dir,
                                double speed) const {
    model::Data d(model);
    model::forward_kinematics(model, d, q);
    const int ml = model.link_index(layout.links[static_cast<std::size_t>(li)].link);
    model::Matrix6X J(6, model.nq());
    model::point_jacobian(model, d, ml, pos, J);
    const Eigen::Vector3d db = d.bMl[static_cast<std::size_t>(ml)].linear() * dir.normalized();
    const Eigen::VectorXd g = J.topRows<3>().transpose() * db;
    return speed * g / (J.topRows<3>() * g).dot(db);
  }
};

}  // namespace

TEST(AidController, FreeSpacePassesTheOperatorThroughBitIdentically) {
  Rig rig;
  AidResult r = rig.aid->make_result();
  model::Vector6 tw;
  tw << 0.05, 0, -0.03, 0, 0.1, 0.05;  // the paper's x, z, pitch, yaw command
  AidInput in{rig.q, tw, rig.taxels, rig.prox};
  ASSERT_EQ(rig.aid->step(in, r), Status::kOk);
  EXPECT_FALSE(r.assisted);
  EXPECT_LE(r.r_max, 1.0);
  EXPECT_EQ(std::memcmp(r.qdot_out.data(), r.qdot_cmd.data(), sizeof(double) * 5), 0);
  EXPECT_GT(r.qdot_cmd.norm(), 0.01);
  EXPECT_EQ(r.force.prox.norm(), 0.0);
  EXPECT_FALSE(r.cue.proximity_tone);
}

TEST(AidController, TowardsALearnedObstacleIsSlowedByExactlyRmaxAwayIsNot) {
  Rig rig;
  rig.aid->set_learning(false);
  WeightSet w = rig.aid->weights("test");
  w.links[2].w(0, 0) = 1.0;  // link3: sensor p0 learned to predict a collision at v0
  rig.aid->set_weights(w);
  rig.prox[rig.prox_index("link3_p0")] = rig.near_signal("link3_p0");  // p = 1
  const Eigen::VectorXd toward = rig.towards(2, 0, 0.05);
  AidResult r = rig.aid->make_result();
  AidInput in{rig.q, model::Vector6::Zero(), rig.taxels, rig.prox};
  in.joint_command = &toward;
  ASSERT_EQ(rig.aid->step(in, r), Status::kOk);
  const double expected = rig.params.ratio.beta * 0.05 * (rig.params.ratio.epsilon_k + 1.0);
  EXPECT_NEAR(r.r_max, expected, 1e-9);
  EXPECT_EQ(r.limiting_link, 2);
  EXPECT_EQ(r.limiting_sensor, 0);
  EXPECT_EQ(rig.aid->sensor_name(r.limiting_link, r.limiting_sensor), "link3_v0");
  EXPECT_TRUE(r.assisted);
  for (int i = 0; i < 5; ++i) EXPECT_DOUBLE_EQ(r.qdot_out[i], toward[i] / r.r_max);
  EXPECT_NEAR(r.qdot_out.normalized().dot(toward.normalized()), 1.0, 1e-12);  // direction kept
  EXPECT_TRUE(r.cue.proximity_tone);
  // Moving away from it: proj < 0, never slowed.
  const Eigen::VectorXd away = -toward;
  in.joint_command = &away;
  ASSERT_EQ(rig.aid->step(in, r), Status::kOk);
  EXPECT_FALSE(r.assisted);
  EXPECT_EQ(std::memcmp(r.qdot_out.data(), away.data(), sizeof(double) * 5), 0);
}

TEST(AidController, LearnsFromCollisionsOnlyWhileEnabled) {
  Rig rig;
  const auto& link3 = rig.layout.links[2];
  rig.prox[rig.prox_index("link3_p0")] = rig.near_signal("link3_p0");
  // A collision on the taxels fed to virtual sensor 0 of link3.
  const auto targets = skin::closest_virtual(link3);
  int offset = 0;
  for (int l = 0; l < 2; ++l)
    offset += static_cast<int>(rig.layout.links[static_cast<std::size_t>(l)].taxels.size());
  int hit = 0;
  for (std::size_t i = 0; i < targets.size(); ++i) {
    if (targets[i] == 0) {
      rig.taxels[offset + static_cast<int>(i)] = 20.0;
      ++hit;
    }
  }
  ASSERT_GT(hit, 0);
  AidResult r = rig.aid->make_result();
  const model::Vector6 tw = model::Vector6::Zero();
  AidInput in{rig.q, tw, rig.taxels, rig.prox};
  rig.aid->set_learning(false);
  for (int i = 0; i < 50; ++i) rig.aid->step(in, r);
  EXPECT_EQ(rig.aid->network(2).weights().norm(), 0.0);  // frozen: nothing learned
  EXPECT_TRUE(r.collision);
  rig.aid->set_learning(true);
  for (int i = 0; i < 50; ++i) rig.aid->step(in, r);
  EXPECT_GT(rig.aid->network(2).weight(0, 0), 0.01);
  for (int l : {0, 1, 3, 4}) EXPECT_EQ(rig.aid->network(l).weights().norm(), 0.0) << l;
  // Only the active sensor's column learned.
  const Eigen::MatrixXd W = rig.aid->network(2).weights();
  EXPECT_EQ(W.rightCols(W.cols() - 1).norm(), 0.0);
}

TEST(AidController, NonFiniteInputsStopSafely) {
  Rig rig;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  model::Vector6 tw;
  tw << 0.05, 0, 0, 0, 0, 0;
  AidResult r = rig.aid->make_result();
  for (int which = 0; which < 5; ++which) {
    Eigen::VectorXd q = rig.q, taxels = rig.taxels, prox = rig.prox;
    model::Vector6 t = tw;
    Eigen::Vector3d dP = Eigen::Vector3d::Zero();
    if (which == 0) q[2] = nan;
    if (which == 1) t[0] = std::numeric_limits<double>::infinity();
    if (which == 2) taxels[7] = nan;
    if (which == 3) prox[3] = nan;
    if (which == 4) dP[1] = nan;
    AidInput in{q, t, taxels, prox, dP};
    r.qdot_out.setConstant(1.0);
    EXPECT_EQ(rig.aid->step(in, r), Status::kNonFinite) << which;
    EXPECT_TRUE(r.stopped);
    EXPECT_EQ(r.qdot_out.norm(), 0.0) << which;
  }
  Eigen::VectorXd short_prox(3);
  AidInput bad{rig.q, tw, rig.taxels, short_prox};
  EXPECT_EQ(rig.aid->step(bad, r), Status::kSizeMismatch);
  EXPECT_EQ(r.qdot_out.norm(), 0.0);
  // After a stop, good input runs normally again.
  AidInput good{rig.q, tw, rig.taxels, rig.prox};
  EXPECT_EQ(rig.aid->step(good, r), Status::kOk);
  EXPECT_FALSE(r.stopped);
  EXPECT_GT(r.qdot_out.norm(), 0.0);
}

TEST(AidController, NonFiniteRatioStopsTheArm) {
  // Finite inputs whose ratio is not: a taxel force so large that c = taxel_scale * force
  // overflows to +inf, so o_k = inf, e_k = 0 and r_k = (alpha + beta proj) / 0 (NaN where
  // proj = 0, inf where closing). The controller must stop, not skip it or divide by inf.
  for (LimiterMode mode : {LimiterMode::kGlobal, LimiterMode::kPerLink}) {
    Rig rig("exp1", mode);
    rig.aid->set_learning(false);
    const auto targets = skin::closest_virtual(rig.layout.links[2]);
    int offset = 0;
    for (int l = 0; l < 2; ++l)
      offset += static_cast<int>(rig.layout.links[static_cast<std::size_t>(l)].taxels.size());
    const auto hit = std::find(targets.begin(), targets.end(), 0) - targets.begin();
    rig.taxels[offset + static_cast<int>(hit)] = 1e305;  // finite, passes the input check
    ASSERT_TRUE(rig.taxels.allFinite());
    for (double speed : {0.0, 0.05}) {
      const Eigen::VectorXd cmd = rig.towards(2, 0, speed);
      AidResult r = rig.aid->make_result();
      AidInput in{rig.q, model::Vector6::Zero(), rig.taxels, rig.prox};
      in.joint_command = &cmd;
      r.qdot_out.setConstant(1.0);
      EXPECT_EQ(rig.aid->step(in, r), Status::kNonFinite) << to_string(mode) << " " << speed;
      EXPECT_TRUE(r.stopped) << to_string(mode) << " " << speed;
      EXPECT_EQ(r.qdot_out.norm(), 0.0) << to_string(mode) << " " << speed;
    }
  }
}

TEST(AidController, PerLinkModeLeavesDistalJointsAlone) {
  Rig rig("exp1", LimiterMode::kPerLink);
  rig.aid->set_learning(false);
  WeightSet w = rig.aid->weights("test");
  w.links[1].w(0, 0) = 1.0;  // upper arm (link2), moved by joint1 and joint2 only
  rig.aid->set_weights(w);
  rig.prox[rig.prox_index("link2_p0")] = rig.near_signal("link2_p0");
  const Eigen::VectorXd toward = rig.towards(1, 0, 0.05);
  Eigen::VectorXd cmd = toward;
  cmd.tail(3) << 0.2, -0.1, 0.3;  // distal joints also commanded
  AidResult r = rig.aid->make_result();
  AidInput in{rig.q, model::Vector6::Zero(), rig.taxels, rig.prox};
  in.joint_command = &cmd;
  ASSERT_EQ(rig.aid->step(in, r), Status::kOk);
  ASSERT_GT(r.link_r_max[1], 1.0);
  EXPECT_EQ(r.limiting_link, 1);
  EXPECT_DOUBLE_EQ(r.qdot_out[0], cmd[0] / r.link_r_max[1]);
  EXPECT_DOUBLE_EQ(r.qdot_out[1], cmd[1] / r.link_r_max[1]);
  for (int i = 2; i < 5; ++i) EXPECT_EQ(r.qdot_out[i], cmd[i]) << i;
}

TEST(AidController, TtcExtensionNeverSlowsMotionAway) {
  // With alpha_proj > 0, Algorithm 1 slows every motion near a learned obstacle, away too;
  // extension B does not slow motion away.
  for (bool ttc : {false, true}) {
    Rig rig("exp1", LimiterMode::kGlobal, ttc, 10.0);
    rig.aid->set_learning(false);
    WeightSet w = rig.aid->weights("test");
    w.links[2].w(0, 0) = 1.0;
    rig.aid->set_weights(w);
    rig.prox[rig.prox_index("link3_p0")] = 1.0;  // GP2D120 at 1.0 V: about 13 cm
    const Eigen::VectorXd away = -rig.towards(2, 0, 0.05);
    AidResult r = rig.aid->make_result();
    AidInput in{rig.q, model::Vector6::Zero(), rig.taxels, rig.prox};
    in.joint_command = &away;
    ASSERT_EQ(rig.aid->step(in, r), Status::kOk);
    EXPECT_EQ(r.assisted, !ttc) << "ttc " << ttc << " r_max " << r.r_max;
    const Eigen::VectorXd toward = rig.towards(2, 0, 0.05);
    in.joint_command = &toward;
    ASSERT_EQ(rig.aid->step(in, r), Status::kOk);
    EXPECT_TRUE(r.assisted);
    // Normalised input of 1.0 V; about 13 cm at 5 cm/s gives TTC ~2.6 s > tau_ref = 0.5 s, so
    // extension B keeps Algorithm 1's value for this closing motion.
    const auto gp = skin::response_model_for_type("GP2D120", calib("sensors"));
    const double p = (1.0 - gp.far_signal()) / (gp.signal_at_min() - gp.far_signal());
    const double alg1 = (10.0 + rig.params.ratio.beta * 0.05) * (rig.params.ratio.epsilon_k + p);
    EXPECT_NEAR(r.r_max, alg1, 1e-9) << "ttc " << ttc;
  }
}

TEST(AidController, WeightSetsSwitchAndForeignLayoutsAreRefused) {
  Rig rig;
  WeightSet a = rig.aid->weights("fridge");
  a.links[0].w(1, 1) = 0.4;
  rig.aid->set_weights(a);
  EXPECT_DOUBLE_EQ(rig.aid->network(0).weight(1, 1), 0.4);
  rig.aid->reset_weights();
  EXPECT_EQ(rig.aid->network(0).weight(1, 1), 0.0);
  Rig other("exp2");
  try {
    other.aid->set_weights(a);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("was learned on layout 'asibot5-exp1'"));
  }
}

TEST(AidController, WeightFilesAboveTheAidsCapAreRefused) {
  Rig rig;  // paper-exp1: learning.w_max = 1
  ASSERT_EQ(rig.params.learning.w_max, 1.0);
  WeightSet w = rig.aid->weights("fridge");
  w.learning.w_max = std::numeric_limits<double>::infinity();  // written by an uncapped run
  w.links[2].w(0, 0) = 3.5;
  const std::string path = ::testing::TempDir() + "/aid_cap.weights.yaml";
  save_weight_set(w, path);
  const WeightSet loaded = load_weight_set(path);  // the robot station's path: load, then set
  try {
    rig.aid->set_weights(loaded);
    FAIL() << "a weight of 3.5 above w_max = 1 was accepted";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr(path + ":"));
    EXPECT_THAT(e.what(), ::testing::HasSubstr("link 'link3': weight [0, 0] (virtual 'link3_v0' "
                                               "<- proximity 'link3_p0') = 3.5 exceeds the "
                                               "aid's weight cap learning.w_max = 1"));
  }
  EXPECT_EQ(rig.aid->network(2).weight(0, 0), 0.0);  // nothing applied
  w.links[2].w(0, 0) = 1.0;                          // at the cap: fine
  EXPECT_NO_THROW(rig.aid->set_weights(w));
  EXPECT_EQ(rig.aid->network(2).weight(0, 0), 1.0);
}

TEST(AidController, SsmIsOffByDefaultAndReportsNoClamp) {
  Rig rig;
  ASSERT_FALSE(rig.params.ssm.enabled);
  rig.prox[rig.prox_index("link3_p0")] = rig.near_signal("link3_p0");  // touching distance
  const Eigen::VectorXd toward = rig.towards(2, 0, 0.005);
  AidResult r = rig.aid->make_result();
  AidInput in{rig.q, model::Vector6::Zero(), rig.taxels, rig.prox};
  in.joint_command = &toward;
  ASSERT_EQ(rig.aid->step(in, r), Status::kOk);
  EXPECT_EQ(r.ssm.scale, 1.0);
  EXPECT_EQ(r.ssm.link, -1);
  EXPECT_EQ(r.clamp, Clamp::kNone);
  EXPECT_EQ(r.limiter_scale, 1.0);
  EXPECT_EQ(r.qdot_out, r.qdot_cmd);
}

TEST(AidController, SsmScalesTheLimitedVelocityTowardASensedObstacleAndKeepsItsDirection) {
  Rig rig;
  rig.params.ssm.enabled = true;
  rig.params.ssm.sensor_period = 0.02;
  rig.params.ssm.loop_period = 0.02;
  rig.params.ssm.latency = 0.01;
  rig.params.ssm.stop_deceleration = 1.0;
  rig.params.ssm.uncertainty = 0.02;
  rig.rebuild();
  rig.aid->set_learning(false);
  const auto& link3 = rig.layout.links[2];
  const auto& p0 = link3.proximity[0];
  ASSERT_EQ(p0.id, "link3_p0");
  const auto gp = skin::response_model_for_type(p0.type, calib("sensors"));
  rig.prox[rig.prox_index("link3_p0")] = gp.signal(0.06);
  const Eigen::VectorXd cmd = rig.towards_point(2, p0.position, p0.direction, 0.8);
  AidResult r = rig.aid->make_result();
  AidInput in{rig.q, model::Vector6::Zero(), rig.taxels, rig.prox};
  in.joint_command = &cmd;
  ASSERT_EQ(rig.aid->step(in, r), Status::kOk);
  const double T = 0.05, a = 1.0, room = 0.06 - 0.02;
  const double allowed = a * (-T + std::sqrt(T * T + 2.0 * room / a));  // about 0.237 m/s
  const double toward = 0.8 * r.limiter_scale;                          // after the learned limiter
  ASSERT_GT(toward, allowed);
  EXPECT_EQ(r.ssm.link, 2);
  EXPECT_EQ(r.ssm.sensor, 0);
  EXPECT_FALSE(r.ssm.contact);
  EXPECT_NEAR(r.ssm.distance, 0.06, 1e-9);
  EXPECT_NEAR(r.ssm.allowed, allowed, 1e-9);
  EXPECT_NEAR(r.ssm.toward, toward, 1e-9);
  EXPECT_NEAR(r.ssm.scale, allowed / toward, 1e-9);
  EXPECT_TRUE(static_cast<int>(r.clamp) & static_cast<int>(Clamp::kSsm));
  for (int i = 0; i < 5; ++i) {
    EXPECT_NEAR(r.qdot_out[i], cmd[i] * r.limiter_scale * r.ssm.scale, 1e-12) << i;
    EXPECT_LE(std::abs(r.qdot_out[i]), std::abs(cmd[i])) << i;
  }
  EXPECT_NEAR(r.qdot_out.normalized().dot(cmd.normalized()), 1.0, 1e-12);
  // The next tick, with the same (stale) reading, subtracts the motion it let through.
  ASSERT_EQ(rig.aid->step(in, r), Status::kOk);
  EXPECT_NEAR(r.ssm.distance, 0.06 - allowed * in.dt, 1e-9);
  EXPECT_LT(r.ssm.allowed, allowed);
  // Moving away from it is not limited by it.
  const Eigen::VectorXd away = -cmd;
  in.joint_command = &away;
  ASSERT_EQ(rig.aid->step(in, r), Status::kOk);
  EXPECT_FALSE(r.ssm.link == 2 && r.ssm.sensor == 0)
      << rig.aid->proximity_names()[static_cast<std::size_t>(r.ssm.sensor)];
  // Only a sensor reading its background can still bind: GP2D120's floor (0.30 V) is also its
  // 40 cm value, so "nothing" cannot be told from "something at 0.40 m" and counts as that.
  if (r.ssm.link >= 0) {
    EXPECT_GE(r.ssm.distance, 0.40 - 1e-9) << "link " << r.ssm.link;
  }
}

TEST(AidController, SsmStopsMotionIntoATouchingTaxel) {
  Rig rig;
  rig.params.ssm.enabled = true;
  rig.rebuild();
  rig.aid->set_learning(false);
  const auto& link3 = rig.layout.links[2];
  int offset = 0;
  for (int l = 0; l < 2; ++l)
    offset += static_cast<int>(rig.layout.links[static_cast<std::size_t>(l)].taxels.size());
  const auto& t = link3.taxels[0];
  rig.taxels[offset] = 1.0;  // c = 20000 / N * 1 N, far above the threshold
  const Eigen::VectorXd into = rig.towards_point(2, t.position, t.normal, 0.01);
  AidResult r = rig.aid->make_result();
  AidInput in{rig.q, model::Vector6::Zero(), rig.taxels, rig.prox};
  in.joint_command = &into;
  ASSERT_EQ(rig.aid->step(in, r), Status::kOk);
  EXPECT_EQ(r.ssm.scale, 0.0);
  EXPECT_TRUE(r.ssm.contact);
  EXPECT_EQ(r.ssm.link, 2);
  EXPECT_EQ(r.qdot_out.norm(), 0.0);
  EXPECT_FALSE(r.stopped);  // a clamp, not a fault
}

TEST(AidController, ClampColumnsSayWhichClampActed) {
  EXPECT_STREQ(to_string(Clamp::kNone), "none");
  EXPECT_STREQ(to_string(Clamp::kLearned), "learned");
  EXPECT_STREQ(to_string(Clamp::kSsm), "ssm");
  EXPECT_STREQ(to_string(Clamp::kBoth), "both");
  Rig rig;
  rig.aid->set_learning(false);
  WeightSet w = rig.aid->weights("test");
  w.links[2].w(0, 0) = 1.0;
  rig.aid->set_weights(w);
  rig.prox[rig.prox_index("link3_p0")] = rig.near_signal("link3_p0");
  const Eigen::VectorXd toward = rig.towards(2, 0, 0.05);
  AidResult r = rig.aid->make_result();
  AidInput in{rig.q, model::Vector6::Zero(), rig.taxels, rig.prox};
  in.joint_command = &toward;
  ASSERT_EQ(rig.aid->step(in, r), Status::kOk);
  EXPECT_EQ(r.clamp, Clamp::kLearned);
  EXPECT_DOUBLE_EQ(r.limiter_scale, 1.0 / r.r_max);
  rig.params.ssm.enabled = true;
  rig.rebuild();
  rig.aid->set_learning(false);
  rig.aid->set_weights(w);
  ASSERT_EQ(rig.aid->step(in, r), Status::kOk);
  EXPECT_EQ(r.clamp, Clamp::kBoth);  // near saturation reads as touching: the envelope stops it
  EXPECT_EQ(r.ssm.scale, 0.0);
  EXPECT_EQ(r.qdot_out.norm(), 0.0);
}

TEST(AidController, StepDoesNotAllocate) {
  for (int variant = 0; variant < 3; ++variant) {
    const bool ttc = variant == 1;
    const bool ssm = variant == 2;
    Rig rig("exp2", LimiterMode::kGlobal, ttc);
    if (ssm) {
      rig.params.ssm.enabled = true;
      rig.rebuild();
    }
    std::mt19937 rng(8);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    AidResult r = rig.aid->make_result();
    model::Vector6 tw;
    tw << 0.05, 0, -0.03, 0, 0.1, 0.05;
    std::vector<Eigen::VectorXd> taxels(10, rig.taxels), prox(10, rig.prox);
    for (int s = 0; s < 10; ++s) {
      for (Eigen::Index i = 0; i < taxels[static_cast<std::size_t>(s)].size(); ++i) {
        taxels[static_cast<std::size_t>(s)][i] = u(rng) < 0.05 ? 20 * u(rng) : 0.0;
      }
      for (Eigen::Index j = 0; j < prox[static_cast<std::size_t>(s)].size(); ++j) {
        prox[static_cast<std::size_t>(s)][j] = 256 + 40000 * u(rng) * (u(rng) < 0.3);
      }
    }
    const Eigen::Vector3d dP(0.01, 0.0, -0.02);
    skinaid::testing::AllocCounter counter;
    int ssm_bound = 0;
    for (int i = 0; i < 200; ++i) {
      AidInput in{rig.q, tw, taxels[static_cast<std::size_t>(i % 10)],
                  prox[static_cast<std::size_t>(i % 10)], dP};
      rig.aid->step(in, r);
      if (r.ssm.scale < 1.0) ++ssm_bound;
    }
    EXPECT_EQ(counter.count(), 0u) << "ttc " << ttc << " ssm " << ssm;
    if (ssm) {
      EXPECT_GT(ssm_bound, 0);  // the envelope bound: its full path ran, not only early exits
    }
  }
}
