// skinaid soak: long runs of the robot side with seeded fault injection (net/soak.hpp).
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <new>
#include <stdexcept>
#include <vector>

#include "commands.hpp"
#include "skinaid/net/soak.hpp"

// Allocation count of the calling thread, for the soak's "0 allocations in the control loop".
// The replaceable global operator new of this program (the C++ allocations; C code, such as
// Cyclone DDS's own mallocs, is not counted here -- the station test tells them apart).
namespace {
thread_local std::uint64_t t_allocations = 0;
std::uint64_t thread_allocations() {
  return t_allocations;
}
}  // namespace

void* operator new(std::size_t n) {
  ++t_allocations;
  if (void* p = std::malloc(n != 0 ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  ++t_allocations;
  if (void* p = std::malloc(n != 0 ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  ++t_allocations;
  return std::malloc(n != 0 ? n : 1);
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  ++t_allocations;
  return std::malloc(n != 0 ? n : 1);
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete[](void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  std::free(p);
}

namespace skinaid::tools {

void add_soak_command(CLI::App& app) {
  struct Args {
    net::SoakParams p;
    double simulated_hours = 0.0;
  };
  auto a = std::make_shared<Args>();
  a->p.robot_config = calib_dir() + "/stations/robot-sim-depth.yaml";
  a->p.operator_config = calib_dir() + "/stations/operator.yaml";
  CLI::App* soak = app.add_subcommand(
      "soak",
      "long run with seeded fault injection: robot + operator stations on loopback (--hours), "
      "or the robot control loop on a simulated clock (--simulated-hours); reports memory, "
      "loop allocations, overruns, latency and every fault once per report period");
  soak->add_option("--hours", a->p.hours, "wall-clock length of the station soak [h]")
      ->capture_default_str();
  soak->add_option("--simulated-hours", a->simulated_hours,
                   "run the control loop on a simulated clock for this long instead [h]");
  soak->add_option("--config", a->p.robot_config, "robot station file")->check(CLI::ExistingFile);
  soak->add_option("--operator", a->p.operator_config, "operator station file")
      ->check(CLI::ExistingFile);
  soak->add_option("--seed", a->p.seed, "seed of the fault schedule")->capture_default_str();
  soak->add_option("--fault-interval", a->p.fault_interval, "mean time between faults [s]")
      ->capture_default_str();
  soak->add_option("--report-every", a->p.report_period, "report period [s]")
      ->capture_default_str();
  soak->add_option("--domain", a->p.domain, "override dds.domain");
  soak->callback([a] {
    net::SoakParams p = a->p;
    p.thread_allocations = &thread_allocations;
    {  // the counter must be live, or "0 allocations" would prove nothing
      const std::uint64_t before = thread_allocations();
      auto* volatile probe = new std::vector<int>(8);
      delete probe;
      if (thread_allocations() == before)
        throw std::runtime_error("soak: the allocation counter is not counting");
    }
    net::SoakSummary s;
    if (a->simulated_hours > 0.0) {
      p.hours = a->simulated_hours;
      s = net::run_simulated_soak(p, stdout);
    } else {
      s = net::run_soak(p, stdout);
    }
    if (!s.passed()) throw CLI::RuntimeError(1);
  });
}

}  // namespace skinaid::tools
