#pragma once
//! \file stations.hpp
//! The two tele-assistance stations on Cyclone DDS (topics.hpp for names, types and QoS).
//!
//! Robot station (`skinaid robot --config calib/stations/robot-sim.yaml`), per control tick:
//!  0. a watchdog stop (below) that happened while the loop was stalled becomes a gate fault;
//!  1. clock sync: at sync_rate a TimeSync_ request (id, robot send time r1) goes to the
//!     operators; each reply is matched to its request and its replying participant
//!     (PeerClockSync, clock_sync.hpp: unmatched ids, forged echoes and replays are rejected,
//!     every operator participant has its own estimator);
//!  2. every command that arrived (rt/skinaid/cmd) goes through the CommandGate
//!     (command_validity.hpp) with the clock estimate of the participant that wrote it: stale,
//!     duplicate, reordered, disabled and NaN commands are dropped and counted, and all but
//!     duplicates/reordered stop the arm; speeds are clamped to stop_ramp.max_velocity;
//!  3. the command in force (or, when there is none, the StopRamp towards rest) gives the
//!     end-effector twist, which the aid limits (sim::Simulation::step, AidMode::kLearned, or
//!     arm::AidedRobot::setVelocity on the backend's vpRobot, see "Backends"); the last stage
//!     before the arm is the StopEnvelope: during a stop the joint speed actually sent never
//!     rises, whatever the aid does;
//!  4. joint states and aid feedback are published at feedback_rate, a run-log row written at
//!     log_rate (the standard run-log columns plus the gate's).
//! The loop is paced with clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME); it allocates nothing
//! after setup and never throws (tested: Stations.RobotControlLoopAllocatesNothingAfterWarmUp
//! counts operator new and the malloc family on the control thread; the only allocations are
//! Cyclone DDS's own, inside dds_write / dds_take, and one discovery lookup per new writer).
//!
//! Time to rest (documented bound). After the last valid command was sent, the arm is at rest
//! within  ttl + T_stop  where ttl <= command_validity.max_ttl and
//! T_stop <= stop_ramp_bound = max_i v_max_i / a_i (stop_ramp.hpp; every accepted velocity is
//! within v_max); a stopped operator (SIGSTOP, SIGKILL, cable cut) therefore brings the arm to
//! rest within rest_time_bound() = max_ttl + stop_time_bound + 2 control periods.
//!
//! Sessions and faults. Each operator start has a random session id; the gate adopts a session
//! only from a fresh command with enable released while the arm is at rest (the operator sends
//! enable released until the feedback names its session). After any fault -- a stop for a
//! stale, NaN, from-the-future or invalid command, silence (expiry), a skin fault, a watchdog
//! stop, control.max_overruns consecutive overruns -- the arm moves again only after enable
//! was released and pressed again on fresh, in-sequence commands.
//!
//! Deadlines. control.max_overruns consecutive ticks that start more than one period late stop
//! the arm (`robot: fault reason=overruns`). A watchdog thread checks the loop's tick stamp:
//! when it is older than control.watchdog_timeout it zeroes the backend's velocity itself
//! (vpRobot::setVelocity zero, then STATE_STOP; the built-in simulation integrates only inside
//! a tick, so a stalled loop moves nothing) and prints `robot: watchdog stop stalled=...`.
//!
//! Backends (station_config.hpp). `arm: simulated` with `skin: simulated` is sim::Simulation
//! itself (kinematic arm + simulated skin, optionally with `depth: simulated`). Every other
//! combination runs a vpRobot behind arm::AidedRobot in step 3: the kinematic arm::SimulatedArm
//! or ViSP's vpSimulatorViper850 (`arm: viper850-sim`, headless, integrating in real time on its
//! own thread; the station reads its joint positions back with getPosition(ARTICULAR_FRAME) and
//! reports the joint velocities it sent). The backend holds the arm as a plain vpRobot, so a
//! real ViSP arm (vpRobotViper850, vpRobotFranka, ...) is one more case in
//! VpBackend::make_robot() in robot_station.cpp. AidedRobot's skin source is the simulated skin at
//! that robot's joint positions (SceneSkin) or a hardware skin.
//!
//! Hardware skin (skin.source boards | emulated-boards | si1143 | si1143-emulated): AidedRobot's
//! skin source is hw::HardwareSkin, fed by link boards (hw::BoardLink + hw::BoardFeeder) or by
//! hw::Si1143 drivers behind TCA9548A switches on a Linux I2C adapter or on the register-level
//! emulated bench (si1143_skin.hpp; the emulated chips see the simulated scene). A skin fault
//! stops the arm in the tick that reads it (AidedRobot sends zero joint velocity), is printed once
//! (`robot: skin fault status=stale channel=3 signal=link1_p3 t=...`) and published as the aid
//! feedback's status (the fault's Status code; kNotReady while recovering). Nothing restarts by
//! itself. Recovery (skin.reinit: enable_toggle): after the fault, a disabled command followed
//! by an accepted enabled one calls HardwareSkin::reinitialize() (`robot: skin reinit
//! status=ok`); the arm moves again once every channel delivered recovery_samples good samples
//! (`robot: skin running`). With reinit: never, only a station restart recovers.
//!
//! Depth (depth: simulated): the aid gets depth inputs from the simulated Kinect's pipeline in
//! step 3 (map built at start, updated in the loop at depth.rate); a separate thread renders and
//! publishes the frames as PointCloud2 (rt/skinaid/points) and JPEG CompressedImage
//! (rt/skinaid/image/compressed) at depth.publish_rate, QoS bulk. The control loop only hands it
//! the joint positions (a seqlock), so publishing never delays a tick.
//!
//! Events are written as single lines to the event fd (stdout by default), e.g.
//!   robot: ready domain=7 rate=200 rest_bound=1.51
//!   robot: accepted seq=... age=0.003
//!   robot: drop reason=stale seq=...        (and duplicate, reordered, non_finite, ...)
//!   robot: stop reason=expired              (the command in force ran out: silence)
//!   robot: moving t=...  /  robot: rest t=...
//!
//! Operator station (`skinaid operator --config calib/stations/operator.yaml`): input device
//! (scripted CSV, keyboard, evdev, SpaceMouse) -> hw::HybridMapping -> CommandStamped_ at
//! `rate` with a random session id and sequence numbers from 1, send time, ttl and enable
//! (held released until the robot's feedback names the session); the bare TwistStamped on
//! rt/skinaid/cmd_vel; answers clock-sync requests; reads aid feedback for the haptic force and
//! the status line (r_max, assistance, collisions, task timer, link quality).

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>

