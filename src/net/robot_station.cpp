// The robot station (include/skinaid/net/stations.hpp).
#include <time.h>
#include <unistd.h>

#include <visp3/robot/vpSimulatorViper850.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <cstring>
#include <limits>
#include <mutex>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "depth_publisher.hpp"
#include "si1143_skin.hpp"
#include "skinaid/aid/output_stage.hpp"
#include "skinaid/aid/weight_set.hpp"
#include "skinaid/arm/aided_robot.hpp"
#include "skinaid/arm/hardware_skin_source.hpp"
#include "skinaid/arm/simulated_arm.hpp"
#include "skinaid/core/clock.hpp"
#include "skinaid/core/run_log.hpp"
#include "skinaid/core/yaml.hpp"
#include "skinaid/hw/board_emulator.hpp"
#include "skinaid/hw/board_feeder.hpp"
#include "skinaid/hw/board_link.hpp"
#include "skinaid/hw/hardware_skin.hpp"
#include "skinaid/hw/i2c.hpp"
#include "skinaid/model/kinematics.hpp"
#include "skinaid/model/robot_config.hpp"
#include "skinaid/model/urdf_loader.hpp"
#include "skinaid/net/clock_sync.hpp"
#include "skinaid/net/command_validity.hpp"
#include "skinaid/net/stations.hpp"
#include "skinaid/net/stop_ramp.hpp"
#include "skinaid/net/topics.hpp"
#include "skinaid/perception/camera.hpp"
#include "skinaid/sim/scene.hpp"
#include "skinaid/sim/simulation.hpp"
#include "skinaid/skin/layout_io.hpp"
#include "skinaid/skin/response.hpp"
#include "station_util.hpp"

namespace skinaid::net {

namespace {

// The one place a received DDS command becomes a gate input (the switch point between the
// wire type and the validity module).
TimedCommand to_timed_command(const CommandMsg& m, std::uint64_t source) noexcept {
  TimedCommand c;
  c.session = m.session;
  c.source = source;
  c.sequence = m.sequence_number;
  c.send_time = from_time_msg(m.send_time);
  c.ttl = 1e-9 * static_cast<double>(m.ttl_ns);
  c.enable = m.enable;
  c.space = CommandSpace::kTwist;
  c.axes = 6;
  const auto& t = m.command.twist;
  c.velocity = {t.linear.x, t.linear.y, t.linear.z, t.angular.x, t.angular.y, t.angular.z, 0, 0};
  return c;
}

// Command reader: the command preset (best effort, deadline) with a history of 8 so that every
// sample arriving between two ticks reaches the gate (duplicates and reordered samples are
// judged and counted, not silently replaced by the next sample).
Qos command_reader_qos(double max_ttl) {
  Qos q = Qos::command(max_ttl, std::max(1.0, max_ttl));
  q.keep_last(8);
  return q;
}

// Writer instance handle -> participant instance handle, for the few writers a station sees.
// A miss asks Cyclone's discovery data (which allocates): once per new writer.
class ParticipantCache {
 public:
  std::uint64_t lookup(const Reader& reader, dds_instance_handle_t publication) noexcept {
    if (publication == 0) return 0;
    for (std::size_t i = 0; i < n_; ++i)
      if (entries_[i].first == publication) return entries_[i].second;
    const dds_instance_handle_t p = reader.participant_of(publication);
    if (p == 0) return 0;
    entries_[next_ % entries_.size()] = {publication, p};
    ++next_;
    n_ = std::min(entries_.size(), n_ + 1);
    return p;
  }

 private:
  std::array<std::pair<dds_instance_handle_t, dds_instance_handle_t>, 8> entries_{};
  std::size_t n_ = 0, next_ = 0;
};

// Passes the hardware skin's frame to AidedRobot and keeps a copy for the station's feedback,
// skin readings and log (same sizes: the copies do not allocate).
class TeeSkin final : public arm::SkinSource {
 public:
  TeeSkin(arm::SkinSource& inner, std::size_t taxels, std::size_t proximity)
      : inner_(inner),
        taxels_(Eigen::VectorXd::Zero(static_cast<Eigen::Index>(taxels))),
        proximity_(Eigen::VectorXd::Zero(static_cast<Eigen::Index>(proximity))) {}
  Status read(const Eigen::VectorXd& q, Eigen::VectorXd& taxels,
              Eigen::VectorXd& proximity) noexcept override {
    const Status st = inner_.read(q, taxels, proximity);
    if (taxels.size() == taxels_.size() && proximity.size() == proximity_.size()) {
      taxels_ = taxels;
      proximity_ = proximity;
    }
    return st;
  }
  const Eigen::VectorXd& taxels() const noexcept { return taxels_; }
  const Eigen::VectorXd& proximity() const noexcept { return proximity_; }

 private:
  arm::SkinSource& inner_;
  Eigen::VectorXd taxels_, proximity_;
};

// The simulated skin in the scene (sim::SkinSimulator) as AidedRobot's skin source, at the arm's
// joint positions: forward kinematics at q, then the simulated taxels and proximity signals.
// (The same as vision::SimulatedSkinSource; net does not depend on vision, and is itself above
// both arm and sim, so it has its own.)
class SceneSkin final : public arm::SkinSource {
 public:
  SceneSkin(const model::Model& model, sim::SkinSimulator& skin)
      : model_(model), skin_(skin), data_(model), report_(skin.make_report()) {}
  Status read(const Eigen::VectorXd& q, Eigen::VectorXd& taxels,
              Eigen::VectorXd& proximity) noexcept override {
    const Status st = model::forward_kinematics(model_, data_, q);
    if (st != Status::kOk) return st;
    return skin_.simulate(data_, taxels, proximity, &report_);
  }
  const sim::ContactReport& contacts() const noexcept { return report_; }

 private:
  const model::Model& model_;
  sim::SkinSimulator& skin_;
  model::Data data_;
  sim::ContactReport report_;
};

// depth: kinect: the inner skin's frame with the Kinect pipeline's depth inputs written over
// their entries; q is handed to the depth thread for its self-filter and depth inputs.
class DepthOverlaySkin final : public arm::SkinSource {
 public:
  DepthOverlaySkin(arm::SkinSource& inner, KinectDepth& depth) : inner_(inner), depth_(depth) {}
  Status read(const Eigen::VectorXd& q, Eigen::VectorXd& taxels,
              Eigen::VectorXd& proximity) noexcept override {
    depth_.joints().store(q);
    const Status st = inner_.read(q, taxels, proximity);
    if (st != Status::kOk) return st;
    depth_status_ = depth_.overlay(proximity);
    return depth_status_;
  }
  //! The depth inputs' status at the last read: kOk, or (depth.required) kNotReady before the
  //! first frame and kStale once the newest frame is older than depth.max_age.
  Status depth_status() const noexcept { return depth_status_; }

 private:
  arm::SkinSource& inner_;
  KinectDepth& depth_;
  Status depth_status_ = Status::kNotReady;
};

// A hardware skin with proximity channels only (Si1143 directly on I2C: no taxels on that
// bus): the aid's taxel signals read 0, the proximity signals come from the skin's gate.
class ProximityOnlySkin final : public arm::SkinSource {
 public:
  ProximityOnlySkin(hw::HardwareSkin& skin, const Clock& clock) : skin_(skin), clock_(clock) {}
  Status read(const Eigen::VectorXd& q, Eigen::VectorXd& taxels,
              Eigen::VectorXd& proximity) noexcept override {
    (void)q;
    taxels.setZero();
    return skin_.update(clock_.now(), none_, proximity);
  }

