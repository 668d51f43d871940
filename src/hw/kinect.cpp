#include "skinaid/hw/kinect.hpp"

#include <libfreenect.h>
#include <sys/time.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <mutex>

#include "library_path.hpp"

namespace skinaid::hw {

namespace {

constexpr std::size_t kPixels =
    static_cast<std::size_t>(kKinectWidth) * static_cast<std::size_t>(kKinectHeight);

double steady_now() {
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}

std::string code_text(const std::string& what, int code) {
  return "libfreenect: " + what + " failed (code " + std::to_string(code) + ")";
}

}  // namespace

float raw_to_metres(std::uint16_t raw) noexcept {
  if (raw == 0 || raw >= kRawMaxValid) return std::numeric_limits<float>::quiet_NaN();
  return static_cast<float>(1.0 / (kRawA * static_cast<double>(raw) + kRawB));
}

std::uint16_t metres_to_raw(double z) noexcept {
  if (!std::isfinite(z) || z <= 0.0) return kRawNoValue;
  const double r = std::round((1.0 / z - kRawB) / kRawA);
  if (!(r >= 1.0) || r >= static_cast<double>(kRawMaxValid)) return kRawNoValue;
  return static_cast<std::uint16_t>(r);
}

double raw_depth_step(double z) noexcept {
  return std::abs(kRawA) * z * z;
}

double raw_rounding_bound(double z) noexcept {
  // 1/z is rounded to the nearest multiple of |kRawA| (offset kRawB): |d(1/z)| <= |kRawA| / 2;
  // the larger depth error is on the far side: 1/(1/z - |a|/2) - z = (|a| z^2/2) / (1 - |a| z/2).
  const double h = 0.5 * std::abs(kRawA);
  return h * z * z / (1.0 - h * z);
}

RgbImage::RgbImage(int w, int h)
    : width(w), height(h), data(3 * static_cast<std::size_t>(w) * static_cast<std::size_t>(h), 0) {}

KinectError::KinectError(const std::string& what, int code)
    : std::runtime_error(what), code_(code) {}

struct KinectDriver::Impl {
  freenect_context* ctx = nullptr;
  freenect_device* dev = nullptr;
  bool depth_running = false;
  bool video_running = false;
  KinectDepthMode depth_mode = KinectDepthMode::kRaw11Bit;

  mutable std::mutex mutex;
  std::vector<std::uint16_t> depth;  // kPixels, as delivered
  std::vector<std::uint8_t> rgb;     // 3 * kPixels
  FrameInfo depth_info;
  FrameInfo video_info;

  static void on_depth(freenect_device* dev, void* data, std::uint32_t timestamp) {
    auto* self = static_cast<Impl*>(freenect_get_user(dev));
    if (self == nullptr || data == nullptr) return;
    const double now = steady_now();
    std::lock_guard<std::mutex> lock(self->mutex);
    std::memcpy(self->depth.data(), data, kPixels * sizeof(std::uint16_t));
    ++self->depth_info.sequence;
    self->depth_info.timestamp = timestamp;
    self->depth_info.host_time = now;
  }

  static void on_video(freenect_device* dev, void* data, std::uint32_t timestamp) {
    auto* self = static_cast<Impl*>(freenect_get_user(dev));
    if (self == nullptr || data == nullptr) return;
    const double now = steady_now();
    std::lock_guard<std::mutex> lock(self->mutex);
    std::memcpy(self->rgb.data(), data, 3 * kPixels);
    ++self->video_info.sequence;
    self->video_info.timestamp = timestamp;
    self->video_info.host_time = now;
  }