#include "skinaid/core/status.hpp"
#include "skinaid/net/station_config.hpp"

namespace skinaid::net {

struct RobotSummary {
  double duration = 0.0;            //!< [s]
  long ticks = 0;                   //!< control ticks run
  long overruns = 0;                //!< ticks that started later than one period
  std::uint64_t accepted = 0;       //!< commands accepted by the gate
  std::uint64_t dropped = 0;        //!< commands not accepted (all reasons)
  std::uint64_t stale = 0;          //!< of which stale
  std::uint64_t duplicate = 0;      //!< of which duplicates
  std::uint64_t reordered = 0;      //!< of which reordered / replayed
  std::uint64_t non_finite = 0;     //!< of which NaN / inf
  std::uint64_t expired = 0;        //!< commands that ran out in force (silence)
  int collisions = 0;               //!< contact episodes
  double assisted_time = 0.0;       //!< ticks with r_max > 1 [s]
  double r_max = 0.0;               //!< largest r_max seen [1]
  int skin_faults = 0;              //!< hardware skin faults latched (reported events)
  Status skin_fault = Status::kOk;  //!< the last one's status (kOk: none)
  int watchdog_stops = 0;           //!< times the watchdog stopped a stalled loop's backend
  int overrun_stops = 0;            //!< times max_overruns consecutive overruns stopped the arm
  int depth_faults = 0;  //!< times required depth (depth.required) was lost after a first frame
};

//! Faults a test or `skinaid soak` injects into a running robot station at its real
//! interfaces (RobotStation::inject_fault). Applied by the control thread at its next tick.
enum class InjectedFault : std::uint8_t {
  kNone = 0,
  kLoopStall,      //!< the control loop blocks for `seconds` (inside the tick, backend idle)
  kOverruns,       //!< the next round(seconds * control_rate) ticks each take three periods
  kBoardSilent,    //!< emulated-boards: the emulated boards send nothing for `seconds`
  kSerialGarbage,  //!< emulated-boards: garbage bytes replace every frame for `seconds`
  kSi1143Nak,      //!< si1143-emulated: no sensor acknowledges its address for `seconds`
};
//! Short stable name ("loop_stall", "overruns", ...). Never nullptr.
const char* to_string(InjectedFault fault) noexcept;
//! The fault named `name` (as to_string() names it); false for an unknown name.
bool parse_injected_fault(const std::string& name, InjectedFault& out) noexcept;

//! State of one control tick, given to a TickHook (instrumentation, tests).
struct RobotTick {
  long tick = 0;          //!< tick index since run() started
  double t = 0.0;         //!< station time since run() started [s]
  bool in_force = false;  //!< a command was in force (else the stop ramp / rest)
  bool moving = false;    //!< the arm moved in this tick
  double r_max = 0.0;     //!< the aid's r_max [1]
  bool feedback = false;  //!< joint states + aid feedback were published in this tick
  long overruns = 0;      //!< overruns since run() started (ticks > one period late)
};
//! Called at the end of every control tick, on the control thread (after the feedback and log
//! writes, before the pacing sleep). A plain function pointer and a user pointer: installing it
//! allocates nothing, and the hook must not block (a test that blocks it stalls the loop).
using RobotTickHook = void (*)(const RobotTick& tick, void* user);

class RobotStation {
 public:
  //! Loads the scene, arm, skin and aid, creates the DDS entities. Throws ConfigError /
  //! DdsError / std::runtime_error naming the file or entity.
  explicit RobotStation(const RobotStationParams& params, int event_fd = 1);
  ~RobotStation();
  RobotStation(const RobotStation&) = delete;
  RobotStation& operator=(const RobotStation&) = delete;
  //! Run until `stop` is set (e.g. by SIGINT/SIGTERM) or the configured duration elapsed.
  RobotSummary run(const std::atomic<bool>& stop);
  //! max_ttl + stop ramp bound + 2 control periods [s] (see the file comment).
  double rest_time_bound() const noexcept;
  //! Install (or clear with nullptr) the per-tick hook; call before run().
  void set_tick_hook(RobotTickHook hook, void* user) noexcept;
  //! Inject a fault (thread-safe; the control thread applies it at its next tick and prints
  //! `robot: inject fault=<name> seconds=<s>`). A fault that the backend cannot take (e.g.
  //! kBoardSilent without emulated boards) is reported as `robot: inject fault=... unsupported`.
  //! A new injection replaces one that has not been applied yet.
  void inject_fault(InjectedFault fault, double seconds) noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct OperatorSummary {
  double duration = 0.0;       //!< [s]
  std::uint64_t sent = 0;      //!< commands published
  std::uint64_t enabled = 0;   //!< of which with enable
  std::uint64_t feedback = 0;  //!< feedback samples received
  std::uint64_t syncs = 0;     //!< clock-sync requests answered
  double r_max = 0.0;          //!< largest r_max reported by the robot
};

class OperatorStation {
 public:
  //! Opens the input device and creates the DDS entities. Throws ConfigError / DdsError /
  //! std::runtime_error naming the file, device or entity.
  explicit OperatorStation(const OperatorStationParams& params, int event_fd = 1);
  ~OperatorStation();
  OperatorStation(const OperatorStation&) = delete;
  OperatorStation& operator=(const OperatorStation&) = delete;
  //! Run until `stop`, the script's end, or the duration. Throws std::runtime_error when no
  //! robot station appears within robot_timeout (setup phase, before any command).
  OperatorSummary run(const std::atomic<bool>& stop);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace skinaid::net
