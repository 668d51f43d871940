// libFuzzer target: operator command samples, as the robot station receives them, through the
// CommandGate (with the speed clamp, sessions, sequence window, release rule) and the
// StopRamp / StopEnvelope. The input is a stream of 72-byte records, each one command's fields
// exactly as the wire can carry them (any bit pattern: NaN, inf, huge sequences, any session)
// plus the robot's time step, arm-at-rest flag and injected station faults. Invariants checked
// on every tick (a violation traps, which libFuzzer reports as a crash):
//  - an executed command is enabled, of the adopted session, finite, within the speed limit
//    per axis and the travel bound, and younger than its TTL;
//  - no command is accepted after a fault before a fresh release;
//  - the ramp and envelope outputs are finite; the envelope's speed never rises in a stop.
#include <cmath>
#include <cstdint>
#include <cstring>

#include "fuzz_bytes.hpp"

#include "skinaid/net/command_validity.hpp"
#include "skinaid/net/stop_ramp.hpp"

namespace {

using namespace skinaid;
using namespace skinaid::net;
using skinaid::fuzz::require;
using skinaid::fuzz::take;

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static CommandValidityParams params = [] {
    CommandValidityParams p;
    p.max_ttl = 1.0;
    p.max_linear_travel = 0.05;
    p.max_angular_travel = 0.25;
    p.require_clock_sync = false;
    p.stop_ramp.max_velocity = {0.3, 0.3, 0.3, 1.0, 1.0, 1.0};
    p.stop_ramp.deceleration = {1.0};
    return p;
  }();
  CommandGate gate(params);
  StopRamp ramp(params.stop_ramp, 6);
  StopEnvelope envelope(6);
  double now = 0.0, prev_speed = 0.0;
  bool released = false, stopping = false;
  constexpr std::size_t kRecord = 72;  // the fields below take at most 70 bytes
  for (std::size_t off = 0; off + kRecord <= size; off += kRecord) {
    const std::uint8_t* p = data + off;
    TimedCommand c;
    c.session = take<std::uint32_t>(p) % 4;  // few sessions: collisions are likely
    c.sequence = take<std::uint64_t>(p);
    c.send_time = now - static_cast<double>(take<std::int16_t>(p)) * 1e-3;
    c.ttl = static_cast<double>(take<std::int16_t>(p)) * 1e-3;
    const std::uint8_t flags = take<std::uint8_t>(p);
    c.enable = (flags & 1) != 0;
    gate.set_arm_at_rest((flags & 2) != 0);
    if ((flags & 4) != 0) {
      gate.fault();
      released = false;
    }
    for (int i = 0; i < 5; ++i) c.velocity[static_cast<std::size_t>(i)] = take<double>(p);
    c.velocity[5] = static_cast<double>(take<float>(p));
    const double advance = static_cast<double>(take<std::uint8_t>(p)) * 1e-3;
    if ((flags & 8) != 0) c.send_time = take<double>(p);  // any bit pattern
    const std::uint64_t expired = gate.count(GateReason::kExpired);
    const GateReason r = gate.submit(c, now, ClockEstimate::same_clock());
    if (r == GateReason::kDisabled || r == GateReason::kNewSession) released = true;
    const bool dropped = r == GateReason::kDuplicate || r == GateReason::kReordered ||
                         r == GateReason::kSizeMismatch || r == GateReason::kWrongSession ||
                         r == GateReason::kSequenceJump;
    if (!accepted(r) && !dropped && r != GateReason::kDisabled && r != GateReason::kNewSession)
      released = false;
    if (accepted(r)) require(released);
    now += advance;
    const TimedCommand* x = gate.command_at(now);
    if (gate.count(GateReason::kExpired) != expired) released = false;
    double v[6] = {0, 0, 0, 0, 0, 0};
    if (x != nullptr) {
      // The gate tests now < send_time + ttl; the same in this form can differ by a rounding
      // of the subtraction (found by the 10-minute run: age == ttl to the last bit), hence 1 ns.
      require(x->enable && x->session == gate.session() && now - x->send_time < x->ttl + 1e-9);
      double lin = 0.0, ang = 0.0;
      for (int i = 0; i < 6; ++i) {
        const double vi = x->velocity[static_cast<std::size_t>(i)];
        require(std::isfinite(vi));
        require(std::fabs(vi) <= params.stop_ramp.max_velocity[static_cast<std::size_t>(i)] + 1e-9);
        (i < 3 ? lin : ang) += vi * vi;
        v[i] = vi;
      }
      require(std::sqrt(lin) * x->ttl <= params.max_linear_travel + 1e-9);
      require(std::sqrt(ang) * x->ttl <= params.max_angular_travel + 1e-9);
      require(ramp.track(v, 6, now) == Status::kOk);
      require(envelope.pass(v, 6) == Status::kOk);
      stopping = false;
    } else {
      (void)ramp.velocity_at(now, v, 6);
      for (double vi : v) require(std::isfinite(vi));
      (void)envelope.limit(v, 6);
      double s2 = 0.0;
      for (double vi : v) s2 += vi * vi;
      const double speed = std::sqrt(s2);
      if (stopping) require(speed <= prev_speed * (1.0 + 1e-12) + 1e-300);
      prev_speed = speed;
      stopping = true;
    }
    if (x != nullptr) {
      double s2 = 0.0;
      for (double vi : v) s2 += vi * vi;
      prev_speed = std::sqrt(s2);
    }
  }
  return 0;
}
