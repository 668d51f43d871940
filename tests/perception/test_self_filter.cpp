#define SKINAID_DEFINE_ALLOC_COUNTER
#include "skinaid/perception/self_filter.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "skinaid/core/diagnostics.hpp"
#include "skinaid/model/kinematics.hpp"
#include "skinaid/model/robot_config.hpp"
#include "skinaid/model/urdf_loader.hpp"
#include "skinaid/perception/cloud.hpp"
#include "skinaid/sim/depth_render.hpp"
#include "skinaid/sim/geometry.hpp"
#include "skinaid/sim/scene.hpp"
#include "support/aid_fixtures.hpp"
#include "support/alloc_counter.hpp"
#include "support/robots.hpp"

using namespace skinaid;
using namespace skinaid::perception;
using skinaid::sim::DepthRenderer;
using skinaid::testing::calib;
using Kind = model::Geometry::Kind;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr float kNaNf = std::numeric_limits<float>::quiet_NaN();

//! Independent oracle: min over every link primitive of model::Geometry::signed_distance, link
//! poses straight from the kinematics (no bounding spheres, no cached transforms).
double oracle_sd(const model::Model& m, const model::Data& d, const Eigen::Isometry3d& wMb,
                 const Eigen::Vector3d& p_w) {
  double best = kInf;
  for (std::size_t l = 0; l < m.links().size(); ++l) {
    const Eigen::Vector3d p_l = (wMb * d.bMl[l]).inverse() * p_w;
    for (const auto& g : m.links()[l].geometry) best = std::min(best, g.signed_distance(p_l));
  }
  return best;
}

//! The ASIBOT-like arm of the experiments, posed above the fridge shelves.
struct ArmRig {
  model::RobotConfig config = model::robot_config_from(calib("robots/asibot5.yaml"));
  model::Model model = model::load_urdf_file(config.urdf, config.chain);
  model::Data data{model};
  Eigen::VectorXd q = (Eigen::VectorXd(5) << 0.3, 0.6, 1.2, -0.25, 0.4).finished();
  Eigen::Isometry3d wMb = Eigen::Isometry3d::Identity();
  RobotGeometry robot{model};
  explicit ArmRig(const Eigen::Isometry3d& base = Eigen::Isometry3d::Identity()) : wMb(base) {
    EXPECT_EQ(model::forward_kinematics(model, data, q), Status::kOk);
    EXPECT_TRUE(robot.update(data, wMb));
  }
  double sd(const Eigen::Vector3d& p_w) const { return oracle_sd(model, data, wMb, p_w); }
};

//! One link, no joints, holding one primitive of each kind at known base-frame places:
//!  box 0.2 x 0.4 x 0.6 centred at (1, 0, 0);
//!  cylinder r 0.1, length 0.4, axis along base x, centred at (0, 2, 0);
//!  sphere r 0.15 at (0, 0, 2);
//!  capsule r 0.05, straight part 0.3, axis along base z, centred at (0, -2, 0).
model::Model primitives_model() {
  model::Link l;
  l.name = "all";
  model::Geometry box;
  box.kind = Kind::kBox;
  box.size = {0.2, 0.4, 0.6};
  box.lMg.translation() = Eigen::Vector3d(1, 0, 0);
  model::Geometry cyl;
  cyl.kind = Kind::kCylinder;
  cyl.radius = 0.1;
  cyl.length = 0.4;
  cyl.lMg.linear() =
      Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()).toRotationMatrix();  // z -> x
  cyl.lMg.translation() = Eigen::Vector3d(0, 2, 0);
  model::Geometry sph;
  sph.kind = Kind::kSphere;
  sph.radius = 0.15;
  sph.lMg.translation() = Eigen::Vector3d(0, 0, 2);
  model::Geometry cap;
  cap.kind = Kind::kCapsule;
  cap.radius = 0.05;
  cap.length = 0.3;
  cap.lMg.translation() = Eigen::Vector3d(0, -2, 0);
  l.geometry = {box, cyl, sph, cap};
  return model::Model("primitives", {l}, {});
}

