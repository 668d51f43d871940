// The operator station's tick (src/net/operator_loop.hpp): end-effector pitch feedback for the
// paper's hybrid mode (joint states from a fake robot -> robot model -> pitch_ee -> the pitch
// rate of the command), and a proof that a tick allocates nothing against a remote robot
// process. Domain ids 204 and 205 (this file), 201..203 are test_sensor_encoding's.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#define SKINAID_DEFINE_ALLOC_COUNTER
#define SKINAID_DEFINE_MALLOC_COUNTER  // Cyclone and libjpeg allocate with malloc
#include "support/alloc_counter.hpp"

#include "net/operator_loop.hpp"
#include "skinaid/aid/params.hpp"
#include "skinaid/model/kinematics.hpp"
#include "skinaid/net/station_config.hpp"

extern char** environ;

namespace skinaid::net {
namespace {

const std::string kRobot = std::string(SKINAID_CALIB_DIR) + "/robots/asibot5.yaml";
const std::string kAid = std::string(SKINAID_CALIB_DIR) + "/aid/paper-exp1.yaml";

// Scripted handle: rows every 20 ms; enable held except during [release_from, release_to),
// handle pitch `pitch` [rad], no displacement.
std::vector<hw::InputSample> script(double pitch, double release_from, double release_to,
                                    double end) {
  std::vector<hw::InputSample> rows;
  for (int i = 0; i * 0.02 <= end; ++i) {
    hw::InputSample s;
    s.t = i * 0.02;
    s.pitch = pitch;
    s.enable = !(s.t >= release_from && s.t < release_to);
    rows.push_back(s);
  }
  return rows;
}

OperatorStationParams operator_params(int domain) {
  OperatorStationParams p;
  p.dds.domain = domain;
  p.device = "scripted";
  p.aid = kAid;
  p.hybrid.pitch = hw::PitchMode::kMatch;
  p.hybrid.k_pitch = 4.0;
  p.hybrid.max_pitch_rate = 1.0;
  p.rate = 50.0;
  p.ttl = 0.25;
  p.status_line = false;
  return p;
}

// The pitch change that a rotation dq of dof `dof` gives, from the joint axis alone: for an
// axis parallel to the tip's y axis, a rotation dq about it pitches the tip by
// dq * (axis . y_tip) (the oracle does not use EePitch's formula).
double pitch_of_dof_rotation(const model::Model& m, const Eigen::VectorXd& q, int dof, double dq,
                             bool& parallel) {
  model::Data d(m);
  EXPECT_EQ(model::forward_kinematics(m, d, q), Status::kOk);
  const Eigen::Vector3d y_tip = d.bMl[static_cast<std::size_t>(m.tip())].linear().col(1);
  const double c = d.axis_b.col(dof).dot(y_tip);
  parallel = std::abs(std::abs(c) - 1.0) < 1e-9;
  return dq * c;
}

JointStateMsg joint_state(std::vector<char*>& names, std::vector<double>& q) {
  JointStateMsg js{};
  js.name._buffer = names.data();
  js.name._length = js.name._maximum = static_cast<std::uint32_t>(names.size());
  js.position._buffer = q.data();
  js.position._length = js.position._maximum = static_cast<std::uint32_t>(q.size());
  return js;
}

TEST(OperatorLoop, PitchFeedbackMatchesTheStylusPitchThroughTheRobotModel) {
  const OperatorStationParams p = operator_params(204);
  SimClock device_clock;
  hw::ScriptedInput device(script(0.2, 10.0, 11.0, 30.0), device_clock, 0.0);
  const hw::HybridMapping mapping(p.hybrid, aid::load_aid_params(p.aid).feedback);
  EePitch pitch(kRobot);
  Participant op(204, loopback_config_xml());
  OperatorLoop loop(p, op, device, mapping, &pitch, nullptr, nullptr, nullptr, -1);

  // The fake robot in this process (a second participant): joint states, model dof names
  // in reversed order (matched by name).
  Participant robot(204, loopback_config_xml());
  TypedWriter<JointStateMsg> js_writer(robot, topic::kJointStates, Qos::feedback());
  const model::Model& m = pitch.model();
  std::vector<std::string> names = m.dof_names();
  std::vector<char*> name_ptrs;
  for (auto it = names.rbegin(); it != names.rend(); ++it) name_ptrs.push_back(it->data());
  std::vector<double> q_msg(names.size(), 0.0);  // reversed order
  auto publish = [&](const Eigen::VectorXd& q) {
    for (int i = 0; i < m.nq(); ++i) q_msg[names.size() - 1 - static_cast<std::size_t>(i)] = q[i];
    JointStateMsg js = joint_state(name_ptrs, q_msg);
    ASSERT_EQ(js_writer.write(js), Status::kOk);
  };
  for (int i = 0; i < 300 && js_writer.matched_readers() < 1; ++i) {
    WaitSet ws(robot);
    (void)ws.wait(0.01);
  }
  ASSERT_GE(js_writer.matched_readers(), 1);
  // The robot's feedback names the operator's session (else the operator holds enable
  // released, announcing it): one sample, in the loop's reader before the first tick.
  TypedWriter<AidFeedbackMsg> fb_writer(robot, topic::kAidFeedback, Qos::feedback());
  for (int i = 0; i < 300 && fb_writer.matched_readers() < 1; ++i) {
    WaitSet ws(robot);
    (void)ws.wait(0.01);
  }
  ASSERT_GE(fb_writer.matched_readers(), 1);
  AidFeedbackMsg fb{};
  fb.header.frame_id = const_cast<char*>("ee");
  fb.session = loop.last_command().session;
  fb.at_rest = true;
  ASSERT_EQ(fb_writer.write(fb), Status::kOk);
  {
    WaitSet ws(op);
    ws.attach(loop.feedback().raw());
    for (int i = 0; i < 300 && loop.feedback().raw().available() < 1; ++i) (void)ws.wait(0.01);
  }
  ASSERT_GE(loop.feedback().raw().available(), 1);

  double now = 1000.0, t = 0.0;
  std::uint64_t k = 0;
  auto tick = [&] {
    device_clock.advance(0.02);
    t += 0.02;
    now += 0.02;
    return loop.tick(now, t, k++);
  };

  // No joint state yet: enabled, but the pitch rate is held at zero (nothing to match).
  ASSERT_EQ(tick(), Status::kOk);
  EXPECT_TRUE(loop.last_command().enable);
  EXPECT_EQ(loop.last_command().command.twist.angular.y, 0.0);
  EXPECT_TRUE(std::isnan(loop.last_pitch_ee()));

  // A dof whose axis is parallel to the tip's y axis at q0 (a pitch joint of the arm).
  // Pose: the approach axis (tip x) horizontal, the tip's z axis vertical (shoulder, elbow and
  // wrist pitch add up to pi/2), as when reaching into a shelf.
  Eigen::VectorXd q0 = Eigen::VectorXd::Zero(m.nq());
  q0[1] = 0.5;
  q0[2] = 0.6;
  q0[3] = M_PI / 2 - 1.1;
  int pitch_dof = -1;
  double dpitch = 0.0;
  for (int j = 1; j < m.nq() && pitch_dof < 0; ++j) {
    bool parallel = false;
    dpitch = pitch_of_dof_rotation(m, q0, j, 0.1, parallel);
    if (parallel) pitch_dof = j;
  }
  ASSERT_GE(pitch_dof, 0) << "no dof parallel to the tip's y axis in " << kRobot;

  // First joint state while enabled: the reference is latched, pitch_ee = 0, wy = k * 0.2.
  publish(q0);
  for (int i = 0; i < 50 && loop.counters().joint_states == 0; ++i) ASSERT_EQ(tick(), Status::kOk);
  ASSERT_EQ(loop.counters().joint_states, 1u);
  EXPECT_NEAR(loop.last_pitch_ee(), 0.0, 1e-12);
  EXPECT_NEAR(loop.last_command().command.twist.angular.y, 4.0 * 0.2, 1e-9);

  // The arm pitched by dpitch: wy = k (0.2 - dpitch).
  Eigen::VectorXd q1 = q0;
  q1[pitch_dof] += 0.1;
  publish(q1);
  for (int i = 0; i < 50 && loop.counters().joint_states == 1; ++i) ASSERT_EQ(tick(), Status::kOk);
  ASSERT_EQ(loop.counters().joint_states, 2u);
  EXPECT_NEAR(std::abs(dpitch), 0.1, 1e-12);
  EXPECT_NEAR(loop.last_pitch_ee(), dpitch, 1e-9);
  EXPECT_NEAR(loop.last_command().command.twist.angular.y, 4.0 * (0.2 - dpitch), 1e-9);

  // Base yaw (dof 0, vertical axis = the tip's z axis in this pose) does not change the pitch.
  Eigen::VectorXd q2 = q1;
  q2[0] += 0.5;
  publish(q2);
  for (int i = 0; i < 50 && loop.counters().joint_states == 2; ++i) ASSERT_EQ(tick(), Status::kOk);
  ASSERT_EQ(loop.counters().joint_states, 3u);
  EXPECT_NEAR(loop.last_pitch_ee(), dpitch, 1e-9);

  // Joint states stop: after kJointStateTimeout the pitch rate is held at zero.
  while (t < 1.5) ASSERT_EQ(tick(), Status::kOk);
  EXPECT_TRUE(std::isnan(loop.last_pitch_ee()));
  EXPECT_EQ(loop.last_command().command.twist.angular.y, 0.0);

  // Fresh joint states again (same pose): matching resumes against the same reference.
  publish(q2);
  ASSERT_EQ(tick(), Status::kOk);
  EXPECT_NEAR(loop.last_pitch_ee(), dpitch, 1e-9);
  // Release enable and press it again: a new reference at the current pose, pitch_ee = 0.
  while (t < 10.5) {
    publish(q2);
    ASSERT_EQ(tick(), Status::kOk);
  }
  EXPECT_FALSE(loop.last_command().enable);
  while (t < 11.4) {
    publish(q2);
    ASSERT_EQ(tick(), Status::kOk);
  }
  EXPECT_TRUE(loop.last_command().enable);
  EXPECT_NEAR(loop.last_pitch_ee(), 0.0, 1e-12);
  EXPECT_NEAR(loop.last_command().command.twist.angular.y, 0.8, 1e-9);
  // The status line shows it.
  EXPECT_NE(std::string(loop.status_line()).find("pitch   +0.0 deg"), std::string::npos)
      << loop.status_line();
}

TEST(OperatorLoop, JointStatesThatDoNotFitTheModelAreRefused) {
  EePitch pitch(kRobot);
  std::vector<std::string> names = pitch.model().dof_names();
  std::vector<char*> ptrs;
  for (auto& n : names) ptrs.push_back(n.data());
  std::vector<double> q(names.size(), 0.0);
  JointStateMsg js = joint_state(ptrs, q);
  ASSERT_EQ(pitch.update(js), Status::kOk);
  EXPECT_EQ(pitch.latch(), Status::kOk);
  std::string other = "not_a_joint";
  ptrs[1] = other.data();
  EXPECT_EQ(pitch.update(js), Status::kSizeMismatch);
  ptrs[1] = names[1].data();
  q[2] = std::nan("");
  EXPECT_EQ(pitch.update(js), Status::kNonFinite);
  q[2] = 0.0;
  js.name._length = 0;  // unnamed: dof order, count must match
  EXPECT_EQ(pitch.update(js), Status::kOk);
  js.position._length = 2;
  EXPECT_EQ(pitch.update(js), Status::kSizeMismatch);
  EePitch fresh(kRobot);
  EXPECT_EQ(fresh.latch(), Status::kNotReady);
}

TEST(OperatorLoop, RobotKeyOfTheStationFile) {
  const std::string dir = ::testing::TempDir();
  const std::string f = dir + "/op_robot_key.yaml";
  {
    std::ofstream o(f);
    o << "station: operator\nrobot: " << kRobot << "\n";
  }
  EXPECT_EQ(read_operator_robot(f), kRobot);
  {
    std::ofstream o(f);
    o << "station: operator\n";
  }
  EXPECT_EQ(read_operator_robot(f), "");
  {
    std::ofstream o(f);
    o << "station: operator\nrobot: no_such_robot.yaml\n";
  }
  try {
    (void)read_operator_robot(f);
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("op_robot_key.yaml:2"), std::string::npos) << e.what();
  }
}

// ---------------------------------------------------------------------------------------------
// Allocation proof against a remote robot (test_net_fake_robot, another process).

struct Peer {
  pid_t pid = -1;
  int out = -1;
  Peer(int domain, double seconds) {
    int fds[2];
    if (pipe(fds) != 0) return;
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_adddup2(&fa, fds[1], STDOUT_FILENO);
    posix_spawn_file_actions_addclose(&fa, fds[0]);
    const std::string d = std::to_string(domain), s = std::to_string(seconds);
    std::vector<char*> argv = {const_cast<char*>(SKINAID_FAKE_ROBOT), const_cast<char*>(d.c_str()),
                               const_cast<char*>(s.c_str()), const_cast<char*>(kRobot.c_str()),
                               nullptr};
    if (posix_spawn(&pid, SKINAID_FAKE_ROBOT, &fa, nullptr, argv.data(), environ) != 0) pid = -1;
    posix_spawn_file_actions_destroy(&fa);
    close(fds[1]);
    out = fds[0];
  }
  // SIGTERM, wait, and return what it printed.
  std::string finish() {
    if (pid <= 0) return {};
    kill(pid, SIGTERM);
    int status = 0;
    waitpid(pid, &status, 0);
    pid = -1;
    std::string text;
    char buf[256];
    ssize_t n;
    while ((n = read(out, buf, sizeof buf)) > 0) text.append(buf, static_cast<std::size_t>(n));
    return text;
  }
  ~Peer() {
    (void)finish();
    if (out >= 0) close(out);
  }
};

void sleep_until(timespec& next, long period_ns) {
  next.tv_nsec += period_ns;
  if (next.tv_nsec >= 1000000000L) {
    next.tv_nsec -= 1000000000L;
    ++next.tv_sec;
  }
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr) == EINTR) {
  }
}

