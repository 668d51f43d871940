#pragma once
//! \file aided_robot.hpp
//! A `vpRobot` decorator that passes every velocity command through the adaptive aid
//! (paper Fig. 7): any ViSP robot (vpSimulatorViper850, a real vpRobotViper850, SimulatedArm)
//! becomes an aided robot for code written against vpRobot (vpServo loops, teleoperation).
//!
//! setVelocity(frame, v), in this order:
//!  1. contract checks, as ViSP does (these throw; they are programming errors): the wrapped
//!     robot must be in STATE_VELOCITY_CONTROL (vpRobotException::wrongStateError); v of size
//!     nq for ARTICULAR_FRAME and 6 otherwise (dimensionError); MIXT_FRAME is not supported
//!     (notImplementedError);
//!  2. q from the wrapped robot: getPosition(ARTICULAR_FRAME);
//!  3. the skin frame at q: SkinSource::read();
//!  4. the operator's joint velocities qdot_cmd:
//!     - ARTICULAR_FRAME: v itself (no saturation here: the wrapped robot saturates);
//!     - REFERENCE_FRAME (twist of the end effector in the base frame), END_EFFECTOR_FRAME
//!       (twist in the tip frame), CAMERA_FRAME (camera twist in the camera frame, mapped to
//!       the tip by eVc, see set_eMc()): saturated with this decorator's own
//!       getMaxTranslationVelocity()/getMaxRotationVelocity() as vpRobot::saturateVelocities
//!       does, then resolved HERE with a model::InverseSolver on the aid's model at q, in the
//!       command's own frame, rows set_cartesian_rows() (all six by default).
//!     The resolved joint velocities go to the aid as AidInput::joint_command. Choice: the aid's
//!     own stage 3 would resolve twists with its robot configuration's task frame and rows
//!     (the operator's task, e.g. the paper's x, z, pitch, yaw in the tip frame), which need
//!     not match the frame of a vpRobot call. Resolving here keeps ViSP's frame semantics for
//!     every frame, and with the same inverse parameters gives exactly the joint velocities
//!     SimulatedArm computes for the same twist;
//!  5. aid::AidController::step() (networks, ratios, limiter, feedback);
//!  6. the wrapped robot receives setVelocity(ARTICULAR_FRAME, qdot_out). When the tick stops
//!     (non-finite command, q or skin signal; a skin read or size failure; FK failure), the
//!     wrapped robot receives zero joint velocity instead, last_result().stopped is true and
//!     last_status() names the reason. Nothing throws for bad values.
//! Apart from the wrapped robot's own calls, setVelocity allocates nothing: every buffer is
//! sized at construction.
//!
//! Everything else forwards to the wrapped robot: init, get_eJe, get_fJe, getDisplacement,
//! getPosition, setPosition, getRobotState and setRobotState. vpRobot's non-virtual members
//! (setMaxTranslationVelocity, setMaxRotationVelocity, setVerbose) act on this decorator only
//! (its Cartesian saturation in stage 4); set the wrapped robot's limits on the wrapped robot.
//!
//! The wrapped robot, the controller and the skin are not owned and must outlive the decorator.
//! Not thread-safe: call from one control thread.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <visp3/core/vpColVector.h>
#include <visp3/core/vpHomogeneousMatrix.h>
#include <visp3/core/vpMatrix.h>
#include <visp3/robot/vpRobot.h>

#include <cstdint>

#include "skinaid/aid/controller.hpp"
#include "skinaid/aid/output_stage.hpp"
#include "skinaid/arm/skin_source.hpp"
#include "skinaid/arm/visp_eigen.hpp"
#include "skinaid/core/status.hpp"
#include "skinaid/model/data.hpp"
#include "skinaid/model/inverse.hpp"

