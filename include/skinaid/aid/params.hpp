#pragma once
//! \file params.hpp
//! Parameters of the adaptive aid (paper sections 3.3-3.4), one struct per stage, loaded from
//! YAML (`calib/aid/*.yaml`) and validated as a whole before anything is applied.
//!
//! Stability of the learning rule (equation 4). Per step, with the update scaled by
//! dt / reference_dt, a = (gamma/m)(dt/reference_dt) and p the link's proximity inputs:
//!     w_k <- w_k + a (eta o_k p - eps w_k)   on connected pairs, o_k = c_k + w_k . p
//! With no collision (c_k = 0) this is w_k <- (I - a eps I + a eta p p^T) w_k, whose
//! eigenvalues are 1 - a eps (across p) and 1 - a (eps - eta |p|^2) (along p). The weights
//! decay monotonically to zero in the 2-norm, for every input, iff
//!     eta * m_conn * p_max^2 < eps      (the positive feedback through o_k is weaker than the
//!                                         discount even with all connected inputs saturated)
//!     a * eps <= 1                      (no sign flip / overshoot in one step)
//! where m_conn is the largest number of proximity inputs connected to one virtual sensor and
//! p_max the largest proximity input (1 with normalised inputs). validate() checks the second
//! condition and the single-input form of the first; validate_for() checks both on a layout.

#include <limits>
#include <map>
#include <string>

#include "skinaid/aid/audio.hpp"
#include "skinaid/core/diagnostics.hpp"
#include "skinaid/skin/layout.hpp"

namespace skinaid::aid {

//! Equation 4 and when it runs.
struct LearningParams {
  bool enabled = true;         //!< learn while true (training), frozen when false (use)
  double gamma = 0.08;         //!< learning rate gamma [1 per reference step]
  double eta = 0.01;           //!< Hebbian gain eta [1]
  double epsilon = 0.2;        //!< discount (forgetting) eps [1]
  double reference_dt = 0.02;  //!< step the rate refers to [s] (paper: ~50 Hz simulation)
  //! Largest value a learned weight may reach [1]; infinity (the default, the paper's eq. 4)
  //! for none. With a cap, proximity alone never slows motion along d_k below about
  //! 1 / (beta (eps_k + w_max sum p)) however hard or long a training contact was.
  double w_max = std::numeric_limits<double>::infinity();
};

//! Relative tolerance on LearningParams::w_max for weights learned at the cap: the network
//! stores W / scale, so a capped weight reads back as scale * (w_max / scale), which may exceed
//! w_max by a rounding error.
constexpr double kWeightCapSlack = 1e-12;
//! True when the weight `w` [1] is within the cap `w_max` [1] (with kWeightCapSlack). False for
//! NaN.
inline bool within_weight_cap(double w, double w_max) noexcept {
  return w <= w_max * (1.0 + kWeightCapSlack);
}

//! How raw skin readings become network inputs.
enum class ProximityInput {
  kNormalized,  //!< p = (s - s_far) / (s_near - s_far) clamped to [0, 1]: 0 nothing in range
  kRaw,         //!< p = the sensor signal itself (the paper feeds GP2D120 voltages)
};

struct InputParams {
  double taxel_scale = 1.0;          //!< c_i = taxel_scale * taxel force [1/N]
  double collision_threshold = 0.0;  //!< a taxel collides when its c_i exceeds this [1]
  ProximityInput proximity = ProximityInput::kNormalized;
  double proximity_max = 1.0;  //!< largest proximity input p_max [input units], for stability
  std::string sensors_dir;     //!< response models (for normalisation); empty: <calib>/sensors
};

//! Algorithm 1: r_k = (alpha + beta proj_k) / e_k, e_k = 1 / (eps_k + o_k) (equation 5).
struct RatioParams {
  double alpha = 0.0;       //!< alpha_proj [1]; the paper uses 0 (limit only towards obstacles)
  double beta = 100.0;      //!< beta_proj [s/m]; proj_k is a velocity [m/s]
  double epsilon_k = 0.01;  //!< default eps_k of equation 5 [input units], > 0
  std::map<std::string, double> epsilon_k_overrides;  //!< per virtual sensor id
};

//! Which joints a ratio limits.
enum class LimiterMode {
  kGlobal,   //!< paper: qdot_out = qdot / r_max on every joint when r_max > 1
  kPerLink,  //!< extension A: a link's ratio limits only the joints that move that link
};

struct LimiterParams {
  LimiterMode mode = LimiterMode::kGlobal;
};

//! Haptic feedback, equations 1, 2 and 6, opposing the stylus displacement dP.
//!   F_spring = -k_spring dP,  F_prox = -r_norm k_prox (.) dP/|dP|,
//!   r_norm = clamp((r_max - 1) / (r_sat - 1), 0, 1).
struct FeedbackParams {
  double k_spring = 100.0;                                  //!< [N/m]
  Eigen::Vector3d k_prox = Eigen::Vector3d::Constant(2.0);  //!< per axis [N]
  double r_sat = 4.0;              //!< r_max at which F_prox reaches k_prox [1], > 1
  double min_displacement = 1e-4;  //!< below this |dP| the direction is undefined: F_prox = 0 [m]
};

//! Extension B, direction-aware time to collision (off by default). When enabled, for each
//! virtual sensor k with a co-located proximity sensor measuring distance d_k:
//!   proj_k <= 0 (moving away)          -> r_k = 0, whatever alpha is;
//!   proj_k > 0, TTC_k = d_k / proj_k   -> r_k = Alg1 * max(1, tau_ref / TTC_k).
//! Sensors measuring nothing in range keep Algorithm 1 for closing motion.
struct TtcParams {
  bool enabled = false;
  double tau_ref = 0.5;  //!< time to collision below which the ratio is amplified [s]
};

//! Speed and separation envelope (ISO/TS 15066 speed and separation monitoring style) after
//! the learned limiter; off by default, so the paper's aid is unchanged (docs/ssm.md). For each
//! monitored point (every proximity sensor, IR or depth input, along its viewing direction; every
//! touching taxel along its outward normal) the speed toward the obstacle may not exceed
//!     v_allow(d) = largest v >= 0 with v T_r + v^2 / (2 a_stop) <= d - Z_d
//!                = 2 (d - Z_d) / (T_r + sqrt(T_r^2 + 2 (d - Z_d) / a_stop))   (d > Z_d), else 0,
//! where T_r = sensor_period + loop_period + latency. The whole joint velocity vector is scaled
//! by one factor in [0, 1], so the direction is kept and no joint ever speeds up.
struct SsmParams {
  bool enabled = false;
  double sensor_period = 0.02;  //!< time between two readings of a sensor [s], >= 0
  double loop_period = 0.02;    //!< control tick the envelope runs at [s], > 0
  //! Reading to the arm acting on the command, beyond both periods [s], >= 0.
  double latency = 0.01;
  //! a_stop, the deceleration the arm is guaranteed to brake at [m/s^2], > 0.
  double stop_deceleration = 1.0;
  double uncertainty = 0.02;  //!< Z_d, distance measurement uncertainty [m], >= 0
  bool contact = true;        //!< a touching taxel (c_i above the threshold) is an obstacle at 0 m

