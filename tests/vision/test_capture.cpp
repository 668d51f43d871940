// Calibration captures on disk (capture.hpp): a simulated capture round-trips, feeds the
// intrinsic calibration, and broken captures are reported with the file and what is wrong.
#include "skinaid/vision/capture.hpp"

#include <visp3/io/vpImageIo.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "support/aid_fixtures.hpp"

using namespace skinaid;
using namespace skinaid::vision;
using skinaid::testing::calib;

namespace {

std::string fresh_dir(const std::string& name) {
  const std::string d = std::string(SKINAID_BINARY_DIR) + "/capture_" + name;
  std::filesystem::remove_all(d);
  return d;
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
