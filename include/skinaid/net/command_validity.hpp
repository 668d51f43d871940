#pragma once
//! \file command_validity.hpp
//! Command validity under variable delay (robot side): which received operator command may be
//! executed now, and for how long.
//!
//! A TimedCommand carries an operator session id, a sequence number, its send time on the
//! operator clock, a time-to-live (TTL) and the dead-man enable. CommandGate::submit() checks
//! each received command, in this fixed order (the first failing check decides the verdict):
//!   1. space / axis count differ from the gate's          -> kSizeMismatch (ignored entirely)
//!   2. any velocity, send_time or ttl is NaN or infinite  -> kNonFinite: STOP (the sequence
//!      window is not touched)
//!   3. session differs from the gate's session            -> kNewSession when the command
//!      announces a new session (enable released) while no command is in force and the arm is
//!      at rest, and it passes checks 6-9 (valid TTL, clock, fresh): the sequence window
//!      restarts at its sequence (a stop, enable is released); otherwise kWrongSession
//!      (dropped, no state change; checks 4-5 do not apply). Before the first session is
//!      adopted every command is judged by this rule.
//!   4. sequence <= the last sequence seen                 -> kDuplicate (equal) or kReordered
//!      (lower: reordered, late or replayed); dropped, counted, the command in force is untouched
//!   5. sequence - last > max_sequence_jump + max_sequence_rate * (now - t_last)
//!                                                         -> kSequenceJump (dropped, no state
//!      change; t_last is the robot time the last sequence was taken)
//!   6. ttl <= 0 or ttl > max_ttl                          -> kTtlInvalid: STOP
//!   7. no valid clock estimate (and require_clock_sync)   -> kNoClockSync: STOP
//!   8. optimistic age < -future_tolerance                 -> kFromFuture: STOP
//!   9. conservative age >= ttl                            -> kStale: STOP
//!   -- from here on the command is fresh and in sequence: its sequence becomes the last seen
//!      (no rejected sample of checks 1-9 ever advances the window) --
//!  10. enable == false                                    -> kDisabled: STOP (clears the
//!      release requirement below)
//!  11. a release is required (see below)                  -> kNeedsRelease: STOP
//!  12. travel bound exceeded, travel_policy = kReject     -> kTravelExceeded: STOP
//!  13. otherwise                                          -> kAccepted, or kAcceptedClamped when
//!      the speed limit or the travel bound scaled the velocity down
//! Ages on the robot clock, with the clock estimate (offset, uncertainty u) of clock_sync.hpp:
//!   age_conservative = now - (send_time + offset) + u      age_optimistic = ... - u      [s]
//! An accepted command is in force until its expiry (robot clock, fixed at acceptance):
//!   expiry = send_time + offset + ttl - u                                                  [s]
//! so its conservative age stays below ttl while it runs. command_at(now) returns it while
//! now < expiry; at the first call with now >= expiry the gate counts kExpired (silence or
//! delay past TTL) and returns nullptr from then on.
//!
//! STOP means: no command in force (command_at() returns nullptr, the caller runs the
//! StopRamp of stop_ramp.hpp) and the gate is latched. A stop for any reason but kDisabled is
//! a fault (as are kExpired and fault() from the station: skin, depth, watchdog, overruns):
//! after a fault the arm moves again only after the operator released enable (a fresh,
//! in-sequence command with enable false) and pressed it again (a fresh enabled command).
//! The gate starts in that state: the first motion needs a release first. A replayed old
//! command can never re-start the arm (check 4), and a command with a forged huge sequence
//! cannot lock the operator out (check 5).
//!
//! Speed limit. Every accepted velocity is scaled down by one factor (direction kept) so that
//! |v_i| <= stop_ramp.max_velocity_i on every axis: the stop ramp's stop_time_bound() then
//! bounds every stop.
//!
//! Travel bound (the distance one command can move the arm). Let s = the speed of the command:
//!   twist (vx vy vz [m/s], wx wy wz [rad/s]): |v_lin| ttl <= max_linear_travel [m] and
//!                                            |w| ttl <= max_angular_travel [rad]
//!   joint velocities [rad/s]:                 max_i |qdot_i| ttl <= max_joint_travel [rad]
//! kClamp scales the whole velocity vector by one factor (direction kept) so the bound holds
//! with equality; kReject refuses the command (and stops). Since a command runs for at most
//! ttl, the motion on one command is at most the travel bound plus the stop ramp's distance
//! (stop_ramp.hpp).
//!
//! CommandDelayInjector (experiments): holds received commands for the paper's variable delay
//! D(t) (sim::DelayProcess, command path share) before they reach the gate, in order.
//!
//! Loop safety: submit(), command_at(), the injector's push()/pop()/advance() are noexcept and
//! allocate nothing; constructors and the YAML readers throw ConfigError.

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "skinaid/core/diagnostics.hpp"
#include "skinaid/core/status.hpp"
#include "skinaid/net/clock_sync.hpp"
#include "skinaid/net/stop_ramp.hpp"
#include "skinaid/sim/delay.hpp"