 private:
  hw::HardwareSkin& skin_;
  const Clock& clock_;
  Eigen::VectorXd none_ = Eigen::VectorXd::Zero(0);
};

// The hardware-skin backends (skin.source boards | emulated-boards | si1143 | si1143-emulated):
// hw::HardwareSkin fed by the real drivers, as a SkinSource for arm::AidedRobot.
struct HardwareSkinRig {
  MonotonicClock clock;  // the skin's and the board link's time base
  hw::SignalTable signals;
  hw::HardwareSkinConfig config;
  std::unique_ptr<hw::HardwareSkin> skin;
  std::unique_ptr<hw::BoardEmulator> emulator;  // emulated-boards only
  std::thread emulator_thread;
  volatile int emulator_stop = 0;
  std::unique_ptr<hw::BoardLink> link;
  std::unique_ptr<hw::BoardFeeder> feeder;
  // si1143 | si1143-emulated
  std::unique_ptr<hw::LinuxI2cBus> i2c;
  std::unique_ptr<Si1143Bench> bench;  // si1143-emulated only
  std::unique_ptr<Si1143Rig> si1143;
  Eigen::VectorXd bench_distance;  // emulated distance per proximity signal [m]
  std::unique_ptr<arm::SkinSource> source;

  HardwareSkinRig(const SkinBackendParams& b, const skin::SkinLayout& layout,
                  const aid::AidController& aid, const std::string& sensors_dir) {
    signals = hw::signal_table(layout);
    const bool i2c_skin = b.source == "si1143" || b.source == "si1143-emulated";
    if (b.source == "si1143" && ::access(b.i2c.c_str(), F_OK) != 0)
      throw ConfigError(b.loc, "skin source si1143: I2C bus " + b.i2c +
                                   " does not exist (is i2c-dev loaded? `modprobe i2c-dev`; "
                                   "list the adapters with `i2cdetect -l`)");
    if (i2c_skin) {
      // Si1143 sensors feed proximity signals only: the map names no taxels.
      hw::SignalTable prox = signals;
      prox.taxel_names.clear();
      prox.taxel_links.clear();
      config = hw::load_hardware_skin(b.map, prox);
      skin = std::make_unique<hw::HardwareSkin>(std::vector<std::string>{}, signals.proximity_names,
                                                config.channels, config.params);
      if (skin->proximity_count() != aid.proximity_count())
        throw ConfigError(b.loc, "hardware skin " + b.map + " does not match the aid's signals");
      const Si1143MapSpec spec = load_si1143_map(b.map, config, signals.proximity_names);
      const skin::ResponseModel model =
          skin::load_response_model(resolve_relative(sensors_dir + "/", "si1143.yaml"));
      if (b.source == "si1143") {
        try {
          i2c = std::make_unique<hw::LinuxI2cBus>(b.i2c);
        } catch (const std::runtime_error& e) {
          throw ConfigError(b.loc, std::string("skin source si1143: ") + e.what());
        }
        si1143 = std::make_unique<Si1143Rig>(spec, *i2c, clock, model, b.loc);
      } else {
        bench = std::make_unique<Si1143Bench>(spec, model, b.emulator_seed);
        (void)bench->clock().set(clock.now());
        si1143 = std::make_unique<Si1143Rig>(spec, bench->bus(), bench->clock(), model, b.loc);
        bench_distance =
            Eigen::VectorXd::Constant(static_cast<Eigen::Index>(signals.proximity_names.size()),
                                      std::numeric_limits<double>::infinity());
      }
      skin->add_feeder(si1143->feeder());
      source = std::make_unique<ProximityOnlySkin>(*skin, clock);
      return;
    }
    config = hw::load_hardware_skin(b.map, signals);
    skin = std::make_unique<hw::HardwareSkin>(signals.taxel_names, signals.proximity_names,
                                              config.channels, config.params);
    if (skin->taxel_count() != aid.taxel_count() ||
        skin->proximity_count() != aid.proximity_count())
      throw ConfigError(b.loc, "hardware skin " + b.map + " does not match the aid's signals");
    hw::BoardLinkConfig lc;
    lc.max_boards = hw::kMaxBoards;
    lc.stale_timeout = config.params.stale_after;
    if (b.source == "emulated-boards") {
      // A frame carries at most kMaxSamples records, fewer than some links have sensors, so
      // the emulated boards are packed: the fewest boards (ids 0..B-1) with P proximity sensors
      // (ids 0..P-1) and T taxels (ids P..P+T-1) each; proximity signal i is (i / P, i % P),
      // taxel j is (j / T, P + j % T). The map's fault-gate limits and taxel scale are kept.
      const int np = static_cast<int>(signals.proximity_names.size());
      const int nt = static_cast<int>(signals.taxel_names.size());
      int nb = 1;
      while ((np + nb - 1) / nb + (nt + nb - 1) / nb > static_cast<int>(hw::kMaxSamples)) ++nb;
      const int per_p = (np + nb - 1) / nb, per_t = (nt + nb - 1) / nb;
      double taxel_scale = 1.0;
      for (const hw::ChannelSpec& c : config.channels)
        if (nt > 0 && c.signal == signals.taxel_names.front()) taxel_scale = c.scale;
      config.channels.clear();
      for (int i = 0; i < np; ++i)
        config.channels.push_back({signals.proximity_names[static_cast<std::size_t>(i)],
                                   static_cast<std::uint16_t>(i / per_p),
                                   static_cast<std::uint16_t>(i % per_p), 1.0, 0.0, b.loc});
      for (int j = 0; j < nt; ++j)
        config.channels.push_back({signals.taxel_names[static_cast<std::size_t>(j)],
                                   static_cast<std::uint16_t>(j / per_t),
                                   static_cast<std::uint16_t>(per_p + j % per_t), taxel_scale, 0.0,
                                   b.loc});
      skin = std::make_unique<hw::HardwareSkin>(signals.taxel_names, signals.proximity_names,
                                                config.channels, config.params);
      hw::BoardEmulatorConfig ec;
      ec.first_board_id = 0;
      ec.boards = nb;
      ec.proximity_sensors = per_p;
      ec.taxels = per_t;
      ec.rate_hz = b.emulator_rate;
      ec.seed = b.emulator_seed;
      try {
        emulator = std::make_unique<hw::BoardEmulator>(ec);
      } catch (const std::invalid_argument& e) {
        throw ConfigError(b.loc, std::string("skin source emulated-boards: ") + e.what());
      }
      lc.serial.path = emulator->path();
    } else {
      lc.serial.path = b.serial;
      lc.serial.baud = b.baud;
    }
    link = std::make_unique<hw::BoardLink>(lc, [this] { return clock.now(); });
    link->open_or_throw();
    feeder = std::make_unique<hw::BoardFeeder>(*link);
    skin->add_feeder(*feeder);
    source = std::make_unique<arm::HardwareSkinSource>(*skin, clock);
    if (emulator)
      emulator_thread = std::thread([this] { (void)emulator->run(-1.0, &emulator_stop); });
  }
  ~HardwareSkinRig() {
    emulator_stop = 1;
    if (emulator_thread.joinable()) emulator_thread.join();
  }
  HardwareSkinRig(const HardwareSkinRig&) = delete;
  HardwareSkinRig& operator=(const HardwareSkinRig&) = delete;

