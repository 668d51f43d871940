// Command latency over Cyclone DDS on loopback: from the operator's publish to the limited
// velocity reaching the (simulated) arm in the robot station process, median and 99th
// percentile, next to ddsperf's ping/pong round trip measured in the same run; and the
// feedback rate the robot sustains.
//
//   bench_net [--commands N] [--rate HZ] [--domain D] [--no-ddsperf]
//
// The robot station runs as a real process (`skinaid robot`, calib/stations/robot-bench.yaml:
// control and feedback at 200 Hz, trace_commands on); this program is the operator (it answers
// the clock sync and publishes commands). Both clocks are the machine's wall clock, so
// latency = robot time at the arm - operator send time (the robot also reports it corrected by
// its clock-offset estimate).
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "skinaid/net/dds.hpp"
#include "skinaid/net/topics.hpp"

extern char** environ;

using namespace skinaid;
using namespace skinaid::net;

namespace {

using Steady = std::chrono::steady_clock;
double since(Steady::time_point t0) {
  return std::chrono::duration<double>(Steady::now() - t0).count();
}

struct Proc {
  pid_t pid = -1;
  int fd = -1;
  std::string buf;
  std::vector<std::string> lines;
  Proc(std::vector<std::string> args, const char* err_path) {
    int fds[2];
    if (pipe(fds) != 0) std::exit(2);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_adddup2(&fa, fds[1], STDOUT_FILENO);
    posix_spawn_file_actions_addclose(&fa, fds[0]);
    posix_spawn_file_actions_addopen(&fa, STDERR_FILENO, err_path, O_WRONLY | O_CREAT | O_TRUNC,
                                     0644);
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    if (posix_spawnp(&pid, argv[0], &fa, nullptr, argv.data(), environ) != 0) {
      std::fprintf(stderr, "bench_net: cannot start %s\n", args[0].c_str());
      std::exit(2);
    }
    posix_spawn_file_actions_destroy(&fa);
    close(fds[1]);
    fd = fds[0];
  }
  ~Proc() {
    if (pid > 0) {
      kill(pid, SIGKILL);
      waitpid(pid, nullptr, 0);
    }
    if (fd >= 0) close(fd);
  }
  void drain(int ms) {
    pollfd p{fd, POLLIN, 0};
    while (fd >= 0 && poll(&p, 1, ms) > 0) {
      char b[8192];
      const ssize_t n = read(fd, b, sizeof b);
      if (n <= 0) {
        close(fd);
        fd = -1;
        break;
      }
      buf.append(b, static_cast<std::size_t>(n));
      std::size_t pos;
      while ((pos = buf.find('\n')) != std::string::npos) {
        lines.push_back(buf.substr(0, pos));
        buf.erase(0, pos + 1);
      }
      ms = 0;
    }
  }
  bool wait_line(const char* needle, double timeout) {
    const auto t0 = Steady::now();
    std::size_t i = 0;
    while (since(t0) < timeout) {
      for (; i < lines.size(); ++i)
        if (lines[i].find(needle) != std::string::npos) return true;
      drain(50);
    }
    return false;
  }
  int wait_exit(double timeout) {
    const auto t0 = Steady::now();
    while (since(t0) < timeout) {
      drain(50);
      int st = 0;
      if (waitpid(pid, &st, WNOHANG) == pid) {
        pid = -1;
        drain(0);
        return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
      }
    }
    return -1;
  }
};

double field(const std::string& line, const char* key) {
  const std::string k = std::string(key) + "=";
  const auto p = line.find(k);
  return p == std::string::npos ? std::nan("") : std::atof(line.c_str() + p + k.size());
}

double pct(std::vector<double> v, double p) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(p * static_cast<double>(v.size())))];
}

}  // namespace

