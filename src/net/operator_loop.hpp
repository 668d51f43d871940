#pragma once
// Private to the net module (and its tests): the operator station's per-tick loop and the
// end-effector pitch feedback of the paper's hybrid mode. OperatorStation (stations.hpp) owns one
// OperatorLoop and calls tick() at the command rate; tests drive tick() directly to check the
// pitch feedback against a fake robot and to prove that a tick allocates nothing.
#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "skinaid/core/clock.hpp"
#include "skinaid/core/run_log.hpp"
#include "skinaid/core/status.hpp"
#include "skinaid/hw/audio_out.hpp"
#include "skinaid/hw/input_device.hpp"
#include "skinaid/model/data.hpp"
#include "skinaid/model/model.hpp"
#include "skinaid/net/dds.hpp"
#include "skinaid/net/station_config.hpp"
#include "skinaid/net/topics.hpp"

namespace skinaid::net {

//! End-effector pitch from the robot's joint states (rt/skinaid/joint_states) with the robot
//! model (paper 3.1: in the hybrid mode the end-effector pitch is matched to the stylus pitch).
//! The pitch reported to hw::HybridMapping is relative to the end-effector frame latched when
//! the operator pressed enable (the moment the handle's origin is latched, so both pitches start
//! at 0): pitch_ee = atan2(-x'_z, hypot(x'_x, x'_y)) with x' = R_ref^T R_now e_x, the elevation
//! of the tip's approach axis (x) over the reference frame's x-y plane [rad]. It is positive for
//! a positive rotation about the tip's y axis (the twist's wy), and yaw about the tip's z axis
//! leaves it unchanged.
class EePitch {
 public:
  //! Loads the robot (calib/robots/*.yaml or a URDF). Throws ConfigError.
  explicit EePitch(const std::string& robot_file);

  //! Forward kinematics for a joint state. Joints are matched by name (model dof names);
  //! a message without names is taken in dof order. kSizeMismatch when a model dof is missing
  //! (or, unnamed, the count differs), kNonFinite for NaN/inf positions; the previous pose is
  //! kept in both. Loop-safe: no allocation.
  Status update(const JointStateMsg& js) noexcept;
  //! A pose has been computed.
  bool valid() const noexcept { return valid_; }
  //! Use the current pose as the reference (pitch 0). kNotReady without a pose.
  Status latch() noexcept;
  void unlatch() noexcept { latched_ = false; }
  bool latched() const noexcept { return latched_; }
  //! Pitch relative to the reference [rad] (0 when not latched).
  double relative() const noexcept;
  //! Elevation of the tip's x axis over the base x-y plane [rad] (diagnostics).
  double absolute() const noexcept;
  const model::Model& model() const noexcept { return model_; }

 private:
  model::Model model_;
  model::Data data_;
  Eigen::VectorXd q_;
  std::vector<std::string> names_;  // model dof names
  std::vector<int> index_;          // per dof: index in the last message's name list
  Eigen::Matrix3d R_ = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d R_ref_ = Eigen::Matrix3d::Identity();
  bool valid_ = false;
  bool latched_ = false;
};

//! `robot:` of an operator station file (the robot configuration whose model gives the
//! end-effector pitch), resolved relative to the file; "" when the key is absent. Throws
//! ConfigError (file:line) when it is not a string or the file does not exist.
std::string read_operator_robot(const std::string& station_file);

//! Counters of a run (OperatorSummary's sources).
struct OperatorCounters {
  std::uint64_t sent = 0, enabled = 0, feedback = 0, joint_states = 0;
  double r_max = 0.0;  //!< largest r_max received [1]
};

//! One operator tick: aid feedback and joint states in, audio cue, input device -> hybrid
//! mapping (with the end-effector pitch) -> haptic force, command out, log row, status line.
//! Constructed at setup (creates the DDS writers and readers); tick() is loop code.
class OperatorLoop {
 public:
  //! Joint states older than this (operator receipt time) no longer give a pitch [s].
  static constexpr double kJointStateTimeout = 0.5;

  //! `pitch` may be null (no robot model: pitch_ee = 0 as before). `alsa`, `wav`, `log` may be
  //! null. All pointers must outlive the loop.
  OperatorLoop(const OperatorStationParams& p, const Participant& participant,
               hw::InputDevice& device, const hw::HybridMapping& mapping, EePitch* pitch,
               hw::AlsaAudioOut* alsa, hw::WavAudioOut* wav, RunLogWriter* log, int status_fd);
  OperatorLoop(const OperatorLoop&) = delete;
  OperatorLoop& operator=(const OperatorLoop&) = delete;

  //! Columns of the operator log (RunLogWriter) written by tick().
  static std::vector<LogColumn> log_columns();

  //! One tick. now: station clock [s]; t: time since the session started [s] (device clock,
  //! log and WAV time); k: tick number (sequence = session base + k). Returns the mapping's
  //! status (kIoError when the device ended: scripted input). Loop-safe: no allocation,
  //! no exceptions.
  Status tick(double now, double t, std::uint64_t k) noexcept;

  //! The device said it ended (scripted input past its end): enable is off from then on.
  bool script_end() const noexcept { return script_end_; }
  const OperatorCounters& counters() const noexcept { return counters_; }
  const CommandMsg& last_command() const noexcept { return cmd_; }
  //! pitch_ee passed to the mapping in the last tick [rad]; NaN when there was none.
  double last_pitch_ee() const noexcept { return last_pitch_ee_; }
  //! The last status line (NUL-terminated; empty before the first one).
  const char* status_line() const noexcept { return line_; }
  TypedWriter<CommandMsg>& commands() noexcept { return commands_; }
  TypedReader<AidFeedbackMsg>& feedback() noexcept { return feedback_; }

 private:
  const OperatorStationParams& p_;
  hw::InputDevice& device_;
  const hw::HybridMapping& mapping_;
  EePitch* pitch_;
  hw::AlsaAudioOut* alsa_;
  hw::WavAudioOut* wav_;
  RunLogWriter* log_;
  int status_fd_;
  TypedWriter<CommandMsg> commands_;
  TypedWriter<TwistStampedMsg> cmd_vel_;
  TypedReader<AidFeedbackMsg> feedback_;
  std::unique_ptr<TypedReader<JointStateMsg>> joint_states_;  // with a pitch model only
  std::string frame_id_;
  std::uint64_t seq_base_ = 0;
  //! The robot's feedback names this operator's session: enable may now go out (until then
  //! every command carries enable released, which announces the session).
  bool announced_ = false;
  CommandMsg cmd_{};
  TwistStampedMsg tw_{};
  hw::InputSample sample_;
  hw::HybridCommand out_;
  OperatorCounters counters_;
  double r_max_ = 0.0, fb_age_ = 0.0, task_time_ = 0.0, one_way_ = 0.0, last_status_ = -1.0;
  double js_time_ = -1e300;  // receipt time of the last joint state [s, station clock]
  double last_pitch_ee_ = 0.0;
  std::uint32_t collisions_ = 0, cue_collisions_ = 0;
  bool robot_rest_ = true, assisted_ = false, have_fb_ = false, script_end_ = false;
  bool prev_enable_ = false;
  char line_[240] = {};
};

}  // namespace skinaid::net