//! A base pose that is neither identity nor axis-aligned (exercises the world transforms).
Eigen::Isometry3d tilted_base() {
  Eigen::Isometry3d wMb = Eigen::Isometry3d::Identity();
  wMb.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  wMb.translation() = Eigen::Vector3d(0.3, -0.5, 0.8);
  return wMb;
}

struct PrimitiveRig {
  model::Model model = primitives_model();
  model::Data data{model};
  Eigen::Isometry3d wMb = tilted_base();
  RobotGeometry robot{model};
  PrimitiveRig() {
    EXPECT_EQ(model::forward_kinematics(model, data, Eigen::VectorXd(0)), Status::kOk);
    EXPECT_TRUE(robot.update(data, wMb));
  }
  //! Ray cast with origin and direction given in the base frame; -1 on a miss.
  double cast(const Eigen::Vector3d& o_b, const Eigen::Vector3d& d_b, double max = 10.0,
              int* prim = nullptr) const {
    double t = -1.0;
    if (!robot.raycast(wMb * o_b, wMb.linear() * d_b.normalized(), max, t, prim)) return -1.0;
    return t;
  }
};

}  // namespace

// ---------------------------------------------------------------------------------------------
// RobotGeometry

TEST(RobotGeometry, CollectsEveryLinkPrimitive) {
  ArmRig rig;
  std::size_t n = 0;
  for (const auto& l : rig.model.links()) n += l.geometry.size();
  EXPECT_GE(n, 8u);  // dock, shoulder, two arm segments, wrist, palm, two fingers
  EXPECT_EQ(rig.robot.size(), n);
  EXPECT_TRUE(rig.robot.posed());
  EXPECT_FALSE(rig.robot.bounds().isEmpty());
}

TEST(RobotGeometry, RaycastBoxFaceMatchesAnalyticDistance) {
  PrimitiveRig r;
  int prim = -1;
  EXPECT_NEAR(r.cast({0, 0, 0}, {1, 0, 0}, 10.0, &prim), 0.9, 1e-12);  // face x = 0.9
  EXPECT_EQ(prim, 0);
  EXPECT_NEAR(r.cast({1, -1, 0.25}, {0, 1, 0}), 0.8, 1e-12);  // face y = -0.2, off-centre
  EXPECT_NEAR(r.cast({1, 0, 0.1}, {0, 0, 1}), 0.0, 0.0);      // origin inside
  EXPECT_EQ(r.cast({0, 0, 0}, {1, 0, 0}, 0.85), -1.0);        // beyond max_distance
  EXPECT_EQ(r.cast({0, 0, 0.31}, {1, 0, 0}), -1.0);           // passes just above the top
}

TEST(RobotGeometry, RaycastCylinderSideAndCapMatchAnalyticDistance) {
  PrimitiveRig r;
  int prim = -1;
  EXPECT_NEAR(r.cast({0, 1, 0}, {0, 1, 0}, 10.0, &prim), 0.9, 1e-12);  // side at y = 1.9
  EXPECT_EQ(prim, 1);
  EXPECT_NEAR(r.cast({0.15, 2, 1}, {0, 0, -1}), 1.0 - 0.1, 1e-12);  // side from above
  EXPECT_NEAR(r.cast({-1, 2, 0}, {1, 0, 0}), 0.8, 1e-12);           // cap at x = -0.2
  EXPECT_NEAR(r.cast({1, 2.05, 0.05}, {-1, 0, 0}), 0.8, 1e-12);     // other cap, off-axis
  EXPECT_EQ(r.cast({-1, 2, 0.11}, {1, 0, 0}), -1.0);                // just outside the rim
  EXPECT_EQ(r.cast({0.25, 1, 0}, {0, 1, 0}), -1.0);                 // beyond the cap plane
  // Oblique into the cap: from (-1, 2, 0) towards (-0.2, 2, 0.05), inside the cap disc.
  const Eigen::Vector3d o(-1, 2, 0), p(-0.2, 2, 0.05);
  EXPECT_NEAR(r.cast(o, p - o), (p - o).norm(), 1e-12);
}

