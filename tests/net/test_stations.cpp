// Both stations as real processes on loopback (the built `skinaid` binary, spawned here), each
// test on its own DDS domain. All waits are bounded reads of the robot's event lines (poll()).
// One test runs the robot station in-process to count the control loop's allocations.
#define SKINAID_DEFINE_ALLOC_COUNTER
#include <fcntl.h>
#include <gtest/gtest.h>
#include <link.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <atomic>
#include <thread>

#include "skinaid/aid/audio.hpp"
#include "skinaid/hw/fakenect_recorder.hpp"
#include "skinaid/hw/hardware_skin.hpp"
#include "skinaid/hw/input_device.hpp"
#include "skinaid/net/dds.hpp"
#include "skinaid/net/security.hpp"
#include "skinaid/net/station_config.hpp"
#include "skinaid/net/stations.hpp"
#include "skinaid/net/topics.hpp"
#include "skinaid/perception/camera.hpp"
#include "skinaid/sim/depth_render.hpp"
#include "skinaid/sim/geometry.hpp"
#include "skinaid/sim/scene.hpp"
#include "skinaid/skin/layout_io.hpp"
#include "support/alloc_counter.hpp"
#include "support/child_process.hpp"

extern char** environ;

// The C allocator too (Eigen, ViSP's vectors and Cyclone DDS allocate with malloc, not with
// operator new): glibc lets a program replace malloc & co; these forward to glibc's
// implementation and, on the thread that counts, count each call by its caller: inside Cyclone
// DDS's library (libddsc: its write / take paths allocate serialisation buffers) or anywhere
// else (the station's own code, Eigen, ViSP, libstdc++; operator new calls malloc too).
// Not under a sanitizer, which must own malloc (SKINAID_SANITIZED: the C-allocation proof below
// is skipped there).
#ifndef SKINAID_SANITIZED
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void __libc_free(void*);
}
namespace {
thread_local bool t_count_c = false;  // trivially initialised TLS: safe inside malloc
thread_local std::size_t t_c_allocs = 0, t_dds_allocs = 0;
std::uintptr_t g_dds_lo = 0, g_dds_hi = 0;  // libddsc's loaded segments
inline void count_c(void* caller) noexcept {
  if (!t_count_c) return;
  const auto a = reinterpret_cast<std::uintptr_t>(caller);
  if (a >= g_dds_lo && a < g_dds_hi)
    ++t_dds_allocs;
  else
    ++t_c_allocs;
}
int find_ddsc(dl_phdr_info* info, std::size_t, void*) {
  if (info->dlpi_name == nullptr || std::strstr(info->dlpi_name, "libddsc") == nullptr) return 0;
  for (int i = 0; i < info->dlpi_phnum; ++i) {
    const ElfW(Phdr)& ph = info->dlpi_phdr[i];
    if (ph.p_type != PT_LOAD) continue;
    const std::uintptr_t lo = info->dlpi_addr + ph.p_vaddr, hi = lo + ph.p_memsz;
    if (g_dds_lo == 0 || lo < g_dds_lo) g_dds_lo = lo;
    if (hi > g_dds_hi) g_dds_hi = hi;
  }
  return 1;
}
}  // namespace
extern "C" {
void* malloc(std::size_t n) {
  count_c(__builtin_return_address(0));
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t m) {
  count_c(__builtin_return_address(0));
  return __libc_calloc(n, m);
}
void* realloc(void* p, std::size_t n) {
  count_c(__builtin_return_address(0));
  return __libc_realloc(p, n);
}
void free(void* p) {
  __libc_free(p);
}
void* aligned_alloc(std::size_t a, std::size_t n) {
  count_c(__builtin_return_address(0));
  return __libc_memalign(a, n);
}
void* memalign(std::size_t a, std::size_t n) {
  count_c(__builtin_return_address(0));
  return __libc_memalign(a, n);
}
int posix_memalign(void** out, std::size_t a, std::size_t n) {
  count_c(__builtin_return_address(0));
  void* p = __libc_memalign(a, n);
  if (p == nullptr) return ENOMEM;
  *out = p;
  return 0;
}
}
#else
namespace {
thread_local bool t_count_c = false;
thread_local std::size_t t_c_allocs = 0, t_dds_allocs = 0;
std::uintptr_t g_dds_lo = 0, g_dds_hi = 0;
int find_ddsc(dl_phdr_info*, std::size_t, void*) {
  return 1;
}
}  // namespace
#endif

