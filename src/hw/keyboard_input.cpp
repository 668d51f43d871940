#include "skinaid/hw/keyboard_input.hpp"

#include <fcntl.h>
#include <poll.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace skinaid::hw {

namespace {
enum Axis { kAx = 0, kAy = 1, kAz = 2, kApitch = 3, kAyaw = 4 };
}

Diagnostics KeyboardConfig::validate(const SourceLoc& where) const {
  Diagnostics d;
  auto pos = [&](const char* k, double v) {
    if (!std::isfinite(v) || !(v > 0.0))
      d.add(where, std::string("keyboard.") + k + " must be > 0");
  };
  pos("step", step);
  pos("angle_step", angle_step);
  if (!(travel >= step) || !std::isfinite(travel)) d.add(where, "keyboard.travel must be >= step");
  if (!(angle_travel >= angle_step) || !std::isfinite(angle_travel)) {
    d.add(where, "keyboard.angle_travel must be >= angle_step");
  }
  if (!std::isfinite(tau) || tau < 0.0) d.add(where, "keyboard.tau must be >= 0 [s]");
  if (!std::isfinite(enable_hold) || !(enable_hold > 0.0) || enable_hold > 2.0)
    d.add(where, "keyboard.enable_hold must be in (0, 2] [s]");
  return d;
}

KeyboardInput::KeyboardInput(int fd, const KeyboardConfig& config, const Clock& clock)
    : config_(config), clock_(clock), fd_(fd) {
  config.validate(SourceLoc{"keyboard", 0, 0}).throw_if_any("invalid keyboard config");
  const std::string what = "keyboard on fd " + std::to_string(fd);
  if (fd < 0 || !::isatty(fd)) throw std::runtime_error(what + ": not a terminal");
  if (::tcgetattr(fd, &saved_) != 0) {
    throw std::runtime_error(what + ": tcgetattr failed: " + std::strerror(errno));
  }
  termios raw = saved_;
  raw.c_lflag &= static_cast<tcflag_t>(~(ICANON | ECHO | IEXTEN));
  raw.c_iflag &= static_cast<tcflag_t>(~(IXON | ICRNL | INLCR | IGNCR));
  raw.c_cc[VMIN] = 0;
  raw.c_cc[VTIME] = 0;
  if (::tcsetattr(fd, TCSANOW, &raw) != 0) {
    throw std::runtime_error(what + ": tcsetattr (raw mode) failed: " + std::strerror(errno));
  }
  saved_flags_ = ::fcntl(fd, F_GETFL);
  if (saved_flags_ < 0 || ::fcntl(fd, F_SETFL, saved_flags_ | O_NONBLOCK) < 0) {
    ::tcsetattr(fd, TCSANOW, &saved_);
    throw std::runtime_error(what + ": cannot set O_NONBLOCK: " + std::strerror(errno));
  }
  last_t_ = clock_.now();
}

KeyboardInput::~KeyboardInput() {
  ::tcsetattr(fd_, TCSANOW, &saved_);
  if (saved_flags_ >= 0) ::fcntl(fd_, F_SETFL, saved_flags_);
}

InputCapabilities KeyboardInput::capabilities() const noexcept {
  InputCapabilities c;
  c.translation = true;
  c.orientation = true;
  c.absolute = false;
  c.force = false;
  c.enable_button = true;  // held space bar (auto-repeat keeps it), see enable_hold
  c.buttons = 0;
  return c;
}

void KeyboardInput::add(int axis, double delta) noexcept {
  const double lim = axis >= kApitch ? config_.angle_travel : config_.travel;
  axis_[axis] = std::clamp(axis_[axis] + delta, -lim, lim);
}

void KeyboardInput::key(char k) noexcept {
  ++keys_;
  const double s = config_.step, a = config_.angle_step;
  switch (k) {
    case 'w':
      add(kAx, s);
      break;
    case 's':
      add(kAx, -s);
      break;
    case 'a':
      add(kAy, s);
      break;
    case 'd':
      add(kAy, -s);
      break;
    case 'U':
      add(kAz, s);
      break;  // arrow up
    case 'D':
      add(kAz, -s);
      break;  // arrow down
    case 'L':
      add(kAyaw, a);
      break;  // arrow left
    case 'R':
      add(kAyaw, -a);
      break;  // arrow right
    case 'i':
      add(kApitch, a);
      break;
    case 'k':
      add(kApitch, -a);
      break;
    case ' ':
      enable_until_ = now_ + config_.enable_hold;
      break;
    case 'x':
      for (double& v : axis_) v = 0.0;
      enable_until_ = -1.0;
      break;
    default:
      --keys_;
      ++ignored_;
  }
}

void KeyboardInput::byte(unsigned char c) noexcept {
  if (esc_ == 1) {
    if (c == '[' || c == 'O') {
      esc_ = 2;
    } else {
      esc_ = 0;
      ++ignored_;
    }
    return;
  }
  if (esc_ == 2) {
    if (c >= 0x40 && c <= 0x7e) {  // final byte of the sequence
      esc_ = 0;
      switch (c) {
        case 'A':
          key('U');
          break;
        case 'B':
          key('D');
          break;
        case 'C':
          key('R');
          break;
        case 'D':
          key('L');
          break;
        default:
          ++ignored_;
      }
    }
    return;  // parameter/intermediate bytes
  }
  if (c == 0x1b) {
    esc_ = 1;
    return;
  }
  if (c == '\r' || c == '\n') {
    key('x');
    return;
  }
  if (c >= 'A' && c <= 'Z') c = static_cast<unsigned char>(c - 'A' + 'a');
  key(static_cast<char>(c));
}

Status KeyboardInput::poll(InputSample& out) noexcept {
  const double now = clock_.now();
  now_ = now;
  if (gone_) {
    out = InputSample{};
    out.t = now;
    return Status::kIoError;
  }
  // Spring return since the previous poll.
  const double dt = now - last_t_;
  last_t_ = now;
  if (config_.tau > 0.0 && dt > 0.0) {
    const double f = std::exp(-dt / config_.tau);
    for (double& v : axis_) v *= f;
  }
  const unsigned long before = keys_ + ignored_;
  // A terminal read with VMIN 0 returns 0 both for "no data" and after a hang-up (the pty
  // master closed, the modem line dropped): poll() tells them apart with POLLHUP.
  pollfd p{fd_, POLLIN, 0};
  int pr = ::poll(&p, 1, 0);
  while (pr < 0 && errno == EINTR) pr = ::poll(&p, 1, 0);
  const bool hangup = pr > 0 && (p.revents & (POLLHUP | POLLERR | POLLNVAL)) != 0;
  unsigned char buf[256];
  bool failed = pr < 0;
  for (int guard = 0; guard < 64 && !failed; ++guard) {
    const ssize_t n = ::read(fd_, buf, sizeof buf);
    if (n > 0) {
      for (ssize_t i = 0; i < n; ++i) byte(buf[i]);
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n == 0 || errno == EAGAIN || errno == EWOULDBLOCK) break;
    failed = true;  // EIO and other read errors
  }
  if (hangup || failed) {
    gone_ = true;
    out = InputSample{};
    out.t = now;
    return Status::kIoError;
  }
  out.t = now;
  out.fresh = keys_ + ignored_ != before;
  out.dP = Eigen::Vector3d(axis_[kAx], axis_[kAy], axis_[kAz]);
  out.pitch = axis_[kApitch];
  out.yaw = axis_[kAyaw];
  out.buttons = 0;
  out.enable = now < enable_until_;
  return Status::kOk;
}

}  // namespace skinaid::hw