TEST(RobotGeometry, RaycastSphereMatchesAnalyticDistance) {
  PrimitiveRig r;
  int prim = -1;
  EXPECT_NEAR(r.cast({0, 0, 0}, {0, 0, 1}, 10.0, &prim), 1.85, 1e-12);
  EXPECT_EQ(prim, 2);
  EXPECT_NEAR(r.cast({0.1, 0, 0}, {0, 0, 1}), 2.0 - std::sqrt(0.15 * 0.15 - 0.01), 1e-12);
  EXPECT_EQ(r.cast({0.16, 0, 0}, {0, 0, 1}), -1.0);
  EXPECT_EQ(r.cast({0, 0, 3}, {0, 0, 1}), -1.0);  // sphere behind the origin
}

TEST(RobotGeometry, RaycastCapsuleCapAndSideMatchAnalyticDistance) {
  PrimitiveRig r;
  int prim = -1;
  EXPECT_NEAR(r.cast({0, -2, -1}, {0, 0, 1}, 10.0, &prim), 0.8, 1e-12);  // cap apex z = -0.2
  EXPECT_EQ(prim, 3);
  EXPECT_NEAR(r.cast({0.03, -2, -1}, {0, 0, 1}), 1.0 - 0.15 - 0.04, 1e-12);  // cap, off-axis
  EXPECT_NEAR(r.cast({0, -2, 1}, {0, 0, -1}), 0.8, 1e-12);                   // top cap
  EXPECT_NEAR(r.cast({-1, -2, 0.1}, {1, 0, 0}), 0.95, 1e-12);                // straight part
  EXPECT_NEAR(r.cast({-1, -2, 0.18}, {1, 0, 0}), 1.0 - std::sqrt(0.05 * 0.05 - 0.03 * 0.03),
              1e-12);                                  // beside the cap sphere (z = 0.15 + 0.03)
  EXPECT_EQ(r.cast({-1, -2, 0.21}, {1, 0, 0}), -1.0);  // above the top
}

TEST(RobotGeometry, RaycastAgreesWithTheSignedDistanceOnRandomRays) {
  // The all-joint-types chain (box, cylinder, capsule, sphere) at random joint positions.
  const model::Model m = model::load_urdf_string(skinaid::testing::kAllJointsUrdf, "all_joints");
  model::Data d(m);
  RobotGeometry robot(m);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Eigen::Isometry3d wMb = tilted_base();
  int hits = 0, misses = 0;
  for (int pose = 0; pose < 20; ++pose) {
    ASSERT_EQ(model::forward_kinematics(m, d, skinaid::testing::random_q(m, rng)), Status::kOk);
    ASSERT_TRUE(robot.update(d, wMb));
    for (int k = 0; k < 200; ++k) {
      // Aim from 1 m around a primitive centre towards a random point near it.
      const auto& g = robot.primitives()[static_cast<std::size_t>(k) % robot.size()];
      const Eigen::Vector3d target = g.centre_w + 0.08 * Eigen::Vector3d(u(rng), u(rng), u(rng));
      Eigen::Vector3d o = target + Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
      const Eigen::Vector3d dir = (target - o).normalized();
      if (oracle_sd(m, d, wMb, o) <= 0.0) continue;
      double t = -1.0;
      const bool hit = robot.raycast(o, dir, 3.0, t);
      // March along the ray: everything before t is outside, the surface is at t.
      const double end = hit ? t : 3.0;
      for (int s = 0; s < 200; ++s) {
        const double ts = end * s / 200.0;
        ASSERT_GT(oracle_sd(m, d, wMb, o + ts * dir), -1e-9) << pose << " " << k << " " << ts;
      }
      if (hit) {
        ++hits;
        EXPECT_NEAR(oracle_sd(m, d, wMb, o + t * dir), 0.0, 1e-9) << pose << " " << k;
        EXPECT_LT(oracle_sd(m, d, wMb, o + (t + 1e-4) * dir), 1e-12);  // it does go in
      } else {
        ++misses;
      }
    }
  }
  EXPECT_GT(hits, 1000);
  EXPECT_GT(misses, 20);
}

