#pragma once
//! \file clock_sync.hpp
//! Clock offset and round-trip delay between the robot station and the operator station from an
//! NTP-style four-timestamp exchange (RFC 5905 section 8), with the NTP clock-filter idea: keep a
//! window of recent samples and trust the one with the smallest round trip.
//!
//! Conventions. The robot clock is the "local" clock (the one the command gate runs on), the
//! operator clock the "remote" one. offset = robot_clock - operator_clock [s], so an operator
//! time t_op corresponds to robot time t_op + offset.
//!
//! Operator-initiated exchange (the roles of the issue):
//!   t1 operator sends the request      [s, operator clock]
//!   t2 robot receives it               [s, robot clock]
//!   t3 robot sends the reply           [s, robot clock]
//!   t4 operator receives the reply     [s, operator clock]
//!   offset = ((t2 - t1) + (t3 - t4)) / 2        round trip delta = (t4 - t1) - (t3 - t2)
//! Robot-initiated exchange (the robot has all four stamps when the reply arrives; use
//! add_robot_initiated()): r1 robot sends, o2 operator receives, o3 operator replies, r4 robot
//! receives; offset = ((r1 - o2) + (r4 - o3)) / 2, delta = (r4 - r1) - (o3 - o2).
//!
//! Error bound. Whatever the split of delta between the two directions (any asymmetry, both
//! one-way delays >= 0), the true offset lies in [offset - delta/2, offset + delta/2] at the time
//! of the sample. The estimate is the sample with the smallest delta in the window; its
//! uncertainty is
//!   u = delta_best / 2 + drift_rate * (delta_best + |now - t_best|)        [s]
//! (drift_rate bounds the relative frequency error of the two clocks: it adds at most
//! drift_rate * delta_best during the exchange and drift_rate * |now - t_best| since; t_best is
//! the robot time the best sample was added). The best sample is the one with the smallest u. The
//! command gate adds u to command ages (conservative).
//!
//! One-way delay estimate: delta_best / 2 (the symmetric split) with the same uncertainty u.
//!
//! Rejected samples (counted per reason, estimate unchanged): any non-finite stamp; t4 < t1 or
//! t3 < t2 (a clock ran backwards inside the exchange); delta < 0 beyond a rounding tolerance
//! (inconsistent stamps); delta > max_round_trip (too slow to be useful).
//!
//! Clock jumps (e.g. the operator's wall clock stepped). A sample whose interval
//! [offset - delta/2, offset + delta/2] does not intersect the current estimate's interval
//! [offset_est - u, offset_est + u] widened by jump_tolerance is "inconsistent". One
//! inconsistent sample is rejected as an outlier (counted); jump_confirm consecutive inconsistent
//! samples that agree with each other mean the clock really jumped: the window is cleared and
//! restarted from them (counted in jumps()).
//!
//! Storage: a fixed-size ring buffer (window <= kMaxClockSamples) inside the object; every
//! method except the constructor is noexcept and allocates nothing.

#include <array>
#include <cstddef>
#include <cstdint>

#include "skinaid/core/diagnostics.hpp"
#include "skinaid/core/status.hpp"

namespace skinaid::net {

//! Largest window of a ClockSync [samples].
inline constexpr std::size_t kMaxClockSamples = 64;

struct ClockSyncParams {
  int window = 8;                 //!< samples kept, 1..kMaxClockSamples [samples]
  int min_samples = 1;            //!< samples needed before valid(), 1..window [samples]
  double max_round_trip = 2.0;    //!< samples with a longer round trip are rejected [s], > 0
  double max_sample_age = 30.0;   //!< samples older than this (robot clock) are ignored [s], > 0
  double drift_rate = 1e-4;       //!< bound on the relative clock rate error [s/s], in [0, 0.01]
  double jump_tolerance = 0.005;  //!< slack before a sample counts as inconsistent [s], >= 0
  int jump_confirm = 3;  //!< consecutive consistent-among-themselves inconsistent samples that
                         //!< confirm a clock jump, 1..window [samples]

