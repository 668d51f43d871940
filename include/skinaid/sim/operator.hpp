#pragma once
//! \file operator.hpp
//! A simulated remote operator driving the arm through the paper's hybrid haptic control mode
//! (section 3.1): stylus displacement -> end-effector x and z velocity, pitch and yaw rates, in
//! the end-effector frame; a spring returns the stylus to its origin when let go; the aid's
//! force F_prox (eq. 6) pushes back on the hand.
//!
//! The model, each part with its source (README "Simulated operator" lists them too):
//!  - Approach plan: waypoints on the target's approach axis (an entry point outside the
//!    shelf, a stand-off point, the pre-grasp pose), each with a tolerance W [m].
//!  - Intermittent control by sub-movements (Meyer et al. 1988, optimized sub-movement model):
//!    each aims at the current waypoint from the perceived pose; its duration follows Fitts'
//!    law in Shannon form MT = a + b log2(D / W + 1) (Fitts 1954; MacKenzie 1992), lengthened
//!    so the peak speed stays under the operator's preferred speed; its speed profile is
//!    minimum jerk (Flash & Hogan 1985). Primary sub-movements undershoot (they aim a fraction
//!    of the distance: Elliott, Helsen & Chua 2001); corrections aim at the whole remainder.
//!  - Signal-dependent motor noise (Harris & Wolpert 1998): per sub-movement, a gain error and a
//!    direction error whose standard deviation grows with the sub-movement's peak speed, so a
//!    faster movement of the same amplitude lands less accurately (the speed-accuracy trade-off).
//!  - Move and wait under delay (Ferrell 1965): after a sub-movement the operator lets go and
//!    waits until the robot has visibly stopped, at least its estimate of the command delay
//!    plus a reaction time, before the next correction.
//!  - Perception: the caller delivers what the operator sees, lagged by the visuomotor
//!    reaction time (and the feedback path's delay); the hand feels F_prox at once.
//!  - Haptic yield: the hand holds the stylus with stiffness K (arm impedance, Mussa-Ivaldi,
//!    Hogan & Bizzi 1985), so F_prox displaces it by F/K against the intended displacement
//!    (never past the origin: the operator does not let the force reverse the command).
//!  - Collisions: on seeing a new collision the operator aborts the sub-movement and backs off:
//!    inside the approach corridor (deeper than the first waypoint along the goal's approach
//!    axis) straight back out to that depth, elsewhere a short retreat along the reverse of its
//!    motion; then waits, starts the approach again from the first waypoint, and moves more
//!    cautiously for the rest of the trial.
//!  - Across trials the preferred speed adapts: up after a clean trial, down after one with
//!    collisions (the paper's participants traded speed against the 10 s penalty, sec. 4.3.3).
//!    This rule is ours.
//!  - Training the aid (paper 4.3.5 and 5.4): while the aid learns, the operator explores it,
//!    moving "at a velocity that was slightly above what they could normally control"
//!    (speed and rate times `explore`, set_exploring()); the experiment runner ends the learning
//!    once the operator has a comfortable level of aid ("could decide when the training should
//!    be ended"): a clean trial in which the aid was felt for at least `comfort` seconds.
//!
//! Two models share this class (OperatorKind, the experiment's `operator: {model: ...}`):
//!  - fixed-speed: everything above; one preferred speed per operator adapted across trials.
//!  - decision (the default): the same sub-movements, move-and-wait, back-off, exploring and
//!    comfort, but each sub-movement's speed is chosen by expected cost (docs/operator-model.md):
//!     * perception through two cameras (the scene camera behind the user and the end-effector
//!       camera): per camera a lateral error sd proportional to the viewing distance and a depth
//!       error `depth_ratio` times larger along the camera's viewing axis, fused by inverse
//!       variance; drawn once per sub-movement (one look), applied to the perceived tip position
//!       and to the perceived clearance of the hand to the nearest obstacle along the planned
//!       motion (scene geometry, the target excluded);
//!     * expected cost E[C](v) = MT(v) + penalty * P'(collision | v, clearance) over a grid of
//!       peak speeds (Trommershaeuser, Maloney & Landy 2003; Dean, Wu & Maloney 2007), with
//!       P from the operator's own signal-dependent motor noise and perceptual sd, a softmax
//!       choice (temperature `choice_temp`); speed capped by the steering law (v <= W / tau,
//!       Accot & Zhai 1997), the device (stylus range x gain) and the arm (joint velocity
//!       limits through the Jacobian, Percept::arm);
//!     * a per-condition risk estimate kappa (Gamma-Poisson rate ratio of observed to predicted
//!       near-misses and collisions, with exponential forgetting) and a per-condition trust in
//!       the aid T (Lee & See 2004) that rises after warned near-misses and falls more after
//!       unwarned collisions: P' = kappa P (1 - T aid_effect) in aided conditions (risk
//!       compensation, Wilde 1982);
//!     * the aid's cue (haptic force and audio, noticed after the feedback delay and the
//!       modality's reaction time, Percept::r_cue): a rising cue stops the sub-movement
//!       (the operator waits and re-plans).
//! Deterministic for a seed. command() allocates nothing and never throws.

