#pragma once
//! \file board_emulator.hpp
//! An emulated link sensor board (issue 8) on a pseudo-terminal: it writes link_protocol.hpp
//! frames to the master side of a pty (openpty), exactly the bytes the firmware sends on its
//! UART, so the host's real SerialPort / BoardLink read them from the slave path (a
//! /dev/pts/N, or a stable symlink to it, like udev's /dev/serial/by-id/ links).
//!
//! One emulator can stand for several boards sharing the line (ids first_board_id ...), each
//! with its own sequence number and clock. Everything is deterministic: sample values and
//! garbage come from a seeded generator and board time advances by exactly one sample period
//! per sample frame, unless a test says otherwise. Faults are injected by the test:
//! garbage bytes, frames with dropped bytes, frames with a corrupted CRC, lost frames
//! (sequence numbers skipped), per-sensor flags, restarts (sequence back to 0 with the reset
//! marker), silence (simply send nothing) and unplugging (the pty is closed and the symlink
//! removed; replug() creates a new pty and points the symlink at it).
//!
//! The board side also reads the host's config frames (service()) and applies them like the
//! firmware: rate, heartbeat period and sensor list.
//!
//! Setup (constructor, replug()) throws std::runtime_error; the send_*() calls and service()
//! return Status and do not allocate.

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "skinaid/core/status.hpp"
#include "skinaid/hw/link_protocol.hpp"

namespace skinaid::hw {

struct BoardEmulatorConfig {
  std::uint8_t first_board_id = 1;  //!< id of board 0 (0..254)
  int boards = 1;                   //!< boards on this line, 1..32
  int proximity_sensors = 8;        //!< per board: ids 0.., Si1143 addresses 0x5A.. [1]
  int taxels = 8;                   //!< per board: ids after the proximity sensors [1]
  double rate_hz = 100.0;           //!< sample frames per second per board [Hz], 1..1000
  double heartbeat_period = 1.0;    //!< [s], 0.1..60
  std::uint64_t seed = 1;           //!< seed of values and garbage
  std::string link_path;            //!< optional symlink made to point at the pty slave
};

class BoardEmulator {
 public:
  //! Opens the pty (raw mode) and makes the symlink. Throws std::invalid_argument for a bad
  //! configuration, std::runtime_error when openpty or the symlink fails.
  explicit BoardEmulator(BoardEmulatorConfig config);
  ~BoardEmulator();
  BoardEmulator(const BoardEmulator&) = delete;
  BoardEmulator& operator=(const BoardEmulator&) = delete;

  //! The path the host should open: link_path when set, else the pty slave.
  const std::string& path() const noexcept;
  //! The pty slave's path (/dev/pts/N; changes on replug()).
  const std::string& pty_path() const noexcept { return pty_path_; }
  //! The master fd (-1 while unplugged).
  int master_fd() const noexcept { return master_; }
  int board_count() const noexcept { return static_cast<int>(boards_.size()); }
  std::uint8_t board_id(int b) const noexcept { return boards_[b].id; }

  //! One sample frame of board `b`: advance its clock by one period, new values, send.
  //! kOk; kInvalidArgument (bad b); kIoError (unplugged or write failed); kTimeout when the
  //! host did not drain the pty within 1 s.
  Status send_samples(int b = 0) noexcept;
  //! One heartbeat of board `b` (its clock does not advance).
  Status send_heartbeat(int b = 0) noexcept;
  //! `n` seeded random bytes (0x00 included: they cut the garbage into bad frames).
  Status send_garbage(std::size_t n) noexcept;
  //! A sample frame whose CRC has one bit flipped (uses up a sequence number).
  Status send_corrupt_crc(int b = 0) noexcept;
  //! A sample frame with `k` >= 1 of its encoded bytes (not the delimiter) removed at seeded
  //! positions (uses up a sequence number).
  Status send_dropped_bytes(int b = 0, int k = 1) noexcept;
  //! Raw bytes as given (for hand-made frames).
  Status send_bytes(const std::uint8_t* data, std::size_t n) noexcept;
  //! Lose `n` frames of board b: their sequence numbers and periods pass, nothing is sent.
  void skip(int b, int n) noexcept;
  //! Board b restarts: sequence 0, clock 0, the next frame carries kFrameReset.
  void restart(int b = 0) noexcept;
  //! Restart without the reset marker reaching the host (the reset frame is lost).
  void restart_unmarked(int b = 0) noexcept;
  //! Silent boards send nothing (send_samples / send_heartbeat return kOk without writing,
  //! and their clock and sequence do not advance), as a board with a dead UART or radio.
  //! Safe to call from another thread while run() streams.
  void set_silent(bool silent) noexcept { silent_.store(silent, std::memory_order_relaxed); }
  bool silent() const noexcept { return silent_.load(std::memory_order_relaxed); }
  //! While on, run() sends seeded garbage bytes in place of every sample frame (a noisy or
  //! mis-configured line). Safe to call from another thread while run() streams.
  void set_garbage(bool on) noexcept { garbage_.store(on, std::memory_order_relaxed); }
  //! Flags reported for sensor index `i` (0-based in the sensor list) of board b from now on.
  void set_sensor_flags(int b, int i, std::uint8_t flags) noexcept;

