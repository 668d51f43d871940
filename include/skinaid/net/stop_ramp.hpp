#pragma once
//! \file stop_ramp.hpp
//! Controlled stop: from the last executed velocity to rest within a deceleration limit and a
//! guaranteed time bound, used whenever no valid command is in force (silence, stale, disabled,
//! NaN).
//!
//! Profile. All axes decelerate together along the same direction (the arm stops on the path it
//! was following, joint space or Cartesian), linearly in time:
//!   v_i(t) = v0_i * max(0, 1 - (t - t0) / T_stop)
//!   T_stop = max_i |v0_i| / a_i                             [s]
//! where a_i [rad/s^2 per joint, or m/s^2 (vx vy vz) and rad/s^2 (wx wy wz) for a twist] is the
//! axis' deceleration limit. Each axis then decelerates at |v0_i| / T_stop <= a_i (the slowest-
//! to-stop axis exactly at its limit), and v(t) is exactly 0 for t >= t0 + T_stop.
//! Worst case: T_stop <= max_i v_max_i / a_i, with v_max_i the axis' velocity limit; the
//! distance covered while stopping is |v0_i| T_stop / 2 <= v_max_i^2 / (2 a_i) per axis when
//! all a_i are equal, in general <= v_max_i * max_j(v_max_j / a_j) / 2.
//! Sampled at ticks, the change between two samples dt apart is at most a_i dt per axis (the
//! profile is linear and clipped at zero, so clipping only reduces the change).
//!
//! Usage per control tick:
//!   if (command in force) { execute(v); ramp.track(v, n, now); }
//!   else                  { ramp.velocity_at(now, v, n); execute(v); }
//! The first velocity_at() after track() starts the ramp from the tracked velocity at that time;
//! later calls continue it; a new track() cancels it. Before any track(), or after the ramp
//! ended (then running() is false and the start velocity is forgotten), velocity_at() writes
//! zeros (rest) until the next track().
//!
//! Every method except the constructor is noexcept and allocates nothing.

#include <array>
#include <cstddef>
#include <vector>

#include "skinaid/core/diagnostics.hpp"
#include "skinaid/core/status.hpp"

namespace skinaid::net {

//! Most axes a StopRamp handles (joints of the arm, or 6 for a twist).
inline constexpr std::size_t kMaxRampAxes = 8;

struct StopRampParams {
  //! Deceleration limit per axis [rad/s^2 per joint, or m/s^2 / rad/s^2 for a twist], each
  //! finite and > 0. One value applies to every axis; otherwise one per axis.
  std::vector<double> deceleration{2.0};
  //! Velocity limit per axis used for the documented worst case stop_time_bound() [same units
  //! as the velocity, /s], each finite and > 0; one value for all or one per axis.
  std::vector<double> max_velocity{1.0};

  //! Every problem, each as "stop_ramp.<field> must be ..., got <value>". With axes > 0 also
  //! checks that each list has 1 or `axes` entries.
  Diagnostics validate(std::size_t axes = 0, const SourceLoc& where = {}) const;
};

class StopRamp {
 public:
  //! axes in 1..kMaxRampAxes. Throws ConfigError when params do not validate for `axes`.
  StopRamp(const StopRampParams& params, std::size_t axes);

  //! Record the velocity executed at robot time now [s] (cancels a running ramp).
  //! kSizeMismatch when n != axes(); kNonFinite when v or now holds NaN/inf: then the tracked
  //! velocity becomes 0 (a later ramp starts and ends at rest). State otherwise unchanged.
  Status track(const double* v, std::size_t n, double now) noexcept;

  //! Start a ramp at robot time now [s] from the tracked velocity (no-op if one is running).
  //! kNonFinite for a non-finite now.
  Status start(double now) noexcept;

  //! Velocity to execute at robot time now [s], written to out[0..n). Starts the ramp if none is
  //! running. kSizeMismatch when n != axes() (out untouched); kNonFinite for a non-finite now
  //! (out set to 0, the safe value). Time running backwards holds the current value.
  Status velocity_at(double now, double* out, std::size_t n) noexcept;

  //! Jump to rest immediately (e.g. after an arm fault); the next velocity_at() writes zeros.
  void reset() noexcept;

  //! A ramp is in progress (started and not yet at zero).
  bool running() const noexcept { return running_; }
  //! True when the last velocity_at() wrote zeros, or nothing has moved since reset/construction.
  bool at_rest() const noexcept { return at_rest_; }
  //! T_stop of the running (or next) ramp = max_i |v0_i| / a_i [s].
  double stop_time() const noexcept;
  //! Robot time at which the running ramp reaches zero [s] (start + stop_time()).
  double stop_deadline() const noexcept { return t0_ + T_; }
  //! Documented worst case max_i v_max_i / a_i [s].
  double stop_time_bound() const noexcept;
  double deceleration(std::size_t axis) const noexcept { return a_[axis]; }  //!< a_i
  std::size_t axes() const noexcept { return axes_; }

 private:
  std::size_t axes_;
  std::array<double, kMaxRampAxes> a_{};     // deceleration limits
  std::array<double, kMaxRampAxes> vmax_{};  // velocity limits
  std::array<double, kMaxRampAxes> v0_{};    // tracked / ramp start velocity
  bool running_ = false;
  bool at_rest_ = true;
  double t0_ = 0.0;    // ramp start [s]
  double T_ = 0.0;     // ramp duration [s]
  double last_ = 0.0;  // last velocity_at() time [s]
};

//! The bound on what actually reaches the arm during a stop. The StopRamp shapes the command
//! the aid sees; the aid then scales it (qdot_out = qdot_cmd / r_max), and when the aid
//! relaxes (r_max falls) the sent speed could rise while the ramp falls. StopEnvelope sits
//! after the aid (and after every other limiter), on the joint velocities sent to the arm:
//!   no stop:      pass(v)  -- v is sent unchanged and becomes the envelope E = |v|
//!   during stop:  limit(v) -- v is scaled by one factor s in [0, 1] (direction kept) so that
//!                 |s v| <= E, then E = |s v|
//! |.| is the Euclidean norm over the axes [rad/s]. So during a stop the sent speed never
//! increases from one tick to the next, and it is 0 once the ramp's command (hence the aid's
//! output) is 0: the ramp's stop_time_bound() still bounds the stop. Non-finite input is sent as
//! zero (kNonFinite) and the envelope drops to 0. Allocation-free, noexcept.
class StopEnvelope {
 public:
  //! axes in 1..kMaxRampAxes; throws ConfigError otherwise.
  explicit StopEnvelope(std::size_t axes);

  //! Not stopping: v passes unchanged and sets the envelope. kSizeMismatch when n != axes();
  //! kNonFinite (v zeroed, envelope 0) for a non-finite entry.
  Status pass(double* v, std::size_t n) noexcept;
  //! Stopping: scale v so its speed does not exceed the envelope, which follows it down.
  Status limit(double* v, std::size_t n) noexcept;
  //! At rest (e.g. after a fault or the watchdog zeroed the arm): envelope 0.
  void reset() noexcept { envelope_ = 0.0; }

  double envelope() const noexcept { return envelope_; }  //!< E [rad/s]
  std::size_t axes() const noexcept { return axes_; }

 private:
  Status apply(double* v, std::size_t n, bool stopping) noexcept;

  std::size_t axes_;
  double envelope_ = 0.0;
};

}  // namespace skinaid::net
