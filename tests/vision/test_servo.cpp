// The pose-based visual servo (servo.hpp) on the simulated arm through AidedRobot
// (servo_sim.hpp): the hand camera sees the tag on can 3 and the servo brings the gripper to the
// can's pre-grasp pose while every command passes through the adaptive aid; learned weights slow
// it; the shared-control law leaves the operator in charge.
#include "skinaid/vision/servo.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "skinaid/core/run_log_reader.hpp"
#include "skinaid/skin/layout_io.hpp"
#include "skinaid/vision/servo_sim.hpp"
#include "support/aid_fixtures.hpp"

using namespace skinaid;
using skinaid::testing::calib;

namespace {

vision::ServoSimConfig fridge_can3() {
  vision::ServoSimConfig c;
  c.scene = std::string(SKINAID_SOURCE_DIR) + "/scenes/fridge/scene.yaml";
  c.robot = calib("robots/asibot5.yaml");
  c.layout = calib("skins/asibot5-exp1.yaml");
  c.aid = calib("aid/paper-exp1.yaml");
  c.sensors = calib("sensors");
  c.camera_file = calib("cameras/hand-rgb.xml");
  c.target = 3;
  return c;
}

}  // namespace

TEST(TagServo, BringsTheGripperToThePreGraspPoseThroughTheAid) {
  const std::string path = std::string(SKINAID_BINARY_DIR) + "/servo_log.csv";
  vision::ServoSimResult r;
  {
    RunLogWriter log(path, vision::servo_log_columns());
    r = vision::run_servo_simulation(fridge_can3(), &log);
  }
  std::printf(
      "servo: %d frames (%d without the target), %.2f s, final error %.1f mm, %.2f deg, "
      "%d assisted ticks, standoff reached within %.1f mm\n",
      r.frames, r.lost, r.time_s, 1e3 * r.position_error, r.rotation_error * 180.0 / M_PI,
      r.assisted, 1e3 * r.standoff_error);
  EXPECT_LT(r.standoff_error, 0.03);
  EXPECT_TRUE(r.converged);
  EXPECT_LT(r.position_error, 0.005);
  EXPECT_LT(r.rotation_error, 2.0 * M_PI / 180.0);
  EXPECT_LT(r.lost, r.frames / 4);
  EXPECT_EQ(r.assisted, 0);  // nothing learned: the aid never slows the free approach
  const RunLog log = RunLog::load(path);
  EXPECT_GT(log.rows(), 100u);
  EXPECT_GE(log.column("servo:e_t"), 0);
}

TEST(TagServo, ALearnedObstacleSlowsTheServoedApproach) {
  // Weights as if the gripper had learned that what its sensors see around it is dangerous:
  // every gripper pair at 0.5. Entering between the shelves, the servoed approach is then slowed
  // by the aid (assisted ticks, a longer approach) although nothing is touched.
  const vision::ServoSimResult free_run = vision::run_servo_simulation(fridge_can3());
  const skin::SkinLayout layout = skin::load_layout(calib("skins/asibot5-exp1.yaml"));
  aid::WeightSet w = aid::empty_weight_set(layout, "fridge");
  for (aid::LinkWeights& l : w.links)
    if (l.link == "link5") l.w.setConstant(0.5);
  vision::ServoSimConfig c = fridge_can3();
  c.weights = &w;
  const vision::ServoSimResult slowed = vision::run_servo_simulation(c);
  std::printf(
      "servoed approach: %.2f s without weights, %.2f s with the learned gripper weights "
      "(%d assisted ticks, r_max up to %.2f; %.2f without); final error %.1f mm\n",
      free_run.time_s, slowed.time_s, slowed.assisted, slowed.r_max, free_run.r_max,
      1e3 * slowed.position_error);
  EXPECT_EQ(free_run.assisted, 0);
  EXPECT_GT(slowed.assisted, 0);
  EXPECT_GT(slowed.time_s, free_run.time_s + 0.5);
  EXPECT_TRUE(slowed.converged);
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

TEST(TagServo, BadSetupIsRefused) {
  vision::ServoSimConfig c = fridge_can3();
  c.target = 42;
  EXPECT_THROW(vision::run_servo_simulation(c), ConfigError);
  c = fridge_can3();
  c.rate = 0.0;
  EXPECT_THROW(vision::run_servo_simulation(c), ConfigError);
  vision::ServoParams p;
  p.lambda = -1.0;
  EXPECT_THROW(vision::TagServo{p}, ConfigError);
}
