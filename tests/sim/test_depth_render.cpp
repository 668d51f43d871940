#define SKINAID_DEFINE_ALLOC_COUNTER
#include "skinaid/sim/depth_render.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "support/aid_fixtures.hpp"
#include "support/alloc_counter.hpp"
#include "support/perception_fixtures.hpp"

using namespace skinaid;
using namespace skinaid::perception;
using skinaid::sim::camera_pose;
using skinaid::sim::DepthRenderer;
using skinaid::testing::calib;
using skinaid::testing::kinect;
using skinaid::testing::looking_along_x;

namespace {

//! A 10 m square wall, 0.1 m thick, its near face at x = `distance` facing the origin, turned by
//! `yaw` about the vertical axis through the point (distance, 0, 0).
sim::Scene wall_scene(double distance, sim::NoiseClass noise = sim::NoiseClass::kMatte,
                      double yaw = 0.0) {
  sim::SceneObject o;
  o.id = "wall";
  o.kind = sim::ShapeKind::kBox;
  o.size = {0.1, 10.0, 10.0};
  o.material.name = sim::to_string(noise);
  o.material.noise = noise;
  const Eigen::Isometry3d turn = sim::pose_from_xyz_rpy({distance, 0, 0}, {0, 0, yaw});
  o.wMo = turn * sim::pose_from_xyz_rpy({0.05, 0, 0}, {0, 0, 0});
  sim::Scene s;
  s.name = "wall";
  s.objects.push_back(o);
  return s;
}

double invalid_fraction(const DepthImage& img) {
  return 1.0 - static_cast<double>(img.valid_count()) / static_cast<double>(img.data.size());
}

}  // namespace

TEST(DepthRender, FrontalWallGivesDepthNotRayLength) {
  const DepthCameraModel cam = kinect();
  const sim::SceneGeometry geo(wall_scene(1.5));
  DepthRenderer r(cam, geo, 1, /*noise=*/false);
  const DepthImage& img = r.render(looking_along_x());
  ASSERT_EQ(img.width, 640);
  ASSERT_EQ(img.height, 480);
  EXPECT_EQ(img.valid_count(), img.data.size());
  // The principal point (319.5, 239.5) lies between pixels 319/320 and 239/240.
  for (int u : {319, 320})
    for (int v : {239, 240}) EXPECT_FLOAT_EQ(img.at(u, v), 1.5f);
  // Corners: the ray is ~17 % longer than the depth.
  for (int u : {0, 639}) {
    for (int v : {0, 479}) {
      EXPECT_FLOAT_EQ(img.at(u, v), 1.5f) << u << "," << v;
      EXPECT_GT(1.5 * cam.pixel_ray(u, v).norm(), 1.7);
    }
  }
}

TEST(DepthRender, TiltedWallMatchesTheAnalyticDepthEverywhere) {
  DepthCameraModel cam = kinect();
  cam.quantisation = 0.0;  // exact depths
  const double yaw = 0.5;
  const sim::SceneGeometry geo(wall_scene(2.0, sim::NoiseClass::kMatte, yaw));
  DepthRenderer r(cam, geo, 1, false);
  const Eigen::Isometry3d wMc = looking_along_x();
  const DepthImage& img = r.render(wMc);
  // The wall face: the plane through (2, 0, 0) with normal (-cos yaw, -sin yaw, 0) in the world.
  const Eigen::Vector3d n_w(-std::cos(yaw), -std::sin(yaw), 0.0), p0(2.0, 0.0, 0.0);
  int checked = 0;
  for (int v = 0; v < img.height; v += 7) {
    for (int u = 0; u < img.width; u += 7) {
      const Eigen::Vector3d ray_w = wMc.linear() * cam.pixel_ray(u, v);  // z = 1 in camera
      const double z = n_w.dot(p0) / n_w.dot(ray_w);  // depth where the ray meets the plane
      ASSERT_TRUE(z > 0.5 && z < 4.0);
      EXPECT_NEAR(img.at(u, v), z, 2e-6 * z) << u << "," << v;
      ++checked;
    }
  }
  EXPECT_GT(checked, 6000);
}

