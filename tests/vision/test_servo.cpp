// The pose-based visual servo (servo.hpp) on the simulated arm through AidedRobot: the hand
// camera sees the tag on can 3 and the servo brings the gripper to the can's pre-grasp pose
// while every command passes through the adaptive aid.
#include "skinaid/vision/servo.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "skinaid/aid/weight_set.hpp"
#include "skinaid/arm/aided_robot.hpp"
#include "skinaid/arm/simulated_arm.hpp"
#include "skinaid/arm/skin_source.hpp"
#include "skinaid/arm/visp_eigen.hpp"
#include "skinaid/model/kinematics.hpp"
#include "skinaid/model/urdf_loader.hpp"
#include "skinaid/sim/sensors.hpp"
#include "skinaid/skin/layout_io.hpp"
#include "skinaid/vision/camera_sim.hpp"
#include "support/aid_fixtures.hpp"
#include "support/sim_skin.hpp"

using namespace skinaid;
using skinaid::testing::calib;
using skinaid::testing::SimSkin;

namespace {

// Tip-frame twist towards a goal pose (proportional, position and orientation).
vpColVector towards(const Eigen::Isometry3d& wMe, const Eigen::Isometry3d& wMgoal, double k) {
  const Eigen::Vector3d et = wMe.linear().transpose() * (wMgoal.translation() - wMe.translation());
  const Eigen::AngleAxisd er(wMe.linear().transpose() * wMgoal.linear());
  vpColVector v(6);
  for (int i = 0; i < 3; ++i) {
    v[static_cast<unsigned int>(i)] = k * et[i];
    v[static_cast<unsigned int>(i + 3)] = k * er.angle() * er.axis()[i];
  }
  return v;
}

struct ServoRun {
  double position_error = 0.0, rotation_error = 0.0;  // [m], [rad] at the end
  int frames = 0, lost = 0, ticks = 0, assisted = 0;
  double r_max = 0.0;        // largest proximity ratio during the servo
  double progress_1s = 0.0;  // distance covered towards the goal in the first second [m]
};

// From a standoff 15 cm back from can 3's pre-grasp pose (reached by a plain proportional
// approach, no aid), the servo drives the arm through AidedRobot. `weights` (when not null)
// are loaded into the aid first, learning off.
ServoRun run_servo(const aid::WeightSet* weights, int max_ticks) {
  ServoRun out;
  const sim::Scene scene =
      sim::load_scene(std::string(SKINAID_SOURCE_DIR) + "/scenes/fridge/scene.yaml");
  const sim::SceneGeometry geo(scene);
  const model::RobotConfig rc = model::robot_config_from(calib("robots/asibot5.yaml"));
  const model::Model m = model::load_urdf_file(rc.urdf, rc.chain);
  const skin::SkinLayout layout = skin::load_layout(calib("skins/asibot5-exp1.yaml"));
  const aid::AidParams ap = aid::load_aid_params(calib("aid/paper-exp1.yaml"));
  sim::SensorSimParams sp;
  sp.noise = false;
  sim::SkinSimulator skin_sim(m, layout, geo, calib("sensors"), sp);
  SimSkin skin(m, skin_sim);
  aid::AidController ctl(m, rc, layout, ap, calib("sensors"));
  ctl.set_learning(false);
  if (weights) ctl.set_weights(*weights);
  arm::SimulatedArm robot(m, rc);
  robot.setRobotState(vpRobot::STATE_VELOCITY_CONTROL);
  arm::AidedRobot aided(robot, ctl, skin, rc.inverse);
  const double dt = 0.01;
  EXPECT_EQ(aided.set_dt(dt), Status::kOk);
  // The hand camera: 15 cm behind the tip, 2 cm above, looking along the approach (tip x).
  Eigen::Isometry3d eMc = Eigen::Isometry3d::Identity();
  eMc.linear().col(0) = -Eigen::Vector3d::UnitY();
  eMc.linear().col(1) = -Eigen::Vector3d::UnitZ();
  eMc.linear().col(2) = Eigen::Vector3d::UnitX();
  eMc.translation() = Eigen::Vector3d(-0.15, 0.0, 0.02);
  aided.set_eMc(arm::to_visp_pose(eMc));
  std::vector<vision::PlacedTag> tags;
  for (const auto& o : scene.objects)
    if (o.target_id >= 1) tags.push_back(vision::tag_on_can(o, o.target_id, 0.03));
  const sim::SceneObject* can = scene.target(3);
  const vision::PlacedTag* tag = nullptr;
  for (const auto& t : tags)
    if (t.id == 3) tag = &t;
  if (!can || !tag) {
    ADD_FAILURE() << "no can 3 or its tag";
    return out;
  }
  const Eigen::Isometry3d wMgoal = can->wMpregrasp;  // tcp at the goal
  // The camera at 320 x 240 (hand_rgb read out at every second pixel).
  const vpCameraParameters full =
      vision::load_visp_camera(calib("cameras/hand-rgb.xml"), "hand_rgb", 640, 480);
  const vpCameraParameters cam(full.get_px() / 2, full.get_py() / 2,
                               (full.get_u0() + 0.5) / 2 - 0.5, (full.get_v0() + 0.5) / 2 - 0.5);
  vision::ImageSimParams ip;
  ip.width = 320;
  ip.height = 240;
  vision::ImageSimulator imager(geo, cam, ip, tags);
  vision::TagDetectorParams dp;
  dp.sizes[3] = 0.03;
  dp.quad_decimate = 1.0f;
  vision::TagDetector detector(dp);
  vision::ServoParams servo_p;
  servo_p.target_id = 3;
  servo_p.cdMt = (wMgoal * eMc).inverse() * tag->wMt;
  vision::TagServo servo(servo_p);

  Eigen::Isometry3d standoff = wMgoal;
  standoff.translation() += -0.15 * wMgoal.linear().col(0) + Eigen::Vector3d(0, 0, 0.03);
  Eigen::VectorXd rest(5);
  rest << 0, -0.84, 2.5, -0.09, 0;
  EXPECT_EQ(robot.set_q(rest), Status::kOk);
  for (int k = 0; k < 1500; ++k) {
    robot.setVelocity(vpRobot::END_EFFECTOR_FRAME, towards(scene.wMb * robot.bMe(), standoff, 1.5));
    robot.step(dt);
  }
  const double start = ((scene.wMb * robot.bMe()).translation() - wMgoal.translation()).norm();
  EXPECT_LT(((scene.wMb * robot.bMe()).translation() - standoff.translation()).norm(), 0.03)
      << "the arm did not reach the standoff";

  // The servo: camera at 20 Hz, commands held in between, all through the aid.
  vpColVector v(6, 0.0);
  std::vector<vision::TagObservation> seen;
  for (int k = 0; k < max_ticks; ++k, ++out.ticks) {
    if (k % 5 == 0) {
      const Eigen::Isometry3d wMc = scene.wMb * robot.bMe() * eMc;
      EXPECT_EQ(detector.detect(imager.render(wMc), cam, seen), Status::kOk);
      ++out.frames;
      if (servo.update(seen, v) != Status::kOk) ++out.lost;
      if (servo.translation_error() < 0.002 && servo.rotation_error() < 0.01) break;
    }
    aided.setVelocity(vpRobot::CAMERA_FRAME, v);
    out.assisted += aided.last_result().assisted ? 1 : 0;
    out.r_max = std::max(out.r_max, aided.last_result().r_max);
    robot.step(dt);
    if (k == 99)
      out.progress_1s =
          start - ((scene.wMb * robot.bMe()).translation() - wMgoal.translation()).norm();
  }
  const Eigen::Isometry3d wMe = scene.wMb * robot.bMe();
  out.position_error = (wMe.translation() - wMgoal.translation()).norm();
  out.rotation_error = Eigen::AngleAxisd(wMe.linear().transpose() * wMgoal.linear()).angle();
  return out;
}

}  // namespace

