// Tests of net/command_validity.hpp: the robot-side command gate (staleness, sequence, enable,
// NaN, TTL and travel bounds, latching), its use with the stop ramp, delay injection and the
// YAML section reader.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <random>
#include <vector>

#define SKINAID_DEFINE_ALLOC_COUNTER
#include "skinaid/core/diagnostics.hpp"
#include "skinaid/core/yaml.hpp"
#include "skinaid/net/command_validity.hpp"
#include "support/alloc_counter.hpp"

namespace skinaid::net {
namespace {

TimedCommand twist(std::uint64_t seq, double send, double ttl, double vx, double wz = 0.0,
                   bool enable = true) {
  TimedCommand c;
  c.sequence = seq;
  c.send_time = send;
  c.ttl = ttl;
  c.enable = enable;
  c.space = CommandSpace::kTwist;
  c.axes = 6;
  c.velocity[0] = vx;
  c.velocity[5] = wz;
  return c;
}

CommandValidityParams defaults() {
  CommandValidityParams p;
  p.max_ttl = 1.0;
  p.max_linear_travel = 0.5;  // large: travel tests set their own
  p.max_angular_travel = 1.0;
  return p;
}

ClockEstimate clock_of(double offset, double u) {
  ClockEstimate e;
  e.valid = true;
  e.offset = offset;
  e.uncertainty = u;
  return e;
}

const ClockEstimate kSame = ClockEstimate::same_clock();

// Open an operator session (id 0) on a new gate: a fresh announcement with enable released and
// sequence 0, sent at `send` (operator clock) and received at `now` (robot clock).
void announce(CommandGate& gate, double send, double now, const ClockEstimate& clock = kSame) {
  TimedCommand c = twist(0, send, 0.5, 0.0, 0.0, false);
  ASSERT_EQ(gate.submit(c, now, clock), GateReason::kNewSession);
  ASSERT_TRUE(gate.has_session());
}

TEST(CommandGate, FreshCommandRunsUntilTtlThenExpires) {
  CommandGate gate(defaults());
  announce(gate, 10.0, 10.05, kSame);
  EXPECT_EQ(gate.command_at(0.0), nullptr);  // nothing before the first command
  EXPECT_TRUE(gate.latched());
  ASSERT_EQ(gate.submit(twist(1, 10.0, 0.2, 0.1), 10.05, kSame), GateReason::kAccepted);
  EXPECT_FALSE(gate.latched());
  EXPECT_DOUBLE_EQ(gate.expiry(), 10.2);
  EXPECT_NEAR(gate.accepted_age(), 0.05, 1e-12);
  const TimedCommand* c = gate.command_at(10.1);
  ASSERT_NE(c, nullptr);
  EXPECT_DOUBLE_EQ(c->velocity[0], 0.1);
  ASSERT_NE(gate.command_at(10.1999), nullptr);
  EXPECT_EQ(gate.command_at(10.2), nullptr);
  EXPECT_EQ(gate.count(GateReason::kExpired), 1u);
  EXPECT_EQ(gate.command_at(10.3), nullptr);
  EXPECT_EQ(gate.count(GateReason::kExpired), 1u);  // counted once per command
  EXPECT_TRUE(gate.latched());
  EXPECT_EQ(gate.stop_reason(), GateReason::kExpired);
}

TEST(CommandGate, ExpiryUsesOffsetAndSubtractsUncertainty) {
  CommandGate gate(defaults());
  announce(gate, 7.0, 10.1, clock_of(3.0, 0.02));
  // operator clock 3 s behind the robot: sent at 7.0 operator = 10.0 robot, u = 0.02 s
  ASSERT_EQ(gate.submit(twist(1, 7.0, 0.2, 0.1), 10.1, clock_of(3.0, 0.02)), GateReason::kAccepted);
  EXPECT_NEAR(gate.expiry(), 10.18, 1e-12);
  EXPECT_NEAR(gate.accepted_age(), 0.12, 1e-12);
  EXPECT_NE(gate.command_at(10.179), nullptr);
  EXPECT_EQ(gate.command_at(10.181), nullptr);
  // Conservatively stale: true age 0.19 < 0.2 but 0.19 + u >= ttl.
  EXPECT_EQ(gate.submit(twist(2, 7.2, 0.2, 0.1), 10.39, clock_of(3.0, 0.02)), GateReason::kStale);
}

TEST(CommandGate, StaleCommandsNeverRunAndStop) {
  CommandGate gate(defaults());
  announce(gate, 0.0, 0.1, kSame);
  ASSERT_EQ(gate.submit(twist(1, 0.0, 0.3, 0.1), 0.1, kSame), GateReason::kAccepted);
  // Old send time: arrived 0.5 s after sending with ttl 0.3.
  EXPECT_EQ(gate.submit(twist(2, 0.1, 0.3, 0.2), 0.6, kSame), GateReason::kStale);
  EXPECT_EQ(gate.command_at(0.6), nullptr);  // superseded: the old one stops too
  EXPECT_EQ(gate.stop_reason(), GateReason::kStale);
  EXPECT_EQ(gate.count(GateReason::kStale), 1u);
  // Exactly at the ttl is stale too (age must be strictly under ttl).
  EXPECT_EQ(gate.submit(twist(3, 0.3, 0.3, 0.2), 0.6, kSame), GateReason::kStale);
}

TEST(CommandGate, DuplicatesAndReorderedAreDroppedAndCounted) {
  CommandGate gate(defaults());
  announce(gate, 0.0, 0.01, kSame);
  EXPECT_EQ(gate.submit(twist(5, 0.0, 0.5, 0.1), 0.01, kSame), GateReason::kAccepted);
  EXPECT_EQ(gate.submit(twist(5, 0.0, 0.5, 0.9), 0.02, kSame), GateReason::kDuplicate);
  EXPECT_EQ(gate.submit(twist(4, 0.0, 0.5, 0.9), 0.03, kSame), GateReason::kReordered);
  EXPECT_EQ(gate.submit(twist(1, 0.0, 0.5, 0.9), 0.04, kSame), GateReason::kReordered);
  // The command in force is untouched by dropped samples.
  const TimedCommand* c = gate.command_at(0.05);
  ASSERT_NE(c, nullptr);
  EXPECT_EQ(c->sequence, 5u);
  EXPECT_DOUBLE_EQ(c->velocity[0], 0.1);
  EXPECT_EQ(gate.submit(twist(7, 0.05, 0.5, 0.2), 0.06, kSame), GateReason::kAccepted);
  EXPECT_EQ(gate.submit(twist(6, 0.04, 0.5, 0.9), 0.07, kSame), GateReason::kReordered);
  EXPECT_EQ(gate.count(GateReason::kDuplicate), 1u);
  EXPECT_EQ(gate.count(GateReason::kReordered), 3u);
  EXPECT_EQ(gate.count(GateReason::kAccepted), 2u);
  EXPECT_EQ(gate.rejected(), 4u);
  EXPECT_EQ(gate.last_sequence(), 7u);
}

TEST(CommandGate, NonFiniteStopsAndLatches) {
  for (int field = 0; field < 4; ++field) {
    CommandGate gate(defaults());
    announce(gate, 0.0, 0.01, kSame);
    ASSERT_EQ(gate.submit(twist(1, 0.0, 0.5, 0.1), 0.01, kSame), GateReason::kAccepted);
    TimedCommand bad = twist(2, 0.02, 0.5, 0.1);
    if (field == 0) bad.velocity[2] = NAN;
    if (field == 1) bad.velocity[4] = -INFINITY;
    if (field == 2) bad.send_time = NAN;
    if (field == 3) bad.ttl = INFINITY;
    EXPECT_EQ(gate.submit(bad, 0.03, kSame), GateReason::kNonFinite) << "field " << field;
    EXPECT_EQ(gate.command_at(0.03), nullptr);
    EXPECT_TRUE(gate.latched());
    EXPECT_EQ(gate.stop_reason(), GateReason::kNonFinite);
    // Replaying the earlier good command does not restart the arm (the NaN sample did not
    // advance the window: the replay is a duplicate of its last sequence).
    EXPECT_EQ(gate.submit(twist(1, 0.0, 0.5, 0.1), 0.04, kSame), GateReason::kDuplicate);
    EXPECT_EQ(gate.command_at(0.04), nullptr);
    // Nor does a fresh enabled command with a higher sequence: after a fault the operator
    // releases enable and presses it again.
    EXPECT_EQ(gate.submit(twist(3, 0.04, 0.5, 0.1), 0.05, kSame), GateReason::kNeedsRelease);
    EXPECT_EQ(gate.command_at(0.05), nullptr);
    EXPECT_EQ(gate.submit(twist(4, 0.05, 0.5, 0.1, 0.0, false), 0.05, kSame),
              GateReason::kDisabled);
    EXPECT_EQ(gate.submit(twist(5, 0.05, 0.5, 0.1), 0.05, kSame), GateReason::kAccepted);
    EXPECT_NE(gate.command_at(0.05), nullptr);
  }
}

TEST(CommandGate, NonFiniteStopsEvenWithAnOldSequence) {
  CommandGate gate(defaults());
  announce(gate, 0.0, 0.01, kSame);
  ASSERT_EQ(gate.submit(twist(9, 0.0, 0.5, 0.1), 0.01, kSame), GateReason::kAccepted);
  TimedCommand bad = twist(3, 0.0, 0.5, NAN);
  EXPECT_EQ(gate.submit(bad, 0.02, kSame), GateReason::kNonFinite);
  EXPECT_EQ(gate.command_at(0.02), nullptr);
  EXPECT_EQ(gate.last_sequence(), 9u);
}

TEST(CommandGate, DisabledStopsUntilFreshEnabledCommand) {
  CommandGate gate(defaults());
  announce(gate, 0.0, 0.01, kSame);
  ASSERT_EQ(gate.submit(twist(1, 0.0, 0.5, 0.1), 0.01, kSame), GateReason::kAccepted);
  EXPECT_EQ(gate.submit(twist(2, 0.02, 0.5, 0.1, 0.0, false), 0.03, kSame), GateReason::kDisabled);
  EXPECT_EQ(gate.command_at(0.03), nullptr);
  EXPECT_EQ(gate.stop_reason(), GateReason::kDisabled);
  EXPECT_EQ(gate.submit(twist(3, 0.03, 0.5, 0.1, 0.0, false), 0.04, kSame), GateReason::kDisabled);
  EXPECT_EQ(gate.command_at(0.04), nullptr);
  EXPECT_EQ(gate.submit(twist(4, 0.04, 0.5, 0.1, 0.0, true), 0.05, kSame), GateReason::kAccepted);
  EXPECT_NE(gate.command_at(0.05), nullptr);
  gate.stop();
  EXPECT_EQ(gate.command_at(0.06), nullptr);
  EXPECT_EQ(gate.count(GateReason::kDisabled), 2u);
}

TEST(CommandGate, TtlBoundsAndClockAndShapeChecks) {
  CommandValidityParams p = defaults();
  p.max_ttl = 0.5;
  CommandGate gate(p);
  announce(gate, 0.0, 0.0, kSame);
  std::uint64_t seq = 1;
  EXPECT_EQ(gate.submit(twist(seq++, 0.0, 0.0, 0.1), 0.0, kSame), GateReason::kTtlInvalid);
  EXPECT_EQ(gate.submit(twist(seq++, 0.0, -0.1, 0.1), 0.0, kSame), GateReason::kTtlInvalid);
  EXPECT_EQ(gate.submit(twist(seq++, 0.0, 0.51, 0.1), 0.0, kSame), GateReason::kTtlInvalid);
  EXPECT_EQ(gate.last_sequence(), 0u);  // rejected samples never advance the window
  EXPECT_EQ(gate.submit(twist(seq++, 0.0, 0.5, 0.1), 0.0, kSame), GateReason::kNeedsRelease);
  EXPECT_EQ(gate.submit(twist(seq++, 0.0, 0.5, 0.1, 0.0, false), 0.0, kSame),
            GateReason::kDisabled);
  EXPECT_EQ(gate.submit(twist(seq++, 0.0, 0.5, 0.1), 0.0, kSame), GateReason::kAccepted);
  // No clock estimate (required by default): stop.
  EXPECT_EQ(gate.submit(twist(seq++, 0.0, 0.5, 0.1), 0.0, ClockEstimate{}),
            GateReason::kNoClockSync);
  EXPECT_EQ(gate.command_at(0.0), nullptr);
  EXPECT_EQ(gate.submit(twist(seq++, 0.0, 0.5, 0.1), 0.0, clock_of(NAN, 0.0)),
            GateReason::kNoClockSync);
  // Sent 0.2 s "after now" (future tolerance 0.05 s): the clock estimate is wrong.
  EXPECT_EQ(gate.submit(twist(seq++, 1.2, 0.5, 0.1), 1.0, kSame), GateReason::kFromFuture);
  EXPECT_EQ(gate.submit(twist(seq++, 1.04, 0.5, 0.1, 0.0, false), 1.0, kSame),
            GateReason::kDisabled);
  EXPECT_EQ(gate.submit(twist(seq++, 1.04, 0.5, 0.1), 1.0, kSame), GateReason::kAccepted);
  // Wrong shape: ignored entirely (the command in force stays, the sequence is not consumed).
  TimedCommand joint = twist(100, 1.0, 0.5, 0.1);
  joint.space = CommandSpace::kJoint;
  EXPECT_EQ(gate.submit(joint, 1.0, kSame), GateReason::kSizeMismatch);
  TimedCommand five = twist(101, 1.0, 0.5, 0.1);
  five.axes = 5;
  EXPECT_EQ(gate.submit(five, 1.0, kSame), GateReason::kSizeMismatch);
  EXPECT_NE(gate.command_at(1.01), nullptr);
  EXPECT_EQ(gate.last_sequence(), seq - 1);

  p.require_clock_sync = false;
  CommandGate lax(p);
  announce(lax, 0.0, 0.1, kSame);
  EXPECT_EQ(lax.submit(twist(1, 0.0, 0.5, 0.1), 0.1, ClockEstimate{}), GateReason::kAccepted);
}

TEST(CommandGate, TravelBoundClampsKeepingDirection) {
  CommandValidityParams p = defaults();
  p.max_linear_travel = 0.05;
  p.max_angular_travel = 0.1;
  CommandGate gate(p);
  announce(gate, 0.0, 0.005, kSame);
  TimedCommand c = twist(1, 0.0, 0.2, 0.6, 0.2);
  c.velocity[2] = 0.8;  // |v_lin| = 1 m/s, |w| = 0.2 rad/s, ttl 0.2 s -> 0.2 m and 0.04 rad
  ASSERT_EQ(gate.submit(c, 0.01, kSame), GateReason::kAcceptedClamped);
  const TimedCommand* in = gate.command_at(0.02);
  ASSERT_NE(in, nullptr);
  const double lin = std::hypot(in->velocity[0], in->velocity[2]);
  EXPECT_NEAR(lin * 0.2, 0.05, 1e-12);
  EXPECT_NEAR(in->velocity[0] / in->velocity[2], 0.6 / 0.8, 1e-12);  // direction kept
  EXPECT_NEAR(in->velocity[5], 0.2 * 0.25, 1e-12);                   // same factor on every axis
  // Within the bound: unchanged.
  ASSERT_EQ(gate.submit(twist(2, 0.02, 0.1, 0.5), 0.03, kSame), GateReason::kAccepted);
  EXPECT_DOUBLE_EQ(gate.command_at(0.03)->velocity[0], 0.5);
  // Angular bound alone.
  ASSERT_EQ(gate.submit(twist(3, 0.03, 0.5, 0.0, 1.0), 0.04, kSame), GateReason::kAcceptedClamped);
  EXPECT_NEAR(gate.command_at(0.04)->velocity[5] * 0.5, 0.1, 1e-12);

  p.travel_policy = TravelPolicy::kReject;
  CommandGate strict(p);
  announce(strict, 0.0, 0.01, kSame);
  ASSERT_EQ(strict.submit(twist(1, 0.0, 0.1, 0.1), 0.01, kSame), GateReason::kAccepted);
  EXPECT_EQ(strict.submit(twist(2, 0.0, 0.2, 1.0), 0.01, kSame), GateReason::kTravelExceeded);
  EXPECT_EQ(strict.command_at(0.02), nullptr);
}

TEST(CommandGate, JointSpaceTravelBound) {
  CommandValidityParams p = defaults();
  p.space = CommandSpace::kJoint;
  p.axes = 5;
  p.max_joint_travel = 0.1;
  CommandGate gate(p);
  TimedCommand c;
  c.sequence = 0;
  c.send_time = 0.0;
  c.ttl = 0.5;
  c.space = CommandSpace::kJoint;
  c.axes = 5;
  ASSERT_EQ(gate.submit(c, 0.005, kSame), GateReason::kNewSession);
  c.sequence = 1;
  c.send_time = 0.0;
  c.ttl = 0.5;
  c.enable = true;
  c.space = CommandSpace::kJoint;
  c.axes = 5;
  c.velocity = {0.1, -0.4, 0.2, 0.0, 0.05, 99.0, 99.0, 99.0};  // entries >= axes ignored
  ASSERT_EQ(gate.submit(c, 0.01, kSame), GateReason::kAcceptedClamped);
  const TimedCommand* in = gate.command_at(0.02);
  ASSERT_NE(in, nullptr);
  EXPECT_NEAR(std::fabs(in->velocity[1]) * 0.5, 0.1, 1e-12);
  EXPECT_NEAR(in->velocity[0] / in->velocity[1], 0.1 / -0.4, 1e-12);
}

// Seeded property test over a long random session through a variable-delay, lossy, reordering
// link with an imperfect clock estimate: (1) whatever command_at() returns is within its TTL on
// the TRUE clock (stale commands are never executed), (2) its sequence never decreases, (3) it
// respects the travel bound, (4) every submitted command is counted exactly once.
TEST(CommandGate, PropertyNeverExecutesStaleOrOldCommands) {
  for (std::uint64_t seed : {1u, 2u, 3u, 4u, 5u}) {
    std::mt19937_64 rng(seed);
    CommandValidityParams p = defaults();
    p.max_linear_travel = 0.05;
    p.max_angular_travel = 0.2;
    CommandGate gate(p);
    const double theta = std::uniform_real_distribution<double>(-5.0, 5.0)(rng);  // true offset
    announce(gate, -theta, 0.0, clock_of(theta, 0.0));
    std::uniform_real_distribution<double> err(-1.0, 1.0), u01(0.0, 1.0), vel(-1.0, 1.0);
    std::exponential_distribution<double> extra(1.0 / 0.15);
    struct InFlight {
      TimedCommand c;
      double arrival;
    };
    std::vector<InFlight> flight;
    std::uint64_t seq = 0, submitted = 1, last_exec = 0;  // 1: the announcement
    const double dt = 0.02;
    for (int k = 0; k < 3000; ++k) {
      const double now = k * dt;  // robot clock (true time)
      if (u01(rng) < 0.8) {
        TimedCommand c = twist(++seq, now - theta, 0.1 + 0.3 * u01(rng), vel(rng), vel(rng));
        c.velocity[1] = vel(rng);
        c.enable = u01(rng) < 0.95;
        double arrival = now + 0.05 + extra(rng);  // variable delay, often past the TTL
        if (u01(rng) < 0.1) flight.push_back({c, arrival + 0.05});  // duplicate, later
        flight.push_back({c, arrival});
      }
      // Deliver everything due, in arrival order (overtaking = reordering).
      std::stable_sort(flight.begin(), flight.end(),
                       [](const InFlight& a, const InFlight& b) { return a.arrival < b.arrival; });
      std::size_t n = 0;
      while (n < flight.size() && flight[n].arrival <= now) ++n;
      // The estimate is off by up to its uncertainty (as ClockSync guarantees).
      const double u = 0.01 + 0.05 * u01(rng);
      const ClockEstimate est = clock_of(theta + u * err(rng), u);
      for (std::size_t i = 0; i < n; ++i) {
        gate.submit(flight[i].c, now, est);
        ++submitted;
      }
      flight.erase(flight.begin(), flight.begin() + static_cast<std::ptrdiff_t>(n));
      if (const TimedCommand* c = gate.command_at(now)) {
        const double true_age = now - (c->send_time + theta);
        ASSERT_LT(true_age, c->ttl) << "stale command executed, seed " << seed << " k " << k;
        ASSERT_TRUE(c->enable);
        ASSERT_GE(c->sequence, last_exec);
        last_exec = c->sequence;
        const double lin =
            std::sqrt(c->velocity[0] * c->velocity[0] + c->velocity[1] * c->velocity[1]);
        ASSERT_LE(lin * c->ttl, p.max_linear_travel + 1e-12);
        ASSERT_LE(std::fabs(c->velocity[5]) * c->ttl, p.max_angular_travel + 1e-12);
      }
    }
    std::uint64_t counted = 0;
    for (std::size_t r = 0; r < kGateReasonCount; ++r) {
      if (static_cast<GateReason>(r) != GateReason::kExpired) {
        counted += gate.count(static_cast<GateReason>(r));
      }
    }
    EXPECT_EQ(counted, submitted);
    EXPECT_GT(gate.count(GateReason::kAccepted) + gate.count(GateReason::kAcceptedClamped), 100u);
    EXPECT_GT(gate.count(GateReason::kStale), 10u);
    EXPECT_GT(gate.count(GateReason::kReordered) + gate.count(GateReason::kDuplicate), 10u);
  }
}

// The gate and the stop ramp together, as the robot station runs them: silence -> ramp to rest
// within the bound, at rest until a fresh enabled command.
TEST(CommandGate, SilenceRampsToRestWithinBoundAndStaysThere) {
  CommandGate gate(defaults());
  announce(gate, 0.0, 0.0, kSame);
  StopRampParams rp;
  rp.deceleration = {0.5};  // [m/s^2] linear, [rad/s^2] angular
  rp.max_velocity = {0.25};
  StopRamp ramp(rp, 6);
  const double dt = 0.01;
  std::array<double, 6> v{};
  std::uint64_t seq = 0;
  double t_expiry = 0.0;
  double max_decel = 0.0;
  std::array<double, 6> prev{};
  for (int k = 0; k <= 400; ++k) {
    const double now = k * dt;
    if (now < 1.0) gate.submit(twist(++seq, now, 0.1, 0.2, -0.1), now + 0.005, kSame);
    if (now >= 3.0 && k % 10 == 0) {
      // An old (stale) command and a reordered one arrive during the rest: no motion.
      gate.submit(twist(++seq, now - 0.5, 0.1, 0.2), now, kSame);
      gate.submit(twist(seq - 5, now, 0.1, 0.2), now, kSame);
    }
    if (const TimedCommand* c = gate.command_at(now)) {
      std::copy(c->velocity.begin(), c->velocity.begin() + 6, v.begin());
      ramp.track(v.data(), 6, now);
      t_expiry = gate.expiry();
    } else {
      ASSERT_EQ(ramp.velocity_at(now, v.data(), 6), Status::kOk);
    }
    if (now > 1.0) {
      for (int i = 0; i < 6; ++i) max_decel = std::max(max_decel, std::fabs(v[i] - prev[i]) / dt);
      if (now >= t_expiry + ramp.stop_time_bound()) {
        for (double x : v) ASSERT_EQ(x, 0.0) << "moving at " << now;
      }
    }
    prev = v;
  }
  EXPECT_LE(max_decel, 0.5 + 1e-9);
  EXPECT_GT(max_decel, 0.4);  // it did decelerate (at the limit on the slowest axis)
  EXPECT_NEAR(t_expiry, 0.99 + 0.1, 1e-9);
  EXPECT_GE(gate.count(GateReason::kStale), 10u);
  // Stale samples do not advance the window, so the "reordered" ones (seq - 5, sent now) are
  // new once the stale ones pass the last accepted sequence: refused for want of a release.
  EXPECT_GE(gate.count(GateReason::kReordered) + gate.count(GateReason::kNeedsRelease), 10u);
  // Silence and stale commands were faults: a fresh enabled command alone does not move the arm,
  // the operator must release enable and press it again.
  ASSERT_EQ(gate.submit(twist(++seq, 4.01, 0.1, 0.1), 4.02, kSame), GateReason::kNeedsRelease);
  EXPECT_EQ(gate.command_at(4.02), nullptr);
  ASSERT_EQ(gate.submit(twist(++seq, 4.02, 0.1, 0.1, 0.0, false), 4.02, kSame),
            GateReason::kDisabled);
  ASSERT_EQ(gate.submit(twist(++seq, 4.02, 0.1, 0.1), 4.02, kSame), GateReason::kAccepted);
  EXPECT_NE(gate.command_at(4.03), nullptr);
}

TEST(CommandGate, EnableReleasedRampsToRest) {
  CommandGate gate(defaults());
  announce(gate, 0.0, 0.0, kSame);
  StopRampParams rp;
  rp.deceleration = {1.0};
  StopRamp ramp(rp, 6);
  std::array<double, 6> v{};
  gate.submit(twist(1, 0.0, 0.5, 0.3), 0.0, kSame);
  const TimedCommand* c = gate.command_at(0.0);
  ASSERT_NE(c, nullptr);
  ramp.track(c->velocity.data(), 6, 0.0);
  gate.submit(twist(2, 0.01, 0.5, 0.3, 0.0, false), 0.01, kSame);
  ASSERT_EQ(gate.command_at(0.01), nullptr);
  ramp.velocity_at(0.01, v.data(), 6);
  EXPECT_DOUBLE_EQ(v[0], 0.3);  // ramp starts from the last executed velocity
  ramp.velocity_at(0.16, v.data(), 6);
  EXPECT_NEAR(v[0], 0.15, 1e-12);
  ramp.velocity_at(0.31, v.data(), 6);
  EXPECT_EQ(v[0], 0.0);
}

TEST(CommandDelayInjector, PreservesOrderAndAddsDelay) {
  DelayInjectionParams p;
  p.delay.mean = 0.3;
  p.delay.sd = 0.12;
  p.delay.cutoff = 0.1;
  p.delay.command_share = 1.0;
  p.dt = 0.02;
  p.seed = 42;
  p.capacity = 256;
  CommandDelayInjector inj(p);
  sim::DelayProcess reference(p.delay, p.dt, p.seed);  // same seed: the same D(t)
  std::vector<double> pushed_at, release;
  std::uint64_t next_expected = 1;
  double last_release = -1.0;
  for (int k = 0; k < 2000; ++k) {
    const double now = k * p.dt;
    if (k > 0) {
      const double d = inj.advance();
      ASSERT_DOUBLE_EQ(d, reference.next());
    }
    TimedCommand out;
    while (inj.pop(now, out)) {
      ASSERT_EQ(out.sequence, next_expected) << "order not preserved";
      const double expected =
          std::max(pushed_at[out.sequence - 1] + release[out.sequence - 1], last_release);
      // released at the first tick at or after max(push + D, previous release)
      ASSERT_GE(now + 1e-12, expected);
      ASSERT_LT(now - p.dt, expected + 1e-12);
      last_release = expected;
      ++next_expected;
    }
    TimedCommand c = twist(static_cast<std::uint64_t>(k + 1), now, 0.5, 0.1);
    ASSERT_EQ(inj.push(c, now), Status::kOk);
    pushed_at.push_back(now);
    release.push_back(inj.current_delay());
  }
  EXPECT_GT(next_expected, 1900u);
  EXPECT_EQ(inj.dropped(), 0u);
}

TEST(CommandDelayInjector, DelayedPastTtlIsStaleAtTheGate) {
  DelayInjectionParams p;
  p.delay.mean = 0.6;
  p.delay.sd = 0.0;
  CommandDelayInjector inj(p);
  CommandGate gate(defaults());
  announce(gate, 0.0, 0.0);
  for (int k = 0; k < 100; ++k) {
    const double now = k * 0.02;
    inj.advance();
    inj.push(twist(static_cast<std::uint64_t>(k + 1), now, 0.5, 0.1), now);
    TimedCommand out;
    while (inj.pop(now, out)) gate.submit(out, now, kSame);
    EXPECT_EQ(gate.command_at(now), nullptr);  // 0.6 s delay > 0.5 s ttl: never executed
  }
  EXPECT_GT(gate.count(GateReason::kStale), 60u);
  EXPECT_EQ(gate.count(GateReason::kAccepted), 0u);
}

TEST(CommandDelayInjector, BadInputAndFullBuffer) {
  DelayInjectionParams p;
  p.capacity = 2;
  CommandDelayInjector inj(p);
  const TimedCommand c = twist(1, 0.0, 0.5, 0.1);
  EXPECT_EQ(inj.push(c, NAN), Status::kNonFinite);
  EXPECT_EQ(inj.push(c, 0.0, -0.1), Status::kInvalidArgument);
  EXPECT_EQ(inj.push(c, 0.0, INFINITY), Status::kNonFinite);
  EXPECT_EQ(inj.push(c, 0.0, 0.1), Status::kOk);
  EXPECT_EQ(inj.push(c, 0.0, 0.05), Status::kOk);  // never overtakes: released at 0.1 too
  EXPECT_DOUBLE_EQ(inj.next_release(), 0.1);
  EXPECT_EQ(inj.push(c, 0.0, 0.1), Status::kOutOfRange);
  EXPECT_EQ(inj.dropped(), 1u);
  TimedCommand out;
  EXPECT_FALSE(inj.pop(0.09, out));
  EXPECT_FALSE(inj.pop(NAN, out));
  EXPECT_TRUE(inj.pop(0.1, out));
  EXPECT_TRUE(inj.pop(0.1, out));
  EXPECT_FALSE(inj.pop(0.1, out));
  EXPECT_EQ(inj.size(), 0u);

  DelayInjectionParams bad;
  bad.capacity = 0;
  bad.dt = 0.0;
  bad.delay.sd = -1.0;
  try {
    CommandDelayInjector x(bad);
    ADD_FAILURE() << "no exception";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.diagnostics().size(), 3u) << e.what();
  }
}

TEST(CommandGate, LoopCallsDoNotAllocate) {
  CommandGate gate(defaults());
  announce(gate, 0.0, 0.0);
  DelayInjectionParams dp;
  CommandDelayInjector inj(dp);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::size_t executed = 0;
  testing::AllocCounter counter;
  for (int k = 0; k < 1000; ++k) {
    const double now = k * 0.02;
    inj.advance();
    TimedCommand c = twist(static_cast<std::uint64_t>(k + 1), now, 0.5, u(rng));
    if (k % 97 == 0) c.velocity[0] = NAN;
    // The releases after the fault: at once, and after its delayed copy (which stops again).
    if (k % 97 == 1 || k % 97 == 25) c.enable = false;
    inj.push(c, now);
    TimedCommand out;
    while (inj.pop(now, out)) gate.submit(out, now, kSame);
    gate.submit(c, now, kSame);  // and a duplicate / out-of-order path
    if (gate.command_at(now) != nullptr) ++executed;
  }
  EXPECT_EQ(counter.count(), 0u);
  EXPECT_GT(executed, 500u);
}

// Every accepted velocity is within stop_ramp.max_velocity (direction kept), so that the stop
// ramp's printed bound holds: a 20 ms command at 2.5 m/s stops within stop_time_bound().
TEST(CommandGate, SpeedLimitMakesTheStopBoundTrue) {
  CommandValidityParams p = defaults();
  p.max_linear_travel = 0.05;  // 2.5 m/s x 0.02 s = 0.05 m: within the travel bound
  p.stop_ramp.deceleration = {1.0};
  p.stop_ramp.max_velocity = {1.0};
  CommandGate gate(p);
  announce(gate, 0.0, 0.0);
  TimedCommand c = twist(1, 0.0, 0.02, 2.5, 0.5);
  c.velocity[1] = -1.25;
  ASSERT_EQ(gate.submit(c, 0.001, kSame), GateReason::kAcceptedClamped);
  const TimedCommand* in = gate.command_at(0.002);
  ASSERT_NE(in, nullptr);
  for (int i = 0; i < 6; ++i) EXPECT_LE(std::fabs(in->velocity[i]), 1.0 + 1e-12) << i;
  EXPECT_NEAR(in->velocity[0], 1.0, 1e-12);
  EXPECT_NEAR(in->velocity[1] / in->velocity[0], -0.5, 1e-12);  // direction kept
  EXPECT_NEAR(in->velocity[5] / in->velocity[0], 0.2, 1e-12);
  StopRamp ramp(p.stop_ramp, 6);
  ASSERT_EQ(ramp.track(in->velocity.data(), 6, 0.002), Status::kOk);
  EXPECT_LE(ramp.stop_time(), ramp.stop_time_bound() + 1e-12);
  double v[6];
  ASSERT_EQ(ramp.velocity_at(0.02, v, 6), Status::kOk);
  ASSERT_EQ(ramp.velocity_at(0.02 + ramp.stop_time_bound(), v, 6), Status::kOk);
  for (double x : v) EXPECT_EQ(x, 0.0);
  // Per-axis limits (one per command axis) apply axis by axis.
  p.stop_ramp.max_velocity = {0.5, 0.5, 0.5, 2.0, 2.0, 0.1};
  CommandGate axis(p);
  announce(axis, 0.0, 0.0);
  ASSERT_EQ(axis.submit(twist(1, 0.0, 0.02, 0.25, 0.4), 0.001, kSame),
            GateReason::kAcceptedClamped);
  EXPECT_NEAR(axis.command_at(0.002)->velocity[5], 0.1, 1e-12);
  EXPECT_NEAR(axis.command_at(0.002)->velocity[0], 0.25 * 0.25, 1e-12);
}

// One forged sample with the largest sequence cannot lock the operator out, and neither can a
// NaN sample carrying a huge sequence: neither advances the sequence window.
TEST(CommandGate, HugeSequenceCannotLockTheOperatorOut) {
  CommandGate gate(defaults());
  announce(gate, 0.0, 0.0);
  ASSERT_EQ(gate.submit(twist(1, 0.0, 0.5, 0.1), 0.01, kSame), GateReason::kAccepted);
  EXPECT_EQ(gate.submit(twist(UINT64_MAX, 0.01, 0.5, 0.9), 0.02, kSame), GateReason::kSequenceJump);
  EXPECT_EQ(gate.last_sequence(), 1u);
  EXPECT_DOUBLE_EQ(gate.command_at(0.02)->velocity[0], 0.1);  // untouched
  EXPECT_EQ(gate.submit(twist(2, 0.02, 0.5, 0.2), 0.03, kSame), GateReason::kAccepted);
  TimedCommand bad = twist(UINT64_MAX - 1, 0.03, 0.5, NAN);
  EXPECT_EQ(gate.submit(bad, 0.04, kSame), GateReason::kNonFinite);  // stops...
  EXPECT_EQ(gate.last_sequence(), 2u);                               // ...but keeps the window
  EXPECT_EQ(gate.submit(twist(3, 0.04, 0.5, 0.2, 0.0, false), 0.05, kSame), GateReason::kDisabled);
  EXPECT_EQ(gate.submit(twist(4, 0.05, 0.5, 0.2), 0.06, kSame), GateReason::kAccepted);
  // The jump bound grows with the time since the last sequence (max_sequence_rate): after 10 s
  // of loss a legitimate operator at 500 Hz is 5000 samples ahead and still accepted.
  EXPECT_EQ(gate.submit(twist(5000, 10.0, 0.5, 0.2), 10.01, kSame), GateReason::kAccepted);
  EXPECT_EQ(gate.submit(twist(5000 + 1100, 10.01, 0.5, 0.2), 10.02, kSame),
            GateReason::kSequenceJump);
}

// A new operator session (a restarted operator, or one whose clock stepped back) resets the
// sequence window, but only when announced with enable released, fresh, and at rest.
TEST(CommandGate, NewSessionResetsTheWindowOnlyAtRestWithEnableReleased) {
  CommandGate gate(defaults());
  // Before any session: an enabled command is not a session announcement.
  EXPECT_EQ(gate.submit(twist(1, 0.0, 0.5, 0.1), 0.01, kSame), GateReason::kWrongSession);
  EXPECT_FALSE(gate.has_session());
  announce(gate, 0.0, 0.01);
  ASSERT_EQ(gate.submit(twist(100, 0.01, 0.5, 0.1), 0.02, kSame), GateReason::kAccepted);
  TimedCommand other = twist(1, 0.02, 0.5, 0.3, 0.0, false);
  other.session = 7;
  // While a command is in force: dropped, the command in force untouched.
  EXPECT_EQ(gate.submit(other, 0.03, kSame), GateReason::kWrongSession);
  EXPECT_DOUBLE_EQ(gate.command_at(0.03)->velocity[0], 0.1);
  // Released by the first operator, but the arm still moving: dropped.
  ASSERT_EQ(gate.submit(twist(101, 0.03, 0.5, 0.1, 0.0, false), 0.04, kSame),
            GateReason::kDisabled);
  gate.set_arm_at_rest(false);
  other.sequence = 2;
  EXPECT_EQ(gate.submit(other, 0.05, kSame), GateReason::kWrongSession);
  gate.set_arm_at_rest(true);
  // A stale announcement (a replay) is dropped without effect.
  TimedCommand stale = other;
  stale.sequence = 3;
  stale.send_time = -1.0;
  EXPECT_EQ(gate.submit(stale, 0.06, kSame), GateReason::kWrongSession);
  EXPECT_EQ(gate.session(), 0u);
  // Enabled samples of the new session before its announcement: dropped.
  TimedCommand early = twist(4, 0.06, 0.5, 0.3);
  early.session = 7;
  EXPECT_EQ(gate.submit(early, 0.07, kSame), GateReason::kWrongSession);
  // The announcement at rest: the window restarts at its (low) sequence.
  other.sequence = 5;
  other.send_time = 0.07;
  EXPECT_EQ(gate.submit(other, 0.08, kSame), GateReason::kNewSession);
  EXPECT_EQ(gate.session(), 7u);
  EXPECT_EQ(gate.last_sequence(), 5u);
  TimedCommand go = twist(6, 0.08, 0.5, 0.3);
  go.session = 7;
  EXPECT_EQ(gate.submit(go, 0.09, kSame), GateReason::kAccepted);
  // The old session's samples are now the wrong session.
  EXPECT_EQ(gate.submit(twist(102, 0.09, 0.5, 0.1), 0.1, kSame), GateReason::kWrongSession);
  EXPECT_DOUBLE_EQ(gate.command_at(0.1)->velocity[0], 0.3);
}

// After any fault the arm resumes only after enable was released and pressed again.
TEST(CommandGate, ResumeAfterAFaultNeedsAFreshEnablePress) {
  CommandGate gate(defaults());
  EXPECT_TRUE(gate.needs_release());
  announce(gate, 0.0, 0.0);
  EXPECT_FALSE(gate.needs_release());
  ASSERT_EQ(gate.submit(twist(1, 0.0, 0.5, 0.1), 0.01, kSame), GateReason::kAccepted);
  gate.fault();  // e.g. the skin faulted or the watchdog stopped the arm
  EXPECT_EQ(gate.command_at(0.02), nullptr);
  EXPECT_EQ(gate.stop_reason(), GateReason::kFault);
  EXPECT_EQ(gate.count(GateReason::kFault), 1u);
  EXPECT_EQ(gate.submit(twist(2, 0.02, 0.5, 0.1), 0.03, kSame), GateReason::kNeedsRelease);
  // A replayed or stale release does not count.
  EXPECT_EQ(gate.submit(twist(1, 0.0, 0.5, 0.1, 0.0, false), 0.04, kSame), GateReason::kReordered);
  EXPECT_EQ(gate.submit(twist(3, -1.0, 0.5, 0.1, 0.0, false), 0.04, kSame), GateReason::kStale);
  EXPECT_EQ(gate.submit(twist(4, 0.04, 0.5, 0.1), 0.05, kSame), GateReason::kNeedsRelease);
  EXPECT_EQ(gate.submit(twist(5, 0.05, 0.5, 0.1, 0.0, false), 0.06, kSame), GateReason::kDisabled);
  EXPECT_EQ(gate.submit(twist(6, 0.06, 0.5, 0.1), 0.07, kSame), GateReason::kAccepted);
  // Silence (expiry) is a fault too.
  EXPECT_EQ(gate.command_at(1.0), nullptr);
  EXPECT_EQ(gate.submit(twist(7, 1.0, 0.5, 0.1), 1.01, kSame), GateReason::kNeedsRelease);
  // A plain release (kDisabled) is not: press again and go.
  EXPECT_EQ(gate.submit(twist(8, 1.01, 0.5, 0.1, 0.0, false), 1.02, kSame), GateReason::kDisabled);
  EXPECT_EQ(gate.submit(twist(9, 1.02, 0.5, 0.1), 1.03, kSame), GateReason::kAccepted);
  EXPECT_EQ(gate.submit(twist(10, 1.03, 0.5, 0.1, 0.0, false), 1.04, kSame), GateReason::kDisabled);
  EXPECT_EQ(gate.submit(twist(11, 1.04, 0.5, 0.1), 1.05, kSame), GateReason::kAccepted);
}

TEST(CommandValidityParams, TtlLimitedToTheWireField) {
  CommandValidityParams p;
  p.max_ttl = 4.3;  // as uint32 ns it would wrap to about 5 ms
  const Diagnostics d = p.validate();
  ASSERT_EQ(d.size(), 1u);
  EXPECT_NE(d.to_string().find("uint32"), std::string::npos) << d.to_string();
  p.max_ttl = kMaxWireTtl;
  EXPECT_TRUE(p.validate().empty());
}

TEST(CommandValidityParams, ValidateListsEveryProblem) {
  CommandValidityParams p;
  p.axes = 5;  // twist needs 6
  p.max_ttl = 0.0;
  p.future_tolerance = -1.0;
  p.max_linear_travel = NAN;
  p.max_angular_travel = -1.0;
  p.max_joint_travel = 0.0;
  p.clock_sync.window = 0;  // 3 problems: window, min_samples and jump_confirm
  p.stop_ramp.deceleration = {-1.0};
  p.delay_injection.capacity = 0;
  p.delay_injection.dt = NAN;
  p.delay_injection.delay.mean = -1.0;
  const Diagnostics d = p.validate();
  EXPECT_EQ(d.size(), 13u) << d.to_string();
  EXPECT_THROW(CommandGate{p}, ConfigError);
  CommandValidityParams j;
  j.space = CommandSpace::kJoint;
  j.axes = static_cast<int>(kMaxCommandAxes) + 1;
  EXPECT_EQ(j.validate().size(), 1u);
}

TEST(CommandValidityParams, YamlSectionIsReadAndChecked) {
  const std::string text =
      "command_validity:\n"
      "  space: joint\n"
      "  axes: 5\n"
      "  max_ttl: 0.4\n"
      "  travel_policy: reject\n"
      "  max_joint_travel: 0.3\n"
      "  clock_sync: {window: 16, min_samples: 2}\n"
      "  stop_ramp:\n"
      "    deceleration: [1, 2, 3, 4, 5]\n"
      "    max_velocity: 1.5\n"
      "  delay_injection: {enabled: true, mean: 0.6, sd: 0.12, seed: 7}\n";
  const YAML::Node root = load_yaml_string(text, "robot.yaml");
  Diagnostics d;
  YamlReader r("robot.yaml", d);
  CommandValidityParams p;
  ASSERT_TRUE(read_command_validity(r, root["command_validity"], p)) << d.to_string();
  EXPECT_EQ(p.space, CommandSpace::kJoint);
  EXPECT_EQ(p.axes, 5);
  EXPECT_DOUBLE_EQ(p.max_ttl, 0.4);
  EXPECT_EQ(p.travel_policy, TravelPolicy::kReject);
  EXPECT_DOUBLE_EQ(p.max_joint_travel, 0.3);
  EXPECT_EQ(p.clock_sync.window, 16);
  EXPECT_EQ(p.clock_sync.min_samples, 2);
  EXPECT_EQ(p.stop_ramp.deceleration.size(), 5u);
  EXPECT_DOUBLE_EQ(p.stop_ramp.deceleration[4], 5.0);
  ASSERT_EQ(p.stop_ramp.max_velocity.size(), 1u);
  EXPECT_DOUBLE_EQ(p.stop_ramp.max_velocity[0], 1.5);
  EXPECT_TRUE(p.delay_injection.enabled);
  EXPECT_DOUBLE_EQ(p.delay_injection.delay.mean, 0.6);
  EXPECT_EQ(p.delay_injection.seed, 7u);
  EXPECT_EQ(p.loc.line, 2);
}

TEST(CommandValidityParams, YamlErrorsCarryFileAndLine) {
  const std::string text =
      "command_validity:\n"
      "  max_tll: 0.4\n"                    // line 2: typo
      "  travel_policy: bounce\n"           // line 3: bad enum
      "  max_ttl: fast\n"                   // line 4: not a number
      "  clock_sync: {windw: 3}\n"          // line 5: nested typo
      "  stop_ramp: {deceleration: -2}\n";  // line 6: invalid value (from validate)
  const YAML::Node root = load_yaml_string(text, "bad.yaml");
  Diagnostics d;
  YamlReader r("bad.yaml", d);
  CommandValidityParams p;
  EXPECT_FALSE(read_command_validity(r, root["command_validity"], p));
  const std::string all = d.to_string();
  EXPECT_NE(all.find("bad.yaml:2"), std::string::npos) << all;
  EXPECT_NE(all.find("max_tll"), std::string::npos) << all;
  EXPECT_NE(all.find("bad.yaml:3"), std::string::npos) << all;
  EXPECT_NE(all.find("bounce"), std::string::npos) << all;
  EXPECT_NE(all.find("bad.yaml:4"), std::string::npos) << all;
  EXPECT_NE(all.find("windw"), std::string::npos) << all;
  EXPECT_NE(all.find("stop_ramp.deceleration[0]"), std::string::npos) << all;
  EXPECT_GE(d.size(), 5u);
}

TEST(CommandValidityParams, LoadFromFile) {
  const std::string dir = ::testing::TempDir();
  const std::string good = dir + "/skinaid_cv_good.yaml";
  const std::string bad = dir + "/skinaid_cv_bad.yaml";
  {
    std::ofstream(good) << "arm: simulated\ncommand_validity:\n  max_ttl: 0.25\n";
    std::ofstream(bad) << "command_validity:\n  max_ttl: -1\n";
  }
  EXPECT_DOUBLE_EQ(load_command_validity_params(good).max_ttl, 0.25);
  try {
    load_command_validity_params(bad);
    ADD_FAILURE() << "no exception";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("skinaid_cv_bad.yaml:2"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("max_ttl"), std::string::npos);
  }
  EXPECT_THROW(load_command_validity_params(dir + "/does_not_exist.yaml"), ConfigError);
}

TEST(GateReason, NamesAreDistinct) {
  std::vector<std::string> names;
  for (std::size_t i = 0; i < kGateReasonCount; ++i) {
    names.push_back(to_string(static_cast<GateReason>(i)));
  }
  std::sort(names.begin(), names.end());
  EXPECT_EQ(std::unique(names.begin(), names.end()), names.end());
  EXPECT_STREQ(to_string(GateReason::kStale), "stale");
}

}  // namespace
}  // namespace skinaid::net
