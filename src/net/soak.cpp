// Soak runs of the robot side (include/skinaid/net/soak.hpp).
#include "skinaid/net/soak.hpp"

#include <fcntl.h>
#include <poll.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <deque>
#include <fstream>
#include <functional>
#include <limits>
#include <mutex>
#include <random>
#include <stdexcept>
#include <thread>

#include "skinaid/core/diagnostics.hpp"
#include "skinaid/core/yaml.hpp"
#include "skinaid/model/robot_config.hpp"
#include "skinaid/model/urdf_loader.hpp"
#include "skinaid/net/command_validity.hpp"
#include "skinaid/net/stations.hpp"
#include "skinaid/net/stop_ramp.hpp"
#include "skinaid/net/topics.hpp"
#include "skinaid/sim/scene.hpp"
#include "skinaid/sim/simulation.hpp"
#include "skinaid/skin/layout_io.hpp"
#include "station_util.hpp"

namespace skinaid::net {

double resident_kb() noexcept {
  std::FILE* f = std::fopen("/proc/self/status", "r");
  if (f == nullptr) return 0.0;
  char line[256];
  double kb = 0.0;
  while (std::fgets(line, sizeof line, f) != nullptr) {
    if (std::strncmp(line, "VmRSS:", 6) == 0) {
      kb = std::atof(line + 6);
      break;
    }
  }
  std::fclose(f);
  return kb;
}

bool SoakSummary::passed() const noexcept {
  for (const SoakFault& f : faults)
    if (!f.handled) return false;
  const bool memory_flat = rss_first_kb <= 0.0 || rss_last_kb <= rss_first_kb * 1.01;
  return loop_allocations == 0 && memory_flat;
}

namespace {

// Resident memory is judged from the first report at or after this run time [s]: the first
// minutes fill DDS pools, depth buffers and caches. Shorter runs report memory, not judge it.
constexpr double kMemoryWarmup = 300.0;

void check_params(const SoakParams& p) {
  Diagnostics d;
  if (!(std::isfinite(p.hours) && p.hours > 0.0))
    d.add(SourceLoc{}, "soak: --hours must be > 0, got " + std::to_string(p.hours));
  if (!(std::isfinite(p.fault_interval) && p.fault_interval > 0.0))
    d.add(SourceLoc{}, "soak: --fault-interval must be > 0 s");
  if (!(std::isfinite(p.report_period) && p.report_period > 0.0))
    d.add(SourceLoc{}, "soak: --report-every must be > 0 s");
  d.throw_if_any("invalid soak parameters");
}

// The operator's enable cycle: released for the first second (the session announcement) and
// for 1 s every 15 s (a person re-gripping the handle): the release after a fault.
constexpr double kCycle = 15.0, kReleased = 1.0;
bool enable_at(double t_session) {
  return std::fmod(t_session, kCycle) >= kReleased;
}
// Time left in the pressed phase at t_session [s] (0 when released).
double pressed_left(double t_session) {
  const double ph = std::fmod(t_session, kCycle);
  return ph < kReleased ? 0.0 : kCycle - ph;
}
// A slow back-and-forth hand motion in the end-effector x / z plane [m/s].
void hand_twist(double t, double* v) {
  for (int i = 0; i < 6; ++i) v[i] = 0.0;
  v[0] = 0.04 * std::sin(2.0 * M_PI * t / 8.0);
  v[2] = 0.04 * std::cos(2.0 * M_PI * t / 11.0);
}

void report_line(std::FILE* out, double t, long ticks, double rss, std::uint64_t allocs,
                 long overruns, const std::vector<SoakFault>& faults, const char* extra) {
  int handled = 0;
  for (const SoakFault& f : faults) handled += f.handled ? 1 : 0;
  std::fprintf(out,
               "soak: t=%.0f ticks=%ld rss_kb=%.0f loop_allocations=%llu overruns=%ld "
               "faults=%zu handled=%d%s\n",
               t, ticks, rss, static_cast<unsigned long long>(allocs), overruns, faults.size(),
               handled, extra);
  std::fflush(out);
}

void final_line(std::FILE* out, const SoakSummary& s) {
  int handled = 0;
  for (const SoakFault& f : s.faults) handled += f.handled ? 1 : 0;
  for (const SoakFault& f : s.faults)
    if (!f.handled)
      std::fprintf(out, "soak: fault NOT handled kind=%s t=%.3f %s\n", f.kind.c_str(), f.t,
                   f.note.c_str());
  std::fprintf(out,
               "soak: summary duration=%.0f ticks=%ld overruns=%ld loop_allocations=%llu "
               "rss_first_kb=%.0f rss_last_kb=%.0f rss_max_kb=%.0f latency_p50=%.4f "
               "latency_p95=%.4f latency_p99=%.4f faults=%zu handled=%d %s\n",
               s.duration, s.ticks, s.overruns, static_cast<unsigned long long>(s.loop_allocations),
               s.rss_first_kb, s.rss_last_kb, s.rss_max_kb, s.latency_p50, s.latency_p95,
               s.latency_p99, s.faults.size(), handled, s.passed() ? "PASSED" : "FAILED");
  std::fflush(out);
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Simulated clock

SoakSummary run_simulated_soak(const SoakParams& sp, std::FILE* out) {
  check_params(sp);
  const RobotStationParams p = load_robot_station_params(sp.robot_config);
  const sim::Scene scene = sim::load_scene(p.scene);
  const model::RobotConfig rc = model::robot_config_from(p.robot);
  const model::Model model = model::load_urdf_file(rc.urdf, rc.chain);
  const skin::SkinLayout layout = skin::load_layout_checked(p.layout);
  const aid::AidParams ap = aid::load_aid_params(p.aid);
  std::string sensors = p.sensors;
  if (sensors.empty()) sensors = ap.inputs.sensors_dir;
  if (sensors.empty()) sensors = resolve_relative(p.robot, "../sensors");
  sim::SimulationParams simp;
  simp.control_rate = p.control_rate;
  simp.sensor_rate = p.sensor_rate;
  simp.log_rate = p.log_rate;
  simp.duration = 1e7;
  simp.sensors.seed = p.seed;
  simp.sensors.noise = p.noise;
  sim::Simulation simu(scene, model, rc, layout, ap, sensors, simp);
  Eigen::VectorXd q0 = Eigen::VectorXd::Zero(model.nq());
  for (int i = 0; i < model.nq() && i < static_cast<int>(p.q0.size()); ++i)
    q0[i] = p.q0[static_cast<std::size_t>(i)];
  simu.reset(q0, p.seed);
  EnvelopeStage envelope(static_cast<std::size_t>(model.nq()));
  simu.set_output_stage(&envelope);
  CommandGate gate(p.validity);
  StopRamp ramp(p.validity.stop_ramp, 6);
  const double dt = 1.0 / p.control_rate;
  DelayInjectionParams di;
  di.enabled = true;
  di.dt = dt;
  di.seed = sp.seed;
  CommandDelayInjector channel(di);
  const double ttl = p.validity.max_ttl;  // the operator sends with the largest TTL allowed
  const double rest_bound = p.validity.max_ttl + ramp.stop_time_bound() + 2.0 * dt;
  const long op_every = std::max(1L, std::lround(p.control_rate / 50.0));  // 50 Hz operator
  const auto ticks = static_cast<long>(std::llround(sp.hours * 3600.0 * p.control_rate));
  const auto report_every = std::max(1L, std::lround(sp.report_period * p.control_rate));

  std::mt19937_64 rng(sp.seed);
  std::exponential_distribution<double> gap(1.0 / sp.fault_interval);
  enum Kind { kNan, kFuture, kPast, kSilence, kJump, kReplay, kDuplicate, kHijack, kRestart };
  const char* names[] = {"nan_command",      "clock_jump_+10s", "clock_jump_-10s",
                         "operator_silence", "sequence_jump",   "replay",
                         "duplicate",        "foreign_session", "operator_restart"};
  std::uniform_int_distribution<int> pick(0, 8);

  SoakSummary sum;
  std::uint32_t session = 1;
  std::uint64_t seq = 0;
  double session_start = 0.0;
  std::array<TimedCommand, 128> history{};  // the operator's last commands, for the replay
  std::size_t hist_n = 0;
  double next_fault = 5.0 + gap(rng);
  // Active fault state.
  int active = -1;
  double fault_end = 0.0, check_at = 0.0;
  std::size_t fault_index = 0;
  std::uint64_t counts_before = 0;
  double rest_seen = -1.0;
  bool moving = false;
  bool attack_pending = false;  // the fault's sample goes with the next operator command
  std::uint64_t loop_allocs = 0;
  bool measuring = false;
  // Samples the gate refused without a stop (the attacks' verdicts).
  const auto refusals = [&gate]() {
    return gate.count(GateReason::kSequenceJump) + gate.count(GateReason::kReordered) +
           gate.count(GateReason::kDuplicate) + gate.count(GateReason::kWrongSession);
  };
  const auto allocations = [&]() -> std::uint64_t {
    return sp.thread_allocations != nullptr ? sp.thread_allocations() : 0;
  };
  for (long k = 0; k < ticks; ++k) {
    const double now = static_cast<double>(k) * dt;
    if (k == report_every) measuring = true;  // allocations: counted from the first report
    // Schedule a fault in a pressed phase long enough to see its effect.
    const double t_sess = now - session_start;
    if (active < 0 && now >= next_fault) {
      if (pressed_left(t_sess) > rest_bound + channel.current_delay() + 2.0 && moving) {
        active = pick(rng);
        SoakFault f;
        f.t = now;
        f.kind = names[active];
        f.stops = active <= kSilence || active == kRestart;
        sum.faults.push_back(f);
        fault_index = sum.faults.size() - 1;
        fault_end = now + (active == kSilence ? 1.5 : active <= kPast ? 0.5 : 0.0);
        check_at = fault_end + channel.current_delay() + rest_bound + 2.0 * dt;
        if (!f.stops) check_at = now + 1.0;
        rest_seen = -1.0;
        attack_pending = true;
        counts_before = refusals();
        if (active == kRestart) {
          session += 1;
          seq = 0;
          session_start = now;
        }
      }
      next_fault = now + gap(rng);
    }
    // The operator.
    if (k % op_every == 0 && !(active == kSilence && now < fault_end)) {
      TimedCommand c;
      c.session = session;
      c.sequence = ++seq;
      c.send_time = now;
      if (active == kFuture && now < fault_end) c.send_time += 10.0;
      if (active == kPast && now < fault_end) c.send_time -= 10.0;
      c.ttl = ttl;
      c.enable = enable_at(now - session_start);
      c.space = CommandSpace::kTwist;
      c.axes = 6;
      hand_twist(now, c.velocity.data());
      if (!c.enable) std::fill(c.velocity.begin(), c.velocity.end(), 0.0);
      const bool attack = attack_pending && active >= 0;
      attack_pending = false;
      if (attack && active == kNan) c.velocity[0] = std::nan("");
      (void)channel.push(c, now);
      history[hist_n++ % history.size()] = c;
      if (attack && active >= kJump && active <= kHijack) {
        TimedCommand a = c;
        if (active == kJump) a.sequence = std::numeric_limits<std::uint64_t>::max();
        if (active == kReplay) a = history[(hist_n + 1) % history.size()];  // ~2.5 s old
        if (active == kHijack) {
          a.session = session + 1000;
          a.sequence = 1;
        }
        (void)channel.push(a, now);
      }
    }
    // The robot: delay, gate, ramp, aid (+ envelope), arm. Its allocations are counted.
    const std::uint64_t a0 = measuring ? allocations() : 0;
    (void)channel.advance();
    gate.set_arm_at_rest(!moving);
    TimedCommand in;
    while (channel.pop(now, in)) (void)gate.submit(in, now, ClockEstimate::same_clock());
    const TimedCommand* c = gate.command_at(now);
    model::Vector6 twist;
    double v[6];
    envelope.set_stopping(c == nullptr);
    if (c != nullptr) {
      for (int j = 0; j < 6; ++j) v[j] = c->velocity[static_cast<std::size_t>(j)];
      (void)ramp.track(v, 6, now);
    } else {
      (void)ramp.velocity_at(now, v, 6);
    }
    for (int j = 0; j < 6; ++j) twist[j] = v[j];
    (void)simu.step(twist, Eigen::Vector3d::Zero(), sim::AidMode::kLearned);
    moving = simu.qdot().cwiseAbs().maxCoeff() > 1e-12;
    if (measuring) loop_allocs += allocations() - a0;
    ++sum.ticks;
    // Checks.
    if (active >= 0) {
      SoakFault& f = sum.faults[fault_index];
      if (f.stops && !moving && rest_seen < 0) rest_seen = now;
      if (now >= check_at) {
        if (active == kRestart) {
          // The old session's commands ran out and the arm came to rest; the new session
          // (announced with enable released) was adopted.
          f.handled = rest_seen >= 0 && gate.session() == session;
          f.to_rest = rest_seen - f.t;
          if (!f.handled) f.note = "no rest, or the new session was not adopted";
        } else if (f.stops) {
          f.handled = !moving && rest_seen >= 0;
          f.to_rest = rest_seen - f.t;
          if (!f.handled) f.note = "still moving " + std::to_string(now - f.t) + " s after";
        } else {
          f.handled = refusals() > counts_before && gate.session() == session && moving;
          if (!f.handled) f.note = "not refused, or the arm stopped";
        }
        active = -1;
      }
    }
    if (c != nullptr && c->session > session) {
      // A foreign session's command (the attack's, session + 1000) in force: never allowed.
      // (The previous session's commands may still run out after an operator restart.)
      SoakFault bad;
      bad.t = now;
      bad.kind = "foreign_command_in_force";
      bad.note = "session " + std::to_string(c->session);
      sum.faults.push_back(bad);
    }
    if (k % report_every == 0 && k > 0) {
      const double rss = resident_kb();
      if (sum.rss_first_kb <= 0.0 && now >= kMemoryWarmup) sum.rss_first_kb = rss;
      sum.rss_max_kb = std::max(sum.rss_max_kb, rss);
      report_line(out, now, sum.ticks, rss, loop_allocs, 0, sum.faults, " clock=simulated");
    }
  }
  if (active >= 0) sum.faults.erase(sum.faults.begin() + static_cast<std::ptrdiff_t>(fault_index));
  sum.duration = static_cast<double>(ticks) * dt;
  sum.loop_allocations = loop_allocs;
  sum.rss_last_kb = resident_kb();
  sum.rss_max_kb = std::max(sum.rss_max_kb, sum.rss_last_kb);
  final_line(out, sum);
  return sum;
}

// ---------------------------------------------------------------------------------------------
// Real time

namespace {

// The operator's script: a slow hand motion with enable released for the first second and for
// 1 s every 15 s, 10 rows a second, for `seconds`.
std::string write_script(double seconds, std::uint64_t seed) {
  char tmpl[] = "/tmp/skinaid-soak-XXXXXX";
  const int fd = ::mkstemp(tmpl);
  if (fd < 0) throw std::runtime_error("soak: cannot create the operator script in /tmp");
  ::close(fd);
  std::ofstream f(tmpl);
  f << "# skinaid soak operator script, seed " << seed << "\n";
  f << "t [s],dx [m],dy [m],dz [m],pitch [rad],yaw [rad],buttons [1],enable [1],fresh [1]\n";
  const double phase = static_cast<double>(seed % 7);
  for (long k = 0; k * 0.1 <= seconds; ++k) {
    const double t = 0.1 * static_cast<double>(k);
    f << t << "," << 0.01 * std::sin(2.0 * M_PI * (t + phase) / 8.0) << ",0,"
      << 0.01 * std::cos(2.0 * M_PI * (t + phase) / 11.0) << ",0,0,0," << (enable_at(t) ? 1 : 0)
      << ",1\n";
  }
  if (!f) throw std::runtime_error(std::string("soak: cannot write ") + tmpl);
  return tmpl;
}

struct RobotProbe {
  std::uint64_t (*count)() = nullptr;
  std::atomic<bool> moving{false};
  std::atomic<long> overruns{0}, ticks{0};
  std::atomic<bool> measuring{false};
  std::atomic<std::uint64_t> allocations{0};
  std::uint64_t last = 0;
  static void hook(const RobotTick& t, void* user) noexcept {
    auto* p = static_cast<RobotProbe*>(user);
    p->moving.store(t.moving);
    p->overruns.store(t.overruns);
    p->ticks.store(t.tick + 1);
    if (p->count == nullptr) return;
    const std::uint64_t now = p->count();  // everything since the last hook: one whole tick
    if (p->measuring.load() && t.tick > 0) p->allocations.fetch_add(now - p->last);
    p->last = now;
  }
};

using Steady = std::chrono::steady_clock;
double since(Steady::time_point t0) {
  return std::chrono::duration<double>(Steady::now() - t0).count();
}

// Command latencies in 0.1 ms bins up to 1 s (fixed memory however long the run).
struct LatencyHistogram {
  static constexpr std::size_t kBins = 10001;
  std::vector<std::uint64_t> bins = std::vector<std::uint64_t>(kBins, 0);
  std::uint64_t n = 0;
  void add(double s) {
    const double b = std::clamp(s * 1e4, 0.0, static_cast<double>(kBins - 1));
    ++bins[static_cast<std::size_t>(b)];
    ++n;
  }
  double percentile(double q) const {
    if (n == 0) return 0.0;
    const auto target = static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(n)));
    std::uint64_t acc = 0;
    for (std::size_t i = 0; i < kBins; ++i) {
      acc += bins[i];
      if (acc >= std::max<std::uint64_t>(target, 1)) return (static_cast<double>(i) + 0.5) * 1e-4;
    }
    return 0.1;
  }
  void clear() {
    std::fill(bins.begin(), bins.end(), 0);
    n = 0;
  }
};

// The robot's event lines, read on their own thread.
struct EventLog {
  int fd = -1;
  std::mutex m;
  std::vector<double> rest_times, stop_times;  // [s since t0], pruned to the last minute
  // The robot's other event lines (not the per-command exec lines) of the last minute, with
  // the time they were read: what an unconfirmed fault's report shows.
  std::deque<std::pair<double, std::string>> recent;
  LatencyHistogram window, total;
  Steady::time_point t0 = Steady::now();
  std::atomic<bool> quit{false};
  std::thread th;
  void start() {
    th = std::thread([this] {
      std::string partial;
      while (!quit.load()) {
        pollfd p{fd, POLLIN, 0};
        if (::poll(&p, 1, 100) <= 0) continue;
        char buf[4096];
        const ssize_t n = ::read(fd, buf, sizeof buf);
        if (n <= 0) continue;
        partial.append(buf, static_cast<std::size_t>(n));
        std::size_t pos;
        while ((pos = partial.find('\n')) != std::string::npos) {
          const std::string line = partial.substr(0, pos);
          partial.erase(0, pos + 1);
          const double t = since(t0);
          std::lock_guard<std::mutex> lk(m);
          const auto prune = [t](std::vector<double>& v) {
            while (!v.empty() && v.front() < t - 60.0) v.erase(v.begin());
          };
          if (line.rfind("robot: rest", 0) == 0) {
            prune(rest_times);
            rest_times.push_back(t);
          }
          if (line.rfind("robot: stop", 0) == 0 ||
              line.find("fault reason=") != std::string::npos) {
            prune(stop_times);
            stop_times.push_back(t);
          }
          if (line.rfind("robot: exec", 0) != 0) {
            while (!recent.empty() && recent.front().first < t - 60.0) recent.pop_front();
            if (recent.size() >= 2000) recent.pop_front();  // bounded: the newest are kept
            recent.emplace_back(t, line);
          }
          const auto l = line.find(" latency=");
          if (line.rfind("robot: exec", 0) == 0 && l != std::string::npos) {
            const double x = std::atof(line.c_str() + l + 9);
            window.add(x);
            total.add(x);
          }
        }
      }
    });
  }
  void stop() {
    quit.store(true);
    if (th.joinable()) th.join();
  }
  bool any_in(const std::vector<double>& v, double a, double b) {
    std::lock_guard<std::mutex> lk(m);
    for (double t : v)
      if (t >= a && t <= b) return true;
    return false;
  }
  // The robot's event lines read between a and b [s since t0], one per line, indented.
  std::string lines_in(double a, double b) {
    std::lock_guard<std::mutex> lk(m);
    std::string out;
    for (const auto& [t, line] : recent)
      if (t >= a && t <= b) out += "    " + std::to_string(t) + " " + line + "\n";
    return out;
  }
  double first_in(const std::vector<double>& v, double a, double b) {
    std::lock_guard<std::mutex> lk(m);
    for (double t : v)
      if (t >= a && t <= b) return t;
    return -1.0;
  }
};

// Sequence numbers a forged command is ahead of the last operator command the attacker saw.
constexpr std::uint64_t kForgedSequenceLead = 50;

// The attacker: a participant on the robot's domain that sniffs the operator's commands and
// feedback and writes forged commands and clock-sync replies.
struct Attacker {
  Participant p;
  TypedWriter<CommandMsg> cmd;
  TypedReader<CommandMsg> sniff;
  TypedReader<TimeSyncMsg> req;
  TypedWriter<TimeSyncMsg> rep;
  std::array<CommandMsg, 256> seen{};  // the operator's recent commands (no strings kept)
  std::size_t n = 0;
  Attacker(std::uint32_t domain, const std::string& xml, const std::string& partition)
      : p(domain, xml, partition),
        cmd(p, topic::kCommand, Qos::command(0.5, 1.0)),
        sniff(p, topic::kCommand, Qos::command(0.5, 1.0)),
        req(p, topic::kTimeSyncRequest, Qos::feedback(8)),
        rep(p, topic::kTimeSyncReply, Qos::feedback(8)) {}
  void poll(double forged_offset) {
    for (int i = 0; i < 64; ++i) {
      bool taken = false;
      if (sniff.take(taken) != Status::kOk || !taken) break;
      CommandMsg c = sniff.sample();
      c.command.header.frame_id = const_cast<char*>("ee");
      seen[n++ % seen.size()] = c;
    }
    for (int i = 0; i < 8; ++i) {
      bool taken = false;
      if (req.take(taken) != Status::kOk || !taken) break;
      if (forged_offset == 0.0) continue;
      TimeSyncMsg r = req.sample();
      r.t1_ns = r.t2_ns = dds_time() + static_cast<std::int64_t>(forged_offset * 1e9);
      (void)rep.write(r);
    }
  }
  bool has(std::size_t back) const { return n > back; }
  CommandMsg recent(std::size_t back) const { return seen[(n - 1 - back) % seen.size()]; }
  void send(CommandMsg c) { (void)cmd.write(c); }
};

}  // namespace

SoakSummary run_soak(const SoakParams& sp, std::FILE* out) {
  check_params(sp);
  RobotStationParams rp = load_robot_station_params(sp.robot_config);
  if (sp.domain >= 0) rp.dds.domain = sp.domain;
  rp.duration = 0.0;
  rp.trace_commands = true;
  rp.log.clear();
  OperatorStationParams op = load_operator_station_params(sp.operator_config);
  op.dds.domain = rp.dds.domain;
  op.dds.partition = rp.dds.partition;
  op.device = "scripted";
  const double seconds = sp.hours * 3600.0;
  op.script = write_script(seconds + 120.0, sp.seed);
  op.status_line = false;
  op.log.clear();
  op.record.clear();
  op.duration = 0.0;
  op.ttl = std::min(op.ttl, rp.validity.max_ttl);

  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) throw std::runtime_error("soak: pipe failed");
  ::fcntl(fds[1], F_SETFL, O_NONBLOCK);  // the control loop never waits for this reader
  EventLog events;
  events.fd = fds[0];
  RobotProbe probe;
  probe.count = sp.thread_allocations;
  RobotStation robot(rp, fds[1]);
  robot.set_tick_hook(&RobotProbe::hook, &probe);
  const double bound = robot.rest_time_bound();
  std::atomic<bool> stop_robot{false};
  RobotSummary rsum;
  events.start();
  std::thread robot_thread([&] { rsum = robot.run(stop_robot); });

