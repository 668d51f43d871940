#include "skinaid/net/clock_sync.hpp"

#include <cmath>
#include <cstdio>
#include <string>

namespace skinaid::net {

namespace {

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

// Round trips slightly below zero come from floating-point rounding of equal stamps [s].
constexpr double kRoundingTolerance = 1e-9;

}  // namespace

const char* to_string(SyncResult result) noexcept {
  switch (result) {
    case SyncResult::kAccepted:
      return "accepted";
    case SyncResult::kNonFinite:
      return "non_finite";
    case SyncResult::kInconsistent:
      return "inconsistent";
    case SyncResult::kTooSlow:
      return "too_slow";
    case SyncResult::kOutlier:
      return "outlier";
    case SyncResult::kJump:
      return "jump";
    case SyncResult::kUnmatched:
      return "unmatched";
    case SyncResult::kUnknownPeer:
      return "unknown_peer";
  }
  return "unknown";
}

Diagnostics ClockSyncParams::validate(const SourceLoc& where) const {
  Diagnostics d;
  const int max_window = static_cast<int>(kMaxClockSamples);
  if (window < 1 || window > max_window) {
    d.add(where, "clock_sync.window must be in 1.." + std::to_string(max_window) +
                     " samples, got " + std::to_string(window));
  }
  if (min_samples < 1 || min_samples > window) {
    d.add(where, "clock_sync.min_samples must be in 1..window (" + std::to_string(window) +
                     "), got " + std::to_string(min_samples));
  }
  if (!(std::isfinite(max_round_trip) && max_round_trip > 0.0)) {
    d.add(where, "clock_sync.max_round_trip must be finite and > 0 s, got " + num(max_round_trip));
  }
  if (!(std::isfinite(max_sample_age) && max_sample_age > 0.0)) {
    d.add(where, "clock_sync.max_sample_age must be finite and > 0 s, got " + num(max_sample_age));
  }
  if (!(std::isfinite(drift_rate) && drift_rate >= 0.0 && drift_rate <= 0.01)) {
    d.add(where, "clock_sync.drift_rate must be in [0, 0.01] s/s, got " + num(drift_rate));
  }
  if (!(std::isfinite(jump_tolerance) && jump_tolerance >= 0.0)) {
    d.add(where, "clock_sync.jump_tolerance must be finite and >= 0 s, got " + num(jump_tolerance));
  }
  if (jump_confirm < 1 || jump_confirm > window) {
    d.add(where, "clock_sync.jump_confirm must be in 1..window (" + std::to_string(window) +
                     "), got " + std::to_string(jump_confirm));
  }
  return d;
}

ClockSync::ClockSync(const ClockSyncParams& params) : params_(params) {
  params.validate().throw_if_any("invalid clock synchronisation parameters");
}

SyncResult ClockSync::add(const SyncExchange& e, double now) noexcept {
  SyncResult r = SyncResult::kAccepted;
  if (!(std::isfinite(e.t1) && std::isfinite(e.t2) && std::isfinite(e.t3) && std::isfinite(e.t4) &&
        std::isfinite(now))) {
    r = SyncResult::kNonFinite;
  } else if (e.t4 < e.t1 || e.t3 < e.t2) {
    r = SyncResult::kInconsistent;
  }
  if (r != SyncResult::kAccepted) {
    ++counts_[static_cast<std::size_t>(r)];
    return r;
  }
  const double offset = ((e.t2 - e.t1) + (e.t3 - e.t4)) / 2.0;
  const double round_trip = (e.t4 - e.t1) - (e.t3 - e.t2);
  return add_sample(offset, round_trip, now);
}

SyncResult ClockSync::add_robot_initiated(double r1, double o2, double o3, double r4,
                                          double now) noexcept {
  // The same exchange seen from the other end: the operator clock plays "local". Its offset
  // (operator - robot) is ((o2 - r1) + (o3 - r4)) / 2; ours is the negative.
  SyncResult r = SyncResult::kAccepted;
  if (!(std::isfinite(r1) && std::isfinite(o2) && std::isfinite(o3) && std::isfinite(r4) &&
        std::isfinite(now))) {
    r = SyncResult::kNonFinite;
  } else if (r4 < r1 || o3 < o2) {
    r = SyncResult::kInconsistent;
  }
  if (r != SyncResult::kAccepted) {
    ++counts_[static_cast<std::size_t>(r)];
    return r;
  }
  const double offset = ((r1 - o2) + (r4 - o3)) / 2.0;
  const double round_trip = (r4 - r1) - (o3 - o2);
  return add_sample(offset, round_trip, now);
}

SyncResult ClockSync::add_sample(double offset, double round_trip, double now) noexcept {
  auto finish = [this](SyncResult r) {
    ++counts_[static_cast<std::size_t>(r)];
    return r;
  };
  if (round_trip < -kRoundingTolerance) return finish(SyncResult::kInconsistent);
  if (round_trip < 0.0) round_trip = 0.0;
  if (round_trip > params_.max_round_trip) return finish(SyncResult::kTooSlow);

  const Sample s{offset, round_trip, now};
  const double tol = params_.jump_tolerance;
  auto disjoint = [tol](const Sample& a, double a_half, const Sample& b, double b_half) {
    return a.offset - a_half > b.offset + b_half + tol ||
           a.offset + a_half < b.offset - b_half - tol;
  };

  const Sample* b = best(now);
  if (b == nullptr) {  // nothing to compare with: start (or restart) the window
    pending_size_ = 0;
    push(s);
    return finish(SyncResult::kAccepted);
  }
  const double u = half_width(*b, now);
  const double s_half = half_width(s, now);
  if (!disjoint(s, s_half, *b, u)) {
    pending_size_ = 0;
    push(s);
    return finish(SyncResult::kAccepted);
  }

  // Inconsistent with the estimate: either an outlier or the first samples after a jump.
  if (pending_size_ > 0) {
    const Sample& p = pending_[0];
    const double pu = half_width(p, now);
    if (disjoint(s, s_half, p, pu)) pending_size_ = 0;  // they disagree: start over
  }
  pending_[pending_size_++] = s;
  if (pending_size_ >= static_cast<std::size_t>(params_.jump_confirm)) {
    head_ = 0;
    size_ = 0;
    for (std::size_t i = 0; i < pending_size_; ++i) push(pending_[i]);
    pending_size_ = 0;
    return finish(SyncResult::kJump);
  }
  return finish(SyncResult::kOutlier);
}

double ClockSync::half_width(const Sample& s, double now) const noexcept {
  // rt/2 bounds the error at the exchange for any split of the round trip; the clocks' rate
  // error adds up to drift_rate * rt during the exchange and drift_rate * age since.
  return s.round_trip / 2.0 + params_.drift_rate * (s.round_trip + std::fabs(now - s.taken));
}

void ClockSync::push(const Sample& s) noexcept {
  const std::size_t cap = static_cast<std::size_t>(params_.window);
  if (size_ == cap) {
    ring_[head_] = s;  // overwrite the oldest
    head_ = (head_ + 1) % cap;
  } else {
    ring_[(head_ + size_) % cap] = s;
    ++size_;
  }
}

const ClockSync::Sample* ClockSync::best(double now) const noexcept {
  const std::size_t cap = static_cast<std::size_t>(params_.window);
  const Sample* out = nullptr;
  double out_u = 0.0;
  for (std::size_t i = 0; i < size_; ++i) {
    const Sample& s = ring_[(head_ + i) % cap];
    const double age = now - s.taken;
    if (!(age <= params_.max_sample_age)) continue;
    const double u = half_width(s, now);
    if (out == nullptr || u < out_u) {
      out = &s;
      out_u = u;
    }
  }
  return out;
}

ClockEstimate ClockSync::estimate(double now) const noexcept {
  ClockEstimate e;
  if (!std::isfinite(now)) return e;
  const std::size_t cap = static_cast<std::size_t>(params_.window);
  int fresh = 0;
  for (std::size_t i = 0; i < size_; ++i) {
    if (now - ring_[(head_ + i) % cap].taken <= params_.max_sample_age) ++fresh;
  }
  const Sample* b = best(now);
  if (b == nullptr || fresh < params_.min_samples) return e;
  e.valid = true;
  e.offset = b->offset;
  e.round_trip = b->round_trip;
  e.one_way = b->round_trip / 2.0;
  e.uncertainty = half_width(*b, now);
  return e;
}

void ClockSync::clear() noexcept {
  head_ = 0;
  size_ = 0;
  pending_size_ = 0;
}

std::uint64_t ClockSync::rejected() const noexcept {
  std::uint64_t n = 0;
  for (std::size_t i = 1; i < kSyncResultCount; ++i) {
    if (static_cast<SyncResult>(i) != SyncResult::kJump) n += counts_[i];
  }
  return n;
}

// ---------------------------------------------------------------------------------------------
// PeerClockSync

namespace {

// Largest difference between the echoed and the recorded request send time [s] (the echo
// travels as int64 nanoseconds).
constexpr double kEchoTolerance = 1e-6;

}  // namespace

PeerClockSync::PeerClockSync(const ClockSyncParams& params)
    : params_(params), peers_{Peer(params), Peer(params), Peer(params), Peer(params)} {
  static_assert(kMaxPeers == 4, "peers_ initialiser lists kMaxPeers entries");
}

void PeerClockSync::request_sent(std::uint64_t id, double r1) noexcept {
  if (id == 0) return;
  requests_[id % kMaxOutstanding] = {id, r1};
}

PeerClockSync::Peer* PeerClockSync::slot_for(std::uint64_t key, double now) noexcept {
  Peer* free_slot = nullptr;
  Peer* oldest = &peers_[0];
  for (Peer& p : peers_) {
    if (p.key == key) return &p;
    if (p.key == 0 && free_slot == nullptr) free_slot = &p;
    if (p.last_heard < oldest->last_heard) oldest = &p;
  }
  Peer* s = free_slot != nullptr ? free_slot : oldest;
  s->key = key;
  s->last_id = 0;
  s->last_heard = now;
  s->sync.clear();
  return s;
}

SyncResult PeerClockSync::add_reply(std::uint64_t peer, std::uint64_t id, double echoed_r1,
                                    double o2, double o3, double r4, double now) noexcept {
  auto reject = [this](SyncResult r) {
    ++counts_[static_cast<std::size_t>(r)];
    return r;
  };
  if (peer == 0) return reject(SyncResult::kUnknownPeer);
  const Request& q = requests_[id % kMaxOutstanding];
  if (id == 0 || q.id != id || !std::isfinite(echoed_r1) ||
      !(std::fabs(echoed_r1 - q.r1) <= kEchoTolerance)) {
    return reject(SyncResult::kUnmatched);
  }
  for (const Peer& p : peers_) {
    if (p.key == peer && id <= p.last_id) return reject(SyncResult::kUnmatched);
  }
  Peer* p = slot_for(peer, now);
  p->last_id = id;
  p->last_heard = now;
  return p->sync.add_robot_initiated(q.r1, o2, o3, r4, now);
}

ClockEstimate PeerClockSync::estimate(std::uint64_t peer, double now) const noexcept {
  const ClockSync* s = this->peer(peer);
  return s != nullptr ? s->estimate(now) : ClockEstimate{};
}

const ClockSync* PeerClockSync::peer(std::uint64_t peer) const noexcept {
  if (peer == 0) return nullptr;
  for (const Peer& p : peers_) {
    if (p.key == peer) return &p.sync;
  }
  return nullptr;
}

std::uint64_t PeerClockSync::count(SyncResult result) const noexcept {
  std::uint64_t n = counts_[static_cast<std::size_t>(result)];
  for (const Peer& p : peers_) n += p.sync.count(result);
  return n;
}

std::uint64_t PeerClockSync::rejected() const noexcept {
  std::uint64_t n = 0;
  for (std::size_t i = 0; i < kSyncResultCount; ++i) {
    const auto r = static_cast<SyncResult>(i);
    if (r != SyncResult::kAccepted && r != SyncResult::kJump) n += count(r);
  }
  return n;
}

}  // namespace skinaid::net
