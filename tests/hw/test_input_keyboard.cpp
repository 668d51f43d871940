// KeyboardInput on a real pseudo-terminal (openpty): raw mode set and restored, key bytes and
// escape sequences written to the master, spring return on an explicit clock, hang-up.
#include <gtest/gtest.h>

#include <poll.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include <cmath>
#include <random>
#include <string>

#include "skinaid/core/clock.hpp"
#include "skinaid/hw/keyboard_input.hpp"
#define SKINAID_DEFINE_ALLOC_COUNTER
#include "support/alloc_counter.hpp"

namespace skinaid::hw {
namespace {

class Pty {
 public:
  Pty() { EXPECT_EQ(::openpty(&master_, &slave_, nullptr, nullptr, nullptr), 0); }
  ~Pty() {
    close_master();
    if (slave_ >= 0) ::close(slave_);
  }
  int slave() const { return slave_; }
  void close_master() {
    if (master_ >= 0) ::close(master_);
    master_ = -1;
  }
  void type(const std::string& bytes) {
    ASSERT_EQ(::write(master_, bytes.data(), bytes.size()), static_cast<ssize_t>(bytes.size()));
  }

 private:
  int master_ = -1, slave_ = -1;
};

// Poll the device until `keys` presses have been decoded, waiting on the slave with poll()
// (the line discipline forwards the master's bytes asynchronously).
Status poll_until(KeyboardInput& kb, InputSample& s, unsigned long keys, int slave) {
  Status st = kb.poll(s);
  for (int i = 0; i < 50 && ok(st) && kb.keys() + kb.ignored() < keys; ++i) {
    pollfd p{slave, POLLIN, 0};
    ::poll(&p, 1, 100);
    st = kb.poll(s);
  }
  return st;
}

TEST(KeyboardInput, RawModeIsSetAndRestored) {
  Pty pty;
  termios before{};
  ASSERT_EQ(::tcgetattr(pty.slave(), &before), 0);
  ASSERT_TRUE(before.c_lflag & ICANON);
  SimClock clock;
  {
    KeyboardInput kb(pty.slave(), KeyboardConfig{}, clock);
    termios raw{};
    ASSERT_EQ(::tcgetattr(pty.slave(), &raw), 0);
    EXPECT_FALSE(raw.c_lflag & ICANON);
    EXPECT_FALSE(raw.c_lflag & ECHO);
    EXPECT_TRUE(raw.c_lflag & ISIG);  // Ctrl-C still works
    EXPECT_EQ(raw.c_cc[VMIN], 0);
  }
  termios after{};
  ASSERT_EQ(::tcgetattr(pty.slave(), &after), 0);
  EXPECT_EQ(after.c_lflag, before.c_lflag);
  EXPECT_EQ(after.c_iflag, before.c_iflag);
}

TEST(KeyboardInput, KeysAndArrowSequencesStepTheHandle) {
  Pty pty;
  SimClock clock;
  KeyboardConfig cfg;
  cfg.tau = 0.0;  // sticky: no spring return in this test
  KeyboardInput kb(pty.slave(), cfg, clock);
  InputSample s;
  ASSERT_EQ(kb.poll(s), Status::kOk);
  EXPECT_FALSE(s.fresh);
  // w w, arrow up (CSI), arrow down in SS3 form, arrow left, i, space (enable), A (= a).
  pty.type("ww\x1b[A\x1bOB\x1b[A\x1b[Di A");
  ASSERT_EQ(poll_until(kb, s, 9, pty.slave()), Status::kOk);
  EXPECT_EQ(kb.keys(), 9u);
  EXPECT_TRUE(s.fresh);
  EXPECT_NEAR(s.dP.x(), 0.02, 1e-12);
  EXPECT_NEAR(s.dP.z(), 0.01, 1e-12);  // up, down, up
  EXPECT_NEAR(s.dP.y(), 0.01, 1e-12);
  EXPECT_NEAR(s.yaw, 0.1, 1e-12);
  EXPECT_NEAR(s.pitch, 0.1, 1e-12);
  EXPECT_TRUE(s.enable);
  // Clamped at travel.
  pty.type("wwwwwwwwww");
  ASSERT_EQ(poll_until(kb, s, 19, pty.slave()), Status::kOk);
  EXPECT_NEAR(s.dP.x(), cfg.travel, 1e-12);
  // Unknown keys and sequences (F1 = ESC O P, Home = ESC [ 1 ~) are ignored.
  const unsigned long ign = kb.ignored();
  pty.type("q\x1bOP\x1b[1~");
  ASSERT_EQ(poll_until(kb, s, 19 + ign + 3, pty.slave()), Status::kOk);
  EXPECT_EQ(kb.ignored(), ign + 3);
  EXPECT_NEAR(s.dP.x(), cfg.travel, 1e-12);
  // x stops everything.
  pty.type("x");
  ASSERT_EQ(poll_until(kb, s, 20 + ign + 3, pty.slave()), Status::kOk);
  EXPECT_EQ(s.dP.norm(), 0.0);
  EXPECT_EQ(s.yaw, 0.0);
  EXPECT_FALSE(s.enable);
}

TEST(KeyboardInput, PollAllocatesNothing) {
  Pty pty;
  SimClock clock;
  KeyboardInput kb(pty.slave(), KeyboardConfig{}, clock);
  pty.type("w\x1b[A i");
  pollfd p{pty.slave(), POLLIN, 0};
  ASSERT_EQ(::poll(&p, 1, 1000), 1);
  InputSample s;
  std::size_t allocations = 0;
  {
    testing::AllocCounter counter;
    for (int k = 0; k < 10; ++k) (void)kb.poll(s);
    allocations = counter.count();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_GE(kb.keys(), 1u);
}

TEST(KeyboardInput, RandomBytesStayWithinTravel) {
  Pty pty;
  SimClock clock;
  KeyboardConfig cfg;
  KeyboardInput kb(pty.slave(), cfg, clock);
  std::mt19937 rng(99);
  std::uniform_int_distribution<int> byte(1, 255);
  for (int k = 0; k < 50; ++k) {
    std::string junk(40, ' ');
    for (char& c : junk) c = static_cast<char>(byte(rng));
    // Keep the line discipline's own specials out (ISIG: ^C ^Z ^\ would signal this process).
    for (char& c : junk) {
      if (c == 3 || c == 26 || c == 28 || c == 4 || c == 17 || c == 19) c = 'w';
    }
    pty.type(junk);
    pollfd p{pty.slave(), POLLIN, 0};
    ASSERT_EQ(::poll(&p, 1, 1000), 1);
    ASSERT_TRUE(clock.advance(0.01) == Status::kOk);
    InputSample s;
    ASSERT_EQ(kb.poll(s), Status::kOk);
    ASSERT_TRUE(s.dP.allFinite());
    EXPECT_LE(s.dP.cwiseAbs().maxCoeff(), cfg.travel + 1e-12);
    EXPECT_LE(std::abs(s.pitch), cfg.angle_travel + 1e-12);
    EXPECT_LE(std::abs(s.yaw), cfg.angle_travel + 1e-12);
  }
  EXPECT_GT(kb.keys(), 0u);
  EXPECT_GT(kb.ignored(), 0u);
}

TEST(KeyboardInput, SpringReturnDecaysWithTau) {
  Pty pty;
  SimClock clock(1.0);
  KeyboardConfig cfg;
  cfg.tau = 0.25;
  KeyboardInput kb(pty.slave(), cfg, clock);
  InputSample s;
  pty.type("ww");
  ASSERT_EQ(poll_until(kb, s, 2, pty.slave()), Status::kOk);
  ASSERT_NEAR(s.dP.x(), 0.02, 1e-12);
  ASSERT_EQ(clock.advance(0.5), Status::kOk);
  ASSERT_EQ(kb.poll(s), Status::kOk);
  EXPECT_NEAR(s.dP.x(), 0.02 * std::exp(-0.5 / 0.25), 1e-12);
}

// The space bar is a dead-man: enable holds only while space bytes (the press and the
// terminal's auto-repeats) keep arriving; a second press does not latch it off or on.
TEST(KeyboardInput, SpaceIsAHeldDeadManNotAToggle) {
  Pty pty;
  SimClock clock(1.0);
  KeyboardConfig cfg;
  cfg.enable_hold = 0.5;
  KeyboardInput kb(pty.slave(), cfg, clock);
  InputSample s;
  ASSERT_EQ(kb.poll(s), Status::kOk);
  EXPECT_FALSE(s.enable);
  pty.type(" ");
  ASSERT_EQ(poll_until(kb, s, 1, pty.slave()), Status::kOk);
  EXPECT_TRUE(s.enable);
  // Auto-repeat every 0.04 s for 2 s: enable stays on throughout.
  unsigned long keys = 1;
  for (int k = 0; k < 50; ++k) {
    ASSERT_EQ(clock.advance(0.04), Status::kOk);
    pty.type(" ");
    ASSERT_EQ(poll_until(kb, s, ++keys, pty.slave()), Status::kOk);
    ASSERT_TRUE(s.enable) << "repeat " << k;
  }
  // Released (no more bytes): still on just inside the hold, off after it.
  ASSERT_EQ(clock.advance(0.49), Status::kOk);
  ASSERT_EQ(kb.poll(s), Status::kOk);
  EXPECT_TRUE(s.enable);
  ASSERT_EQ(clock.advance(0.02), Status::kOk);
  ASSERT_EQ(kb.poll(s), Status::kOk);
  EXPECT_FALSE(s.enable);
  ASSERT_EQ(clock.advance(5.0), Status::kOk);
  ASSERT_EQ(kb.poll(s), Status::kOk);
  EXPECT_FALSE(s.enable);  // a toggle would still be on here
  KeyboardConfig bad;
  bad.enable_hold = 0.0;
  EXPECT_THROW(KeyboardInput(pty.slave(), bad, clock), ConfigError);
}

TEST(KeyboardInput, HangUpIsDeviceLossAndNonTerminalsAreRejected) {
  SimClock clock;
  {
    Pty pty;
    KeyboardInput kb(pty.slave(), KeyboardConfig{}, clock);
    InputSample s;
    pty.type(" w");
    ASSERT_EQ(poll_until(kb, s, 2, pty.slave()), Status::kOk);
    ASSERT_TRUE(s.enable);
    pty.close_master();
    EXPECT_EQ(kb.poll(s), Status::kIoError);
    EXPECT_FALSE(s.enable);
    EXPECT_EQ(s.dP.norm(), 0.0);
  }
  int p[2];
  ASSERT_EQ(::pipe(p), 0);
  EXPECT_THROW(KeyboardInput(p[0], KeyboardConfig{}, clock), std::runtime_error);
  ::close(p[0]);
  ::close(p[1]);
  KeyboardConfig bad;
  bad.travel = 0.001;
  Pty pty;
  EXPECT_THROW(KeyboardInput(pty.slave(), bad, clock), ConfigError);
}

}  // namespace
}  // namespace skinaid::hw
