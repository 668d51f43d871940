#pragma once
//! \file fakenect_recorder.hpp
//! Writes a fakenect dataset (the directory that libfreenect's `record` tool produces and that
//! fakenect's libfreenect.so replays through the real libfreenect API, FAKENECT_PATH) from
//! simulated frames.
//!
//! Format (as read by fakenect 0.5.3, fakenect/fakenect.c; written by fakenect/record.c):
//!  - `INDEX.txt`: one file name per line, in playback order. fakenect parses each name with
//!    sscanf("%c-%lf-%u-%*s"): type character, recording time [s] (double, used to sleep between
//!    entries so playback keeps the recorded rate), device timestamp [60 MHz ticks] (passed to
//!    the callback unchanged).
//!  - `d-<time>-<timestamp>.pgm`: header line "P5 640 480 65535\n", then 640*480 uint16 raw
//!    11-bit depth codes in the HOST byte order (record.c fwrite()s the callback buffer and
//!    fakenect memcpy()s the bytes after the first newline straight into the depth buffer; so,
//!    despite the PGM header, these are not big-endian PGM samples). We write little-endian
//!    (x86, where Debian's fakenect runs).
//!  - `r-<time>-<timestamp>.ppm`: header line "P6 640 480 255\n", then 640*480 RGB triplets.
//!  - `a-<time>-<timestamp>.dump`: the raw bytes of a freenect_raw_tilt_state (accelerometer
//!    counts, FREENECT_COUNTS_PER_G = 819 per g; tilt angle, tilt status).
//! No `device.json` (registration info) is written: fakenect 0.5.3 does not read one.
//!
//! Depth: metres -> raw 11-bit codes with metres_to_raw (kinect.hpp), so that a KinectDriver in
//! KinectDepthMode::kRaw11Bit returns raw_to_metres(metres_to_raw(z)): z within half a raw step.
//! NaN (and depths the 11-bit code cannot represent) become 2047 (no value).

#include <Eigen/Core>

#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

#include "skinaid/hw/kinect.hpp"
#include "skinaid/perception/depth_image.hpp"

namespace skinaid::hw {

//! Recorder settings.
struct FakenectRecorderConfig {
  double rate = 30.0;       //!< frame rate [Hz] > 0: frame k is stamped start_time + k / rate
  double start_time = 1.0;  //!< recording time of frame 0 [s] > 0 (fakenect treats 0 as unset)
  std::uint32_t start_timestamp = 0;  //!< device timestamp of frame 0 [60 MHz ticks]
  //! Offset of the RGB entry after its depth frame [s], >= 0 and < 1/rate (the device's streams
  //! are not simultaneous; fakenect sleeps this long between the two files).
  double video_offset = 0.001;
  bool overwrite = false;  //!< false: refuse a directory that already has an INDEX.txt
};

//! Writes one dataset directory. Not thread-safe.
class FakenectRecorder {
 public:
  //! Creates `dir` (and parents) if needed. Throws std::runtime_error when the directory
  //! cannot be created or written, when it already holds an INDEX.txt and !overwrite (with
  //! overwrite, the old INDEX.txt and d-/r-/a- files are removed), or for an invalid config.
  explicit FakenectRecorder(const std::string& dir, const FakenectRecorderConfig& config = {});
  ~FakenectRecorder();
  FakenectRecorder(const FakenectRecorder&) = delete;
  FakenectRecorder& operator=(const FakenectRecorder&) = delete;

  //! Append one frame: a depth image [m] (640x480, NaN = invalid), optionally an RGB image
  //! (640x480; nullptr: none) and optionally an accelerometer reading in raw counts
  //! (nullptr: none). Throws std::runtime_error on a size mismatch or a write failure (this is
  //! setup / offline code, not loop code).
  void add_frame(const perception::DepthImage& depth, const RgbImage* rgb = nullptr,
                 const Eigen::Matrix<std::int16_t, 3, 1>* accel_counts = nullptr);

  //! Flush and close INDEX.txt (the destructor does it too). Further add_frame() calls throw.
  void close();

  //! Frames written so far.
  std::size_t frames() const noexcept { return frames_; }
  //! Device timestamp [ticks] and recording time [s] written for frame k.
  std::uint32_t timestamp(std::size_t k) const noexcept;
  double time(std::size_t k) const noexcept;
  //! The raw codes written for the last depth frame (row-major).
  const std::vector<std::uint16_t>& last_raw() const noexcept { return raw_; }
  const std::string& dir() const noexcept { return dir_; }

 private:
  void write_file(const std::string& name, const std::string& header, const void* data,
                  std::size_t bytes);

  std::string dir_;
  FakenectRecorderConfig config_;
  std::ofstream index_;
  std::vector<std::uint16_t> raw_;
  std::vector<unsigned char> bytes_;
  std::size_t frames_ = 0;
};

//! A grey RGB image of a depth image for recordings: near (<= near_m) white, far (>= far_m)
//! black, invalid pixels blue (0, 0, 255) so they stand out. Sizes follow `depth`.
RgbImage depth_preview(const perception::DepthImage& depth, double near_m = 0.5,
                       double far_m = 4.0);

}  // namespace skinaid::hw
