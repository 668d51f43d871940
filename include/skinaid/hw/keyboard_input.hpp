#pragma once
//! \file keyboard_input.hpp
//! The terminal keyboard as an InputDevice: termios raw mode on a tty file descriptor.
//!
//! A terminal reports key presses, not key holds: a held key arrives as one byte, then after the
//! terminal's auto-repeat delay (typically 250-600 ms) as repeats at ~25-40 Hz, and a release
//! is not reported at all. The mapping therefore drives a virtual spring-return handle:
//!   - each press of a motion key adds a step to that axis' displacement (dP [m] or angle
//!     [rad]), clamped to +-travel (+-angle_travel);
//!   - between presses every axis decays back to zero with time constant `tau` [s]
//!     (d <- d exp(-dt / tau), dt from the clock at each poll()); tau = 0 keeps the value
//!     (sticky keys). With auto-repeat, holding a key holds the handle near
//!     step / (1 - exp(-T_repeat / tau)), and releasing it lets the handle spring back.
//! Keys (defaults; letters are case-insensitive):
//!   w / s           +x / -x   (forward / back along the end-effector x axis)
//!   Up / Down       +z / -z   (arrow keys, ESC [ A / ESC [ B, also ESC O A / ESC O B)
//!   Left / Right    +yaw / -yaw (ESC [ D / ESC [ C)
//!   i / k           +pitch / -pitch
//!   a / d           +y / -y
//!   space           enable while held (dead-man): each space byte, the first press and the
//!                   terminal's auto-repeats, keeps enable on for `enable_hold` seconds; a
//!                   released space bar stops repeating, so enable drops within enable_hold
//!   x or Enter      stop: every axis to zero and enable off
//! Other bytes and unknown escape sequences are ignored (counted in ignored()). ISIG stays on,
//! so Ctrl-C still interrupts the program. The original terminal settings are restored by the
//! destructor.
//!
//! poll(): kOk (fresh when at least one key was read); kIoError when the terminal is gone
//! (EOF or EIO, e.g. the pty master closed): the sample is zeroed.

#include <termios.h>

#include <string>

#include "skinaid/core/clock.hpp"
#include "skinaid/hw/input_device.hpp"

namespace skinaid::hw {

struct KeyboardConfig {
  double step = 0.01;         //!< displacement added per key press [m], > 0
  double travel = 0.05;       //!< displacement limit [m], >= step
  double angle_step = 0.1;    //!< angle added per key press [rad], > 0
  double angle_travel = 0.5;  //!< angle limit [rad], >= angle_step
  double tau = 0.3;           //!< spring-return time constant [s], >= 0 (0: no return)
  //! How long one space byte holds enable [s], in (0, 2]: longer than the terminal's
  //! auto-repeat delay (250-600 ms) so that a held bar never drops out before repeats start
  double enable_hold = 0.7;
  Diagnostics validate(const SourceLoc& where = {}) const;
};

class KeyboardInput final : public InputDevice {
 public:
  //! Put the terminal `fd` (not owned; e.g. STDIN_FILENO or a pty slave) into raw mode (no
  //! ICANON, no ECHO, VMIN 0, VTIME 0) and O_NONBLOCK. Throws std::runtime_error naming the
  //! fd when it is not a terminal, ConfigError for an invalid config.
  KeyboardInput(int fd, const KeyboardConfig& config, const Clock& clock);
  //! Restore the terminal settings and file status flags.
  ~KeyboardInput() override;
  KeyboardInput(const KeyboardInput&) = delete;
  KeyboardInput& operator=(const KeyboardInput&) = delete;

  Status poll(InputSample& out) noexcept override;
  const char* name() const noexcept override { return "keyboard"; }
  InputCapabilities capabilities() const noexcept override;
  //! Key presses decoded so far.
  unsigned long keys() const noexcept { return keys_; }
  //! Bytes or sequences ignored so far.
  unsigned long ignored() const noexcept { return ignored_; }

 private:
  void byte(unsigned char c) noexcept;
  void key(char k) noexcept;
  void add(int axis, double delta) noexcept;

  KeyboardConfig config_;
  const Clock& clock_;
  int fd_;
  termios saved_{};
  int saved_flags_ = 0;
  double axis_[5] = {0, 0, 0, 0, 0};  // x, y, z, pitch, yaw
  double enable_until_ = -1.0;        // clock time until which enable is held [s]
  double now_ = 0.0;                  // clock time of the current poll() [s]
  bool gone_ = false;
  double last_t_ = 0.0;
  int esc_ = 0;  // escape parser: 0 idle, 1 after ESC, 2 in CSI/SS3
  unsigned long keys_ = 0, ignored_ = 0;
};

}  // namespace skinaid::hw
