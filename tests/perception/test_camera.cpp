#include "skinaid/perception/camera.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>

#include "support/aid_fixtures.hpp"

using namespace skinaid;
using namespace skinaid::perception;
using skinaid::testing::calib;

namespace {

constexpr double kDeg = M_PI / 180.0;

std::string write_file(const std::string& name, const std::string& text) {
  const std::string path = std::string(SKINAID_BINARY_DIR) + "/" + name;
  std::ofstream(path) << text;
  return path;
}

const char* kGood = R"(camera: test-cam
description: a small camera
intrinsics: {width: 64, height: 48, fx: 60.0, fy: 60.0, cx: 31.5, cy: 23.5}
range: {min: 0.5, max: 4.0}
quantisation: 0.001
noise: {model: "a + b z^2", a: 0.001, b: 0.002}
rate: 30
invalid: {matte: 0.0, black: 0.3, shiny: 0.4, transparent: 0.8}
source: {document: none}
units: {range: m}
produced_by: test
date: 2026-12-15
)";

std::string messages(const ConfigError& e) {
  return e.diagnostics().to_string();
}

}  // namespace

TEST(CameraModel, KinectV1FileMatchesTheDocumentedValues) {
  const DepthCameraModel k = load_camera_model(calib("cameras/kinect-v1.yaml"));
  EXPECT_TRUE(k.validate().empty()) << k.validate().to_string();
  EXPECT_EQ(k.name, "kinect-v1");
  EXPECT_EQ(k.intrinsics.width, 640);
  EXPECT_EQ(k.intrinsics.height, 480);
  EXPECT_GE(k.intrinsics.fx, 575.0);
  EXPECT_LE(k.intrinsics.fx, 595.0);
  EXPECT_DOUBLE_EQ(k.min_range, 0.5);
  EXPECT_DOUBLE_EQ(k.max_range, 4.0);
  EXPECT_DOUBLE_EQ(k.rate, 30.0);
  // Official field of view 57 x 43 deg.
  EXPECT_NEAR(k.horizontal_fov() / kDeg, 57.0, 1.5);
  EXPECT_NEAR(k.vertical_fov() / kDeg, 43.0, 2.5);
  // Noise grows with the square of depth: about a centimetre at 2 m.
  EXPECT_NEAR(k.noise_sd(2.0), k.noise_a + 4.0 * k.noise_b, 1e-15);
  EXPECT_GT(k.noise_sd(4.0), 3.5 * k.noise_sd(2.0));
  EXPECT_GT(k.invalid_probability(1), 0.0);
  EXPECT_EQ(k.invalid_probability(0), 0.0);
}

TEST(CameraModel, PmdNanoIsLowResolutionWideAndShortRange) {
  const DepthCameraModel p = load_camera_model(calib("cameras/pmd-nano.yaml"));
  const DepthCameraModel k = load_camera_model(calib("cameras/kinect-v1.yaml"));
  EXPECT_TRUE(p.validate().empty()) << p.validate().to_string();
  EXPECT_EQ(p.intrinsics.width, 160);
  EXPECT_EQ(p.intrinsics.height, 120);
  EXPECT_NEAR(p.horizontal_fov() / kDeg, 90.0, 0.5);
  EXPECT_NEAR(p.vertical_fov() / kDeg, 68.0, 0.5);
  EXPECT_LT(p.max_range, k.max_range);
  EXPECT_LT(p.min_range, k.min_range);
  EXPECT_DOUBLE_EQ(p.rate, 90.0);
  EXPECT_NE(p.noise_b, k.noise_b);
}

TEST(CameraModel, ProjectionAndBackProjectionAreInverse) {
  const DepthCameraModel k = load_camera_model(calib("cameras/kinect-v1.yaml"));
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> uu(0.0, 639.0), vv(0.0, 479.0), zz(0.5, 4.0);
  for (int i = 0; i < 1000; ++i) {
    const double u = uu(rng), v = vv(rng), z = zz(rng);
    const Eigen::Vector3d p = k.back_project(u, v, z);
    EXPECT_DOUBLE_EQ(p.z(), z);
    // Pinhole model written out independently of the class.
    EXPECT_NEAR(p.x(), (u - 319.5) * z / 580.0, 1e-12);
    EXPECT_NEAR(p.y(), (v - 239.5) * z / 580.0, 1e-12);
    double u2 = -1, v2 = -1;
    ASSERT_TRUE(k.project(p, u2, v2));
    EXPECT_NEAR(u2, u, 1e-9);
    EXPECT_NEAR(v2, v, 1e-9);
  }
  double u = -7, v = -7;
  EXPECT_FALSE(k.project(Eigen::Vector3d(0.1, 0.1, -1.0), u, v));
  EXPECT_FALSE(k.project(Eigen::Vector3d(0.1, 0.1, 0.0), u, v));
  EXPECT_EQ(u, -7);
}