TEST(DepthRender, OutOfRangePixelsAreNaN) {
  const DepthCameraModel cam = kinect();
  for (double d : {0.3, 4.3}) {
    const sim::SceneGeometry geo(wall_scene(d));
    DepthRenderer r(cam, geo, 1, false);
    EXPECT_EQ(r.render(looking_along_x()).valid_count(), 0u) << d;
  }
  // Nothing in view at all.
  sim::Scene empty;
  const sim::SceneGeometry none(empty);
  DepthRenderer r0(cam, none, 1, true);
  EXPECT_EQ(r0.render(looking_along_x()).valid_count(), 0u);
  // A wall turned by 60 deg spans 1.5 m to far beyond 4 m: exactly the pixels beyond 4 m are
  // invalid.
  DepthCameraModel exact = cam;
  exact.quantisation = 0.0;
  const double yaw = 1.0472;
  const sim::SceneGeometry geo(wall_scene(3.0, sim::NoiseClass::kMatte, yaw));
  DepthRenderer r(exact, geo, 1, false);
  const Eigen::Isometry3d wMc = looking_along_x();
  const DepthImage& img = r.render(wMc);
  const Eigen::Vector3d n_w(-std::cos(yaw), -std::sin(yaw), 0.0), p0(3.0, 0.0, 0.0);
  int far = 0, near = 0;
  for (int v = 0; v < img.height; v += 5) {
    for (int u = 0; u < img.width; u += 5) {
      const double z = n_w.dot(p0) / n_w.dot(wMc.linear() * cam.pixel_ray(u, v));
      if (std::abs(z - 4.0) < 1e-4) continue;  // too close to the limit to call
      if (z > 4.0) {
        EXPECT_TRUE(std::isnan(img.at(u, v))) << u << "," << v << " z " << z;
        ++far;
      } else {
        EXPECT_NEAR(img.at(u, v), z, 1e-5) << u << "," << v;
        ++near;
      }
    }
  }
  EXPECT_GT(far, 1000);
  EXPECT_GT(near, 1000);
}

TEST(DepthRender, KinectNoiseAtTwoMetresMatchesTheModel) {
  const DepthCameraModel cam = kinect();
  const sim::SceneGeometry geo(wall_scene(2.0));
  DepthRenderer r(cam, geo, 42, true);
  const DepthImage& img = r.render(looking_along_x());
  double sum = 0.0, sum2 = 0.0;
  std::size_t n = 0;
  for (float z : img.data) {
    if (!std::isfinite(z)) continue;
    sum += z - 2.0;
    sum2 += (z - 2.0) * (z - 2.0);
    ++n;
  }
  ASSERT_EQ(n, img.data.size());  // matte: no dropouts
  const double mean = sum / static_cast<double>(n);
  const double sd = std::sqrt(sum2 / static_cast<double>(n) - mean * mean);
  const double expected = cam.noise_a + cam.noise_b * 4.0;
  EXPECT_NEAR(sd, expected, 0.1 * expected) << "sd " << sd << " expected " << expected;
  EXPECT_NEAR(mean, 0.0, 0.001);
  // Every depth is on the 1 mm grid.
  for (std::size_t i = 0; i < img.data.size(); i += 97) {
    const double steps = img.data[i] / cam.quantisation;
    EXPECT_NEAR(steps, std::round(steps), 1e-3);
  }
}

TEST(DepthRender, MaterialsGiveTheConfiguredInvalidFractions) {
  const DepthCameraModel cam = kinect();
  for (sim::NoiseClass c : {sim::NoiseClass::kMatte, sim::NoiseClass::kBlack,
                            sim::NoiseClass::kShiny, sim::NoiseClass::kTransparent}) {
    const sim::SceneGeometry geo(wall_scene(1.5, c));
    DepthRenderer r(cam, geo, 3, true);
    const double expected = cam.invalid_probability(static_cast<std::size_t>(c));
    // 307200 pixels: the binomial sd of the fraction is below 0.001.
    EXPECT_NEAR(invalid_fraction(r.render(looking_along_x())), expected, 0.01) << sim::to_string(c);
    r.set_noise(false);
    EXPECT_EQ(invalid_fraction(r.render(looking_along_x())), 0.0) << sim::to_string(c);
  }
  EXPECT_GT(cam.invalid_probability(static_cast<std::size_t>(sim::NoiseClass::kTransparent)), 0.5);
}

TEST(DepthRender, SameSeedGivesTheIdenticalImage) {
  const DepthCameraModel cam = kinect();
  const sim::SceneGeometry geo(wall_scene(1.8, sim::NoiseClass::kShiny, 0.3));
  DepthRenderer a(cam, geo, 99, true), b(cam, geo, 99, true), c(cam, geo, 100, true);
  const Eigen::Isometry3d wMc = looking_along_x();
  const std::vector<float> first = a.render(wMc).data;
  const DepthImage& same = b.render(wMc);
  const DepthImage& other = c.render(wMc);
  std::size_t differ_same = 0, differ_other = 0;
  for (std::size_t i = 0; i < first.size(); ++i) {
    auto eq = [](float x, float y) { return (std::isnan(x) && std::isnan(y)) || x == y; };
    differ_same += eq(first[i], same.data[i]) ? 0 : 1;
    differ_other += eq(first[i], other.data[i]) ? 0 : 1;
  }
  EXPECT_EQ(differ_same, 0u);
  EXPECT_GT(differ_other, first.size() / 2);
  // reseed() restarts the sequence.
  a.reseed(99);
  EXPECT_EQ(std::memcmp(a.render(wMc).data.data(), first.data(), first.size() * sizeof(float)), 0);
  // A second frame without reseeding is a different draw.
  EXPECT_NE(std::memcmp(a.render(wMc).data.data(), first.data(), first.size() * sizeof(float)), 0);
}

