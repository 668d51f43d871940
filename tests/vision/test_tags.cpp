// AprilTag 36h11 textures, simulated grey images (tags.hpp, camera_sim.hpp) and detection with
// pose through ViSP: tags rendered at known poses are found with their id and pose.
#include "skinaid/vision/tags.hpp"

#include <gtest/gtest.h>

#include <fstream>

#include "skinaid/sim/depth_render.hpp"
#include "skinaid/vision/camera_sim.hpp"
#include "support/aid_fixtures.hpp"

using namespace skinaid;
using namespace skinaid::vision;
using skinaid::testing::calib;

namespace {

vpCameraParameters hand_camera() {
  return load_visp_camera(calib("cameras/hand-rgb.xml"), "hand_rgb", 640, 480);
}

// A camera at the origin looking along world +x (camera x = world -y, y = world -z).
Eigen::Isometry3d camera_along_x() {
  Eigen::Isometry3d wMc = Eigen::Isometry3d::Identity();
  wMc.linear().col(0) = -Eigen::Vector3d::UnitY();
  wMc.linear().col(1) = -Eigen::Vector3d::UnitZ();
  wMc.linear().col(2) = Eigen::Vector3d::UnitX();
  return wMc;
}

// A tag facing the camera at `distance` along x, turned by yaw about world z and pitch about
// world y.
PlacedTag tag_at(int id, double size, double distance, double yaw, double pitch) {
  PlacedTag t;
  t.id = id;
  t.size = size;
  const Eigen::Isometry3d wMc = camera_along_x();
  // Upright and facing the camera: x as the camera's, y up (-camera y), z towards the camera.
  const Eigen::Matrix3d facing = wMc.linear() * Eigen::Vector3d(1, -1, -1).asDiagonal();
  Eigen::Isometry3d wMt = Eigen::Isometry3d::Identity();
  wMt.translation() = Eigen::Vector3d(distance, 0.02, -0.01);
  wMt.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                 Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) * facing;
  t.wMt = wMt;
  return t;
}

sim::Scene empty_scene() {
  sim::Scene s;
  s.name = "empty";
  return s;
}

}  // namespace

TEST(Tag36h11, TextureHasTheFamilyLayout) {
  const vpImage<unsigned char> t = tag36h11_texture(7, 4);
  ASSERT_EQ(t.getWidth(), 40u);
  ASSERT_EQ(t.getHeight(), 40u);
  // White quiet zone all round, then a black border one cell wide.
  for (unsigned int k = 0; k < 40; ++k) {
    EXPECT_EQ(t[0][k], 255);
    EXPECT_EQ(t[39][k], 255);
    EXPECT_EQ(t[k][0], 255);
  }
  for (unsigned int k = 4; k < 36; ++k) {
    EXPECT_EQ(t[5][k], 0) << k;
    EXPECT_EQ(t[34][k], 0) << k;
    EXPECT_EQ(t[k][5], 0) << k;
  }
  // Different ids differ in the data cells.
  const vpImage<unsigned char> u = tag36h11_texture(8, 4);
  int differ = 0;
  for (unsigned int k = 0; k < t.getSize(); ++k) differ += t.bitmap[k] != u.bitmap[k];
  EXPECT_GT(differ, 0);
  EXPECT_THROW(tag36h11_texture(-1), ConfigError);
  EXPECT_THROW(tag36h11_texture(kTag36h11Count), ConfigError);
  EXPECT_THROW(tag36h11_texture(3, 0), ConfigError);
}

TEST(TagDetector, RenderedTagsAreFoundWithTheirIdAndPose) {
  const sim::Scene scene = empty_scene();
  const sim::SceneGeometry geo(scene);
  const vpCameraParameters cam = hand_camera();
  const std::vector<PlacedTag> tags{tag_at(3, 0.05, 0.45, 0.3, 0.0),
                                    tag_at(42, 0.05, 0.60, -0.2, 0.25)};
  // Offset the second sideways so the two do not overlap.
  std::vector<PlacedTag> placed = tags;
  placed[0].wMt.translation().y() = 0.09;
  placed[1].wMt.translation().y() = -0.10;
  ImageSimParams ip;
  ip.noise_sd = 3.0;
  ImageSimulator imager(geo, cam, ip, placed);
  TagDetectorParams dp;
  dp.default_size = 0.05;
  dp.quad_decimate = 1.0f;  // full-resolution quads: the most accurate poses
  TagDetector det(dp);
  std::vector<TagObservation> seen;
  const Eigen::Isometry3d wMc = camera_along_x();
  ASSERT_EQ(det.detect(imager.render(wMc), cam, seen), Status::kOk);
  ASSERT_EQ(seen.size(), 2u);
  for (const TagObservation& o : seen) {
    const PlacedTag& truth = o.id == 3 ? placed[0] : placed[1];
    ASSERT_TRUE(o.id == 3 || o.id == 42) << o.id;
    ASSERT_TRUE(o.has_pose);
    const Eigen::Isometry3d cMt_true = wMc.inverse() * truth.wMt;
    const double dt = (o.cMt.translation() - cMt_true.translation()).norm();
    const double dr = Eigen::AngleAxisd(o.cMt.linear().transpose() * cMt_true.linear()).angle();
    EXPECT_LT(dt, 0.003) << "tag " << o.id << " translation error " << dt << " m";
    EXPECT_LT(dr, 0.035) << "tag " << o.id << " rotation error " << dr << " rad";  // 2 deg
    EXPECT_LT(o.reprojection_px, 1.0) << o.id;
  }
  // The fast default (quad decimation 2) finds the same tags with poses a little coarser.
  dp.quad_decimate = 2.0f;
  TagDetector fast(dp);
  ASSERT_EQ(fast.detect(imager.render(wMc), cam, seen), Status::kOk);
  ASSERT_EQ(seen.size(), 2u);
  for (const TagObservation& o : seen) {
    const PlacedTag& truth = o.id == 3 ? placed[0] : placed[1];
    const Eigen::Isometry3d cMt_true = wMc.inverse() * truth.wMt;
    EXPECT_LT((o.cMt.translation() - cMt_true.translation()).norm(), 0.005) << o.id;
    EXPECT_LT(Eigen::AngleAxisd(o.cMt.linear().transpose() * cMt_true.linear()).angle(), 0.07)
        << o.id;  // 4 deg
  }
  // Without a size there is no pose, but the tag is still found.
  TagDetector no_size;
  ASSERT_EQ(no_size.detect(imager.render(wMc), cam, seen), Status::kOk);
  ASSERT_EQ(seen.size(), 2u);
  EXPECT_FALSE(seen[0].has_pose);
  // An empty image is refused; a tag-free image gives no detection.
  vpImage<unsigned char> empty;
  EXPECT_EQ(det.detect(empty, cam, seen), Status::kInvalidArgument);
  ImageSimulator blank(geo, cam, ip);
  ASSERT_EQ(det.detect(blank.render(wMc), cam, seen), Status::kOk);
  EXPECT_TRUE(seen.empty());
}