  //! Every problem, each as "clock_sync.<field> must be ..., got <value>", located at `where`.
  Diagnostics validate(const SourceLoc& where = {}) const;
};

//! One NTP exchange in the operator-initiated roles (see the file comment).
struct SyncExchange {
  double t1 = 0.0;  //!< operator send [s, operator clock]
  double t2 = 0.0;  //!< robot receive [s, robot clock]
  double t3 = 0.0;  //!< robot reply [s, robot clock]
  double t4 = 0.0;  //!< operator receive [s, operator clock]
};

//! Why a sample was or was not used.
enum class SyncResult : std::uint8_t {
  kAccepted = 0,  //!< added to the window
  kNonFinite,     //!< a stamp is NaN or infinite
  kInconsistent,  //!< t4 < t1, t3 < t2 or a negative round trip
  kTooSlow,       //!< round trip > max_round_trip
  kOutlier,       //!< disagrees with the estimate (possible jump, not yet confirmed)
  kJump,          //!< confirmed clock jump: the window restarted from the recent samples
  kUnmatched,     //!< a reply to no outstanding request, a second reply, or a wrong echo
  kUnknownPeer,   //!< a reply from a peer that has no estimator slot (PeerClockSync)
};
inline constexpr SyncResult kLastSyncResult = SyncResult::kUnknownPeer;
inline constexpr std::size_t kSyncResultCount = static_cast<std::size_t>(kLastSyncResult) + 1;

//! Short stable name, e.g. "accepted", "too_slow". Never nullptr.
const char* to_string(SyncResult result) noexcept;

//! The current estimate, what the command gate needs.
struct ClockEstimate {
  bool valid = false;        //!< false until min_samples samples are in the window
  double offset = 0.0;       //!< robot_clock - operator_clock [s]
  double uncertainty = 0.0;  //!< half-width of the interval holding the true offset [s], >= 0
  double round_trip = 0.0;   //!< round trip of the best sample [s]
  double one_way = 0.0;      //!< one-way delay estimate round_trip / 2 [s] (+- uncertainty)

  //! Both clocks equal (one machine, one clock): valid, offset 0, uncertainty 0.
  static ClockEstimate same_clock() noexcept {
    ClockEstimate e;
    e.valid = true;
    return e;
  }
};

class ClockSync {
 public:
  //! Throws ConfigError when params do not validate.
  explicit ClockSync(const ClockSyncParams& params);

  //! Add an operator-initiated exchange received at robot time `now` [s]. Never throws.
  SyncResult add(const SyncExchange& exchange, double now) noexcept;
  //! Add a robot-initiated exchange: r1 robot send, o2 operator receive, o3 operator reply, r4
  //! robot receive [s, robot / operator / operator / robot clock]; now is usually r4.
  SyncResult add_robot_initiated(double r1, double o2, double o3, double r4, double now) noexcept;

  //! Best estimate at robot time now [s] (samples older than max_sample_age are ignored; the
  //! drift term grows with the best sample's age). valid == false when too few samples remain.
  ClockEstimate estimate(double now) const noexcept;

  //! Forget every sample (counters are kept).
  void clear() noexcept;

  std::size_t size() const noexcept { return size_; }  //!< samples in the window
  //! Samples that ended with `result` (kAccepted counts samples added to the window).
  std::uint64_t count(SyncResult result) const noexcept {
    return counts_[static_cast<std::size_t>(result)];
  }
  std::uint64_t rejected() const noexcept;  //!< all non-accepted samples
  std::uint64_t jumps() const noexcept { return count(SyncResult::kJump); }  //!< confirmed jumps
  const ClockSyncParams& params() const noexcept { return params_; }