  //! T_r [s]: how long the arm may keep a speed before braking begins.
  double reaction_time() const noexcept { return sensor_period + loop_period + latency; }
  //! How old a reading can be when a tick uses it [s] (sensor_period + latency); the envelope
  //! subtracts its own motion over that time from the measured distance.
  double measurement_age() const noexcept { return sensor_period + latency; }
};

//! Where each section was read from (line of the section's map), for messages.
struct AidParamsOrigins {
  SourceLoc learning, inputs, ratio, limiter, feedback, ttc, audio, ssm;
};

struct AidParams {
  LearningParams learning;
  InputParams inputs;
  RatioParams ratio;
  LimiterParams limiter;
  FeedbackParams feedback;
  TtcParams ttc;
  AudioParams audio;
  //! Off by default and in calib/aid/paper-exp*.yaml. A station turns it on by setting
  //! ssm.enabled (and its own timings) on the loaded AidParams before building the controller.
  SsmParams ssm;
  std::string scenario = "default";  //!< weight-set name
  SourceLoc loc;                     //!< the file (line 1) or empty when built in code
  AidParamsOrigins origins;          //!< section lines, filled by load_aid_params()

  //! Every error at once (see the stability note above, single-input form).
  Diagnostics validate() const;
  //! validate() plus the full stability condition on a layout (largest connected fan-in).
  Diagnostics validate_for(const skin::SkinLayout& layout) const;
};

//! Load and validate `path`; nothing is returned unless every value is valid. Throws
//! ConfigError with `file:line: ...` messages.
AidParams load_aid_params(const std::string& path);

//! Largest number of proximity inputs connected to one virtual sensor in the layout.
int max_connected_inputs(const skin::SkinLayout& layout);

const char* to_string(LimiterMode mode) noexcept;
const char* to_string(ProximityInput mode) noexcept;

}  // namespace skinaid::aid