  // si1143-emulated: what the emulated sensors see (the simulated scene at the arm's pose, the
  // noise-free distance of each sensor's ray grid), and the bench clock brought to now (the
  // emulated sensors convert autonomously in bench time). Loop-safe.
  void emulate(const sim::SkinSimulator& world, const model::Data& data) noexcept {
    if (!bench) return;
    for (Eigen::Index i = 0; i < bench_distance.size(); ++i)
      bench_distance[i] = world.measured_distance(data, static_cast<std::size_t>(i));
    bench->set_distances(bench_distance);
    const double now = clock.now();
    if (now > bench->clock().now()) (void)bench->clock().set(now);
  }
};

// Every backend but the built-in simulated one (arm: simulated with skin: simulated, which is
// sim::Simulation itself): a vpRobot behind arm::AidedRobot, whose skin source is the simulated
// skin at that robot's joint positions or a hardware skin. The robot is held as a vpRobot:
// any vpRobot implementation slots in here (see make_robot()). The aid controller is the
// simulation's (same model, layout and parameters).
struct VpBackend {
  std::unique_ptr<HardwareSkinRig> hardware;        // hardware skin, or
  std::unique_ptr<SceneSkin> scene_skin;            // the simulated skin at the robot's q
  std::unique_ptr<DepthOverlaySkin> depth_overlay;  // depth: kinect, over scene_skin
  std::unique_ptr<TeeSkin> tee;
  std::unique_ptr<vpRobot> robot;
  arm::SimulatedArm* sim_arm = nullptr;  // set when robot is the kinematic SimulatedArm
  std::unique_ptr<arm::AidedRobot> aided;
  const sim::SkinSimulator* world = nullptr;
  model::Data data;  // forward kinematics at q (si1143-emulated: what the sensors see)
  vpColVector cmd = vpColVector(6, 0.0);
  vpColVector q_visp;
  Eigen::VectorXd q, qdot;
  vpRobot::vpControlFrameType frame = vpRobot::END_EFFECTOR_FRAME;
  int contacts_prev = 0;

  VpBackend(const RobotStationParams& p, const skin::SkinLayout& layout, const model::Model& model,
            const model::RobotConfig& rc, sim::Simulation& simu, const std::string& sensors_dir,
            const Eigen::VectorXd& q0, KinectDepth* kinect)
      : world(&simu.skin()), data(model) {
    aid::AidController& aid = simu.aid();
    const SkinBackendParams& b = p.skin_backend;
    if (b.hardware()) {
      hardware = std::make_unique<HardwareSkinRig>(b, layout, aid, sensors_dir);
      tee = std::make_unique<TeeSkin>(*hardware->source, aid.taxel_count(), aid.proximity_count());
    } else {
      scene_skin = std::make_unique<SceneSkin>(model, simu.skin());
      arm::SkinSource* src = scene_skin.get();
      if (kinect != nullptr) {
        depth_overlay = std::make_unique<DepthOverlaySkin>(*scene_skin, *kinect);
        src = depth_overlay.get();
      }
      tee = std::make_unique<TeeSkin>(*src, aid.taxel_count(), aid.proximity_count());
    }
    robot = make_robot(p, model, rc, q0);
    sim_arm = dynamic_cast<arm::SimulatedArm*>(robot.get());
    aided = std::make_unique<arm::AidedRobot>(*robot, aid, *tee, rc.inverse);
    aided->setRobotState(vpRobot::STATE_VELOCITY_CONTROL);
    (void)aided->set_dt(1.0 / p.control_rate);
    (void)aided->set_cartesian_rows(rc.task_rows);
    frame = rc.task_frame == model::TaskFrame::kBase ? vpRobot::REFERENCE_FRAME
                                                     : vpRobot::END_EFFECTOR_FRAME;
    q = Eigen::VectorXd::Zero(model.nq());
    qdot = Eigen::VectorXd::Zero(model.nq());
    q_visp.resize(static_cast<unsigned>(model.nq()));
    read_q();
    (void)model::forward_kinematics(model, data, q);
  }

  // The arm backends (arm: in the station file). To drive a real arm, add its vpRobot here
  // (e.g. vpRobotViper850 or vpRobotFranka when ViSP was built with their drivers): construct
  // and init() it, move it to q0 in STATE_POSITION_CONTROL if wanted, and return it; the
  // robot configuration (robot:) must describe the same kinematics (calib/robots/*.yaml).
  static std::unique_ptr<vpRobot> make_robot(const RobotStationParams& p, const model::Model& model,
                                             const model::RobotConfig& rc,
                                             const Eigen::VectorXd& q0) {
    if (p.arm == "viper850-sim") {
      if (model.nq() != 6)
        throw ConfigError(SourceLoc{p.robot, 0, 0},
                          "arm viper850-sim needs the 6-joint Viper 850 robot configuration "
                          "(calib/robots/viper850.yaml), got " +
                              std::to_string(model.nq()) + " joints");
      // ViSP's own simulator, headless (no X display): its thread integrates the joint
      // velocities in real time at its sampling time and applies ViSP's joint limits.
      auto v = std::make_unique<vpSimulatorViper850>(false);
      v->setVerbose(false);
      if (!p.q0.empty()) {
        // Positioning at setup: ViSP moves the simulated arm there (blocking) at
        // positioning_velocity percent of its maximum speed.
        v->setRobotState(vpRobot::STATE_POSITION_CONTROL);
        v->setPositioningVelocity(100.0);
        v->setPosition(vpRobot::ARTICULAR_FRAME, arm::to_visp_vector(q0));
      }
      return v;
    }
    auto a = std::make_unique<arm::SimulatedArm>(model, rc);
    if (a->set_q(q0) != Status::kOk)
      throw ConfigError(SourceLoc{p.robot, 0, 0}, "q0 is outside the arm's joint limits");
    return a;
  }

  void read_q() noexcept {
    if (sim_arm != nullptr) {
      q = sim_arm->q();
      qdot = sim_arm->qdot();
      return;
    }
    robot->getPosition(vpRobot::ARTICULAR_FRAME, q_visp);
    for (Eigen::Index j = 0; j < q.size(); ++j) q[j] = q_visp[static_cast<unsigned>(j)];
    const vpColVector& sent = aided->last_sent();
    for (Eigen::Index j = 0; j < qdot.size(); ++j) qdot[j] = sent[static_cast<unsigned>(j)];
  }

  hw::HardwareSkin* hw_skin() noexcept { return hardware ? hardware->skin.get() : nullptr; }
  // The watchdog's stop: zero joint velocity straight to the robot, then STATE_STOP. ViSP
  // robots throw vpRobotException for a call in the wrong state; nothing may escape here.
  void emergency_stop() noexcept {
    try {
      if (robot->getRobotState() == vpRobot::STATE_VELOCITY_CONTROL)
        robot->setVelocity(vpRobot::ARTICULAR_FRAME,
                           vpColVector(static_cast<unsigned>(q.size()), 0.0));
      robot->setRobotState(vpRobot::STATE_STOP);
    } catch (...) {
    }
  }
  // Back to velocity control after an emergency stop (the next tick sends through the aid).
  void resume_velocity_control() noexcept {
    try {
      if (robot->getRobotState() != vpRobot::STATE_VELOCITY_CONTROL)
        robot->setRobotState(vpRobot::STATE_VELOCITY_CONTROL);
    } catch (...) {
    }
  }
  int contact_count() const noexcept { return scene_skin ? scene_skin->contacts().count : 0; }
  int new_contacts() const noexcept { return scene_skin ? scene_skin->contacts().new_events : 0; }

