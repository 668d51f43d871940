// Test-only OpenNI2 device driver (issue 6): an emulated depth camera at OpenNI2's real driver
// interface (Driver/OniDriverAPI.h: DriverBase / DeviceBase / StreamBase, exported with
// ONI_EXPORT_DRIVER). OpenNI2 loads it from its driver repository like PS1080 or OniFile; the
// frames it streams come from a file the test writes (sim_format.hpp). URIs:
// "skinaid-sim://<frame file>"; the file named by $SKINAID_OPENNI2_SIM is announced at
// initialisation (so ANY_DEVICE finds it).
//
// Device model: one depth sensor offering the file's modes (frames only in the file's own mode:
// setting another one is refused with ONI_STATUS_NOT_SUPPORTED; no cropping, no mirroring),
// optionally an RGB888 colour sensor of the same size, depth-to-colour registration when the file
// says so (the frames are served unchanged: the file holds what the registered camera sees). Each
// started stream runs a device-clock thread delivering a frame every 1/fps s, looping over the
// file's frames.
#define XN_NEW(type, arg) new type(arg)
#define XN_DELETE(p) delete (p)
#include <Driver/OniDriverAPI.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <thread>

#include "sim_format.hpp"

namespace {

using skinaid::test::oni_sim::Sequence;
namespace sim = skinaid::test::oni_sim;

std::string path_of(const char* uri) {
  if (uri == nullptr) return {};
  const std::string u = uri;
  const std::string p = sim::kUriPrefix;
  return u.compare(0, p.size(), p) == 0 ? u.substr(p.size()) : std::string();
}

class SimStream : public oni::driver::StreamBase {
 public:
  SimStream(std::shared_ptr<const Sequence> seq, OniSensorType type)
      : seq_(std::move(seq)), type_(type) {
    mode_.resolutionX = static_cast<int>(seq_->width);
    mode_.resolutionY = static_cast<int>(seq_->height);
    mode_.fps = static_cast<int>(seq_->fps);
    mode_.pixelFormat = type == ONI_SENSOR_DEPTH ? static_cast<OniPixelFormat>(seq_->pixel_format)
                                                 : ONI_PIXEL_FORMAT_RGB888;
  }
  ~SimStream() override { stop(); }

  OniStatus start() override {
    stop();
    running_ = true;
    thread_ = std::thread([this] { run(); });
    return ONI_STATUS_OK;
  }
  void stop() override {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      running_ = false;
    }
    cv_.notify_all();
    if (thread_.joinable()) thread_.join();
  }

  OniBool isPropertySupported(int id) override {
    switch (id) {
      case ONI_STREAM_PROPERTY_VIDEO_MODE:
      case ONI_STREAM_PROPERTY_HORIZONTAL_FOV:
      case ONI_STREAM_PROPERTY_VERTICAL_FOV:
      case ONI_STREAM_PROPERTY_STRIDE:
      case ONI_STREAM_PROPERTY_MIRRORING:
      case ONI_STREAM_PROPERTY_CROPPING:
        return TRUE;
      case ONI_STREAM_PROPERTY_MIN_VALUE:
      case ONI_STREAM_PROPERTY_MAX_VALUE:
        return type_ == ONI_SENSOR_DEPTH;
      default:
        return FALSE;
    }
  }

  OniStatus getProperty(int id, void* data, int* size) override {
    switch (id) {
      case ONI_STREAM_PROPERTY_VIDEO_MODE:
        return put(mode_, data, size);
      case ONI_STREAM_PROPERTY_HORIZONTAL_FOV:
        return put(seq_->hfov, data, size);
      case ONI_STREAM_PROPERTY_VERTICAL_FOV:
        return put(seq_->vfov, data, size);
      case ONI_STREAM_PROPERTY_STRIDE:
        return put(static_cast<int>(seq_->width) * bytes_per_pixel(), data, size);
      case ONI_STREAM_PROPERTY_MIRRORING:
        return put(static_cast<OniBool>(FALSE), data, size);
      case ONI_STREAM_PROPERTY_CROPPING: {
        // No cropping (OniFile's player needs the property in a recording to play it back).
        OniCropping none{};
        none.enabled = FALSE;
        return put(none, data, size);
      }
      case ONI_STREAM_PROPERTY_MIN_VALUE:
        if (type_ != ONI_SENSOR_DEPTH) break;
        return put(static_cast<int>(seq_->min_value), data, size);
      case ONI_STREAM_PROPERTY_MAX_VALUE:
        if (type_ != ONI_SENSOR_DEPTH) break;
        return put(static_cast<int>(seq_->max_value), data, size);
      default:
        break;
    }
    return ONI_STATUS_NOT_SUPPORTED;
  }

