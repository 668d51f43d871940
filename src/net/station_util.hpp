#pragma once
// Private helpers of the two stations: the station clock and the event line writer.
#include <unistd.h>

#include <array>
#include <atomic>
#include <cstdarg>
#include <cstddef>
#include <cstdio>

#include "skinaid/aid/output_stage.hpp"
#include "skinaid/core/clock.hpp"
#include "skinaid/net/dds.hpp"
#include "skinaid/net/stop_ramp.hpp"

namespace skinaid::net {

//! Station clock [s since the Unix epoch]: the wall clock read once at construction, advanced
//! by the monotonic clock (never jumps; the NTP-style sync measures the offset between the two
//! stations' clocks).
class StationClock {
 public:
  StationClock() noexcept : wall0_(1e-9 * static_cast<double>(dds_time())) {}
  double now() const noexcept { return wall0_ + mono_.now(); }

 private:
  MonotonicClock mono_;
  double wall0_;
};

//! One event line per call, formatted into a stack buffer and written with write(2): no
//! allocation, no stdio buffering (a test reading the pipe sees each line at once).
class EventSink {
 public:
  explicit EventSink(int fd) noexcept : fd_(fd) {}
  __attribute__((format(printf, 2, 3))) void printf(const char* fmt, ...) const noexcept {
    if (fd_ < 0) return;
    char buf[512];
    va_list ap;
    va_start(ap, fmt);
    const int n = std::vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    if (n <= 0) return;
    std::size_t len =
        static_cast<std::size_t>(n) < sizeof buf ? static_cast<std::size_t>(n) : sizeof buf - 1;
    const char* b = buf;
    while (len > 0) {
      const ssize_t w = ::write(fd_, b, len);
      if (w <= 0) return;
      b += w;
      len -= static_cast<std::size_t>(w);
    }
  }

 private:
  int fd_;
};

//! One robot-initiated clock-sync exchange [s]: r1 robot send, o2/o3 operator receive/reply,
//! r4 robot receive.
struct SyncSample {
  std::uint64_t peer = 0;                 // the replying participant (DDS instance handle)
  std::uint64_t id = 0;                   // the request the reply answers
  double r1 = 0, o2 = 0, o3 = 0, r4 = 0;  // r1 as echoed by the reply [s]
};

//! Single-producer single-consumer ring (the sync thread stamps replies on arrival, the
//! control thread feeds them to ClockSync). Lock-free, no allocation; full: the newest is lost.
class SyncRing {
 public:
  bool push(const SyncSample& x) noexcept {
    const std::size_t h = head_.load(std::memory_order_relaxed);
    if (h - tail_.load(std::memory_order_acquire) >= buf_.size()) return false;
    buf_[h % buf_.size()] = x;
    head_.store(h + 1, std::memory_order_release);
    return true;
  }
  bool pop(SyncSample& x) noexcept {
    const std::size_t t = tail_.load(std::memory_order_relaxed);
    if (t == head_.load(std::memory_order_acquire)) return false;
    x = buf_[t % buf_.size()];
    tail_.store(t + 1, std::memory_order_release);
    return true;
  }

 private:
  std::array<SyncSample, 32> buf_{};
  std::atomic<std::size_t> head_{0}, tail_{0};
};

// The last stage before the arm: during a stop the velocity actually sent (after the aid and
// every limiter) never speeds up (StopEnvelope, stop_ramp.hpp).
class EnvelopeStage final : public aid::OutputStage {
 public:
  explicit EnvelopeStage(std::size_t joints) : envelope_(joints) {}
  Status apply(Eigen::VectorXd& qdot) noexcept override {
    const auto n = static_cast<std::size_t>(qdot.size());
    return stopping_ ? envelope_.limit(qdot.data(), n) : envelope_.pass(qdot.data(), n);
  }
  void set_stopping(bool stopping) noexcept { stopping_ = stopping; }
  void reset() noexcept { envelope_.reset(); }

 private:
  StopEnvelope envelope_;
  bool stopping_ = false;
};

}  // namespace skinaid::net
