// The robot station's Kinect depth source (src/net/depth_publisher.hpp, KinectDepth) when the
// stream ends: a fakenect recording of the simulated fridge is replayed through Debian's fakenect
// libfreenect.so into KinectDepth in this process (tests/net/depth.cmake starts it with
// LD_LIBRARY_PATH on fakenect's library). Once the last frame is older than depth.max_age the
// depth inputs read "unknown" (the depth response's far value, as for an input that sees
// nothing); with depth.required the read fails and arm::AidedRobot stops the arm. Waits are
// bounded reads of the event lines KinectDepth writes to a pipe (poll()), never sleeps.
// Domains 211, 212.
#include <gtest/gtest.h>
#include <poll.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "net/depth_publisher.hpp"
#include "net/station_util.hpp"
#include "skinaid/aid/controller.hpp"
#include "skinaid/aid/params.hpp"
#include "skinaid/arm/aided_robot.hpp"
#include "skinaid/arm/simulated_arm.hpp"
#include "skinaid/arm/skin_source.hpp"
#include "skinaid/hw/fakenect_recorder.hpp"
#include "skinaid/model/robot_config.hpp"
#include "skinaid/net/topics.hpp"
#include "skinaid/perception/camera.hpp"
#include "skinaid/sim/depth_render.hpp"
#include "skinaid/sim/geometry.hpp"
#include "skinaid/sim/scene.hpp"
#include "skinaid/skin/layout_io.hpp"
#include "skinaid/skin/response.hpp"

namespace skinaid::net {
namespace {

using Steady = std::chrono::steady_clock;
namespace fs = std::filesystem;

const std::string kCalib = SKINAID_CALIB_DIR;

double since(Steady::time_point t0) {
  return std::chrono::duration<double>(Steady::now() - t0).count();
}

// The read end of the pipe KinectDepth's EventSink writes to, split into lines.
class EventPipe {
 public:
  EventPipe() {
    if (pipe(fds_) != 0) throw std::runtime_error("pipe");
  }
  ~EventPipe() {
    close(fds_[0]);
    close(fds_[1]);
  }
  int write_fd() const { return fds_[1]; }
  // The next line containing `needle` within timeout [s]; "" when it did not come.
  std::string wait_for(const std::string& needle, double timeout) {
    const auto t0 = Steady::now();
    for (;;) {
      for (; next_ < lines_.size(); ++next_)
        if (lines_[next_].find(needle) != std::string::npos) return lines_[next_++];
      const double left = timeout - since(t0);
      if (left <= 0) return "";
      pump(left);
    }
  }
  // Waits up to `timeout` [s] for more output and keeps it, without passing over any line
  // (a later wait_for still finds what arrived here).
  void pump(double timeout) {
    pollfd p{fds_[0], POLLIN, 0};
    if (poll(&p, 1, static_cast<int>(std::ceil(timeout * 1000))) <= 0) return;
    char buf[4096];
    const ssize_t n = read(fds_[0], buf, sizeof buf);
    for (ssize_t i = 0; i < n; ++i) {
      if (buf[i] == '\n') {
        lines_.push_back(partial_);
        partial_.clear();
      } else {
        partial_ += buf[i];
      }
    }
  }
  std::string all() const {
    std::string s;
    for (const auto& l : lines_) s += l + "\n";
    return s;
  }

 private:
  int fds_[2] = {-1, -1};
  std::vector<std::string> lines_;
  std::string partial_;
  std::size_t next_ = 0;
};

bool under_fakenect() {
  return hw::KinectDriver::library_path().find("/fakenect/") != std::string::npos;
}

// Everything KinectDepth needs, as the robot station of calib/stations/robot-kinect.yaml builds
// it, over a 6-frame recording of the fridge seen from behind_user (noise off).
struct Rig {
  sim::Scene scene = sim::load_scene(std::string(SKINAID_SOURCE_DIR) + "/scenes/fridge/scene.yaml");
  sim::SceneGeometry geometry{scene};
  perception::DepthCameraModel camera =
      perception::load_camera_model(kCalib + "/cameras/kinect-v1.yaml");
  model::RobotConfig rc = model::load_robot_config(kCalib + "/robots/asibot5.yaml");
  model::Model model = model::load_urdf_file(rc.urdf, rc.chain);
  skin::SkinLayout layout =
      skin::with_depth_inputs(skin::load_layout_checked(kCalib + "/skins/asibot5-exp1.yaml"), 30.0);
  std::string sensors = kCalib + "/sensors";
  double far = skin::load_response_model(kCalib + "/sensors/depth.yaml").far_signal();
  std::vector<int> depth_index;  // the depth inputs in the proximity vector
  int proximity_size = 0;
  DepthBackendParams d;

