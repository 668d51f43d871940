#pragma once
//! \file soak.hpp
//! Long runs of the robot side with faults injected at seeded random times (`skinaid soak`):
//! the evidence that the safety promises hold for hours, not only in a unit test.
//!
//! Real time (run_soak): the robot station (simulated arm and skin, the configuration's depth)
//! and the operator station (scripted, enable released for 1 s every 15 s, as a person
//! re-gripping) run in this process on loopback DDS; a third participant plays the attacker.
//! Faults, drawn from a seeded exponential schedule (mean fault_interval): control-loop stall,
//! deadline overruns, NaN command, operator clock jumps of +-10 s, forged time-sync replies,
//! a replayed command, a sequence jump to 2^64 - 1, an operator restart (new session).
//!
//! Simulated clock (run_simulated_soak): the robot control loop without DDS -- the operator
//! script, the paper's variable delay (CommandDelayInjector), the CommandGate, the StopRamp,
//! sim::Simulation (aid, simulated skin and arm) with the StopEnvelope as its output stage --
//! stepped on a simulated clock, so hours of operation take minutes. Faults: NaN command,
//! clock jumps, silence, sequence jump, replay, duplicate, a foreign session's enabled command,
//! operator restart.
//!
//! Both check, for every fault: a stopping fault leaves the arm at rest within the station's
//! rest bound (plus the command delay in simulation, plus scheduling slack in real time) and
//! the arm does not move again until enable was released and pressed; a refused attack never
//! becomes the command in force. They report once per report_period: resident memory,
//! allocations on the control thread, overruns, command latency percentiles (real time) and
//! the faults handled. A run passes when every fault was handled, the loop allocated nothing
//! after the first report, and resident memory stayed within 1 % of the first report at or
//! after 5 minutes of run time (the warm-up; a shorter run does not judge memory).

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

namespace skinaid::net {

struct SoakParams {
  std::string robot_config;      //!< robot station file (calib/stations/robot-sim-depth.yaml)
  std::string operator_config;   //!< operator station file (real time only)
  double hours = 0.01;           //!< run length [h] (wall clock, or simulated), > 0
  std::uint64_t seed = 1;        //!< fault schedule and operator script
  double fault_interval = 20.0;  //!< mean time between injected faults [s], > 0
  double report_period = 60.0;   //!< time between report lines [s], > 0
  int domain = -1;               //!< DDS domain override (-1: the configuration's)
  //! Allocations made so far by the calling thread (operator new), or nullptr when the
  //! program does not count them; called on the control thread.
  std::uint64_t (*thread_allocations)() = nullptr;
};

//! One injected fault and what came of it.
struct SoakFault {
  double t = 0.0;         //!< when it was injected [s since the start]
  std::string kind;       //!< e.g. "loop_stall", "nan_command", "replay"
  bool stops = false;     //!< a fault the arm must stop for (else an attack to refuse)
  bool handled = false;   //!< the promise held
  double to_rest = -1.0;  //!< stopping faults: injection to rest [s] (-1: was at rest)
  std::string note;       //!< why it was not handled
};

struct SoakSummary {
  double duration = 0.0;               //!< [s] (wall or simulated)
  long ticks = 0;                      //!< control ticks
  long overruns = 0;                   //!< ticks that started late (real time)
  std::uint64_t loop_allocations = 0;  //!< control-thread allocations after the first report
  //! resident memory [KiB]: at the first report after the warm-up (0: run too short), at the
  //! end, and the largest reported
  double rss_first_kb = 0.0, rss_last_kb = 0.0, rss_max_kb = 0.0;
  double latency_p50 = 0.0, latency_p95 = 0.0, latency_p99 = 0.0;  //!< command latency [s]
  std::vector<SoakFault> faults;
  //! Every fault handled, no loop allocation after the first report, memory within 1 %.
  bool passed() const noexcept;
};

//! Real-time soak (see the file comment); reports to `out`. Throws ConfigError for bad files.
SoakSummary run_soak(const SoakParams& params, std::FILE* out);
//! Simulated-clock soak of the control loop (see the file comment).
SoakSummary run_simulated_soak(const SoakParams& params, std::FILE* out);

//! Resident set size of this process [KiB] (/proc/self/status VmRSS; 0 when unknown).
double resident_kb() noexcept;

}  // namespace skinaid::net
