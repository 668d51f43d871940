#pragma once
//! \file kinect.hpp
//! Kinect v1 (Xbox 360) driver on the real libfreenect C API (issue 6), plus the raw-depth
//! conversion it uses. libfreenect stays private to skinaid::hw: this header does not include
//! libfreenect.h.
//!
//! Depth conversion (11-bit mode). The device delivers an 11-bit disparity code `raw` per pixel
//! (0..2047; 2047 = FREENECT_DEPTH_RAW_NO_VALUE, no return). We convert it to depth z [m] with
//! the inverse-linear fit of N. Burrus' Kinect calibration, as published on the ROS
//! kinect_calibration pages and the OpenKinect wiki "Imaging Information" page:
//!
//!   z(raw) = 1 / (kRawA * raw + kRawB),  kRawA = -0.0030711016 1/m, kRawB = 3.3309495161 1/m
//!
//! and invert it exactly for the recorder: raw(z) = round((1/z - kRawB) / kRawA). 1/z is linear
//! in raw (disparity), so the depth step between consecutive codes is dz = |kRawA| z^2: 3.1 mm at
//! 1 m, 12.3 mm at 2 m, 49 mm at 4 m. This is a generic fit, not the unit's factory calibration:
//! libfreenect's own conversion (FREENECT_DEPTH_MM / FREENECT_DEPTH_REGISTERED, which use the
//! registration tables read from the device) is more accurate on a real Kinect and is offered
//! as KinectDepthMode::kMillimetres. Codes 0 and 2047, and codes >= kRawMaxValid (where the fit's
//! denominator is <= 0 or z > ~9.4 m), are invalid (NaN).
//!
//! fakenect: Debian's libfreenect 0.5.3 ships a fakenect libfreenect.so that replays a recorded
//! directory (FAKENECT_PATH, see fakenect_recorder.hpp) through this same API. That version
//! supports only FREENECT_RESOLUTION_MEDIUM with FREENECT_DEPTH_11BIT and FREENECT_VIDEO_RGB
//! (freenect_find_depth_mode() asserts on anything else, aborting the process), has no
//! registration functions, ignores the process_events timeout and returns -1 from
//! freenect_process_events() once the recording is exhausted. Use kRaw11Bit with fakenect.

#include <Eigen/Core>

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "skinaid/core/status.hpp"
#include "skinaid/perception/depth_image.hpp"

namespace skinaid::hw {

//! Kinect v1 depth and video frame size at FREENECT_RESOLUTION_MEDIUM [px].
inline constexpr int kKinectWidth = 640;
inline constexpr int kKinectHeight = 480;
//! Raw 11-bit code meaning "no return" (FREENECT_DEPTH_RAW_NO_VALUE).
inline constexpr std::uint16_t kRawNoValue = 2047;
//! First raw code treated as invalid by the conversion: z(1050) = 9.41 m, beyond any usable
//! return (the fit diverges at raw = 1084.6).
inline constexpr std::uint16_t kRawMaxValid = 1050;
//! Coefficients of z = 1 / (kRawA raw + kRawB) [1/m per code, 1/m] (see the file comment).
inline constexpr double kRawA = -0.0030711016;
inline constexpr double kRawB = 3.3309495161;
//! Device frame timestamp clock [Hz]: the Kinect v1 stamps frames with a 60 MHz counter that
//! wraps at 2^32 (libfreenect PR #465, issue #681).
inline constexpr double kTimestampHz = 60e6;

//! Depth [m] of a raw 11-bit code; NaN for 0, 2047 and codes >= kRawMaxValid.
float raw_to_metres(std::uint16_t raw) noexcept;
//! The raw 11-bit code whose depth is nearest to z [m] (exact inverse of raw_to_metres up to
//! rounding); kRawNoValue when z is not finite, <= 0, or its nearest code is 0 or >= kRawMaxValid
//! (representable: about 0.30 m .. 9.1 m).
std::uint16_t metres_to_raw(double z) noexcept;
//! Depth step between consecutive raw codes at depth z [m]: |kRawA| z^2 [m] (to first order).
//! Rounding to the nearest code moves a depth z by at most
//! (|kRawA| z^2 / 2) / (1 - |kRawA| z / 2), i.e. half this step plus 0.6 % at 4 m: see
//! raw_rounding_bound().
double raw_depth_step(double z) noexcept;
//! The exact bound on |raw_to_metres(metres_to_raw(z)) - z| [m] for a representable depth z [m]
//! (without the float rounding of the result, ~z * 6e-8): (|kRawA| z^2 / 2) / (1 - |kRawA| z / 2).
double raw_rounding_bound(double z) noexcept;

//! An RGB image: row-major 8-bit R, G, B triplets, `data[3 * (v * width + u) + c]`.
struct RgbImage {
  int width = 0;                   //!< [px]
  int height = 0;                  //!< [px]
  std::vector<std::uint8_t> data;  //!< 3 * width * height bytes