#include <Eigen/Geometry>

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "skinaid/aid/params.hpp"
#include "skinaid/core/diagnostics.hpp"
#include "skinaid/core/status.hpp"
#include "skinaid/model/kinematics.hpp"

namespace skinaid::sim {
class SceneGeometry;
}

namespace skinaid::sim {

//! One operator's parameters. The decision model does not use `speed` (except for the back-off),
//! `caution`, `adapt_up`, `adapt_down`, `speed_min`, `speed_max`.
struct OperatorParams {
  double speed = 0.12;       //!< preferred peak tip speed at the start [m/s]
  double rate = 0.8;         //!< preferred peak rotation rate [rad/s]
  double fitts_a = 0.25;     //!< Fitts intercept [s]
  double fitts_b = 0.15;     //!< Fitts slope [s/bit]
  double reaction = 0.25;    //!< visuomotor reaction time [s]
  double noise = 0.08;       //!< relative gain/direction error sd at speed_ref [1]
  double speed_ref = 0.1;    //!< peak speed at which the relative error sd is `noise` [m/s]
  double undershoot = 0.92;  //!< primary sub-movements aim this fraction of the distance [1]
  double stiffness = 300.0;  //!< hand/arm stiffness on the stylus [N/m]
  double backoff = 0.04;     //!< retreat after a collision [m]
  double caution = 0.8;      //!< speed factor within a trial per collision seen [1]
  double adapt_up = 0.05;    //!< relative speed change after a clean trial [1]
  double adapt_down = 0.15;  //!< relative speed change after a trial with collisions [1]
  double speed_min = 0.04;   //!< adapted speed bounds [m/s]
  double speed_max = 0.30;
  double delay_estimate = 0.3;  //!< the operator's estimate of the command delay [s]
  double still_speed = 0.01;    //!< perceived tip speed taken as "stopped" [m/s]
  double gain = 4.0;            //!< hybrid mode: tip velocity per stylus displacement [1/s]
  double max_wait = 3.0;        //!< give up waiting for the robot to stop after this [s]
  //! Yaw steering towards an off-axis waypoint (turn, then drive forward), as a gain on the
  //! bearing angle [1]. 0 (default): the operator only aligns the tip's yaw and pitch with the
  //! goal's approach direction; on the ASIBOT-like arm yaw swings the whole arm about its base,
  //! so that alignment also brings the tip onto the approach line, and steering on top of it
  //! overshoots sideways.
  double steer = 0.0;
  //! While exploring the aid in training (set_exploring): factor on the preferred speed and
  //! rate, >= 1 (1: no exploration) [1]. Paper 5.4: "slightly above what they could normally
  //! control".
  double explore = 1.0;
  //! Comfortable level of aid: the operator ends the learning after a clean training trial in
  //! which the aid slowed the arm (r_max > 1) for at least this long; 0: never (learning stays
  //! on for all training trials) [s].
  double comfort = 0.0;