namespace YAML {
class Node;
}

namespace skinaid {
class YamlReader;
}

namespace skinaid::net {

//! Most velocity entries in one command.
inline constexpr std::size_t kMaxCommandAxes = 8;

//! Largest TTL the command message carries: its ttl_ns field is a uint32 of nanoseconds [s].
inline constexpr double kMaxWireTtl = 4294967295e-9;

//! What the velocity entries of a command mean.
enum class CommandSpace : std::uint8_t {
  kTwist,  //!< end-effector twist vx vy vz [m/s] wx wy wz [rad/s] (6 entries)
  kJoint,  //!< joint velocities [rad/s] (1..kMaxCommandAxes entries)
};

//! What to do with a command over the travel bound.
enum class TravelPolicy : std::uint8_t {
  kClamp,   //!< scale the velocity down to the bound (accepted, verdict kAcceptedClamped)
  kReject,  //!< refuse it (verdict kTravelExceeded, stops)
};

//! One received operator command.
struct TimedCommand {
  std::uint32_t session = 0;  //!< operator session id (random per operator start)
  //! Opaque key of the sender (the robot station: the DDS participant that wrote it), for the
  //! station's per-participant clock estimate; the gate does not read it.
  std::uint64_t source = 0;
  std::uint64_t sequence = 0;  //!< strictly increasing per operator session
  double send_time = 0.0;      //!< time the operator sent it [s, operator clock]
  double ttl = 0.0;            //!< time-to-live from send_time [s], in (0, max_ttl]
  bool enable = false;         //!< dead-man: true while the operator holds the enable
  CommandSpace space = CommandSpace::kTwist;
  std::uint8_t axes = 6;  //!< entries of velocity in use
  //! twist [m/s, rad/s] or joint velocities [rad/s]; entries >= axes are ignored
  std::array<double, kMaxCommandAxes> velocity{};
};

//! Verdict of CommandGate::submit(), plus kExpired (the event of a command running out).
enum class GateReason : std::uint8_t {
  kAccepted = 0,     //!< in force until its expiry
  kAcceptedClamped,  //!< in force, velocity scaled down to the travel bound
  kSizeMismatch,     //!< wrong space or axis count; ignored (no state change)
  kNonFinite,        //!< NaN/inf velocity, send_time or ttl; stops
  kDuplicate,        //!< same sequence as the last seen; dropped
  kReordered,        //!< lower sequence (reordered, late, replayed); dropped
  kDisabled,         //!< enable released; stops
  kTtlInvalid,       //!< ttl <= 0 or > max_ttl; stops
  kNoClockSync,      //!< no valid clock estimate yet; stops
  kFromFuture,       //!< sent "after now" beyond future_tolerance (clock estimate wrong); stops
  kStale,            //!< arrived with conservative age >= ttl; stops
  kTravelExceeded,   //!< speed x ttl over the travel bound (kReject policy); stops
  kExpired,          //!< event: the command in force reached its expiry (silence / late)
  kWrongSession,     //!< from another operator session, not announced at rest; dropped
  kNewSession,       //!< a new operator session announced at rest (enable released); stops
  kSequenceJump,     //!< sequence too far ahead of the last one; dropped
  kNeedsRelease,     //!< enabled, but enable was not released since the last fault; stops
  kFault,            //!< event: the station stopped the gate for a fault (fault())
};
inline constexpr GateReason kLastGateReason = GateReason::kFault;
inline constexpr std::size_t kGateReasonCount = static_cast<std::size_t>(kLastGateReason) + 1;

//! Short stable name, e.g. "accepted", "stale", "reordered". Never nullptr.
const char* to_string(GateReason reason) noexcept;
const char* to_string(CommandSpace space) noexcept;
const char* to_string(TravelPolicy policy) noexcept;
//! True for kAccepted and kAcceptedClamped.
constexpr bool accepted(GateReason r) noexcept {
  return r == GateReason::kAccepted || r == GateReason::kAcceptedClamped;
}

//! Delay injection for experiments (off by default).
struct DelayInjectionParams {
  bool enabled = false;
  sim::DelayParams delay;  //!< D(t); the command path gets command_share * D(t)
  double dt = 0.02;        //!< step of the delay process = control period [s], > 0
  std::uint64_t seed = 1;  //!< seed of the delay process
  int capacity = 256;      //!< commands in flight, >= 1 [commands]
};

//! The `command_validity:` section of a robot station config.
struct CommandValidityParams {
  CommandSpace space = CommandSpace::kTwist;
  int axes = 6;  //!< velocity entries per command (6 for kTwist) [1]
  //! largest accepted time-to-live [s], in (0, kMaxWireTtl] (the wire field's range)
  double max_ttl = 1.0;
  double future_tolerance = 0.05;    //!< slack for send times ahead of the robot clock [s], >= 0
  bool require_clock_sync = true;    //!< false: a missing estimate is used as offset 0, u 0
  double max_linear_travel = 0.05;   //!< |v_lin| ttl bound [m], > 0
  double max_angular_travel = 0.25;  //!< |w| ttl bound [rad], > 0
  double max_joint_travel = 0.25;    //!< max_i |qdot_i| ttl bound [rad], > 0
  //! Sequence numbers one command may skip beyond the last one, plus max_sequence_rate per
  //! second since then [samples], >= 1
  double max_sequence_jump = 1000.0;
  //! Highest operator command rate the jump bound allows for [samples/s], >= 0
  double max_sequence_rate = 2000.0;
  TravelPolicy travel_policy = TravelPolicy::kClamp;
  ClockSyncParams clock_sync;
  StopRampParams stop_ramp;  //!< validated for its own list lengths; axes checked by StopRamp
  DelayInjectionParams delay_injection;
  SourceLoc loc;  //!< the section's location when read from YAML