TEST(DepthRender, RenderAllocatesNothing) {
  const DepthCameraModel cam = kinect();
  const sim::SceneGeometry geo(wall_scene(1.5, sim::NoiseClass::kBlack, 0.2));
  DepthRenderer r(cam, geo, 5, true);
  const Eigen::Isometry3d wMc = looking_along_x();
  std::size_t valid = 0;
  {
    skinaid::testing::AllocCounter c;
    valid = r.render(wMc).valid_count();
    r.set_noise(false);
    valid += r.render(wMc).valid_count();
    EXPECT_EQ(c.count(), 0u);
  }
  EXPECT_GT(valid, 0u);
  // The counter does count (the check above could fail).
  {
    skinaid::testing::AllocCounter c;
    DepthImage copy = r.image();
    EXPECT_GT(c.count(), 0u);
    EXPECT_EQ(copy.data.size(), r.image().data.size());
  }
}

TEST(DepthRender, InvalidCameraIsRejected) {
  DepthCameraModel cam = kinect();
  cam.intrinsics.fx = -1.0;
  const sim::SceneGeometry geo(wall_scene(1.5));
  EXPECT_THROW(DepthRenderer(cam, geo), ConfigError);
}

TEST(DepthRender, FridgeSceneFromBehindTheUser) {
  const sim::Scene scene =
      sim::load_scene(std::string(SKINAID_SOURCE_DIR) + "/scenes/fridge/scene.yaml");
  const sim::SceneGeometry geo(scene);
  const DepthCameraModel cam = kinect();
  CameraMount mount;
  mount.scene_camera = "behind_user";
  DepthRenderer r(cam, geo, 1, true);
  const DepthImage& img = r.render(camera_pose(mount, scene));
  const double valid =
      static_cast<double>(img.valid_count()) / static_cast<double>(img.data.size());
  EXPECT_GT(valid, 0.5);
  RecordProperty("valid_fraction", std::to_string(valid));
  for (float z : img.data) {
    if (std::isnan(z)) continue;
    ASSERT_TRUE(std::isfinite(z));
    ASSERT_GE(z, cam.min_range);
    ASSERT_LE(z, cam.max_range);
  }
  // Some of the fridge's black and shiny objects drop pixels, so not everything is valid.
  EXPECT_LT(valid, 1.0);
}

TEST(CameraPose, SceneCameraAndLinkMount) {
  sim::Scene scene;
  scene.name = "s";
  scene.wMb = sim::pose_from_xyz_rpy({1.0, 2.0, 0.5}, {0.0, 0.0, 0.3});
  const Eigen::Isometry3d wMc = sim::pose_from_xyz_rpy({-0.5, 0.1, 1.4}, {-1.9, 0.0, -1.8});
  scene.cameras["behind_user"] = wMc;

  perception::CameraMount fixed;
  fixed.scene_camera = "behind_user";
  EXPECT_TRUE(camera_pose(fixed, scene).isApprox(wMc));

  perception::CameraMount hand;
  hand.link = "tcp";
  hand.lMc = sim::pose_from_xyz_rpy({0.0, 0.05, 0.02}, {0.0, 0.1, 0.0});
  const Eigen::Isometry3d bMl = sim::pose_from_xyz_rpy({0.3, 0.0, 0.4}, {0.2, 0.0, 0.0});
  EXPECT_TRUE(camera_pose(hand, scene, bMl).isApprox(scene.wMb * bMl * hand.lMc));

  perception::CameraMount missing;
  missing.scene_camera = "nope";
  try {
    camera_pose(missing, scene);
    FAIL() << "no ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(e.diagnostics().to_string().find("behind_user"), std::string::npos) << e.what();
  }
  perception::CameraMount both = hand;
  both.scene_camera = "behind_user";
  EXPECT_THROW(camera_pose(both, scene), ConfigError);
  EXPECT_THROW(camera_pose(perception::CameraMount{}, scene), ConfigError);
}