namespace skinaid::net {
namespace {

using skinaid::testing::Child;
using skinaid::testing::since;
using skinaid::testing::Steady;

std::string tmp_path(const std::string& name) {
  return ::testing::TempDir() + "skinaid_net_" + std::to_string(getpid()) + "_" + name;
}

std::vector<std::string> robot_args(int domain, const std::string& log, double duration = 90) {
  return {SKINAID_BINARY_DIR "/skinaid",
          "robot",
          "--config",
          SKINAID_CALIB_DIR "/stations/robot-sim.yaml",
          "--domain",
          std::to_string(domain),
          "--log",
          log,
          "--duration",
          std::to_string(duration)};
}

std::vector<std::string> operator_args(int domain, const std::string& log) {
  return {SKINAID_BINARY_DIR "/skinaid",
          "operator",
          "--config",
          SKINAID_CALIB_DIR "/stations/operator.yaml",
          "--domain",
          std::to_string(domain),
          "--log",
          log,
          "--no-status"};
}

double field(const std::string& line, const std::string& key) {
  const auto p = line.find(key + "=");
  if (p == std::string::npos) return std::nan("");
  return std::atof(line.c_str() + p + key.size() + 1);
}

// A run log: header names -> column, rows of numbers.
struct Log {
  std::map<std::string, std::size_t> col;
  std::vector<std::vector<double>> rows;
  double at(std::size_t r, const std::string& name) const { return rows[r][col.at(name)]; }
};

Log read_log(const std::string& path) {
  Log L;
  std::ifstream in(path);
  std::string line;
  bool header = false;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::stringstream ss(line);
    std::string cell;
    if (!header) {
      std::size_t i = 0;
      while (std::getline(ss, cell, ',')) L.col[cell.substr(0, cell.find(" ["))] = i++;
      header = true;
      continue;
    }
    std::vector<double> r;
    while (std::getline(ss, cell, ',')) r.push_back(std::strtod(cell.c_str(), nullptr));
    L.rows.push_back(r);
  }
  return L;
}

TEST(Stations, ScriptedOperatorDrivesTheArmThroughTheAid) {
  const std::string rlog = tmp_path("drive_robot.csv"), olog = tmp_path("drive_op.csv");
  Child robot(robot_args(151, rlog), tmp_path("drive_robot.err"));
  ASSERT_NE(robot.wait_for("robot: ready", 60), "") << robot.all();
  // The operator also records its device (--record): the recording replays the script.
  const std::string rec = tmp_path("drive_input.csv");
  std::vector<std::string> oargs = operator_args(151, olog);
  oargs.insert(oargs.end(), {"--record", rec});
  Child op(oargs, tmp_path("drive_op.err"));
  ASSERT_NE(robot.wait_for("robot: accepted", 60), "") << robot.all();
  ASSERT_NE(robot.wait_for("robot: moving", 30), "") << robot.all();
  // The script ends with a disabled command: the arm stops at once (ramp) and rests.
  EXPECT_EQ(op.wait_exit(60), 0);
  const std::string recorded = op.wait_for("operator: recorded", 0.0);
  EXPECT_NE(recorded.find("status=ok"), std::string::npos) << op.all();
  {
    // Every script row was polled fresh once at 50 Hz (rows 0.1 s apart): the recording is the
    // script, sample for sample, except possibly its last row, which holds for end_hold = 0 s
    // (ScriptedInput reports the end right after its time).
    const std::vector<hw::InputSample> script =
        hw::load_input_csv(SKINAID_CALIB_DIR "/stations/operator-script.csv");
    const std::vector<hw::InputSample> back = hw::load_input_csv(rec);
    EXPECT_EQ(field(recorded, "rows"), static_cast<double>(back.size())) << recorded;
    ASSERT_GE(back.size() + 1, script.size());
    ASSERT_LE(back.size(), script.size());
    for (std::size_t i = 0; i < back.size(); ++i) {
      EXPECT_EQ(back[i].t, script[i].t) << i;
      EXPECT_EQ(back[i].dP, script[i].dP) << i;
      EXPECT_EQ(back[i].enable, script[i].enable) << i;
    }
  }
  ASSERT_NE(robot.wait_for("robot: stop reason=disabled", 10), "") << robot.all();
  ASSERT_NE(robot.wait_for("robot: rest", 10), "") << robot.all();
  robot.signal(SIGTERM);
  const std::string summary = robot.wait_for("robot: summary", 20);
  ASSERT_NE(summary, "") << robot.all();
  EXPECT_EQ(robot.wait_exit(20), 0);
  EXPECT_GT(field(summary, "accepted"), 100);  // ~5.5 s of enabled commands at 50 Hz
  EXPECT_EQ(field(summary, "stale"), 0);

  const Log L = read_log(rlog);
  ASSERT_GT(L.rows.size(), 100u);
  for (const char* c : {"cmd:vx", "cmd:vz", "twist:vx", "r_max", "assisted", "limit_scale",
                        "qdot_cmd_norm", "qdot_out_norm", "gate:in_force", "q:joint2"})
    ASSERT_TRUE(L.col.count(c)) << c;
  int in_force = 0;
  for (std::size_t r = 0; r < L.rows.size(); ++r) {
    // The aid never speeds up: limited <= commanded, scale in [0, 1].
    EXPECT_LE(L.at(r, "qdot_out_norm"), L.at(r, "qdot_cmd_norm") + 1e-9) << "row " << r;
    EXPECT_LE(L.at(r, "limit_scale"), 1.0 + 1e-9);
    EXPECT_TRUE(std::isfinite(L.at(r, "r_max")));
    if (L.at(r, "gate:in_force") == 1.0) {
      EXPECT_NEAR(L.at(r, "twist:vx"), L.at(r, "cmd:vx"), 1e-9);
      // The executed command is the operator's: hybrid mapping gain 4 x script dP (0.02, 0.01),
      // or zero in the script's first 0.5 s (enable held, handle at its origin).
      if (L.at(r, "cmd:vx") == 0.0) continue;
      ++in_force;
      EXPECT_NEAR(L.at(r, "cmd:vx"), 0.08, 1e-9);
      EXPECT_NEAR(L.at(r, "cmd:vz"), 0.04, 1e-9);
    }
  }
  EXPECT_GT(in_force, 100);  // rows at 50 Hz with the handle pushed (5.5 s)
  // The arm moved, and is at rest at the end.
  EXPECT_GT(std::abs(L.rows.back()[L.col.at("q:joint2")] - L.rows.front()[L.col.at("q:joint2")]),
            0.05);
  EXPECT_EQ(L.rows.back()[L.col.at("at_rest")], 1.0);
}

// Contact: the arm starts at target 1's pre-grasp pose (q0 from `skinaid simulate --target 1`)
// and the scripted operator pushes on into the can. The aid limits the executed velocity (the
// log shows commanded vs limited), and the operator receives r_max > 1 as feedback.
TEST(Stations, PushIntoTheCanIsLimitedByTheAidAndTheOperatorIsTold) {
  const int domain = 155;
  const std::string calib = SKINAID_CALIB_DIR;
  const std::string robot_yaml = tmp_path("push_robot.yaml"), op_yaml = tmp_path("push_op.yaml");
  const std::string script = tmp_path("push.csv"), rlog = tmp_path("push_robot.csv");
  const std::string olog = tmp_path("push_op.csv"), wav = tmp_path("push_op.wav");
  {
    std::ofstream f(script);
    f << "t [s],dx [m],dy [m],dz [m],pitch [rad],yaw [rad],buttons [1],enable [1],fresh [1]\n";
    for (int k = 0; k < 40; ++k) f << 0.1 * k << ",0.02,0,0,0,0,0,1,1\n";
  }
  const std::string dds = "dds: {domain: " + std::to_string(domain) + ", config: " + calib +
                          "/stations/cyclone-loopback.xml}\n";
  {
    std::ofstream f(robot_yaml);
    f << "station: robot\n"
      << dds << "robot: " << calib << "/robots/asibot5.yaml\nlayout: " << calib
      << "/skins/asibot5-exp1.yaml\nscene: " << calib
      << "/../scenes/fridge/scene.yaml\naid: " << calib
      << "/aid/paper-exp1.yaml\nq0: [0.0, 0.985, 2.043, -1.457, 0.0]\n"
      << "ssm: {enabled: false}\n"  // the learned aid alone: the envelope would stop short
      << "control: {rate: 200, duration: 90}\nlog: " << rlog << "\n";
  }
  {
    std::ofstream f(op_yaml);
    f << "station: operator\n"
      << dds << "input: {device: scripted, script: " << script << "}\naid: " << calib
      << "/aid/paper-exp1.yaml\nhybrid: {gain: [4.0, 0.0, 4.0], pitch: rate}\n"
      << "status_line: false\nlog: " << olog << "\naudio: {wav: " << wav << "}\n";
  }
  Child robot({SKINAID_BINARY_DIR "/skinaid", "robot", "--config", robot_yaml},
              tmp_path("push_robot.err"));
  ASSERT_NE(robot.wait_for("robot: ready", 60), "") << robot.all();
  Child op({SKINAID_BINARY_DIR "/skinaid", "operator", "--config", op_yaml},
           tmp_path("push_op.err"));
  ASSERT_NE(robot.wait_for("robot: moving", 60), "") << robot.all();
  EXPECT_EQ(op.wait_exit(60), 0);
  const std::string op_summary = op.wait_for("operator: summary", 1);
  EXPECT_GT(field(op_summary, "r_max"), 1.0) << op.all();  // feedback reached the operator
  ASSERT_NE(robot.wait_for("robot: rest", 10), "") << robot.all();
  robot.signal(SIGTERM);
  const std::string summary = robot.wait_for("robot: summary", 20);
  ASSERT_NE(summary, "") << robot.all();
  EXPECT_EQ(robot.wait_exit(20), 0);
  EXPECT_GE(field(summary, "collisions"), 1);
  EXPECT_GT(field(summary, "r_max"), 1.0);
  EXPECT_GT(field(summary, "assisted"), 0.5);  // [s]

  const Log L = read_log(rlog);
  int limited = 0;
  for (std::size_t r = 0; r < L.rows.size(); ++r) {
    if (L.at(r, "gate:in_force") != 1.0 || L.at(r, "assisted") != 1.0) continue;
    // The command is the operator's, unchanged; the velocity at the arm is cut by r_max.
    EXPECT_NEAR(L.at(r, "cmd:vx"), 0.08, 1e-9);
    EXPECT_GT(L.at(r, "r_max"), 1.0);
    EXPECT_NEAR(L.at(r, "limit_scale") * L.at(r, "r_max"), 1.0, 0.05) << "row " << r;
    EXPECT_LT(L.at(r, "qdot_out_norm"), L.at(r, "qdot_cmd_norm"));
    ++limited;
  }
  EXPECT_GT(limited, 25);  // > 0.5 s of limited rows at 50 Hz

  // The operator's audio cue follows the r_max it received (its log, same clock): silence
  // while r_max <= 1 (away from collision pulses), beeps within every 0.5 s with r_max > 1.
  double fs = 0.0;
  const std::vector<float> audio = aid::read_wav(wav, fs);
  const Log O = read_log(olog);
  ASSERT_GT(O.rows.size(), 50u);
  ASSERT_GT(audio.size(), static_cast<std::size_t>(fs));
  const auto any_sound = [&](double t0, double t1) {
    const std::size_t i0 = static_cast<std::size_t>(std::max(0.0, t0 * fs));
    const std::size_t i1 = std::min(audio.size(), static_cast<std::size_t>(std::max(0.0, t1 * fs)));
    for (std::size_t i = i0; i < i1; ++i)
      if (audio[i] != 0.0f) return true;
    return false;
  };
  int silent_rows = 0, beep_runs = 0;
  double last_collision_t = -1e9, run_start = -1.0;
  for (std::size_t r = 1; r < O.rows.size(); ++r) {
    const double t0 = O.at(r - 1, "t"), t1 = O.at(r, "t"), rm = O.at(r, "r_max");
    if (O.at(r, "collisions") > O.at(r - 1, "collisions")) last_collision_t = t1;
    if (t1 * fs > static_cast<double>(audio.size())) break;
    if (rm <= 1.0) {
      run_start = -1.0;
      if (t0 - last_collision_t > 0.2) {  // collision pulses are 0.15 s
        EXPECT_FALSE(any_sound(t0 + 1e-3, t1 - 1e-3)) << "row " << r << " r_max " << rm;
        ++silent_rows;
      }
    } else {
      if (run_start < 0) run_start = t0;
      if (t1 - run_start >= 0.5) {  // f_alt >= 2 Hz at r_max > 1: a beep every 0.5 s
        EXPECT_TRUE(any_sound(run_start, t1)) << "rows up to " << r;
        ++beep_runs;
        run_start = t1;
      }
    }
  }
  EXPECT_GT(silent_rows, 10);
  EXPECT_GT(beep_runs, 0);
}

TEST(Stations, StoppedOrKilledOperatorBringsTheArmToRestAndItStaysThere) {
  const std::string rlog = tmp_path("stop_robot.csv"), olog = tmp_path("stop_op.csv");
  Child robot(robot_args(152, rlog), tmp_path("stop_robot.err"));
  const std::string ready = robot.wait_for("robot: ready", 60);
  ASSERT_NE(ready, "") << robot.all();
  const double bound = field(ready, "rest_bound");
  ASSERT_GT(bound, 0.0);
  ASSERT_LT(bound, 2.0);
  Child op(operator_args(152, olog), tmp_path("stop_op.err"));
  ASSERT_NE(robot.wait_for("robot: moving", 60), "") << robot.all();
  ASSERT_EQ(robot.wait_for("robot: rest", 0.5), "");  // still moving (the script pushes 5.5 s)

  // SIGSTOP: the commands stop arriving; the last one expires and the ramp brings it to rest.
  auto t0 = Steady::now();
  op.signal(SIGSTOP);
  ASSERT_NE(robot.wait_for("robot: stop reason=expired", 5), "") << robot.all();
  ASSERT_NE(robot.wait_for("robot: rest", 5), "") << robot.all();
  const double t_rest_stop = since(t0);
  // Scheduling slack for two busy cores: 0.5 s on top of the documented bound.
  EXPECT_LT(t_rest_stop, bound + 0.5);
  const std::size_t mark = robot.lines_read();
  (void)robot.wait_for("robot: moving", 1.5);  // stays at rest without fresh commands
  EXPECT_EQ(robot.count_after(mark, "robot: moving"), 0) << robot.all();

  // SIGCONT: the silence was a fault, so fresh enabled commands alone do not move it again
  // (the scripted operator keeps enable pressed): the operator must release and press again.
  op.signal(SIGCONT);
  ASSERT_NE(robot.wait_for("robot: drop reason=needs_release", 10), "") << robot.all();
  (void)robot.wait_for("robot: moving", 1.0);
  EXPECT_EQ(robot.count_after(mark, "robot: moving"), 0) << robot.all();
  op.signal(SIGKILL);
  (void)op.wait_exit(10);

  // A new operator (a new session, announced with enable released at rest) drives it again.
  const std::size_t mark1 = robot.lines_read();
  Child op2(operator_args(152, olog), tmp_path("stop_op2.err"));
  ASSERT_NE(robot.wait_for("robot: session", 30), "") << robot.all();
  ASSERT_NE(robot.wait_for("robot: accepted", 10), "") << robot.all();
  ASSERT_NE(robot.wait_for("robot: moving", 10), "") << robot.all();
  EXPECT_GE(robot.count_after(mark1, "robot: session"), 1) << robot.all();

  // SIGKILL: same bound, and it stays at rest.
  t0 = Steady::now();
  op2.signal(SIGKILL);
  ASSERT_NE(robot.wait_for("robot: rest", 5), "") << robot.all();
  EXPECT_LT(since(t0), bound + 0.5);
  const std::size_t mark2 = robot.lines_read();
  (void)robot.wait_for("robot: moving", 1.5);
  EXPECT_EQ(robot.count_after(mark2, "robot: moving"), 0) << robot.all();
  EXPECT_EQ(robot.count_after(mark2, "robot: accepted"), 0) << robot.all();
  robot.signal(SIGTERM);
  EXPECT_NE(robot.wait_for("robot: summary", 20), "");
  EXPECT_EQ(robot.wait_exit(20), 0);
}

// The test itself acts as a (hostile) operator: it answers the robot's clock sync and sends
// hand-made commands.
class FakeOperator {
 public:
  explicit FakeOperator(int domain)
      : p_(static_cast<std::uint32_t>(domain), loopback_config_xml()),
        cmd_(p_, topic::kCommand, Qos::command(0.5, 0.5)),
        req_(p_, topic::kTimeSyncRequest, Qos::feedback(8)),
        rep_(p_, topic::kTimeSyncReply, Qos::feedback(8)),
        skin_(p_, topic::kSkin, Qos::feedback()),
        joints_(p_, topic::kJointStates, Qos::feedback()),
        ws_(p_) {
    ws_.attach(req_.raw());
  }
  // Serve clock sync for up to `timeout` [s] (returns early when a request was answered).
  // forged_offset [s] (an attacker's reply) shifts the receive / reply stamps; forge_echo also
  // replaces the echoed request time.
  int serve(double timeout, double forged_offset = 0.0, bool forge_echo = false) {
    (void)ws_.wait(timeout);
    int n = 0;
    for (;;) {
      bool taken = false;
      if (req_.take(taken) != Status::kOk || !taken) break;
      TimeSyncMsg r = req_.sample();
      r.t1_ns = r.t2_ns = dds_time() + static_cast<std::int64_t>(forged_offset * 1e9);
      if (forge_echo) r.t0_ns -= static_cast<std::int64_t>(forged_offset * 1e9);
      (void)rep_.write(r);
      ++n;
    }
    return n;
  }
  bool matched() const { return cmd_.matched_readers() > 0; }
  std::uint32_t session = 0x5e55;  // the session id its commands carry
  // The robot's latest feedback says the arm is at rest (drains the feedback reader).
  bool robot_at_rest() {
    for (;;) {
      bool taken = false;
      if (feedback_.take(taken) != Status::kOk || !taken) break;
      at_rest_ = feedback_.sample().at_rest;
      in_force_ = feedback_.sample().gate == 1;
      ever_moved_ = ever_moved_ || !at_rest_ || in_force_;
      ever_stopped_ = ever_stopped_ || !in_force_;
    }
    return at_rest_;
  }
  // Since the last reset_watch(): did any feedback show the arm moving or a command in force,
  // or show no command in force?
  void reset_watch() {
    (void)robot_at_rest();
    ever_moved_ = ever_stopped_ = false;
  }
  bool ever_moved() {
    (void)robot_at_rest();
    return ever_moved_;
  }
  bool ever_stopped() {
    (void)robot_at_rest();
    return ever_stopped_;
  }
  bool at_rest_ = true, in_force_ = false, ever_moved_ = false, ever_stopped_ = false;
  // Announce the session (fresh commands with enable released, serving clock sync) until the
  // robot's feedback names it; false after `timeout` [s].
  bool announce(std::uint64_t& seq, double timeout) {
    const auto t0 = Steady::now();
    while (since(t0) < timeout) {
      send(++seq, 0.0, 0.0, false);
      serve(0.02);
      for (;;) {
        bool taken = false;
        if (feedback_.take(taken) != Status::kOk || !taken) break;
        if (feedback_.sample().session == session) return true;
      }
    }
    return false;
  }
  void send(std::uint64_t seq, double age, double vx, bool enable = true, double ttl = 0.25) {
    CommandMsg c{};
    c.command.header.frame_id = const_cast<char*>("ee");
    c.session = session;
    c.sequence_number = seq;
    c.send_time = to_time_msg(1e-9 * static_cast<double>(dds_time()) - age);
    c.command.header.stamp = c.send_time;
    c.ttl_ns = static_cast<std::uint32_t>(ttl * 1e9);
    c.enable = enable;
    c.command.twist.linear.x = vx;
    c.command.twist.linear.z = vx;
    (void)cmd_.write(c);
  }