  const int devnull = ::open("/dev/null", O_WRONLY | O_CLOEXEC);
  std::unique_ptr<OperatorStation> operator_station;
  std::atomic<bool> stop_op{false};
  std::thread op_thread;
  double op_started = 0.0;
  const auto start_operator = [&] {
    stop_op.store(false);
    operator_station = std::make_unique<OperatorStation>(op, devnull);
    op_started = since(events.t0);
    op_thread = std::thread([&] {
      try {
        (void)operator_station->run(stop_op);
      } catch (const std::exception& e) {  // reported; the missing commands show as faults
        std::fprintf(out, "soak: operator station stopped: %s\n", e.what());
      }
    });
  };
  const auto stop_operator = [&] {
    stop_op.store(true);
    if (op_thread.joinable()) op_thread.join();
    operator_station.reset();
  };
  // Whatever throws from here on (a station that cannot start), every thread is joined first.
  struct Joiner {
    std::function<void()> f;
    ~Joiner() {
      if (f) f();
    }
  } joiner{[&] {
    stop_operator();
    stop_robot.store(true);
    if (robot_thread.joinable()) robot_thread.join();
    events.stop();
  }};
  start_operator();
  Attacker attacker(static_cast<std::uint32_t>(rp.dds.domain),
                    participant_config(rp.dds, "operator"), rp.dds.partition);