  // Decision model only (ignored by fixed-speed; see docs/operator-model.md for sources).
  double percept_lateral = 0.003;  //!< lateral position error sd per viewing distance [1]
  double depth_ratio = 10.0;       //!< depth (along the viewing axis) / lateral error sd [1]
  double choice_temp = 0.1;        //!< softmax temperature of the speed choice [s]
  double steer_tau = 0.3;          //!< steering law: peak speed <= free width / steer_tau [s]
  double stylus_x = 0.08;          //!< stylus range from its origin along x (tip x) [m]
  double stylus_z = 0.06;          //!< stylus range from its origin along z (tip z) [m]
  double risk_prior = 2.0;         //!< prior strength of the risk estimate [events]
  double risk_discount = 0.9;      //!< per-trial forgetting of the risk evidence [1]
  double near_miss = 0.01;         //!< clearance below which a pass counts as a near-miss [m]
  double trust0 = 0.5;             //!< trust in the aid at the start of a condition [1]
  double trust_up = 0.1;           //!< trust step towards 1 after a warned near-miss [1]
  double trust_down = 0.2;         //!< trust step towards 0 after an unwarned collision [1]
  double aid_effect = 0.5;         //!< believed share of collisions a trusted aid prevents [1]
  double trust_window = 1.0;       //!< a cue this recent counts as a warning [s]
  double rt_haptic = 0.14;         //!< reaction time to a kinesthetic cue [s]
  double rt_audio = 0.15;          //!< reaction time to an auditory cue [s]
  //! Every problem, e.g. "operator.speed must be > 0, got -1".
  Diagnostics validate(const SourceLoc& where = {}) const;
};

//! One parameter's distribution in a population: normal or lognormal (median and log-sd),
//! clipped to [min, max]. A constant is a normal with spread 0.
struct ParamDistribution {
  enum class Kind { kNormal, kLognormal };
  Kind kind = Kind::kNormal;
  double center = 0.0;  //!< mean (normal) or median (lognormal)
  double spread = 0.0;  //!< sd (normal) or sd of the log (lognormal)
  double min = -1e300, max = 1e300;
  std::string source;  //!< where the numbers come from (cited in the README)
};

//! A population of operators: a distribution per OperatorParams field (fields not named keep
//! the defaults). File format: calib/operators/population.yaml.
struct OperatorPopulation {
  std::vector<std::pair<std::string, ParamDistribution>> params;
  //! Draw one operator; fields named as in OperatorParams. Deterministic for the generator.
  OperatorParams draw(std::mt19937_64& rng) const;
};
//! Load and validate a population file (unknown fields, bad kinds, min > max, draws that would
//! not validate are reported as file:line). Throws ConfigError.
OperatorPopulation load_population(const std::string& path);
//! Names of the OperatorParams fields a population may set.
const std::vector<std::string>& operator_param_names();
//! The fields only the decision model reads (a fixed-speed run draws without them, so its
//! operators are the ones it drew before the decision model existed).
const std::vector<std::string>& decision_param_names();
//! The population without the decision model's fields.
OperatorPopulation without_decision_params(const OperatorPopulation& pop);

//! Which operator model drives the arm (experiment section `operator`).
enum class OperatorKind { kFixedSpeed, kDecision };
const char* to_string(OperatorKind k) noexcept;

//! How the decision model perceives the scene: the geometry (true clearances) and the two
//! cameras the paper's operators watched (4.3.2). Not owned.
struct OperatorPerception {
  const SceneGeometry* geometry = nullptr;  //!< nullptr: no obstacles perceived
  //! Fixed scene camera, optical frame (z along the view), world; has_scene_camera false: none.
  Eigen::Isometry3d wMc_scene = Eigen::Isometry3d::Identity();
  bool has_scene_camera = false;
  //! End-effector camera in the tip frame, optical frame (z along the view).
  Eigen::Isometry3d eMc_hand = default_hand_camera();
  double penalty = 10.0;  //!< collision penalty the operator was told [s] (paper 4.3.3)
  static Eigen::Isometry3d default_hand_camera();
};

//! The approach to a pre-grasp pose: distances back along the goal's approach axis (tip x) of
//! the intermediate waypoints, with their tolerances, and the final tolerances.
struct ApproachPlan {
  std::vector<double> standoffs{0.25, 0.08};   //!< [m], decreasing, > 0
  std::vector<double> tolerances{0.04, 0.02};  //!< per stand-off [m]
  double final_tolerance = 0.008;              //!< at the pre-grasp pose, tip x and z [m]
  //! At the pre-grasp pose, sideways (tip y, not commandable): beyond it the operator backs up
  //! to the last stand-off point and comes in again (at most 3 times per trial) [m]
  double lateral_tolerance = 0.012;
  double angle_tolerance = 0.08;  //!< approach-axis error at the goal [rad]
  double hold = 1.0;  //!< at the goal: wait this long (plus the delay estimate) for completion [s]
  Diagnostics validate(const SourceLoc& where = {}) const;
};

//! What the operator perceives at one tick (lagged by the caller).
struct Percept {
  Eigen::Isometry3d wMe = Eigen::Isometry3d::Identity();  //!< tip pose, world frame
  int collisions = 0;  //!< collision episodes seen so far in this trial
  double r_max = 0.0;  //!< the aid's ratio as fed back (0 when no aid) [1]
  //! Decision model: the aid's cue as noticed (r_max lagged further by the cue reaction time;
  //! 0 when no aid) [1].
  double r_cue = 0.0;
  //! Decision model: joint velocity per unit tip velocity along tip x (column 0) and tip z
  //! (column 1), each joint's row divided by its velocity limit; rows beyond the arm's joints
  //! zero. All zero: no arm limit known.
  Eigen::Matrix<double, 8, 2> arm = Eigen::Matrix<double, 8, 2>::Zero();
};

class OperatorModel {
 public:
  //! dt: control tick [s]; feedback: the haptic parameters (eq. 1, 2, 6). Throws ConfigError
  //! for invalid parameters.
  OperatorModel(const OperatorParams& params, const ApproachPlan& plan,
                const aid::FeedbackParams& feedback, double dt,
                OperatorKind kind = OperatorKind::kFixedSpeed);

