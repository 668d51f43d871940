// Kinect driver and fakenect recorder (issue 6), see tests/hw/CMakeLists.txt for how the ctest
// steps are wired:
//  - KinectDepth.*, FakenectFormat.*, KinectDriver.*: plain unit tests (real libfreenect);
//  - FakenectSequence.Record: writes the simulated fridge sequence to $SKINAID_FAKENECT_DIR;
//  - FakenectSequence.Replay*: run in a process whose libfreenect is fakenect's
//    (LD_LIBRARY_PATH) with FAKENECT_PATH set; replays the recording through KinectDriver.
//
// What fakenect (Debian 0.5.3) cannot do, so is not tested here: FREENECT_DEPTH_MM and
// FREENECT_DEPTH_REGISTERED (freenect_find_depth_mode() asserts fmt == FREENECT_DEPTH_11BIT and
// aborts; the library has no registration code and reads no device.json), resolutions other
// than 640x480, and the process_events timeout (ignored). KinectDepthMode::kMillimetres is
// therefore untested.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <unistd.h>

#include "skinaid/hw/fakenect_recorder.hpp"
#include "skinaid/hw/kinect.hpp"
#include "skinaid/perception/camera.hpp"
#include "skinaid/perception/cloud.hpp"
#include "skinaid/sim/depth_render.hpp"
#include "skinaid/sim/geometry.hpp"
#include "skinaid/sim/scene.hpp"

using namespace skinaid;
using namespace skinaid::hw;
namespace fs = std::filesystem;

namespace {

constexpr int kFrames = 4;
constexpr std::size_t kPixels = 640 * 480;

std::string env(const char* name) {
  const char* v = std::getenv(name);
  return v != nullptr ? std::string(v) : std::string();
}

bool running_under_fakenect() {
  return KinectDriver::library_path().find("/fakenect/") != std::string::npos;
}

// The 11-bit rounding bound at the true depth (half a raw step, exactly), plus the float
// rounding of the stored depths.
double depth_tolerance(double z) {
  return raw_rounding_bound(z) + 1e-6;
}

//! The simulated sequence: scenes/fridge seen from the scene camera "behind_user" with the
//! Kinect v1 model, noise off; frame k moves the camera 2 cm along its x axis and turns it
//! 1 deg about its y axis per frame, so consecutive frames differ.
struct Simulation {
  sim::Scene scene;
  sim::SceneGeometry geometry;
  perception::DepthCameraModel camera;
  sim::DepthRenderer renderer;
  Eigen::Isometry3d wMc0;

  Simulation()
      : scene(sim::load_scene(std::string(SKINAID_SOURCE_DIR) + "/scenes/fridge/scene.yaml")),
        geometry(scene),
        camera(perception::load_camera_model(std::string(SKINAID_CALIB_DIR) +
                                             "/cameras/kinect-v1.yaml")),
        renderer(camera, geometry, 1, /*noise=*/false),
        wMc0(scene.cameras.at("behind_user")) {}