  // One control tick: the twist through the aid (skin read inside) to the arm.
  Status step(const model::Vector6& twist, double dt, const model::Model& model) noexcept {
    if (hardware && hardware->bench) {
      (void)model::forward_kinematics(model, data, q);
      hardware->emulate(*world, data);
    }
    for (int j = 0; j < 6; ++j) cmd[static_cast<unsigned>(j)] = twist[j];
    try {
      aided->setVelocity(frame, cmd);
    } catch (...) {  // a vpRobot refusing the call (wrong state, driver error): stop it
      emergency_stop();
      resume_velocity_control();
      read_q();
      return Status::kIoError;
    }
    if (sim_arm != nullptr) (void)sim_arm->step(dt);
    read_q();
    return aided->last_status();
  }
};

}  // namespace

// The station's speed-and-separation envelope (station `ssm:`, on by default) over the aid
// file's: its timings are the station's sensor and control periods.
aid::AidParams with_station_ssm(aid::AidParams a, const RobotStationParams& p) {
  a.ssm = p.ssm;
  a.ssm.sensor_period = 1.0 / p.sensor_rate;
  a.ssm.loop_period = 1.0 / p.control_rate;
  return a;
}

struct RobotStation::Impl {
  RobotStationParams p;
  EventSink events;
  StationClock clock;
  // The arm, skin and aid (simulated backend).
  sim::Scene scene;
  model::RobotConfig rc;
  model::Model model;
  skin::SkinLayout layout;
  aid::AidParams aid_params;
  std::unique_ptr<sim::Simulation> simu;
  //! Set for every backend but arm: simulated with skin: simulated (then the arm is vp->robot).
  std::unique_ptr<VpBackend> vp;
  hw::HardwareSkin* hw_skin() const noexcept { return vp ? vp->hw_skin() : nullptr; }
  const Eigen::VectorXd& q() const noexcept { return vp ? vp->q : simu->q(); }
  const Eigen::VectorXd& qdot() const noexcept { return vp ? vp->qdot : simu->qdot(); }
  const aid::AidResult& result() const noexcept {
    return vp ? vp->aided->last_result() : simu->result();
  }
  const Eigen::VectorXd& taxels() const noexcept { return vp ? vp->tee->taxels() : simu->taxels(); }
  const Eigen::VectorXd& proximity() const noexcept {
    return vp ? vp->tee->proximity() : simu->proximity();
  }
  int contact_count() const noexcept { return vp ? vp->contact_count() : simu->contacts().count; }
  int new_contacts() const noexcept {
    return vp ? vp->new_contacts() : simu->contacts().new_events;
  }
  // Validity.
  CommandGate gate;
  StopRamp ramp;
  PeerClockSync sync;
  std::unique_ptr<EnvelopeStage> envelope;
  ParticipantCache command_peers;
  // Watchdog: the control loop stamps every tick; the watchdog thread stops the backend when
  // the stamps stop for watchdog_timeout. backend_mutex serialises backend calls between them.
  std::atomic<std::int64_t> last_tick_ns{0};
  std::atomic<bool> watchdog_tripped{false};
  std::atomic<double> watchdog_stall{0.0};
  std::timed_mutex backend_mutex;
  // Injected faults (inject_fault): the request, and what the loop is doing about it.
  std::atomic<int> fault_request{0};
  std::atomic<double> fault_seconds{0.0};
  long overrun_ticks = 0;     // ticks left that take two periods
  double fault_until = -1.0;  // end of a timed emulator fault [s, station clock]
  InjectedFault fault_active = InjectedFault::kNone;
  std::mutex watchdog_mutex;
  std::condition_variable watchdog_cv;
  bool watchdog_quit = false;
  std::thread watchdog_thread;
  // DDS.
  Participant participant;
  TypedReader<CommandMsg> commands;
  TypedWriter<JointStateMsg> joint_states;
  TypedWriter<AidFeedbackMsg> feedback;
  TypedWriter<SkinReadingMsg> skin_readings;
  TypedWriter<TimeSyncMsg> sync_request;
  TypedReader<TimeSyncMsg> sync_reply;
  // Preallocated messages.
  std::vector<std::string> joint_names;
  std::vector<char*> joint_name_ptrs;
  std::vector<double> js_pos, js_vel;
  JointStateMsg js{};
  AidFeedbackMsg fb{};
  SkinReadingMsg skin_msg{};
  std::unique_ptr<RunLogWriter> log;
  std::vector<double> row;
  RobotTickHook hook = nullptr;
  void* hook_user = nullptr;
  //! The experiment's variable delay on the command path (command_validity.delay_injection).
  std::unique_ptr<CommandDelayInjector> injector;
  // Clock-sync replies are stamped (r4) by a thread woken on their arrival, so the stamp does
  // not wait for the next control tick (which would bias the offset by up to half a period).
  SyncRing sync_ring;
  std::atomic<bool> sync_stop{false};
  std::unique_ptr<WaitSet> sync_ws;
  std::thread sync_thread;
  //! depth: simulated with publish_rate > 0 (last members: stopped and destroyed before the DDS
  //! entities they write with).
  std::unique_ptr<DepthPublisher> depth;
  //! depth: kinect (the Kinect pipeline's thread; its depth inputs reach the aid through
  //! vp's DepthOverlaySkin).
  std::unique_ptr<KinectDepth> kinect;

  void start_sync_thread() {
    sync_ws = std::make_unique<WaitSet>(participant);
    sync_ws->attach(sync_reply.raw());
    sync_stop.store(false);
    sync_thread = std::thread([this] {
      ParticipantCache peers;
      while (!sync_stop.load()) {
        if (sync_ws->wait(0.2) != Status::kOk) continue;
        const double r4 = clock.now();
        for (;;) {
          bool taken = false;
          SampleMeta meta;
          if (sync_reply.take(taken, &meta) != Status::kOk || !taken) break;
          const TimeSyncMsg& r = sync_reply.sample();
          if (r.id == 0) continue;  // not an answer to a request
          // Matched to the request and its replier by PeerClockSync in the control thread.
          (void)sync_ring.push({peers.lookup(sync_reply.raw(), meta.publication), r.id,
                                1e-9 * static_cast<double>(r.t0_ns),
                                1e-9 * static_cast<double>(r.t1_ns),
                                1e-9 * static_cast<double>(r.t2_ns), r4});
        }
      }
    });
  }
  void stop_sync_thread() noexcept {
    if (!sync_thread.joinable()) return;
    sync_stop.store(true);
    sync_ws->wake();
    sync_thread.join();
  }
  static std::int64_t mono_ns() noexcept {
    timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return static_cast<std::int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
  }
  // Stop the arm backend from the watchdog thread (the control loop is stalled).
  void watchdog_stop_backend() noexcept {
    if (vp) vp->emergency_stop();
    // arm: simulated integrates only inside the control tick: a stalled loop moves nothing.
  }
  void start_watchdog() {
    last_tick_ns.store(mono_ns());
    watchdog_quit = false;
    watchdog_thread = std::thread([this] {
      const auto timeout_ns = static_cast<std::int64_t>(p.watchdog_timeout * 1e9);
      const auto poll = std::chrono::nanoseconds(std::max<std::int64_t>(timeout_ns / 4, 100000));
      std::unique_lock<std::mutex> lk(watchdog_mutex);
      while (!watchdog_quit) {
        watchdog_cv.wait_for(lk, poll);
        if (watchdog_quit) break;
        const std::int64_t stalled = mono_ns() - last_tick_ns.load();
        if (stalled < timeout_ns || watchdog_tripped.load()) continue;
        // The loop may be stuck inside a backend call: wait for the backend a little, then try
        // again at the next poll (the event says so).
        if (!backend_mutex.try_lock_for(poll)) {
          events.printf("robot: watchdog backend busy stalled=%.3f\n",
                        1e-9 * static_cast<double>(stalled));
          continue;
        }
        watchdog_stop_backend();
        watchdog_stall.store(1e-9 * static_cast<double>(stalled));
        watchdog_tripped.store(true);
        backend_mutex.unlock();
        events.printf("robot: watchdog stop stalled=%.3f\n", 1e-9 * static_cast<double>(stalled));
      }
    });
  }
  void stop_watchdog() noexcept {
    if (!watchdog_thread.joinable()) return;
    {
      std::lock_guard<std::mutex> lk(watchdog_mutex);
      watchdog_quit = true;
    }
    watchdog_cv.notify_all();
    watchdog_thread.join();
  }
  ~Impl() {
    stop_watchdog();
    stop_sync_thread();
    if (depth) depth->stop();
    if (kinect) kinect->stop();
  }