 private:
  Participant p_;
  TypedWriter<CommandMsg> cmd_;
  TypedReader<TimeSyncMsg> req_;
  TypedWriter<TimeSyncMsg> rep_;

 public:
  TypedReader<SkinReadingMsg> skin_;
  TypedReader<JointStateMsg> joints_;
  TypedReader<AidFeedbackMsg> feedback_{p_, topic::kAidFeedback, Qos::feedback()};

 private:
  WaitSet ws_;
};

TEST(Stations, StaleDuplicateReorderedAndNanCommandsAreNeverExecuted) {
  const std::string rlog = tmp_path("gate_robot.csv");
  Child robot(robot_args(153, rlog), tmp_path("gate_robot.err"));
  ASSERT_NE(robot.wait_for("robot: ready", 60), "") << robot.all();
  FakeOperator op(153);
  auto t0 = Steady::now();
  int synced = 0;
  while ((!op.matched() || synced < 3) && since(t0) < 30) synced += op.serve(0.2);
  ASSERT_TRUE(op.matched());
  ASSERT_GE(synced, 3);
  // The robot publishes skin readings and ROS 2 joint states.
  bool skin = false, joints = false;
  t0 = Steady::now();
  while (!(skin && joints) && since(t0) < 10) {
    bool taken = false;
    if (!skin && op.skin_.take(taken) == Status::kOk && taken) skin = true;
    if (!joints && op.joints_.take(taken) == Status::kOk && taken) joints = true;
    op.serve(0.02);
  }
  ASSERT_TRUE(skin && joints);
  EXPECT_GT(op.skin_.sample().taxels._length, 100u);  // the experiment-1 skin: 229 taxels
  EXPECT_GT(op.skin_.sample().proximity._length, 10u);
  ASSERT_EQ(op.joints_.sample().name._length, 5u);  // ASIBOT-like, 5 DOF
  EXPECT_STREQ(op.joints_.sample().name._buffer[0], "joint1");
  EXPECT_EQ(op.joints_.sample().position._length, 5u);

  // The session is announced (a fresh command with enable released, the arm at rest).
  std::uint64_t seq = 1000;
  t0 = Steady::now();
  while (!robot.saw("robot: session") && since(t0) < 20) {
    op.send(++seq, 0.0, 0.0, false);
    op.serve(0.05);
  }
  ASSERT_TRUE(robot.saw("robot: session id=24149")) << robot.all();
  // Stale: sent 5 s ago with a 0.25 s TTL (an old recording replayed, or a huge delay).
  t0 = Steady::now();
  while (!robot.saw("reason=stale") && since(t0) < 20) {
    op.send(++seq, 5.0, 0.1);
    op.serve(0.05);
  }
  ASSERT_TRUE(robot.saw("robot: drop reason=stale")) << robot.all();
  EXPECT_FALSE(robot.saw("robot: accepted")) << robot.all();
  EXPECT_FALSE(robot.saw("robot: moving")) << robot.all();

  // Fresh commands (a new sequence number every 20 ms): accepted and executed.
  const auto pump_until = [&](const std::string& needle, double timeout) {
    const auto ts = Steady::now();
    while (!robot.saw(needle) && since(ts) < timeout) {
      op.send(++seq, 0.0, 0.05);
      op.serve(0.02);
    }
    return robot.saw(needle);
  };
  // The stale stop was a fault: fresh enabled commands alone do not move the arm.
  ASSERT_TRUE(pump_until("robot: drop reason=needs_release", 20)) << robot.all();
  EXPECT_FALSE(robot.saw("robot: accepted")) << robot.all();
  op.send(++seq, 0.0, 0.0, false);                                // released ...
  ASSERT_TRUE(pump_until("robot: accepted", 20)) << robot.all();  // ... and pressed again
  ASSERT_TRUE(pump_until("robot: moving", 10)) << robot.all();
  // Duplicate and reordered: dropped and counted, the command in force is untouched.
  op.send(seq, 0.0, 0.05);
  ASSERT_TRUE(pump_until("robot: drop reason=duplicate", 5)) << robot.all();
  op.send(seq - 5, 0.0, 0.05);
  ASSERT_TRUE(pump_until("robot: drop reason=reordered", 5)) << robot.all();
  EXPECT_FALSE(robot.saw("robot: stop")) << robot.all();  // neither of them stopped the arm
  // NaN: stops.
  op.send(++seq, 0.0, std::nan(""));
  ASSERT_NE(robot.wait_for("robot: stop reason=non_finite", 5), "") << robot.all();
  ASSERT_NE(robot.wait_for("robot: rest", 5), "") << robot.all();
  // An old (replayed) enabled command cannot restart it.
  const std::size_t mark = robot.lines_read();
  op.send(seq - 2, 0.0, 0.05);  // (the NaN sample did not advance the window past seq - 1)
  (void)robot.wait_for("robot: moving", 1.0);
  EXPECT_EQ(robot.count_after(mark, "robot: moving"), 0) << robot.all();
  robot.signal(SIGTERM);
  const std::string summary = robot.wait_for("robot: summary", 20);
  ASSERT_NE(summary, "");
  EXPECT_GE(field(summary, "stale"), 1);
  EXPECT_GE(field(summary, "duplicate"), 1);
  EXPECT_GE(field(summary, "reordered"), 2);
  EXPECT_GE(field(summary, "non_finite"), 1);
  EXPECT_EQ(robot.wait_exit(20), 0);
}

// DDS Security on both stations (keystore from security_init): an unauthenticated publisher on
// the command topic moves nothing; the authenticated operator drives the arm.
TEST(Stations, WithSecurityOnlyTheAuthenticatedOperatorMovesTheArm) {
  const int domain = 154;
  const std::string dir = tmp_path("keystore");
  SecurityInitOptions opt;
  opt.domain_id = domain;
  opt.force = true;
  security_init(dir, opt);
  const std::string calib = SKINAID_CALIB_DIR;
  const std::string common =
      "dds: {domain: " + std::to_string(domain) + ", config: " + calib +
      "/stations/cyclone-loopback.xml}\nsecurity: {enabled: true, dir: " + dir + "}\n";
  const std::string robot_yaml = tmp_path("secure_robot.yaml");
  {
    std::ofstream f(robot_yaml);
    f << "station: robot\n"
      << common << "robot: " << calib << "/robots/asibot5.yaml\nlayout: " << calib
      << "/skins/asibot5-exp1.yaml\nscene: " << calib
      << "/../scenes/fridge/scene.yaml\naid: " << calib
      << "/aid/paper-exp1.yaml\ncontrol: {rate: 200, duration: 90}\n";
  }
  const std::string op_yaml = tmp_path("secure_op.yaml");
  {
    std::ofstream f(op_yaml);
    f << "station: operator\n"
      << common << "input: {device: scripted, script: " << calib
      << "/stations/operator-script.csv}\naid: " << calib
      << "/aid/paper-exp1.yaml\nhybrid: {gain: [4.0, 0.0, 4.0], pitch: rate}\n"
      << "status_line: false\n";
  }
  Child robot({SKINAID_BINARY_DIR "/skinaid", "robot", "--config", robot_yaml},
              tmp_path("secure_robot.err"));
  ASSERT_NE(robot.wait_for("robot: ready", 60), "") << robot.all();
  {
    // Unauthenticated participant: same domain, no credentials.
    FakeOperator intruder(domain);
    const auto t0 = Steady::now();
    std::uint64_t seq = 5000;
    while (since(t0) < 3.0) {
      intruder.send(++seq, 0.0, 0.05);
      intruder.serve(0.02);
    }
    EXPECT_FALSE(intruder.matched());
    EXPECT_FALSE(robot.saw("robot: accepted")) << robot.all();
    EXPECT_FALSE(robot.saw("robot: moving")) << robot.all();
    EXPECT_FALSE(robot.saw("robot: drop")) << robot.all();  // nothing even reached the gate
  }
  Child op({SKINAID_BINARY_DIR "/skinaid", "operator", "--config", op_yaml},
           tmp_path("secure_op.err"));
  ASSERT_NE(robot.wait_for("robot: accepted", 60), "") << robot.all();
  ASSERT_NE(robot.wait_for("robot: moving", 30), "") << robot.all();
  EXPECT_EQ(op.wait_exit(60), 0);
  ASSERT_NE(robot.wait_for("robot: rest", 10), "") << robot.all();
  robot.signal(SIGTERM);
  EXPECT_NE(robot.wait_for("robot: summary", 20), "");
  EXPECT_EQ(robot.wait_exit(20), 0);
}

TEST(Stations, BadConfigIsAClearErrorNamingTheFile) {
  const std::string bad = tmp_path("bad_robot.yaml");
  {
    std::ofstream f(bad);
    f << "station: robot\ndds: {domain: 999}\narm: kuka\nrobot: x.yaml\n";
  }
  Child robot({SKINAID_BINARY_DIR "/skinaid", "robot", "--config", bad}, tmp_path("bad_robot.err"));
  EXPECT_NE(robot.wait_exit(30), 0);
  std::ifstream e(tmp_path("bad_robot.err"));
  std::stringstream ss;
  ss << e.rdbuf() << robot.all();
  const std::string err = ss.str();
  EXPECT_NE(err.find("bad_robot.yaml:2"), std::string::npos) << err;  // domain out of range
  EXPECT_NE(err.find("kuka"), std::string::npos) << err;
}

// The hardware skin path: the experiment-2 skin read from emulated link boards (`skinaid hw
// emulate-board --pty`, a separate process) through the robot station's real serial path
// (skin.source: boards). The scripted operator moves the arm; SIGSTOP on the emulator makes the
// boards silent: the skin goes stale, the arm stops in that tick, the fault is printed and
// published in the aid feedback, and nothing restarts by itself (not when the boards talk
// again, not on fresh enabled commands) until the operator toggles enable (skin.reinit:
// enable_toggle), which re-initialises the skin.
TEST(Stations, BoardSkinFaultStopsTheArmUntilTheOperatorReinitialises) {
  const int domain = 190;
  const std::string calib = SKINAID_CALIB_DIR;
  // A frame carries at most 32 records: the test packs the experiment-2 skin (68 proximity
  // sensors, 229 taxels) onto 10 emulated boards of 7 proximity sensors and 23 taxels, with an
  // explicit channel table (taxel scale tiny: the emulated presses are not contacts here).
  const skin::SkinLayout layout = skin::load_layout(calib + "/skins/asibot5-exp2.yaml");
  const hw::SignalTable sig = hw::signal_table(layout);
  const int np = static_cast<int>(sig.proximity_names.size());
  const int nt = static_cast<int>(sig.taxel_names.size());
  const int nb = 10, per_p = (np + nb - 1) / nb, per_t = (nt + nb - 1) / nb;
  ASSERT_LE(per_p + per_t, 32);
  const std::string map = tmp_path("hwskin_map.yaml");
  {
    std::ofstream f(map);
    f << "hardware_skin:\n  stale_after: 0.05\n  recovery_samples: 5\n  stuck_samples: 50\n"
      << "  channels:\n";
    for (int i = 0; i < np; ++i)
      f << "    - {signal: " << sig.proximity_names[static_cast<std::size_t>(i)]
        << ", device: " << i / per_p << ", sensor: " << i % per_p << "}\n";
    for (int j = 0; j < nt; ++j)
      f << "    - {signal: " << sig.taxel_names[static_cast<std::size_t>(j)]
        << ", device: " << j / per_t << ", sensor: " << per_p + j % per_t << ", scale: 0.0001}\n";
  }
  Child emu({SKINAID_BINARY_DIR "/skinaid", "hw", "emulate-board", "--pty", "--boards",
             std::to_string(nb), "--first-id", "0", "--proximity", std::to_string(per_p),
             "--taxels", std::to_string(per_t), "--rate", "100"},
            tmp_path("hwskin_emu.err"));
  const std::string try_line = emu.wait_for("--serial ", 20);
  ASSERT_NE(try_line, "") << emu.all();
  const std::string pty = try_line.substr(try_line.find("--serial ") + 9);
  ASSERT_EQ(pty.rfind("/dev/", 0), 0u) << pty;

  const std::string robot_yaml = tmp_path("hwskin_robot.yaml"),
                    op_yaml = tmp_path("hwskin_op.yaml");
  const std::string script = tmp_path("hwskin.csv"), rlog = tmp_path("hwskin_robot.csv");
  {
    std::ofstream f(script);
    f << "t [s],dx [m],dy [m],dz [m],pitch [rad],yaw [rad],buttons [1],enable [1],fresh [1]\n";
    for (int k = 0; k < 600; ++k)
      f << 0.1 * k << (k < 3 ? ",0,0,0" : ",0.02,0,0.01") << ",0,0,0,1,1\n";
  }
  const std::string dds = "dds: {domain: " + std::to_string(domain) + ", config: " + calib +
                          "/stations/cyclone-loopback.xml}\n";
  {
    std::ofstream f(robot_yaml);
    f << "station: robot\n"
      << dds << "skin: {source: boards, serial: " << pty << ", map: " << map
      << "}\nrobot: " << calib << "/robots/asibot5.yaml\nlayout: " << calib
      << "/skins/asibot5-exp2.yaml\nscene: " << calib
      << "/../scenes/fridge/scene.yaml\naid: " << calib << "/aid/paper-exp2.yaml\n"
      << "q0: [0.0, 0.6, 1.2, -0.25, 0.0]\ncontrol: {rate: 200, duration: 120}\nlog: " << rlog
      << "\nssm: {enabled: false}\n";  // the emulated boards' values are not distances
  }
  {
    std::ofstream f(op_yaml);
    f << "station: operator\n"
      << dds << "input: {device: scripted, script: " << script << "}\naid: " << calib
      << "/aid/paper-exp2.yaml\nhybrid: {gain: [4.0, 0.0, 4.0], pitch: rate}\n"
      << "status_line: false\n";
  }
  Child robot({SKINAID_BINARY_DIR "/skinaid", "robot", "--config", robot_yaml},
              tmp_path("hwskin_robot.err"));
  ASSERT_NE(robot.wait_for("robot: ready", 60), "") << robot.all();
  ASSERT_NE(robot.wait_for("robot: skin running", 10), "") << robot.all();
  Child op({SKINAID_BINARY_DIR "/skinaid", "operator", "--config", op_yaml},
           tmp_path("hwskin_op.err"));
  ASSERT_NE(robot.wait_for("robot: accepted", 60), "") << robot.all();
  ASSERT_NE(robot.wait_for("robot: moving", 30), "") << robot.all();
  EXPECT_FALSE(robot.saw("robot: skin fault")) << robot.all();

  // The boards fall silent: stale within stale_after (0.05 s) + a tick; the arm stops at once.
  emu.signal(SIGSTOP);
  const std::string fault = robot.wait_for("robot: skin fault", 5);
  ASSERT_NE(fault, "") << robot.all();
  EXPECT_NE(fault.find("status=stale"), std::string::npos) << fault;
  EXPECT_GE(field(fault, "channel"), 0.0) << fault;
  ASSERT_NE(robot.wait_for("robot: rest", 1), "") << robot.all();
  std::size_t mark = robot.lines_read();
  (void)robot.wait_for("robot: moving", 1.0);  // the operator still pushes: stays stopped
  EXPECT_EQ(robot.count_after(mark, "robot: moving"), 0) << robot.all();
  // The boards talk again: still stopped (nothing restarts by itself).
  emu.signal(SIGCONT);
  mark = robot.lines_read();
  (void)robot.wait_for("robot: moving", 1.5);
  EXPECT_EQ(robot.count_after(mark, "robot: moving"), 0) << robot.all();
  EXPECT_EQ(robot.count_after(mark, "robot: skin running"), 0) << robot.all();
  op.signal(SIGKILL);
  (void)op.wait_exit(5);

  // The test as the operator: the feedback names the fault; enabled commands move nothing.
  FakeOperator fake(domain);
  auto t0 = Steady::now();
  int synced = 0;
  while ((!fake.matched() || synced < 2) && since(t0) < 30) synced += fake.serve(0.2);
  ASSERT_TRUE(fake.matched());
  std::uint64_t seq = static_cast<std::uint64_t>(dds_time());  // above the operator's numbers
  bool fb_stale = false;
  t0 = Steady::now();
  while (since(t0) < 1.0) {
    fake.send(++seq, 0.0, 0.05);
    fake.serve(0.02);
    bool taken = false;
    while (fake.feedback_.take(taken) == Status::kOk && taken)
      if (fake.feedback_.sample().status == static_cast<std::uint8_t>(Status::kStale))
        fb_stale = true;
  }
  EXPECT_TRUE(fb_stale);
  mark = robot.lines_read();
  EXPECT_EQ(robot.wait_for("robot: moving", 0.1), "") << robot.all();
  // Enable off, then on: the skin is re-initialised, recovers and the arm moves again.
  t0 = Steady::now();
  while (!robot.saw("robot: skin reinit") && since(t0) < 10) {
    fake.send(++seq, 0.0, 0.0, false);
    fake.serve(0.02);
    fake.send(++seq, 0.0, 0.05, true);
    fake.serve(0.02);
  }
  const std::string reinit = robot.wait_for("robot: skin reinit", 0.1);
  ASSERT_NE(reinit, "") << robot.all();
  EXPECT_NE(reinit.find("status=ok"), std::string::npos) << reinit;
  // (wait_for reads on from the reinit line: the first "skin running" at start-up is behind)
  std::string running;
  t0 = Steady::now();
  while (running.empty() && since(t0) < 5) {
    fake.send(++seq, 0.0, 0.05);
    fake.serve(0.02);
    running = robot.wait_for("robot: skin running", 0.0);
  }
  ASSERT_NE(running, "") << robot.all();
  std::string moved;
  t0 = Steady::now();
  while (moved.empty() && since(t0) < 5) {
    fake.send(++seq, 0.0, 0.05);
    fake.serve(0.02);
    moved = robot.wait_for("robot: moving", 0.0);
  }
  EXPECT_NE(moved, "") << robot.all();
  robot.signal(SIGTERM);
  const std::string summary = robot.wait_for("robot: summary", 20);
  ASSERT_NE(summary, "") << robot.all();
  EXPECT_EQ(robot.wait_exit(20), 0);
  EXPECT_EQ(field(summary, "skin_faults"), 1.0) << summary;
  EXPECT_NE(summary.find("skin_fault=stale"), std::string::npos) << summary;
}

// ---- robot station backends (domains 191-199) -----------------------------------------------

std::vector<std::string> robot_file_args(const std::string& file, int domain,
                                         const std::string& log, double duration = 90) {
  return {SKINAID_BINARY_DIR "/skinaid",
          "robot",
          "--config",
          SKINAID_CALIB_DIR "/stations/" + file,
          "--domain",
          std::to_string(domain),
          "--log",
          log,
          "--duration",
          std::to_string(duration)};
}

// arm: viper850-sim: ViSP's own vpSimulatorViper850 (headless, its thread integrating in real
// time) behind arm::AidedRobot, with the Viper 850 model and the simulated skin at the
// simulator's joint positions. The scripted operator drives it through the aid.
TEST(Stations, ScriptedOperatorDrivesTheViper850SimulatorThroughTheAid) {
  const int domain = 191;
  const std::string rlog = tmp_path("viper_robot.csv"), olog = tmp_path("viper_op.csv");
  Child robot(robot_file_args("robot-viper850-sim.yaml", domain, rlog),
              tmp_path("viper_robot.err"));
  ASSERT_NE(robot.wait_for("robot: ready", 60), "") << robot.all();
  Child op(operator_args(domain, olog), tmp_path("viper_op.err"));
  ASSERT_NE(robot.wait_for("robot: accepted", 60), "") << robot.all();
  ASSERT_NE(robot.wait_for("robot: moving", 30), "") << robot.all();
  EXPECT_EQ(op.wait_exit(60), 0);
  ASSERT_NE(robot.wait_for("robot: stop reason=disabled", 10), "") << robot.all();
  ASSERT_NE(robot.wait_for("robot: rest", 10), "") << robot.all();
  robot.signal(SIGTERM);
  const std::string summary = robot.wait_for("robot: summary", 20);
  ASSERT_NE(summary, "") << robot.all();
  EXPECT_EQ(robot.wait_exit(20), 0);
  EXPECT_GT(field(summary, "accepted"), 100);
  EXPECT_EQ(field(summary, "stale"), 0);

  const Log L = read_log(rlog);
  ASSERT_GT(L.rows.size(), 100u);
  // Six joints (the Viper's), and ViSP's rest position at the start.
  for (const char* c : {"q:joint1", "q:joint6", "cmd:vx", "qdot_out_norm", "limit_scale"})
    ASSERT_TRUE(L.col.count(c)) << c;
  EXPECT_NEAR(L.at(0, "q:joint2"), -M_PI / 2, 1e-6);
  EXPECT_NEAR(L.at(0, "q:joint3"), M_PI, 1e-6);
  int in_force = 0;
  for (std::size_t r = 0; r < L.rows.size(); ++r) {
    EXPECT_LE(L.at(r, "qdot_out_norm"), L.at(r, "qdot_cmd_norm") + 1e-9) << "row " << r;
    EXPECT_LE(L.at(r, "limit_scale"), 1.0 + 1e-9);
    if (L.at(r, "gate:in_force") == 1.0 && L.at(r, "cmd:vx") != 0.0) {
      ++in_force;
      EXPECT_NEAR(L.at(r, "cmd:vx"), 0.08, 1e-9);
      EXPECT_GT(L.at(r, "qdot_cmd_norm"), 0.0);
    }
  }
  EXPECT_GT(in_force, 100);
  // ViSP's simulator integrated the aided joint velocities: the joints moved, and the arm is
  // at rest at the end.
  double moved = 0.0;
  for (int j = 1; j <= 6; ++j) {
    const std::string c = "q:joint" + std::to_string(j);
    moved = std::max(moved, std::abs(L.rows.back()[L.col.at(c)] - L.rows.front()[L.col.at(c)]));
  }
  EXPECT_GT(moved, 0.05);
  EXPECT_EQ(L.rows.back()[L.col.at("at_rest")], 1.0);
}

// skin: si1143-emulated: twelve Si1143 emulated at the register level behind two emulated
// TCA9548A, read by the real drivers into the hardware skin; the emulated chips see the
// simulated scene at the Viper's pose. The station publishes their counts, the arm moves, and
// stopping the emulated chips' answers is a fault that stops the arm (covered by the driver
// tests); here: counts are Si1143 counts, the taxels (not on I2C) read 0, commands move the arm.
TEST(Stations, EmulatedSi1143SkinOnI2cFeedsTheAidThroughTheRealDrivers) {
  const int domain = 192;
  const std::string rlog = tmp_path("si_robot.csv");
  Child robot(robot_file_args("robot-viper850-si1143-emulated.yaml", domain, rlog),
              tmp_path("si_robot.err"));
  ASSERT_NE(robot.wait_for("robot: ready", 60), "") << robot.all();
  ASSERT_NE(robot.wait_for("robot: skin running", 10), "") << robot.all();
  FakeOperator op(domain);
  auto t0 = Steady::now();
  int synced = 0;
  while ((!op.matched() || synced < 3) && since(t0) < 30) synced += op.serve(0.2);
  ASSERT_TRUE(op.matched());
  bool skin = false;
  t0 = Steady::now();
  while (!skin && since(t0) < 10) {
    bool taken = false;
    if (op.skin_.take(taken) == Status::kOk && taken) skin = true;
    op.serve(0.02);
  }
  ASSERT_TRUE(skin);
  const SkinReadingMsg& m = op.skin_.sample();
  ASSERT_EQ(m.proximity._length, 36u);  // the Viper skin's 36 Si1143 signals
  ASSERT_GT(m.taxels._length, 100u);
  for (std::uint32_t i = 0; i < m.taxels._length; ++i) EXPECT_EQ(m.taxels._buffer[i], 0.0);
  // Si1143 PS counts: around the background (256 counts in calib/sensors/si1143.yaml) with
  // the emulated noise, never the overflow value; not all identical (noise, distinct chips).
  double lo = 1e9, hi = -1e9;
  for (std::uint32_t i = 0; i < m.proximity._length; ++i) {
    const double c = m.proximity._buffer[i];
    EXPECT_TRUE(std::isfinite(c));
    EXPECT_GT(c, 100.0);
    EXPECT_LT(c, 65535.0);
    lo = std::min(lo, c);
    hi = std::max(hi, c);
  }
  EXPECT_GT(hi, lo);
  std::uint64_t seq = 7000;
  ASSERT_TRUE(op.announce(seq, 20)) << robot.all();
  const auto pump_until = [&](const std::string& needle, double timeout) {
    const auto ts = Steady::now();
    while (!robot.saw(needle) && since(ts) < timeout) {
      op.send(++seq, 0.0, 0.05);
      op.serve(0.02);
    }
    return robot.saw(needle);
  };
  ASSERT_TRUE(pump_until("robot: accepted", 20)) << robot.all();
  ASSERT_TRUE(pump_until("robot: moving", 10)) << robot.all();
  EXPECT_FALSE(robot.saw("robot: skin fault")) << robot.all();
  robot.signal(SIGTERM);
  const std::string summary = robot.wait_for("robot: summary", 20);
  ASSERT_NE(summary, "") << robot.all();
  EXPECT_EQ(robot.wait_exit(20), 0);
  EXPECT_EQ(field(summary, "skin_faults"), 0.0) << summary;
}

// skin: si1143 on a real adapter that is not there: a clear setup error naming the bus.
TEST(Stations, Si1143OnAMissingI2cAdapterIsAClearError) {
  const std::string calib = SKINAID_CALIB_DIR;
  const std::string yaml = tmp_path("si_missing.yaml");
  {
    std::ifstream in(calib + "/stations/robot-viper850-si1143.yaml");
    std::stringstream ss;
    ss << in.rdbuf();
    std::string text = ss.str();
    const std::string from = "i2c: /dev/i2c-1";
    ASSERT_NE(text.find(from), std::string::npos);
    text.replace(text.find(from), from.size(), "i2c: /dev/i2c-197");
    // paths in the copy are relative to the calib directory
    for (std::string key :
         {"map: ../", "robot: ../", "layout: ../", "scene: ../", "aid: ../", "config: cyclone"}) {
      const std::size_t p = text.find(key);
      ASSERT_NE(p, std::string::npos) << key;
      const std::size_t v = p + key.find(':') + 2;
      text.insert(v, calib + "/stations/");
    }
    std::ofstream(yaml) << text;
  }
  Child robot({SKINAID_BINARY_DIR "/skinaid", "robot", "--config", yaml, "--domain", "193"},
              tmp_path("si_missing.err"));
  EXPECT_EQ(robot.wait_exit(60), 2);
  std::ifstream e(tmp_path("si_missing.err"));
  std::stringstream ss;
  ss << e.rdbuf();
  const std::string err = ss.str();
  EXPECT_NE(err.find("/dev/i2c-197"), std::string::npos) << err;
  EXPECT_NE(err.find("does not exist"), std::string::npos) << err;
  EXPECT_NE(err.find("modprobe i2c-dev"), std::string::npos) << err;
  EXPECT_NE(err.find("si_missing.yaml:"), std::string::npos) << err;  // file:line of skin:
}

// Allocation proof of the robot station's control loop: the station runs in this process
// (RobotStation::run on its own thread, the test as the operator over DDS on loopback), and a
// tick hook counts every heap allocation of the control thread (operator new and the malloc
// family, so Eigen, ViSP and Cyclone DDS's C allocations count too) over 600 ticks (3 s at
// 200 Hz) after a warm-up of 50 ticks with a command in force. The window covers the gate
// (accepted commands, a duplicate, a stale one), the aid step on the simulated arm and skin,
// joint-state / feedback / skin-reading / clock-sync writes, run-log rows, the commands
// expiring and the stop ramp to rest.
struct AllocProbe {
  long warm = 0, start = -1, ticks = 0, in_force = 0, feedback = 0, ramp_to_rest = 0;
  bool prev_moving = false, done = false;
  std::size_t cpp = 0, c = 0, dds = 0;
  std::atomic<bool> finished{false};
  static void hook(const RobotTick& t, void* user) {
    AllocProbe& p = *static_cast<AllocProbe*>(user);
    if (p.done) return;
    if (p.start < 0) {
      if (t.in_force && ++p.warm >= 50) {
        p.start = t.tick;
        skinaid::testing::alloc_state().count = 0;
        skinaid::testing::alloc_state().counting = true;
        t_c_allocs = t_dds_allocs = 0;
        t_count_c = true;
      }
      p.prev_moving = t.moving;
      return;
    }
    ++p.ticks;
    if (t.in_force) ++p.in_force;
    if (t.feedback) ++p.feedback;
    if (p.prev_moving && !t.moving && !t.in_force) ++p.ramp_to_rest;
    p.prev_moving = t.moving;
    if (t.tick - p.start >= 600) {
      t_count_c = false;
      skinaid::testing::alloc_state().counting = false;
      p.cpp = skinaid::testing::alloc_state().count;
      p.c = t_c_allocs;
      p.dds = t_dds_allocs;
      p.done = true;
      p.finished.store(true);
    }
  }
};

TEST(Stations, RobotControlLoopAllocatesNothingAfterWarmUp) {
#ifdef SKINAID_SANITIZED
  GTEST_SKIP() << "the malloc counter cannot replace a sanitizer's allocator (SKINAID_SANITIZED)";
#endif
  const int domain = 194;
  const std::string calib = SKINAID_CALIB_DIR;
  RobotStationParams p = load_robot_station_params(calib + "/stations/robot-sim.yaml");
  p.dds.domain = domain;
  p.duration = 60;
  p.log = tmp_path("alloc_robot.csv");
  dl_iterate_phdr(&find_ddsc, nullptr);
  ASSERT_LT(g_dds_lo, g_dds_hi) << "libddsc is not loaded";
  const int devnull = open("/dev/null", O_WRONLY);
  ASSERT_GE(devnull, 0);
  RobotStation station(p, devnull);
  AllocProbe probe;
  station.set_tick_hook(&AllocProbe::hook, &probe);
  std::atomic<bool> stop{false};
  RobotSummary sum;
  std::thread control([&] { sum = station.run(stop); });
  {
    FakeOperator op(domain);
    auto t0 = Steady::now();
    int synced = 0;
    while ((!op.matched() || synced < 3) && since(t0) < 30) synced += op.serve(0.2);
    EXPECT_TRUE(op.matched());
    // 2.5 s of fresh commands at 50 Hz (with one duplicate and one stale sample), then silence:
    // the last command expires and the ramp brings the arm to rest inside the window.
    std::uint64_t seq = 100;
    EXPECT_TRUE(op.announce(seq, 20));
    t0 = Steady::now();
    while (probe.start < 0 && since(t0) < 20) {  // until the warm-up is over
      op.send(++seq, 0.0, 0.05);
      op.serve(0.02);
    }
    t0 = Steady::now();
    while (since(t0) < 2.5) {
      op.send(++seq, 0.0, 0.05);
      if (seq % 40 == 0) op.send(seq, 0.0, 0.05);  // duplicate
      if (seq % 55 == 0) {
        op.send(++seq, 5.0, 0.05, true);  // stale: a fault stop; the operator releases enable
        op.send(++seq, 0.0, 0.0, false);  // and presses it again with the next command
      }
      op.serve(0.02);
    }
    t0 = Steady::now();
    while (!probe.finished.load() && since(t0) < 20) op.serve(0.05);
  }
  stop.store(true);
  control.join();
  close(devnull);
  ASSERT_TRUE(probe.finished.load()) << "the window did not complete";
  EXPECT_EQ(probe.ticks, 600);
  EXPECT_GT(probe.in_force, 200);      // commands in force during the window
  EXPECT_GE(probe.ramp_to_rest, 1);    // and the stop ramp to rest
  EXPECT_GE(probe.feedback, 600 / 4);  // feedback at 50 Hz of the 200 Hz loop
  EXPECT_GE(sum.duplicate, 1u);
  EXPECT_GE(sum.stale, 1u);
  EXPECT_EQ(probe.cpp, 0u) << "operator new calls on the control thread";
  EXPECT_EQ(probe.c, 0u) << "malloc-family calls on the control thread outside Cyclone DDS";
  // Cyclone DDS 0.10 allocates inside dds_write / dds_take (serialised samples); reported, not
  // ours to remove (README: "Allocation proof").
  std::printf(
      "[ figures  ] control thread over %ld ticks: operator new %zu, malloc outside "
      "libddsc %zu, inside libddsc %zu (%.2f per tick)\n",
      probe.ticks, probe.cpp, probe.c, probe.dds,
      static_cast<double>(probe.dds) / static_cast<double>(std::max(1L, probe.ticks)));
}

// depth: simulated: the simulated Kinect behind the user feeds the aid's depth inputs (fused
// condition) and the station publishes its frames. A DDS reader (the test) receives
// sensor_msgs/PointCloud2 and sensor_msgs/CompressedImage samples and checks their fields.
TEST(Stations, SimulatedDepthIsPublishedAsPointCloud2AndJpeg) {
  const int domain = 195;
  const std::string rlog = tmp_path("depth_robot.csv");
  Child robot(robot_file_args("robot-sim-depth.yaml", domain, rlog), tmp_path("depth_robot.err"));
  ASSERT_NE(robot.wait_for("robot: ready", 90), "") << robot.all();
  Participant p(static_cast<std::uint32_t>(domain), loopback_config_xml());
  TypedReader<PointCloud2Msg> points(p, topic::kPoints, Qos::bulk());
  TypedReader<CompressedImageMsg> image(p, topic::kImage, Qos::bulk());
  TypedReader<SkinReadingMsg> skin(p, topic::kSkin, Qos::feedback());
  bool got_points = false, got_image = false, got_skin = false;
  const auto t0 = Steady::now();
  while (!(got_points && got_image && got_skin) && since(t0) < 30) {
    bool taken = false;
    if (!got_points && points.take(taken) == Status::kOk && taken) got_points = true;
    if (!got_image && image.take(taken) == Status::kOk && taken) got_image = true;
    if (!got_skin && skin.take(taken) == Status::kOk && taken) got_skin = true;
    (void)robot.wait_for("robot: never printed", 0.05);  // bounded wait while reading the pipe
  }
  ASSERT_TRUE(got_points) << robot.all();
  ASSERT_TRUE(got_image) << robot.all();
  ASSERT_TRUE(got_skin);
  // The aid's inputs include the depth inputs: more proximity signals than the 68 IR sensors.
  EXPECT_GT(skin.sample().proximity._length, 68u);

  const PointCloud2Msg& c = points.sample();
  EXPECT_STREQ(c.header.frame_id, "depth_camera_optical");
  EXPECT_GT(c.header.stamp.sec, 0);
  EXPECT_EQ(c.height, 1u);
  EXPECT_GT(c.width, 1000u);  // the fridge fills most of the view
  EXPECT_LE(c.width, 5000u);  // max_points
  EXPECT_EQ(c.point_step, 12u);
  EXPECT_EQ(c.row_step, 12u * c.width);
  EXPECT_FALSE(c.is_bigendian);
  EXPECT_TRUE(c.is_dense);
  ASSERT_EQ(c.fields._length, 3u);
  const char* names[3] = {"x", "y", "z"};
  for (std::uint32_t i = 0; i < 3; ++i) {
    EXPECT_STREQ(c.fields._buffer[i].name, names[i]);
    EXPECT_EQ(c.fields._buffer[i].offset, 4u * i);
    EXPECT_EQ(c.fields._buffer[i].datatype, 7u);  // FLOAT32
    EXPECT_EQ(c.fields._buffer[i].count, 1u);
  }
  ASSERT_EQ(c.data._length, c.row_step);
  // Points in the camera's optical frame: z is the depth, inside the Kinect's range.
  int bad = 0;
  for (std::uint32_t k = 0; k < c.width; ++k) {
    float xyz[3];
    std::memcpy(xyz, c.data._buffer + 12 * k, sizeof xyz);
    if (!(std::isfinite(xyz[0]) && std::isfinite(xyz[1]) && xyz[2] >= 0.4f && xyz[2] <= 6.0f))
      ++bad;
  }
  EXPECT_EQ(bad, 0);

  const CompressedImageMsg& m = image.sample();
  EXPECT_STREQ(m.format, "jpeg");
  EXPECT_STREQ(m.header.frame_id, "depth_camera_optical");
  ASSERT_GT(m.data._length, 1000u);
  EXPECT_EQ(m.data._buffer[0], 0xFF);  // SOI
  EXPECT_EQ(m.data._buffer[1], 0xD8);
  EXPECT_EQ(m.data._buffer[m.data._length - 2], 0xFF);  // EOI
  EXPECT_EQ(m.data._buffer[m.data._length - 1], 0xD9);
  // The frame size in the SOF0 marker: 320 x 240 (decimate 2 of the Kinect's 640 x 480).
  int w = -1, h = -1;
  for (std::uint32_t i = 2; i + 8 < m.data._length; ++i)
    if (m.data._buffer[i] == 0xFF && m.data._buffer[i + 1] == 0xC0) {
      h = m.data._buffer[i + 5] << 8 | m.data._buffer[i + 6];
      w = m.data._buffer[i + 7] << 8 | m.data._buffer[i + 8];
      break;
    }
  EXPECT_EQ(w, 320);
  EXPECT_EQ(h, 240);
  EXPECT_TRUE(robot.saw("robot: depth published")) << robot.all();
  robot.signal(SIGTERM);
  EXPECT_NE(robot.wait_for("robot: summary", 20), "") << robot.all();
  EXPECT_EQ(robot.wait_exit(20), 0);
}

// ---- depth: kinect (domains 196-197) -----------------------------------------------------------

// calib/stations/robot-kinect.yaml copied to `yaml` with absolute paths, plus `extra` under depth:.
// A fakenect recording of the fridge seen by the Kinect from the scene camera behind_user (noise
// off, written with the recorder the hw tests use): `frames` copies of the frame at `rate` [Hz].
// Returns the frame.
perception::DepthImage record_fridge_kinect(const std::string& dir, int frames, double rate) {
  const sim::Scene scene =
      sim::load_scene(std::string(SKINAID_SOURCE_DIR) + "/scenes/fridge/scene.yaml");
  const sim::SceneGeometry geometry(scene);
  const perception::DepthCameraModel camera =
      perception::load_camera_model(std::string(SKINAID_CALIB_DIR) + "/cameras/kinect-v1.yaml");
  sim::DepthRenderer renderer(camera, geometry, 1, /*noise=*/false);
  const perception::DepthImage depth = renderer.render(scene.cameras.at("behind_user"));
  hw::FakenectRecorderConfig rc;
  rc.overwrite = true;
  rc.rate = rate;
  hw::FakenectRecorder rec(dir, rc);
  for (int k = 0; k < frames; ++k) rec.add_frame(depth);
  rec.close();
  return depth;
}

void write_kinect_config(const std::string& yaml, const std::string& extra) {
  const std::string calib = SKINAID_CALIB_DIR;
  std::ifstream in(calib + "/stations/robot-kinect.yaml");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  for (std::string key :
       {"camera: ../", "robot: ../", "layout: ../", "scene: ../", "aid: ../", "config: cyclone"}) {
    const std::size_t p = text.find(key);
    ASSERT_NE(p, std::string::npos) << key;
    text.insert(p + key.find(':') + 2, calib + "/stations/");
  }
  const std::string src = "  source: kinect\n";
  ASSERT_NE(text.find(src), std::string::npos);
  text.insert(text.find(src) + src.size(), extra);
  std::ofstream(yaml) << text;
}

// Sets an environment variable for the children spawned in this scope (restored after).
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const char* value) : name_(name) {
    const char* old = std::getenv(name);
    had_ = old != nullptr;
    if (had_) old_ = old;
    if (value != nullptr)
      setenv(name, value, 1);
    else
      unsetenv(name);
  }
  ~ScopedEnv() {
    if (had_)
      setenv(name_.c_str(), old_.c_str(), 1);
    else
      unsetenv(name_.c_str());
  }

 private:
  std::string name_, old_;
  bool had_ = false;
};