  OperatorKind kind() const noexcept { return kind_; }
  //! Decision model: what it sees with (kept by pointer; must outlive the model).
  void set_perception(const OperatorPerception& perception) noexcept { perception_ = perception; }
  //! Decision model: the scene object to grasp (excluded from the clearances; -1: none).
  void set_target_object(int object) noexcept { target_object_ = object; }
  //! Decision model: the condition the next trials belong to (its own risk estimate and
  //! trust). key 0 is the familiarization; a key seen for the first time starts from the
  //! familiarization's risk evidence and trust0. `aided`: the operator knows an aid is on.
  void begin_condition(int key, bool aided) noexcept;
  static constexpr int kMaxConditions = 8;
  //! One condition's memory (decision model): discounted risk evidence and trust.
  struct ConditionState {
    bool used = false;
    bool aided = false;
    double events = 0.0, predicted = 0.0;  //!< discounted evidence [events]
    double trust = 0.5;                    //!< [0, 1]
    int successes = 0, failures = 0;       //!< this trial, applied at end_trial
  };
  //! What the operator carries from one trial to the next: the preferred speed (adapted by the
  //! fixed-speed model) and each condition's risk evidence and trust. Everything else starts
  //! anew with each trial (start_trial). Restored into another OperatorModel of the same
  //! parameters, that model goes on exactly as this one would.
  struct Memory {
    double speed = 0.0;  //!< [m/s]
    ConditionState conditions[kMaxConditions];
    int key = 0;
  };
  Memory memory() const noexcept;
  void restore(const Memory& memory) noexcept;
  //! Decision model: the risk estimate kappa of condition `key` (observed / predicted events).
  double risk(int key) const noexcept;
  //! Decision model: trust in the aid of condition `key`.
  double trust(int key) const noexcept;
  //! The condition key of the current trials (begin_condition).
  int condition_key() const noexcept { return key_; }
  //! Decision model: clean-up-free probes for tests: the expected-cost-optimal peak speed (no
  //! choice noise) of a sub-movement of amplitude `distance` [m] to tolerance `width` [m] with
  //! perceived clearance `clearance` [m] and perceptual clearance sd `sigma_percept` [m], under
  //! the current condition's risk and trust; `v_cap` the device/arm/steering cap [m/s].
  double optimal_speed(double distance, double width, double clearance, double sigma_percept,
                       double v_cap) const noexcept;
  //! Decision model: fused perceptual position covariance of a point p_w [m] seen with the tip
  //! at wMe (both cameras) [m^2].
  Eigen::Matrix3d perceptual_covariance(const Eigen::Vector3d& p_w,
                                        const Eigen::Isometry3d& wMe) const noexcept;
  //! Decision model: feed one sub-movement's outcome to the current condition's estimates as
  //! if it had been observed (tests; the model calls the same code). `predicted`: the model's
  //! predicted event probability; `event`: near-miss or collision; `warned`: a cue preceded it;
  //! `collision`: the event was a collision.
  void observe(double predicted, bool event, bool warned, bool collision) noexcept;
  //! Mean chosen peak speed of the sub-movements of the current trial [m/s] (decision model).
  double mean_speed() const noexcept { return speed_count_ > 0 ? speed_sum_ / speed_count_ : 0.0; }

