#include "skinaid/hw/board_emulator.hpp"

#include <fcntl.h>
#include <poll.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <utility>

namespace skinaid::hw {

namespace {

double steady_seconds() {
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}

std::string sys_error(const std::string& what) {
  return "board emulator: " + what + ": " + std::strerror(errno);
}

}  // namespace

BoardEmulator::BoardEmulator(BoardEmulatorConfig config)
    : config_(std::move(config)), rng_(config_.seed) {
  const auto& c = config_;
  if (c.boards < 1 || c.boards > 32 || c.first_board_id + c.boards - 1 > 254)
    throw std::invalid_argument("board emulator: boards must be 1..32 with ids <= 254, got " +
                                std::to_string(c.boards) + " from id " +
                                std::to_string(c.first_board_id));
  if (c.proximity_sensors < 0 || c.taxels < 0 || c.proximity_sensors + c.taxels < 1 ||
      c.proximity_sensors + c.taxels > kMaxSamples)
    throw std::invalid_argument("board emulator: proximity_sensors + taxels must be 1.." +
                                std::to_string(kMaxSamples));
  if (!(c.rate_hz >= 1.0 && c.rate_hz <= kMaxRateHz))
    throw std::invalid_argument("board emulator: rate_hz must be 1..1000 [Hz]");
  if (!(c.heartbeat_period >= 0.1 && c.heartbeat_period <= 60.0))
    throw std::invalid_argument("board emulator: heartbeat_period must be 0.1..60 [s]");
  boards_.resize(static_cast<std::size_t>(c.boards));
  std::uniform_real_distribution<double> phase(0.0, 6.283185307179586);
  for (int b = 0; b < c.boards; ++b) {
    Board& board = boards_[static_cast<std::size_t>(b)];
    board.id = static_cast<std::uint8_t>(c.first_board_id + b);
    board.phase = phase(rng_);
    LinkConfig& lc = board.config;
    lc.config_id = 0;
    lc.rate_hz = static_cast<std::uint16_t>(std::lround(c.rate_hz));
    lc.heartbeat_ms = static_cast<std::uint16_t>(std::lround(c.heartbeat_period * 1000.0));
    lc.count = static_cast<std::uint8_t>(c.proximity_sensors + c.taxels);
    for (int i = 0; i < lc.count; ++i) {
      const bool prox = i < c.proximity_sensors;
      lc.sensors[i].sensor_id = static_cast<std::uint8_t>(i);
      lc.sensors[i].kind = prox ? kKindProximity : kKindTaxel;
      lc.sensors[i].channel = static_cast<std::uint8_t>(prox ? 0x5A + i : i - c.proximity_sensors);
    }
  }
  open_pty();
}

BoardEmulator::~BoardEmulator() {
  unplug();
}

const std::string& BoardEmulator::path() const noexcept {
  return config_.link_path.empty() ? pty_path_ : config_.link_path;
}

void BoardEmulator::open_pty() {
  termios tio{};
  cfmakeraw(&tio);
  tio.c_cflag |= CLOCAL | CREAD;
  cfsetispeed(&tio, B115200);
  cfsetospeed(&tio, B115200);
  char name[256] = {0};
  int master = -1, slave = -1;
  if (::openpty(&master, &slave, name, &tio, nullptr) != 0)
    throw std::runtime_error(sys_error("openpty"));
  ::fcntl(master, F_SETFD, FD_CLOEXEC);
  ::fcntl(slave, F_SETFD, FD_CLOEXEC);
  const int fl = ::fcntl(master, F_GETFL);
  ::fcntl(master, F_SETFL, fl | O_NONBLOCK);
  master_ = master;
  slave_ = slave;  // kept open so the master never sees EIO while no host is attached
  pty_path_ = name;
  if (!config_.link_path.empty()) {
    ::unlink(config_.link_path.c_str());
    if (::symlink(pty_path_.c_str(), config_.link_path.c_str()) != 0) {
      const std::string msg = sys_error("symlink " + config_.link_path + " -> " + pty_path_);
      close_pty();
      throw std::runtime_error(msg);
    }
  }
  decoder_.discard();
}

void BoardEmulator::close_pty() noexcept {
  if (master_ >= 0) ::close(master_);
  if (slave_ >= 0) ::close(slave_);
  master_ = slave_ = -1;
}

void BoardEmulator::unplug() noexcept {
  close_pty();
  if (!config_.link_path.empty()) ::unlink(config_.link_path.c_str());
}

void BoardEmulator::replug() {
  unplug();
  open_pty();
}

std::uint32_t BoardEmulator::period_us(const Board& board) const noexcept {
  return static_cast<std::uint32_t>(1000000u / std::max<std::uint16_t>(board.config.rate_hz, 1));
}

void BoardEmulator::header(Board& board, std::uint8_t type, LinkFrame& f) noexcept {
  f.header.version = kProtocolVersion;
  f.header.type = type;
  f.header.board_id = board.id;
  f.header.flags = board.reset_pending ? kFrameReset : 0;
  f.header.sequence = board.sequence;
  f.header.board_time = board.time_us;
  board.reset_pending = false;
  ++board.sequence;
  ++board.frames_sent;
}

void BoardEmulator::make_samples(Board& board, LinkFrame& f) noexcept {
  board.time_us += period_us(board);
  header(board, kFrameSamples, f);
  const double t = board.time_us * 1e-6;
  std::uniform_int_distribution<int> noise(-6, 6);
  f.sample_count = board.config.count;
  for (std::uint8_t i = 0; i < board.config.count; ++i) {
    const LinkSensorConfig& s = board.config.sensors[i];
    LinkSample& out = f.samples[i];
    out.sensor_id = s.sensor_id;
    out.kind = s.kind;
    double v = 0.0;
    if (s.kind == kKindProximity) {
      // An object approaching and receding (0.2 Hz), plus ADC noise: 300 .. 2300 counts.
      v = 1300.0 + 1000.0 * std::sin(6.283185307179586 * 0.2 * t + board.phase + 0.4 * i) +
          noise(rng_);
    } else {
      // Taxel: pressed for 1 s out of every 5, staggered per taxel.
      const double cycle = std::fmod(t + 0.7 * i, 5.0);
      v = (cycle < 1.0 ? 600.0 : 4.0) + 0.5 * noise(rng_);
    }
    out.value = static_cast<std::uint16_t>(std::clamp(std::lround(v), 0L, 65535L));
    out.flags = board.flags[i];
    if (out.flags != 0) ++board.sensor_faults;
    board.last[i] = out;
  }
}

Status BoardEmulator::write_all(const std::uint8_t* data, std::size_t n) noexcept {
  if (master_ < 0) return Status::kIoError;
  std::size_t done = 0;
  while (done < n) {
    const ssize_t w = ::write(master_, data + done, n - done);
    if (w > 0) {
      done += static_cast<std::size_t>(w);
      continue;
    }
    if (w < 0 && errno == EINTR) continue;
    if (w < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
      if (write_timeout_ms_ == 0) return Status::kTimeout;
      pollfd pfd{master_, POLLOUT, 0};
      const int pr = ::poll(&pfd, 1, write_timeout_ms_);
      if (pr == 0) return Status::kTimeout;
      if (pr < 0 && errno != EINTR) return Status::kIoError;
      continue;
    }
    return Status::kIoError;
  }
  return Status::kOk;
}

Status BoardEmulator::send_samples(int b) noexcept {
  if (!valid(b)) return Status::kInvalidArgument;
  if (silent_) return Status::kOk;
  make_samples(boards_[static_cast<std::size_t>(b)], frame_);
  std::uint8_t out[kMaxEncodedSize];
  const std::size_t n = link_encode(frame_, out, sizeof(out));
  const Status s = write_all(out, n);
  if (s == Status::kOk) ++frames_sent_;
  return s;
}

Status BoardEmulator::send_heartbeat(int b) noexcept {
  if (!valid(b)) return Status::kInvalidArgument;
  if (silent_) return Status::kOk;
  Board& board = boards_[static_cast<std::size_t>(b)];
  header(board, kFrameHeartbeat, frame_);
  LinkHeartbeat& hb = frame_.heartbeat;
  hb.status = 0;
  for (std::uint8_t i = 0; i < board.config.count; ++i) {
    if (board.flags[i] != 0) hb.status |= kBoardSensorFault;
  }
  hb.config_id = board.config.config_id;
  hb.rate_hz = board.config.rate_hz;
  hb.sensor_count = board.config.count;
  hb.i2c_errors = board.i2c_errors;
  hb.sensor_faults = board.sensor_faults;
  hb.rx_errors = board.rx_errors;
  hb.overruns = 0;
  hb.frames_sent = board.frames_sent;
  std::uint8_t out[kMaxEncodedSize];
  const std::size_t n = link_encode(frame_, out, sizeof(out));
  const Status s = write_all(out, n);
  if (s == Status::kOk) ++frames_sent_;
  return s;
}

Status BoardEmulator::send_garbage(std::size_t n) noexcept {
  std::uint8_t buf[256];
  std::uniform_int_distribution<int> byte(0, 255);
  while (n > 0) {
    const std::size_t k = std::min(n, sizeof(buf));
    for (std::size_t i = 0; i < k; ++i) buf[i] = static_cast<std::uint8_t>(byte(rng_));
    const Status s = write_all(buf, k);
    if (s != Status::kOk) return s;
    n -= k;
  }
  return Status::kOk;
}

Status BoardEmulator::send_corrupt_crc(int b) noexcept {
  if (!valid(b)) return Status::kInvalidArgument;
  make_samples(boards_[static_cast<std::size_t>(b)], frame_);
  std::uint8_t raw[kMaxRawSize];
  const std::size_t n = link_build_raw(frame_, raw, sizeof(raw));
  std::uniform_int_distribution<int> bit(0, 15);
  const int k = bit(rng_);
  raw[n - 2 + static_cast<std::size_t>(k / 8)] ^= static_cast<std::uint8_t>(1u << (k % 8));
  std::uint8_t out[kMaxEncodedSize];
  const std::size_t e = link_wrap_raw(raw, n, out, sizeof(out));
  return write_all(out, e);
}

Status BoardEmulator::send_dropped_bytes(int b, int k) noexcept {
  if (!valid(b) || k < 1) return Status::kInvalidArgument;
  make_samples(boards_[static_cast<std::size_t>(b)], frame_);
  std::uint8_t out[kMaxEncodedSize];
  // Remove bytes between the delimiters (indices 1 .. n-2).
  std::size_t n = link_encode(frame_, out, sizeof(out));
  for (int j = 0; j < k && n > 2; ++j) {
    std::uniform_int_distribution<std::size_t> pos(1, n - 2);
    const std::size_t p = pos(rng_);
    std::memmove(out + p, out + p + 1, n - p - 1);
    --n;
  }
  return write_all(out, n);
}

Status BoardEmulator::send_bytes(const std::uint8_t* data, std::size_t n) noexcept {
  if (data == nullptr && n > 0) return Status::kInvalidArgument;
  return write_all(data, n);
}

void BoardEmulator::skip(int b, int n) noexcept {
  if (!valid(b) || n <= 0) return;
  Board& board = boards_[static_cast<std::size_t>(b)];
  board.sequence = static_cast<std::uint16_t>(board.sequence + n);
  board.time_us += period_us(board) * static_cast<std::uint32_t>(n);
  board.frames_sent = static_cast<std::uint16_t>(board.frames_sent + n);
}

void BoardEmulator::restart(int b) noexcept {
  if (!valid(b)) return;
  Board& board = boards_[static_cast<std::size_t>(b)];
  board.sequence = 0;
  board.time_us = 0;
  board.reset_pending = true;
  board.i2c_errors = board.sensor_faults = board.rx_errors = board.frames_sent = 0;
}

void BoardEmulator::restart_unmarked(int b) noexcept {
  restart(b);
  if (!valid(b)) return;
  Board& board = boards_[static_cast<std::size_t>(b)];
  // The reset frame (sequence 0) is lost on the way.
  board.reset_pending = false;
  board.sequence = 1;
  board.time_us = period_us(board);
}

void BoardEmulator::set_sensor_flags(int b, int i, std::uint8_t flags) noexcept {
  if (!valid(b) || i < 0 || i >= kMaxSamples) return;
  boards_[static_cast<std::size_t>(b)].flags[i] = flags;
}

Status BoardEmulator::service(int timeout_ms) noexcept {
  if (master_ < 0) return Status::kIoError;
  pollfd pfd{master_, POLLIN, 0};
  const int pr = ::poll(&pfd, 1, std::max(timeout_ms, 0));
  if (pr <= 0 || (pfd.revents & POLLIN) == 0) return Status::kOk;
  std::uint8_t buf[512];
  const ssize_t n = ::read(master_, buf, sizeof(buf));
  if (n <= 0) return Status::kOk;  // EIO while no host holds the slave: nothing to do
  bool corrupt = false;
  for (ssize_t i = 0; i < n; ++i) {
    bool complete = false;
    if (decoder_.feed(buf[i], rx_frame_, complete) != kLinkOk) {
      corrupt = true;
      for (Board& board : boards_) ++board.rx_errors;
      continue;
    }
    if (!complete || rx_frame_.header.type != kFrameConfig) continue;
    for (Board& board : boards_) {
      if (rx_frame_.header.board_id != board.id && rx_frame_.header.board_id != kAnyBoard) continue;
      board.config = rx_frame_.config;
      std::fill(std::begin(board.flags), std::end(board.flags), std::uint8_t{0});
      ++configs_applied_;
    }
  }
  return corrupt ? Status::kCorrupt : Status::kOk;
}

Status BoardEmulator::run(double duration, const volatile int* stop) noexcept {
  // Like a UART nobody listens to: when the pty is full, frames are lost, not waited for.
  struct Restore {
    int& v;
    int old;
    ~Restore() { v = old; }
  } restore{write_timeout_ms_, write_timeout_ms_};
  write_timeout_ms_ = 0;
  const double t0 = steady_seconds();
  const std::size_t nb = boards_.size();
  // Next due times [s] per board: samples and heartbeats. Start with a heartbeat each.
  double next_sample[32];
  double next_hb[32];
  for (std::size_t b = 0; b < nb; ++b) {
    next_sample[b] = t0;
    next_hb[b] = t0;
  }
  while (true) {
    const double now = steady_seconds();
    if (stop != nullptr && *stop != 0) return Status::kOk;
    if (duration >= 0.0 && now - t0 >= duration) return Status::kOk;
    double due = t0 + (duration >= 0.0 ? duration : 1e9);
    for (std::size_t b = 0; b < nb; ++b) {
      const Board& board = boards_[b];
      const double period = 1.0 / std::max<std::uint16_t>(board.config.rate_hz, 1);
      if (now >= next_hb[b]) {
        const Status s = send_heartbeat(static_cast<int>(b));
        if (s == Status::kTimeout)
          ++frames_lost_;
        else if (s != Status::kOk)
          return s;
        next_hb[b] += board.config.heartbeat_ms * 1e-3;
        if (next_hb[b] < now) next_hb[b] = now + board.config.heartbeat_ms * 1e-3;
      }
      if (now >= next_sample[b]) {
        const Status s = garbage_.load(std::memory_order_relaxed)
                             ? send_garbage(48)
                             : send_samples(static_cast<int>(b));
        if (s == Status::kTimeout)
          ++frames_lost_;
        else if (s != Status::kOk)
          return s;
        next_sample[b] += period;
        if (next_sample[b] < now - 0.1) next_sample[b] = now + period;  // fell far behind
      }
      due = std::min({due, next_sample[b], next_hb[b]});
    }
    // Wait for host input until the next frame is due (poll() is the pacing timer).
    const double wait = due - steady_seconds();
    const int wait_ms = wait > 0.0 ? static_cast<int>(std::ceil(wait * 1000.0)) : 0;
    const Status s = service(std::min(wait_ms, 100));
    if (s == Status::kIoError) return s;
  }
}

}  // namespace skinaid::hw