  OniStatus setProperty(int id, const void* data, int size) override {
    if (id == ONI_STREAM_PROPERTY_VIDEO_MODE && size == static_cast<int>(sizeof(OniVideoMode))) {
      OniVideoMode m;
      std::memcpy(&m, data, sizeof(m));
      const bool same = m.resolutionX == mode_.resolutionX && m.resolutionY == mode_.resolutionY &&
                        m.fps == mode_.fps && m.pixelFormat == mode_.pixelFormat;
      return same ? ONI_STATUS_OK : ONI_STATUS_NOT_SUPPORTED;
    }
    if (id == ONI_STREAM_PROPERTY_MIRRORING) return ONI_STATUS_OK;
    if (id == ONI_STREAM_PROPERTY_CROPPING && size == static_cast<int>(sizeof(OniCropping))) {
      OniCropping c;
      std::memcpy(&c, data, sizeof(c));
      return c.enabled ? ONI_STATUS_NOT_SUPPORTED : ONI_STATUS_OK;
    }
    return ONI_STATUS_NOT_SUPPORTED;
  }

 private:
  template <class T>
  static OniStatus put(const T& v, void* data, int* size) {
    if (data == nullptr || size == nullptr || *size < static_cast<int>(sizeof(T)))
      return ONI_STATUS_BAD_PARAMETER;
    std::memcpy(data, &v, sizeof(T));
    *size = static_cast<int>(sizeof(T));
    return ONI_STATUS_OK;
  }
  int bytes_per_pixel() const { return type_ == ONI_SENSOR_DEPTH ? 2 : 3; }

  void run() {
    const auto t0 = std::chrono::steady_clock::now();
    const std::size_t n = seq_->depth.size();
    const std::size_t px = static_cast<std::size_t>(seq_->width) * seq_->height;
    const std::size_t bytes = px * static_cast<std::size_t>(bytes_per_pixel());
    for (std::uint64_t i = 0;; ++i) {
      {
        // The device clock: frame i is due at i / fps.
        std::unique_lock<std::mutex> lock(mutex_);
        const auto due = t0 + std::chrono::microseconds(i * 1000000ull / seq_->fps);
        if (cv_.wait_until(lock, due, [this] { return !running_; })) return;
      }
      OniFrame* frame = getServices().acquireFrame();
      if (frame == nullptr) continue;
      const std::size_t k = static_cast<std::size_t>(i % n);
      const void* src = type_ == ONI_SENSOR_DEPTH ? static_cast<const void*>(seq_->depth[k].data())
                                                  : static_cast<const void*>(seq_->rgb[k].data());
      if (frame->dataSize >= static_cast<int>(bytes)) std::memcpy(frame->data, src, bytes);
      frame->dataSize = static_cast<int>(bytes);
      frame->sensorType = type_;
      frame->timestamp = i * 1000000ull / seq_->fps;
      frame->frameIndex = static_cast<int>(i + 1);
      frame->width = mode_.resolutionX;
      frame->height = mode_.resolutionY;
      frame->videoMode = mode_;
      frame->croppingEnabled = FALSE;
      frame->cropOriginX = frame->cropOriginY = 0;
      frame->stride = mode_.resolutionX * bytes_per_pixel();
      raiseNewFrame(frame);
      getServices().releaseFrame(frame);
    }
  }

  std::shared_ptr<const Sequence> seq_;
  OniSensorType type_;
  OniVideoMode mode_{};
  std::mutex mutex_;
  std::condition_variable cv_;
  bool running_ = false;
  std::thread thread_;
};

class SimDevice : public oni::driver::DeviceBase {
 public:
  explicit SimDevice(std::shared_ptr<const Sequence> seq) : seq_(std::move(seq)) {
    for (const sim::Mode& m : seq_->modes) {
      OniVideoMode v{};
      v.pixelFormat = static_cast<OniPixelFormat>(m.pixel_format);
      v.resolutionX = static_cast<int>(m.width);
      v.resolutionY = static_cast<int>(m.height);
      v.fps = static_cast<int>(m.fps);
      depth_modes_.push_back(v);
    }
    OniVideoMode c{};
    c.pixelFormat = ONI_PIXEL_FORMAT_RGB888;
    c.resolutionX = static_cast<int>(seq_->width);
    c.resolutionY = static_cast<int>(seq_->height);
    c.fps = static_cast<int>(seq_->fps);
    colour_modes_.push_back(c);
    sensors_[0] =
        OniSensorInfo{ONI_SENSOR_DEPTH, static_cast<int>(depth_modes_.size()), depth_modes_.data()};
    sensors_[1] = OniSensorInfo{ONI_SENSOR_COLOR, 1, colour_modes_.data()};
  }

