// Tests of net/clock_sync.hpp: NTP offset / delay recovery within the reported uncertainty for
// asymmetric seeded delays, minimum-delay selection, rejection of bad samples, clock jumps.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#define SKINAID_DEFINE_ALLOC_COUNTER
#include "skinaid/core/diagnostics.hpp"
#include "skinaid/net/clock_sync.hpp"
#include "support/alloc_counter.hpp"

namespace skinaid::net {
namespace {

// A simulated pair of clocks: robot clock = true time t; operator clock = (t - theta0) * (1 +
// rate) so the true offset robot - operator at true time t is t - op(t).
struct Clocks {
  double theta0 = 0.0;
  double rate = 0.0;
  double op(double t) const { return (t - theta0) * (1.0 + rate); }
  double offset(double t) const { return t - op(t); }
};

// Operator-initiated exchange starting at true time t with one-way delays up (operator ->
// robot) and down, robot turnaround hold [s]. Returns the robot time the operator's t4 would be
// known to the robot (here: at t4 itself, as if reported instantly).
SyncExchange exchange(const Clocks& c, double t, double up, double hold, double down) {
  SyncExchange e;
  e.t1 = c.op(t);
  e.t2 = t + up;
  e.t3 = t + up + hold;
  e.t4 = c.op(t + up + hold + down);
  return e;
}

TEST(ClockSync, SymmetricDelayGivesExactOffset) {
  ClockSyncParams p;
  p.drift_rate = 0.0;
  ClockSync sync(p);
  Clocks c{5.0, 0.0};
  EXPECT_FALSE(sync.estimate(0.0).valid);
  const SyncExchange e = exchange(c, 100.0, 0.1, 0.002, 0.1);
  ASSERT_EQ(sync.add(e, 100.202), SyncResult::kAccepted);
  const ClockEstimate est = sync.estimate(100.202);
  ASSERT_TRUE(est.valid);
  EXPECT_NEAR(est.offset, 5.0, 1e-12);
  EXPECT_NEAR(est.round_trip, 0.2, 1e-12);
  EXPECT_NEAR(est.one_way, 0.1, 1e-12);
  EXPECT_NEAR(est.uncertainty, 0.1, 1e-12);
}

TEST(ClockSync, RobotInitiatedMatchesOperatorInitiated) {
  ClockSyncParams p;
  ClockSync a(p), b(p);
  Clocks c{-3.25, 0.0};
  // Robot-initiated: robot sends at true t, operator receives after up, replies after hold.
  const double t = 50.0, up = 0.03, hold = 0.001, down = 0.27;
  ASSERT_EQ(a.add_robot_initiated(t, c.op(t + up), c.op(t + up + hold), t + up + hold + down,
                                  t + up + hold + down),
            SyncResult::kAccepted);
  const ClockEstimate ea = a.estimate(t + 0.3);
  EXPECT_NEAR(std::fabs(ea.offset - c.offset(t)), 0.0, ea.uncertainty + 1e-12);
  EXPECT_NEAR(ea.round_trip, up + down, 1e-12);
  // The same path lengths in the operator-initiated roles give the same round trip.
  ASSERT_EQ(b.add(exchange(c, t, down, hold, up), t + 0.301), SyncResult::kAccepted);
  const ClockEstimate eb = b.estimate(t + 0.3);
  EXPECT_NEAR(eb.round_trip, ea.round_trip, 1e-12);
  EXPECT_NEAR(eb.uncertainty, ea.uncertainty, 1e-12);
  // Both have 0.27 s operator -> robot and 0.03 s back: the asymmetry biases both estimates by
  // (0.27 - 0.03) / 2 = 0.12 s, within the uncertainty.
  EXPECT_NEAR(ea.offset - c.offset(t), (down - up) / 2.0, 1e-9);
  EXPECT_NEAR(eb.offset - c.offset(t), (down - up) / 2.0, 1e-9);
  EXPECT_LE(std::fabs(eb.offset - c.offset(t)), eb.uncertainty);
}

// Seeded property test: offsets of seconds, asymmetric random delays and a small clock rate
// error: the true offset is always within the reported uncertainty, and the uncertainty is the
// best sample's.
TEST(ClockSync, PropertyOffsetWithinUncertaintyForAsymmetricDelays) {
  std::mt19937_64 rng(917);
  std::uniform_real_distribution<double> theta(-20.0, 20.0), rate(-5e-5, 5e-5);
  std::exponential_distribution<double> jitter_up(1.0 / 0.08), jitter_down(1.0 / 0.02);
  std::uniform_real_distribution<double> base_up(0.05, 0.3), base_down(0.0, 0.05);
  for (int trial = 0; trial < 100; ++trial) {
    ClockSyncParams p;
    p.window = 16;
    p.drift_rate = 1e-4;
    p.max_round_trip = 5.0;
    ClockSync sync(p);
    Clocks c{theta(rng), rate(rng)};
    const double bu = base_up(rng), bd = base_down(rng);
    double t = 1000.0;
    double min_rt = std::numeric_limits<double>::infinity();
    for (int k = 0; k < 60; ++k) {
      const double up = bu + jitter_up(rng), down = bd + jitter_down(rng);
      const double r4 = t + up + 0.001 + down;
      const SyncResult res =
          sync.add_robot_initiated(t, c.op(t + up), c.op(t + up + 0.001), r4, r4);
      ASSERT_EQ(res, SyncResult::kAccepted) << "trial " << trial << " sample " << k;
      min_rt = std::min(min_rt, up + down);
      for (double later : {0.0, 0.5, 3.0}) {
        const double now = r4 + later;
        const ClockEstimate e = sync.estimate(now);
        ASSERT_TRUE(e.valid);
        ASSERT_LE(std::fabs(e.offset - c.offset(now)), e.uncertainty + 1e-9)
            << "trial " << trial << " sample " << k << " later " << later;
        ASSERT_GE(e.uncertainty, e.round_trip / 2.0);
        ASSERT_DOUBLE_EQ(e.one_way, e.round_trip / 2.0);
      }
      t = r4 + 0.1;
    }
    // With rt bounded below by bu + bd, the filter approaches it: within a window of 16 it
    // should pick a sample no worse than the mean jitter above the minimum seen.
    const ClockEstimate e = sync.estimate(t);
    EXPECT_LT(e.round_trip, bu + bd + 0.08 + 0.02 + 0.2) << "trial " << trial;
    // (the operator clock's rate error shortens the measured hold by up to 5e-5 * 1 ms)
    EXPECT_GE(e.round_trip, min_rt - 1e-7);
  }
}

TEST(ClockSync, PicksMinimumDelaySampleOfTheWindow) {
  ClockSyncParams p;
  p.window = 4;
  p.drift_rate = 0.0;
  p.jump_tolerance = 10.0;  // keep every sample (asymmetry larger than the intervals)
  ClockSync sync(p);
  Clocks c{1.0, 0.0};
  const double rts[] = {0.4, 0.1, 0.3, 0.5, 0.6, 0.7};
  double t = 0.0;
  for (int k = 0; k < 6; ++k) {
    ASSERT_EQ(sync.add(exchange(c, t, rts[k] / 2, 0.0, rts[k] / 2), t + rts[k]),
              SyncResult::kAccepted);
    const ClockEstimate e = sync.estimate(t + rts[k]);
    // window of 4: the 0.1 sample (k = 1) is kept until k = 5 pushes it out
    const double expected = k == 0 ? 0.4 : (k <= 4 ? 0.1 : 0.3);
    EXPECT_NEAR(e.round_trip, expected, 1e-12) << "k " << k;
    t += 1.0;
  }
  EXPECT_EQ(sync.size(), 4u);
}

TEST(ClockSync, RejectsBadSamplesAndCountsThem) {
  ClockSyncParams p;
  p.max_round_trip = 1.0;
  ClockSync sync(p);
  Clocks c{2.0, 0.0};
  ASSERT_EQ(sync.add(exchange(c, 10.0, 0.05, 0.0, 0.05), 10.1), SyncResult::kAccepted);
  const ClockEstimate before = sync.estimate(10.2);

  SyncExchange e = exchange(c, 11.0, 0.05, 0.0, 0.05);
  e.t3 = NAN;
  EXPECT_EQ(sync.add(e, 11.1), SyncResult::kNonFinite);
  e = exchange(c, 11.0, 0.05, 0.0, 0.05);
  EXPECT_EQ(sync.add(e, INFINITY), SyncResult::kNonFinite);
  e.t4 = e.t1 - 0.01;  // operator clock ran backwards
  EXPECT_EQ(sync.add(e, 11.1), SyncResult::kInconsistent);
  e = exchange(c, 11.0, 0.05, 0.0, 0.05);
  e.t3 = e.t2 - 0.001;  // reply before receive
  EXPECT_EQ(sync.add(e, 11.1), SyncResult::kInconsistent);
  e = exchange(c, 11.0, 0.05, 0.0, 0.05);
  e.t3 = e.t2 + 0.5;  // robot hold longer than the whole round trip: negative delay
  EXPECT_EQ(sync.add(e, 11.1), SyncResult::kInconsistent);
  EXPECT_EQ(sync.add(exchange(c, 12.0, 0.6, 0.0, 0.6), 13.2), SyncResult::kTooSlow);
  EXPECT_EQ(sync.add_robot_initiated(1.0, NAN, 1.0, 2.0, 2.0), SyncResult::kNonFinite);
  EXPECT_EQ(sync.add_robot_initiated(2.0, 1.0, 1.0, 1.0, 2.0), SyncResult::kInconsistent);

  EXPECT_EQ(sync.count(SyncResult::kNonFinite), 3u);
  EXPECT_EQ(sync.count(SyncResult::kInconsistent), 4u);
  EXPECT_EQ(sync.count(SyncResult::kTooSlow), 1u);
  EXPECT_EQ(sync.rejected(), 8u);
  EXPECT_EQ(sync.size(), 1u);
  const ClockEstimate after = sync.estimate(10.2);
  EXPECT_EQ(after.offset, before.offset);
  EXPECT_EQ(after.uncertainty, before.uncertainty);
  EXPECT_FALSE(sync.estimate(NAN).valid);
}

TEST(ClockSync, SingleOutlierIsRejectedWindowKept) {
  ClockSyncParams p;
  p.drift_rate = 0.0;
  ClockSync sync(p);
  Clocks c{2.0, 0.0};
  double t = 0.0;
  for (int k = 0; k < 4; ++k, t += 1.0) sync.add(exchange(c, t, 0.02, 0.0, 0.02), t + 0.04);
  Clocks wrong{2.5, 0.0};
  EXPECT_EQ(sync.add(exchange(wrong, t, 0.02, 0.0, 0.02), t + 0.04), SyncResult::kOutlier);
  t += 1.0;
  EXPECT_EQ(sync.add(exchange(c, t, 0.02, 0.0, 0.02), t + 0.04), SyncResult::kAccepted);
  EXPECT_NEAR(sync.estimate(t).offset, 2.0, 1e-12);
  EXPECT_EQ(sync.jumps(), 0u);
  EXPECT_EQ(sync.count(SyncResult::kOutlier), 1u);
}

TEST(ClockSync, ConfirmedJumpRestartsTheWindow) {
  ClockSyncParams p;
  p.drift_rate = 0.0;
  p.jump_confirm = 3;
  ClockSync sync(p);
  Clocks c{2.0, 0.0};
  double t = 0.0;
  for (int k = 0; k < 5; ++k, t += 1.0) {
    ASSERT_EQ(sync.add(exchange(c, t, 0.01, 0.0, 0.01), t + 0.02), SyncResult::kAccepted);
  }
  // The operator's wall clock steps forward by 1.5 s: offset 2.0 -> 0.5.
  Clocks jumped{0.5, 0.0};
  EXPECT_EQ(sync.add(exchange(jumped, t, 0.05, 0.0, 0.05), t + 0.1), SyncResult::kOutlier);
  EXPECT_NEAR(sync.estimate(t + 0.1).offset, 2.0, 1e-12);  // not trusted yet
  t += 1.0;
  EXPECT_EQ(sync.add(exchange(jumped, t, 0.03, 0.0, 0.03), t + 0.06), SyncResult::kOutlier);
  t += 1.0;
  EXPECT_EQ(sync.add(exchange(jumped, t, 0.04, 0.0, 0.04), t + 0.08), SyncResult::kJump);
  const ClockEstimate e = sync.estimate(t + 0.08);
  ASSERT_TRUE(e.valid);
  EXPECT_NEAR(e.offset, 0.5, e.uncertainty + 1e-12);
  EXPECT_NEAR(e.round_trip, 0.06, 1e-12);  // the best of the three post-jump samples
  EXPECT_EQ(sync.size(), 3u);
  EXPECT_EQ(sync.jumps(), 1u);
}

TEST(ClockSync, OldSamplesExpireAndMinSamplesApplies) {
  ClockSyncParams p;
  p.min_samples = 2;
  p.max_sample_age = 10.0;
  ClockSync sync(p);
  Clocks c{0.0, 0.0};
  sync.add(exchange(c, 0.0, 0.01, 0.0, 0.01), 0.02);
  EXPECT_FALSE(sync.estimate(0.02).valid);  // one sample, two needed
  sync.add(exchange(c, 1.0, 0.01, 0.0, 0.01), 1.02);
  EXPECT_TRUE(sync.estimate(1.02).valid);
  EXPECT_TRUE(sync.estimate(10.0).valid);
  EXPECT_FALSE(sync.estimate(10.5).valid);  // the first is older than 10 s
  sync.clear();
  EXPECT_EQ(sync.size(), 0u);
  EXPECT_FALSE(sync.estimate(1.02).valid);
}

TEST(ClockSync, ParamsValidateListsEveryProblem) {
  ClockSyncParams p;
  p.window = 0;
  p.min_samples = 0;
  p.max_round_trip = -1.0;
  p.max_sample_age = NAN;
  p.drift_rate = 0.5;
  p.jump_tolerance = -1.0;
  p.jump_confirm = 0;
  const Diagnostics d = p.validate();
  EXPECT_EQ(d.size(), 7u) << d.to_string();
  EXPECT_THROW(ClockSync{p}, ConfigError);
  p = ClockSyncParams{};
  p.window = static_cast<int>(kMaxClockSamples) + 1;
  EXPECT_THROW(ClockSync{p}, ConfigError);
}

TEST(ClockSync, LoopCallsDoNotAllocate) {
  ClockSyncParams p;
  p.window = 8;
  ClockSync sync(p);
  Clocks c{3.0, 0.0};
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> d(0.0, 0.1);
  testing::AllocCounter counter;
  double t = 0.0, acc = 0.0;
  for (int k = 0; k < 500; ++k, t += 0.05) {
    sync.add(exchange(c, t, d(rng), 0.001, d(rng)), t + 0.2);
    if (k % 100 == 50) sync.add(exchange(Clocks{9.0, 0.0}, t, 0.01, 0.0, 0.01), t + 0.2);
    acc += sync.estimate(t + 0.2).offset;
  }
  EXPECT_EQ(counter.count(), 0u);
  EXPECT_NEAR(acc / 500.0, 3.0, 0.1);
}

// The robot's view of robot-initiated exchanges: forged replies (unmatched ids, forged echoes,
// replays, another participant) can never set the offset the commands of an operator are judged
// with.
TEST(PeerClockSync, ForgedRepliesCannotSetTheOffset) {
  ClockSyncParams p;
  p.max_round_trip = 1.0;
  PeerClockSync sync(p);
  const Clocks op{2.0, 0.0};  // true offset 2 s
  const std::uint64_t alice = 11, mallory = 99;
  double t = 10.0;
  std::uint64_t id = 0;
  auto honest = [&](double up, double down) {
    sync.request_sent(++id, t);
    const double o2 = op.op(t + up), o3 = op.op(t + up + 0.001);
    const double r4 = t + up + 0.001 + down;
    const SyncResult r = sync.add_reply(alice, id, t, o2, o3, r4, r4);
    t = r4 + 0.1;
    return r;
  };
  ASSERT_EQ(honest(0.02, 0.03), SyncResult::kAccepted);
  ASSERT_EQ(honest(0.02, 0.02), SyncResult::kAccepted);
  ClockEstimate e = sync.estimate(alice, t);
  ASSERT_TRUE(e.valid);
  EXPECT_NEAR(e.offset, 2.0, e.uncertainty + 1e-9);
  // Three forged replies claiming offset -40 s: to no request, with a forged echo (the old code
  // trusted the echoed t0), replaying an answered id, from a second participant.
  const double fake_o = t + 40.0;
  EXPECT_EQ(sync.add_reply(alice, id + 5, t, fake_o, fake_o, t + 0.01, t + 0.01),
            SyncResult::kUnmatched);
  sync.request_sent(++id, t);
  EXPECT_EQ(sync.add_reply(alice, id, t - 39.0, fake_o, fake_o, t + 0.01, t + 0.01),
            SyncResult::kUnmatched);
  EXPECT_EQ(sync.add_reply(alice, id - 1, t - 0.1, fake_o, fake_o, t + 0.01, t + 0.01),
            SyncResult::kUnmatched);  // already answered
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(sync.add_reply(mallory, id, t, fake_o, fake_o, t + 0.01, t + 0.01),
              k == 0 ? SyncResult::kAccepted : SyncResult::kUnmatched);
  }
  e = sync.estimate(alice, t + 0.02);
  ASSERT_TRUE(e.valid);
  EXPECT_NEAR(e.offset, 2.0, e.uncertainty + 1e-9);                  // alice's clock untouched
  EXPECT_NEAR(sync.estimate(mallory, t + 0.02).offset, -40.0, 0.1);  // only mallory's own
  EXPECT_FALSE(sync.estimate(12345, t).valid);
  EXPECT_EQ(sync.count(SyncResult::kUnmatched), 5u);
  // Round trips that are negative or above max_round_trip are rejected.
  sync.request_sent(++id, t);
  EXPECT_EQ(sync.add_reply(alice, id, t, op.op(t), op.op(t), t - 0.5, t),
            SyncResult::kInconsistent);
  sync.request_sent(++id, t);
  EXPECT_EQ(sync.add_reply(alice, id, t, op.op(t + 0.6), op.op(t + 0.6), t + 1.2, t + 1.2),
            SyncResult::kTooSlow);
  EXPECT_EQ(sync.add_reply(0, id, t, 0.0, 0.0, t, t), SyncResult::kUnknownPeer);
}

TEST(PeerClockSync, OnlyTheLastRequestsAreOutstandingAndPeersAreBounded) {
  ClockSyncParams p;
  PeerClockSync sync(p);
  for (std::uint64_t id = 1; id <= PeerClockSync::kMaxOutstanding + 1; ++id)
    sync.request_sent(id, static_cast<double>(id));
  // Request 1 was overwritten by request kMaxOutstanding + 1.
  EXPECT_EQ(sync.add_reply(1, 1, 1.0, 1.0, 1.0, 1.01, 1.01), SyncResult::kUnmatched);
  const auto last = static_cast<double>(PeerClockSync::kMaxOutstanding + 1);
  // More peers than slots: the least recently heard one gives its slot up.
  for (std::uint64_t peer = 1; peer <= PeerClockSync::kMaxPeers + 1; ++peer) {
    const double r4 = last + 0.01 * static_cast<double>(peer);
    EXPECT_EQ(sync.add_reply(peer, PeerClockSync::kMaxOutstanding + 1, last, last, last, r4, r4),
              SyncResult::kAccepted);
  }
  EXPECT_EQ(sync.peer(1), nullptr);
  EXPECT_NE(sync.peer(PeerClockSync::kMaxPeers + 1), nullptr);
  testing::AllocCounter counter;
  for (std::uint64_t id = 100; id < 400; ++id) {
    sync.request_sent(id, static_cast<double>(id));
    (void)sync.add_reply(2 + id % 3, id, static_cast<double>(id), static_cast<double>(id) + 1.0,
                         static_cast<double>(id) + 1.0, static_cast<double>(id) + 0.01,
                         static_cast<double>(id) + 0.01);
    (void)sync.estimate(2, static_cast<double>(id));
  }
  EXPECT_EQ(counter.count(), 0u);
}

}  // namespace
}  // namespace skinaid::net
