#include "skinaid/net/command_validity.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "skinaid/core/yaml.hpp"

namespace skinaid::net {

namespace {

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

}  // namespace

const char* to_string(GateReason reason) noexcept {
  switch (reason) {
    case GateReason::kAccepted:
      return "accepted";
    case GateReason::kAcceptedClamped:
      return "accepted_clamped";
    case GateReason::kSizeMismatch:
      return "size_mismatch";
    case GateReason::kNonFinite:
      return "non_finite";
    case GateReason::kDuplicate:
      return "duplicate";
    case GateReason::kReordered:
      return "reordered";
    case GateReason::kDisabled:
      return "disabled";
    case GateReason::kTtlInvalid:
      return "ttl_invalid";
    case GateReason::kNoClockSync:
      return "no_clock_sync";
    case GateReason::kFromFuture:
      return "from_future";
    case GateReason::kStale:
      return "stale";
    case GateReason::kTravelExceeded:
      return "travel_exceeded";
    case GateReason::kExpired:
      return "expired";
    case GateReason::kWrongSession:
      return "wrong_session";
    case GateReason::kNewSession:
      return "new_session";
    case GateReason::kSequenceJump:
      return "sequence_jump";
    case GateReason::kNeedsRelease:
      return "needs_release";
    case GateReason::kFault:
      return "fault";
  }
  return "unknown";
}

const char* to_string(CommandSpace space) noexcept {
  switch (space) {
    case CommandSpace::kTwist:
      return "twist";
    case CommandSpace::kJoint:
      return "joint";
  }
  return "unknown";
}

const char* to_string(TravelPolicy policy) noexcept {
  switch (policy) {
    case TravelPolicy::kClamp:
      return "clamp";
    case TravelPolicy::kReject:
      return "reject";
  }
  return "unknown";
}

// ---------------------------------------------------------------------------------------------
// Parameters

Diagnostics CommandValidityParams::validate() const {
  Diagnostics d;
  const SourceLoc& w = loc;
  if (space == CommandSpace::kTwist && axes != 6) {
    d.add(w, "command_validity.axes must be 6 for a twist command, got " + std::to_string(axes));
  }
  if (space == CommandSpace::kJoint && (axes < 1 || axes > static_cast<int>(kMaxCommandAxes))) {
    d.add(w, "command_validity.axes must be in 1.." + std::to_string(kMaxCommandAxes) +
                 " for joint commands, got " + std::to_string(axes));
  }
  auto positive = [&](double v, const char* name, const char* unit) {
    if (!(std::isfinite(v) && v > 0.0)) {
      d.add(w, std::string("command_validity.") + name + " must be finite and > 0 " + unit +
                   ", got " + num(v));
    }
  };
  positive(max_ttl, "max_ttl", "s");
  if (std::isfinite(max_ttl) && max_ttl > kMaxWireTtl) {
    d.add(w, "command_validity.max_ttl must be <= " + num(kMaxWireTtl) +
                 " s (the command message carries the TTL as uint32 nanoseconds), got " +
                 num(max_ttl));
  }
  if (!(std::isfinite(max_sequence_jump) && max_sequence_jump >= 1.0)) {
    d.add(w, "command_validity.max_sequence_jump must be finite and >= 1 sample, got " +
                 num(max_sequence_jump));
  }
  if (!(std::isfinite(max_sequence_rate) && max_sequence_rate >= 0.0)) {
    d.add(w, "command_validity.max_sequence_rate must be finite and >= 0 samples/s, got " +
                 num(max_sequence_rate));
  }
  positive(max_linear_travel, "max_linear_travel", "m");
  positive(max_angular_travel, "max_angular_travel", "rad");
  positive(max_joint_travel, "max_joint_travel", "rad");
  if (!(std::isfinite(future_tolerance) && future_tolerance >= 0.0)) {
    d.add(w, "command_validity.future_tolerance must be finite and >= 0 s, got " +
                 num(future_tolerance));
  }
  d.append(clock_sync.validate(w));
  d.append(stop_ramp.validate(0, w));
  const DelayInjectionParams& di = delay_injection;
  if (di.capacity < 1) {
    d.add(w, "delay_injection.capacity must be >= 1 command, got " + std::to_string(di.capacity));
  }
  if (!(std::isfinite(di.dt) && di.dt > 0.0)) {
    d.add(w, "delay_injection.dt must be finite and > 0 s, got " + num(di.dt));
  }
  d.append(di.delay.validate(w));
  return d;
}

bool read_command_validity(YamlReader& r, const YAML::Node& node, CommandValidityParams& out) {
  const std::size_t before = r.diagnostics().size();
  const char* ctx = "command_validity";
  if (!r.expect_map(node, ctx)) return false;
  out.loc = r.loc(node);
  r.reject_unknown_keys(
      node, ctx,
      {"space", "axes", "max_ttl", "future_tolerance", "require_clock_sync", "max_linear_travel",
       "max_angular_travel", "max_joint_travel", "max_sequence_jump", "max_sequence_rate",
       "travel_policy", "clock_sync", "stop_ramp", "delay_injection"});
  std::string space = to_string(out.space);
  if (r.read_optional(node, "space", ctx, space)) {
    if (space == "twist") {
      out.space = CommandSpace::kTwist;
    } else if (space == "joint") {
      out.space = CommandSpace::kJoint;
    } else {
      r.error(node["space"], ctx, "space must be 'twist' or 'joint', got '" + space + "'");
    }
  }
  r.read_optional(node, "axes", ctx, out.axes);
  r.read_optional(node, "max_ttl", ctx, out.max_ttl);
  r.read_optional(node, "future_tolerance", ctx, out.future_tolerance);
  r.read_optional(node, "require_clock_sync", ctx, out.require_clock_sync);
  r.read_optional(node, "max_linear_travel", ctx, out.max_linear_travel);
  r.read_optional(node, "max_angular_travel", ctx, out.max_angular_travel);
  r.read_optional(node, "max_joint_travel", ctx, out.max_joint_travel);
  r.read_optional(node, "max_sequence_jump", ctx, out.max_sequence_jump);
  r.read_optional(node, "max_sequence_rate", ctx, out.max_sequence_rate);
  std::string policy = to_string(out.travel_policy);
  if (r.read_optional(node, "travel_policy", ctx, policy)) {
    if (policy == "clamp") {
      out.travel_policy = TravelPolicy::kClamp;
    } else if (policy == "reject") {
      out.travel_policy = TravelPolicy::kReject;
    } else {
      r.error(node["travel_policy"], ctx,
              "travel_policy must be 'clamp' or 'reject', got '" + policy + "'");
    }
  }
  if (const YAML::Node n = node["clock_sync"]) {
    const char* c = "command_validity.clock_sync";
    if (r.expect_map(n, c)) {
      r.reject_unknown_keys(n, c,
                            {"window", "min_samples", "max_round_trip", "max_sample_age",
                             "drift_rate", "jump_tolerance", "jump_confirm"});
      ClockSyncParams& p = out.clock_sync;
      r.read_optional(n, "window", c, p.window);
      r.read_optional(n, "min_samples", c, p.min_samples);
      r.read_optional(n, "max_round_trip", c, p.max_round_trip);
      r.read_optional(n, "max_sample_age", c, p.max_sample_age);
      r.read_optional(n, "drift_rate", c, p.drift_rate);
      r.read_optional(n, "jump_tolerance", c, p.jump_tolerance);
      r.read_optional(n, "jump_confirm", c, p.jump_confirm);
    }
  }
  if (const YAML::Node n = node["stop_ramp"]) {
    const char* c = "command_validity.stop_ramp";
    if (r.expect_map(n, c)) {
      r.reject_unknown_keys(n, c, {"deceleration", "max_velocity"});
      // Each is one number (all axes) or a list (one per axis).
      auto list = [&](const char* key, std::vector<double>& dst) {
        const YAML::Node v = n[key];
        if (!v) return;
        if (v.IsSequence()) {
          r.read(n, key, c, dst);
        } else {
          double x = 0.0;
          if (r.to_double(v, c, key, x)) dst.assign(1, x);
        }
      };
      list("deceleration", out.stop_ramp.deceleration);
      list("max_velocity", out.stop_ramp.max_velocity);
    }
  }
  if (const YAML::Node n = node["delay_injection"]) {
    const char* c = "command_validity.delay_injection";
    if (r.expect_map(n, c)) {
      r.reject_unknown_keys(
          n, c, {"enabled", "mean", "sd", "cutoff", "command_share", "dt", "seed", "capacity"});
      DelayInjectionParams& p = out.delay_injection;
      r.read_optional(n, "enabled", c, p.enabled);
      r.read_optional(n, "mean", c, p.delay.mean);
      r.read_optional(n, "sd", c, p.delay.sd);
      r.read_optional(n, "cutoff", c, p.delay.cutoff);
      r.read_optional(n, "command_share", c, p.delay.command_share);
      r.read_optional(n, "dt", c, p.dt);
      r.read_optional(n, "capacity", c, p.capacity);
      int seed = static_cast<int>(p.seed);
      if (r.read_optional(n, "seed", c, seed)) {
        if (seed < 0) {
          r.error(n["seed"], c, "seed must be >= 0, got " + std::to_string(seed));
        } else {
          p.seed = static_cast<std::uint64_t>(seed);
        }
      }
    }
  }
  r.diagnostics().append(out.validate());
  return r.diagnostics().size() == before;
}

CommandValidityParams load_command_validity_params(const std::string& path) {
  const YAML::Node root = load_yaml_file(path);
  Diagnostics d;
  YamlReader r(path, d);
  CommandValidityParams p;
  p.loc = SourceLoc{path, 1, 1};
  const std::string what = path + ": invalid command_validity parameters";
  if (!r.expect_map(root, "station config")) d.throw_if_any(what);
  if (const YAML::Node n = root["command_validity"]) {
    read_command_validity(r, n, p);
  } else {
    d.append(p.validate());
  }
  d.throw_if_any(what);
  return p;
}

// ---------------------------------------------------------------------------------------------
// CommandGate

CommandGate::CommandGate(const CommandValidityParams& params) : params_(params) {
  params.validate().throw_if_any("invalid command validity parameters");
  const std::vector<double>& vmax = params.stop_ramp.max_velocity;
  for (std::size_t i = 0; i < kMaxCommandAxes; ++i) {
    speed_limit_[i] = vmax.size() == 1  ? vmax[0]
                      : i < vmax.size() ? vmax[i]
                                        : std::numeric_limits<double>::infinity();
  }
  if (vmax.size() > 1 && vmax.size() != static_cast<std::size_t>(params.axes)) {
    Diagnostics d;
    d.add(params.loc, "command_validity.stop_ramp.max_velocity must have 1 value or " +
                          std::to_string(params.axes) + " (one per command axis), got " +
                          std::to_string(vmax.size()));
    d.throw_if_any("invalid command validity parameters");
  }
}

GateReason CommandGate::finish(GateReason reason) noexcept {
  ++counts_[static_cast<std::size_t>(reason)];
  return reason;
}

void CommandGate::halt(GateReason reason) noexcept {
  in_force_ = false;
  latched_ = true;
  stop_reason_ = reason;
  if (reason != GateReason::kDisabled && reason != GateReason::kNewSession) needs_release_ = true;
}

void CommandGate::take_sequence(std::uint64_t sequence, double now) noexcept {
  has_sequence_ = true;
  last_sequence_ = sequence;
  sequence_time_ = now;
}

GateReason CommandGate::submit(const TimedCommand& cmd, double now,
                               const ClockEstimate& clock) noexcept {
  // 1. shape
  if (cmd.space != params_.space || cmd.axes != params_.axes) {
    return finish(GateReason::kSizeMismatch);
  }
  auto stop = [this](GateReason r) {
    halt(r);
    return finish(r);
  };
  // 2. non-finite anything: stop, whatever the session and sequence say (the window is kept)
  bool finite = std::isfinite(cmd.send_time) && std::isfinite(cmd.ttl) && std::isfinite(now);
  for (std::size_t i = 0; i < cmd.axes; ++i) finite = finite && std::isfinite(cmd.velocity[i]);
  if (!finite) return stop(GateReason::kNonFinite);
  // 3. session: a new one is adopted only when announced with enable released, at rest, and
  // (checks 6-9) fresh; a sample of another session that fails is dropped without a stop
  const bool new_session = !has_session_ || cmd.session != session_;
  if (new_session) {
    if (cmd.enable || in_force_ || !arm_at_rest_) return finish(GateReason::kWrongSession);
  } else {
    // 4. sequence
    if (has_sequence_ && cmd.sequence <= last_sequence_) {
      return finish(cmd.sequence == last_sequence_ ? GateReason::kDuplicate
                                                   : GateReason::kReordered);
    }
    // 5. bounded jump (in doubles: the difference can be up to 2^64)
    if (has_sequence_) {
      const double jump = static_cast<double>(cmd.sequence - last_sequence_);
      const double allowed = params_.max_sequence_jump +
                             params_.max_sequence_rate * std::max(0.0, now - sequence_time_);
      if (jump > allowed) return finish(GateReason::kSequenceJump);
    }
  }
  auto reject = [&](GateReason r) {
    return new_session ? finish(GateReason::kWrongSession) : stop(r);
  };
  // 6. ttl
  if (!(cmd.ttl > 0.0 && cmd.ttl <= params_.max_ttl)) return reject(GateReason::kTtlInvalid);
  // 7. clock
  ClockEstimate c = clock;
  const bool clock_ok =
      c.valid && std::isfinite(c.offset) && std::isfinite(c.uncertainty) && c.uncertainty >= 0.0;
  if (!clock_ok) {
    if (params_.require_clock_sync) return reject(GateReason::kNoClockSync);
    c = ClockEstimate::same_clock();
  }
  // 8., 9. age on the robot clock
  const double sent = cmd.send_time + c.offset;  // [s, robot clock]
  const double age = now - sent;
  if (age - c.uncertainty < -params_.future_tolerance) return reject(GateReason::kFromFuture);
  const double age_conservative = age + c.uncertainty;
  if (!(age_conservative < cmd.ttl)) return reject(GateReason::kStale);
  if (new_session) {
    has_session_ = true;
    session_ = cmd.session;
    take_sequence(cmd.sequence, now);
    needs_release_ = false;  // the announcement is the release
    return stop(GateReason::kNewSession);
  }
  // fresh and in sequence from here on
  take_sequence(cmd.sequence, now);
  // 10. dead-man; 11. a fault since the last release
  if (!cmd.enable) {
    needs_release_ = false;
    return stop(GateReason::kDisabled);
  }
  if (needs_release_) return stop(GateReason::kNeedsRelease);
  // 12. speed limit and travel bound: one scale factor, direction kept
  double scale = 1.0;
  for (std::size_t i = 0; i < cmd.axes; ++i) {
    const double a = std::fabs(cmd.velocity[i]);
    if (a > speed_limit_[i]) scale = std::min(scale, speed_limit_[i] / a);
  }
  bool over_travel = false;
  if (params_.space == CommandSpace::kTwist) {
    const double* v = cmd.velocity.data();
    const double lin = scale * std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    const double ang = scale * std::sqrt(v[3] * v[3] + v[4] * v[4] + v[5] * v[5]);
    double t = 1.0;
    if (lin * cmd.ttl > params_.max_linear_travel) {
      t = std::min(t, params_.max_linear_travel / (lin * cmd.ttl));
    }
    if (ang * cmd.ttl > params_.max_angular_travel) {
      t = std::min(t, params_.max_angular_travel / (ang * cmd.ttl));
    }
    over_travel = t < 1.0;
    scale *= t;
  } else {
    double m = 0.0;
    for (std::size_t i = 0; i < cmd.axes; ++i) m = std::max(m, scale * std::fabs(cmd.velocity[i]));
    if (m * cmd.ttl > params_.max_joint_travel) {
      over_travel = true;
      scale *= params_.max_joint_travel / (m * cmd.ttl);
    }
  }
  if (over_travel && params_.travel_policy == TravelPolicy::kReject) {
    return stop(GateReason::kTravelExceeded);
  }
  // 13. in force until its expiry
  const bool clamped = scale < 1.0;
  current_ = cmd;
  if (clamped) {
    for (std::size_t i = 0; i < cmd.axes; ++i) current_.velocity[i] *= scale;
  }
  expiry_ = sent + cmd.ttl - c.uncertainty;
  accepted_age_ = age_conservative;
  in_force_ = true;
  latched_ = false;
  return finish(clamped ? GateReason::kAcceptedClamped : GateReason::kAccepted);
}

const TimedCommand* CommandGate::command_at(double now) noexcept {
  if (!in_force_) return nullptr;
  if (!(now < expiry_)) {  // also a NaN now: stop
    halt(GateReason::kExpired);
    ++counts_[static_cast<std::size_t>(GateReason::kExpired)];
    return nullptr;
  }
  return &current_;
}

void CommandGate::stop() noexcept {
  halt(GateReason::kDisabled);
}

void CommandGate::fault() noexcept {
  halt(GateReason::kFault);
  ++counts_[static_cast<std::size_t>(GateReason::kFault)];
}

void CommandGate::reset_session() noexcept {
  has_sequence_ = false;
  last_sequence_ = 0;
  has_session_ = false;
  session_ = 0;
  halt(GateReason::kDisabled);
  needs_release_ = true;
}

std::uint64_t CommandGate::rejected() const noexcept {
  std::uint64_t n = 0;
  for (std::size_t i = 0; i < kGateReasonCount; ++i) {
    const auto r = static_cast<GateReason>(i);
    if (!accepted(r) && r != GateReason::kExpired && r != GateReason::kFault &&
        r != GateReason::kNewSession)
      n += counts_[i];
  }
  return n;
}

// ---------------------------------------------------------------------------------------------
// CommandDelayInjector

namespace {

const DelayInjectionParams& checked(const DelayInjectionParams& p) {
  Diagnostics d;
  if (p.capacity < 1) {
    d.add(SourceLoc{},
          "delay_injection.capacity must be >= 1 command, got " + std::to_string(p.capacity));
  }
  if (!(std::isfinite(p.dt) && p.dt > 0.0)) {
    d.add(SourceLoc{}, "delay_injection.dt must be finite and > 0 s, got " + num(p.dt));
  }
  d.append(p.delay.validate());
  d.throw_if_any("invalid command delay injection");
  return p;
}

}  // namespace

CommandDelayInjector::CommandDelayInjector(const DelayInjectionParams& params)
    : process_(checked(params).delay, params.dt, params.seed),
      slots_(static_cast<std::size_t>(params.capacity)),
      last_release_(-std::numeric_limits<double>::infinity()) {}

double CommandDelayInjector::advance() noexcept {
  process_.next();
  return process_.command_delay();
}

Status CommandDelayInjector::push(const TimedCommand& command, double now) noexcept {
  return push(command, now, process_.command_delay());
}

Status CommandDelayInjector::push(const TimedCommand& command, double now, double delay) noexcept {
  if (!std::isfinite(now) || !std::isfinite(delay)) return Status::kNonFinite;
  if (delay < 0.0) return Status::kInvalidArgument;
  if (size_ == slots_.size()) {
    ++dropped_;
    return Status::kOutOfRange;
  }
  const double release = std::max(now + delay, last_release_);
  Slot& s = slots_[(head_ + size_) % slots_.size()];
  s.command = command;
  s.release = release;
  ++size_;
  last_release_ = release;
  return Status::kOk;
}

bool CommandDelayInjector::pop(double now, TimedCommand& out) noexcept {
  if (size_ == 0 || !(slots_[head_].release <= now)) return false;
  out = slots_[head_].command;
  head_ = (head_ + 1) % slots_.size();
  --size_;
  return true;
}

double CommandDelayInjector::next_release() const noexcept {
  if (size_ == 0) return std::numeric_limits<double>::infinity();
  return slots_[head_].release;
}

}  // namespace skinaid::net