 private:
  struct Sample {
    double offset = 0.0;      // [s]
    double round_trip = 0.0;  // [s]
    double taken = 0.0;       // robot time [s]
  };
  SyncResult add_sample(double offset, double round_trip, double now) noexcept;
  void push(const Sample& s) noexcept;
  const Sample* best(double now) const noexcept;
  double half_width(const Sample& s, double now) const noexcept;

  ClockSyncParams params_;
  std::array<Sample, kMaxClockSamples> ring_{};
  std::size_t head_ = 0;  // oldest
  std::size_t size_ = 0;
  std::array<Sample, kMaxClockSamples> pending_{};  // inconsistent samples awaiting confirmation
  std::size_t pending_size_ = 0;
  std::array<std::uint64_t, kSyncResultCount> counts_{};
};

//! Robot-initiated exchanges with the operator participants, as the robot station runs them:
//! every reply is matched to a request this side sent, and every operator participant has its
//! own estimator, so that replies from one participant can never move another's clock.
//!
//! Matching. request_sent(id, r1) records each request (ids strictly increasing; the last
//! kMaxOutstanding are kept). A reply (peer, id, echoed r1, o2, o3, r4) is kUnmatched unless
//! id is an outstanding request, the echoed send time equals the recorded r1 (within 1 us: the
//! operator echoes the request's t0 unchanged) and the peer has not answered id or a later
//! request before. The exchange then uses the recorded r1, never the echo, and goes to the
//! peer's ClockSync (add_robot_initiated), which rejects a negative round trip (kInconsistent)
//! or one above max_round_trip (kTooSlow).
//!
//! Peers are opaque nonzero keys (the DDS participant instance handle of the reply's writer).
//! Up to kMaxPeers have an estimator; a new peer beyond that takes the slot of the peer heard
//! from least recently. estimate(peer) is invalid for a peer without samples.
//! Every method except the constructor is noexcept and allocates nothing.
class PeerClockSync {
 public:
  static constexpr std::size_t kMaxPeers = 4;
  static constexpr std::size_t kMaxOutstanding = 32;

  //! Throws ConfigError when params do not validate.
  explicit PeerClockSync(const ClockSyncParams& params);

  //! A request with `id` (> 0, greater than every earlier id) left at robot time r1 [s].
  void request_sent(std::uint64_t id, double r1) noexcept;
  //! A reply from `peer` (nonzero) to request `id`: echoed_r1 [s, robot clock, as echoed],
  //! o2 / o3 operator receive / reply [s, operator clock], r4 robot receive [s]; now [s].
  SyncResult add_reply(std::uint64_t peer, std::uint64_t id, double echoed_r1, double o2, double o3,
                       double r4, double now) noexcept;
  //! The estimate for `peer` at robot time now [s] (invalid for an unknown peer).
  ClockEstimate estimate(std::uint64_t peer, double now) const noexcept;
  //! The estimator of `peer`, or nullptr.
  const ClockSync* peer(std::uint64_t peer) const noexcept;

  //! Replies that ended with `result`, over every peer and the matching step.
  std::uint64_t count(SyncResult result) const noexcept;
  std::uint64_t rejected() const noexcept;  //!< every reply not accepted
  std::uint64_t jumps() const noexcept { return count(SyncResult::kJump); }

 private:
  struct Request {
    std::uint64_t id = 0;
    double r1 = 0.0;
  };
  struct Peer {
    std::uint64_t key = 0;  // 0: free
    std::uint64_t last_id = 0;
    double last_heard = 0.0;
    ClockSync sync;
    explicit Peer(const ClockSyncParams& p) : sync(p) {}
  };
  Peer* slot_for(std::uint64_t key, double now) noexcept;

  ClockSyncParams params_;
  std::array<Request, kMaxOutstanding> requests_{};
  std::array<Peer, kMaxPeers> peers_;
  std::array<std::uint64_t, kSyncResultCount> counts_{};  // matching-step rejections
};

}  // namespace skinaid::net