TEST(RobotGeometry, SignedDistanceMatchesTheLinkGeometry) {
  ArmRig rig(tilted_base());
  std::mt19937 rng(3);
  const Eigen::AlignedBox3d box = rig.robot.bounds();
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int inside = 0;
  for (int k = 0; k < 5000; ++k) {
    const Eigen::Vector3d a(u(rng), u(rng), u(rng));
    const Eigen::Vector3d p = box.min() - Eigen::Vector3d::Constant(0.1) +
                              a.cwiseProduct(box.sizes() + Eigen::Vector3d::Constant(0.2));
    const double want = rig.sd(p);
    ASSERT_NEAR(rig.robot.signed_distance(p), want, 1e-12) << k;
    for (const double pad : {0.0, 0.02, 0.1}) {
      if (std::abs(want - pad) > 1e-9) {
        ASSERT_EQ(rig.robot.closer_than(p, pad), want < pad);
      }
    }
    inside += want < 0.0 ? 1 : 0;
  }
  EXPECT_GT(inside, 20);
}

TEST(RobotGeometry, UnposedAndInvalidInputsAreEmpty) {
  const model::Model m = primitives_model();
  model::Data d(m);
  RobotGeometry robot(m);
  double t = -1.0;
  EXPECT_FALSE(robot.posed());
  EXPECT_EQ(robot.signed_distance({1, 0, 0}), kInf);
  EXPECT_FALSE(robot.raycast({0, 0, 0}, {1, 0, 0}, 10.0, t));
  EXPECT_FALSE(robot.update(d, Eigen::Isometry3d::Identity()));  // no forward kinematics yet
  ASSERT_EQ(model::forward_kinematics(m, d, Eigen::VectorXd(0)), Status::kOk);
  Eigen::Isometry3d bad = Eigen::Isometry3d::Identity();
  bad.translation().x() = std::nan("");
  EXPECT_FALSE(robot.update(d, bad));
  ASSERT_TRUE(robot.update(d, Eigen::Isometry3d::Identity()));
  const double nan = std::nan("");
  EXPECT_EQ(robot.signed_distance({nan, 0, 0}), kInf);
  EXPECT_FALSE(robot.closer_than({nan, 0, 0}, 1.0));
  EXPECT_FALSE(robot.raycast({nan, 0, 0}, {1, 0, 0}, 10.0, t));
  EXPECT_FALSE(robot.raycast({0, 0, 0}, {1, 0, 0}, -1.0, t));
  EXPECT_EQ(t, -1.0);
  EXPECT_TRUE(robot.raycast({0, 0, 0}, {1, 0, 0}, 10.0, t));
  EXPECT_DOUBLE_EQ(t, 0.9);
}

// ---------------------------------------------------------------------------------------------
// SelfFilter

TEST(SelfFilter, PaddingIsValidated) {
  EXPECT_DOUBLE_EQ(SelfFilter().padding(), 0.02);
  EXPECT_DOUBLE_EQ(SelfFilter(0.0).padding(), 0.0);
  EXPECT_THROW(SelfFilter(-0.01), ConfigError);
  EXPECT_THROW(SelfFilter(std::nan("")), ConfigError);
}