  void release() noexcept {
    if (dev != nullptr) {
      if (depth_running) freenect_stop_depth(dev);
      if (video_running) freenect_stop_video(dev);
      depth_running = video_running = false;
      freenect_close_device(dev);
      dev = nullptr;
    }
    if (ctx != nullptr) {
      freenect_shutdown(ctx);
      ctx = nullptr;
    }
  }
};

KinectDriver::KinectDriver(const KinectConfig& config)
    : impl_(std::make_unique<Impl>()), config_(config) {
  Impl& m = *impl_;
  m.depth_mode = config.depth_mode;
  m.depth.assign(kPixels, 0);
  m.rgb.assign(3 * kPixels, 0);
  try {
    int rc = freenect_init(&m.ctx, nullptr);
    if (rc < 0) throw KinectError(code_text("freenect_init", rc), rc);
    freenect_set_log_level(m.ctx, FREENECT_LOG_WARNING);
    // Camera only: the motor and audio subdevices are not used (and audio needs firmware).
    freenect_select_subdevices(m.ctx, FREENECT_DEVICE_CAMERA);
    const int n = freenect_num_devices(m.ctx);
    if (n < 0) throw KinectError(code_text("freenect_num_devices", n), n);
    if (config.device_index < 0 || config.device_index >= n)
      throw KinectError("libfreenect: no Kinect with index " + std::to_string(config.device_index) +
                            " (" + std::to_string(n) + " connected)",
                        -1);
    rc = freenect_open_device(m.ctx, &m.dev, config.device_index);
    if (rc < 0 || m.dev == nullptr) {
      m.dev = nullptr;
      throw KinectError(
          code_text("freenect_open_device(" + std::to_string(config.device_index) + ")", rc), rc);
    }
    freenect_set_user(m.dev, &m);

    if (config.depth) {
      const freenect_depth_format fmt = config.depth_mode == KinectDepthMode::kMillimetres
                                            ? FREENECT_DEPTH_MM
                                            : FREENECT_DEPTH_11BIT;
      const freenect_frame_mode mode = freenect_find_depth_mode(FREENECT_RESOLUTION_MEDIUM, fmt);
      if (!mode.is_valid || mode.width != kKinectWidth || mode.height != kKinectHeight ||
          static_cast<std::size_t>(mode.bytes) != kPixels * sizeof(std::uint16_t))
        throw KinectError(
            "libfreenect: no 640x480 depth mode of format " + std::to_string(static_cast<int>(fmt)),
            -1);
      rc = freenect_set_depth_mode(m.dev, mode);
      if (rc < 0) throw KinectError(code_text("freenect_set_depth_mode", rc), rc);
      freenect_set_depth_callback(m.dev, &Impl::on_depth);
      rc = freenect_start_depth(m.dev);
      if (rc < 0) throw KinectError(code_text("freenect_start_depth", rc), rc);
      m.depth_running = true;
    }
    if (config.video) {
      const freenect_frame_mode mode =
          freenect_find_video_mode(FREENECT_RESOLUTION_MEDIUM, FREENECT_VIDEO_RGB);
      if (!mode.is_valid || mode.width != kKinectWidth || mode.height != kKinectHeight ||
          static_cast<std::size_t>(mode.bytes) != 3 * kPixels)
        throw KinectError("libfreenect: no 640x480 RGB video mode", -1);
      rc = freenect_set_video_mode(m.dev, mode);
      if (rc < 0) throw KinectError(code_text("freenect_set_video_mode", rc), rc);
      freenect_set_video_callback(m.dev, &Impl::on_video);
      rc = freenect_start_video(m.dev);
      if (rc < 0) throw KinectError(code_text("freenect_start_video", rc), rc);
      m.video_running = true;
    }
  } catch (...) {
    m.release();
    throw;
  }
}

KinectDriver::~KinectDriver() {
  impl_->release();
}

Status KinectDriver::poll(double timeout_s) noexcept {
  Impl& m = *impl_;
  if (m.ctx == nullptr || (!m.depth_running && !m.video_running)) return Status::kNotReady;
  if (!(timeout_s >= 0.0)) timeout_s = 0.0;
  timeval tv{};
  const double whole = std::floor(timeout_s);
  tv.tv_sec = static_cast<decltype(tv.tv_sec)>(whole);
  tv.tv_usec = static_cast<decltype(tv.tv_usec)>(std::lround((timeout_s - whole) * 1e6));
  if (tv.tv_usec >= 1000000) {
    ++tv.tv_sec;
    tv.tv_usec -= 1000000;
  }
  const int rc = freenect_process_events_timeout(m.ctx, &tv);
  if (rc < 0) {
    last_error_ = rc;
    return Status::kIoError;
  }
  return Status::kOk;
}

Status KinectDriver::latest_raw_depth(std::vector<std::uint16_t>& out, FrameInfo* info) const {
  const Impl& m = *impl_;
  std::lock_guard<std::mutex> lock(m.mutex);
  if (m.depth_info.sequence == 0) return Status::kNotReady;
  out.resize(kPixels);  // no-op when already the right size
  std::memcpy(out.data(), m.depth.data(), kPixels * sizeof(std::uint16_t));
  if (info != nullptr) *info = m.depth_info;
  return Status::kOk;
}

Status KinectDriver::latest_depth(perception::DepthImage& out, FrameInfo* info) const {
  const Impl& m = *impl_;
  std::lock_guard<std::mutex> lock(m.mutex);
  if (m.depth_info.sequence == 0) return Status::kNotReady;
  if (out.width != kKinectWidth || out.height != kKinectHeight || out.data.size() != kPixels)
    out = perception::DepthImage(kKinectWidth, kKinectHeight);
  if (m.depth_mode == KinectDepthMode::kMillimetres) {
    const float nan = std::numeric_limits<float>::quiet_NaN();
    for (std::size_t i = 0; i < kPixels; ++i) {
      const std::uint16_t mm = m.depth[i];
      out.data[i] = (mm == FREENECT_DEPTH_MM_NO_VALUE || mm > FREENECT_DEPTH_MM_MAX_VALUE)
                        ? nan
                        : static_cast<float>(mm) * 0.001f;
    }
  } else {
    for (std::size_t i = 0; i < kPixels; ++i) out.data[i] = raw_to_metres(m.depth[i]);
  }
  if (info != nullptr) *info = m.depth_info;
  return Status::kOk;
}

Status KinectDriver::latest_rgb(RgbImage& out, FrameInfo* info) const {
  const Impl& m = *impl_;
  std::lock_guard<std::mutex> lock(m.mutex);
  if (m.video_info.sequence == 0) return Status::kNotReady;
  if (out.width != kKinectWidth || out.height != kKinectHeight || out.data.size() != 3 * kPixels)
    out = RgbImage(kKinectWidth, kKinectHeight);
  std::memcpy(out.data.data(), m.rgb.data(), 3 * kPixels);
  if (info != nullptr) *info = m.video_info;
  return Status::kOk;
}

Status KinectDriver::accelerometer(Eigen::Vector3d& mps2) noexcept {
  Impl& m = *impl_;
  if (m.dev == nullptr) return Status::kNotReady;
  const int rc = freenect_update_tilt_state(m.dev);
  if (rc < 0) {
    last_error_ = rc;
    return Status::kIoError;
  }
  freenect_raw_tilt_state* state = freenect_get_tilt_state(m.dev);
  if (state == nullptr) return Status::kIoError;
  double x = 0.0, y = 0.0, z = 0.0;
  freenect_get_mks_accel(state, &x, &y, &z);
  mps2 = {x, y, z};
  return Status::kOk;
}

void KinectDriver::stop() noexcept {
  Impl& m = *impl_;
  if (m.dev == nullptr) return;
  if (m.depth_running) freenect_stop_depth(m.dev);
  if (m.video_running) freenect_stop_video(m.dev);
  m.depth_running = m.video_running = false;
}

FrameInfo KinectDriver::depth_info() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->depth_info;
}

FrameInfo KinectDriver::video_info() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->video_info;
}

std::string KinectDriver::library_path() {
  return detail::library_of(&freenect_init);
}

}  // namespace skinaid::hw