TEST(OperatorLoop, ATickAllocatesNothing) {
  Peer robot(205, 0.0);
  ASSERT_GT(robot.pid, 0);
  OperatorStationParams p = operator_params(205);
  SimClock device_clock;
  // Enable toggles every 2 s (latch / unlatch paths), handle pitch 0.1 rad.
  std::vector<hw::InputSample> rows = script(0.1, 1e9, 1e9, 60.0);
  for (auto& r : rows) r.enable = std::fmod(r.t, 2.0) < 1.5;
  hw::ScriptedInput device(rows, device_clock, 0.0);
  const hw::HybridMapping mapping(p.hybrid, aid::load_aid_params(p.aid).feedback);
  EePitch pitch(kRobot);
  hw::WavAudioOut wav(aid::load_aid_params(p.aid).audio, 60.0);
  const std::string log_path = ::testing::TempDir() + "/op_loop_alloc.csv";
  RunLogWriter log(log_path, OperatorLoop::log_columns(), {{"produced_by", "test"}});
  int devnull = open("/dev/null", O_WRONLY);
  ASSERT_GE(devnull, 0);
  Participant op(205, loopback_config_xml());
  OperatorLoop loop(p, op, device, mapping, &pitch, nullptr, &wav, &log, devnull);

  const long period = 20000000L;  // 50 Hz, the station's rate
  timespec next;
  clock_gettime(CLOCK_MONOTONIC, &next);
  const double t0 = 1e-9 * static_cast<double>(dds_time());
  double t = 0.0;
  std::uint64_t k = 0;
  auto tick = [&] {
    device_clock.advance(0.02);
    t += 0.02;
    const Status st = loop.tick(1e-9 * static_cast<double>(dds_time()), t, k++);
    sleep_until(next, period);
    return st;
  };
  // Discovery and warm-up (bounded): the robot's reader matched, joint states and feedback
  // arriving, then 300 more ticks (6 s): Cyclone makes a one-time allocation inside dds_take
  // some 4 s after start (seen here at tick ~210 with a 100-tick warm-up), and its pools and
  // the reused samples grow to their working size.
  for (int i = 0; i < 500 && !(loop.commands().matched_readers() > 0 &&
                               loop.counters().joint_states > 5 && loop.counters().feedback > 5);
       ++i)
    ASSERT_EQ(tick(), Status::kOk);
  ASSERT_GT(loop.counters().joint_states, 5u) << "no joint states from the fake robot";
  for (int i = 0; i < 300; ++i) ASSERT_EQ(tick(), Status::kOk);

  const std::uint64_t js0 = loop.counters().joint_states, fb0 = loop.counters().feedback;
  const int n = 200;  // 4 s
  std::size_t allocs = 0, worst = 0;
  for (int i = 0; i < n; ++i) {
    device_clock.advance(0.02);
    t += 0.02;
    const double now = 1e-9 * static_cast<double>(dds_time());
    std::size_t c = 0;
    Status st;
    {
      skinaid::testing::AllocCounter count;
      st = loop.tick(now, t, k++);
      c = count.count();
    }
    ASSERT_EQ(st, Status::kOk);
    allocs += c;
    if (c) std::fprintf(stderr, "%zu allocation(s) in counted tick %d\n", c, i);
    worst = std::max(worst, c);
    sleep_until(next, period);
  }
  const std::string peer_out = robot.finish();
  close(devnull);
  // The ticks did real work: joint states and feedback taken, commands received remotely.
  EXPECT_GT(loop.counters().joint_states - js0, 150u);
  EXPECT_GT(loop.counters().feedback - fb0, 150u);
  EXPECT_NE(peer_out.find("fake_robot: commands="), std::string::npos) << peer_out;
  EXPECT_EQ(peer_out.find("commands=0 "), std::string::npos) << peer_out;
  EXPECT_GT(log.rows(), 0u);
  EXPECT_EQ(allocs, 0u) << "allocations (operator new + malloc/calloc/realloc) in " << n
                        << " ticks, worst tick " << worst << "; t0=" << t0;
}

}  // namespace
}  // namespace skinaid::net
