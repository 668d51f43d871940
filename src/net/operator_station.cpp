// The operator station (include/skinaid/net/stations.hpp).
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <thread>

#include <sys/stat.h>

#include "operator_loop.hpp"
#include "skinaid/aid/params.hpp"
#include "skinaid/core/run_log.hpp"
#include "skinaid/core/yaml.hpp"
#include "skinaid/hw/audio_out.hpp"
#include "skinaid/hw/evdev_input.hpp"
#include "skinaid/hw/keyboard_input.hpp"
#include "skinaid/hw/spacemouse.hpp"
#include "skinaid/model/kinematics.hpp"
#include "skinaid/model/robot_config.hpp"
#include "skinaid/model/urdf_loader.hpp"
#include "skinaid/net/stations.hpp"
#include "skinaid/net/topics.hpp"
#include "station_util.hpp"

namespace skinaid::net {

namespace {

// Device clock of the operator: zero when the session starts (the script's t = 0).
class SessionClock final : public Clock {
 public:
  double now() const noexcept override { return mono_.now() - start_; }
  void start() noexcept { start_ = mono_.now(); }

 private:
  MonotonicClock mono_;
  double start_ = 0.0;
};

std::unique_ptr<hw::InputDevice> make_device(const OperatorStationParams& p, const Clock& clock) {
  if (p.device == "scripted")
    return std::make_unique<hw::ScriptedInput>(p.script, clock, p.end_hold);
  if (p.device == "keyboard")
    return std::make_unique<hw::KeyboardInput>(STDIN_FILENO, hw::KeyboardConfig{}, clock);
  if (p.device == "evdev")
    return std::make_unique<hw::EvdevInput>(p.evdev, hw::EvdevConfig{}, clock);
  if (p.device == "spacemouse")
    return std::make_unique<hw::SpaceMouse>(hw::SpaceMouseConfig{}, clock);
  throw ConfigError(SourceLoc{"<operator>", 0, 0}, "unknown input device '" + p.device + "'");
}

std::int64_t to_ns_i(double s) noexcept {
  return static_cast<std::int64_t>(std::llround(s * 1e9));
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// End-effector pitch feedback (operator_loop.hpp)

namespace {
model::Model load_pitch_model(const std::string& robot_file) {
  const model::RobotConfig rc = model::robot_config_from(robot_file);
  return model::load_urdf_file(rc.urdf, rc.chain);
}
}  // namespace

EePitch::EePitch(const std::string& robot_file)
    : model_(load_pitch_model(robot_file)),
      data_(model_),
      q_(Eigen::VectorXd::Zero(model_.nq())),
      names_(model_.dof_names()),
      index_(static_cast<std::size_t>(model_.nq()), -1) {}

Status EePitch::update(const JointStateMsg& js) noexcept {
  const int nq = model_.nq();
  const std::uint32_t np = js.position._length;
  if (js.name._length == 0) {
    if (np != static_cast<std::uint32_t>(nq)) return Status::kSizeMismatch;
    for (int i = 0; i < nq; ++i) q_[i] = js.position._buffer[i];
  } else {
    const std::uint32_t nn = std::min(js.name._length, np);
    for (int i = 0; i < nq; ++i) {
      const auto iu = static_cast<std::size_t>(i);
      const char* want = names_[iu].c_str();
      int& at = index_[iu];
      // Same order as last time (the usual case): one comparison per dof.
      if (at < 0 || static_cast<std::uint32_t>(at) >= nn || js.name._buffer[at] == nullptr ||
          std::strcmp(js.name._buffer[at], want) != 0) {
        at = -1;
        for (std::uint32_t j = 0; j < nn; ++j)
          if (js.name._buffer[j] != nullptr && std::strcmp(js.name._buffer[j], want) == 0) {
            at = static_cast<int>(j);
            break;
          }
        if (at < 0) return Status::kSizeMismatch;
      }
      q_[i] = js.position._buffer[at];
    }
  }
  if (!q_.allFinite()) return Status::kNonFinite;
  const Status st = model::forward_kinematics(model_, data_, q_);
  if (!ok(st)) return st;
  R_ = data_.bMl[static_cast<std::size_t>(model_.tip())].linear();
  valid_ = true;
  return Status::kOk;
}

Status EePitch::latch() noexcept {
  if (!valid_) return Status::kNotReady;
  R_ref_ = R_;
  latched_ = true;
  return Status::kOk;
}

double EePitch::relative() const noexcept {
  if (!latched_) return 0.0;
  const Eigen::Vector3d x = R_ref_.transpose() * R_.col(0);
  return std::atan2(-x.z(), std::hypot(x.x(), x.y()));
}

double EePitch::absolute() const noexcept {
  const Eigen::Vector3d x = R_.col(0);
  return std::atan2(-x.z(), std::hypot(x.x(), x.y()));
}

std::string read_operator_robot(const std::string& station_file) {
  if (station_file.empty()) return {};
  const YAML::Node root = load_yaml_file(station_file);
  if (!root.IsMap() || !root["robot"]) return {};
  Diagnostics diag;
  YamlReader r(station_file, diag);
  std::string robot;
  if (r.read(root, "robot", "robot", robot) && robot.empty())
    r.error(root["robot"], "robot", "robot must name a robot configuration (calib/robots/*.yaml)");
  diag.throw_if_any("invalid operator station " + station_file);
  robot = resolve_relative(station_file, robot);
  struct stat st {};
  if (::stat(robot.c_str(), &st) != 0)
    throw ConfigError(r.loc(root["robot"]),
                      "robot: cannot open '" + robot + "' (expected a robot configuration)");
  return robot;
}

// ---------------------------------------------------------------------------------------------
// The operator's tick (operator_loop.hpp)

namespace {
Qos command_qos(const OperatorStationParams& p) {
  // Offered deadline 4 command periods (the robot requests max(1 s, max_ttl)).
  return Qos::command(p.ttl, std::min(1.0, 4.0 / p.rate));
}
}  // namespace

OperatorLoop::OperatorLoop(const OperatorStationParams& p, const Participant& participant,
                           hw::InputDevice& device, const hw::HybridMapping& mapping,
                           EePitch* pitch, hw::AlsaAudioOut* alsa, hw::WavAudioOut* wav,
                           RunLogWriter* log, int status_fd)
    : p_(p),
      device_(device),
      mapping_(mapping),
      pitch_(pitch),
      alsa_(alsa),
      wav_(wav),
      log_(log),
      status_fd_(status_fd),
      commands_(participant, topic::kCommand, command_qos(p)),
      cmd_vel_(participant, topic::kCmdVel, command_qos(p)),
      feedback_(participant, topic::kAidFeedback, Qos::feedback()),
      frame_id_(p.frame_id) {
  if (pitch_ != nullptr)
    joint_states_ = std::make_unique<TypedReader<JointStateMsg>>(participant, topic::kJointStates,
                                                                 Qos::feedback());
  // Sequence numbers count from 1 in each session; the session id tells the robot that a new
  // operator (a restart, or one whose clock stepped) starts a new window. Random and nonzero,
  // so that two operator starts practically never share one.
  seq_base_ = 1;
  std::random_device rd;
  std::uint32_t session = 0;
  while (session == 0) session = static_cast<std::uint32_t>(rd());
  cmd_.session = session;
  cmd_.command.header.frame_id = frame_id_.data();
  // The configuration limits ttl to what uint32 nanoseconds hold; saturate all the same.
  cmd_.ttl_ns = static_cast<std::uint32_t>(
      std::min(std::llround(p.ttl * 1e9), static_cast<long long>(UINT32_MAX)));
  tw_.header.frame_id = frame_id_.data();
}

std::vector<LogColumn> OperatorLoop::log_columns() {
  return {
      {"t", "s"},           {"seq_mod", "1"},      {"twist:vx", "m/s"},   {"twist:vy", "m/s"},
      {"twist:vz", "m/s"},  {"twist:wx", "rad/s"}, {"twist:wy", "rad/s"}, {"twist:wz", "rad/s"},
      {"enable", "1"},      {"r_max", "1"},        {"force:x", "N"},      {"force:y", "N"},
      {"force:z", "N"},     {"feedback_age", "s"}, {"collisions", "1"},   {"robot_at_rest", "1"},
      {"pitch_dev", "rad"}, {"pitch_ee", "rad"}};
}

Status OperatorLoop::tick(double now, double t, std::uint64_t k) noexcept {
  // 1. Aid feedback (newest wins).
  for (int i = 0; i < 16; ++i) {
    bool taken = false;
    if (feedback_.take(taken) != Status::kOk || !taken) break;
    const AidFeedbackMsg& f = feedback_.sample();
    r_max_ = f.r_max;
    counters_.r_max = std::max(counters_.r_max, r_max_);
    collisions_ = f.collisions;
    assisted_ = f.assisted;
    robot_rest_ = f.at_rest;
    if (f.session == cmd_.session) announced_ = true;
    task_time_ = f.task_time;
    one_way_ = f.one_way_delay;
    // robot stamp converted to the operator clock with the robot's offset estimate
    fb_age_ = now - (from_time_msg(f.header.stamp) - (f.clock_valid ? f.clock_offset : 0.0));
    have_fb_ = true;
    ++counters_.feedback;
  }
  // 2. Joint states -> end-effector pose (the newest that the model accepts).
  if (joint_states_) {
    for (int i = 0; i < 16; ++i) {
      bool taken = false;
      if (joint_states_->take(taken) != Status::kOk || !taken) break;
      if (ok(pitch_->update(joint_states_->sample()))) {
        js_time_ = now;
        ++counters_.joint_states;
      }
    }
  }
  const bool pose_fresh =
      pitch_ != nullptr && pitch_->valid() && now - js_time_ <= kJointStateTimeout;
  // 3. Audio cue: r_max as received; a collision pulse per new collision the robot counted.
  const bool new_collision = collisions_ > cue_collisions_;
  cue_collisions_ = collisions_;
  if (alsa_) alsa_->update(have_fb_ ? r_max_ : 0.0, new_collision);
  if (wav_) {
    wav_->update(have_fb_ ? r_max_ : 0.0, new_collision);
    (void)wav_->advance_to(t);
  }
  // 4. Input -> hybrid mapping (HybridMapping::step, split so that the pitch reference is
  // latched in the tick where enable is pressed, the tick the device latches its origin).
  const Status ps = device_.poll(sample_);
  Status st = ps;
  double pitch_ee = 0.0;
  if (ok(ps)) {
    if (pitch_ != nullptr) {
      if (!sample_.enable)
        pitch_->unlatch();
      else if ((!prev_enable_ || !pitch_->latched()) && pose_fresh)
        (void)pitch_->latch();
      pitch_ee = pitch_->relative();
    }
    prev_enable_ = sample_.enable;
    st = mapping_.map(sample_, t, pitch_ee, r_max_, out_);
    // Matching needs the end-effector pitch: without a fresh pose (no joint states yet, or
    // none for kJointStateTimeout) the pitch rate is held at zero rather than run open loop.
    if (pitch_ != nullptr && mapping_.params().pitch == hw::PitchMode::kMatch &&
        (!pose_fresh || !pitch_->latched()))
      out_.twist[4] = 0.0;
  } else {
    prev_enable_ = false;
    out_.twist.setZero();
    out_.force = aid::HapticForce{};
    out_.active = false;
  }
  if (device_.has_force()) {
    const Eigen::Vector3d F = ok(st) ? out_.force.total : Eigen::Vector3d::Zero();
    const Status fs = device_.set_force(F);
    if (ok(st) && !ok(fs)) st = fs;
  }
  last_pitch_ee_ = pitch_ != nullptr && pose_fresh && pitch_->latched() ? pitch_ee : std::nan("");
  if (st == Status::kIoError && p_.device == "scripted") script_end_ = true;
  // 5. Build and publish the command.
  cmd_.sequence_number = seq_base_ + k;
  const dds_time_t send_ns = static_cast<dds_time_t>(std::llround(now * 1e9));
  cmd_.send_time = to_time_msg_ns(send_ns);
  cmd_.command.header.stamp = cmd_.send_time;
  cmd_.enable = announced_ && out_.active && !script_end_;
  auto& tw = cmd_.command.twist;
  const bool move = cmd_.enable;
  tw.linear.x = move ? out_.twist[0] : 0.0;
  tw.linear.y = move ? out_.twist[1] : 0.0;
  tw.linear.z = move ? out_.twist[2] : 0.0;
  tw.angular.x = move ? out_.twist[3] : 0.0;
  tw.angular.y = move ? out_.twist[4] : 0.0;
  tw.angular.z = move ? out_.twist[5] : 0.0;
  (void)commands_.write(cmd_, send_ns);
  tw_.header = cmd_.command.header;
  tw_.twist = cmd_.command.twist;
  (void)cmd_vel_.write(tw_, send_ns);
  ++counters_.sent;
  if (cmd_.enable) ++counters_.enabled;
  // 6. Log row.
  if (log_) {
    const double row[18] = {t,
                            static_cast<double>(cmd_.sequence_number % 1000000000ULL),
                            tw.linear.x,
                            tw.linear.y,
                            tw.linear.z,
                            tw.angular.x,
                            tw.angular.y,
                            tw.angular.z,
                            cmd_.enable ? 1.0 : 0.0,
                            r_max_,
                            out_.force.total.x(),
                            out_.force.total.y(),
                            out_.force.total.z(),
                            have_fb_ ? fb_age_ : std::nan(""),
                            static_cast<double>(collisions_),
                            robot_rest_ ? 1.0 : 0.0,
                            sample_.pitch,
                            last_pitch_ee_};
    (void)log_->write_row(row, 18);
  }
  // 7. Status line (4 Hz).
  if (now - last_status_ >= 0.25) {
    last_status_ = now;
    char pitch[32];
    if (std::isnan(last_pitch_ee_))
      std::snprintf(pitch, sizeof pitch, "   --   ");
    else
      std::snprintf(pitch, sizeof pitch, "%+6.1f deg",  // rounded first: no "-0.0"
                    std::round(last_pitch_ee_ * 1800.0 / M_PI) / 10.0 + 0.0);
    const int n = std::snprintf(
        line_, sizeof line_,
        "\r r_max %5.2f | assist %s | collisions %u | task %6.1f s | link %s %5.0f ms "
        "(one-way %4.0f ms) | pitch %s | %s   ",
        r_max_, assisted_ ? "ON " : "off", collisions_, task_time_,
        !have_fb_ ? "--" : (fb_age_ < 0.1 ? "good" : (fb_age_ < 0.3 ? "fair" : "poor")),
        1e3 * fb_age_, 1e3 * one_way_, pitch, cmd_.enable ? "ENABLED" : "disabled");
    if (n > 0 && status_fd_ >= 0)
      (void)!::write(status_fd_, line_, std::min<std::size_t>(sizeof line_ - 1, n));
  }
  return st;
}

struct OperatorStation::Impl {
  OperatorStationParams p;
  EventSink events;
  StationClock clock;
  SessionClock session;
  std::unique_ptr<hw::InputDevice> device;
  std::unique_ptr<hw::RecordingInput> recording;  // input.record: wraps device
  hw::HybridMapping mapping;
  Participant participant;
  TypedReader<TimeSyncMsg> sync_request;
  TypedWriter<TimeSyncMsg> sync_reply;
  std::unique_ptr<RunLogWriter> log;
  std::string robot_file;          // `robot:` of the station file ("" = no pitch feedback)
  std::unique_ptr<EePitch> pitch;  // end-effector pitch from joint states
  // The audio cue (audio: in the station file), off unless configured.
  std::unique_ptr<hw::AlsaAudioOut> alsa;
  std::unique_ptr<hw::WavAudioOut> wav;
  void make_audio() {
    if (p.audio_device.empty() && p.audio_wav.empty()) return;
    const aid::AudioParams ap = aid::load_aid_params(p.aid).audio;
    if (!p.audio_device.empty()) {
      hw::AlsaAudioConfig ac;
      ac.device = p.audio_device;
      alsa = std::make_unique<hw::AlsaAudioOut>(ap, ac);
    } else {
      wav = std::make_unique<hw::WavAudioOut>(ap, p.audio_max_seconds);
    }
  }

  Impl(const OperatorStationParams& params, int fd)
      : p(params),
        events(fd),
        device(make_device(p, session)),
        recording(p.record.empty() ? nullptr
                                   : std::make_unique<hw::RecordingInput>(*device, p.record)),
        mapping(p.hybrid, aid::load_aid_params(p.aid).feedback),
        participant(static_cast<std::uint32_t>(p.dds.domain), participant_config(p.dds, "operator"),
                    p.dds.partition),
        sync_request(participant, topic::kTimeSyncRequest, Qos::feedback(8)),
        sync_reply(participant, topic::kTimeSyncReply, Qos::feedback(8)),
        robot_file(read_operator_robot(p.dds.loc.file)) {
    if (!robot_file.empty()) pitch = std::make_unique<EePitch>(robot_file);
    if (!p.log.empty()) {
      log = std::make_unique<RunLogWriter>(
          p.log, OperatorLoop::log_columns(),
          std::vector<std::pair<std::string, std::string>>{
              {"produced_by", "skinaid operator"},
              {"device", device->name()},
              {"domain", std::to_string(p.dds.domain)},
              {"ttl", std::to_string(p.ttl) + " s"},
              {"robot",
               robot_file.empty() ? std::string("none (no pitch feedback)") : robot_file}});
    }
    make_audio();
    loop = std::make_unique<OperatorLoop>(p, participant, recording ? *recording : *device, mapping,
                                          pitch.get(), alsa.get(), wav.get(), log.get(),
                                          p.status_line ? STDERR_FILENO : -1);
  }
  std::unique_ptr<OperatorLoop> loop;

  // Clock-sync requests are answered by a thread woken on their arrival: t1 is the arrival
  // (not the next command tick), t2 the reply.
  std::atomic<std::uint64_t> answered{0};
  std::atomic<bool> sync_stop{false};
  std::unique_ptr<WaitSet> sync_ws;
  std::thread sync_thread;

  void start_sync_thread() {
    sync_ws = std::make_unique<WaitSet>(participant);
    sync_ws->attach(sync_request.raw());
    sync_thread = std::thread([this] {
      while (!sync_stop.load()) {
        if (sync_ws->wait(0.2) != Status::kOk) continue;
        const std::int64_t t1 = to_ns_i(clock.now());
        for (;;) {
          bool taken = false;
          if (sync_request.take(taken) != Status::kOk || !taken) break;
          TimeSyncMsg r = sync_request.sample();
          r.t1_ns = t1;
          r.t2_ns = to_ns_i(clock.now());
          (void)sync_reply.write(r);
          answered.fetch_add(1);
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
  ~Impl() { stop_sync_thread(); }
};

OperatorStation::OperatorStation(const OperatorStationParams& params, int event_fd)
    : impl_(std::make_unique<Impl>(params, event_fd)) {}

OperatorStation::~OperatorStation() = default;

OperatorSummary OperatorStation::run(const std::atomic<bool>& stop) {
  Impl& s = *impl_;
  OperatorSummary sum;
  s.events.printf("operator: ready domain=%d device=%s rate=%.0f ttl=%.3f\n", s.p.dds.domain,
                  s.device->name(), s.p.rate, s.p.ttl);
  s.start_sync_thread();
  // Wait (bounded) for the robot: its clock-sync requests and a matched command reader.
  if (s.p.wait_for_robot) {
    WaitSet ws(s.participant);
    ws.attach(s.loop->feedback().raw());
    const double t0 = s.clock.now();
    while (!stop.load() && !(s.answered.load() > 0 && s.loop->commands().matched_readers() > 0)) {
      if (s.clock.now() - t0 > s.p.robot_timeout) {
        s.stop_sync_thread();
        throw std::runtime_error("operator: no robot station on DDS domain " +
                                 std::to_string(s.p.dds.domain) + " within " +
                                 std::to_string(s.p.robot_timeout) + " s");
      }
      (void)ws.wait(0.1);  // bounded re-check period (feedback also wakes it)
    }
    s.events.printf("operator: robot found\n");
  }
  s.session.start();
  if (s.pitch)
    s.events.printf("operator: pitch feedback robot=%s mode=%s\n", s.robot_file.c_str(),
                    hw::to_string(s.p.hybrid.pitch));
  const double dt = 1.0 / s.p.rate;
  OperatorLoop& loop = *s.loop;
  const double t_start = s.clock.now();
  timespec next;
  clock_gettime(CLOCK_MONOTONIC, &next);
  if (s.alsa) s.alsa->start();
  for (std::uint64_t k = 0; !stop.load(std::memory_order_relaxed); ++k) {
    const double now = s.clock.now();
    if (s.p.duration > 0 && now - t_start >= s.p.duration) break;
    (void)loop.tick(now, s.session.now(), k);
    const bool script_end = loop.script_end();
    if (script_end) {
      s.events.printf("operator: script end t=%.3f\n", now - t_start);
      break;
    }
    next.tv_nsec += static_cast<long>(dt * 1e9);
    while (next.tv_nsec >= 1000000000L) {
      next.tv_nsec -= 1000000000L;
      ++next.tv_sec;
    }
    timespec now_ts;
    clock_gettime(CLOCK_MONOTONIC, &now_ts);
    if (static_cast<double>(now_ts.tv_sec - next.tv_sec) +
            1e-9 * static_cast<double>(now_ts.tv_nsec - next.tv_nsec) >
        dt)
      next = now_ts;
    else
      while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr) == EINTR &&
             !stop.load(std::memory_order_relaxed)) {
      }
  }
  s.stop_sync_thread();
  if (s.alsa) s.alsa->stop();
  if (s.wav) {
    s.wav->write(s.p.audio_wav);
    s.events.printf("operator: wrote audio %s\n", s.p.audio_wav.c_str());
  }
  sum.syncs = s.answered.load();
  sum.sent = loop.counters().sent;
  sum.enabled = loop.counters().enabled;
  sum.feedback = loop.counters().feedback;
  sum.r_max = loop.counters().r_max;
  if (s.p.status_line) (void)!::write(STDERR_FILENO, "\n", 1);
  if (s.log) (void)s.log->flush();
  sum.duration = s.clock.now() - t_start;
  s.events.printf("operator: summary sent=%llu enabled=%llu feedback=%llu syncs=%llu r_max=%.3f\n",
                  static_cast<unsigned long long>(sum.sent),
                  static_cast<unsigned long long>(sum.enabled),
                  static_cast<unsigned long long>(sum.feedback),
                  static_cast<unsigned long long>(sum.syncs), sum.r_max);
  if (s.recording) {
    const Status fs = s.recording->flush();
    s.events.printf("operator: recorded rows=%zu write_errors=%zu status=%s file=%s\n",
                    s.recording->rows(), s.recording->write_errors(), to_string(fs),
                    s.p.record.c_str());
  }
  return sum;
}

}  // namespace skinaid::net