std::string read_file(const std::string& path) {
  std::ifstream e(path);
  std::stringstream ss;
  ss << e.rdbuf();
  return ss.str();
}

// depth: kinect over fakenect: a short recording of the simulated fridge (the Kinect v1 model at
// the scene camera behind_user, noise off, written with the recorder the hw tests use) replayed
// through Debian's fakenect libfreenect.so into the robot station (hw::KinectDriver, the depth
// pipeline on its own thread). The depth inputs reach the aid (the station's first-frame line
// and the skin readings), and the frames are published as PointCloud2 whose points are the
// recording's.
TEST(Stations, KinectDepthOverFakenectReachesTheAidAndIsPublished) {
  const int domain = 196;
  const std::string dir = tmp_path("kinect_rec");
  const perception::DepthImage depth = record_fridge_kinect(dir, 6, 30.0);
  float z_min = 1e9f, z_max = 0.0f;
  for (float z : depth.data)
    if (std::isfinite(z)) {
      z_min = std::min(z_min, z);
      z_max = std::max(z_max, z);
    }
  ASSERT_LT(z_min, z_max);
  const std::string yaml = tmp_path("kinect_robot.yaml");
  write_kinect_config(yaml, "  fakenect: " + dir + "\n");
  const std::string rlog = tmp_path("kinect_robot.csv");
  const std::string err = tmp_path("kinect_robot.err");
  std::unique_ptr<Child> robot;
  {
    ScopedEnv lib("LD_LIBRARY_PATH", "/usr/lib/x86_64-linux-gnu/fakenect");
    robot = std::make_unique<Child>(
        std::vector<std::string>{SKINAID_BINARY_DIR "/skinaid", "robot", "--config", yaml,
                                 "--domain", std::to_string(domain), "--log", rlog, "--duration",
                                 "90"},
        err);
  }
  ASSERT_NE(robot->wait_for("robot: ready", 90), "") << robot->all() << read_file(err);
  // The first mapped frame: the aid's depth inputs, some of which see the fridge.
  const std::string first = robot->wait_for("robot: kinect depth frame=1", 30);
  ASSERT_NE(first, "") << robot->all() << read_file(err);
  EXPECT_GT(field(first, "points"), 1000.0) << first;
  const double inputs = field(first, "inputs");
  EXPECT_GT(inputs, 0.0) << first;
  EXPECT_GT(field(first, "seen"), 0.0) << first;
  EXPECT_LE(field(first, "seen"), inputs) << first;
  EXPECT_GT(field(first, "min_distance"), 0.0) << first;
  EXPECT_LT(field(first, "min_distance"), 0.5) << first;

  Participant p(static_cast<std::uint32_t>(domain), loopback_config_xml());
  TypedReader<PointCloud2Msg> points(p, topic::kPoints, Qos::bulk());
  TypedReader<SkinReadingMsg> skin(p, topic::kSkin, Qos::feedback());
  bool got_points = false, got_skin = false;
  const auto t0 = Steady::now();
  while (!(got_points && got_skin) && since(t0) < 30) {
    bool taken = false;
    if (!got_points && points.take(taken) == Status::kOk && taken) got_points = true;
    if (!got_skin && skin.take(taken) == Status::kOk && taken) got_skin = true;
    (void)robot->wait_for("robot: never printed", 0.05);  // bounded wait while reading the pipe
  }
  ASSERT_TRUE(got_points) << robot->all();
  ASSERT_TRUE(got_skin) << robot->all();
  // 68 IR sensors plus the depth inputs.
  const SkinReadingMsg& r = skin.sample();
  ASSERT_EQ(static_cast<double>(r.proximity._length), 68.0 + inputs);
  // The depth inputs in the aid's proximity vector (layout order, skin::with_depth_inputs) carry
  // the Kinect pipeline's values: the nearest one is the depth response (calib/sensors/depth.yaml,
  // 1 - d / 0.30 m) at the first frame's smallest distance (the arm is at rest: no operator).
  const skin::SkinLayout layout = skin::with_depth_inputs(
      skin::load_layout(SKINAID_CALIB_DIR "/skins/asibot5-exp1.yaml"), 30.0);
  std::vector<std::size_t> depth_index;
  std::size_t j = 0;
  for (const skin::LinkSkin& l : layout.links)
    for (const skin::ProximitySensor& ps : l.proximity) {
      if (ps.type == "depth") depth_index.push_back(j);
      ++j;
    }
  ASSERT_EQ(static_cast<double>(depth_index.size()), inputs);
  ASSERT_EQ(j, r.proximity._length);
  double depth_max = 0.0;
  int depth_nonzero = 0;
  for (std::size_t i : depth_index) {
    depth_max = std::max(depth_max, r.proximity._buffer[i]);
    if (r.proximity._buffer[i] > 0.0) ++depth_nonzero;
  }
  EXPECT_GT(depth_nonzero, 0);
  EXPECT_LE(static_cast<double>(depth_nonzero), field(first, "seen"));
  EXPECT_NEAR(depth_max, 1.0 - field(first, "min_distance") / 0.30, 3e-3);
  const PointCloud2Msg& c = points.sample();
  EXPECT_STREQ(c.header.frame_id, "depth_camera_optical");
  EXPECT_EQ(c.height, 1u);
  EXPECT_GT(c.width, 1000u);
  EXPECT_LE(c.width, 5000u);  // max_points
  ASSERT_EQ(c.point_step, 12u);
  ASSERT_EQ(c.data._length, 12u * c.width);
  // The recording's depths, within the 11-bit rounding at the farthest depth.
  const float tol = static_cast<float>(hw::raw_rounding_bound(z_max)) + 1e-4f;
  int bad = 0;
  for (std::uint32_t k = 0; k < c.width; ++k) {
    float xyz[3];
    std::memcpy(xyz, c.data._buffer + 12 * k, sizeof xyz);
    if (!(std::isfinite(xyz[0]) && std::isfinite(xyz[1]) && xyz[2] >= z_min - tol &&
          xyz[2] <= z_max + tol))
      ++bad;
  }
  EXPECT_EQ(bad, 0);
  EXPECT_TRUE(robot->saw("robot: depth published")) << robot->all();
  // The 6 frames at 30 Hz are over long before this: the map keeps the last one.
  const std::string ended = "robot: kinect stream ended frames=6";
  EXPECT_TRUE(robot->saw(ended) || robot->saw(ended, 10)) << robot->all();
  robot->signal(SIGTERM);
  EXPECT_NE(robot->wait_for("robot: summary", 20), "") << robot->all();
  EXPECT_EQ(robot->wait_exit(20), 0);
}