  Rig(const std::string& name, double max_age, bool required) {
    for (const skin::LinkSkin& l : layout.links)
      for (const skin::ProximitySensor& ps : l.proximity) {
        if (ps.type == "depth") depth_index.push_back(proximity_size);
        ++proximity_size;
      }
    const std::string dir = (fs::temp_directory_path() / ("skinaid_depth_" + name)).string();
    sim::DepthRenderer renderer(camera, geometry, 1, /*noise=*/false);
    const perception::DepthImage depth = renderer.render(scene.cameras.at("behind_user"));
    hw::FakenectRecorderConfig fc;
    fc.overwrite = true;
    hw::FakenectRecorder rec(dir, fc);
    for (int k = 0; k < 6; ++k) rec.add_frame(depth);
    rec.close();
    d.source = "kinect";
    d.camera = kCalib + "/cameras/kinect-v1.yaml";
    d.fakenect = dir;
    d.publish_rate = 0.0;
    d.max_age = max_age;
    d.required = required;
  }
  std::unique_ptr<KinectDepth> make(const Participant& p, const StationClock& clock,
                                    const EventSink& events) const {
    return std::make_unique<KinectDepth>(d, camera, scene, geometry.scene_bounds(), model, layout,
                                         sensors, p, clock, events);
  }
  // Depth inputs different from the far value.
  int seen(const Eigen::VectorXd& prox) const {
    int n = 0;
    for (int j : depth_index)
      if (prox[j] != far) ++n;
    return n;
  }
};

// Fails the test when run by ctest (which sets SKINAID_FAKENECT_LIBRARY) without fakenect's
// library; skips it when run by hand in a plain environment.
#define SKINAID_REQUIRE_FAKENECT()                                                        \
  do {                                                                                    \
    if (!under_fakenect()) {                                                              \
      ASSERT_EQ(std::getenv("SKINAID_FAKENECT_LIBRARY"), nullptr)                         \
          << "libfreenect is " << hw::KinectDriver::library_path() << ", not fakenect's"; \
      GTEST_SKIP() << "run with LD_LIBRARY_PATH=/usr/lib/x86_64-linux-gnu/fakenect";      \
    }                                                                                     \
  } while (false)

// depth.required false: after the recording ends, the inputs go from the last frame's values to
// unknown once that frame is older than max_age; the read stays kOk (the aid runs on the IR
// skin alone).
TEST(KinectDepthAge, InputsBecomeUnknownAfterMaxAgeOnceTheStreamEnds) {
  SKINAID_REQUIRE_FAKENECT();
  // [s] well above a frame's mapping time on a loaded machine (the age counts from arrival)
  const double max_age = 3.0;
  Rig rig("age", max_age, /*required=*/false);
  EventPipe events_pipe;
  const EventSink events(events_pipe.write_fd());
  const StationClock clock;
  Participant p(211, loopback_config_xml());
  std::unique_ptr<KinectDepth> depth = rig.make(p, clock, events);
  Eigen::VectorXd prox = Eigen::VectorXd::Constant(rig.proximity_size, 0.5);
  // Before the first frame: unknown.
  EXPECT_EQ(depth->overlay(prox), Status::kOk);
  EXPECT_EQ(rig.seen(prox), 0);
  depth->start();
  ASSERT_NE(events_pipe.wait_for("robot: kinect depth frame=1", 60), "") << events_pipe.all();
  // A fresh frame (well within max_age of its arrival): the fridge is in some cones.
  EXPECT_EQ(depth->overlay(prox), Status::kOk);
  EXPECT_GT(rig.seen(prox), 0);
  ASSERT_NE(events_pipe.wait_for("robot: kinect stream ended frames=6", 30), "")
      << events_pipe.all();
  // The map keeps the last frame, but its inputs expire (the control thread's check is its own:
  // a bounded poll for it, max_age plus a margin).
  const auto t0 = Steady::now();
  Status st = Status::kOk;
  int seen = -1;
  while (since(t0) < max_age + 10) {
    prox.setConstant(0.5);
    st = depth->overlay(prox);
    seen = rig.seen(prox);
    if (seen == 0) break;
    events_pipe.pump(0.01);
  }
  EXPECT_EQ(st, Status::kOk);
  EXPECT_EQ(seen, 0);
  for (int j : rig.depth_index) EXPECT_EQ(prox[j], rig.far) << j;
  // The depth thread says so once.
  EXPECT_NE(events_pipe.wait_for("robot: kinect depth stale frames=6", 5), "") << events_pipe.all();
  // The other entries are not the depth source's.
  EXPECT_EQ(prox[0], 0.5);
  depth->stop();
}

// The arm's skin as the station builds it for depth: kinect (DepthOverlaySkin over the simulated
// skin): here the IR and taxel signals are zero and the depth inputs come from KinectDepth.
class ZeroSkinWithDepth final : public arm::SkinSource {
 public:
  ZeroSkinWithDepth(const KinectDepth& depth, Eigen::Index taxels)
      : depth_(depth), taxels_(taxels) {}
  Status read(const Eigen::VectorXd&, Eigen::VectorXd& taxels,
              Eigen::VectorXd& proximity) noexcept override {
    taxels.setZero(taxels_);
    proximity.setZero();
    return depth_.overlay(proximity);
  }