  Eigen::Isometry3d pose(int k) const {
    Eigen::Isometry3d cMck = Eigen::Isometry3d::Identity();
    cMck.translation() = Eigen::Vector3d(0.02 * k, 0.0, 0.0);
    cMck.linear() = Eigen::AngleAxisd(k * M_PI / 180.0, Eigen::Vector3d::UnitY()).matrix();
    return wMc0 * cMck;
  }
  perception::DepthImage depth(int k) { return renderer.render(pose(k)); }
};

//! RGB of frame k: the depth preview with the frame number in pixel (0, 0)'s red channel.
RgbImage rgb_of(const perception::DepthImage& depth, int k) {
  RgbImage rgb = depth_preview(depth);
  rgb.data[0] = static_cast<std::uint8_t>(100 + k);
  return rgb;
}

Eigen::Matrix<std::int16_t, 3, 1> accel_of(int k) {
  return {static_cast<std::int16_t>(10 * k), static_cast<std::int16_t>(819),
          static_cast<std::int16_t>(-5 * k)};
}

// Expected device timestamps: 60 MHz ticks at 30 Hz from 0.
std::uint32_t expected_timestamp(int k) {
  return static_cast<std::uint32_t>(2000000 * k);
}

fs::path scratch_dir(const std::string& tag) {
  return fs::temp_directory_path() /
         ("skinaid_" + tag + "_" + std::to_string(static_cast<long>(::getpid())));
}

std::vector<std::string> read_lines(const fs::path& p) {
  std::ifstream f(p);
  std::vector<std::string> lines;
  for (std::string l; std::getline(f, l);) lines.push_back(l);
  return lines;
}

bool finite(const pcl::PointXYZ& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Raw 11-bit depth <-> metres.

TEST(KinectDepth, KnownValuesOfTheFit) {
  // z = 1 / (-0.0030711016 raw + 3.3309495161): raw 759 ~ 1.000 m, step |a| z^2.
  EXPECT_NEAR(raw_to_metres(759), 1.0, 0.002);
  EXPECT_EQ(metres_to_raw(1.0), 759);
  EXPECT_NEAR(raw_depth_step(1.0), 0.0030711016, 1e-12);
  EXPECT_NEAR(raw_to_metres(1), 0.3005, 0.0005);
  // Half a step at 1 m is within the 2 mm asked for.
  EXPECT_LT(0.5 * raw_depth_step(1.0), 0.002);
}

TEST(KinectDepth, EveryValidCodeRoundTrips) {
  for (int raw = 1; raw < kRawMaxValid; ++raw) {
    const float z = raw_to_metres(static_cast<std::uint16_t>(raw));
    ASSERT_TRUE(std::isfinite(z)) << raw;
    ASSERT_GT(z, 0.0f);
    ASSERT_EQ(metres_to_raw(z), raw) << "z " << z;
    if (raw > 1) {
      ASSERT_GT(z, raw_to_metres(static_cast<std::uint16_t>(raw - 1)));
    }
  }
}

TEST(KinectDepth, MetresRoundTripWithinHalfAStep) {
  double worst = 0.0;
  for (double z = 0.5; z <= 4.0; z += 0.0001) {
    const std::uint16_t raw = metres_to_raw(z);
    ASSERT_NE(raw, kRawNoValue) << z;
    const double back = raw_to_metres(raw);
    ASSERT_LE(std::abs(back - z), depth_tolerance(z)) << z;
    worst = std::max(worst, std::abs(back - z) / (0.5 * raw_depth_step(z)));
  }
  EXPECT_GT(worst, 0.9);  // the bound is tight
}

TEST(KinectDepth, InvalidValues) {
  EXPECT_TRUE(std::isnan(raw_to_metres(0)));
  EXPECT_TRUE(std::isnan(raw_to_metres(kRawNoValue)));
  EXPECT_TRUE(std::isnan(raw_to_metres(kRawMaxValid)));
  EXPECT_TRUE(std::isnan(raw_to_metres(1084)));
  EXPECT_TRUE(std::isnan(raw_to_metres(1500)));
  EXPECT_EQ(metres_to_raw(std::nan("")), kRawNoValue);
  EXPECT_EQ(metres_to_raw(-1.0), kRawNoValue);
  EXPECT_EQ(metres_to_raw(0.0), kRawNoValue);
  EXPECT_EQ(metres_to_raw(0.1), kRawNoValue);
  EXPECT_EQ(metres_to_raw(20.0), kRawNoValue);
  EXPECT_EQ(metres_to_raw(INFINITY), kRawNoValue);
}

// ---------------------------------------------------------------------------------------------
// The dataset files, read the way fakenect 0.5.3 reads them.

TEST(FakenectFormat, FilesAsFakenectReadsThem) {
  const fs::path dir = scratch_dir("fakenect_format");
  fs::remove_all(dir);
  perception::DepthImage depth(640, 480);
  std::fill(depth.data.begin(), depth.data.end(), 1.0f);
  depth.at(1, 0) = std::nanf("");
  depth.at(2, 0) = 2.0f;
  {
    FakenectRecorder rec(dir.string());
    const RgbImage rgb = depth_preview(depth);
    const Eigen::Matrix<std::int16_t, 3, 1> acc(1, 819, -2);
    rec.add_frame(depth, &rgb, &acc);
    rec.add_frame(depth);
    EXPECT_EQ(rec.frames(), 2u);
    EXPECT_EQ(rec.timestamp(1), 2000000u);
    EXPECT_DOUBLE_EQ(rec.time(1), 1.0 + 1.0 / 30.0);
    rec.close();
  }
  const std::vector<std::string> lines = read_lines(dir / "INDEX.txt");
  ASSERT_EQ(lines.size(), 4u);  // d, r, a of frame 0; d of frame 1
  const char types[] = {'d', 'r', 'a', 'd'};
  const std::size_t sizes[] = {17 + 2 * kPixels, 15 + 3 * kPixels, 0, 17 + 2 * kPixels};
  for (std::size_t i = 0; i < lines.size(); ++i) {
    char type = 0;
    double t = 0.0;
    unsigned ts = 0;
    ASSERT_EQ(std::sscanf(lines[i].c_str(), "%c-%lf-%u-%*s", &type, &t, &ts), 3) << lines[i];
    EXPECT_EQ(type, types[i]);
    EXPECT_EQ(ts, i < 3 ? 0u : 2000000u);
    EXPECT_NEAR(t, i < 3 ? 1.0 + (type == 'r' ? 0.001 : 0.0) : 1.0 + 1.0 / 30.0, 1e-6);
    const fs::path f = dir / lines[i];
    ASSERT_TRUE(fs::exists(f)) << f;
    if (sizes[i] != 0) {
      EXPECT_EQ(fs::file_size(f), sizes[i]) << f;
    }
  }
  EXPECT_EQ(fs::file_size(dir / lines[2]), 12u);  // sizeof(freenect_raw_tilt_state) on x86-64
  // Depth bytes: header line, then little-endian codes (fakenect memcpy()s them).
  std::ifstream d(dir / lines[0], std::ios::binary);
  const std::vector<char> bytes((std::istreambuf_iterator<char>(d)), {});
  const std::string header(bytes.begin(), bytes.begin() + 17);
  EXPECT_EQ(header, "P5 640 480 65535\n");
  auto code = [&](std::size_t i) {
    return static_cast<unsigned>(static_cast<unsigned char>(bytes[17 + 2 * i])) |
           static_cast<unsigned>(static_cast<unsigned char>(bytes[18 + 2 * i])) << 8;
  };
  EXPECT_EQ(code(0), 759u);
  EXPECT_EQ(code(1), 2047u);
  EXPECT_EQ(code(2), metres_to_raw(2.0));

  // An existing recording is kept unless overwrite is asked for.
  EXPECT_THROW(FakenectRecorder(dir.string()), std::runtime_error);
  FakenectRecorderConfig over;
  over.overwrite = true;
  {
    FakenectRecorder rec(dir.string(), over);
    rec.add_frame(depth);
    EXPECT_THROW(rec.add_frame(perception::DepthImage(320, 240)), std::runtime_error);
  }
  EXPECT_EQ(read_lines(dir / "INDEX.txt").size(), 1u);
  std::size_t files = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++files;
  EXPECT_EQ(files, 2u);  // INDEX.txt and one depth file: the old files were removed
  fs::remove_all(dir);
}

// ---------------------------------------------------------------------------------------------
// Driver on the real libfreenect, no Kinect connected.

TEST(KinectDriver, NoDeviceIsASetupError) {
  if (running_under_fakenect()) GTEST_SKIP() << "fakenect always has a device";
  std::printf("libfreenect: %s\n", KinectDriver::library_path().c_str());
  try {
    KinectDriver drv;
    GTEST_SKIP() << "a Kinect is connected";
  } catch (const KinectError& e) {
    EXPECT_LT(e.code(), 0);
    EXPECT_NE(std::string(e.what()).find("libfreenect"), std::string::npos) << e.what();
  }
}

// ---------------------------------------------------------------------------------------------
// The simulated sequence, recorded then replayed through fakenect.

TEST(FakenectSequence, Record) {
  const std::string dir = env("SKINAID_FAKENECT_DIR");
  if (dir.empty()) GTEST_SKIP() << "SKINAID_FAKENECT_DIR not set (run through ctest)";
  fs::remove_all(dir);
  Simulation sim;
  FakenectRecorder rec(dir);
  for (int k = 0; k < kFrames; ++k) {
    const perception::DepthImage depth = sim.depth(k);
    ASSERT_GT(depth.valid_count(), kPixels / 2) << "frame " << k;
    ASSERT_LT(depth.valid_count(), kPixels) << "frame " << k << ": want some invalid pixels";
    const RgbImage rgb = rgb_of(depth, k);
    const auto acc = accel_of(k);
    rec.add_frame(depth, &rgb, &acc);
    EXPECT_EQ(rec.timestamp(static_cast<std::size_t>(k)), expected_timestamp(k));
  }
  rec.close();
  EXPECT_EQ(read_lines(fs::path(dir) / "INDEX.txt").size(), 3u * kFrames);
}

TEST(FakenectSequence, ReplayThroughLibfreenect) {
  if (env("FAKENECT_PATH").empty()) GTEST_SKIP() << "FAKENECT_PATH not set (run through ctest)";
  // The process must really be using fakenect's libfreenect (LD_LIBRARY_PATH from ctest).
  const std::string lib = KinectDriver::library_path();
  std::printf("libfreenect: %s\n", lib.c_str());
  ASSERT_TRUE(running_under_fakenect()) << "libfreenect resolved to " << lib;
  const std::string want = env("SKINAID_FAKENECT_LIBRARY");
  if (!want.empty()) {
    EXPECT_EQ(fs::canonical(lib), fs::canonical(want));
  }

  std::vector<perception::DepthImage> depths;
  std::vector<FrameInfo> depth_infos;
  std::vector<RgbImage> rgbs;
  std::vector<FrameInfo> rgb_infos;
  Eigen::Vector3d accel = Eigen::Vector3d::Zero();
  int polls = 0;
  {
    KinectDriver drv;  // device 0, 11-bit depth + RGB
    perception::DepthImage depth;
    RgbImage rgb;
    FrameInfo info;
    EXPECT_EQ(drv.latest_depth(depth), Status::kNotReady);
    EXPECT_EQ(drv.latest_rgb(rgb), Status::kNotReady);
    // fakenect handles one INDEX.txt entry per call and returns -1 once the recording is over.
    Status st = Status::kOk;
    while (polls < 10 * 3 * kFrames && (st = drv.poll(0.1)) == Status::kOk) {
      ++polls;
      if (drv.depth_info().sequence > depths.size()) {
        ASSERT_EQ(drv.latest_depth(depth, &info), Status::kOk);
        depths.push_back(depth);
        depth_infos.push_back(info);
      }
      if (drv.video_info().sequence > rgbs.size()) {
        ASSERT_EQ(drv.latest_rgb(rgb, &info), Status::kOk);
        rgbs.push_back(rgb);
        rgb_infos.push_back(info);
      }
    }
    EXPECT_EQ(st, Status::kIoError) << "the end of the recording";
    EXPECT_EQ(drv.last_error(), -1);
    EXPECT_EQ(polls, 3 * kFrames);
    EXPECT_EQ(drv.accelerometer(accel), Status::kOk);
    drv.stop();
    EXPECT_EQ(drv.poll(0.0), Status::kNotReady);
  }

  // All frames, in order, with the recorded timestamps.
  ASSERT_EQ(depths.size(), static_cast<std::size_t>(kFrames));
  ASSERT_EQ(rgbs.size(), static_cast<std::size_t>(kFrames));
  for (int k = 0; k < kFrames; ++k) {
    EXPECT_EQ(depth_infos[k].sequence, static_cast<std::uint64_t>(k + 1));
    EXPECT_EQ(depth_infos[k].timestamp, expected_timestamp(k));
    EXPECT_EQ(rgb_infos[k].timestamp, expected_timestamp(k));
    if (k > 0) {
      EXPECT_GT(depth_infos[k].host_time, depth_infos[k - 1].host_time);
    }
  }
  // fakenect sleeps to keep the recorded 30 Hz: the replay takes at least the recorded span
  // (less the time spent reading one entry); the upper bound is loose for loaded machines.
  const double span = depth_infos.back().host_time - depth_infos.front().host_time;
  EXPECT_GT(span, (kFrames - 1) / 30.0 - 0.01);
  EXPECT_LT(span, 5.0);
  // The last recorded accelerometer counts, in m/s^2 (819 counts per g).
  const Eigen::Vector3d want_acc = accel_of(kFrames - 1).cast<double>() / 819.0 * 9.80665;
  EXPECT_LT((accel - want_acc).norm(), 1e-9) << accel.transpose();

  Simulation sim;
  perception::Cloud sim_cloud, kin_cloud, sim_world, kin_world;
  for (int k = 0; k < kFrames; ++k) {
    SCOPED_TRACE("frame " + std::to_string(k));
    const perception::DepthImage truth = sim.depth(k);
    const perception::DepthImage& got = depths[static_cast<std::size_t>(k)];
    ASSERT_EQ(got.width, 640);
    ASSERT_EQ(got.height, 480);

    // Depth: valid stays valid, invalid stays invalid, values within half a raw step (and
    // exactly the quantised value the 11-bit code represents).
    std::size_t mismatched_validity = 0, outside = 0, not_exact = 0, valid = 0;
    double worst = 0.0;
    for (std::size_t i = 0; i < kPixels; ++i) {
      const float t = truth.data[i], g = got.data[i];
      if (std::isfinite(t) != std::isfinite(g)) {
        ++mismatched_validity;
        continue;
      }
      if (!std::isfinite(t)) continue;
      ++valid;
      const double err = std::abs(static_cast<double>(g) - static_cast<double>(t));
      if (err > depth_tolerance(t)) ++outside;
      if (g != raw_to_metres(metres_to_raw(t))) ++not_exact;
      worst = std::max(worst, err);
    }
    EXPECT_EQ(mismatched_validity, 0u);
    EXPECT_EQ(outside, 0u);
    EXPECT_EQ(not_exact, 0u);
    EXPECT_EQ(valid, truth.valid_count());
    EXPECT_LT(worst, raw_rounding_bound(4.0) + 1e-6);
    std::printf("frame %d: %zu valid pixels, worst depth error %.2f mm\n", k, valid, worst * 1e3);

    // Order: frame k matches simulated frame k, not its neighbours (the frames differ).
    for (int j = std::max(0, k - 1); j <= std::min(kFrames - 1, k + 1); ++j) {
      if (j == k) continue;
      const perception::DepthImage other = sim.depth(j);
      std::size_t close = 0;
      for (std::size_t i = 0; i < kPixels; ++i)
        if (std::isfinite(other.data[i]) && std::isfinite(got.data[i]) &&
            std::abs(other.data[i] - got.data[i]) <= depth_tolerance(other.data[i]))
          ++close;
      EXPECT_LT(close, valid * 9 / 10) << "replayed frame " << k << " looks like frame " << j;
      std::printf("frame %d vs simulated frame %d: %.1f %% of pixels agree\n", k, j,
                  100.0 * static_cast<double>(close) / static_cast<double>(valid));
    }

    // RGB: delivered byte for byte.
    EXPECT_TRUE(rgbs[static_cast<std::size_t>(k)].data == rgb_of(truth, k).data);

    // Clouds, point by point: the same pixel's point moves along its ray by the depth error,
    // so |dp| <= tol(z) |ray| with ray = (x/z, y/z, 1).
    perception::depth_to_cloud(sim.camera, truth, sim_cloud);
    const std::size_t n_kin = perception::depth_to_cloud(sim.camera, got, kin_cloud);
    EXPECT_EQ(n_kin, truth.valid_count());
    perception::depth_to_cloud(sim.camera, truth, sim.pose(k), sim_world);
    perception::depth_to_cloud(sim.camera, got, sim.pose(k), kin_world);
    ASSERT_EQ(kin_cloud.size(), sim_cloud.size());
    std::size_t bad_points = 0;
    for (std::size_t i = 0; i < sim_cloud.size(); ++i) {
      const pcl::PointXYZ &s = sim_cloud.points[i], &g = kin_cloud.points[i];
      if (finite(s) != finite(g)) {
        ++bad_points;
        continue;
      }
      if (!finite(s)) continue;
      const Eigen::Vector3d ps(s.x, s.y, s.z), pg(g.x, g.y, g.z);
      const double tol = depth_tolerance(s.z) * (ps / ps.z()).norm();
      if ((pg - ps).norm() > tol) ++bad_points;
      const Eigen::Vector3d ws(sim_world.points[i].x, sim_world.points[i].y, sim_world.points[i].z);
      const Eigen::Vector3d wg(kin_world.points[i].x, kin_world.points[i].y, kin_world.points[i].z);
      if ((wg - ws).norm() > tol + 1e-5) ++bad_points;
    }
    EXPECT_EQ(bad_points, 0u);
  }
}