  //! A new trial towards the pre-grasp pose wMgoal (world frame), noise seeded.
  void start_trial(const Eigen::Isometry3d& wMgoal, std::uint64_t seed) noexcept;
  //! One tick: the task-frame (tip) twist [m/s, rad/s] (only vx, vz, wy, wz non-zero) and the
  //! stylus displacement [m] that produced it. `aid_force`: whether F_prox is felt (aided
  //! conditions). kNonFinite (zero command) for a non-finite percept.
  Status command(double t, const Percept& percept, bool aid_force, model::Vector6& twist,
                 Eigen::Vector3d& stylus) noexcept;
  //! End of a trial with this many collision episodes: adapt the preferred speed.
  void end_trial(int collisions) noexcept;

  double speed() const noexcept { return speed_; }  //!< current preferred speed [m/s]
  //! Exploring the aid (training with learning on): speed and rate times params().explore.
  void set_exploring(bool on) noexcept { exploring_ = on; }
  bool exploring() const noexcept { return exploring_; }
  const OperatorParams& params() const noexcept { return p_; }
  int submovements() const noexcept { return submovements_; }  //!< in this trial
  //! Current phase name (plan, move, wait, hold, backoff) for logs and tests.
  const char* phase() const noexcept;
  //! Index of the waypoint aimed at (standoffs.size() = the pre-grasp pose).
  int waypoint() const noexcept { return waypoint_; }
  //! Last F_prox felt [N].
  const Eigen::Vector3d& force() const noexcept { return force_; }