// depth: kinect without a Kinect (the real libfreenect, nothing on USB) and with a recording but
// without fakenect's library: clear errors naming the station file, exit status 2.
TEST(Stations, KinectWithoutADeviceOrWithoutFakenectIsAClearError) {
  ScopedEnv lib("LD_LIBRARY_PATH", nullptr);
  {
    const std::string yaml = tmp_path("kinect_nodev.yaml");
    write_kinect_config(yaml, "");
    const std::string err = tmp_path("kinect_nodev.err");
    Child robot({SKINAID_BINARY_DIR "/skinaid", "robot", "--config", yaml, "--domain", "197"}, err);
    EXPECT_EQ(robot.wait_exit(60), 2);
    const std::string e = read_file(err);
    EXPECT_NE(e.find(yaml + ":"), std::string::npos) << e;
    EXPECT_NE(e.find("no Kinect"), std::string::npos) << e;
    EXPECT_NE(e.find("fakenect: DIR"), std::string::npos) << e;
  }
  {
    const std::string dir = tmp_path("kinect_rec_nolib");
    {
      hw::FakenectRecorderConfig rc;
      rc.overwrite = true;
      hw::FakenectRecorder rec(dir, rc);
      rec.add_frame(perception::DepthImage(hw::kKinectWidth, hw::kKinectHeight));
    }
    const std::string yaml = tmp_path("kinect_nolib.yaml");
    write_kinect_config(yaml, "  fakenect: " + dir + "\n");
    const std::string err = tmp_path("kinect_nolib.err");
    Child robot({SKINAID_BINARY_DIR "/skinaid", "robot", "--config", yaml, "--domain", "197"}, err);
    EXPECT_EQ(robot.wait_exit(60), 2);
    const std::string e = read_file(err);
    EXPECT_NE(e.find(yaml + ":"), std::string::npos) << e;
    EXPECT_NE(e.find("LD_LIBRARY_PATH=/usr/lib/x86_64-linux-gnu/fakenect"), std::string::npos) << e;
  }
}
// The fault matrix: each row injects one fault into a running robot station (at its real
// interface: DDS samples from the test acting as operator or attacker, the station's fault
// pipe for loop and emulated-hardware faults) and checks the same three promises: the arm is at
// rest within the stop bound, the reason is logged, and it does not move again without a fresh
// enable press (release, then press). Attacks that must change nothing (forged clock replies,
// a huge sequence jump while moving, replayed and duplicated commands at rest) check that the
// sample was refused with its reason and the arm kept doing what the operator said.
struct FaultRow {
  const char* name;
  enum Kind { kStops, kIgnoredMoving, kIgnoredAtRest } kind;
  const char* reason;  // the event line that must appear
  // Inject: op is the operator, attacker a second participant, seq the operator's sequence,
  // fault(line) writes to the robot's fault pipe.
  std::function<void(FakeOperator& op, FakeOperator& attacker, std::uint64_t& seq,
                     const std::function<void(const std::string&)>& fault)>
      inject;
  // kStops: the time to rest counts from when inject returns (a fault whose onset inject waits
  // for) instead of from when it is called; `grace` [s] is added to the allowed time (a
  // detection delay the station is configured with, e.g. depth.max_age).
  bool timed_from_onset = false;
  double grace = 0.0;
};