TEST(CameraModel, GoodTestFileLoads) {
  const DepthCameraModel c = load_camera_model(write_file("perception_good_cam.yaml", kGood));
  EXPECT_EQ(c.name, "test-cam");
  EXPECT_EQ(c.intrinsics.width, 64);
  EXPECT_DOUBLE_EQ(c.invalid_probability(3), 0.8);
  EXPECT_DOUBLE_EQ(c.invalid_probability(2), 0.4);
  EXPECT_DOUBLE_EQ(c.quantisation, 0.001);
}

TEST(CameraModel, BadFileReportsEveryProblemWithFileAndLine) {
  std::string text = kGood;
  // line 3: negative fx; line 4: min >= max; line 8: unknown key.
  text.replace(text.find("fx: 60.0"), 8, "fx: -60.0");
  text.replace(text.find("min: 0.5, max: 4.0"), 18, "min: 4.0, max: 4.0");
  text.replace(text.find("invalid:"), 8, "invalids:");
  text += "rat: 31\n";  // line 13: unknown key (a typo)
  const std::string path = write_file("perception_bad_cam.yaml", text);
  try {
    load_camera_model(path);
    FAIL() << "no ConfigError";
  } catch (const ConfigError& e) {
    const std::string m = messages(e);
    EXPECT_NE(m.find(path + ":3:"), std::string::npos) << m;  // fx
    EXPECT_NE(m.find("fx must be > 0"), std::string::npos) << m;
    EXPECT_NE(m.find(path + ":4:"), std::string::npos) << m;  // range
    EXPECT_NE(m.find("need min < max"), std::string::npos) << m;
    EXPECT_NE(m.find(path + ":8:"), std::string::npos) << m;  // unknown key 'invalids'
    EXPECT_NE(m.find("invalids"), std::string::npos) << m;
    EXPECT_NE(m.find(path + ":13:"), std::string::npos) << m;  // unknown key 'rat'
    EXPECT_NE(m.find("'invalid'"), std::string::npos) << m;    // and 'invalid' is missing
  }
}

TEST(CameraModel, UnknownNestedKeyAndBadProbabilityAreReported) {
  std::string text = kGood;
  text.replace(text.find("cy: 23.5"), 8, "cy: 23.5, k1: 0.1");
  text.replace(text.find("black: 0.3"), 10, "black: 1.3");
  const std::string path = write_file("perception_bad_cam2.yaml", text);
  try {
    load_camera_model(path);
    FAIL() << "no ConfigError";
  } catch (const ConfigError& e) {
    const std::string m = messages(e);
    EXPECT_NE(m.find(path + ":3:"), std::string::npos) << m;
    EXPECT_NE(m.find("k1"), std::string::npos) << m;
    EXPECT_NE(m.find(path + ":8:"), std::string::npos) << m;
    EXPECT_NE(m.find("invalid.black must be a probability"), std::string::npos) << m;
  }
}

TEST(CameraModel, ValidateListsEveryProblem) {
  DepthCameraModel c;  // all zero
  c.name = "zero";
  c.invalid = {0.0, -0.1, 0.5, 2.0};
  const Diagnostics d = c.validate();
  // width, height, fx, fy, cx (0 > width - 1), cy, range, rate, 2 probabilities.
  EXPECT_EQ(d.size(), 10u) << d.to_string();
  EXPECT_NE(d.to_string().find("rate must be > 0"), std::string::npos);
  DepthCameraModel ok = load_camera_model(calib("cameras/kinect-v1.yaml"));
  ok.noise_b = -1.0;
  ok.quantisation = std::nan("");
  EXPECT_EQ(ok.validate().size(), 2u) << ok.validate().to_string();
}

TEST(CameraModel, DecimatedCameraKeepsThePixelRays) {
  const DepthCameraModel k = load_camera_model(calib("cameras/kinect-v1.yaml"));
  const DepthCameraModel h = decimated(k, 2);
  EXPECT_EQ(h.intrinsics.width, 320);
  EXPECT_EQ(h.intrinsics.height, 240);
  EXPECT_TRUE(h.validate().empty()) << h.validate().to_string();
  // Pixel (u, v) of the decimated image covers full-resolution pixels 2u, 2u + 1: its centre,
  // 2u + 0.5, has the same ray.
  for (int u : {0, 17, 319}) {
    for (int v : {0, 101, 239}) {
      const Eigen::Vector3d a = h.pixel_ray(u, v), b = k.pixel_ray(2 * u + 0.5, 2 * v + 0.5);
      EXPECT_NEAR((a - b).norm(), 0.0, 1e-12) << u << "," << v;
    }
  }
  EXPECT_NEAR(h.horizontal_fov(), k.horizontal_fov(), 1e-9);
  EXPECT_EQ(decimated(k, 1).intrinsics.width, 640);
  EXPECT_THROW(decimated(k, 0), ConfigError);
  EXPECT_THROW(decimated(k, 1000), ConfigError);
}
