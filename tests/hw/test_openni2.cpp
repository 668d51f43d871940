// OpenNI2 depth driver (hw/openni2.hpp) through the real OpenNI2 library, against an emulated
// camera: the test-only OpenNI2 device driver in openni2_sim_driver/ (loaded by OpenNI2 from the
// repository this binary's RUNPATH points at, see openni2_sim_driver/openni2.cmake), which
// streams the frames the test writes into a frame file. Recordings go through OpenNI2's
// Recorder and are played back through its OniFile driver.
#include <gtest/gtest.h>

#include <OpenNI.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "sim_format.hpp"
#define SKINAID_DEFINE_ALLOC_COUNTER
#define SKINAID_DEFINE_MALLOC_COUNTER  // OpenNI2 is C/C++ with its own allocations
#include "skinaid/hw/openni2.hpp"
#include "support/alloc_counter.hpp"

namespace {

using skinaid::ConfigError;
using skinaid::Status;
using skinaid::hw::OpenNI2Config;
using skinaid::hw::OpenNI2Depth;
using skinaid::hw::OpenNI2DepthUnit;
using skinaid::hw::OpenNI2FrameInfo;
namespace sim = skinaid::test::oni_sim;

constexpr int kW = 640, kH = 480, kFrames = 3;
constexpr float kHfov = 1.0144686f, kVfov = 0.7898090f;  // [rad] (58.1 x 45.3 deg)

// A tilted plane per frame [pixel units], ~4 % invalid (0) pixels at seeded random places.
sim::Sequence make_sequence(std::uint32_t seed, std::uint32_t pixel_format = 100,
                            bool colour = false, bool registration = false) {
  sim::Sequence s;
  s.width = kW;
  s.height = kH;
  s.fps = 30;
  s.pixel_format = pixel_format;
  s.colour = colour;
  s.registration = registration;
  s.hfov = kHfov;
  s.vfov = kVfov;
  s.min_value = 0;
  s.max_value = pixel_format == 100 ? 10000 : 60000;
  s.modes = {
      {pixel_format, kW, kH, 30}, {pixel_format, 320, 240, 30}, {pixel_format, 320, 240, 60}};
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  for (int k = 0; k < kFrames; ++k) {
    std::vector<std::uint16_t> d(static_cast<std::size_t>(kW) * kH);
    std::vector<std::uint8_t> c(3 * d.size());
    for (int v = 0; v < kH; ++v) {
      for (int u = 0; u < kW; ++u) {
        const std::size_t i = static_cast<std::size_t>(v) * kW + static_cast<std::size_t>(u);
        // 1 mm: 0.700 m + 1 mm per column + 2 mm per row + 0.1 m per frame (0.70 .. 1.86 m);
        // 100 um: 0.700 m + 1 mm per column + 2 mm per row + 0.1 m per frame, in 0.1 mm units.
        const int mm = 700 + u + 2 * v + 100 * k;
        const int value = pixel_format == 100 ? mm : 10 * mm;
        d[i] = uni(rng) < 0.04 ? 0 : static_cast<std::uint16_t>(value);
        c[3 * i] = static_cast<std::uint8_t>(u);
        c[3 * i + 1] = static_cast<std::uint8_t>(v);
        c[3 * i + 2] = static_cast<std::uint8_t>(40 * k);
      }
    }
    s.depth.push_back(std::move(d));
    if (colour) s.rgb.push_back(std::move(c));
  }
  return s;
}

std::string temp_path(const std::string& name) {
  // Next to the driver repository, inside this build tree (builds do not share files).
  return std::string(SKINAID_OPENNI2_REPO) + "/../openni2_test_" + name;
}

std::string write_file(const std::string& name, const sim::Sequence& s) {
  const std::string path = temp_path(name);
  EXPECT_TRUE(sim::write_sequence(path, s)) << path;
  return path;
}

std::string sim_uri(const std::string& path) {
  return std::string(sim::kUriPrefix) + path;
}

// Which of the sequence's frames `img` is (compared in metres; NaN exactly where 0), or -1.
int match_frame(const sim::Sequence& s, const skinaid::perception::DepthImage& img, double scale,
                std::size_t* mismatches_out = nullptr) {
  for (std::size_t k = 0; k < s.depth.size(); ++k) {
    std::size_t bad = 0;
    for (std::size_t i = 0; i < s.depth[k].size(); ++i) {
      const std::uint16_t d = s.depth[k][i];
      const float z = img.data[i];
      if (d == 0 ? !std::isnan(z) : !(z == static_cast<float>(d) * static_cast<float>(scale)))
        ++bad;
    }
    if (bad == 0) return static_cast<int>(k);
    if (mismatches_out != nullptr) *mismatches_out = bad;
  }
  return -1;
}

std::string error_of(const OpenNI2Config& c) {
  try {
    OpenNI2Depth d(c);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "no error";
}

TEST(OpenNI2Repository, TheTestRepositoryLibraryIsLoaded) {
  const std::string lib = OpenNI2Depth::library_path();
  EXPECT_EQ(lib, std::string(SKINAID_OPENNI2_REPO) + "/libOpenNI2.so.0");
}

TEST(OpenNI2Depth, StreamsTheEmulatedFramesInMetres) {
  const sim::Sequence s = make_sequence(11);
  const std::string path = write_file("plane.sim", s);
  OpenNI2Config c;
  c.uri = sim_uri(path);
  OpenNI2Depth cam(c);
  EXPECT_EQ(cam.uri(), c.uri);
  EXPECT_EQ(cam.vendor(), "skinaid");
  EXPECT_FALSE(cam.is_playback());
  EXPECT_FALSE(cam.has_colour());
  EXPECT_DOUBLE_EQ(cam.depth_scale(), 1e-3);
  ASSERT_EQ(cam.depth_modes().size(), 3u);
  EXPECT_EQ(cam.depth_modes()[0], "640x480 1mm 30Hz");
  EXPECT_EQ(cam.depth_modes()[2], "320x240 1mm 60Hz");
  // Intrinsics from the field of view.
  const skinaid::perception::Intrinsics& k = cam.intrinsics();
  EXPECT_EQ(k.width, kW);
  EXPECT_EQ(k.height, kH);
  EXPECT_NEAR(k.fx, kW / (2.0 * std::tan(0.5 * static_cast<double>(kHfov))), 1e-4);
  EXPECT_NEAR(k.fy, kH / (2.0 * std::tan(0.5 * static_cast<double>(kVfov))), 1e-4);
  EXPECT_NEAR(cam.horizontal_fov(), kHfov, 1e-6);
  EXPECT_NEAR(cam.camera_model().max_range, 10.0, 1e-9);
  EXPECT_TRUE(cam.camera_model().validate().empty()) << cam.camera_model().validate().to_string();

  skinaid::perception::DepthImage img;
  OpenNI2FrameInfo info, prev;
  for (int n = 0; n < 5; ++n) {
    ASSERT_EQ(cam.read_depth(img, &info, 2.0), Status::kOk) << "frame " << n;
    ASSERT_EQ(img.width, kW);
    ASSERT_EQ(img.height, kH);
    ASSERT_EQ(img.data.size(), static_cast<std::size_t>(kW) * kH);
    EXPECT_EQ(info.sequence, static_cast<std::uint64_t>(n + 1));
    if (n > 0) {
      EXPECT_GT(info.frame_index, prev.frame_index);
    }
    // The device serves frame index i (from 1) as file frame (i - 1) % 3, stamped (i-1)/30 s.
    ASSERT_GE(info.frame_index, 1);
    const int expected = (info.frame_index - 1) % kFrames;
    std::size_t bad = 0;
    EXPECT_EQ(match_frame(s, img, 1e-3, &bad), expected) << bad << " pixels differ";
    EXPECT_EQ(info.timestamp, static_cast<std::uint64_t>(info.frame_index - 1) * 1000000u / 30u);
    std::size_t zeros = 0;
    for (std::uint16_t d : s.depth[static_cast<std::size_t>(expected)]) zeros += d == 0;
    EXPECT_EQ(img.valid_count(), img.data.size() - zeros);
    EXPECT_GT(zeros, img.data.size() / 50);  // the file really has invalid pixels
    prev = info;
  }
}

// read_depth's own work (wait, read, convert into a sized image) allocates nothing. OpenNI2
// itself may allocate on the reading thread: whichever thread drops a frame's last reference
// returns it to OpenNI2's list-based frame pool (FrameManager::release), one operator new
// (counted twice with the malloc under it) per frame -- the reader or the device thread,
// depending on timing. So at most 2 counted calls per read come from OpenNI2; anything above
// is read_depth's own.
TEST(OpenNI2Depth, ReadingAFrameAllocatesNothingBeyondOpenNI2sFramePool) {
  const std::string path = write_file("alloc.sim", make_sequence(21));
  OpenNI2Config c;
  c.uri = sim_uri(path);
  constexpr int kReads = 8, kWarmUp = 3;
  OpenNI2Depth cam(c);
  skinaid::perception::DepthImage img;
  OpenNI2FrameInfo info;
  for (int n = 0; n < kWarmUp; ++n)  // sizes `img`
    ASSERT_EQ(cam.read_depth(img, &info, 2.0), Status::kOk);
  std::size_t allocs = 0;
  int ok = 0;
  {
    skinaid::testing::AllocCounter count;
    for (int n = 0; n < kReads; ++n) ok += cam.read_depth(img, &info, 2.0) == Status::kOk;
    allocs = count.count();
  }
  EXPECT_EQ(ok, kReads);
  EXPECT_LE(allocs, static_cast<std::size_t>(2 * kReads))
      << "operator new + malloc calls in " << kReads << " reads";
  std::printf("counted allocations in %d reads: %zu (OpenNI2's frame pool: <= %d)\n", kReads,
              allocs, 2 * kReads);
}

TEST(OpenNI2Depth, IntrinsicsMatchOpenNI2sDepthToWorld) {
  // The peer: OpenNI2's own CoordinateConverter on a stream of the same emulated device.
  const sim::Sequence s = make_sequence(12);
  const std::string path = write_file("world.sim", s);
  OpenNI2Config c;
  c.uri = sim_uri(path);
  OpenNI2Depth cam(c);
  ASSERT_EQ(openni::OpenNI::initialize(), openni::STATUS_OK);
  {
    openni::Device dev;
    ASSERT_EQ(dev.open(c.uri.c_str()), openni::STATUS_OK) << openni::OpenNI::getExtendedError();
    openni::VideoStream st;
    ASSERT_EQ(st.create(dev, openni::SENSOR_DEPTH), openni::STATUS_OK);
    const skinaid::perception::Intrinsics& k = cam.intrinsics();
    std::mt19937 rng(5);
    std::uniform_int_distribution<int> du(0, kW - 1), dv(0, kH - 1), dz(400, 5000);
    for (int n = 0; n < 200; ++n) {
      const int u = du(rng), v = dv(rng), zmm = dz(rng);
      float wx = 0, wy = 0, wz = 0;
      ASSERT_EQ(openni::CoordinateConverter::convertDepthToWorld(
                    st, u, v, static_cast<openni::DepthPixel>(zmm), &wx, &wy, &wz),
                openni::STATUS_OK);
      const double z = zmm * 1e-3;
      const double x = (u - k.cx) / k.fx * z, y = (v - k.cy) / k.fy * z;
      // OpenNI2's world frame: millimetres, y up.
      EXPECT_NEAR(x, wx * 1e-3, 1e-5 * z);
      EXPECT_NEAR(y, -wy * 1e-3, 1e-5 * z);
      EXPECT_NEAR(z, wz * 1e-3, 1e-9);
    }
    st.destroy();
    dev.close();
  }
  openni::OpenNI::shutdown();
}

TEST(OpenNI2Depth, HundredMicronMode) {
  const sim::Sequence s = make_sequence(13, 101);
  const std::string path = write_file("um.sim", s);
  OpenNI2Config c;
  c.uri = sim_uri(path);
  c.unit = OpenNI2DepthUnit::kHundredMicron;
  OpenNI2Depth cam(c);
  EXPECT_DOUBLE_EQ(cam.depth_scale(), 1e-4);
  skinaid::perception::DepthImage img;
  OpenNI2FrameInfo info;
  ASSERT_EQ(cam.read_depth(img, &info, 2.0), Status::kOk);
  EXPECT_EQ(match_frame(s, img, 1e-4), (info.frame_index - 1) % kFrames);
  EXPECT_NEAR(cam.camera_model().max_range, 6.0, 1e-9);
}

TEST(OpenNI2Depth, AnyDeviceOpensTheAnnouncedOne) {
  const sim::Sequence s = make_sequence(14);
  const std::string path = write_file("any.sim", s);
  ASSERT_EQ(::setenv(sim::kEnvFile, path.c_str(), 1), 0);
  {
    const std::vector<std::string> uris = OpenNI2Depth::device_uris();
    ASSERT_EQ(uris.size(), 1u);
    EXPECT_EQ(uris[0], sim_uri(path));
    OpenNI2Depth cam;  // openni::ANY_DEVICE
    EXPECT_EQ(cam.uri(), sim_uri(path));
    skinaid::perception::DepthImage img;
    EXPECT_EQ(cam.read_depth(img, nullptr, 2.0), Status::kOk);
    EXPECT_GE(match_frame(s, img, 1e-3), 0);
  }
  ::unsetenv(sim::kEnvFile);
}

TEST(OpenNI2Errors, NoDevice) {
  ::unsetenv(sim::kEnvFile);
  EXPECT_TRUE(OpenNI2Depth::device_uris().empty());
  const std::string e = error_of(OpenNI2Config{});
  EXPECT_NE(e.find("openni2:<any device>"), std::string::npos) << e;
  EXPECT_NE(e.find("no OpenNI2 device found"), std::string::npos) << e;
}

// Run by the ctest entry hw_openni2_init_failure in a process whose LD_LIBRARY_PATH points at a
// repository with no drivers (openni2_repo_empty): OpenNI::initialize() fails there.
TEST(OpenNI2Errors, InitialiseFailureGivesOpenNI2sError) {
  if (std::getenv("SKINAID_OPENNI2_EXPECT_INIT_FAILURE") == nullptr)
    GTEST_SKIP() << "needs the driver-less repository (ctest hw_openni2_init_failure)";
  EXPECT_NE(OpenNI2Depth::library_path().find("openni2_repo_empty"), std::string::npos)
      << OpenNI2Depth::library_path();
  const std::string e = error_of(OpenNI2Config{});
  EXPECT_NE(e.find("OpenNI2 did not initialise (Found no files matching"), std::string::npos) << e;
  // Again: a failed initialisation leaves no half-initialised OpenNI2 behind.
  EXPECT_THROW(OpenNI2Depth::device_uris(), ConfigError);
  EXPECT_NE(error_of(OpenNI2Config{}).find("OpenNI2 did not initialise"), std::string::npos);
}

TEST(OpenNI2Errors, UnknownUri) {
  OpenNI2Config c;
  c.uri = "bogus://camera/7";
  const std::string e = error_of(c);
  EXPECT_NE(e.find("unknown OpenNI2 device URI 'bogus://camera/7'"), std::string::npos) << e;
  c.uri = sim_uri(temp_path("does-not-exist.sim"));
  EXPECT_NE(error_of(c).find("unknown OpenNI2 device URI"), std::string::npos) << error_of(c);
  c.uri = temp_path("missing.oni");
  EXPECT_NE(error_of(c).find("no such .oni recording"), std::string::npos) << error_of(c);
}

TEST(OpenNI2Errors, MissingModeListsTheOfferedOnes) {
  sim::Sequence s = make_sequence(15);
  const std::string path = write_file("modes.sim", s);
  OpenNI2Config c;
  c.uri = sim_uri(path);
  c.fps = 60;  // 640x480 only at 30 Hz
  const std::string e = error_of(c);
  EXPECT_NE(e.find("offers no depth mode 640x480 1mm 60Hz"), std::string::npos) << e;
  EXPECT_NE(e.find("640x480 1mm 30Hz, 320x240 1mm 30Hz, 320x240 1mm 60Hz"), std::string::npos) << e;
  c.fps = 30;
  c.unit = OpenNI2DepthUnit::kHundredMicron;
  EXPECT_NE(error_of(c).find("offers no depth mode 640x480 100um 30Hz"), std::string::npos);
  c.unit = OpenNI2DepthUnit::kMillimetre;
  c.colour = true;  // the file has no colour sensor
  EXPECT_NE(error_of(c).find("has no colour sensor"), std::string::npos) << error_of(c);
}

TEST(OpenNI2Depth, ColourAndRegistration) {
  const sim::Sequence s = make_sequence(16, 100, true, true);
  const std::string path = write_file("rgb.sim", s);
  OpenNI2Config c;
  c.uri = sim_uri(path);
  c.colour = true;
  c.registration = true;
  OpenNI2Depth cam(c);
  EXPECT_TRUE(cam.has_colour());
  EXPECT_TRUE(cam.registered());
  skinaid::hw::RgbImage rgb;
  OpenNI2FrameInfo info;
  ASSERT_EQ(cam.read_colour(rgb, &info, 2.0), Status::kOk);
  ASSERT_EQ(rgb.width, kW);
  ASSERT_EQ(rgb.height, kH);
  EXPECT_EQ(rgb.data, s.rgb[static_cast<std::size_t>((info.frame_index - 1) % kFrames)]);
  skinaid::perception::DepthImage img;
  ASSERT_EQ(cam.read_depth(img, &info, 2.0), Status::kOk);
  EXPECT_EQ(match_frame(s, img, 1e-3), (info.frame_index - 1) % kFrames);

  // A device without registration support.
  const std::string path2 = write_file("rgb-noreg.sim", make_sequence(17, 100, true, false));
  c.uri = sim_uri(path2);
  EXPECT_NE(error_of(c).find("does not support depth-to-colour registration"), std::string::npos)
      << error_of(c);
  c.colour = false;
  EXPECT_NE(error_of(c).find("needs the colour stream"), std::string::npos);
}

TEST(OpenNI2Depth, StopEndsTheReads) {
  const std::string path = write_file("stop.sim", make_sequence(18));
  OpenNI2Config c;
  c.uri = sim_uri(path);
  OpenNI2Depth cam(c);
  skinaid::perception::DepthImage img;
  ASSERT_EQ(cam.read_depth(img, nullptr, 2.0), Status::kOk);
  skinaid::hw::RgbImage rgb;
  EXPECT_EQ(cam.read_colour(rgb, nullptr, 0.01), Status::kNotReady);
  cam.stop();
  EXPECT_EQ(cam.read_depth(img, nullptr, 0.01), Status::kNotReady);
}

#if SKINAID_OPENNI2_HAVE_ONIFILE
TEST(OpenNI2Depth, RecordsAnOniFileAndPlaysItBackThroughOniFile) {
  const sim::Sequence s = make_sequence(19);
  const std::string path = write_file("rec.sim", s);
  const std::string oni = temp_path("rec.oni");
  std::remove(oni.c_str());
  // File frames read while recording. The first read after start_recording() may return a frame
  // that arrived before the recorder was attached; every later one arrived while recording.
  std::vector<int> recorded;
  {
    OpenNI2Config c;
    c.uri = sim_uri(path);
    OpenNI2Depth cam(c);
    skinaid::perception::DepthImage img;
    OpenNI2FrameInfo info;
    ASSERT_EQ(cam.read_depth(img, &info, 2.0), Status::kOk);  // the stream runs
    cam.start_recording(oni);
    for (int n = 0; n < 6; ++n) {
      ASSERT_EQ(cam.read_depth(img, &info, 2.0), Status::kOk);
      recorded.push_back(match_frame(s, img, 1e-3));
    }
    cam.stop_recording();
  }
  OpenNI2Config p;
  p.uri = oni;
  p.playback_speed = -1.0;  // manual: one recorded frame per read, none dropped
  p.playback_repeat = false;
  OpenNI2Depth play(p);
  EXPECT_TRUE(play.is_playback());
  EXPECT_EQ(play.uri(), oni);
  EXPECT_EQ(play.intrinsics().width, kW);
  EXPECT_NEAR(play.horizontal_fov(), kHfov, 1e-6);
  EXPECT_NEAR(play.vertical_fov(), kVfov, 1e-6);
  EXPECT_NEAR(play.intrinsics().fx, kW / (2.0 * std::tan(0.5 * static_cast<double>(kHfov))), 1e-4);
  // The recorder records every frame the stream received from the start until the stop: at
  // least the 5 read after the first read that followed the start.
  const int recorded_frames = play.playback_frames();
  EXPECT_GE(recorded_frames, 5);
  skinaid::perception::DepthImage img;
  OpenNI2FrameInfo info;
  std::vector<int> played;
  Status st;
  while ((st = play.read_depth(img, &info, 0.5)) == Status::kOk) {
    played.push_back(match_frame(s, img, 1e-3));
    const int n = static_cast<int>(played.size());
    EXPECT_GE(played.back(), 0) << "played frame " << n << " is none of the emulated frames";
    // OniFile renumbers from 1 and rebases the timestamps to the first recorded frame.
    EXPECT_EQ(info.frame_index, n);
    // (the emulated device stamps floor(i * 1e6 / 30) us: rebasing may differ by 1 us)
    EXPECT_NEAR(static_cast<double>(info.timestamp), (n - 1) * 1e6 / 30.0, 1.0);
    if (n > 1) {
      EXPECT_EQ(played[static_cast<std::size_t>(n - 1)],
                (played[static_cast<std::size_t>(n - 2)] + 1) % kFrames)
          << "frames recorded out of order or dropped";
    }
    ASSERT_LT(n, 1000);
  }
  EXPECT_EQ(st, Status::kTimeout);  // end of the recording, no repeat
  EXPECT_EQ(static_cast<int>(played.size()), recorded_frames);
  // The frames read while recording (after the first) are in the recording, in order.
  const std::vector<int> must(recorded.begin() + 1, recorded.end());
  ASSERT_GE(played.size(), must.size());
  bool found = false;
  for (std::size_t off = 0; off + must.size() <= played.size() && !found; ++off)
    found = std::equal(must.begin(), must.end(), played.begin() + static_cast<long>(off));
  EXPECT_TRUE(found);
}
#endif

}  // namespace
