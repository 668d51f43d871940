#pragma once
//! \file openni2.hpp
//! Depth camera driver on the real OpenNI2 C++ API (issue 6; optional: built when the CMake
//! option SKINAID_WITH_OPENNI2 is ON, which then defines SKINAID_HAVE_OPENNI2=1 for users of
//! skinaid::hw). OpenNI2 stays private to skinaid::hw: this header does not include OpenNI.h.
//!
//! Devices: any device OpenNI2 has a driver for (PrimeSense / Asus Xtion / Kinect-through-
//! freenect2-driver ...: PS1080, PSLink), or an `.oni` recording, which OpenNI2 plays back
//! through its OniFile driver; the URI is then the file path.
//!
//! Depth: the stream runs in a DEPTH_1_MM (or DEPTH_100_UM) mode of the requested size and rate;
//! a pixel value d is converted to z = d * 0.001 m (or d * 0.0001 m), and 0 (OpenNI2's "no
//! depth") becomes NaN. Intrinsics follow OpenNI2's own depth-to-world conversion
//! (CoordinateConverter::convertDepthToWorld) from the stream's horizontal / vertical field of
//! view hfov, vfov [rad]: fx = width / (2 tan(hfov / 2)), fy = height / (2 tan(vfov / 2)),
//! cx = width / 2, cy = height / 2, with y down (OpenNI2's world y is up).
//!
//! Driver repository (Debian 12, OpenNI2 2.2.0.33): the configuration file is fixed at
//! /etc/openni2/OpenNI.ini (no OpenNI.ini is read from the working directory, and there is no
//! OPENNI2_DRIVERS_PATH variable); OpenNI2 loads every `lib*.so.0` in `OpenNI2/Drivers` next to
//! the libOpenNI2.so.0 the process loaded (dladdr path, not resolved through symlinks), i.e.
//! /usr/lib/x86_64-linux-gnu/OpenNI2/Drivers. To use other drivers, put a symlink to
//! libOpenNI2.so.0 into a directory D with D/OpenNI2/Drivers/ holding the drivers and start the
//! process with LD_LIBRARY_PATH=D (the tests do this, with their RUNPATH). library_path() tells
//! which libOpenNI2 was loaded.
//!
//! Recordings: OpenNI2's Recorder writes `.oni` files (start_recording(); lossless 16z depth);
//! OniFile plays them back with frame indices renumbered from 1 and timestamps rebased to the
//! first recorded frame. Teardown of a playback device closes the device before destroying its
//! streams, to stay clear of a race in Debian's OniFile 2.2.0.33 (its player thread walks the
//! stream list unlocked; see Impl::release in openni2.cpp).

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "skinaid/core/diagnostics.hpp"
#include "skinaid/core/status.hpp"
#include "skinaid/hw/kinect.hpp"
#include "skinaid/perception/camera.hpp"
#include "skinaid/perception/depth_image.hpp"

namespace skinaid::hw {

//! Depth pixel unit of the requested mode.
enum class OpenNI2DepthUnit : std::uint8_t {
  kMillimetre,     //!< PIXEL_FORMAT_DEPTH_1_MM: z = d * 1e-3 [m]
  kHundredMicron,  //!< PIXEL_FORMAT_DEPTH_100_UM: z = d * 1e-4 [m]
};

//! Driver settings.
struct OpenNI2Config {
  //! Device URI (as OpenNI2 enumerates it, e.g. "1d27/0601@2/3"), or the path of an `.oni`
  //! recording; empty: the first device OpenNI2 finds (openni::ANY_DEVICE).
  std::string uri;
  int width = 640;   //!< depth mode width [px]
  int height = 480;  //!< depth mode height [px]
  int fps = 30;      //!< depth mode frame rate [Hz]; 0 accepts any rate of that size and unit
  OpenNI2DepthUnit unit = OpenNI2DepthUnit::kMillimetre;
  //! Also start the colour stream (RGB888, same size as the depth mode, first matching rate);
  //! ConfigError when the device has no colour sensor or no such mode.
  bool colour = false;
  //! Depth-to-colour registration (IMAGE_REGISTRATION_DEPTH_TO_COLOR); needs `colour`;
  //! ConfigError when the device does not support it.
  bool registration = false;
  //! Recordings only: playback speed as a ratio of the recorded rate; 0 = as fast as frames can
  //! be read (OpenNI2's "fastest"), -1 = manual (one frame per read).
  double playback_speed = 1.0;
  //! Recordings only: start again at the end (false: reads time out after the last frame).
  bool playback_repeat = false;
};

//! What is known about a frame.
struct OpenNI2FrameInfo {
  std::uint64_t sequence = 0;   //!< frames read on this stream so far (1 = first)
  int frame_index = 0;          //!< the device's frame index (VideoFrameRef::getFrameIndex)
  std::uint64_t timestamp = 0;  //!< device timestamp [us] (VideoFrameRef::getTimestamp)
  double host_time = 0.0;       //!< read time, steady clock [s]
};

//! One OpenNI2 device's depth stream (and optionally its colour stream). The constructor
//! initialises OpenNI2, opens the device, selects the modes, applies registration and playback
//! settings and starts the streams; the destructor stops them, closes the device and shuts
//! OpenNI2 down (OpenNI2 counts initialisations, so several drivers may coexist).
//! read_depth() / read_colour() never throw and allocate nothing themselves once `out` has the
//! stream's size; OpenNI2 may allocate inside (up to one list node per frame released on the
//! reading thread, its FrameManager's pool). One thread per driver.
class OpenNI2Depth {
 public:
  //! Throws ConfigError (file: "openni2:<uri>", or "openni2:<any device>") when OpenNI2 does not
  //! initialise (with openni::OpenNI::getExtendedError()), when there is no device, the URI is
  //! unknown or cannot be opened, the device has no depth (or requested colour) sensor, the
  //! requested mode is missing (the message lists the modes the sensor offers), or registration
  //! is not supported.
  explicit OpenNI2Depth(const OpenNI2Config& config = {});
  ~OpenNI2Depth();
  OpenNI2Depth(const OpenNI2Depth&) = delete;
  OpenNI2Depth& operator=(const OpenNI2Depth&) = delete;