 private:
  enum class Phase { kPlan, kMove, kWait, kHold, kBackoff };
  Eigen::Vector3d waypoint_position(int i) const noexcept;
  double waypoint_tolerance(int i) const noexcept;
  // Errors towards waypoint i from pose wMe: translation in the tip frame, rotation (pitch and
  // yaw about tip y, z, including steering towards the waypoint).
  void errors(const Eigen::Isometry3d& wMe, int i, Eigen::Vector3d& dp,
              Eigen::Vector2d& rot) const noexcept;
  void plan(double t, const Eigen::Isometry3d& wMe_true, const Percept& percept) noexcept;
  double fitts(double distance, double width) const noexcept;
  // Factor on the preferred speed and rate in this trial: caution after collisions, times the
  // explore factor while exploring the aid.
  double pace() const noexcept { return trial_factor_ * (exploring_ ? p_.explore : 1.0); }

  // Decision model.
  double clearance_at(const Eigen::Isometry3d& wMe, Eigen::Vector3d* closest) const noexcept;
  // Device and arm cap on the peak speed along tip x-z direction u [m/s].
  double speed_cap(const Eigen::Vector2d& u, const Percept& percept) const noexcept;
  double predicted_probability(double distance, double v_peak, double clearance,
                               double sigma_percept) const noexcept;
  double perceived_factor() const noexcept;
  void finish_submovement(double t) noexcept;
  void decide(double t, const Eigen::Isometry3d& wMe_seen, const Eigen::Vector3d& dp, double aim,
              double dxz, double theta, double w, const Percept& percept, double& speed) noexcept;

  OperatorKind kind_ = OperatorKind::kFixedSpeed;
  OperatorPerception perception_;
  int target_object_ = -1;
  ConditionState conditions_[kMaxConditions];
  int key_ = 0;
  Eigen::Vector3d percept_err_ = Eigen::Vector3d::Zero();  // this look's position error, world
  double clear_err_ = 0.0;                                 // this look's clearance error [m]
  double sub_predicted_ = 0.0;  // predicted event probability of the current sub-movement
  double sub_min_clear_ = 1e9;  // smallest clearance seen during it
  bool sub_open_ = false;       // a decided sub-movement whose outcome is pending
  bool sub_collided_ = false;
  bool sub_warned_ = false;  // a cue was noticed shortly before it started
  double last_t_ = 0.0;
  double last_frame_t_ = -1e9;  // last video frame whose clearance was judged
  double last_cue_t_ = -1e9;    // last time a cue was noticed
  double r_cue_prev_ = 0.0;
  double speed_sum_ = 0.0;
  int speed_count_ = 0;
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};

  OperatorParams p_;
  ApproachPlan plan_;
  aid::FeedbackParams feedback_;
  double dt_;
  double speed_;
  Eigen::Isometry3d wMgoal_ = Eigen::Isometry3d::Identity();
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  Phase phase_ = Phase::kPlan;
  int waypoint_ = 0;
  double tol_scale_ = 1.0;  // tightened when the goal is "reached" but not completed
  double trial_factor_ = 1.0;
  bool exploring_ = false;
  int collisions_seen_ = 0;
  int submovements_ = 0;
  int backups_ = 0;
  bool primary_ = true;
  // The current sub-movement.
  double t0_ = 0.0, mt_ = 1.0;
  double amp_ = 0.0, rot_amp_ = 0.0, gain_err_ = 1.0;
  Eigen::Vector2d dir_err_ = Eigen::Vector2d::Zero();  // added to the unit x-z direction
  double rot_gain_err_ = 1.0;
  Eigen::Vector2d last_dir_ = Eigen::Vector2d::UnitX();      // tip x-z direction of the last move
  Eigen::Vector2d backoff_dir_ = -Eigen::Vector2d::UnitX();  // tip x-z direction of a retreat
  double wait_start_ = 0.0;
  Eigen::Vector3d last_seen_ = Eigen::Vector3d::Zero();
  double seen_speed_ = 0.0;
  bool have_seen_ = false;
  Eigen::Vector3d force_ = Eigen::Vector3d::Zero();
};

}  // namespace skinaid::sim