TEST(TagDetector, TagsOnTheFridgeCansIdentifyTheTarget) {
  const sim::Scene scene =
      sim::load_scene(std::string(SKINAID_SOURCE_DIR) + "/scenes/fridge/scene.yaml");
  const sim::SceneGeometry geo(scene);
  const vpCameraParameters cam = hand_camera();
  // Tag id = task number on every target can; the camera a little in front of can 3's
  // pre-grasp pose, looking along its approach.
  std::vector<PlacedTag> tags;
  for (const auto& o : scene.objects)
    if (o.target_id >= 1) tags.push_back(tag_on_can(o, o.target_id, 0.03));
  ASSERT_GE(tags.size(), 5u);
  const sim::SceneObject* can = scene.target(3);
  ASSERT_NE(can, nullptr);
  const Eigen::Vector3d approach = can->wMpregrasp.linear().col(0);
  const Eigen::Vector3d from = can->wMo.translation() - 0.25 * approach;
  const Eigen::Isometry3d wMc = sim::look_at(from, from + approach);
  ImageSimulator imager(geo, cam, ImageSimParams{}, tags);
  TagDetectorParams dp;
  dp.default_size = 0.03;
  TagDetector det(dp);
  std::vector<TagObservation> seen;
  ASSERT_EQ(det.detect(imager.render(wMc), cam, seen), Status::kOk);
  bool found = false;
  for (const TagObservation& o : seen) {
    if (o.id != 3) continue;
    found = true;
    const Eigen::Isometry3d cMt_true = wMc.inverse() * tags[2].wMt;
    EXPECT_LT((o.cMt.translation() - cMt_true.translation()).norm(), 0.005);
  }
  EXPECT_TRUE(found) << seen.size() << " tags seen, not tag 3";
}

// Found by fuzz_visp_camera: a malformed number makes ViSP's parser throw vpException, which
// escaped load_visp_camera; now a ConfigError naming the file and the camera.
TEST(VispCamera, MalformedNumberIsAConfigErrorNotAnEscapedVispException) {
  const std::string path = ::testing::TempDir() + "/skinaid_bad_camera.xml";
  {
    std::ofstream f(path);
    f << "<?xml version=\"1.0\"?>\n<root>\n  <camera>\n    <name>hand_rgb</name>\n"
      << "    <image_width>640</image_width>\n    <image_height>480</image_height>\n"
      << "    <model>\n      <type>perspectiveProjWithoutDistortion</type>\n"
      << "      <px>\xff\xff\xff601</px>\n      <py>600</py>\n      <u0>319.5</u0>\n"
      << "      <v0>239.5</v0>\n    </model>\n  </camera>\n</root>\n";
  }
  try {
    load_visp_camera(path, "hand_rgb", 640, 480);
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
}

TEST(VispCamera, FileErrorsNameTheFileAndCamera) {
  const vpCameraParameters cam = hand_camera();
  EXPECT_DOUBLE_EQ(cam.get_px(), 600.0);
  EXPECT_DOUBLE_EQ(cam.get_u0(), 319.5);
  try {
    load_visp_camera(calib("cameras/hand-rgb.xml"), "no_such_camera", 640, 480);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_camera"), std::string::npos) << e.what();
  }
  EXPECT_THROW(load_visp_camera(calib("cameras/hand-rgb.xml"), "hand_rgb", 320, 240), ConfigError);
  EXPECT_THROW(load_visp_camera("/nonexistent/cam.xml", "hand_rgb", 640, 480), ConfigError);
  TagDetectorParams bad;
  bad.threads = 0;
  EXPECT_THROW(TagDetector{bad}, ConfigError);
  // Two threads would start ViSP 3.5's racy AprilTag worker pool: refused with the reason.
  bad.threads = 2;
  try {
    TagDetector d{bad};
    FAIL() << "expected ConfigError for threads = 2";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("threads"), std::string::npos) << e.what();
  }
}