  OniStatus getSensorInfoList(OniSensorInfo** infos, int* count) override {
    *infos = sensors_;
    *count = seq_->colour ? 2 : 1;
    return ONI_STATUS_OK;
  }
  oni::driver::StreamBase* createStream(OniSensorType type) override {
    if (type == ONI_SENSOR_DEPTH || (type == ONI_SENSOR_COLOR && seq_->colour))
      return new SimStream(seq_, type);
    return nullptr;
  }
  void destroyStream(oni::driver::StreamBase* s) override { delete s; }

  OniBool isImageRegistrationModeSupported(OniImageRegistrationMode mode) override {
    return mode == ONI_IMAGE_REGISTRATION_OFF ||
           (mode == ONI_IMAGE_REGISTRATION_DEPTH_TO_COLOR && seq_->registration && seq_->colour);
  }
  OniBool isPropertySupported(int id) override {
    return id == ONI_DEVICE_PROPERTY_IMAGE_REGISTRATION;
  }
  OniStatus getProperty(int id, void* data, int* size) override {
    if (id != ONI_DEVICE_PROPERTY_IMAGE_REGISTRATION || data == nullptr || size == nullptr ||
        *size < static_cast<int>(sizeof(OniImageRegistrationMode)))
      return ONI_STATUS_NOT_SUPPORTED;
    std::memcpy(data, &registration_, sizeof(registration_));
    *size = sizeof(registration_);
    return ONI_STATUS_OK;
  }
  OniStatus setProperty(int id, const void* data, int size) override {
    if (id != ONI_DEVICE_PROPERTY_IMAGE_REGISTRATION ||
        size != static_cast<int>(sizeof(OniImageRegistrationMode)))
      return ONI_STATUS_NOT_SUPPORTED;
    OniImageRegistrationMode m;
    std::memcpy(&m, data, sizeof(m));
    if (!isImageRegistrationModeSupported(m)) return ONI_STATUS_NOT_SUPPORTED;
    registration_ = m;
    return ONI_STATUS_OK;
  }

 private:
  std::shared_ptr<const Sequence> seq_;
  std::vector<OniVideoMode> depth_modes_, colour_modes_;
  OniSensorInfo sensors_[2]{};
  OniImageRegistrationMode registration_ = ONI_IMAGE_REGISTRATION_OFF;
};

class SimDriver : public oni::driver::DriverBase {
 public:
  explicit SimDriver(OniDriverServices* services) : DriverBase(services) {}

  OniStatus initialize(oni::driver::DeviceConnectedCallback connected,
                       oni::driver::DeviceDisconnectedCallback disconnected,
                       oni::driver::DeviceStateChangedCallback changed, void* cookie) override {
    const OniStatus rc = DriverBase::initialize(connected, disconnected, changed, cookie);
    if (rc != ONI_STATUS_OK) return rc;
    const char* env = std::getenv(sim::kEnvFile);
    if (env != nullptr && *env != '\0') {
      Sequence s;
      if (sim::read_sequence(env, s)) announce(std::string(sim::kUriPrefix) + env);
    }
    return ONI_STATUS_OK;
  }

  OniStatus tryDevice(const char* uri) override {
    const std::string path = path_of(uri);
    Sequence s;
    if (path.empty() || !sim::read_sequence(path, s)) return ONI_STATUS_ERROR;
    announce(uri);
    return ONI_STATUS_OK;
  }

  oni::driver::DeviceBase* deviceOpen(const char* uri, const char* /*mode*/) override {
    const std::string path = path_of(uri);
    auto seq = std::make_shared<Sequence>();
    if (path.empty() || !sim::read_sequence(path, *seq)) {
      getServices().errorLoggerAppend("skinaid sim: cannot read frame file '%s'", path.c_str());
      return nullptr;
    }
    return new SimDevice(std::move(seq));
  }
  void deviceClose(oni::driver::DeviceBase* device) override { delete device; }
  void shutdown() override {}

 private:
  void announce(const std::string& uri) {
    if (!announced_.insert(uri).second) return;
    OniDeviceInfo info{};
    std::strncpy(info.uri, uri.c_str(), sizeof(info.uri) - 1);
    std::strncpy(info.vendor, "skinaid", sizeof(info.vendor) - 1);
    std::strncpy(info.name, "OpenNI2 sim depth camera", sizeof(info.name) - 1);
    deviceConnected(&info);
  }
  std::set<std::string> announced_;
};

}  // namespace

ONI_EXPORT_DRIVER(SimDriver)
