// libFuzzer target: clock-sync replies as the robot station receives them, through
// PeerClockSync (request matching, per-participant estimators) and each peer's ClockSync.
// The input is a stream of 48-byte records: a request the robot sends, or a reply from one of
// a few peers with arbitrary ids, echoes and stamps (NaN, inf, negative and huge included).
// Invariants (a violation traps): every estimate is finite with uncertainty >= 0 when valid;
// replies to requests never sent are never accepted; one peer's replies never change another
// peer's estimate.
#include <cmath>
#include <cstdint>
#include <cstring>

#include "fuzz_bytes.hpp"

#include "skinaid/net/clock_sync.hpp"

namespace {

using namespace skinaid::net;
using skinaid::fuzz::require;
using skinaid::fuzz::take;

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  ClockSyncParams params;
  params.max_round_trip = 1.0;
  PeerClockSync sync(params);
  double now = 0.0;
  std::uint64_t next_id = 1;
  constexpr std::size_t kRecord = 48;
  for (std::size_t off = 0; off + kRecord <= size; off += kRecord) {
    const std::uint8_t* p = data + off;
    const std::uint8_t op = take<std::uint8_t>(p);
    const std::uint64_t peer = take<std::uint8_t>(p) % 6;  // 0 is "unknown"
    now += static_cast<double>(take<std::uint16_t>(p)) * 1e-4;
    if ((op & 1) == 0) {
      sync.request_sent(next_id++, now);
      continue;
    }
    std::uint64_t id = take<std::uint32_t>(p);
    if ((op & 2) != 0) id = next_id - 1 - (id % 4);  // mostly recent requests
    const double echo = (op & 4) != 0 ? take<double>(p) : now - static_cast<double>(id % 7) * 0.1;
    const double o2 = take<double>(p), o3 = take<double>(p);
    const double r4 = now;
    // The other peers' estimates must not move.
    ClockEstimate before[6];
    for (std::uint64_t q = 1; q < 6; ++q) before[q] = sync.estimate(q, now);
    const SyncResult r = sync.add_reply(peer, id, echo, o2, o3, r4, now);
    if (id == 0 || id >= next_id) require(r != SyncResult::kAccepted && r != SyncResult::kJump);
    for (std::uint64_t q = 1; q < 6; ++q) {
      if (q == peer || sync.peer(q) == nullptr) continue;  // (or evicted for a new peer)
      const ClockEstimate e = sync.estimate(q, now);
      require(e.valid == before[q].valid);
      if (e.valid) require(e.offset == before[q].offset);
    }
    for (std::uint64_t q = 0; q < 6; ++q) {
      const ClockEstimate e = sync.estimate(q, now);
      if (e.valid)
        require(std::isfinite(e.offset) && std::isfinite(e.uncertainty) && e.uncertainty >= 0.0);
    }
  }
  return 0;
}