struct FaultRig {
  Child robot;
  FakeOperator op, attacker;
  std::string fifo;
  std::uint64_t seq = 100;
  double bound = 0.0;
  // config: a file of calib/stations/, or an absolute path.
  FaultRig(int domain, const std::string& config, const std::string& name)
      : robot(
            [&] {
              const std::string f = tmp_path(name + ".fifo");
              ::unlink(f.c_str());
              if (::mkfifo(f.c_str(), 0600) != 0) throw std::runtime_error("mkfifo " + f);
              return std::vector<std::string>{
                  SKINAID_BINARY_DIR "/skinaid",
                  "robot",
                  "--config",
                  config.front() == '/' ? config
                                        : std::string(SKINAID_CALIB_DIR "/stations/") + config,
                  "--domain",
                  std::to_string(domain),
                  "--duration",
                  "300",
                  "--faults",
                  f};
            }(),
            tmp_path(name + ".err")),
        op(domain),
        attacker(domain),
        fifo(tmp_path(name + ".fifo")) {
    attacker.session = 0xbad;
  }
  void fault(const std::string& line) {
    const int fd = ::open(fifo.c_str(), O_WRONLY | O_NONBLOCK);
    ASSERT_GE(fd, 0) << fifo;
    const std::string l = line + "\n";
    ASSERT_EQ(::write(fd, l.data(), l.size()), static_cast<ssize_t>(l.size()));
    ::close(fd);
  }
  // Fresh commands (and clock sync) until the robot's feedback says moving / at rest.
  bool drive_until_state(bool rest, double timeout, bool enable) {
    const auto t0 = Steady::now();
    do {  // at least one command: a release is always sent when asked for
      op.send(++seq, 0.0, enable ? 0.05 : 0.0, enable);
      op.serve(0.02);
    } while (op.robot_at_rest() != rest && since(t0) < timeout);
    return op.robot_at_rest() == rest;
  }
  // Fresh enabled commands (and clock sync) until `needle` appears after line `from`.
  bool drive_until(std::size_t from, const std::string& needle, double timeout,
                   bool enable = true) {
    const auto t0 = Steady::now();
    while (robot.count_after(from, needle) == 0 && since(t0) < timeout) {
      op.send(++seq, 0.0, 0.05, enable);
      op.serve(0.02);
      (void)robot.saw("", 0.0);
    }
    return robot.count_after(from, needle) > 0;
  }
  bool start() {
    const std::string ready = robot.wait_for("robot: ready", 60);
    if (ready.empty()) return false;
    bound = field(ready, "rest_bound");
    auto t0 = Steady::now();
    int synced = 0;
    while ((!op.matched() || synced < 3) && since(t0) < 30) synced += op.serve(0.2);
    return synced >= 3 && op.announce(seq, 20);
  }
};