TEST(SelfFilter, FridgeFrameLosesEveryRobotPointAndNoFarScenePoint) {
  const sim::Scene scene =
      sim::load_scene(std::string(SKINAID_SOURCE_DIR) + "/scenes/fridge/scene.yaml");
  const sim::SceneGeometry geo(scene);
  ArmRig rig(scene.wMb);
  DepthCameraModel cam = load_camera_model(calib("cameras/kinect-v1.yaml"));
  cam.quantisation = 0.0;  // exact depths: robot pixels back-project onto its surface
  const Eigen::Isometry3d wMc = scene.cameras.at("behind_user");
  DepthRenderer renderer(cam, geo, 1, /*noise=*/false);
  const DepthImage scene_only = renderer.render(wMc);  // copy
  EXPECT_EQ(renderer.render(wMc, nullptr).data.size(), scene_only.data.size());
  for (std::size_t i = 0; i < scene_only.data.size(); ++i) {
    const float a = scene_only.data[i], b = renderer.image().data[i];
    ASSERT_TRUE((std::isnan(a) && std::isnan(b)) || a == b) << i;  // no robot: unchanged
  }
  const DepthImage& img = renderer.render(wMc, &rig.robot);
  std::size_t robot_pixels = 0;
  for (std::size_t i = 0; i < img.data.size(); ++i) {
    const float a = scene_only.data[i], b = img.data[i];
    if (std::isfinite(b) && !(b == a)) {
      ++robot_pixels;
      ASSERT_TRUE(!std::isfinite(a) || b < a) << i;  // the robot only ever occludes
    }
  }
  EXPECT_GT(robot_pixels, 500u);

  Cloud cloud;
  depth_to_cloud(cam, img, wMc, cloud);
  ASSERT_TRUE(cloud.isOrganized());
  const Cloud before = cloud;
  const SelfFilter filter;  // padding 0.02
  const std::size_t removed = filter.filter(rig.robot, cloud);
  ASSERT_EQ(cloud.width, before.width);
  ASSERT_EQ(cloud.height, before.height);
  std::size_t on_robot = 0, near = 0, far_kept = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const auto& p = before.points[i];
    if (!std::isfinite(p.x)) {
      ASSERT_TRUE(std::isnan(cloud.points[i].x));
      continue;
    }
    const double sd = rig.sd(Eigen::Vector3d(p.x, p.y, p.z));
    const bool kept = std::isfinite(cloud.points[i].x);
    if (sd <= 1e-4) {
      ++on_robot;
      EXPECT_FALSE(kept) << "robot point " << i << " sd " << sd;
    } else if (sd > filter.padding() + 1e-9) {
      ++far_kept;
      EXPECT_TRUE(kept) << "scene point " << i << " sd " << sd;
      if (kept) {
        EXPECT_EQ(cloud.points[i].x, p.x);
        EXPECT_EQ(cloud.points[i].z, p.z);
      }
    } else if (sd < filter.padding() - 1e-9) {
      ++near;
      EXPECT_FALSE(kept) << "padded point " << i << " sd " << sd;
    }
  }
  // Every robot pixel is a point on the robot (float rounding of the cloud: well below 1e-4).
  EXPECT_GE(on_robot, robot_pixels);
  EXPECT_EQ(removed, on_robot + near);
  EXPECT_GT(far_kept, 100000u);
  EXPECT_EQ(cloud.size(), before.size());  // layout kept
  EXPECT_EQ(img.valid_count() - removed,
            static_cast<std::size_t>(std::count_if(
                cloud.begin(), cloud.end(), [](const auto& q) { return std::isfinite(q.x); })));
  EXPECT_FALSE(cloud.is_dense);
}

TEST(SelfFilter, UnorganisedCloudIsCompactedInOrderAndKeepsNaN) {
  const model::Model m = primitives_model();
  model::Data d(m);
  ASSERT_EQ(model::forward_kinematics(m, d, Eigen::VectorXd(0)), Status::kOk);
  RobotGeometry robot(m);
  ASSERT_TRUE(robot.update(d, Eigen::Isometry3d::Identity()));
  Cloud c;
  c.push_back({5.0f, 5.0f, 5.0f});    // far: kept
  c.push_back({1.0f, 0.0f, 0.0f});    // box centre: removed
  c.push_back({kNaNf, 0.0f, 0.0f});   // invalid: kept, not counted
  c.push_back({0.89f, 0.0f, 0.0f});   // 1 cm in front of the box face: removed (padding 2 cm)
  c.push_back({0.87f, 0.0f, 0.0f});   // 3 cm in front: kept
  c.push_back({1.0f, kNaNf, kNaNf});  // invalid: kept
  c.push_back({0.0f, 0.0f, 2.1f});    // inside the sphere: removed
  c.push_back({0.0f, 0.0f, 1.5f});    // 35 cm below it: kept
  c.is_dense = false;
  const SelfFilter f;
  EXPECT_EQ(f.filter(robot, c), 3u);
  ASSERT_EQ(c.size(), 5u);
  EXPECT_EQ(c.width, 5u);
  EXPECT_EQ(c.height, 1u);
  EXPECT_FLOAT_EQ(c[0].x, 5.0f);
  EXPECT_TRUE(std::isnan(c[1].x));
  EXPECT_FLOAT_EQ(c[2].x, 0.87f);
  EXPECT_TRUE(std::isnan(c[3].y));
  EXPECT_FLOAT_EQ(c[4].z, 1.5f);
  // Padding 0: only points inside the robot go.
  c.push_back({0.99f, 0.0f, 0.0f});
  EXPECT_EQ(SelfFilter(0.0).filter(robot, c), 1u);
  EXPECT_EQ(c.size(), 5u);
  // An unposed robot removes nothing.
  c.push_back({1.0f, 0.0f, 0.0f});
  EXPECT_EQ(f.filter(RobotGeometry(m), c), 0u);
  EXPECT_EQ(c.size(), 6u);
}