  SoakSummary sum;
  std::mt19937_64 rng(sp.seed);
  std::exponential_distribution<double> gap(1.0 / sp.fault_interval);
  enum Kind { kStall, kOverruns, kNan, kFuture, kPast, kRestart, kSync, kJump, kReplay };
  const char* names[] = {"loop_stall",      "overruns",        "nan_command",
                         "clock_jump_+10s", "clock_jump_-10s", "operator_restart",
                         "forged_sync",     "sequence_jump",   "replay"};
  std::uniform_int_distribution<int> pick(0, 8);
  double next_fault = 10.0 + gap(rng), next_report = sp.report_period;
  int active = -1;
  std::size_t fi = 0;
  double check_at = 0.0, forged_until = 0.0, restart_at = -1.0;
  bool first_report = true;
  while (since(events.t0) < seconds) {
    const double t = since(events.t0);
    attacker.poll(t < forged_until ? 40.0 : 0.0);
    if (restart_at > 0.0 && t >= restart_at) {
      start_operator();
      restart_at = -1.0;
    }
    if (active < 0 && t >= next_fault) {
      const double t_op = t - op_started;
      if (probe.moving.load() && restart_at < 0.0 && pressed_left(t_op) > bound + 3.0 &&
          attacker.has(128)) {
        active = pick(rng);
        SoakFault f;
        f.t = t;
        f.kind = names[active];
        f.stops = active <= kRestart;
        // The forged command must be ahead of the operator's own: the attacker sees the
        // operator's commands up to one soak step (20 ms) plus a DDS hop late, and a forged
        // sequence number the robot already took is dropped as a duplicate (correctly, with
        // no stop), which would leave a stamp attack unconfirmed. 50 samples is 1 s at the
        // operator's 50 Hz, within max_sequence_jump; a rejected sample never advances the
        // robot's window, so the lead costs the operator nothing.
        CommandMsg c = attacker.recent(0);
        c.sequence_number += kForgedSequenceLead;
        switch (active) {
          case kStall:
            robot.inject_fault(InjectedFault::kLoopStall, 0.3);
            break;
          case kOverruns:
            robot.inject_fault(InjectedFault::kOverruns, 0.3);
            break;
          case kNan:
            c.command.twist.linear.x = std::nan("");
            attacker.send(c);
            break;
          case kFuture:
          case kPast:
            c.send_time = to_time_msg(from_time_msg(c.send_time) + (active == kFuture ? 10 : -10));
            attacker.send(c);
            break;
          case kRestart:
            stop_operator();
            restart_at = t + bound + 1.0;
            break;
          case kSync:
            forged_until = t + 2.0;
            break;
          case kJump:
            c.sequence_number = std::numeric_limits<std::uint64_t>::max();
            attacker.send(c);
            break;
          case kReplay:
            attacker.send(attacker.recent(100));  // about 2 s old
            break;
          default:
            break;
        }
        check_at = t + (f.stops ? bound + 1.0 : 2.5);
        sum.faults.push_back(f);
        fi = sum.faults.size() - 1;
      }
      next_fault = t + gap(rng);
    }
    if (active >= 0 && t >= check_at) {
      SoakFault& f = sum.faults[fi];
      if (f.stops) {
        const double r = events.first_in(events.rest_times, f.t, check_at);
        f.handled = r >= 0.0;
        f.to_rest = r >= 0.0 ? r - f.t : -1.0;
        if (!f.handled)
          f.note = "no rest within " + std::to_string(check_at - f.t) + " s; robot events:\n" +
                   events.lines_in(f.t - 1.0, check_at);
      } else {
        const bool stopped = events.any_in(events.stop_times, f.t, check_at);
        f.handled = !stopped && probe.moving.load();
        if (!f.handled)
          f.note = std::string(stopped ? "the attack stopped the arm" : "the arm stopped") +
                   "; robot events:\n" + events.lines_in(f.t - 1.0, check_at);
      }
      active = -1;
    }
    if (t >= next_report) {
      if (first_report) {
        probe.measuring.store(true);  // allocations: counted from the first report
        first_report = false;
      }
      const double rss = resident_kb();
      if (sum.rss_first_kb <= 0.0 && t >= kMemoryWarmup) sum.rss_first_kb = rss;
      sum.rss_max_kb = std::max(sum.rss_max_kb, rss);
      char extra[160];
      {
        std::lock_guard<std::mutex> lk(events.m);
        std::snprintf(extra, sizeof extra, " latency_p50=%.4f p95=%.4f p99=%.4f clock=wall",
                      events.window.percentile(0.5), events.window.percentile(0.95),
                      events.window.percentile(0.99));
        events.window.clear();
      }
      report_line(out, t, probe.ticks.load(), rss, probe.allocations.load(), probe.overruns.load(),
                  sum.faults, extra);
      next_report += sp.report_period;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));  // the soak's own pace
  }
  joiner.f();
  joiner.f = nullptr;
  ::close(fds[0]);
  ::close(fds[1]);
  ::close(devnull);
  ::unlink(op.script.c_str());
  if (active >= 0) sum.faults.pop_back();  // injected too late to be checked
  sum.duration = seconds;
  sum.ticks = rsum.ticks;
  sum.overruns = rsum.overruns;
  sum.loop_allocations = probe.allocations.load();
  sum.rss_last_kb = resident_kb();
  sum.rss_max_kb = std::max(sum.rss_max_kb, sum.rss_last_kb);
  {
    std::lock_guard<std::mutex> lk(events.m);
    sum.latency_p50 = events.total.percentile(0.5);
    sum.latency_p95 = events.total.percentile(0.95);
    sum.latency_p99 = events.total.percentile(0.99);
  }
  final_line(out, sum);
  return sum;
}

}  // namespace skinaid::net