  //! Wait up to `timeout_s` [s] for the next depth frame and convert it into `out` [m] (NaN =
  //! no depth). kOk; kTimeout when no frame arrived in time (also the end of a recording played
  //! without repeat); kIoError when OpenNI2 fails to read (last_error() holds its status);
  //! kSizeMismatch when the frame is not of the selected mode (out is left unchanged);
  //! kNotReady after stop().
  Status read_depth(perception::DepthImage& out, OpenNI2FrameInfo* info = nullptr,
                    double timeout_s = 1.0) noexcept;
  //! The same for the colour stream (RGB888); kNotReady when no colour stream runs.
  Status read_colour(RgbImage& out, OpenNI2FrameInfo* info = nullptr,
                     double timeout_s = 1.0) noexcept;

  //! Stop the streams (idempotent); the destructor also does it.
  void stop() noexcept;

  //! Record the running streams into an `.oni` file with OpenNI2's Recorder (lossless), from now
  //! until stop_recording() or destruction; frames are recorded as OpenNI2 receives them, read
  //! or not. Setup call: throws ConfigError when the recorder cannot be created or started.
  void start_recording(const std::string& oni_path);
  //! Stop and close the recording (idempotent).
  void stop_recording() noexcept;

  //! Pinhole intrinsics of the depth stream (see the file comment) [px].
  const perception::Intrinsics& intrinsics() const noexcept;
  //! A camera model for perception::DepthMapper: these intrinsics, range from the stream's
  //! minimum / maximum pixel values (converted to metres), rate from the mode, no noise model,
  //! no quantisation; name "openni2:<device name>".
  const perception::DepthCameraModel& camera_model() const noexcept;
  double horizontal_fov() const noexcept;  //!< depth stream [rad]
  double vertical_fov() const noexcept;    //!< depth stream [rad]
  //! Depth per pixel unit [m] (1e-3 or 1e-4).
  double depth_scale() const noexcept;
  bool has_colour() const noexcept;   //!< the colour stream runs
  bool registered() const noexcept;   //!< depth-to-colour registration is on
  bool is_playback() const noexcept;  //!< the device is a recording (OniFile)
  //! Recordings: the number of depth frames in the file (PlaybackControl::getNumberOfFrames);
  //! 0 for a live device.
  int playback_frames() const noexcept;
  const std::string& uri() const noexcept;     //!< the opened device's URI
  const std::string& name() const noexcept;    //!< its name (DeviceInfo::getName)
  const std::string& vendor() const noexcept;  //!< its vendor (DeviceInfo::getVendor)
  //! The depth modes the sensor offers, e.g. "640x480 1mm 30Hz".
  const std::vector<std::string>& depth_modes() const noexcept;
  //! OpenNI2 status (openni::Status) of the last failed read (0: none).
  int last_error() const noexcept { return last_error_; }

  //! URIs of the devices OpenNI2 enumerates (initialises and shuts down OpenNI2; an `.oni`
  //! file is never listed). Throws ConfigError when OpenNI2 does not initialise.
  static std::vector<std::string> device_uris();
  //! Path of the libOpenNI2 shared object loaded by this process (dladdr); empty if unknown.
  static std::string library_path();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  int last_error_ = 0;
};

}  // namespace skinaid::hw