 private:
  const KinectDepth& depth_;
  Eigen::Index taxels_;
};

// depth.required true: no frame yet, or a frame older than max_age, fails the skin read
// (kNotReady, kStale) with the inputs unknown; arm::AidedRobot then sends zero joint velocity
// and reports the skin's status, so the arm does not move.
TEST(KinectDepthAge, RequiredDepthStopsTheArmWhenStale) {
  SKINAID_REQUIRE_FAKENECT();
  // [s] well above a frame's mapping time on a loaded machine (the age counts from arrival)
  const double max_age = 3.0;
  Rig rig("required", max_age, /*required=*/true);
  EventPipe events_pipe;
  const EventSink events(events_pipe.write_fd());
  const StationClock clock;
  Participant p(212, loopback_config_xml());
  std::unique_ptr<KinectDepth> depth = rig.make(p, clock, events);

  aid::AidController aid(rig.model, rig.rc, rig.layout,
                         aid::load_aid_params(kCalib + "/aid/fused-exp1.yaml"), rig.sensors);
  arm::SimulatedArm sim_arm(rig.model, rig.rc);
  ZeroSkinWithDepth skin(*depth, static_cast<Eigen::Index>(aid.taxel_count()));
  arm::AidedRobot robot(sim_arm, aid, skin, rig.rc.inverse);
  robot.setRobotState(vpRobot::STATE_VELOCITY_CONTROL);
  ASSERT_EQ(robot.set_dt(0.005), Status::kOk);
  vpColVector qdot(static_cast<unsigned>(rig.model.nq()), 0.0);
  qdot[0] = 0.05;  // [rad/s] a slow turn of the first joint
  const auto tick = [&] {
    robot.setVelocity(vpRobot::ARTICULAR_FRAME, qdot);
    (void)sim_arm.step(0.005);
    return robot.last_sent().frobeniusNorm();
  };

  Eigen::VectorXd prox = Eigen::VectorXd::Zero(rig.proximity_size);
  EXPECT_EQ(depth->overlay(prox), Status::kNotReady);  // no frame yet
  EXPECT_EQ(rig.seen(prox), 0);
  EXPECT_EQ(tick(), 0.0);
  EXPECT_EQ(robot.last_status(), Status::kNotReady);
  EXPECT_TRUE(robot.last_result().stopped);

  depth->start();
  ASSERT_NE(events_pipe.wait_for("robot: kinect depth frame=1", 60), "") << events_pipe.all();
  // Fresh depth: the read succeeds and the command reaches the arm.
  EXPECT_EQ(depth->overlay(prox), Status::kOk);
  EXPECT_GT(rig.seen(prox), 0);
  EXPECT_GT(tick(), 0.0);
  EXPECT_EQ(robot.last_status(), Status::kOk);

  ASSERT_NE(events_pipe.wait_for("robot: kinect stream ended frames=6", 30), "")
      << events_pipe.all();
  const auto t0 = Steady::now();
  Status st = Status::kOk;
  // Bounded poll of the control check. A read that meets the depth thread writing the inputs
  // fails closed with kNotReady (its retries ran out); the poll goes on until the age says kStale.
  while (since(t0) < max_age + 10 && st != Status::kStale) {
    st = depth->overlay(prox);
    if (st != Status::kStale) events_pipe.pump(0.01);
  }
  EXPECT_EQ(st, Status::kStale);
  EXPECT_EQ(rig.seen(prox), 0);
  EXPECT_NE(events_pipe.wait_for("robot: kinect depth stale frames=6 age=", 5), "")
      << events_pipe.all();
  // The arm stops and stays still while the depth is stale.
  vpColVector q0, q1;
  sim_arm.getPosition(vpRobot::ARTICULAR_FRAME, q0);
  for (int k = 0; k < 20; ++k) EXPECT_EQ(tick(), 0.0) << k;
  EXPECT_EQ(robot.last_status(), Status::kStale);
  EXPECT_TRUE(robot.last_result().stopped);
  sim_arm.getPosition(vpRobot::ARTICULAR_FRAME, q1);
  EXPECT_EQ((q1 - q0).frobeniusNorm(), 0.0);
  depth->stop();
}

}  // namespace
}  // namespace skinaid::net
