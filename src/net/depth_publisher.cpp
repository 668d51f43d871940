// Depth frames of the robot station as PointCloud2 + CompressedImage (depth_publisher.hpp).
#include "depth_publisher.hpp"

#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <thread>
#include <vector>

#include "skinaid/model/data.hpp"
#include "skinaid/model/kinematics.hpp"
#include "skinaid/net/sensor_encoding.hpp"
#include "skinaid/net/topics.hpp"
#include "skinaid/perception/depth_mapper.hpp"
#include "skinaid/perception/depth_proximity.hpp"
#include "skinaid/perception/self_filter.hpp"
#include "skinaid/sim/depth_render.hpp"

namespace skinaid::net {

namespace {

constexpr const char* kFrame = "depth_camera_optical";

// Steady clock [s], the clock of hw::FrameInfo::host_time (a depth frame's arrival).
double steady_now() noexcept {
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}

// A worker thread with its stop flag: start() runs `body` on a new thread; stop() sets the flag
// and joins (true when a thread was running). Declare it as the owner's last member, so the
// thread is joined before anything it uses is destroyed.
class Worker {
 public:
  Worker() = default;
  Worker(const Worker&) = delete;
  Worker& operator=(const Worker&) = delete;
  ~Worker() { stop(); }
  template <class Body>
  void start(Body&& body) {
    stop_.store(false);
    thread_ = std::thread(std::forward<Body>(body));
  }
  bool stop() noexcept {
    if (!thread_.joinable()) return false;
    stop_.store(true);
    thread_.join();
    return true;
  }
  const std::atomic<bool>& stopping() const noexcept { return stop_; }

 private:
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

// Sleep until `next` (monotonic) in steps of at most 50 ms, returning early when stop is set;
// then advance next by period. Returns false when stopped.
bool sleep_until_next(timespec& next, double period, const std::atomic<bool>& stop) noexcept {
  next.tv_nsec += static_cast<long>(period * 1e9);
  while (next.tv_nsec >= 1000000000L) {
    next.tv_nsec -= 1000000000L;
    ++next.tv_sec;
  }
  for (;;) {
    if (stop.load()) return false;
    timespec now;
    clock_gettime(CLOCK_MONOTONIC, &now);
    const double left = static_cast<double>(next.tv_sec - now.tv_sec) +
                        1e-9 * static_cast<double>(next.tv_nsec - now.tv_nsec);
    if (left <= 0) return true;
    const double step = std::min(left, 0.05);
    timespec ts{0, static_cast<long>(step * 1e9)};
    nanosleep(&ts, nullptr);
  }
}

// One depth frame as a down-sampled PointCloud2 and a JPEG CompressedImage (encoders and
// messages sized at construction).
struct FrameWriter {
  FrameWriter(const DepthBackendParams& d, const perception::DepthCameraModel& camera,
              const Participant& participant)
      : camera_(camera),
        clouds_(static_cast<std::size_t>(d.max_points)),
        jpeg_(camera_.intrinsics.width, camera_.intrinsics.height, d.jpeg_quality),
        xyz_(3 * static_cast<std::size_t>(camera_.intrinsics.width) *
             static_cast<std::size_t>(camera_.intrinsics.height)),
        gray_(static_cast<std::size_t>(camera_.intrinsics.width) *
              static_cast<std::size_t>(camera_.intrinsics.height)),
        points_(participant, topic::kPoints, Qos::bulk()),
        image_(participant, topic::kImage, Qos::bulk()) {}

  // Publish img (the camera's size) stamped `now` [s]; statuses of the cloud and the image.
  void publish(const perception::DepthImage& img, double now, Status& st, Status& si) noexcept {
    const TimeMsg stamp = to_time_msg(now);
    const dds_time_t t = static_cast<dds_time_t>(std::llround(now * 1e9));
    std::size_t n = 0;
    for (int v = 0; v < img.height; ++v)
      for (int u = 0; u < img.width; ++u) {
        const float z = img.at(u, v);
        if (!std::isfinite(z)) continue;
        const Eigen::Vector3d p = camera_.back_project(u, v, z);
        xyz_[3 * n] = static_cast<float>(p.x());
        xyz_[3 * n + 1] = static_cast<float>(p.y());
        xyz_[3 * n + 2] = static_cast<float>(p.z());
        ++n;
      }
    st = clouds_.encode(xyz_.data(), n, 3, kFrame, stamp, cloud_msg_);
    if (st == Status::kOk) st = points_.write(cloud_msg_, t);
    si = depth_to_gray(img.data.data(), img.data.size(), camera_.min_range, camera_.max_range,
                       gray_.data());
    if (si == Status::kOk)
      si = jpeg_.encode_gray(gray_.data(), img.width, img.height, kFrame, stamp, image_msg_);
    if (si == Status::kOk) si = image_.write(image_msg_, t);
  }
  std::uint32_t points() const noexcept { return cloud_msg_.width; }
  std::uint32_t image_bytes() const noexcept { return image_msg_.data._length; }