namespace skinaid::arm {

class AidedRobot : public vpRobot {
 public:
  //! Sizes every buffer from `aid` (model, taxel and proximity counts). `inverse` resolves
  //! Cartesian commands (pass the robot configuration's `inverse`). Throws
  //! vpRobotException::constructionError when the wrapped robot's joint vector does not have
  //! the model's size, ConfigError when `inverse` does not validate.
  AidedRobot(vpRobot& robot, aid::AidController& aid, SkinSource& skin,
             const model::InverseParams& inverse = model::InverseParams{});
  ~AidedRobot() override;
  AidedRobot(const AidedRobot&) = delete;
  AidedRobot& operator=(const AidedRobot&) = delete;

  // ---- vpRobot: forwarded ----
  void init() override;
  void get_eJe(vpMatrix& eJe_out) override;
  void get_fJe(vpMatrix& fJe_out) override;
  void getDisplacement(const vpRobot::vpControlFrameType frame, vpColVector& d) override;
  void getPosition(const vpRobot::vpControlFrameType frame, vpColVector& position) override;
  using vpRobot::getPosition;
  void setPosition(const vpRobot::vpControlFrameType frame, const vpColVector& position) override;
  vpRobot::vpRobotStateType getRobotState() const override;
  vpRobot::vpRobotStateType setRobotState(const vpRobot::vpRobotStateType state) override;

  // ---- vpRobot: through the aid ----
  void setVelocity(const vpRobot::vpControlFrameType frame, const vpColVector& vel) override;

  // ---- the aid ----
  //! The last tick's result (r_max, limiting sensor, forces, cue, qdot_cmd, qdot_out, ...).
  const aid::AidResult& last_result() const noexcept { return result_; }
  //! kOk, kJointLimit (the Cartesian inverse clamped joints), or why the tick stopped
  //! (kNonFinite, kSizeMismatch, or the skin's status).
  Status last_status() const noexcept { return last_status_; }
  //! Joint velocities last sent to the wrapped robot (size nq).
  const vpColVector& last_sent() const noexcept { return sent_; }
  //! Joint positions read from the wrapped robot at the last tick.
  const Eigen::VectorXd& last_q() const noexcept { return q_; }
  //! Number of setVelocity() calls that reached the wrapped robot.
  long ticks() const noexcept { return ticks_; }

  //! Tick length given to the aid (learning rate scaling) [s], >= 0; default: the aid's
  //! learning.reference_dt. kInvalidArgument (unchanged) otherwise.
  Status set_dt(double dt) noexcept;
  double dt() const noexcept { return dt_; }
  //! Stylus displacement dP [m] for the haptic forces of the following ticks.
  void set_stylus_displacement(const Eigen::Vector3d& dP) noexcept { dP_ = dP; }
  //! Camera (tool) frame on the tip for CAMERA_FRAME commands; identity by default.
  void set_eMc(const vpHomogeneousMatrix& eMc);
  //! Rows of Cartesian commands that are resolved (model::TaskRow mask, default all six).
  Status set_cartesian_rows(std::uint8_t rows) noexcept;

  vpRobot& robot() noexcept { return robot_; }
  aid::AidController& aid() noexcept { return aid_; }
  //! A last stage on the limited joint velocities before they reach the wrapped robot (e.g.
  //! the robot station's stop envelope); nullptr (default) for none. Not owned.
  void set_output_stage(aid::OutputStage* stage) noexcept { output_ = stage; }

 private:
  void stop_tick(Status why) noexcept;

  vpRobot& robot_;
  aid::AidController& aid_;
  SkinSource& skin_;
  aid::OutputStage* output_ = nullptr;
  model::Data data_;
  model::InverseSolver inverse_;
  aid::AidResult result_;
  Eigen::VectorXd q_, qdot_cmd_, taxels_, prox_;
  vpColVector q_visp_, sent_;
  model::Vector6 zero_twist_ = model::Vector6::Zero();
  Eigen::Vector3d dP_ = Eigen::Vector3d::Zero();
  Matrix6 eVc_ = Matrix6::Identity();
  std::uint8_t rows_ = model::kAllRows;
  Status last_status_ = Status::kOk;
  double dt_ = 0.02;
  long ticks_ = 0;
};

}  // namespace skinaid::arm