int main(int argc, char** argv) {
  int commands = 1000, domain = 160;
  double rate = 100.0;
  bool ddsperf = true;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--commands" && i + 1 < argc)
      commands = std::atoi(argv[++i]);
    else if (a == "--rate" && i + 1 < argc)
      rate = std::atof(argv[++i]);
    else if (a == "--domain" && i + 1 < argc)
      domain = std::atoi(argv[++i]);
    else if (a == "--no-ddsperf")
      ddsperf = false;
    else {
      std::fprintf(stderr,
                   "usage: bench_net [--commands N] [--rate HZ] [--domain D] [--no-ddsperf]\n");
      return 2;
    }
  }
  if (commands < 10 || !(rate > 0 && rate <= 1000) || domain < 0 || domain > 230) {
    std::fprintf(stderr, "bench_net: commands >= 10, rate in (0, 1000], domain 0..230\n");
    return 2;
  }
  const std::string err = std::string("/tmp/bench_net_robot_") + std::to_string(getpid()) + ".err";
  Proc robot({SKINAID_BINARY_DIR "/skinaid", "robot", "--config",
              SKINAID_CALIB_DIR "/stations/robot-bench.yaml", "--domain", std::to_string(domain),
              "--duration", "600"},
             err.c_str());
  if (!robot.wait_line("robot: ready", 60)) {
    std::fprintf(stderr, "bench_net: robot station did not start (see %s)\n", err.c_str());
    return 1;
  }
  Participant p(static_cast<std::uint32_t>(domain), loopback_config_xml());
  TypedWriter<CommandMsg> cmd(p, topic::kCommand, Qos::command(0.25, 0.5));
  TypedReader<TimeSyncMsg> req(p, topic::kTimeSyncRequest, Qos::feedback(8));
  TypedWriter<TimeSyncMsg> rep(p, topic::kTimeSyncReply, Qos::feedback(8));
  TypedReader<AidFeedbackMsg> fb(p, topic::kAidFeedback, Qos::feedback(16));
  WaitSet ws(p);
  ws.attach(req.raw());
  const auto serve = [&] {
    int n = 0;
    for (;;) {
      bool taken = false;
      if (req.take(taken) != Status::kOk || !taken) break;
      TimeSyncMsg r = req.sample();
      r.t1_ns = r.t2_ns = dds_time();
      (void)rep.write(r);
      ++n;
    }
    return n;
  };
  int synced = 0;
  const auto t_wait = Steady::now();
  while ((cmd.matched_readers() < 1 || synced < 4) && since(t_wait) < 30) {
    (void)ws.wait(0.1);
    synced += serve();
  }
  if (cmd.matched_readers() < 1) {
    std::fprintf(stderr, "bench_net: robot not matched\n");
    return 1;
  }
  // Announce the operator session (enable released) until the robot's feedback names it.
  CommandMsg c{};
  c.command.header.frame_id = const_cast<char*>("ee");
  c.ttl_ns = 250000000u;
  c.session = 0xbe9c;
  c.enable = false;
  bool announced = false;
  for (std::uint64_t seq = 1; !announced && since(t_wait) < 60; ++seq) {
    c.sequence_number = seq;
    c.send_time = to_time_msg_ns(dds_time());
    c.command.header.stamp = c.send_time;
    (void)cmd.write(c);
    (void)ws.wait(0.02);
    (void)serve();
    for (;;) {
      bool taken = false;
      if (fb.take(taken) != Status::kOk || !taken) break;
      announced = announced || fb.sample().session == c.session;
    }
  }
  if (!announced) {
    std::fprintf(stderr, "bench_net: the robot did not adopt the session\n");
    return 1;
  }
  // Publish at `rate`; small alternating velocity so the arm keeps moving inside its limits.
  c.enable = true;
  std::map<std::uint64_t, bool> sent;
  timespec next;
  clock_gettime(CLOCK_MONOTONIC, &next);
  const long period_ns = static_cast<long>(1e9 / rate);
  std::uint64_t fb_count = 0;
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> jitter(-0.25, 0.25);
  const auto t_run = Steady::now();
  for (int k = 0; k < commands; ++k) {
    c.sequence_number = 1000 + static_cast<std::uint64_t>(k);
    const dds_time_t now = dds_time();
    c.send_time = to_time_msg_ns(now);
    c.command.header.stamp = c.send_time;
    const double v = 0.02 * ((k / 100) % 2 == 0 ? 1.0 : -1.0);
    c.command.twist.linear.x = v;
    c.command.twist.linear.z = v;
    (void)cmd.write(c, now);
    (void)serve();
    for (;;) {
      bool taken = false;
      if (fb.take(taken) != Status::kOk || !taken) break;
      ++fb_count;
    }
    robot.drain(0);
    // Seeded jitter of +-1/4 period: the operator's sends must not phase-lock to the robot's
    // ticks (both loops are clock_nanosleep-paced), or every command would wait the same part
    // of a tick and the distribution would be an artefact of the phase.
    next.tv_nsec += period_ns + static_cast<long>(jitter(rng) * static_cast<double>(period_ns));
    while (next.tv_nsec >= 1000000000L) {
      next.tv_nsec -= 1000000000L;
      ++next.tv_sec;
    }
    while (next.tv_nsec < 0) {
      next.tv_nsec += 1000000000L;
      --next.tv_sec;
    }
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
  }
  const double run_s = since(t_run);
  kill(robot.pid, SIGTERM);
  robot.wait_exit(20);
  std::vector<double> lat, raw;
  std::string summary;
  for (const auto& l : robot.lines) {
    if (l.rfind("robot: exec", 0) == 0) {
      lat.push_back(field(l, "latency"));
      raw.push_back(field(l, "raw"));
    } else if (l.rfind("robot: summary", 0) == 0) {
      summary = l;
    }
  }
  std::printf("bench_net: %d commands at %.0f Hz over loopback (domain %d), %zu executed\n",
              commands, rate, domain, lat.size());
  std::printf("  command latency publish -> limited velocity at the arm (robot at 200 Hz):\n");
  std::printf("    raw (same wall clock):  median %.3f ms  p99 %.3f ms  max %.3f ms\n",
              1e3 * pct(raw, 0.5), 1e3 * pct(raw, 0.99), 1e3 * pct(raw, 1.0));
  std::printf("    offset-corrected:       median %.3f ms  p99 %.3f ms\n", 1e3 * pct(lat, 0.5),
              1e3 * pct(lat, 0.99));
  std::printf("  feedback received: %.1f Hz (robot feedback_rate 200 Hz); robot %s\n",
              static_cast<double>(fb_count) / run_s, summary.c_str());
  if (ddsperf) {
    const std::string uri =
        "CYCLONEDDS_URI=file://" SKINAID_CALIB_DIR "/stations/cyclone-loopback.xml";
    putenv(const_cast<char*>(uri.c_str()));
    const std::string d = std::to_string(domain + 1);
    Proc pong({"ddsperf", "-i", d, "-D", "8", "pong"}, "/dev/null");
    Proc ping({"ddsperf", "-i", d, "-D", "6", "ping", "100Hz"}, "/dev/null");
    ping.wait_exit(20);
    pong.wait_exit(20);
    std::vector<double> med, p99;
    for (const auto& l : ping.lines) {
      const auto a = l.find(" 50% "), b = l.find(" 99% ");
      if (a == std::string::npos || b == std::string::npos) continue;
      med.push_back(std::atof(l.c_str() + a + 5));
      p99.push_back(std::atof(l.c_str() + b + 5));
    }
    std::printf(
        "  ddsperf ping/pong 100 Hz, same run (round trip, per-second stats over %zu s):\n"
        "    median of medians %.3f ms  worst p99 %.3f ms  (one way ~ half)\n",
        med.size(), 1e-3 * pct(med, 0.5), 1e-3 * pct(p99, 1.0));
  }
  return lat.size() > static_cast<std::size_t>(commands) / 2 ? 0 : 1;
}
