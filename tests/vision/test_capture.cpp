// Calibration captures on disk (capture.hpp): a simulated capture round-trips, feeds the
// intrinsic calibration, and broken captures are reported with the file and what is wrong; the
// skin part (version 2: readings, arm poses, 16-bit depth frames) round-trips, version-1
// captures still load, and broken skin parts are reported.
#include "skinaid/vision/capture.hpp"

#include <visp3/io/vpImageIo.h>

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

#include "skinaid/model/robot_config.hpp"
#include "skinaid/model/urdf_loader.hpp"
#include "skinaid/skin/layout_io.hpp"

#include "support/aid_fixtures.hpp"
#include "support/skin_capture_fixtures.hpp"

using namespace skinaid;
using namespace skinaid::vision;
using skinaid::testing::calib;

namespace {

std::string fresh_dir(const std::string& name) {
  const std::string d = std::string(SKINAID_BINARY_DIR) + "/capture_" + name;
  std::filesystem::remove_all(d);
  return d;
}

std::string read_text(const std::string& f) {
  std::ifstream in(f);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

std::string error_of(const std::string& dir) {
  try {
    load_capture(dir);
  } catch (const ConfigError& e) {
    return std::string(e.what()) + "\n" + e.diagnostics().to_string();
  }
  return "";
}

}  // namespace

TEST(Capture, SimulatedCaptureRoundTripsAndCalibrates) {
  const vpCameraParameters cam =
      load_visp_camera(calib("cameras/hand-rgb.xml"), "hand_rgb", 640, 480);
  Eigen::Isometry3d eMc = Eigen::Isometry3d::Identity();
  eMc.translation() = Eigen::Vector3d(-0.1, 0.0, 0.03);
  std::vector<vpImage<unsigned char>> images;
  std::vector<Eigen::Isometry3d> bMe;
  simulate_capture(cam, 640, 480, TagBoard{}, eMc, 8, 3, images, bMe);
  const std::string dir = fresh_dir("ok");
  write_capture(dir, TagBoard{}, images, bMe, "test");
  const Capture c = load_capture(dir);
  ASSERT_EQ(c.images.size(), 8u);
  EXPECT_EQ(c.width, 640);
  EXPECT_EQ(c.board.first_id, 100);
  for (std::size_t k = 0; k < 8; ++k) EXPECT_TRUE(c.bMe[k].isApprox(bMe[k], 1e-9)) << k;
  // The images on disk are the ones written, and they calibrate the camera.
  TagDetectorParams dp;
  dp.quad_decimate = 1.0f;
  TagDetector det(dp);
  std::vector<BoardView> views;
  for (const std::string& f : c.images) {
    vpImage<unsigned char> I;
    vpImageIo::read(I, f);
    std::vector<TagObservation> seen;
    ASSERT_EQ(det.detect(I, cam, seen), Status::kOk);
    views.push_back(observe_board(c.board, seen));
  }
  const IntrinsicsResult r = calibrate_intrinsics(views, vpCameraParameters(560, 560, 310, 250));
  EXPECT_LT(r.rms_px, 0.5);
  EXPECT_NEAR(r.cam.get_px(), 600.0, 6.0);
}

TEST(Capture, BrokenCapturesNameTheFileAndTheProblem) {
  const vpCameraParameters cam =
      load_visp_camera(calib("cameras/hand-rgb.xml"), "hand_rgb", 640, 480);
  std::vector<vpImage<unsigned char>> images;
  std::vector<Eigen::Isometry3d> bMe;
  simulate_capture(cam, 640, 480, TagBoard{}, Eigen::Isometry3d::Identity(), 4, 5, images, bMe);
  // No capture at all.
  EXPECT_NE(error_of(fresh_dir("none")).find("no capture.yaml"), std::string::npos);
  // A missing image.
  std::string dir = fresh_dir("missing");
  write_capture(dir, TagBoard{}, images, bMe, "test");
  std::filesystem::remove(dir + "/images/view-0003.pgm");
  EXPECT_NE(error_of(dir).find("missing image " + dir + "/images/view-0003.pgm"), std::string::npos)
      << error_of(dir);
  // A wrong format line and too few views.
  dir = fresh_dir("format");
  write_capture(dir, TagBoard{}, {images[0], images[1]}, {bMe[0], bMe[1]}, "test");
  {
    std::ifstream in(dir + "/capture.yaml");
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    text.replace(text.find("skinaid-capture"), 15, "other-capture");
    std::ofstream(dir + "/capture.yaml") << text;
  }
  std::string e = error_of(dir);
  EXPECT_NE(e.find("capture.yaml:"), std::string::npos) << e;
  EXPECT_NE(e.find("format must be skinaid-capture"), std::string::npos) << e;
  dir = fresh_dir("few");
  write_capture(dir, TagBoard{}, {images[0], images[1]}, {bMe[0], bMe[1]}, "test");
  e = error_of(dir);
  EXPECT_NE(e.find(">= 3 views, got 2"), std::string::npos) << e;
  // Counts that differ are refused when writing.
  EXPECT_THROW(write_capture(fresh_dir("counts"), TagBoard{}, images, {bMe[0]}, "test"),
               ConfigError);
}

TEST(Capture, DepthFramesRoundTripAsSixteenBitPgm) {
  perception::DepthImage d(5, 3);
  for (int v = 0; v < 3; ++v)
    for (int u = 0; u < 5; ++u) d.at(u, v) = 0.4f + 0.5137f * static_cast<float>(u + 5 * v);
  d.at(2, 1) = std::numeric_limits<float>::quiet_NaN();  // no return
  d.at(4, 2) = 70.0f;                                    // beyond 65.535 m: clamped
  const std::string f = fresh_dir("pgm") + ".pgm";
  write_depth_pgm(f, d);
  const perception::DepthImage back = read_depth_pgm(f);
  ASSERT_EQ(back.width, 5);
  ASSERT_EQ(back.height, 3);
  for (int v = 0; v < 3; ++v)
    for (int u = 0; u < 5; ++u) {
      if (u == 2 && v == 1) {
        EXPECT_TRUE(std::isnan(back.at(u, v)));
      } else if (u == 4 && v == 2) {
        EXPECT_NEAR(back.at(u, v), 65.535f, 1e-4f);
      } else {
        EXPECT_NEAR(back.at(u, v), d.at(u, v), 0.0005f) << u << "," << v;  // 1 mm steps
      }
    }
  // Not a 16-bit PGM, and a truncated one.
  std::ofstream(f) << "P2\n5 3\n255\n";
  try {
    read_depth_pgm(f);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("16-bit binary PGM"), std::string::npos) << e.what();
  }
  std::ofstream(f, std::ios::binary) << "P5\n5 3\n65535\n" << std::string(12, '\0');
  try {
    read_depth_pgm(f);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("truncated at row 2"), std::string::npos) << e.what();
  }
  EXPECT_THROW(read_depth_pgm("/nonexistent/frame.pgm"), ConfigError);
}