  Impl(const RobotStationParams& params, int fd)
      : p(params),
        events(fd),
        scene(sim::load_scene(p.scene)),
        rc(model::robot_config_from(p.robot)),
        model(model::load_urdf_file(rc.urdf, rc.chain)),
        layout(skin::load_layout_checked(p.layout)),
        aid_params(with_station_ssm(aid::load_aid_params(p.aid), p)),
        gate(p.validity),
        ramp(p.validity.stop_ramp, 6),
        sync(p.validity.clock_sync),
        participant(static_cast<std::uint32_t>(p.dds.domain), participant_config(p.dds, "robot"),
                    p.dds.partition),
        commands(participant, topic::kCommand, command_reader_qos(p.validity.max_ttl)),
        joint_states(participant, topic::kJointStates, Qos::feedback()),
        feedback(participant, topic::kAidFeedback, Qos::feedback()),
        skin_readings(participant, topic::kSkin, Qos::feedback()),
        sync_request(participant, topic::kTimeSyncRequest, Qos::feedback(8)),
        sync_reply(participant, topic::kTimeSyncReply, Qos::feedback(8)) {
    sim::SimulationParams sp;
    sp.control_rate = p.control_rate;
    sp.sensor_rate = p.sensor_rate;
    sp.log_rate = p.log_rate;
    sp.duration = p.duration > 0 ? p.duration : 1e7;
    sp.sensors.seed = p.seed;
    sp.sensors.noise = p.noise;
    std::string sensors = p.sensors;
    if (sensors.empty()) sensors = aid_params.inputs.sensors_dir;
    if (sensors.empty()) sensors = resolve_relative(p.robot, "../sensors");
    perception::DepthCameraModel depth_camera;
    if (p.depth_backend.enabled()) {
      // The experiment's fused condition: one depth input per IR / virtual sensor pose.
      layout = skin::with_depth_inputs(layout, p.depth_backend.fov_deg);
      depth_camera = perception::load_camera_model(p.depth_backend.camera);
      if (p.depth_backend.decimate > 1)
        depth_camera = perception::decimated(depth_camera, p.depth_backend.decimate);
    }
    simu = std::make_unique<sim::Simulation>(scene, model, rc, layout, aid_params, sensors, sp);
    if (p.depth_backend.source == "kinect") {
      // The Kinect (or a fakenect recording) feeds the pipeline on its own thread; the arm runs
      // behind arm::AidedRobot (VpBackend) with the depth inputs written over the skin's frame.
      kinect = std::make_unique<KinectDepth>(
          p.depth_backend, perception::load_camera_model(p.depth_backend.camera), scene,
          simu->geometry().scene_bounds(), model, layout, sensors, participant, clock, events);
    } else if (p.depth_backend.enabled()) {
      const DepthBackendParams& d = p.depth_backend;
      sim::DepthParams dp;
      dp.camera = perception::load_camera_model(d.camera);
      dp.mount.scene_camera = d.scene_camera;
      dp.resolution = d.resolution;
      dp.leaf = d.leaf;
      dp.padding = d.padding;
      dp.decimate = d.decimate;
      dp.rate = d.rate;
      dp.noise = d.noise;
      try {
        simu->enable_depth(dp);
      } catch (const ConfigError& e) {
        throw ConfigError(d.loc, std::string("depth: ") + e.what());
      }
      if (d.publish_rate > 0)
        depth = std::make_unique<DepthPublisher>(d, depth_camera, scene, simu->geometry(), model,
                                                 participant, clock, events, p.seed + 101);
    }
    if (!p.weights.empty()) simu->aid().set_weights(aid::load_weight_set(p.weights));
    Eigen::VectorXd q0 = Eigen::VectorXd::Zero(model.nq());
    if (!p.q0.empty()) {
      if (static_cast<int>(p.q0.size()) != model.nq())
        throw ConfigError(SourceLoc{p.robot, 0, 0}, "q0 must have " + std::to_string(model.nq()) +
                                                        " entries, got " +
                                                        std::to_string(p.q0.size()));
      for (int i = 0; i < model.nq(); ++i) q0[i] = p.q0[static_cast<std::size_t>(i)];
    }
    simu->reset(q0, p.seed);
    if (p.skin_backend.hardware() || p.arm != "simulated" || kinect)
      vp = std::make_unique<VpBackend>(p, layout, model, rc, *simu, sensors, q0, kinect.get());
    envelope = std::make_unique<EnvelopeStage>(static_cast<std::size_t>(model.nq()));
    if (vp)
      vp->aided->set_output_stage(envelope.get());
    else
      simu->set_output_stage(envelope.get());
    if (p.validity.delay_injection.enabled) {
      DelayInjectionParams di = p.validity.delay_injection;
      di.dt = 1.0 / p.control_rate;  // the delay process steps once per control tick
      injector = std::make_unique<CommandDelayInjector>(di);
    }

    joint_names = model.dof_names();
    for (auto& n : joint_names) joint_name_ptrs.push_back(n.data());
    js_pos.assign(joint_names.size(), 0.0);
    js_vel.assign(joint_names.size(), 0.0);
    js.header.frame_id = const_cast<char*>("base");
    js.name._buffer = joint_name_ptrs.data();
    js.name._length = js.name._maximum = static_cast<std::uint32_t>(joint_name_ptrs.size());
    js.position._buffer = js_pos.data();
    js.position._length = js.position._maximum = static_cast<std::uint32_t>(js_pos.size());
    js.velocity._buffer = js_vel.data();
    js.velocity._length = js.velocity._maximum = static_cast<std::uint32_t>(js_vel.size());
    fb.header.frame_id = const_cast<char*>("ee");
    // Skin readings point straight into the simulation's buffers (sized at construction).
    skin_msg.header.frame_id = const_cast<char*>("base");
    skin_msg.taxels._buffer = const_cast<double*>(taxels().data());
    skin_msg.taxels._length = skin_msg.taxels._maximum =
        static_cast<std::uint32_t>(taxels().size());
    skin_msg.proximity._buffer = const_cast<double*>(proximity().data());
    skin_msg.proximity._length = skin_msg.proximity._maximum =
        static_cast<std::uint32_t>(proximity().size());

    if (!p.log.empty()) {
      std::vector<LogColumn> cols = simu->log_columns();
      for (const char* c :
           {"cmd:seq_mod", "cmd:vx", "cmd:vy", "cmd:vz", "cmd:wx", "cmd:wy", "cmd:wz"})
        cols.push_back({c, c[4] == 'v' ? "m/s" : (c[4] == 'w' ? "rad/s" : "1")});
      cols.push_back({"gate:in_force", "1"});
      cols.push_back({"gate:verdict", "1"});
      cols.push_back({"gate:accepted", "1"});
      cols.push_back({"gate:dropped", "1"});
      cols.push_back({"cmd:age", "s"});
      cols.push_back({"clock:offset", "s"});
      cols.push_back({"clock:one_way", "s"});
      cols.push_back({"qdot_cmd_norm", "rad/s"});
      cols.push_back({"qdot_out_norm", "rad/s"});
      cols.push_back({"limit_scale", "1"});
      cols.push_back({"at_rest", "1"});
      row.assign(cols.size(), 0.0);
      log = std::make_unique<RunLogWriter>(
          p.log, cols,
          std::vector<std::pair<std::string, std::string>>{
              {"produced_by", "skinaid robot"},
              {"scene", scene.name},
              {"robot", model.name()},
              {"layout", layout.name},
              {"domain", std::to_string(p.dds.domain)},
              {"control_rate", std::to_string(p.control_rate) + " Hz"},
              {"twist",
               "columns twist:* are the velocity sent through the aid (after the "
               "command gate and stop ramp); cmd:* the command received"}});
    }
  }