  //! Read host->board bytes for up to `timeout_ms` [ms] and apply config frames addressed to
  //! a board here (or kAnyBoard). kOk; kCorrupt when a bad frame arrived; kIoError unplugged.
  Status service(int timeout_ms) noexcept;

  //! Close the pty (the host sees a hang-up) and remove the symlink.
  void unplug() noexcept;
  //! Open a new pty and point the symlink at it. Throws std::runtime_error on failure.
  void replug();
  bool plugged() const noexcept { return master_ >= 0; }

  //! Stream in real time: every board at its rate, heartbeats at their period, config frames
  //! applied, until `duration` [s] has passed (< 0: forever) or *stop becomes non-zero.
  //! While nobody reads the pty its buffer fills and frames are lost (frames_lost()), as on a
  //! UART. Returns kOk, or kIoError when the pty failed.
  Status run(double duration, const volatile int* stop) noexcept;

  //! Next sequence number of board b.
  std::uint16_t sequence(int b = 0) const noexcept { return boards_[b].sequence; }
  //! Board b's clock [us].
  std::uint32_t board_time(int b = 0) const noexcept { return boards_[b].time_us; }
  //! The config in use by board b.
  const LinkConfig& config(int b = 0) const noexcept { return boards_[b].config; }
  //! Values of the last sample frame of board b (config(b).count entries).
  const LinkSample* last_samples(int b = 0) const noexcept { return boards_[b].last; }
  //! Config frames applied (all boards) [1].
  std::uint32_t configs_applied() const noexcept { return configs_applied_; }
  //! Good frames written [1].
  std::uint32_t frames_sent() const noexcept { return frames_sent_; }
  //! Frames run() could not write because the pty was full (nobody reading) [1].
  std::uint32_t frames_lost() const noexcept { return frames_lost_; }

 private:
  struct Board {
    std::uint8_t id = 0;
    std::uint16_t sequence = 0;
    std::uint32_t time_us = 0;
    bool reset_pending = true;
    LinkConfig config{};
    std::uint8_t flags[kMaxSamples]{};
    LinkSample last[kMaxSamples]{};
    double phase = 0.0;
    std::uint16_t i2c_errors = 0, sensor_faults = 0, rx_errors = 0, frames_sent = 0;
  };
  void open_pty();
  void close_pty() noexcept;
  bool valid(int b) const noexcept { return b >= 0 && b < static_cast<int>(boards_.size()); }
  std::uint32_t period_us(const Board& board) const noexcept;
  void make_samples(Board& board, LinkFrame& frame) noexcept;
  void header(Board& board, std::uint8_t type, LinkFrame& frame) noexcept;
  Status write_all(const std::uint8_t* data, std::size_t n) noexcept;

  BoardEmulatorConfig config_;
  std::vector<Board> boards_;
  std::mt19937_64 rng_;
  int master_ = -1;
  int slave_ = -1;
  std::string pty_path_;
  LinkFrame frame_{};
  LinkFrame rx_frame_{};
  LinkDecoder decoder_;
  std::uint32_t configs_applied_ = 0;
  std::uint32_t frames_sent_ = 0;
  std::uint32_t frames_lost_ = 0;
  int write_timeout_ms_ = 1000;  // send_*: wait this long for a full pty to drain
  std::atomic<bool> silent_{false};
  std::atomic<bool> garbage_{false};
};

}  // namespace skinaid::hw