TEST(SelfFilter, OrganisedCloudNaNStaysNaNAndIsNotCounted) {
  const model::Model m = primitives_model();
  model::Data d(m);
  ASSERT_EQ(model::forward_kinematics(m, d, Eigen::VectorXd(0)), Status::kOk);
  RobotGeometry robot(m);
  ASSERT_TRUE(robot.update(d, Eigen::Isometry3d::Identity()));
  Cloud c(2, 2);
  c.at(0, 0) = {kNaNf, kNaNf, kNaNf};
  c.at(1, 0) = {1.0f, 0.0f, 0.0f};  // on the robot
  c.at(0, 1) = {3.0f, 3.0f, 3.0f};
  c.at(1, 1) = {kNaNf, 0.0f, 0.0f};
  c.is_dense = false;
  EXPECT_EQ(SelfFilter().filter(robot, c), 1u);
  EXPECT_EQ(c.width, 2u);
  EXPECT_EQ(c.height, 2u);
  EXPECT_TRUE(std::isnan(c.at(0, 0).x));
  EXPECT_TRUE(std::isnan(c.at(1, 0).x) && std::isnan(c.at(1, 0).y) && std::isnan(c.at(1, 0).z));
  EXPECT_FLOAT_EQ(c.at(0, 1).x, 3.0f);
  EXPECT_TRUE(std::isnan(c.at(1, 1).x));
  EXPECT_FLOAT_EQ(c.at(1, 1).y, 0.0f);  // untouched
  // Running again removes nothing: NaN is never counted.
  EXPECT_EQ(SelfFilter().filter(robot, c), 0u);
}

TEST(SelfFilter, UpdateFilterAndRobotRenderAllocateNothing) {
  const sim::Scene scene =
      sim::load_scene(std::string(SKINAID_SOURCE_DIR) + "/scenes/fridge/scene.yaml");
  const sim::SceneGeometry geo(scene);
  ArmRig rig(scene.wMb);
  const DepthCameraModel cam = load_camera_model(calib("cameras/kinect-v1.yaml"));
  const Eigen::Isometry3d wMc = scene.cameras.at("behind_user");
  DepthRenderer renderer(cam, geo, 1, /*noise=*/true);
  Cloud cloud, unorganised;
  depth_to_cloud(cam, renderer.render(wMc, &rig.robot), wMc, cloud);
  unorganised = cloud;
  unorganised.width = static_cast<std::uint32_t>(unorganised.size());
  unorganised.height = 1;
  const SelfFilter filter;
  std::size_t removed = 0, removed_u = 0;
  bool updated = false;
  {
    skinaid::testing::AllocCounter count;
    updated = rig.robot.update(rig.data, scene.wMb);
    renderer.render(wMc, &rig.robot);
    removed = filter.filter(rig.robot, cloud);
    removed_u = filter.filter(rig.robot, unorganised);
    EXPECT_EQ(count.count(), 0u);
  }
  EXPECT_TRUE(updated);
  EXPECT_GT(removed, 500u);
  EXPECT_EQ(removed_u, removed);
  EXPECT_EQ(unorganised.size(), cloud.size() - removed);
}