  perception::DepthCameraModel camera_;
  PointCloudEncoder clouds_;
  JpegEncoder jpeg_;
  std::vector<float> xyz_;
  std::vector<std::uint8_t> gray_;
  PointCloud2Msg cloud_msg_{};
  CompressedImageMsg image_msg_{};
  TypedWriter<PointCloud2Msg> points_;
  TypedWriter<CompressedImageMsg> image_;
};

}  // namespace

struct DepthPublisher::Impl {
  Impl(JointSnapshot& snap, const DepthBackendParams& d, const perception::DepthCameraModel& camera,
       const sim::Scene& scene, const sim::SceneGeometry& geometry, const model::Model& model,
       const Participant& participant, const StationClock& clock, const EventSink& events,
       std::uint64_t seed)
      : params_(d),
        camera_(camera),
        renderer_(camera_, geometry, seed, d.noise),
        model_(model),
        data_(model),
        robot_(model),
        wMb_(scene.wMb),
        q_(Eigen::VectorXd::Zero(model.nq())),
        writer_(d, camera_, participant),
        clock_(clock),
        events_(events),
        snapshot_(snap) {
    perception::CameraMount mount;
    mount.scene_camera = d.scene_camera;
    wMc_ = sim::camera_pose(mount, scene);
  }
  void start() {
    worker_.start([this] { loop(); });
  }
  void stop() noexcept { worker_.stop(); }
  std::uint64_t published() const noexcept { return published_.load(); }

  void loop() noexcept {
    const double period = 1.0 / params_.publish_rate;
    timespec next;
    clock_gettime(CLOCK_MONOTONIC, &next);
    while (!worker_.stopping().load()) {
      publish_once();
      if (!sleep_until_next(next, period, worker_.stopping())) return;
    }
  }
  void publish_once() noexcept {
    if (snapshot_.load(q_) && model::forward_kinematics(model_, data_, q_) == Status::kOk)
      (void)robot_.update(data_, wMb_);
    const perception::DepthImage& img = renderer_.render(wMc_, &robot_);
    Status st = Status::kOk, si = Status::kOk;
    writer_.publish(img, clock_.now(), st, si);
    if (published_.fetch_add(1) == 0)
      events_.printf("robot: depth published points=%u image_bytes=%u status=%s/%s\n",
                     writer_.points(), writer_.image_bytes(), to_string(st), to_string(si));
  }