  // Apply a requested injected fault (control thread, start of a tick) and end a timed one.
  void injected_faults(double now, double t_rel) noexcept {
    HardwareSkinRig* hw = vp ? vp->hardware.get() : nullptr;
    if (fault_active != InjectedFault::kNone && now >= fault_until) {
      if (fault_active == InjectedFault::kBoardSilent && hw && hw->emulator)
        hw->emulator->set_silent(false);
      if (fault_active == InjectedFault::kSerialGarbage && hw && hw->emulator)
        hw->emulator->set_garbage(false);
      if (fault_active == InjectedFault::kSi1143Nak && hw && hw->bench)
        hw->bench->inject_nack(false);
      events.printf("robot: inject end fault=%s t=%.3f\n", to_string(fault_active), t_rel);
      fault_active = InjectedFault::kNone;
    }
    const auto f = static_cast<InjectedFault>(fault_request.exchange(0));
    if (f == InjectedFault::kNone) return;
    const double secs = fault_seconds.load();
    bool ok = true;
    switch (f) {
      case InjectedFault::kNone:
        break;
      case InjectedFault::kLoopStall:
        events.printf("robot: inject fault=%s seconds=%.3f t=%.3f\n", to_string(f), secs, t_rel);
        {
          // The injected fault itself: this tick blocks (the watchdog has to notice).
          timespec ts{static_cast<time_t>(secs),
                      static_cast<long>((secs - std::floor(secs)) * 1e9)};
          while (clock_nanosleep(CLOCK_MONOTONIC, 0, &ts, &ts) == EINTR) {
          }
        }
        return;
      case InjectedFault::kOverruns:
        overrun_ticks = std::max(1L, std::lround(secs * p.control_rate));
        break;
      case InjectedFault::kBoardSilent:
      case InjectedFault::kSerialGarbage:
        ok = hw != nullptr && hw->emulator != nullptr;
        if (ok && f == InjectedFault::kBoardSilent) hw->emulator->set_silent(true);
        if (ok && f == InjectedFault::kSerialGarbage) hw->emulator->set_garbage(true);
        break;
      case InjectedFault::kSi1143Nak:
        ok = hw != nullptr && hw->bench != nullptr;
        if (ok) hw->bench->inject_nack(true);
        break;
    }
    if (!ok) {
      events.printf("robot: inject fault=%s unsupported t=%.3f\n", to_string(f), t_rel);
      return;
    }
    if (f != InjectedFault::kOverruns) {
      fault_active = f;
      fault_until = now + secs;
    }
    events.printf("robot: inject fault=%s seconds=%.3f t=%.3f\n", to_string(f), secs, t_rel);
  }
  // An injected overrun: the tick busy-waits until three periods after its start (so that it
  // starts the next one more than a period late).
  void injected_slow_tick(std::int64_t tick_start_ns) noexcept {
    if (overrun_ticks <= 0) return;
    --overrun_ticks;
    const auto until = tick_start_ns + static_cast<std::int64_t>(3e9 / p.control_rate);
    while (mono_ns() < until) {
    }
  }