void run_fault_row(FaultRig& rig, const FaultRow& row, bool hardware) {
  SCOPED_TRACE(row.name);
  Child& robot = rig.robot;
  // The arm moving under the operator (a release then a press, as after any fault).
  ASSERT_TRUE(rig.drive_until_state(true, 10, false)) << robot.all();
  ASSERT_TRUE(rig.drive_until_state(false, 20, true)) << robot.all();
  if (row.kind == FaultRow::kIgnoredAtRest)
    ASSERT_TRUE(rig.drive_until_state(true, 10, false)) << robot.all();
  const std::size_t mark = robot.lines_read();
  rig.op.reset_watch();
  auto t0 = Steady::now();
  row.inject(rig.op, rig.attacker, rig.seq, [&](const std::string& l) { rig.fault(l); });
  if (row.timed_from_onset) t0 = Steady::now();
  if (row.kind == FaultRow::kStops) {
    // The operator does not know: it keeps pushing fresh enabled commands.
    double t_rest = -1.0;
    while (since(t0) < 8.0 + row.grace &&
           (t_rest < 0 || robot.count_after(mark, row.reason) == 0)) {
      rig.op.send(++rig.seq, 0.0, 0.05);
      rig.op.serve(0.02);
      (void)robot.saw("", 0.0);
      if (t_rest < 0 && rig.op.robot_at_rest()) t_rest = since(t0);
    }
    ASSERT_GT(robot.count_after(mark, row.reason), 0) << robot.all();
    ASSERT_GE(t_rest, 0.0) << "never at rest\n" << robot.all();
    // The bound counts from the fault's effect; a stall holds the loop for its own length.
    EXPECT_LT(t_rest, rig.bound + row.grace + 0.5 + 0.5) << robot.all();
    std::printf("[ fault    ] %-34s at rest %.3f s after %s (bound %.3f s), reason '%s'\n",
                row.name, t_rest, row.timed_from_onset ? "onset" : "injection", rig.bound,
                row.reason);
    // No resume on fresh enabled commands alone.
    const std::size_t rest = robot.lines_read();
    EXPECT_TRUE(rig.drive_until(mark, "robot: drop reason=needs_release", 5)) << robot.all();
    const auto t1 = Steady::now();
    while (since(t1) < 1.0) {
      rig.op.send(++rig.seq, 0.0, 0.05);
      rig.op.serve(0.02);
    }
    (void)robot.saw("", 0.1);
    EXPECT_EQ(robot.count_after(rest, "robot: moving"), 0) << robot.all();
    EXPECT_TRUE(rig.op.robot_at_rest()) << robot.all();
    EXPECT_EQ(robot.count_after(rest, "robot: accepted"), 0) << robot.all();
    if (hardware) return;  // the skin stays faulted until re-initialised (its own test)
    // Release and press: it moves again.
    rig.op.send(++rig.seq, 0.0, 0.0, false);
    EXPECT_TRUE(rig.drive_until_state(false, 10, true)) << robot.all();
  } else if (row.kind == FaultRow::kIgnoredMoving) {
    std::printf("[ fault    ] %-34s refused while moving, reason '%s'\n", row.name, row.reason);
    const auto t1 = Steady::now();
    while (since(t1) < 1.5) {
      rig.op.send(++rig.seq, 0.0, 0.05);
      rig.op.serve(0.02);
      rig.attacker.serve(0.0, 40.0, true);
    }
    (void)robot.saw("", 0.1);
    EXPECT_GT(robot.count_after(mark, row.reason), 0) << robot.all();
    // The feedback never showed the operator's command out of force, and the arm moves.
    EXPECT_FALSE(rig.op.ever_stopped()) << robot.all();
    EXPECT_FALSE(rig.op.robot_at_rest()) << robot.all();
  } else {
    std::printf("[ fault    ] %-34s refused at rest, reason '%s'\n", row.name, row.reason);
    const auto t1 = Steady::now();
    while (since(t1) < 1.0) {
      rig.op.send(++rig.seq, 0.0, 0.0, false);  // the operator holds enable released
      rig.op.serve(0.02);
    }
    (void)robot.saw("", 0.1);
    EXPECT_GT(robot.count_after(mark, row.reason), 0) << robot.all();
    EXPECT_FALSE(rig.op.ever_moved()) << robot.all();  // no feedback showed it move
  }
}