  DepthBackendParams params_;
  perception::DepthCameraModel camera_;
  sim::DepthRenderer renderer_;
  const model::Model& model_;
  model::Data data_;
  perception::RobotGeometry robot_;
  Eigen::Isometry3d wMb_, wMc_;
  Eigen::VectorXd q_;
  FrameWriter writer_;
  const StationClock& clock_;
  const EventSink& events_;
  std::atomic<std::uint64_t> published_{0};
  JointSnapshot& snapshot_;
  Worker worker_;  // last: joined first
};

DepthPublisher::DepthPublisher(const DepthBackendParams& d,
                               const perception::DepthCameraModel& camera, const sim::Scene& scene,
                               const sim::SceneGeometry& geometry, const model::Model& model,
                               const Participant& participant, const StationClock& clock,
                               const EventSink& events, std::uint64_t seed)
    : impl_(std::make_unique<Impl>(snapshot_, d, camera, scene, geometry, model, participant, clock,
                                   events, seed)) {}

DepthPublisher::~DepthPublisher() {
  stop();
}

void DepthPublisher::start() {
  impl_->start();
}

void DepthPublisher::stop() noexcept {
  impl_->stop();
}

std::uint64_t DepthPublisher::published() const noexcept {
  return impl_->published();
}

// ---- depth: kinect ---------------------------------------------------------------------------

namespace {

std::unique_ptr<hw::KinectDriver> open_kinect(const DepthBackendParams& d) {
  if (!d.fakenect.empty()) ::setenv("FAKENECT_PATH", d.fakenect.c_str(), 1);
  hw::KinectConfig kc;
  kc.device_index = d.device;
  kc.depth = true;
  kc.video = false;
  kc.depth_mode = hw::KinectDepthMode::kRaw11Bit;
  // Under fakenect the library is fakenect's libfreenect.so (checked first: the real library
  // would only report that no Kinect is connected).
  if (!d.fakenect.empty() && hw::KinectDriver::library_path().find("fakenect") == std::string::npos)
    throw ConfigError(d.loc, "depth: fakenect " + d.fakenect + " given, but this process uses " +
                                 hw::KinectDriver::library_path() +
                                 ", not fakenect's libfreenect.so; run with "
                                 "LD_LIBRARY_PATH=/usr/lib/x86_64-linux-gnu/fakenect");
  std::unique_ptr<hw::KinectDriver> k;
  try {
    k = std::make_unique<hw::KinectDriver>(kc);
  } catch (const hw::KinectError& e) {
    throw ConfigError(d.loc,
                      std::string("depth source kinect (device ") + std::to_string(d.device) +
                          ", libfreenect " + hw::KinectDriver::library_path() + "): " + e.what() +
                          (d.fakenect.empty() ? "; connect a Kinect v1, or replay a recording with "
                                                "fakenect: DIR"
                                              : ""));
  }
  return k;
}

perception::DepthCameraModel kinect_camera(const DepthBackendParams& d,
                                           const perception::DepthCameraModel& camera) {
  if (camera.intrinsics.width != hw::kKinectWidth || camera.intrinsics.height != hw::kKinectHeight)
    throw ConfigError(d.loc, "depth source kinect: camera " + d.camera + " is " +
                                 std::to_string(camera.intrinsics.width) + "x" +
                                 std::to_string(camera.intrinsics.height) + ", expected " +
                                 std::to_string(hw::kKinectWidth) + "x" +
                                 std::to_string(hw::kKinectHeight) +
                                 " (the Kinect v1 depth stream)");
  return d.decimate > 1 ? perception::decimated(camera, d.decimate) : camera;
}

perception::MapperParams kinect_mapper_params(const DepthBackendParams& d) {
  perception::MapperParams m;
  m.occupancy.resolution = d.resolution;
  m.leaf = d.leaf;
  m.padding = d.padding;
  return m;
}

}  // namespace

struct KinectDepth::Impl {
  static constexpr double kNoFrame = -std::numeric_limits<double>::infinity();
  Impl(JointSnapshot& snap, const DepthBackendParams& d, const perception::DepthCameraModel& camera,
       const sim::Scene& scene, const Eigen::AlignedBox3d& box_w, const model::Model& model,
       const skin::SkinLayout& layout, const std::string& sensors_dir,
       const Participant& participant, const StationClock& clock, const EventSink& events)
      : params_(d),
        camera_(kinect_camera(d, camera)),
        model_(model),
        data_(model),
        wMb_(scene.wMb),
        q_(Eigen::VectorXd::Zero(model.nq())),
        prox_(model, layout, sensors_dir),
        full_(hw::kKinectWidth, hw::kKinectHeight),
        img_(camera_.intrinsics.width, camera_.intrinsics.height),
        writer_(d, camera_, participant),
        clock_(clock),
        events_(events),
        snapshot_(snap) {
    perception::CameraMount mount;
    mount.scene_camera = d.scene_camera;
    try {
      wMc_ = sim::camera_pose(mount, scene);
    } catch (const ConfigError& e) {
      throw ConfigError(d.loc, std::string("depth: ") + e.what());
    }
    Eigen::AlignedBox3d box = box_w;
    box.extend(wMc_.translation());
    box = Eigen::AlignedBox3d(box.min().array() - 0.1, box.max().array() + 0.1);
    try {
      mapper_ =
          std::make_unique<perception::DepthMapper>(camera_, model, box, kinect_mapper_params(d));
    } catch (const ConfigError& e) {
      throw ConfigError(d.loc, std::string("depth: ") + e.what());
    }
    proximity_ = Eigen::VectorXd::Zero(prox_.proximity_size());
    n_ = prox_.size();
    values_ = std::make_unique<std::atomic<double>[]>(n_);
    // The inputs of an empty map (nothing seen: each response model's far value) are what an
    // input reads when its depth is unknown: before the first frame and once the frame is stale.
    (void)model::forward_kinematics(model_, data_, q_);
    (void)prox_.update(data_, wMb_, mapper_->field(), proximity_);
    unknown_.resize(n_);
    for (std::size_t i = 0; i < n_; ++i) unknown_[i] = proximity_[prox_.index(i)];
    store_inputs(kNoFrame);
    kinect_ = open_kinect(d);  // last: the stream starts here
  }

