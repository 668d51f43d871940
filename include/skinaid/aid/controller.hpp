#pragma once
//! \file controller.hpp
//! The adaptive aid controller (paper Fig. 1b, 6 and 7): one step() per control tick.
//!
//! Stages, always in this order:
//!  1. check inputs: q, command, taxel forces and proximity signals must be finite and of the
//!     right size; otherwise stop (qdot_out = 0, Status::kNonFinite or kSizeMismatch);
//!  2. forward kinematics at q;
//!  3. inverse kinematics: the operator twist (task frame and rows of the robot configuration)
//!     into joint velocities qdot_cmd with the damped, refined inverse (or take qdot_cmd given);
//!  4. link networks: inputs c_i = taxel_scale * force_i, p_j = normalised (or raw) proximity
//!     signal; outputs o_k (eq. 3), learning (eq. 4) when enabled, e_k (eq. 5);
//!  5. proximity ratios (Algorithm 1) from each virtual sensor's velocity under qdot_cmd;
//!     optional extension B (time to collision); r_max per link and overall;
//!  6. limiter: qdot_out = qdot_cmd / r_max when r_max > 1 (or extension A, per link);
//!  6b. speed and separation envelope when params.ssm.enabled (ssm.hpp): qdot_out scaled by one
//!     factor in [0, 1] so no monitored point closes in faster than the arm can stop;
//!  7. feedback: haptic forces (eq. 1, 2, 6) for the stylus displacement, audio cue state
//!     (from r_max, the learned aid's state; the envelope is reported in AidResult::ssm).
//! A non-finite intermediate (network output, ratio, twist, envelope speed or distance) stops
//! the arm like a non-finite input: qdot_out = 0, Status::kNonFinite, AidResult::stopped.
//! step() allocates nothing and never throws.
//!
//! Signal order: taxels and proximity sensors are concatenated over the layout's links in
//! layout order (link 0's taxels, then link 1's, ...); taxel_names() / proximity_names() list
//! them.

#include <Eigen/Core>

#include <memory>
#include <string>
#include <vector>

#include "skinaid/aid/audio.hpp"
#include "skinaid/aid/feedback.hpp"
#include "skinaid/aid/link_network.hpp"
#include "skinaid/aid/params.hpp"
#include "skinaid/aid/proximity_ratio.hpp"
#include "skinaid/aid/ssm.hpp"
#include "skinaid/aid/weight_set.hpp"
#include "skinaid/model/data.hpp"
#include "skinaid/model/inverse.hpp"
#include "skinaid/model/model.hpp"
#include "skinaid/model/robot_config.hpp"
#include "skinaid/skin/layout.hpp"
#include "skinaid/skin/layout_io.hpp"
#include "skinaid/skin/response.hpp"

namespace skinaid::aid {

//! One tick's inputs. References must stay valid for the call.
struct AidInput {
  const Eigen::VectorXd& q;          //!< joint positions [rad or m], size nq
  const model::Vector6& twist;       //!< operator command (vx vy vz wx wy wz) [m/s, rad/s]
  const Eigen::VectorXd& taxels;     //!< taxel forces [N], size taxel_count()
  const Eigen::VectorXd& proximity;  //!< proximity signals [sensor units], size proximity_count()
  Eigen::Vector3d stylus_displacement = Eigen::Vector3d::Zero();  //!< dP [m] for the forces
  double dt = 0.02;                                               //!< tick length [s], >= 0
  //! When set, the operator command is these joint velocities [rad/s or m/s] (size nq) and
  //! `twist` is ignored (stage 3 skipped).
  const Eigen::VectorXd* joint_command = nullptr;
};

//! One tick's outputs, sized by AidController::make_result().
struct AidResult {
  Eigen::VectorXd qdot_cmd;    //!< operator joint velocities before limiting
  Eigen::VectorXd qdot_out;    //!< limited joint velocities to send to the arm
  double r_max = 0.0;          //!< largest proximity ratio over all virtual sensors [1]
  int limiting_link = -1;      //!< layout link index holding r_max (-1: no virtual sensors)
  int limiting_sensor = -1;    //!< virtual sensor index within that link
  Eigen::VectorXd link_r_max;  //!< largest ratio per layout link (-inf without sensors)
  bool assisted = false;       //!< r_max > 1: the aid slowed the operator
  bool collision = false;      //!< some taxel input above the collision threshold
  HapticForce force;           //!< F_spring, F_prox, F_tot
  CueState cue;                //!< audio cue after this tick's update
  Status inverse_status = Status::kOk;  //!< kJointLimit when the inverse clamped joints
  bool stopped = false;  //!< inputs rejected or a non-finite intermediate: qdot_out is zero
  //! Scale the learned limiter applied [1]: 1 / r_max when r_max > 1, else 1 (global mode; in
  //! per-link mode the scale of the most limited joint, the base joint). 0 when stopped.
  double limiter_scale = 1.0;
  SsmResult ssm;               //!< the envelope's scale and binding point (scale 1 when off)
  Clamp clamp = Clamp::kNone;  //!< which clamps acted this tick
};

class AidController {
 public:
  //! Builds networks, ratio evaluators and input normalisation. Throws ConfigError when the
  //! parameters do not validate for the layout, the layout does not fit the model, or a sensor
  //! type has no response model in `sensors_dir`.
  AidController(const model::Model& model, const model::RobotConfig& robot,
                const skin::SkinLayout& layout, const AidParams& params,
                const std::string& sensors_dir);