  //! Every problem at once ("command_validity.<field> must be ..., got ...").
  Diagnostics validate() const;
};

//! Read a `command_validity:` map node into out (defaults for absent keys). Unknown keys and
//! bad values are recorded in reader.diagnostics() as file:line messages; returns false then.
//! Does not throw for bad values (only yaml-cpp internals could).
bool read_command_validity(YamlReader& reader, const YAML::Node& node, CommandValidityParams& out);

//! Load the `command_validity:` section of a YAML file (other top-level keys are left to their
//! own readers; a missing section gives the defaults). Returns only a set that validates;
//! throws ConfigError with file:line messages otherwise.
CommandValidityParams load_command_validity_params(const std::string& path);

//! The robot-side gate (see the file comment for the rules and their order).
class CommandGate {
 public:
  //! Throws ConfigError when params do not validate.
  explicit CommandGate(const CommandValidityParams& params);

  //! Check a command received (or released by the delay injector) at robot time now [s], with
  //! the current clock estimate. Counts the verdict and returns it. Never throws.
  GateReason submit(const TimedCommand& command, double now, const ClockEstimate& clock) noexcept;

  //! The command to execute at robot time now [s] (velocity possibly clamped), or nullptr when
  //! none is in force (run the stop ramp). Counts kExpired once per expiring command.
  const TimedCommand* command_at(double now) noexcept;

