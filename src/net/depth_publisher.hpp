#pragma once
// Private to the robot station: the depth frames of `depth: simulated` published as
// sensor_msgs/PointCloud2 and JPEG sensor_msgs/CompressedImage from their own thread, and the
// `depth: kinect` source (a Kinect v1 or a fakenect recording through hw::KinectDriver).
// (Its own translation unit: the robot posing for the renderer, perception::RobotGeometry, needs
// PCL's headers, which stay out of the other net sources.)

#include <Eigen/Core>

#include <array>
#include <atomic>
#include <cstdint>
#include <memory>

#include "skinaid/hw/kinect.hpp"
#include "skinaid/model/model.hpp"
#include "skinaid/net/dds.hpp"
#include "skinaid/net/station_config.hpp"
#include "skinaid/perception/camera.hpp"
#include "skinaid/sim/geometry.hpp"
#include "skinaid/sim/scene.hpp"
#include "skinaid/skin/layout.hpp"
#include "station_util.hpp"

namespace skinaid::net {

// Joint positions handed from the control thread to the depth publisher (a seqlock: the writer
// never waits, the reader retries a torn read). At most kMaxJoints joints.
class JointSnapshot {
 public:
  static constexpr int kMaxJoints = 16;
  void store(const Eigen::VectorXd& q) noexcept {
    const unsigned s = seq_.load(std::memory_order_relaxed);
    seq_.store(s + 1, std::memory_order_release);
    std::atomic_thread_fence(std::memory_order_release);
    const int n = static_cast<int>(std::min<Eigen::Index>(q.size(), kMaxJoints));
    for (int i = 0; i < n; ++i) q_[i].store(q[i], std::memory_order_relaxed);
    seq_.store(s + 2, std::memory_order_release);
  }
  bool load(Eigen::VectorXd& q) const noexcept {
    for (int tries = 0; tries < 100; ++tries) {
      const unsigned s0 = seq_.load(std::memory_order_acquire);
      if (s0 & 1u) continue;
      const int n = static_cast<int>(std::min<Eigen::Index>(q.size(), kMaxJoints));
      for (int i = 0; i < n; ++i) q[i] = q_[i].load(std::memory_order_relaxed);
      std::atomic_thread_fence(std::memory_order_acquire);
      if (seq_.load(std::memory_order_relaxed) == s0) return true;
    }
    return false;
  }

 private:
  std::atomic<unsigned> seq_{0};
  std::array<std::atomic<double>, kMaxJoints> q_{};
};

// depth: simulated, publishing: its own thread renders the simulated depth camera (its own
// sim::DepthRenderer, the arm posed at the latest joint positions from the control thread), and
// publishes each frame as a down-sampled sensor_msgs/PointCloud2 (camera optical frame
// "depth_camera_optical", points at the valid pixels) and a JPEG sensor_msgs/CompressedImage (the
// depth as grey, near = bright, net::depth_to_gray) at publish_rate on topic::kPoints and
// topic::kImage, QoS bulk. The control loop only stores its joint positions (JointSnapshot):
// rendering and encoding never delay a control tick. The first publication prints
// `robot: depth published points=N image_bytes=B status=ok/ok`.
class DepthPublisher {
 public:
  //! Setup: renderer, encoders (sized for the camera and max_points), DDS writers. Throws
  //! ConfigError (camera, encoder parameters, unknown scene camera) or DdsError.
  DepthPublisher(const DepthBackendParams& d, const perception::DepthCameraModel& camera,
                 const sim::Scene& scene, const sim::SceneGeometry& geometry,
                 const model::Model& model, const Participant& participant,
                 const StationClock& clock, const EventSink& events, std::uint64_t seed);
  ~DepthPublisher();
  DepthPublisher(const DepthPublisher&) = delete;
  DepthPublisher& operator=(const DepthPublisher&) = delete;

  //! The control thread stores q here every tick (loop-safe).
  JointSnapshot& joints() noexcept { return snapshot_; }
  void start();
  void stop() noexcept;
  //! Frames published so far.
  std::uint64_t published() const noexcept;

 private:
  struct Impl;
  JointSnapshot snapshot_;
  std::unique_ptr<Impl> impl_;
};

// depth: kinect. Its own thread polls hw::KinectDriver (libfreenect, 11-bit raw depth; under
// fakenect a recording replayed at its recorded rate), reads each new frame out at 1/decimate
// resolution, runs it through perception::DepthMapper (cloud, robot self-filter at the latest
// joint positions from the control thread, voxel grid, OctoMap, distance field) with the camera
// at the scene camera `scene_camera`, and after every poll recomputes the aid's depth inputs
// (perception::DepthProximity) at the latest joint positions. The control thread copies them into
// its proximity vector with overlay() (a seqlock: it never waits). Frames are published as by
// DepthPublisher (PointCloud2 + JPEG at publish_rate, the latest frame again when no new one came).
// When the stream ends (libfreenect error; under fakenect: the recording is exhausted) the map
// keeps the last frame and `robot: kinect stream ended frames=N code=C` is printed. The inputs
// age with their frame: once it is older than max_age [s] overlay() writes "unknown" (each
// response model's far value, as for an input that sees nothing) and the depth thread prints
// `robot: kinect depth stale frames=N age=A max_age=M required=yes|no` (once per stale spell).
// The first mapped frame prints `robot: kinect depth frame=1 points=P inputs=N seen=K
// min_distance=D` (K inputs with something in their cone, D the smallest distance [m]).
class KinectDepth {
 public:
  //! Setup: opens the Kinect (FAKENECT_PATH set to d.fakenect when given; then the process must
  //! have loaded fakenect's libfreenect.so), pipeline over the world box `box_w` [m], depth inputs
  //! of `layout` (with skin::with_depth_inputs already applied), encoders and DDS writers. `camera`
  //! is the undecimated model and must be 640x480. Throws ConfigError (at d.loc: no device, wrong
  //! library, camera size, pipeline parameters) or DdsError.
  KinectDepth(const DepthBackendParams& d, const perception::DepthCameraModel& camera,
              const sim::Scene& scene, const Eigen::AlignedBox3d& box_w, const model::Model& model,
              const skin::SkinLayout& layout, const std::string& sensors_dir,
              const Participant& participant, const StationClock& clock, const EventSink& events);
  ~KinectDepth();
  KinectDepth(const KinectDepth&) = delete;
  KinectDepth& operator=(const KinectDepth&) = delete;

  //! The control thread stores q here (loop-safe).
  JointSnapshot& joints() noexcept { return snapshot_; }
  //! Write the latest depth inputs into their entries of the aid's proximity vector (loop-safe:
  //! no allocation, never waits). Fails closed: entries that cannot be trusted read unknown.
  //! kSizeMismatch for a wrong size (nothing written); kNotReady (entries unknown) when no
  //! consistent read succeeded (the depth thread kept rewriting them); entries unknown and
  //! kNotReady before the first frame, kStale once the frame is older than d.max_age, when
  //! d.required (kOk otherwise: the aid runs on the other sensors); kOk with the inputs else.
  Status overlay(Eigen::Ref<Eigen::VectorXd> proximity) const noexcept;
  void start();
  void stop() noexcept;
  //! Depth frames mapped so far.
  std::uint64_t frames() const noexcept;

 private:
  struct Impl;
  JointSnapshot snapshot_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace skinaid::net