TEST(TagServo, BringsTheGripperToThePreGraspPoseThroughTheAid) {
  const ServoRun r = run_servo(nullptr, 1500);
  std::printf(
      "servo: %d frames (%d without the target), %d ticks, final error %.1f mm, %.2f deg, "
      "%d assisted ticks\n",
      r.frames, r.lost, r.ticks, 1e3 * r.position_error, r.rotation_error * 180.0 / M_PI,
      r.assisted);
  EXPECT_LT(r.position_error, 0.005);
  EXPECT_LT(r.rotation_error, 2.0 * M_PI / 180.0);
  EXPECT_LT(r.lost, r.frames / 4);
}

TEST(TagServo, ALearnedObstacleSlowsTheServoedApproach) {
  // Weights as if the gripper had learned that what its sensors see around it is dangerous:
  // every gripper pair at 0.5. Entering between the shelves, the servoed approach is then slowed
  // by the aid (assisted ticks, a longer approach) although nothing is touched; the free
  // approach is never assisted.
  const ServoRun free_run = run_servo(nullptr, 1500);
  const skin::SkinLayout layout = skin::load_layout(calib("skins/asibot5-exp1.yaml"));
  aid::WeightSet w = aid::empty_weight_set(layout, "fridge");
  for (aid::LinkWeights& l : w.links)
    if (l.link == "link5") l.w.setConstant(0.5);
  const ServoRun slowed = run_servo(&w, 1500);
  std::printf(
      "servoed approach: %d ticks without weights, %d with the learned gripper weights "
      "(%d assisted ticks, r_max up to %.2f; %.2f without); final error %.1f mm\n",
      free_run.ticks, slowed.ticks, slowed.assisted, slowed.r_max, free_run.r_max,
      1e3 * slowed.position_error);
  EXPECT_EQ(free_run.assisted, 0);
  EXPECT_GT(slowed.assisted, 0);
  EXPECT_GT(slowed.ticks, free_run.ticks + 50);  // at least half a second longer
}

TEST(TagServo, SharedControlLeavesTheOperatorInCharge) {
  vpColVector servo(6, 0.0), op(6, 0.0), v;
  servo[2] = 0.05;  // the servo wants to go forward
  ASSERT_EQ(vision::blend_shared(op, servo, 0.05, 0.3, v), Status::kOk);
  EXPECT_DOUBLE_EQ(v[2], 0.05);  // still stylus: the servo acts
  op[0] = 0.025;                 // half the authority speed sideways
  ASSERT_EQ(vision::blend_shared(op, servo, 0.05, 0.3, v), Status::kOk);
  EXPECT_DOUBLE_EQ(v[0], 0.025);
  EXPECT_DOUBLE_EQ(v[2], 0.025);  // the servo's share halved
  op[0] = 0.08;                   // beyond the authority speed: the operator alone
  ASSERT_EQ(vision::blend_shared(op, servo, 0.05, 0.3, v), Status::kOk);
  EXPECT_DOUBLE_EQ(v[2], 0.0);
  op[0] = std::nan("");
  EXPECT_EQ(vision::blend_shared(op, servo, 0.05, 0.3, v), Status::kInvalidArgument);
  EXPECT_DOUBLE_EQ(v[0], 0.0);
  EXPECT_EQ(vision::blend_shared(servo, servo, 0.0, 0.3, v), Status::kInvalidArgument);
}
