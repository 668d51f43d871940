#pragma once
//! \file servo_sim.hpp
//! The visual-servo approach in simulation (`skinaid servo`): the simulated arm (arm::SimulatedArm)
//! through the adaptive aid (arm::AidedRobot, the simulated skin), the fridge with a tag on every
//! can, the hand camera (ImageSimulator at the camera rate), TagDetector and TagServo.
//! Sequence: the arm starts at the rest pose and is brought to a standoff in front of the target
//! can by a plain proportional approach (the operator's gross motion, no camera, no aid), then
//! the servo takes over until the tag-pose error is below 2 mm and 0.6 deg or the time runs out.
//! Setup throws ConfigError; the loop itself never throws for bad values (the aid stops the arm).

#include <Eigen/Geometry>

#include <string>

#include "skinaid/aid/weight_set.hpp"
#include "skinaid/core/run_log.hpp"

namespace skinaid::vision {

struct ServoSimConfig {
  std::string scene, robot, layout, aid, sensors;     //!< files (calib/ and scenes/)
  std::string camera_file, camera_name = "hand_rgb";  //!< ViSP XML camera (640 x 480)
  int target = 3;                                     //!< target task / tag id
  double tag_size = 0.03;                             //!< tags on the cans [m]
  double standoff = 0.15;  //!< start this far back from the pre-grasp pose [m]
  double rate = 20.0;      //!< camera frames [Hz]
  int decimate = 2;        //!< image read out at every n-th pixel
  double dt = 0.01;        //!< control step [s]
  double timeout = 20.0;   //!< servo time limit [s]
  Eigen::Isometry3d eMc = Eigen::Isometry3d::Identity();  //!< camera on the tip (see default)
  const aid::WeightSet* weights = nullptr;  //!< aid weights to load (learning off); null: zero
  ServoSimConfig();  //!< eMc: 15 cm behind the tip, 2 cm above, looking along the approach
};

struct ServoSimResult {
  bool converged = false;
  double position_error = 0.0, rotation_error = 0.0;  //!< tip vs pre-grasp at the end [m, rad]
  double time_s = 0.0;                                //!< servo time [s]
  int frames = 0, lost = 0;     //!< camera frames, frames without the target tag
  int assisted = 0;             //!< control ticks the aid slowed the arm
  double r_max = 0.0;           //!< largest proximity ratio during the servo
  double standoff_error = 0.0;  //!< how close the gross approach got to the standoff [m]
};

//! Run it. `log` (may be null) gets one row per control tick: t, tip x y z, tag errors, r_max,
//! assisted (columns: servo_log_columns()).
ServoSimResult run_servo_simulation(const ServoSimConfig& config, RunLogWriter* log = nullptr);
std::vector<LogColumn> servo_log_columns();

}  // namespace skinaid::vision
