// Generative property tests (RapidCheck) of the robot station's safety path: the command gate,
// the stop ramp and the stop envelope, each against arbitrary (also hostile) input. Seeded: the
// seed is fixed below unless RC_PARAMS is set in the environment.
#include <gtest/gtest.h>
#include <rapidcheck.h>
#include <rapidcheck/gtest.h>
#include <stdlib.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "skinaid/net/command_validity.hpp"
#include "skinaid/net/stop_ramp.hpp"

namespace skinaid::net {
namespace {

// Before RapidCheck reads its configuration (on first use): a fixed seed, overridable.
const int kSeeded = ::setenv("RC_PARAMS", "seed=20261221 max_success=300", 0);

// A double that is usually ordinary, sometimes extreme or not finite.
rc::Gen<double> any_double(double lo, double hi) {
  return rc::gen::weightedOneOf<double>(
      {{20, rc::gen::map(rc::gen::inRange(0, 1000001),
                         [lo, hi](int k) { return lo + (hi - lo) * k / 1e6; })},
       {1, rc::gen::element(std::numeric_limits<double>::quiet_NaN(),
                            std::numeric_limits<double>::infinity(),
                            -std::numeric_limits<double>::infinity(), 1e300, -1e300, 0.0, -0.0)}});
}

struct Event {
  std::uint32_t session;
  std::uint64_t seq_step;  // added to the running sequence (0: duplicate)
  bool replay;             // send a sequence from the past instead
  bool huge;               // a forged sequence near 2^64
  double send_skew;        // send_time = now - skew [s]
  double ttl;              // [s]
  bool enable;
  std::array<double, 6> v;
  bool at_rest;
  bool fault;      // the station reports a fault before this command
  double advance;  // robot time advance after the command [s]
};

rc::Gen<Event> any_event() {
  return rc::gen::build<Event>(
      rc::gen::set(&Event::session, rc::gen::weightedOneOf<std::uint32_t>(
                                        {{8, rc::gen::just<std::uint32_t>(1)},
                                         {1, rc::gen::inRange<std::uint32_t>(0, 4)}})),
      rc::gen::set(&Event::seq_step, rc::gen::inRange<std::uint64_t>(0, 4)),
      rc::gen::set(&Event::replay, rc::gen::weightedOneOf<bool>(
                                       {{9, rc::gen::just(false)}, {1, rc::gen::just(true)}})),
      rc::gen::set(&Event::huge, rc::gen::weightedOneOf<bool>(
                                     {{19, rc::gen::just(false)}, {1, rc::gen::just(true)}})),
      rc::gen::set(&Event::send_skew, any_double(-0.2, 1.5)),
      rc::gen::set(&Event::ttl, any_double(-0.1, 1.2)),
      rc::gen::set(&Event::enable, rc::gen::weightedOneOf<bool>(
                                       {{4, rc::gen::just(true)}, {1, rc::gen::just(false)}})),
      rc::gen::set(&Event::v, rc::gen::container<std::array<double, 6>>(any_double(-5.0, 5.0))),
      rc::gen::set(&Event::at_rest, rc::gen::arbitrary<bool>()),
      rc::gen::set(&Event::fault, rc::gen::weightedOneOf<bool>(
                                      {{19, rc::gen::just(false)}, {1, rc::gen::just(true)}})),
      rc::gen::set(&Event::advance,
                   rc::gen::map(rc::gen::inRange(0, 300), [](int k) { return k * 1e-3; })));
}

// Whatever arrives, what the gate lets execute is: enabled, finite, within the speed limit per
// axis and the travel bound, never older than its TTL, in non-decreasing sequence within one
// session, and never before a fresh release that followed the last fault.
RC_GTEST_PROP(SafetyProperties, GateExecutesOnlySafeCommands, ()) {
  (void)kSeeded;
  CommandValidityParams p;
  p.max_ttl = 1.0;
  p.max_linear_travel = 0.05;
  p.max_angular_travel = 0.25;
  p.stop_ramp.max_velocity = {0.3, 0.3, 0.3, 1.0, 1.0, 1.0};
  p.stop_ramp.deceleration = {1.0};
  p.require_clock_sync = false;
  CommandGate gate(p);
  const auto events = *rc::gen::container<std::vector<Event>>(any_event());
  double now = 0.0;
  std::uint64_t seq = 0;
  bool released_since_fault = false;  // the model's view of the release rule
  std::uint64_t last_exec = 0;
  std::uint32_t exec_session = 0;
  for (const Event& e : events) {
    if (e.fault) {
      gate.fault();
      released_since_fault = false;
    }
    gate.set_arm_at_rest(e.at_rest);
    TimedCommand c;
    c.session = e.session;
    seq += e.seq_step;
    c.sequence = e.huge     ? std::numeric_limits<std::uint64_t>::max() - e.seq_step
                 : e.replay ? seq / 2
                            : seq;
    c.send_time = now - e.send_skew;
    c.ttl = e.ttl;
    c.enable = e.enable;
    for (int i = 0; i < 6; ++i)
      c.velocity[static_cast<std::size_t>(i)] = e.v[static_cast<std::size_t>(i)];
    const GateReason r = gate.submit(c, now, ClockEstimate::same_clock());
    if (r == GateReason::kDisabled || r == GateReason::kNewSession) released_since_fault = true;
    if (r != GateReason::kAccepted && r != GateReason::kAcceptedClamped &&
        r != GateReason::kDuplicate && r != GateReason::kReordered &&
        r != GateReason::kSizeMismatch && r != GateReason::kWrongSession &&
        r != GateReason::kSequenceJump && r != GateReason::kDisabled &&
        r != GateReason::kNewSession)
      released_since_fault = false;  // every other verdict is a fault stop
    if (accepted(r)) RC_ASSERT(released_since_fault);
    now += e.advance;
    const std::uint64_t expired = gate.count(GateReason::kExpired);
    const TimedCommand* x = gate.command_at(now);
    if (gate.count(GateReason::kExpired) != expired) released_since_fault = false;
    if (x == nullptr) continue;
    RC_ASSERT(x->enable);
    RC_ASSERT(x->session == gate.session());
    RC_ASSERT(now - x->send_time < x->ttl);
    double lin = 0.0, ang = 0.0;
    for (int i = 0; i < 6; ++i) {
      const double vi = x->velocity[static_cast<std::size_t>(i)];
      RC_ASSERT(std::isfinite(vi));
      RC_ASSERT(std::fabs(vi) <= p.stop_ramp.max_velocity[static_cast<std::size_t>(i)] + 1e-12);
      (i < 3 ? lin : ang) += vi * vi;
    }
    RC_ASSERT(std::sqrt(lin) * x->ttl <= p.max_linear_travel + 1e-12);
    RC_ASSERT(std::sqrt(ang) * x->ttl <= p.max_angular_travel + 1e-12);
    if (x->session == exec_session) RC_ASSERT(x->sequence >= last_exec);
    exec_session = x->session;
    last_exec = x->sequence;
  }
}

// From any tracked velocity within the limits the ramp reaches exactly zero by
// stop_time_bound(), never exceeds the start velocity on any axis, keeps each axis' sign, and
// changes by at most a_i dt between ticks.
RC_GTEST_PROP(SafetyProperties, StopRampEndsWithinTheBound, ()) {
  StopRampParams rp;
  rp.deceleration = {0.5, 1.0, 2.0, 1.5, 0.7, 3.0};
  rp.max_velocity = {0.3, 0.3, 0.3, 1.0, 1.0, 1.0};
  StopRamp ramp(rp, 6);
  std::array<double, 6> v0{};
  for (std::size_t i = 0; i < 6; ++i) {
    const int k = *rc::gen::inRange(-1000, 1001);
    v0[i] = rp.max_velocity[i] * k / 1000.0;
  }
  const double dt = *rc::gen::element(0.001, 0.005, 0.02);
  RC_ASSERT(ramp.track(v0.data(), 6, 0.0) == Status::kOk);
  std::array<double, 6> prev = v0, v{};
  // The ramp starts at the first velocity_at(), t = dt.
  for (double t = dt; t <= dt + ramp.stop_time_bound() + 2 * dt; t += dt) {
    RC_ASSERT(ramp.velocity_at(t, v.data(), 6) == Status::kOk);
    for (std::size_t i = 0; i < 6; ++i) {
      RC_ASSERT(std::isfinite(v[i]));
      RC_ASSERT(std::fabs(v[i]) <= std::fabs(v0[i]) + 1e-12);
      RC_ASSERT(v[i] * v0[i] >= 0.0);
      RC_ASSERT(std::fabs(v[i] - prev[i]) <= rp.deceleration[i] * dt + 1e-9);
      if (t >= dt + ramp.stop_time_bound() + 1e-9) RC_ASSERT(v[i] == 0.0);
    }
    prev = v;
  }
}

// During a stop, whatever the aid outputs from tick to tick (also when it relaxes, or sends
// garbage), the envelope's output keeps the aid's direction, is finite, and its speed never
// increases.
RC_GTEST_PROP(SafetyProperties, StopEnvelopeSpeedNeverIncreases, ()) {
  const auto n = *rc::gen::inRange<std::size_t>(1, kMaxRampAxes + 1);
  StopEnvelope env(n);
  std::vector<double> v(n);
  for (std::size_t i = 0; i < n; ++i) v[i] = *any_double(-3.0, 3.0);
  (void)env.pass(v.data(), n);
  double prev = env.envelope();
  const int ticks = *rc::gen::inRange(1, 200);
  for (int k = 0; k < ticks; ++k) {
    std::vector<double> in(n);
    for (std::size_t i = 0; i < n; ++i) in[i] = *any_double(-3.0, 3.0);
    std::vector<double> out = in;
    const Status st = env.limit(out.data(), n);
    double s2 = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      RC_ASSERT(std::isfinite(out[i]));
      s2 += out[i] * out[i];
    }
    const double speed = std::sqrt(s2);
    RC_ASSERT(speed <= prev * (1.0 + 1e-12) + 1e-300);
    if (st == Status::kOk) {
      // out = k in with k in [0, 1]
      double k_ratio = -1.0;
      for (std::size_t i = 0; i < n; ++i) {
        if (in[i] == 0.0) {
          RC_ASSERT(out[i] == 0.0);
          continue;
        }
        const double r = out[i] / in[i];
        RC_ASSERT(r >= 0.0 && r <= 1.0 + 1e-12);
        if (k_ratio < 0.0) k_ratio = r;
        RC_ASSERT(std::fabs(r - k_ratio) <= 1e-9);
      }
    } else {
      RC_ASSERT(st == Status::kNonFinite);
      RC_ASSERT(speed == 0.0);
    }
    prev = env.envelope();
  }
}

}  // namespace
}  // namespace skinaid::net