  RgbImage() = default;
  RgbImage(int w, int h);  //!< black image
};

//! Setup failure: libfreenect returned an error, or no device was found. code() is the
//! libfreenect return value (negative; -1 when the failure was "no device").
class KinectError : public std::runtime_error {
 public:
  KinectError(const std::string& what, int code);
  int code() const noexcept { return code_; }

 private:
  int code_;
};

//! Depth stream format.
enum class KinectDepthMode : std::uint8_t {
  kRaw11Bit,     //!< FREENECT_DEPTH_11BIT, converted with raw_to_metres (works under fakenect)
  kMillimetres,  //!< FREENECT_DEPTH_MM (libfreenect's per-device conversion; 0 = no value).
                 //!< Real device only: Debian's fakenect 0.5.3 aborts on this mode.
};

//! Driver settings.
struct KinectConfig {
  int device_index = 0;  //!< freenect_open_device index (0: the first Kinect)
  bool depth = true;     //!< start the depth stream
  bool video = true;     //!< start the RGB stream (FREENECT_VIDEO_RGB, 640x480)
  KinectDepthMode depth_mode = KinectDepthMode::kRaw11Bit;
};

//! What is known about the latest frame of a stream.
struct FrameInfo {
  std::uint64_t sequence = 0;   //!< frames received on this stream so far (1 = first)
  std::uint32_t timestamp = 0;  //!< device timestamp [ticks of kTimestampHz], wraps at 2^32
  double host_time = 0.0;       //!< receive time, steady clock [s]
};

//! One Kinect through libfreenect: init, open, set modes, start streams in the constructor;
//! stop, close and shutdown in the destructor. poll() runs libfreenect's event loop once; the
//! callbacks copy each frame into buffers preallocated at construction, so poll() and the
//! latest_*() calls allocate nothing (latest_*() resize their output only when its size
//! differs). poll() and latest_*() may be called from different threads (a mutex guards the
//! buffers); poll() itself must be called from one thread. libfreenect's context is
//! process-global under fakenect: one driver per process.
class KinectDriver {
 public:
  //! Throws KinectError (with the libfreenect code) when init, open, a mode or a stream start
  //! fails, or when no Kinect is connected.
  explicit KinectDriver(const KinectConfig& config = {});
  ~KinectDriver();
  KinectDriver(const KinectDriver&) = delete;
  KinectDriver& operator=(const KinectDriver&) = delete;

  //! Process libfreenect events for up to `timeout_s` [s] (the real library; fakenect ignores
  //! the timeout and handles one recorded file per call, sleeping to keep the recorded rate).
  //! kOk, or kIoError when libfreenect reports an error (last_error() holds its code; under
  //! fakenect this is also the end of the recording), kNotReady after stop().
  Status poll(double timeout_s = 0.1) noexcept;

  //! The latest depth frame in metres (NaN = no value), kinect geometry 640x480. kNotReady
  //! until the first depth frame arrives. `info`, when given, describes the frame.
  Status latest_depth(perception::DepthImage& out, FrameInfo* info = nullptr) const;
  //! The latest raw depth frame as delivered (11-bit codes or millimetres, per depth_mode()).
  Status latest_raw_depth(std::vector<std::uint16_t>& out, FrameInfo* info = nullptr) const;
  //! The latest RGB frame; kNotReady until the first video frame arrives.
  Status latest_rgb(RgbImage& out, FrameInfo* info = nullptr) const;

  //! Accelerometer reading [m/s^2] in the device's accelerometer axes (freenect_get_mks_accel;
  //! under fakenect: the last recorded `a-*.dump`, zeros before the first).
  Status accelerometer(Eigen::Vector3d& mps2) noexcept;

  //! Stop both streams (idempotent); the destructor also does it.
  void stop() noexcept;

  //! Info about the latest frames, without copying them.
  FrameInfo depth_info() const;
  FrameInfo video_info() const;
  KinectDepthMode depth_mode() const noexcept { return config_.depth_mode; }
  //! Return value of the last failed libfreenect call in poll() (0: none).
  int last_error() const noexcept { return last_error_; }

  //! Path of the libfreenect shared object actually loaded by this process (dladdr of
  //! freenect_init), e.g. ".../fakenect/libfreenect.so.0.5" under fakenect; empty if unknown.
  static std::string library_path();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  KinectConfig config_;
  int last_error_ = 0;
};

}  // namespace skinaid::hw
