// skinaid robot / skinaid operator: the tele-assistance stations on Cyclone DDS (issue 9).
#include <fcntl.h>
#include <poll.h>
#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>

#include "commands.hpp"
#include "skinaid/net/stations.hpp"

namespace skinaid::tools {

namespace {

std::atomic<bool> g_stop{false};

extern "C" void on_stop_signal(int) {
  g_stop.store(true);
}

void install_stop_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;  // no SA_RESTART: the loop's clock_nanosleep returns EINTR and sees g_stop
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  std::signal(SIGPIPE, SIG_IGN);
}

// `--faults FIFO`: lines "<fault> <seconds>" (names as net::to_string(InjectedFault)) read
// from a named pipe and injected into the running station; for fault-injection tests and
// drills. A bad line is reported on stderr and ignored.
class FaultControl {
 public:
  FaultControl(const std::string& path, net::RobotStation& station) : station_(station) {
    // O_RDWR: the open does not wait for a writer, and EOF never comes between writers.
    fd_ = ::open(path.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC);
    if (fd_ < 0)
      throw std::runtime_error("--faults " + path + ": cannot open (make it with mkfifo)");
    thread_ = std::thread([this] { loop(); });
  }
  ~FaultControl() {
    quit_.store(true);
    thread_.join();
    ::close(fd_);
  }

 private:
  void loop() {
    std::string partial;
    while (!quit_.load()) {
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, 100) <= 0) continue;
      char buf[256];
      const ssize_t n = ::read(fd_, buf, sizeof buf);
      if (n <= 0) continue;
      partial.append(buf, static_cast<std::size_t>(n));
      std::size_t pos;
      while ((pos = partial.find('\n')) != std::string::npos) {
        std::istringstream line(partial.substr(0, pos));
        partial.erase(0, pos + 1);
        std::string name;
        double seconds = 0.0;
        net::InjectedFault f;
        if (line >> name >> seconds && net::parse_injected_fault(name, f)) {
          station_.inject_fault(f, seconds);
        } else {
          std::fprintf(stderr,
                       "robot: --faults: expected '<fault> <seconds>', fault one of "
                       "loop_stall overruns board_silent serial_garbage si1143_nak\n");
        }
      }
    }
  }
  net::RobotStation& station_;
  int fd_ = -1;
  std::atomic<bool> quit_{false};
  std::thread thread_;
};

}  // namespace

void add_station_commands(CLI::App& app) {
  struct Args {
    std::string config, log, record;
    int domain = -1;
    double duration = -1.0;
    std::string partition, faults;
    bool no_status = false;
  };
  auto r = std::make_shared<Args>();
  CLI::App* robot = app.add_subcommand(
      "robot", "robot station: arm, skin and aid behind the command gate, on Cyclone DDS");
  r->config = calib_dir() + "/stations/robot-sim.yaml";
  robot->add_option("--config", r->config, "robot station file (calib/stations/robot-sim.yaml)")
      ->check(CLI::ExistingFile)
      ->capture_default_str();
  robot->add_option("--domain", r->domain, "override dds.domain (0..230)");
  robot->add_option("--partition", r->partition, "override dds.partition");
  robot->add_option("--log", r->log, "override the run-log path");
  robot->add_option("--duration", r->duration, "override control.duration [s] (0: until SIGINT)");
  robot->add_option("--faults", r->faults,
                    "named pipe of injected faults, lines '<fault> <seconds>' (fault-injection "
                    "tests and drills; see docs/safety.md)");
  robot->callback([r] {
    net::RobotStationParams p = net::load_robot_station_params(r->config);
    if (r->domain >= 0) p.dds.domain = r->domain;
    if (!r->partition.empty()) p.dds.partition = r->partition;
    if (!r->log.empty()) p.log = r->log;
    if (r->duration >= 0) p.duration = r->duration;
    install_stop_handlers();
    net::RobotStation station(p);
    std::unique_ptr<FaultControl> faults;
    if (!r->faults.empty()) faults = std::make_unique<FaultControl>(r->faults, station);
    station.run(g_stop);
    if (!p.log.empty()) std::printf("robot: wrote %s\n", p.log.c_str());
  });

  auto o = std::make_shared<Args>();
  CLI::App* op = app.add_subcommand(
      "operator", "operator station: input device to commands, aid feedback and status line");
  o->config = calib_dir() + "/stations/operator.yaml";
  op->add_option("--config", o->config, "operator station file (calib/stations/operator.yaml)")
      ->check(CLI::ExistingFile)
      ->capture_default_str();
  op->add_option("--domain", o->domain, "override dds.domain (0..230)");
  op->add_option("--partition", o->partition, "override dds.partition");
  op->add_option("--log", o->log, "override the operator log path");
  op->add_option("--duration", o->duration, "override duration [s] (0: until the input ends)");
  op->add_flag("--no-status", o->no_status, "no terminal status line");
  op->add_option("--record", o->record,
                 "record the input device's samples to this CSV (replay: input.device scripted)");
  op->callback([o] {
    net::OperatorStationParams p = net::load_operator_station_params(o->config);
    if (o->domain >= 0) p.dds.domain = o->domain;
    if (!o->partition.empty()) p.dds.partition = o->partition;
    if (!o->log.empty()) p.log = o->log;
    if (o->duration >= 0) p.duration = o->duration;
    if (o->no_status) p.status_line = false;
    if (!o->record.empty()) p.record = o->record;
    install_stop_handlers();
    net::OperatorStation station(p);
    station.run(g_stop);
  });
}

}  // namespace skinaid::tools