  //! A result object with every vector sized for this controller.
  AidResult make_result() const;

  //! One tick (see the stage list above). kOk, or the stop reason with qdot_out zeroed.
  Status step(const AidInput& in, AidResult& out) noexcept;

  //! Learning on (training) or frozen (use).
  void set_learning(bool enabled) noexcept { learning_ = enabled; }
  bool learning() const noexcept { return learning_; }

  //! Current weights as a set for this layout (setup/diagnostics; allocates).
  WeightSet weights(const std::string& scenario) const;
  //! Load weights; throws ConfigError if the set belongs to a different layout or holds a
  //! weight that is non-finite, negative or above params().learning.w_max (check_weights():
  //! the message names the file and line of each such entry when the set came from a file).
  void set_weights(const WeightSet& set);
  //! Zero all weights.
  void reset_weights() noexcept;

  std::size_t taxel_count() const noexcept { return static_cast<std::size_t>(taxels_total_); }
  std::size_t proximity_count() const noexcept { return static_cast<std::size_t>(prox_total_); }
  const std::vector<std::string>& taxel_names() const noexcept { return taxel_names_; }
  const std::vector<std::string>& proximity_names() const noexcept { return prox_names_; }
  //! Signal unit of proximity sensor j (its response model's unit, e.g. "V", "counts").
  const std::string& proximity_unit(std::size_t j) const { return responses_.at(j).unit(); }
  const skin::SkinLayout& layout() const noexcept { return layout_; }
  const model::Model& model() const noexcept { return model_; }
  const AidParams& params() const noexcept { return params_; }
  const LinkNetwork& network(int link) const { return nets_.at(static_cast<std::size_t>(link)); }
  const LinkRatios& ratios(int link) const { return ratios_.at(static_cast<std::size_t>(link)); }
  //! Name of a virtual sensor by layout link and index ("" if out of range).
  std::string sensor_name(int link, int sensor) const;
  AudioCue& audio() noexcept { return *audio_; }

 private:
  void stop(AidResult& out) noexcept;

  const model::Model& model_;
  model::RobotConfig robot_;
  skin::SkinLayout layout_;
  AidParams params_;
  bool learning_;
  model::Data data_;
  model::InverseSolver inverse_;
  std::vector<LinkNetwork> nets_;
  std::vector<LinkRatios> ratios_;
  std::vector<int> chain_link_;  // layout link -> model link
  std::vector<int> taxel_offset_, prox_offset_;
  int taxels_total_ = 0, prox_total_ = 0;
  std::vector<std::string> taxel_names_, prox_names_;
  skin::LayoutResponses responses_;         // response model per proximity sensor
  std::vector<double> p_far_, p_inv_span_;  // normalisation per proximity sensor
  std::vector<int> colocated_;              // per virtual sensor (global): proximity index or -1
  Eigen::VectorXd c_, p_, ttc_distance_;    // scratch, sized at construction
  Eigen::VectorXd chain_ratio_;             // per model link, for extension A
  std::unique_ptr<AudioCue> audio_;
  std::unique_ptr<SsmEnvelope> ssm_;                    // speed and separation envelope
  Eigen::Matrix<double, 6, Eigen::Dynamic> ssm_twist_;  // per layout link, under qdot_out
  double step_dt_ = 0.0;                                // this tick's dt, for the envelope history
};

}  // namespace skinaid::aid