TEST(Stations, FaultMatrixEveryFaultStopsTheArmAndNeedsAFreshEnable) {
  using Op = FakeOperator;
  using Fault = std::function<void(const std::string&)>;
  const std::vector<FaultRow> rows = {
      {"control loop stall", FaultRow::kStops, "robot: fault reason=watchdog",
       [](Op&, Op&, std::uint64_t&, const Fault& f) { f("loop_stall 0.4"); }},
      {"deadline overruns", FaultRow::kStops, "robot: fault reason=overruns",
       [](Op&, Op&, std::uint64_t&, const Fault& f) { f("overruns 0.3"); }},
      {"operator stops sending (SIGSTOP)", FaultRow::kStops, "robot: stop reason=expired",
       [](Op& op, Op&, std::uint64_t&, const Fault&) {
         const auto t = Steady::now();  // clock sync only, no commands, until it rests
         while (since(t) < 3.0 && !op.robot_at_rest()) op.serve(0.02);
       }},
      {"operator clock jumps +10 s", FaultRow::kStops, "robot: drop reason=from_future",
       [](Op& op, Op&, std::uint64_t& seq, const Fault&) {
         for (int k = 0; k < 10; ++k) op.send(++seq, -10.0, 0.05), op.serve(0.02);
       }},
      {"operator clock jumps -10 s", FaultRow::kStops, "robot: drop reason=stale",
       [](Op& op, Op&, std::uint64_t& seq, const Fault&) {
         for (int k = 0; k < 10; ++k) op.send(++seq, 10.0, 0.05), op.serve(0.02);
       }},
      {"NaN command", FaultRow::kStops, "robot: drop reason=non_finite",
       [](Op& op, Op&, std::uint64_t& seq, const Fault&) { op.send(++seq, 0.0, std::nan("")); }},
      {"forged time-sync replies", FaultRow::kIgnoredMoving, "robot: sync reject",
       [](Op& op, Op& attacker, std::uint64_t&, const Fault&) {
         // The attacker answers every request with a 40 s offset, the operator forges its own
         // echo once: neither may move the offset the operator's commands are judged with.
         attacker.serve(0.5, 40.0, true);
         op.serve(0.5, 40.0, true);
       }},
      {"sequence jump to 2^64-1", FaultRow::kIgnoredMoving, "robot: drop reason=sequence_jump",
       [](Op& op, Op&, std::uint64_t&, const Fault&) {
         op.send(std::numeric_limits<std::uint64_t>::max(), 0.0, 0.3);
       }},
      {"replayed command", FaultRow::kIgnoredAtRest, "robot: drop reason=reordered",
       [](Op& op, Op&, std::uint64_t& seq, const Fault&) { op.send(seq - 40, 0.8, 0.05); }},
      {"duplicated command", FaultRow::kIgnoredAtRest, "robot: drop reason=duplicate",
       [](Op& op, Op&, std::uint64_t& seq, const Fault&) {
         op.send(seq, 0.0, 0.05);  // the sequence of the last (released) command, enabled
       }},
  };
  {
    FaultRig rig(200, "robot-sim.yaml", "matrix_sim");
    ASSERT_TRUE(rig.start()) << rig.robot.all();
    for (const FaultRow& row : rows) run_fault_row(rig, row, false);
    rig.robot.signal(SIGTERM);
    const std::string summary = rig.robot.wait_for("robot: summary", 20);
    EXPECT_GE(field(summary, "watchdog_stops"), 1) << summary;
    EXPECT_GE(field(summary, "overrun_stops"), 1) << summary;
  }
  // The emulated hardware skin: boards silent, garbage on the serial line, Si1143 NAK.
  const std::vector<std::pair<std::string, FaultRow>> hw = {
      {"robot-emulated-boards.yaml",
       {"link boards silent", FaultRow::kStops, "robot: skin fault",
        [](Op&, Op&, std::uint64_t&, const Fault& f) { f("board_silent 2"); }}},
      {"robot-emulated-boards.yaml",
       {"serial garbage", FaultRow::kStops, "robot: skin fault",
        [](Op&, Op&, std::uint64_t&, const Fault& f) { f("serial_garbage 2"); }}},
      {"robot-viper850-si1143-emulated.yaml",
       {"Si1143 NAK", FaultRow::kStops, "robot: skin fault",
        [](Op&, Op&, std::uint64_t&, const Fault& f) { f("si1143_nak 2"); }}},
  };
  int domain = 220;  // 220..223 (201..205 are test_net_sensor_encoding's)
  for (const auto& [config, row] : hw) {
    FaultRig rig(domain, config, std::string("matrix_hw") + std::to_string(domain));
    ++domain;
    ASSERT_TRUE(rig.start()) << rig.robot.all();
    run_fault_row(rig, row, true);
  }
  // The Kinect's depth stream ends (a fakenect recording played once, 30 s at 2 Hz), with
  // depth.required: once the last frame is older than depth.max_age the arm stops, the fault is
  // logged, and it stays still (the depth never comes back; resuming is the fakenect test's).
  {
    // [s] > the recording's frame period plus a frame's mapping time on a loaded machine
    const double max_age = 2.0;
    const std::string dir = tmp_path("matrix_kinect_rec");
    (void)record_fridge_kinect(dir, 60, 2.0);
    const std::string yaml = tmp_path("matrix_kinect.yaml");
    write_kinect_config(yaml, "  fakenect: " + dir + "\n  max_age: " + std::to_string(max_age) +
                                  "\n  required: true\n");
    std::unique_ptr<FaultRig> rig;
    {
      ScopedEnv lib("LD_LIBRARY_PATH", "/usr/lib/x86_64-linux-gnu/fakenect");
      ScopedEnv once("FAKENECT_LOOP", "0");
      rig = std::make_unique<FaultRig>(domain, yaml, "matrix_kinect");
    }
    ASSERT_TRUE(rig->start()) << rig->robot.all();
    Child& robot = rig->robot;
    FaultRow row{
        "depth stream ends", FaultRow::kStops, "robot: fault reason=depth",
        [&robot](Op& op, Op&, std::uint64_t& seq, const Fault&) {
          // The operator keeps driving until the recording runs out.
          const auto t = Steady::now();
          while (robot.count_after(0, "robot: kinect stream ended") == 0 && since(t) < 60.0) {
            op.send(++seq, 0.0, 0.05);
            op.serve(0.02);
            (void)robot.saw("", 0.0);
          }
        }};
    row.timed_from_onset = true;
    row.grace = max_age;
    run_fault_row(*rig, row, true);
    rig->robot.signal(SIGTERM);
    const std::string summary = rig->robot.wait_for("robot: summary", 20);
    EXPECT_EQ(field(summary, "depth_faults"), 1) << summary;
  }
}

}  // namespace
}  // namespace skinaid::net