  void start() {
    worker_.start([this] { loop(); });
  }
  void stop() noexcept {
    if (!worker_.stop()) return;
    kinect_->stop();
  }

  // The inputs in proximity_ computed from the frame that arrived at `frame_time` [s, steady
  // clock; kNoFrame: none yet].
  void store_inputs(double frame_time) noexcept {
    const unsigned s = seq_.load(std::memory_order_relaxed);
    seq_.store(s + 1, std::memory_order_release);
    std::atomic_thread_fence(std::memory_order_release);
    frame_time_.store(frame_time, std::memory_order_relaxed);
    for (std::size_t i = 0; i < n_; ++i)
      values_[i].store(proximity_[prox_.index(i)], std::memory_order_relaxed);
    seq_.store(s + 2, std::memory_order_release);
  }
  void write_unknown(Eigen::Ref<Eigen::VectorXd> proximity) const noexcept {
    for (std::size_t i = 0; i < n_; ++i) proximity[prox_.index(i)] = unknown_[i];
  }
  // Fails closed: whatever cannot be trusted (a torn read, no frame yet, a frame older than
  // max_age) reads unknown; the status is non-OK for a torn read, and for missing or stale depth
  // when it is required.
  Status overlay(Eigen::Ref<Eigen::VectorXd> proximity) const noexcept {
    if (proximity.size() != prox_.proximity_size()) return Status::kSizeMismatch;
    for (int tries = 0; tries < 100; ++tries) {
      const unsigned s0 = seq_.load(std::memory_order_acquire);
      if (s0 & 1u) continue;
      const double frame_time = frame_time_.load(std::memory_order_relaxed);
      bool torn = false;
      for (std::size_t i = 0; i < n_ && !torn; ++i) {
        proximity[prox_.index(i)] = values_[i].load(std::memory_order_relaxed);
        if ((i & 15u) == 15u) torn = seq_.load(std::memory_order_relaxed) != s0;
      }
      std::atomic_thread_fence(std::memory_order_acquire);
      if (torn || seq_.load(std::memory_order_relaxed) != s0) continue;
      if (frame_time == kNoFrame) {
        write_unknown(proximity);
        return params_.required ? Status::kNotReady : Status::kOk;
      }
      // NaN-safe: anything but a fresh age is stale.
      if (!(steady_now() - frame_time <= params_.max_age)) {
        write_unknown(proximity);
        return params_.required ? Status::kStale : Status::kOk;
      }
      return Status::kOk;
    }
    // A writer storm: the entries would hold a mix of two updates.
    write_unknown(proximity);
    return Status::kNotReady;
  }

  // Decimated read-out: pixel (u, v) of the decimated camera is pixel (n u + n / 2, n v + n / 2)
  // of the full frame (within half a pixel of the centre of its n x n block).
  void read_out() noexcept {
    const int n = std::max(1, params_.decimate), o = n / 2;
    for (int v = 0; v < img_.height; ++v)
      for (int u = 0; u < img_.width; ++u) img_.at(u, v) = full_.at(n * u + o, n * v + o);
  }