  //! Stop now as if enable had been released (e.g. the station shuts down); latches.
  void stop() noexcept;
  //! Stop now for a fault outside the gate (skin, depth, watchdog, overruns): latches, counts
  //! kFault and requires enable released and pressed again before the arm moves.
  void fault() noexcept;
  //! Whether the arm is at rest now (the station tells the gate each tick; a new operator
  //! session is adopted only at rest). True at construction.
  void set_arm_at_rest(bool at_rest) noexcept { arm_at_rest_ = at_rest; }
  //! A release of enable is required before the next enabled command is accepted.
  bool needs_release() const noexcept { return needs_release_; }
  //! The adopted operator session (valid when has_session()).
  std::uint32_t session() const noexcept { return session_; }
  bool has_session() const noexcept { return has_session_; }
  //! Forget the session, the sequence history and the command in force; the next session must
  //! be announced again. Counters kept.
  void reset_session() noexcept;

  bool in_force() const noexcept { return in_force_; }  //!< a command is in force
  //! True after a stop until the next accepted command.
  bool latched() const noexcept { return latched_; }
  //! Why the arm last stopped (kAccepted when it never stopped since construction).
  GateReason stop_reason() const noexcept { return stop_reason_; }
  double expiry() const noexcept { return expiry_; }  //!< expiry of the command in force [s]
  //! Conservative age of the command in force at acceptance [s].
  double accepted_age() const noexcept { return accepted_age_; }
  bool has_sequence() const noexcept { return has_sequence_; }
  std::uint64_t last_sequence() const noexcept { return last_sequence_; }
  std::uint64_t count(GateReason reason) const noexcept {
    return counts_[static_cast<std::size_t>(reason)];
  }
  //! Submitted commands that were not accepted (every verdict except the accepted ones and
  //! kNewSession).
  std::uint64_t rejected() const noexcept;
  const CommandValidityParams& params() const noexcept { return params_; }

 private:
  GateReason finish(GateReason reason) noexcept;
  void halt(GateReason reason) noexcept;
  void take_sequence(std::uint64_t sequence, double now) noexcept;

  CommandValidityParams params_;
  TimedCommand current_{};
  bool in_force_ = false;
  bool latched_ = true;
  GateReason stop_reason_ = GateReason::kAccepted;
  double expiry_ = 0.0;
  double accepted_age_ = 0.0;
  bool has_sequence_ = false;
  std::uint64_t last_sequence_ = 0;
  double sequence_time_ = 0.0;  // robot time the last sequence was taken [s]
  bool has_session_ = false;
  std::uint32_t session_ = 0;
  bool needs_release_ = true;
  bool arm_at_rest_ = true;
  std::array<double, kMaxCommandAxes> speed_limit_{};  // per axis [axis units]
  std::array<std::uint64_t, kGateReasonCount> counts_{};
};

//! Holds received commands for the experiment's variable delay before the gate, in order:
//! a command pushed at t with delay d is released at max(t + d, previous release time).
class CommandDelayInjector {
 public:
  //! Throws ConfigError when params do not validate (capacity, dt, delay parameters).
  explicit CommandDelayInjector(const DelayInjectionParams& params);

  //! Advance the delay process one step (call once per control tick); returns the new
  //! command-path delay [s].
  double advance() noexcept;
  //! Command-path delay currently applied by push(command, now) [s].
  double current_delay() const noexcept { return process_.command_delay(); }

  //! Hold a command received at robot time now [s] for current_delay().
  //! kOutOfRange when full (dropped, counted); kNonFinite for a non-finite now.
  Status push(const TimedCommand& command, double now) noexcept;
  //! Same with an explicit delay [s] (>= 0; kInvalidArgument otherwise).
  Status push(const TimedCommand& command, double now, double delay) noexcept;
  //! Release the oldest command whose release time is <= now [s]; false when none is due.
  //! Call in a loop to drain every due command, each to CommandGate::submit().
  bool pop(double now, TimedCommand& out) noexcept;

  std::size_t size() const noexcept { return size_; }  //!< commands held
  std::uint64_t dropped() const noexcept { return dropped_; }
  //! Release time of the oldest held command [s] (+inf when empty).
  double next_release() const noexcept;

 private:
  struct Slot {
    TimedCommand command{};
    double release = 0.0;
  };
  sim::DelayProcess process_;
  std::vector<Slot> slots_;
  std::size_t head_ = 0;
  std::size_t size_ = 0;
  double last_release_;
  std::uint64_t dropped_ = 0;
};

}  // namespace skinaid::net