  double rest_bound() const noexcept {
    return p.validity.max_ttl + ramp.stop_time_bound() + 2.0 / p.control_rate;
  }
};

RobotStation::RobotStation(const RobotStationParams& params, int event_fd)
    : impl_(std::make_unique<Impl>(params, event_fd)) {}

RobotStation::~RobotStation() = default;

double RobotStation::rest_time_bound() const noexcept {
  return impl_->rest_bound();
}

void RobotStation::set_tick_hook(RobotTickHook hook, void* user) noexcept {
  impl_->hook = hook;
  impl_->hook_user = user;
}

const char* to_string(InjectedFault fault) noexcept {
  switch (fault) {
    case InjectedFault::kNone:
      return "none";
    case InjectedFault::kLoopStall:
      return "loop_stall";
    case InjectedFault::kOverruns:
      return "overruns";
    case InjectedFault::kBoardSilent:
      return "board_silent";
    case InjectedFault::kSerialGarbage:
      return "serial_garbage";
    case InjectedFault::kSi1143Nak:
      return "si1143_nak";
  }
  return "unknown";
}

bool parse_injected_fault(const std::string& name, InjectedFault& out) noexcept {
  for (int i = 1; i <= static_cast<int>(InjectedFault::kSi1143Nak); ++i) {
    const auto f = static_cast<InjectedFault>(i);
    if (name == to_string(f)) {
      out = f;
      return true;
    }
  }
  return false;
}

void RobotStation::inject_fault(InjectedFault fault, double seconds) noexcept {
  impl_->fault_seconds.store(std::isfinite(seconds) ? std::max(0.0, seconds) : 0.0);
  impl_->fault_request.store(static_cast<int>(fault));
}

RobotSummary RobotStation::run(const std::atomic<bool>& stop) {
  Impl& s = *impl_;
  RobotSummary sum;
  const double dt = 1.0 / s.p.control_rate;
  const long fb_every = std::max(1L, std::lround(s.p.control_rate / s.p.feedback_rate));
  const long log_every = std::max(1L, std::lround(s.p.control_rate / s.p.log_rate));
  // skin readings at skin_rate, on feedback ticks
  const long skin_every =
      fb_every * std::max(1L, std::lround(s.p.feedback_rate / std::max(s.p.skin_rate, 1e-3)));
  const double sync_period = 1.0 / s.p.sync_rate;
  const int nq = s.model.nq();
  s.events.printf("robot: ready domain=%d rate=%.0f rest_bound=%.3f\n", s.p.dds.domain,
                  s.p.control_rate, s.rest_bound());

  s.start_sync_thread();
  s.start_watchdog();
  if (s.depth) {
    s.depth->joints().store(s.q());
    s.depth->start();
  }
  if (s.kinect) {
    s.kinect->joints().store(s.q());
    s.kinect->start();
  }
  timespec next;
  clock_gettime(CLOCK_MONOTONIC, &next);
  const double t_start = s.clock.now();
  double next_sync = t_start;
  std::uint64_t sync_id = 0;
  bool was_in_force = false, was_moving = false;
  long consecutive_overruns = 0;
  std::uint64_t session_peer = 0;  // the participant whose session the gate adopted
  SyncResult last_sync_reject = SyncResult::kAccepted;
  bool reinit_armed = false, skin_fault_reported = false;
  // Required depth lost (no frame yet, or stale): reported once per loss, latches the gate.
  bool depth_fault_reported = false, depth_seen = false;
  hw::HardwareSkin::State skin_state = hw::HardwareSkin::State::kRecovering;
  GateReason last_verdict = GateReason::kAccepted;
  GateReason last_drop = GateReason::kAccepted;
  std::uint64_t traced_seq = 0;
  model::Vector6 twist = model::Vector6::Zero();
  double cmd_v[6] = {0, 0, 0, 0, 0, 0};
  std::uint64_t cmd_seq = 0;
  double cmd_age = 0.0;
  ClockEstimate est;
  // One run-log row (loop-safe: the row buffer is sized at construction).
  const auto write_row = [&](double now, bool in_force, bool moving, double qcmd, double qout) {
    const aid::AidResult& res = s.result();
    std::size_t i = 0;
    double* r = s.row.data();
    r[i++] = now - t_start;
    for (int j = 0; j < nq; ++j) r[i++] = s.q()[j];
    for (int j = 0; j < 6; ++j) r[i++] = twist[j];
    for (Eigen::Index j = 0; j < s.taxels().size(); ++j) r[i++] = s.taxels()[j];
    for (Eigen::Index j = 0; j < s.proximity().size(); ++j) r[i++] = s.proximity()[j];
    r[i++] = res.r_max;
    r[i++] = res.assisted ? 1.0 : 0.0;
    r[i++] = s.contact_count();
    i += sim::Simulation::write_clamp_log(res, r + i);  // which clamp acted
    r[i++] = static_cast<double>(cmd_seq % 1000000000ULL);
    for (int j = 0; j < 6; ++j) r[i++] = cmd_v[j];
    r[i++] = in_force ? 1.0 : 0.0;
    r[i++] = static_cast<double>(last_verdict);
    r[i++] = static_cast<double>(s.gate.count(GateReason::kAccepted) +
                                 s.gate.count(GateReason::kAcceptedClamped));
    r[i++] = static_cast<double>(s.gate.rejected());
    r[i++] = cmd_age;
    r[i++] = est.offset;
    r[i++] = est.one_way;
    r[i++] = qcmd;
    r[i++] = qout;
    r[i++] = qcmd > 1e-12 ? qout / qcmd : 1.0;
    r[i++] = moving ? 0.0 : 1.0;
    (void)s.log->write_row(r, i);
  };
  double next_insecure_warning = t_start;  // security.insecure: at start, then every 10 s
  for (long k = 0; !stop.load(std::memory_order_relaxed); ++k) {
    // Injected faults first: an injected stall holds the loop before this tick's stamp.
    {
      const double t_fault = s.clock.now();
      s.injected_faults(t_fault, t_fault - t_start);
    }
    const double now = s.clock.now();
    const std::int64_t tick_ns = Impl::mono_ns();
    s.last_tick_ns.store(tick_ns, std::memory_order_relaxed);
    if (s.p.duration > 0 && now - t_start >= s.p.duration) break;
    // 0. the watchdog stopped the backend while the loop was stalled: a fault (resume needs a
    // fresh enable press), the ramp and envelope start from rest
    if (s.watchdog_tripped.exchange(false)) {
      s.gate.fault();
      s.ramp.reset();
      s.envelope->reset();
      if (s.vp) s.vp->resume_velocity_control();
      ++sum.watchdog_stops;
      s.events.printf("robot: fault reason=watchdog stalled=%.3f t=%.3f\n", s.watchdog_stall.load(),
                      now - t_start);
    }
    if (s.p.dds.insecure_network() && now >= next_insecure_warning) {
      s.events.printf(
          "robot: warning insecure t=%.3f: DDS Security is off beyond loopback (%.300s)\n",
          now - t_start, s.p.dds.non_loopback.c_str());
      next_insecure_warning = now + kInsecureWarningPeriod;
    }
    // 1. clock sync
    if (now >= next_sync) {
      TimeSyncMsg req{};
      req.id = ++sync_id;
      req.t0_ns = static_cast<std::int64_t>(std::llround(now * 1e9));
      s.sync.request_sent(req.id, 1e-9 * static_cast<double>(req.t0_ns));
      (void)s.sync_request.write(req);
      next_sync = now + sync_period;
    }
    SyncSample x;
    while (s.sync_ring.pop(x)) {
      const SyncResult sr = s.sync.add_reply(x.peer, x.id, x.r1, x.o2, x.o3, x.r4, now);
      if (sr != SyncResult::kAccepted && sr != last_sync_reject)  // one line per run of equals
        s.events.printf("robot: sync reject reason=%s id=%llu t=%.3f\n", to_string(sr),
                        static_cast<unsigned long long>(x.id), now - t_start);
      last_sync_reject = sr;
    }
    est = s.sync.estimate(session_peer, now);
    // 2. commands through the gate (held first by the delay injector when it is enabled); a new
    // operator session is adopted only at rest
    s.gate.set_arm_at_rest(!was_moving);
    const auto judge = [&](const TimedCommand& c) {
      const bool had = s.gate.in_force();
      const GateReason v = s.gate.submit(c, now, s.sync.estimate(c.source, now));
      last_verdict = v;
      if (v == GateReason::kNewSession) {
        session_peer = c.source;
        s.events.printf("robot: session id=%u seq=%llu t=%.3f\n", c.session,
                        static_cast<unsigned long long>(c.sequence), now - t_start);
      }
      // Skin re-initialisation (skin.reinit: enable_toggle): after a fault, the operator
      // releases enable (a fresh, in-sequence disabled command: verdict kDisabled, so a
      // replayed or stale sample cannot arm it) and presses it again (an enabled command is
      // accepted): the skin's devices are re-initialised and it recovers (K good samples).
      if (s.hw_skin() != nullptr && s.p.skin_backend.reinit_on_enable &&
          s.hw_skin()->state() == hw::HardwareSkin::State::kFaulted) {
        if (v == GateReason::kDisabled) {
          reinit_armed = true;
        } else if (reinit_armed && accepted(v)) {
          reinit_armed = false;
          const Status rs = s.hw_skin()->reinitialize();
          s.events.printf("robot: skin reinit status=%s t=%.3f\n", to_string(rs), now - t_start);
          if (rs == Status::kOk) skin_fault_reported = false;
        }
      }
      if (accepted(v)) {
        for (int j = 0; j < 6; ++j) cmd_v[j] = c.velocity[static_cast<std::size_t>(j)];
        cmd_seq = c.sequence;
        cmd_age = s.gate.accepted_age();
        if (!had)
          s.events.printf("robot: accepted seq=%llu age=%.4f t=%.3f\n",
                          static_cast<unsigned long long>(c.sequence), cmd_age, now - t_start);
      } else if (v != last_drop) {  // one line per run of equal verdicts (all are counted)
        s.events.printf("robot: drop reason=%s seq=%llu t=%.3f\n", to_string(v),
                        static_cast<unsigned long long>(c.sequence), now - t_start);
      }
      last_drop = accepted(v) ? GateReason::kAccepted : v;
    };
    if (s.injector) (void)s.injector->advance();
    for (int i = 0; i < 64; ++i) {
      bool taken = false;
      SampleMeta meta;
      if (s.commands.take(taken, &meta) != Status::kOk || !taken) break;
      const TimedCommand c = to_timed_command(
          s.commands.sample(), s.command_peers.lookup(s.commands.raw(), meta.publication));
      if (s.injector)
        (void)s.injector->push(c, now);
      else
        judge(c);
    }
    if (s.injector) {
      TimedCommand d;
      while (s.injector->pop(now, d)) judge(d);
    }
    // 3. command in force, else the stop ramp
    const std::uint64_t expired_before = s.gate.count(GateReason::kExpired);
    const TimedCommand* c = s.gate.command_at(now);
    double v[6];
    s.envelope->set_stopping(c == nullptr);
    if (c != nullptr) {
      for (int j = 0; j < 6; ++j) v[j] = c->velocity[static_cast<std::size_t>(j)];
      (void)s.ramp.track(v, 6, now);
    } else {
      (void)s.ramp.velocity_at(now, v, 6);
      if (was_in_force)
        s.events.printf("robot: stop reason=%s t=%.3f\n",
                        s.gate.count(GateReason::kExpired) != expired_before
                            ? to_string(GateReason::kExpired)
                            : to_string(s.gate.stop_reason()),
                        now - t_start);
    }
    was_in_force = c != nullptr;
    for (int j = 0; j < 6; ++j) twist[j] = v[j];
    // The backend under its mutex; a watchdog stop during this tick (taken under the same
    // mutex) skips it: the next tick turns the stop into a fault first.
    std::unique_lock<std::timed_mutex> backend(s.backend_mutex);
    const bool backend_ok = !s.watchdog_tripped.load();
    if (s.vp && backend_ok && s.vp->step(twist, dt, s.model) == Status::kIoError) {
      s.gate.fault();
      s.ramp.reset();  // the backend was zeroed: stop from rest
      s.envelope->reset();
      s.events.printf("robot: fault reason=backend t=%.3f\n", now - t_start);
    }
    if (s.vp && s.vp->depth_overlay) {
      // AidedRobot has already sent zero velocity for this tick (the skin read failed); the
      // fault makes resuming need a fresh enable press once the depth is fresh again.
      const Status ds = s.vp->depth_overlay->depth_status();
      if (ds == Status::kOk) {
        if (depth_fault_reported) s.events.printf("robot: depth fresh t=%.3f\n", now - t_start);
        depth_fault_reported = false;
        depth_seen = true;
      } else if (depth_seen && !depth_fault_reported) {
        s.events.printf("robot: fault reason=depth status=%s t=%.3f\n", to_string(ds),
                        now - t_start);
        depth_fault_reported = true;
        ++sum.depth_faults;
        s.gate.fault();
        s.ramp.reset();  // the backend was zeroed: stop from rest
        s.envelope->reset();
      }
    }
    if (s.hw_skin() != nullptr) {
      const hw::HardwareSkin& sk = *s.hw_skin();
      if (sk.state() == hw::HardwareSkin::State::kFaulted && !skin_fault_reported) {
        const hw::SkinFault& f = sk.fault();
        s.events.printf("robot: skin fault status=%s channel=%d signal=%s t=%.3f\n",
                        to_string(f.status), f.channel, sk.channel_name(f.channel).c_str(),
                        now - t_start);
        skin_fault_reported = true;
        ++sum.skin_faults;
        sum.skin_fault = f.status;
        reinit_armed = false;
        s.gate.fault();  // resuming after the skin recovers needs a fresh enable press
      }
      if (sk.state() == hw::HardwareSkin::State::kRunning &&
          skin_state != hw::HardwareSkin::State::kRunning)
        s.events.printf("robot: skin running t=%.3f\n", now - t_start);
      skin_state = sk.state();
    }
    if (!s.vp && backend_ok)
      (void)s.simu->step(twist, Eigen::Vector3d::Zero(), sim::AidMode::kLearned);
    backend.unlock();
    if (s.depth) s.depth->joints().store(s.q());
    if (s.p.trace_commands && c != nullptr && c->sequence != traced_seq) {
      // the limited velocity has reached the (simulated) arm: time it
      const double t_arm = s.clock.now();
      traced_seq = c->sequence;
      s.events.printf("robot: exec seq=%llu latency=%.6f raw=%.6f\n",
                      static_cast<unsigned long long>(c->sequence),
                      t_arm - (c->send_time + est.offset), t_arm - c->send_time);
    }
    const aid::AidResult& res = s.result();
    const bool moving = s.qdot().cwiseAbs().maxCoeff() > 1e-12;
    if (moving && !was_moving) s.events.printf("robot: moving t=%.3f\n", now - t_start);
    if (!moving && was_moving) s.events.printf("robot: rest t=%.3f\n", now - t_start);
    was_moving = moving;
    sum.collisions += s.new_contacts();
    if (res.assisted) sum.assisted_time += dt;
    if (std::isfinite(res.r_max)) sum.r_max = std::max(sum.r_max, res.r_max);
    const double qcmd = res.qdot_cmd.norm(), qout = s.qdot().norm();
    // 4. feedback, joint states, log
    if (k % fb_every == 0) {
      const dds_time_t stamp = static_cast<dds_time_t>(std::llround(now * 1e9));
      const TimeMsg ts = to_time_msg_ns(stamp);
      for (int j = 0; j < nq; ++j) {
        s.js_pos[static_cast<std::size_t>(j)] = s.q()[j];
        s.js_vel[static_cast<std::size_t>(j)] = s.qdot()[j];
      }
      s.js.header.stamp = ts;
      (void)s.joint_states.write(s.js, stamp);
      AidFeedbackMsg& f = s.fb;
      f.header.stamp = ts;
      f.r_max = std::isfinite(res.r_max) ? res.r_max : 1e9;
      for (int j = 0; j < 3; ++j) f.f_prox[j] = res.force.prox[j];
      f.cue = res.cue.alternation_hz;
      f.collisions = static_cast<std::uint32_t>(std::max(0, sum.collisions));
      f.assisted = res.assisted;
      Status fst = res.stopped ? Status::kNonFinite : Status::kOk;
      if (s.vp) {  // the skin's state: its latched fault, or kNotReady while recovering
        const Status as = s.vp->aided->last_status();
        if (s.hw_skin() != nullptr && s.hw_skin()->state() == hw::HardwareSkin::State::kFaulted)
          fst = s.hw_skin()->fault().status;
        else if (as != Status::kOk && as != Status::kJointLimit)
          fst = as;
      }
      f.status = static_cast<std::uint8_t>(fst);
      f.gate = c != nullptr ? 1 : (s.ramp.running() ? 2 : (s.gate.latched() ? 3 : 0));
      f.last_sequence = cmd_seq;
      f.dropped = static_cast<std::uint32_t>(s.gate.rejected());
      f.speed = qout;
      f.task_time = now - t_start;
      f.cmd_age = cmd_age;
      f.clock_offset = est.offset;
      f.one_way_delay = est.one_way;
      f.clock_valid = est.valid;
      f.at_rest = !moving;
      f.session = s.gate.has_session() ? s.gate.session() : 0u;
      (void)s.feedback.write(f, stamp);
      if (k % skin_every == 0) {
        s.skin_msg.header.stamp = ts;
        (void)s.skin_readings.write(s.skin_msg, stamp);
      }
    }
    if (s.log && k % log_every == 0) write_row(now, c != nullptr, moving, qcmd, qout);
    if (s.hook != nullptr) {
      RobotTick info;
      info.tick = k;
      info.t = now - t_start;
      info.in_force = c != nullptr;
      info.moving = moving;
      info.r_max = res.r_max;
      info.feedback = k % fb_every == 0;
      info.overruns = sum.overruns;
      s.hook(info, s.hook_user);
    }
    ++sum.ticks;
    s.injected_slow_tick(tick_ns);
    // pace
    next.tv_nsec += static_cast<long>(dt * 1e9);
    while (next.tv_nsec >= 1000000000L) {
      next.tv_nsec -= 1000000000L;
      ++next.tv_sec;
    }
    timespec now_ts;
    clock_gettime(CLOCK_MONOTONIC, &now_ts);
    const double late = static_cast<double>(now_ts.tv_sec - next.tv_sec) +
                        1e-9 * static_cast<double>(now_ts.tv_nsec - next.tv_nsec);
    if (late > dt) {
      ++sum.overruns;
      next = now_ts;  // do not try to catch up with a burst of ticks
      if (++consecutive_overruns >= s.p.max_overruns) {
        // A loop that keeps missing its deadline cannot promise the stop bound: stop the arm.
        s.gate.fault();
        ++sum.overrun_stops;
        s.events.printf("robot: fault reason=overruns count=%ld t=%.3f\n", consecutive_overruns,
                        now - t_start);
        consecutive_overruns = 0;
      }
    } else {
      consecutive_overruns = 0;
      while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr) == EINTR &&
             !stop.load(std::memory_order_relaxed)) {
      }
    }
  }
  s.gate.stop();
  s.stop_watchdog();
  s.stop_sync_thread();
  if (s.depth) s.depth->stop();
  if (s.kinect) s.kinect->stop();
  if (s.log) {
    const double now = s.clock.now();
    write_row(now, false, s.qdot().cwiseAbs().maxCoeff() > 1e-12, s.result().qdot_cmd.norm(),
              s.qdot().norm());
    (void)s.log->flush();
  }
  sum.duration = s.clock.now() - t_start;
  sum.accepted = s.gate.count(GateReason::kAccepted) + s.gate.count(GateReason::kAcceptedClamped);
  sum.dropped = s.gate.rejected();
  sum.stale = s.gate.count(GateReason::kStale);
  sum.duplicate = s.gate.count(GateReason::kDuplicate);
  sum.reordered = s.gate.count(GateReason::kReordered);
  sum.non_finite = s.gate.count(GateReason::kNonFinite);
  sum.expired = s.gate.count(GateReason::kExpired);
  s.events.printf(
      "robot: summary ticks=%ld overruns=%ld accepted=%llu dropped=%llu stale=%llu "
      "duplicate=%llu reordered=%llu non_finite=%llu expired=%llu collisions=%d assisted=%.2f "
      "r_max=%.3f skin_faults=%d skin_fault=%s watchdog_stops=%d overrun_stops=%d "
      "depth_faults=%d\n",
      sum.ticks, sum.overruns, static_cast<unsigned long long>(sum.accepted),
      static_cast<unsigned long long>(sum.dropped), static_cast<unsigned long long>(sum.stale),
      static_cast<unsigned long long>(sum.duplicate),
      static_cast<unsigned long long>(sum.reordered),
      static_cast<unsigned long long>(sum.non_finite), static_cast<unsigned long long>(sum.expired),
      sum.collisions, sum.assisted_time, sum.r_max, sum.skin_faults, to_string(sum.skin_fault),
      sum.watchdog_stops, sum.overrun_stops, sum.depth_faults);
  return sum;
}

}  // namespace skinaid::net