  void loop() noexcept {
    const double period = 1.0 / std::max(camera_.rate, 1.0);
    const double publish_period = params_.publish_rate > 0 ? 1.0 / params_.publish_rate : 0.0;
    double next_publish = clock_.now();
    std::uint64_t last_seq = 0;
    double map_time = kNoFrame;  // arrival of the mapped frame [s, steady clock]
    bool ended = false, stale_reported = false;
    timespec next;
    clock_gettime(CLOCK_MONOTONIC, &next);
    while (!worker_.stopping().load()) {
      if (!ended) {
        if (kinect_->poll(0.1) != Status::kOk) {
          ended = true;
          events_.printf("robot: kinect stream ended frames=%llu code=%d\n",
                         static_cast<unsigned long long>(frames_.load()), kinect_->last_error());
          clock_gettime(CLOCK_MONOTONIC, &next);
        }
      } else if (!sleep_until_next(next, period, worker_.stopping())) {
        return;
      }
      const bool have_q = snapshot_.load(q_);
      if (have_q) (void)model::forward_kinematics(model_, data_, q_);
      const hw::FrameInfo info = kinect_->depth_info();
      hw::FrameInfo frame;
      bool mapped = false;
      if (info.sequence != last_seq && kinect_->latest_depth(full_, &frame) == Status::kOk) {
        last_seq = frame.sequence;
        read_out();
        try {
          mapped = mapper_->process(img_, wMc_, data_, wMb_) == Status::kOk;
        } catch (...) {
          // PCL filters allocate; on allocation failure the map keeps its previous state.
        }
        if (mapped) {
          frames_.fetch_add(1);
          map_time = frame.host_time;
          stale_reported = false;
        }
      }
      if (frames_.load() == 0) continue;
      (void)prox_.update(data_, wMb_, mapper_->field(), proximity_);
      store_inputs(map_time);
      const double age = steady_now() - map_time;
      if (!stale_reported && age > params_.max_age) {
        stale_reported = true;
        events_.printf("robot: kinect depth stale frames=%llu age=%.3f max_age=%.3f required=%s\n",
                       static_cast<unsigned long long>(frames_.load()), age, params_.max_age,
                       params_.required ? "yes" : "no");
      }
      if (mapped && frames_.load() == 1) {
        std::size_t seen = 0;
        double dmin = std::numeric_limits<double>::infinity();
        for (std::size_t i = 0; i < n_; ++i)
          if (std::isfinite(prox_.distance(i))) {
            ++seen;
            dmin = std::min(dmin, prox_.distance(i));
          }
        events_.printf(
            "robot: kinect depth frame=1 points=%zu inputs=%zu seen=%zu "
            "min_distance=%.3f\n",
            mapper_->stats().points, n_, seen, dmin);
      }
      const double now = clock_.now();
      if (publish_period > 0 && now >= next_publish) {
        next_publish = std::max(next_publish + publish_period, now);
        Status st = Status::kOk, si = Status::kOk;
        writer_.publish(img_, now, st, si);
        if (published_++ == 0)
          events_.printf("robot: depth published points=%u image_bytes=%u status=%s/%s\n",
                         writer_.points(), writer_.image_bytes(), to_string(st), to_string(si));
      }
    }
  }

  DepthBackendParams params_;
  perception::DepthCameraModel camera_;
  const model::Model& model_;
  model::Data data_;
  Eigen::Isometry3d wMb_, wMc_;
  Eigen::VectorXd q_;
  perception::DepthProximity prox_;
  std::unique_ptr<perception::DepthMapper> mapper_;
  Eigen::VectorXd proximity_;
  std::size_t n_ = 0;
  std::unique_ptr<std::atomic<double>[]> values_;
  std::atomic<double> frame_time_{kNoFrame};  // arrival of the inputs' frame [s, steady clock]
  std::vector<double> unknown_;               // each input's far value (nothing seen)
  std::atomic<unsigned> seq_{0};
  perception::DepthImage full_, img_;
  FrameWriter writer_;
  const StationClock& clock_;
  const EventSink& events_;
  std::unique_ptr<hw::KinectDriver> kinect_;
  std::atomic<std::uint64_t> frames_{0};
  std::uint64_t published_ = 0;
  JointSnapshot& snapshot_;
  Worker worker_;  // last: joined first
};

KinectDepth::KinectDepth(const DepthBackendParams& d, const perception::DepthCameraModel& camera,
                         const sim::Scene& scene, const Eigen::AlignedBox3d& box_w,
                         const model::Model& model, const skin::SkinLayout& layout,
                         const std::string& sensors_dir, const Participant& participant,
                         const StationClock& clock, const EventSink& events)
    : impl_(std::make_unique<Impl>(snapshot_, d, camera, scene, box_w, model, layout, sensors_dir,
                                   participant, clock, events)) {}

KinectDepth::~KinectDepth() {
  stop();
}

Status KinectDepth::overlay(Eigen::Ref<Eigen::VectorXd> proximity) const noexcept {
  return impl_->overlay(proximity);
}

void KinectDepth::start() {
  impl_->start();
}

void KinectDepth::stop() noexcept {
  impl_->stop();
}

std::uint64_t KinectDepth::frames() const noexcept {
  return impl_->frames_.load();
}

}  // namespace skinaid::net