TEST(Capture, SkinPartRoundTripsAndOldCapturesStillLoad) {
  const skinaid::testing::FridgeSkinCaptureSetup setup;
  const sim::Scene& scene = setup.scene;
  SkinHardwareSim hw;
  skinaid::testing::SimulatedSkinCapture sim_capture = setup.simulate(2, 30, hw, 5);
  SkinCapture& skin = sim_capture.skin;
  const std::vector<perception::DepthImage>& frames = sim_capture.frames;
  const Eigen::VectorXd& gain = sim_capture.gain;
  ASSERT_EQ(skin.q.size(), 30u);
  ASSERT_EQ(frames.size(), 2u);
  ASSERT_EQ(skin.sensor_ids.size(), static_cast<std::size_t>(gain.size()));
  EXPECT_GT(gain.maxCoeff() - gain.minCoeff(), 0.05);  // perturbed, seeded
  // Skin only (no images), then load it back.
  const std::string dir = fresh_dir("skin");
  write_capture(dir, TagBoard{}, {}, {}, "test", &skin, &frames);
  const Capture c = load_capture(dir);
  EXPECT_EQ(c.version, 2);
  ASSERT_TRUE(c.has_skin);
  EXPECT_TRUE(c.images.empty());
  EXPECT_EQ(c.skin.robot, "robots/asibot5.yaml");
  EXPECT_EQ(c.skin.sensor_ids, skin.sensor_ids);
  ASSERT_EQ(c.skin.q.size(), 30u);
  for (std::size_t k = 0; k < 30; ++k) {
    EXPECT_TRUE(c.skin.q[k].isApprox(skin.q[k], 1e-12)) << k;
    for (Eigen::Index j = 0; j < skin.readings[k].size(); ++j) {
      if (std::isfinite(skin.readings[k][j]))
        EXPECT_DOUBLE_EQ(c.skin.readings[k][j], skin.readings[k][j]);
      else
        EXPECT_FALSE(std::isfinite(c.skin.readings[k][j]));
    }
  }
  ASSERT_EQ(c.skin.depth_frames.size(), 2u);
  EXPECT_TRUE(c.skin.wMc[1].isApprox(skin.wMc[1], 1e-9));
  EXPECT_TRUE(c.skin.wMb.isApprox(scene.wMb, 1e-9));
  EXPECT_TRUE(c.skin.box.min().isApprox(skin.box.min(), 1e-9));
  const perception::DepthImage f0 = read_depth_pgm(c.skin.depth_frames[0]);
  EXPECT_EQ(f0.width, frames[0].width);
  int finite = 0;
  for (std::size_t k = 0; k < f0.data.size(); ++k)
    if (std::isfinite(frames[0].data[k])) {
      ++finite;
      EXPECT_NEAR(f0.data[k], frames[0].data[k], 0.0006f);
    }
  EXPECT_GT(finite, 1000);
  // A version-1 capture (images only, written before the skin part existed) loads as before.
  const vpCameraParameters cam =
      load_visp_camera(calib("cameras/hand-rgb.xml"), "hand_rgb", 640, 480);
  std::vector<vpImage<unsigned char>> images;
  std::vector<Eigen::Isometry3d> bMe;
  simulate_capture(cam, 640, 480, TagBoard{}, Eigen::Isometry3d::Identity(), 3, 5, images, bMe);
  const std::string v1 = fresh_dir("v1");
  write_capture(v1, TagBoard{}, images, bMe, "test");
  {
    std::string text = read_text(v1 + "/capture.yaml");
    text.replace(text.find("version: 2"), 10, "version: 1");
    std::ofstream(v1 + "/capture.yaml") << text;
  }
  const Capture old = load_capture(v1);
  EXPECT_EQ(old.version, 1);
  EXPECT_FALSE(old.has_skin);
  EXPECT_EQ(old.images.size(), 3u);
  // A skin part in a version-1 file, a missing frame, a missing skin.csv, a short skin.csv.
  std::string yaml = read_text(dir + "/capture.yaml");
  {
    std::string t = yaml;
    t.replace(t.find("version: 2"), 10, "version: 1");
    std::ofstream(dir + "/capture.yaml") << t;
    EXPECT_NE(error_of(dir).find("a skin part needs version 2"), std::string::npos)
        << error_of(dir);
    std::ofstream(dir + "/capture.yaml") << yaml;
  }
  std::filesystem::rename(dir + "/depth/frame-0002.pgm", dir + "/frame.bak");
  EXPECT_NE(error_of(dir).find("missing depth frame " + dir + "/depth/frame-0002.pgm"),
            std::string::npos)
      << error_of(dir);
  std::filesystem::rename(dir + "/frame.bak", dir + "/depth/frame-0002.pgm");
  {
    std::string t = yaml;
    t.replace(t.find("samples: 30"), 11, "samples: 31");
    std::ofstream(dir + "/capture.yaml") << t;
    EXPECT_NE(error_of(dir).find("skin.csv has 30 rows, capture.yaml says 31 samples"),
              std::string::npos)
        << error_of(dir);
    std::ofstream(dir + "/capture.yaml") << yaml;
  }
  std::filesystem::remove(dir + "/skin.csv");
  EXPECT_NE(error_of(dir).find("no skin.csv in " + dir), std::string::npos) << error_of(dir);
  // Counts that differ are refused when writing.
  SkinCapture bad = skin;
  bad.readings.pop_back();
  EXPECT_THROW(write_capture(fresh_dir("bad"), TagBoard{}, {}, {}, "test", &bad, &frames),
               ConfigError);
  EXPECT_THROW(write_capture(fresh_dir("bad"), TagBoard{}, {}, {}, "test", &skin, nullptr),
               ConfigError);
  // Unknown scene camera or sensor for the simulation.
  hw.rotated = "no_such_sensor";
  EXPECT_THROW(setup.simulate(1, 5, hw, 5), ConfigError);
}
