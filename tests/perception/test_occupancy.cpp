#define SKINAID_DEFINE_ALLOC_COUNTER
#include "skinaid/perception/occupancy.hpp"

#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "skinaid/perception/cloud.hpp"
#include "skinaid/sim/depth_render.hpp"
#include "skinaid/sim/geometry.hpp"
#include "support/aid_fixtures.hpp"
#include "support/alloc_counter.hpp"
#include "support/perception_fixtures.hpp"

using namespace skinaid;
using namespace skinaid::perception;
using skinaid::sim::DepthRenderer;
using skinaid::testing::calib;
using skinaid::testing::kinect;
using skinaid::testing::looking_along_x;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

sim::SceneObject box_object(const std::string& id, const Eigen::Vector3d& centre,
                            const Eigen::Vector3d& size) {
  sim::SceneObject o;
  o.id = id;
  o.kind = sim::ShapeKind::kBox;
  o.size = size;
  o.material.name = "matte";
  o.wMo = sim::pose_from_xyz_rpy(centre, {0, 0, 0});
  return o;
}

//! A 10 m square wall, 0.1 m thick, its near face at x = `distance`, facing the origin.
sim::Scene wall_scene(double distance) {
  sim::Scene s;
  s.name = "wall";
  s.objects.push_back(box_object("wall", {distance + 0.05, 0, 0}, {0.1, 10.0, 10.0}));
  return s;
}

//! One noise-free frame of `geo` from wMc, as a world-frame cloud.
Cloud frame(const sim::SceneGeometry& geo, const Eigen::Isometry3d& wMc) {
  const DepthCameraModel cam = kinect();
  DepthRenderer r(cam, geo, 1, /*noise=*/false);
  Cloud cloud;
  depth_to_cloud(cam, r.render(wMc), wMc, cloud);
  return cloud;
}

Eigen::Vector3d to_eigen(const pcl::PointXYZ& p) {
  return {p.x, p.y, p.z};
}

//! The fridge scene seen by the camera behind the user (the benchmark's view), and a map box
//! around it.
struct FridgeView {
  sim::Scene scene = sim::load_scene(std::string(SKINAID_SOURCE_DIR) + "/scenes/fridge/scene.yaml");
  sim::SceneGeometry geo{scene};
  Eigen::Isometry3d wMc = scene.cameras.at("behind_user");
  Eigen::AlignedBox3d box{Eigen::Vector3d(-0.8, -1.5, -0.1), Eigen::Vector3d(1.5, 1.2, 2.2)};
};

}  // namespace

TEST(Occupancy, ParamsAndBoxAreValidated) {
  OccupancyParams p;
  EXPECT_TRUE(p.validate().empty());
  p.resolution = 0.0;
  p.prob_hit = 0.4;
  p.prob_miss = 0.6;
  p.clamp_max = 0.3;
  EXPECT_EQ(p.validate().size(), 4u);
  EXPECT_THROW(
      OccupancyGrid(Eigen::AlignedBox3d(Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones()), p),
      ConfigError);
  EXPECT_THROW(OccupancyGrid(Eigen::AlignedBox3d()), ConfigError);  // empty box
}

TEST(Occupancy, BoxIsGrownToVoxelMultiplesAndMapsLikeOctomapKeys) {
  const OccupancyGrid g(
      Eigen::AlignedBox3d(Eigen::Vector3d(-0.31, 0.05, 0.0), Eigen::Vector3d(0.3, 0.5, 0.19)));
  EXPECT_NEAR(g.box().min().x(), -0.32, 1e-12);
  EXPECT_NEAR(g.box().min().y(), 0.04, 1e-12);
  EXPECT_NEAR(g.box().max().z(), 0.20, 1e-12);
  EXPECT_EQ(g.dims(), Eigen::Vector3i(31, 23, 10));
  EXPECT_EQ(g.count(VoxelState::kUnknown), g.size());
  // Same voxel as OctoMap's key for a few points.
  octomap::OcTree tree(0.02);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> ux(-0.32, 0.3), uy(0.04, 0.5), uz(0.0, 0.2);
  for (int n = 0; n < 200; ++n) {
    const Eigen::Vector3d p(ux(rng), uy(rng), uz(rng));
    Eigen::Vector3i v;
    ASSERT_TRUE(g.voxel_of(p, v));
    const octomap::OcTreeKey key = tree.coordToKey(p.x(), p.y(), p.z());
    EXPECT_EQ(v + g.key_offset() + Eigen::Vector3i::Constant(32768),
              Eigen::Vector3i(key[0], key[1], key[2]));
    EXPECT_LE((g.centre(v.x(), v.y(), v.z()) - p).cwiseAbs().maxCoeff(), 0.01 + 1e-12);
  }
  Eigen::Vector3i v;
  EXPECT_FALSE(g.voxel_of({1.0, 0.1, 0.1}, v));
  EXPECT_FALSE(g.voxel_of({NAN, 0.1, 0.1}, v));
}

TEST(Occupancy, RayClearsToTheHitAndMaxRangeClearsWithoutHit) {
  OccupancyGrid g(Eigen::AlignedBox3d(Eigen::Vector3d(-0.5, -0.5, -0.5), Eigen::Vector3d(3, 1, 1)));
  Cloud c;
  const Eigen::Vector3d o(0.011, 0.009, 0.012);
  c.points.push_back({1.01f, 0.013f, 0.007f});
  c.points.push_back({NAN, NAN, NAN});
  c.points.push_back({0.0f, 2.6f, 0.0f});  // beyond max range: clears only up to 1.2 m
  c.points.push_back({2.5f, 0.5f, 0.3f});  // beyond max range along another direction
  EXPECT_EQ(g.insert(c, o, 1.2), 3u);
  EXPECT_EQ(g.state_at({1.01, 0.01, 0.01}), VoxelState::kOccupied);
  for (double x = 0.0; x < 1.0; x += 0.01)
    EXPECT_EQ(g.state_at({x, 0.01, 0.01}), VoxelState::kFree) << x;
  EXPECT_EQ(g.state_at({1.03, 0.01, 0.01}), VoxelState::kUnknown);  // behind the hit
  EXPECT_EQ(g.state_at({0.01, 0.5, 0.01}), VoxelState::kFree);
  EXPECT_EQ(g.state_at({0.01, 0.99, 0.01}), VoxelState::kFree);  // up to the grid's end
  const Eigen::Vector3d d = (Eigen::Vector3d(2.5, 0.5, 0.3) - o).normalized();
  EXPECT_EQ(g.state_at(o + 1.15 * d), VoxelState::kFree);
  EXPECT_EQ(g.state_at(o + 1.25 * d), VoxelState::kUnknown);
  EXPECT_EQ(g.state_at(Eigen::Vector3d(2.5, 0.5, 0.3)), VoxelState::kUnknown);  // no hit
  EXPECT_EQ(g.state_at({0.5, 0.3, 0.01}), VoxelState::kUnknown);                // no ray there
  // Counted once per insert: one hit, one miss.
  Eigen::Vector3i v;
  ASSERT_TRUE(g.voxel_of({1.01, 0.01, 0.01}, v));
  EXPECT_FLOAT_EQ(g.log_odds(g.index(v.x(), v.y(), v.z())), g.hit_log_odds());
  ASSERT_TRUE(g.voxel_of({0.5, 0.01, 0.01}, v));
  EXPECT_FLOAT_EQ(g.log_odds(g.index(v.x(), v.y(), v.z())), g.miss_log_odds());
}

TEST(Occupancy, OneHitPerVoxelPerInsertAndHitsWinOverMisses) {
  OccupancyGrid g(Eigen::AlignedBox3d(Eigen::Vector3d(-0.5, -0.5, -0.5), Eigen::Vector3d(3, 1, 1)));
  Cloud c;
  // 50 points in one voxel, and 50 rays through that voxel to points behind it.
  for (int n = 0; n < 50; ++n)
    c.points.push_back({1.001f + 0.0003f * static_cast<float>(n), 0.005f, 0.005f});
  for (int n = 0; n < 50; ++n)
    c.points.push_back({2.0f + 0.01f * static_cast<float>(n), 0.005f, 0.005f});
  g.insert(c, Eigen::Vector3d(0.005, 0.005, 0.005), 10.0);
  Eigen::Vector3i v;
  ASSERT_TRUE(g.voxel_of({1.01, 0.005, 0.005}, v));
  const std::size_t idx = g.index(v.x(), v.y(), v.z());
  EXPECT_FLOAT_EQ(g.log_odds(idx), g.hit_log_odds());
  ASSERT_TRUE(g.voxel_of({0.5, 0.005, 0.005}, v));
  EXPECT_FLOAT_EQ(g.log_odds(g.index(v.x(), v.y(), v.z())), g.miss_log_odds());
  // Clamping: many inserts saturate at the clamps.
  for (int n = 0; n < 10; ++n) g.insert(c, Eigen::Vector3d(0.005, 0.005, 0.005), 10.0);
  EXPECT_FLOAT_EQ(g.log_odds(idx), g.clamp_max_log_odds());
  EXPECT_FLOAT_EQ(g.log_odds(g.index(v.x(), v.y(), v.z())), g.clamp_min_log_odds());
}

TEST(Occupancy, LogOddsAreQuantisedAndParamsMustBeRepresentable) {
  const OccupancyGrid g(Eigen::AlignedBox3d(Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones()));
  const OccupancyParams& p = g.params();
  // Each stored value is the nearest multiple of the quantum to OctoMap's float log-odds.
  const auto expect_quantised = [](float stored, double prob) {
    const double exact = std::log(prob / (1.0 - prob));
    const double q = static_cast<double>(stored) / kLogOddsQuantum;
    EXPECT_EQ(q, std::round(q)) << prob;
    EXPECT_LE(std::abs(stored - exact), 0.5 * kLogOddsQuantum + 1e-9) << prob;
  };
  expect_quantised(g.hit_log_odds(), p.prob_hit);
  expect_quantised(g.miss_log_odds(), p.prob_miss);
  expect_quantised(g.clamp_min_log_odds(), p.clamp_min);
  expect_quantised(g.clamp_max_log_odds(), p.clamp_max);
  EXPECT_EQ(g.threshold_log_odds(), 0.0f);  // logit(0.5), exactly
  // An increment that rounds to zero quanta, and log-odds beyond the 16-bit range, are rejected.
  OccupancyParams bad;
  bad.prob_hit = 0.50005;       // log-odds 0.0002 < 1/2048
  bad.clamp_max = 1.0 - 1e-15;  // log-odds 34.5 > 31
  EXPECT_EQ(bad.validate().size(), 2u);
  OccupancyParams fine;
  fine.prob_hit = 0.5003;  // log-odds 0.0012: one quantum
  fine.clamp_max = 0.999;  // log-odds 6.9
  EXPECT_TRUE(fine.validate().empty());
}

TEST(Occupancy, StampWrapAroundKeepsObservationsAndOneUpdatePerInsert) {
  // The 16-bit insert stamps wrap after 16383 inserts (one pass resets them); across the wrap,
  // observed voxels stay observed, unobserved ones unknown, and a voxel both hit and crossed in
  // one insert still gets exactly one hit.
  OccupancyGrid g(Eigen::AlignedBox3d(Eigen::Vector3d::Zero(), Eigen::Vector3d(0.4, 0.1, 0.1)));
  const Eigen::Vector3d o(0.01, 0.05, 0.05);
  Cloud c;
  c.points.push_back({0.31f, 0.05f, 0.05f});  // hit; its ray clears x in [0, 0.3)
  Cloud both;  // hits the voxel at x = 0.15 and crosses it on the way to x = 0.31
  both.points.push_back({0.31f, 0.05f, 0.05f});
  both.points.push_back({0.15f, 0.05f, 0.05f});
  Eigen::Vector3i v;
  ASSERT_TRUE(g.voxel_of({0.31, 0.05, 0.05}, v));
  const std::size_t hit = g.index(v.x(), v.y(), v.z());
  ASSERT_TRUE(g.voxel_of({0.15, 0.05, 0.05}, v));
  const std::size_t mid = g.index(v.x(), v.y(), v.z());
  ASSERT_TRUE(g.voxel_of({0.15, 0.01, 0.05}, v));
  const std::size_t unseen = g.index(v.x(), v.y(), v.z());
  int checked = 0;
  for (int n = 1; n <= 16383 + 8; ++n) {
    if (n < 16383 - 3) {
      g.insert(c, o, 10.0);
      continue;
    }
    // Around the wrap: the saturated free voxel gets one hit (-2.0 + 0.85 < 0: still free), then
    // clears again; the hit voxel stays saturated.
    g.insert(both, o, 10.0);
    EXPECT_FLOAT_EQ(g.log_odds(mid), g.clamp_min_log_odds() + g.hit_log_odds()) << n;
    EXPECT_EQ(g.state(mid), VoxelState::kFree) << n;
    g.insert(c, o, 10.0);
    ++n;
    EXPECT_FLOAT_EQ(g.log_odds(mid),
                    std::max(g.clamp_min_log_odds(),
                             g.clamp_min_log_odds() + g.hit_log_odds() + g.miss_log_odds()))
        << n;
    EXPECT_FLOAT_EQ(g.log_odds(hit), g.clamp_max_log_odds()) << n;
    EXPECT_EQ(g.state(hit), VoxelState::kOccupied) << n;
    EXPECT_EQ(g.state(unseen), VoxelState::kUnknown) << n;
    for (int m = 0; m < 4; ++m) g.insert(c, o, 10.0);  // saturate the free voxel again
    n += 4;
    EXPECT_FLOAT_EQ(g.log_odds(mid), g.clamp_min_log_odds()) << n;
    ++checked;
  }
  EXPECT_GE(checked, 2);  // at least one check on each side of the wrap
}

TEST(Occupancy, FridgeFromBehindUserMatchesTheSurfaces) {
  const FridgeView fridge;
  const sim::SceneGeometry& geo = fridge.geo;
  const Eigen::Isometry3d& wMc = fridge.wMc;
  const Cloud cloud = frame(geo, wMc);
  OccupancyGrid g(fridge.box);
  ASSERT_GT(g.insert(cloud, wMc.translation(), 5.0), 100000u);
  const double diag = std::sqrt(3.0) * g.resolution();
  // Precision: occupied voxel centres lie within one voxel diagonal of a surface.
  std::size_t occupied = 0, near_surface = 0;
  for (std::size_t i = 0; i < g.size(); ++i) {
    if (g.state(i) != VoxelState::kOccupied) continue;
    ++occupied;
    int obj = -1;
    near_surface += std::abs(geo.signed_distance(g.centre(i), obj)) <= diag ? 1 : 0;
  }
  // Recall: voxels holding a visible (back-projected) surface point are occupied.
  std::set<std::size_t> visible;
  for (const pcl::PointXYZ& p : cloud.points) {
    Eigen::Vector3i v;
    if (std::isfinite(p.x) && g.voxel_of(to_eigen(p), v))
      visible.insert(g.index(v.x(), v.y(), v.z()));
  }
  std::size_t recalled = 0;
  for (std::size_t i : visible) recalled += g.state(i) == VoxelState::kOccupied ? 1 : 0;
  ASSERT_GT(occupied, 1000u);
  const double precision = double(near_surface) / double(occupied);
  const double recall = double(recalled) / double(visible.size());
  std::printf("fridge/behind_user at %.2f m: %zu occupied, %zu free, precision %.4f, recall %.4f\n",
              g.resolution(), occupied, g.count(VoxelState::kFree), precision, recall);
  EXPECT_GE(precision, 0.95);
  EXPECT_GE(recall, 0.95);
  // Most of the grid is never seen (behind the fridge walls, outside the view).
  EXPECT_GT(g.count(VoxelState::kUnknown), g.size() / 2);
}

// In each insert mode: exact rays, discretized, discretized with thinned rays.
TEST(Occupancy, UnknownBehindAWallFreeInFront) {
  const sim::SceneGeometry geo(wall_scene(1.505));
  const Eigen::Isometry3d wMc = looking_along_x();
  const Cloud cloud = frame(geo, wMc);
  for (int mode = 0; mode < 3; ++mode) {
    OccupancyGrid g(
        Eigen::AlignedBox3d(Eigen::Vector3d(-0.2, -1.5, -1.2), Eigen::Vector3d(3.0, 1.5, 1.2)));
    g.insert(cloud, wMc.translation(), 5.0, mode > 0, mode == 2);
    for (double y : {-0.3, 0.0, 0.25}) {
      // near the camera, where thinned rays are sparsest
      EXPECT_EQ(g.state_at({0.3, 0.3 * y, 0.03}), VoxelState::kFree) << y << " mode " << mode;
      EXPECT_EQ(g.state_at({1.0, y, 0.1}), VoxelState::kFree) << y << " mode " << mode;
      EXPECT_EQ(g.state_at({1.45, y, 0.1}), VoxelState::kFree) << y << " mode " << mode;
      EXPECT_EQ(g.state_at({1.515, y, 0.1}), VoxelState::kOccupied) << y << " mode " << mode;
      // inside / behind the wall
      EXPECT_EQ(g.state_at({1.6, y, 0.1}), VoxelState::kUnknown) << y << " mode " << mode;
      EXPECT_EQ(g.state_at({2.5, y, 0.1}), VoxelState::kUnknown) << y << " mode " << mode;
    }
    // outside the field of view
    EXPECT_EQ(g.state_at({1.0, 0.0, 1.0}), VoxelState::kUnknown) << mode;
  }
}

TEST(Occupancy, RemovedObjectIsClearedWithinFiveFrames) {
  sim::Scene with = wall_scene(3.0);
  with.objects.push_back(box_object("box", {1.5, 0.0, 0.0}, {0.3, 0.3, 0.3}));
  const sim::SceneGeometry geo_with(with), geo_without(wall_scene(3.0));
  const Eigen::Isometry3d wMc = looking_along_x();
  const Cloud c_with = frame(geo_with, wMc), c_without = frame(geo_without, wMc);
  for (int mode = 0; mode < 3; ++mode) {  // exact, discretized, discretized with thinned rays
    SCOPED_TRACE("insert mode " + std::to_string(mode));
    const bool disc = mode > 0, thin = mode == 2;
    OccupancyGrid g(
        Eigen::AlignedBox3d(Eigen::Vector3d(-0.2, -1.5, -1.2), Eigen::Vector3d(3.5, 1.5, 1.2)));
    for (int n = 0; n < 10; ++n) g.insert(c_with, wMc.translation(), 5.0, disc, thin);
    const double diag = std::sqrt(3.0) * g.resolution();
    const int box = 1;
    std::vector<std::size_t> box_voxels;
    for (std::size_t i = 0; i < g.size(); ++i) {
      if (g.occupied(i) && std::abs(geo_with.object_signed_distance(box, g.centre(i))) <= diag)
        box_voxels.push_back(i);
    }
    ASSERT_GT(box_voxels.size(), 100u);
    int frames = 0;
    std::size_t left = box_voxels.size();
    while (left > 0 && frames < 20) {
      g.insert(c_without, wMc.translation(), 5.0, disc, thin);
      ++frames;
      left = 0;
      for (std::size_t i : box_voxels) left += g.occupied(i) ? 1 : 0;
      if (frames == 1) {
        EXPECT_EQ(left, box_voxels.size()) << "one miss must not clear a saturated hit";
      }
    }
    EXPECT_EQ(left, 0u);
    EXPECT_LE(frames, 5);
    for (std::size_t i : box_voxels) EXPECT_EQ(g.state(i), VoxelState::kFree);
  }
}

TEST(DistanceField, EqualsBruteForceOnARandomGrid) {
  OccupancyParams p;
  p.resolution = 0.1;
  OccupancyGrid g(Eigen::AlignedBox3d(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1.3, 0.9, 0.7)), p);
  DistanceField f(g);
  EXPECT_EQ(f.distance(Eigen::Vector3d(0.5, 0.5, 0.5)), kInf);  // nothing occupied yet
  ASSERT_TRUE(f.update(g));
  EXPECT_EQ(f.distance(Eigen::Vector3d(0.5, 0.5, 0.5)), kInf);
  std::mt19937_64 rng(20261215);
  std::uniform_real_distribution<float> ux(0.f, 1.3f), uy(0.f, 0.9f), uz(0.f, 0.7f);
  Cloud c;
  for (int n = 0; n < 25; ++n) c.points.push_back({ux(rng), uy(rng), uz(rng)});
  g.insert(c, Eigen::Vector3d(0.65, 0.45, 0.35), 10.0);
  ASSERT_TRUE(f.update(g));
  std::vector<Eigen::Vector3d> occ;
  for (std::size_t i = 0; i < g.size(); ++i)
    if (g.occupied(i)) occ.push_back(g.centre(i));
  ASSERT_GE(occ.size(), 10u);
  EXPECT_EQ(f.occupied_count(), occ.size());
  for (std::size_t i = 0; i < g.size(); ++i) {
    double best = kInf;
    for (const auto& o : occ) best = std::min(best, (o - g.centre(i)).norm());
    ASSERT_NEAR(f.distance(i), best, 1e-9) << i;
    ASSERT_NEAR(f.distance(g.centre(i)), best, 1e-9) << i;
  }
  EXPECT_EQ(f.distance(Eigen::Vector3d(-0.05, 0.5, 0.5)), kInf);  // outside the grid
  // Cones: random apexes (some outside the grid), directions, angles and ranges.
  std::uniform_real_distribution<double> ox(-0.3, 1.6), oy(-0.3, 1.2), oz(-0.3, 1.0), un(-1.0, 1.0),
      ang(0.02, 1.2), rng_r(0.1, 1.5);
  int found = 0, found_dilated = 0;
  const double margin = f.half_voxel_diagonal();
  for (int n = 0; n < 2000; ++n) {
    const Eigen::Vector3d o(ox(rng), oy(rng), oz(rng));
    Eigen::Vector3d dir(un(rng), un(rng), un(rng));
    if (dir.norm() < 0.1) continue;
    const double half = ang(rng), range = rng_r(rng);
    // Brute force on angles: inside when angle <= half; within `margin` of the cone when the
    // distance to its nearest generator line (or to the apex, behind it) is <= margin.
    double best = kInf, best_dilated = kInf;
    for (const auto& c0 : occ) {
      const Eigen::Vector3d v = c0 - o;
      const double d = v.norm();
      if (d > range) continue;
      const double angle = std::acos(std::clamp(v.dot(dir.normalized()) / d, -1.0, 1.0));
      if (angle <= half) best = std::min(best, d);
      const double to_cone = angle <= half             ? 0.0
                             : angle - half < M_PI / 2 ? d * std::sin(angle - half)
                                                       : d;
      if (to_cone <= margin) best_dilated = std::min(best_dilated, d);
    }
    const double got = f.nearest_in_cone(o, dir, half, range);
    const double got_dilated = f.nearest_in_cone(o, dir, half, range, margin);
    if (std::isfinite(best)) {
      ++found;
      ASSERT_NEAR(got, best, 1e-9) << n;
    } else {
      ASSERT_EQ(got, kInf) << n;
    }
    if (std::isfinite(best_dilated)) {
      ++found_dilated;
      ASSERT_NEAR(got_dilated, best_dilated, 1e-9) << n;
    } else {
      ASSERT_EQ(got_dilated, kInf) << n;
    }
  }
  EXPECT_GT(found_dilated, found);
  EXPECT_GT(found, 200);
}

TEST(DistanceField, SensorFacingAWallReadsItsDistance) {
  const double wall = 1.505;
  const sim::SceneGeometry geo(wall_scene(wall));
  const Eigen::Isometry3d wMc = looking_along_x();
  OccupancyGrid g(
      Eigen::AlignedBox3d(Eigen::Vector3d(-0.2, -1.5, -1.2), Eigen::Vector3d(3.0, 1.5, 1.2)));
  g.insert(frame(geo, wMc), wMc.translation(), 5.0);
  DistanceField f(g);
  f.update(g);
  const double half = 5.0 * M_PI / 180.0;  // GP2D120: 10 degree field of view
  const double margin = f.half_voxel_diagonal();
  for (double d : {0.03, 0.05, 0.12, 0.25, 0.37}) {
    for (double y : {-0.2, 0.0, 0.13}) {
      const Eigen::Vector3d s(wall - d, y, 0.07);
      EXPECT_NEAR(f.nearest_in_cone(s, Eigen::Vector3d::UnitX(), half, 0.4, margin), d,
                  g.resolution())
          << d << " " << y;
      // Without the margin the cone must be wider than the centre spacing to see the wall.
      if (d >= 0.2) {
        EXPECT_NEAR(f.nearest_in_cone(s, Eigen::Vector3d::UnitX(), half, 0.4), d, g.resolution())
            << d << " " << y;
      }
      EXPECT_NEAR(f.distance(s), d, g.resolution()) << d << " " << y;
      // Facing away, or out of range: nothing.
      EXPECT_EQ(f.nearest_in_cone(s, -Eigen::Vector3d::UnitX(), half, 0.4, margin), kInf);
      EXPECT_EQ(f.nearest_in_cone(s, Eigen::Vector3d::UnitX(), half, 0.4, margin),
                f.nearest_in_cone(s, Eigen::Vector3d::UnitX(), half, d + 0.04, margin));
      EXPECT_EQ(f.nearest_in_cone(s, Eigen::Vector3d::UnitX(), half, d - 0.015, margin), kInf);
    }
  }
  // Tilted by 30 degrees: the nearest centre in a 5 degree cone is d / cos(30 +- 5 degrees).
  const Eigen::Vector3d s(wall - 0.2, 0.0, 0.07);
  const Eigen::Vector3d dir(std::cos(M_PI / 6), std::sin(M_PI / 6), 0.0);
  const double got = f.nearest_in_cone(s, dir, half, 0.4);
  EXPECT_GE(got, 0.2 / std::cos(M_PI / 6 - half) - g.resolution());
  EXPECT_LE(got, 0.2 / std::cos(M_PI / 6 + half) + g.resolution());
}

TEST(Occupancy, InsertAndDistanceUpdateAllocateNothing) {
  const FridgeView fridge;
  const sim::SceneGeometry& geo = fridge.geo;
  const Eigen::Isometry3d& wMc = fridge.wMc;
  const Cloud cloud = frame(geo, wMc);
  OccupancyGrid g(fridge.box);
  DistanceField f(g);
  double d = 0.0;
  std::size_t allocs = 0;
  {
    skinaid::testing::AllocCounter counter;
    for (int n = 0; n < 2; ++n) {
      g.insert(cloud, wMc.translation(), 4.5);
      f.update(g);
      d += f.nearest_in_cone(wMc.translation(), wMc.linear().col(2), 0.2, 4.0);
      d += f.nearest_in_cone({0.7, -0.1, 0.8}, {1, 0, 0}, 0.1, 0.4, f.half_voxel_diagonal());
      d += f.distance(Eigen::Vector3d(0.5, 0.0, 1.0));
    }
    allocs = counter.count();
  }
  EXPECT_EQ(allocs, 0u);
  EXPECT_FALSE(std::isnan(d));
  EXPECT_TRUE(std::isfinite(f.nearest_in_cone(wMc.translation(), wMc.linear().col(2), 0.2, 4.0)));
  EXPECT_GT(f.occupied_count(), 1000u);
}

TEST(Occupancy, BtExportRoundTrips) {
  const sim::SceneGeometry geo(wall_scene(1.505));
  const Eigen::Isometry3d wMc = looking_along_x();
  OccupancyGrid g(
      Eigen::AlignedBox3d(Eigen::Vector3d(-0.2, -1.5, -1.2), Eigen::Vector3d(3.0, 1.5, 1.2)));
  g.insert(frame(geo, wMc), wMc.translation(), 5.0);
  const std::string path = std::string(SKINAID_BINARY_DIR) + "/test_occupancy_wall.bt";
  std::remove(path.c_str());
  const std::size_t occ = g.count(VoxelState::kOccupied), fr = g.count(VoxelState::kFree);
  ASSERT_GT(occ, 1000u);
  EXPECT_EQ(write_bt(g, path), occ + fr);
  octomap::OcTree tree(path);
  EXPECT_DOUBLE_EQ(tree.getResolution(), g.resolution());
  std::size_t occ_back = 0, free_back = 0;
  for (auto it = tree.begin_leafs(); it != tree.end_leafs(); ++it) {
    const std::size_t n = std::size_t{1} << (3 * (tree.getTreeDepth() - it.getDepth()));
    (tree.isNodeOccupied(*it) ? occ_back : free_back) += n;
    if (it.getDepth() == tree.getTreeDepth()) {
      // Finest leaves sit on our voxels with the same state.
      const Eigen::Vector3d c(it.getX(), it.getY(), it.getZ());
      ASSERT_EQ(g.state_at(c),
                tree.isNodeOccupied(*it) ? VoxelState::kOccupied : VoxelState::kFree);
    }
  }
  EXPECT_EQ(occ_back, occ);
  EXPECT_EQ(free_back, fr);
  try {
    write_bt(g, "/nonexistent-dir/x/map.bt");
    ADD_FAILURE() << "no ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent-dir/x/map.bt"), std::string::npos);
  }
}

TEST(Occupancy, DiscretizedInsertHasTheSameHits) {
  const sim::SceneGeometry geo(wall_scene(1.505));
  const Eigen::Isometry3d wMc = looking_along_x();
  const Cloud cloud = frame(geo, wMc);
  const Eigen::AlignedBox3d box(Eigen::Vector3d(-0.2, -1.5, -1.2), Eigen::Vector3d(3.0, 1.5, 1.2));
  OccupancyGrid exact(box), disc(box);
  exact.insert(cloud, wMc.translation(), 5.0);
  disc.insert(cloud, wMc.translation(), 5.0, /*discretize=*/true);
  std::size_t occ = 0, free_exact = 0, free_both = 0;
  for (std::size_t i = 0; i < exact.size(); ++i) {
    ASSERT_EQ(exact.occupied(i), disc.occupied(i)) << i;
    occ += exact.occupied(i) ? 1 : 0;
    if (exact.state(i) == VoxelState::kFree) {
      ++free_exact;
      free_both += disc.state(i) == VoxelState::kFree ? 1 : 0;
    }
  }
  EXPECT_GT(occ, 1000u);
  EXPECT_GE(double(free_both), 0.95 * double(free_exact));
  EXPECT_EQ(disc.state_at({1.0, 0.0, 0.1}), VoxelState::kFree);
}

// Thinned rays (insert thin_rays): the same hits as the exact insert, and nearly the same free
// space, on noisy Kinect frames of the fridge (the benchmark's view), frame after frame.
TEST(Occupancy, ThinRaysHaveTheSameHitsAndNearlyTheSameFreeSpace) {
  const FridgeView fridge;
  const sim::SceneGeometry& geo = fridge.geo;
  const Eigen::Isometry3d& wMc = fridge.wMc;
  const DepthCameraModel cam = kinect();
  DepthRenderer r(cam, geo, 9, /*noise=*/true);
  const Eigen::AlignedBox3d& box = fridge.box;
  OccupancyGrid exact(box), thin(box);
  for (int n = 0; n < 3; ++n) {
    Cloud cloud;
    depth_to_cloud(cam, r.render(wMc), wMc, cloud);
    exact.insert(cloud, wMc.translation(), 4.0);
    thin.insert(cloud, wMc.translation(), 4.0, /*discretize=*/true, /*thin_rays=*/true);
    std::size_t free_exact = 0, free_thin = 0, free_both = 0, hits_differ = 0, occupied = 0;
    for (std::size_t i = 0; i < exact.size(); ++i) {
      const bool a = exact.state(i) == VoxelState::kFree, b = thin.state(i) == VoxelState::kFree;
      free_exact += a ? 1 : 0;
      free_thin += b ? 1 : 0;
      free_both += a && b ? 1 : 0;
      occupied += exact.occupied(i) ? 1 : 0;
      // The first frame's hits are equal (later ones may differ where misses differ).
      if (n == 0) hits_differ += exact.occupied(i) != thin.occupied(i) ? 1 : 0;
    }
    const double jaccard = double(free_both) / double(free_exact + free_thin - free_both);
    std::printf(
        "frame %d: free exact %zu, thinned %zu, both %zu (|A∩B|/|A∪B| %.4f), %zu occupied\n", n,
        free_exact, free_thin, free_both, jaccard, occupied);
    EXPECT_EQ(hits_differ, 0u);
    EXPECT_GT(occupied, 10000u);
    EXPECT_GE(jaccard, 0.95) << "frame " << n;
  }
}

// insert_voxels (a cloud given as its hit voxels, DepthMapper's direct hits) leaves the same map
// as the discretized insert of the cloud, voxel for voxel, thinned or not: on a seeded random
// cloud with more distinct hit voxels than the hit list holds (2^18), points beyond max range
// and points outside the grid, over two inserts.
TEST(Occupancy, InsertVoxelsEqualsDiscretizedInsertOfTheCloud) {
  OccupancyParams p;
  p.resolution = 0.005;
  const Eigen::AlignedBox3d box(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1.0, 1.0, 0.25));
  const Eigen::Vector3d origin(0.5, 0.5, -0.3);  // below the grid
  const double max_range = 0.85;
  std::mt19937 rng(42);
  std::uniform_real_distribution<float> ux(-0.03f, 1.03f), uz(-0.01f, 0.26f);
  for (bool thin : {false, true}) {
    OccupancyGrid cloud_path(box, p), voxel_path(box, p);
    for (int n = 0; n < 2; ++n) {
      Cloud cloud;
      for (int k = 0; k < 500000; ++k) cloud.push_back(pcl::PointXYZ(ux(rng), ux(rng), uz(rng)));
      cloud.push_back(pcl::PointXYZ(std::nanf(""), 0.0f, 0.0f));
      const double max2 = max_range * max_range;
      std::vector<std::uint32_t> lists[2];
      Cloud per_point;
      for (std::size_t k = 0; k < cloud.size(); ++k) {
        const pcl::PointXYZ& q = cloud.points[k];
        if (!std::isfinite(q.x)) continue;
        const std::uint32_t idx = voxel_path.hit_voxel(q.x, q.y, q.z, origin, max2);
        if (idx == OccupancyGrid::kNoVoxel)
          per_point.push_back(q);
        else
          lists[k < cloud.size() / 2 ? 0 : 1].push_back(idx);
      }
      std::set<std::uint32_t> distinct(lists[0].begin(), lists[0].end());
      distinct.insert(lists[1].begin(), lists[1].end());
      EXPECT_GT(distinct.size(), std::size_t{1} << 18) << "the hit list must overflow";
      EXPECT_GT(per_point.size(), 10000u);
      const std::uint32_t* ptrs[2] = {lists[0].data(), lists[1].data()};
      const std::size_t sizes[2] = {lists[0].size(), lists[1].size()};
      const std::size_t used_cloud =
          cloud_path.insert(cloud, origin, max_range, /*discretize=*/true, thin);
      const std::size_t used_voxels =
          voxel_path.insert_voxels(ptrs, sizes, 2, per_point, origin, max_range, thin);
      EXPECT_EQ(used_cloud, used_voxels);
      std::size_t differ = 0, occupied = 0, free = 0;
      for (std::size_t i = 0; i < cloud_path.size(); ++i) {
        differ += cloud_path.state(i) != voxel_path.state(i) ||
                          cloud_path.log_odds(i) != voxel_path.log_odds(i)
                      ? 1
                      : 0;
        occupied += cloud_path.occupied(i) ? 1 : 0;
        free += cloud_path.state(i) == VoxelState::kFree ? 1 : 0;
      }
      EXPECT_EQ(differ, 0u) << "thin " << thin << " insert " << n;
      EXPECT_GT(occupied, 100000u);
      EXPECT_GT(free, 100000u);
    }
  }
}

TEST(DistanceField, RecomputesOnlyWhenTheOccupiedSetChanges) {
  OccupancyParams p;
  p.resolution = 0.1;
  OccupancyGrid g(Eigen::AlignedBox3d(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1.0, 1.0, 1.0)), p);
  DistanceField f(g);
  ASSERT_TRUE(f.update(g));
  EXPECT_EQ(f.recomputations(), 1u);  // the first update always computes
  Cloud c;
  c.points.push_back({0.85f, 0.55f, 0.55f});
  g.insert(c, Eigen::Vector3d(0.05, 0.55, 0.55), 10.0);
  ASSERT_TRUE(f.update(g));
  EXPECT_EQ(f.recomputations(), 2u);
  EXPECT_NEAR(f.distance(Eigen::Vector3d(0.55, 0.55, 0.55)), 0.3, 1e-9);
  // The same frame again: more log-odds, the same occupied voxel, nothing to recompute.
  g.insert(c, Eigen::Vector3d(0.05, 0.55, 0.55), 10.0);
  ASSERT_TRUE(f.update(g));
  EXPECT_EQ(f.recomputations(), 2u);
  EXPECT_NEAR(f.distance(Eigen::Vector3d(0.55, 0.55, 0.55)), 0.3, 1e-9);
  // A new obstacle nearer: recomputed, the distance follows.
  c.points[0] = {0.75f, 0.55f, 0.55f};
  g.insert(c, Eigen::Vector3d(0.05, 0.55, 0.55), 10.0);
  ASSERT_TRUE(f.update(g));
  EXPECT_EQ(f.recomputations(), 3u);
  EXPECT_NEAR(f.distance(Eigen::Vector3d(0.55, 0.55, 0.55)), 0.2, 1e-9);
  // Cleared to nothing: recomputed to +inf everywhere.
  g.clear();
  ASSERT_TRUE(f.update(g));
  EXPECT_EQ(f.recomputations(), 4u);
  EXPECT_EQ(f.distance(Eigen::Vector3d(0.55, 0.55, 0.55)), kInf);
}

TEST(DistanceField, WindowedFieldIsExactUpToItsMarginAndEmptyOutside) {
  OccupancyParams p;
  p.resolution = 0.05;
  OccupancyGrid g(Eigen::AlignedBox3d(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(2.0, 1.5, 1.0)), p);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<float> ux(0.f, 2.0f), uy(0.f, 1.5f), uz(0.f, 1.0f);
  Cloud c;
  for (int n = 0; n < 60; ++n) c.points.push_back({ux(rng), uy(rng), uz(rng)});
  g.insert(c, Eigen::Vector3d(1.0, 0.75, 0.5), 10.0);
  DistanceField full(g), win(g);
  ASSERT_TRUE(full.update(g));
  const Eigen::AlignedBox3d inner(Eigen::Vector3d(0.6, 0.4, 0.3), Eigen::Vector3d(1.2, 0.9, 0.6));
  const double margin = 0.3;
  const Eigen::AlignedBox3d window(inner.min().array() - margin, inner.max().array() + margin);
  ASSERT_TRUE(win.update(g, window));
  int exact = 0;
  for (std::size_t i = 0; i < g.size(); ++i) {
    const Eigen::Vector3d x = g.centre(i);
    // The window covers every voxel the box touches: voxels whose centre is more than half a
    // voxel outside it hold nothing.
    const Eigen::AlignedBox3d touched(window.min().array() - 0.5 * p.resolution - 1e-6,
                                      window.max().array() + 0.5 * p.resolution + 1e-6);
    if (!touched.contains(x)) {
      EXPECT_EQ(win.distance(i), kInf) << i;
      continue;
    }
    EXPECT_GE(win.distance(i), full.distance(i) - 1e-9) << i;  // never nearer than the truth
    if (inner.contains(x) && full.distance(i) <= margin) {
      EXPECT_NEAR(win.distance(i), full.distance(i), 1e-9) << i;
      ++exact;
    }
  }
  EXPECT_GT(exact, 20);
  // Cones from inside the inner box agree with the full field up to the margin.
  const double hd = full.half_voxel_diagonal();
  std::uniform_real_distribution<double> ix(0.6, 1.2), iy(0.4, 0.9), iz(0.3, 0.6), un(-1, 1);
  for (int n = 0; n < 300; ++n) {
    const Eigen::Vector3d o(ix(rng), iy(rng), iz(rng)), d(un(rng), un(rng), un(rng));
    if (d.norm() < 0.1) continue;
    EXPECT_EQ(win.nearest_in_cone(o, d, 0.4, margin - hd, hd),
              full.nearest_in_cone(o, d, 0.4, margin - hd, hd))
        << n;
  }
  // Moving the window forgets the old one.
  const Eigen::AlignedBox3d other(Eigen::Vector3d(1.5, 1.0, 0.0), Eigen::Vector3d(2.0, 1.5, 1.0));
  ASSERT_TRUE(win.update(g, other));
  EXPECT_EQ(win.distance(Eigen::Vector3d(0.9, 0.65, 0.45)), kInf);
}

// The two-thread insert and transform (set_parallel) give bit-identical maps and fields to the
// serial ones, frame after frame, in both insert modes and with and without a window.
TEST(Occupancy, TwoThreadInsertAndFieldEqualSerial) {
  const FridgeView fridge;
  const sim::SceneGeometry& geo = fridge.geo;
  const Eigen::Isometry3d& wMc = fridge.wMc;
  const DepthCameraModel cam = kinect();
  DepthRenderer r(cam, geo, 5, /*noise=*/true);
  const Eigen::AlignedBox3d& box = fridge.box;
  OccupancyGrid serial(box), twin(box);
  DistanceField fs(serial), ft(twin);
  const Eigen::AlignedBox3d window(Eigen::Vector3d(0.0, -0.6, 0.3), Eigen::Vector3d(1.0, 0.4, 1.4));
  for (int n = 0; n < 4; ++n) {
    Cloud cloud;
    depth_to_cloud(cam, r.render(wMc), wMc, cloud);
    ASSERT_GT(cloud.size(), 100000u);
    const bool disc = n >= 2, thin = n == 3;  // exact, exact, discretized, thinned rays
    set_parallel(false);
    EXPECT_FALSE(parallel());
    const std::size_t used_s = serial.insert(cloud, wMc.translation(), 4.0, disc, thin);
    if (n % 2) {
      fs.update(serial, window);
    } else {
      fs.update(serial);
    }
    set_parallel(true);
    EXPECT_TRUE(parallel());
    const std::size_t used_t = twin.insert(cloud, wMc.translation(), 4.0, disc, thin);
    if (n % 2) {
      ft.update(twin, window);
    } else {
      ft.update(twin);
    }
    EXPECT_EQ(used_s, used_t);
    std::size_t states_differ = 0, odds_differ = 0, dist_differ = 0, occupied = 0, free = 0;
    for (std::size_t i = 0; i < serial.size(); ++i) {
      states_differ += serial.state(i) != twin.state(i) ? 1 : 0;
      odds_differ += serial.log_odds(i) != twin.log_odds(i) ? 1 : 0;
      const double a = fs.distance(i), b = ft.distance(i);
      dist_differ += (a == b) ? 0 : 1;
      occupied += serial.state(i) == VoxelState::kOccupied ? 1 : 0;
      free += serial.state(i) == VoxelState::kFree ? 1 : 0;
    }
    EXPECT_EQ(states_differ, 0u) << "frame " << n;
    EXPECT_EQ(odds_differ, 0u) << "frame " << n;
    EXPECT_EQ(dist_differ, 0u) << "frame " << n;
    EXPECT_EQ(fs.occupied_count(), ft.occupied_count());
    EXPECT_GT(occupied, 1000u);
    EXPECT_GT(free, 10000u);
  }
  set_parallel(true);
}

// A grid large enough for the two-thread transform (>= 32768 voxels) against brute force.
TEST(DistanceField, TwoThreadTransformEqualsBruteForce) {
  OccupancyParams p;
  p.resolution = 0.05;
  OccupancyGrid g(Eigen::AlignedBox3d(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(2.0, 1.6, 1.4)), p);
  ASSERT_GE(g.size(), 32768u);
  DistanceField f(g);
  std::mt19937_64 rng(20261217);
  std::uniform_real_distribution<float> ux(0.f, 2.0f), uy(0.f, 1.6f), uz(0.f, 1.4f);
  Cloud c;
  for (int n = 0; n < 40; ++n) c.points.push_back({ux(rng), uy(rng), uz(rng)});
  g.insert(c, Eigen::Vector3d(1.0, 0.8, 0.7), 10.0);
  set_parallel(true);
  ASSERT_TRUE(f.update(g));
  std::vector<Eigen::Vector3d> occ;
  for (std::size_t i = 0; i < g.size(); ++i)
    if (g.occupied(i)) occ.push_back(g.centre(i));
  ASSERT_GE(occ.size(), 20u);
  for (std::size_t i = 0; i < g.size(); ++i) {
    double best = kInf;
    for (const auto& o : occ) best = std::min(best, (o - g.centre(i)).norm());
    ASSERT_NEAR(f.distance(i), best, 1e-9) << i;
  }
}

// The incremental field (the default) is bit-identical to a full recomputation after every
// update, on random small changes (points appear, rays clear others; a few lines per update) and
// on larger ones (whole-pass fallbacks), with and without a window.
TEST(DistanceField, IncrementalUpdateEqualsFullRecomputationOnRandomChanges) {
  OccupancyParams p;
  p.resolution = 0.05;
  OccupancyGrid g(Eigen::AlignedBox3d(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1.6, 1.2, 1.0)), p);
  DistanceField inc(g), full(g);
  full.set_incremental(false);
  EXPECT_TRUE(inc.incremental());
  EXPECT_FALSE(full.incremental());
  std::mt19937_64 rng(20261217);
  std::uniform_real_distribution<float> ux(0.f, 1.6f), uy(0.f, 1.2f), uz(0.f, 1.0f);
  std::uniform_int_distribution<int> nhits(0, 4), nrays(0, 3);
  std::uniform_real_distribution<double> un(-1.0, 1.0);
  const Eigen::AlignedBox3d window(Eigen::Vector3d(0.3, 0.2, 0.1), Eigen::Vector3d(1.2, 1.0, 0.8));
  std::size_t incremental_updates = 0, lines_inc = 0, lines_full = 0;
  for (int step = 0; step < 120; ++step) {
    Cloud c(1, 1);
    if (step % 17 == 5) {  // now and then a large change: 400 points seen from a random origin
      for (int q = 0; q < 400; ++q) c.points.push_back({ux(rng), uy(rng), uz(rng)});
      g.insert(c, Eigen::Vector3d(ux(rng), uy(rng), uz(rng)), 10.0);
    }
    // Small changes: a few new obstacles (a point seen from inside its own voxel) and a few short
    // rays (0.3 m) clearing what they cross.
    for (int q = nhits(rng); q > 0; --q) {
      c.points[0] = {ux(rng), uy(rng), uz(rng)};
      g.insert(c, Eigen::Vector3d(c.points[0].x, c.points[0].y, c.points[0].z), 10.0);
    }
    for (int q = nrays(rng); q > 0; --q) {
      const Eigen::Vector3d o(ux(rng), uy(rng), uz(rng));
      const Eigen::Vector3d e = o + 0.3 * Eigen::Vector3d(un(rng), un(rng), un(rng)).normalized();
      c.points[0] = {float(e.x()), float(e.y()), float(e.z())};
      g.insert(c, o, 10.0);
    }
    if (step == 60) g.clear();  // everything unknown: the field empties, then rebuilds
    const bool windowed = step >= 80;
    ASSERT_TRUE(windowed ? inc.update(g, window) : inc.update(g));
    ASSERT_TRUE(windowed ? full.update(g, window) : full.update(g));
    std::size_t differ = 0;
    for (std::size_t i = 0; i < g.size(); ++i)
      differ += inc.distance(i) == full.distance(i) ? 0 : 1;
    ASSERT_EQ(differ, 0u) << "step " << step;
    ASSERT_EQ(inc.occupied_count(), full.occupied_count()) << "step " << step;
    ASSERT_EQ(inc.recomputations(), full.recomputations()) << "step " << step;
    if (inc.last_lines() > 0 && inc.last_lines() < full.last_lines()) ++incremental_updates;
    lines_inc += inc.last_lines();
    lines_full += full.last_lines();
  }
  EXPECT_GT(incremental_updates, 60u);
  EXPECT_LT(lines_inc, lines_full / 2);
}

// Noisy Kinect frames of the fridge (the pipeline's steady state: a few hundred voxels flicker per
// frame): the incremental field equals the full one bit for bit and transforms fewer lines.
TEST(DistanceField, IncrementalUpdateEqualsFullRecomputationOnNoisyFrames) {
  const FridgeView fridge;
  const sim::SceneGeometry& geo = fridge.geo;
  const Eigen::Isometry3d& wMc = fridge.wMc;
  const DepthCameraModel cam = kinect();
  DepthRenderer r(cam, geo, 9, /*noise=*/true);
  const Eigen::AlignedBox3d& box = fridge.box;
  OccupancyGrid g(box);
  DistanceField inc(g), full(g);
  full.set_incremental(false);
  std::size_t small_updates = 0;
  for (int n = 0; n < 5; ++n) {
    Cloud cloud;
    depth_to_cloud(cam, r.render(wMc), wMc, cloud);
    g.insert(cloud, wMc.translation(), 4.0, /*discretize=*/n % 2 == 1);
    ASSERT_TRUE(inc.update(g));
    ASSERT_TRUE(full.update(g));
    std::size_t differ = 0;
    for (std::size_t i = 0; i < g.size(); ++i)
      differ += inc.distance(i) == full.distance(i) ? 0 : 1;
    EXPECT_EQ(differ, 0u) << "frame " << n;
    EXPECT_GT(inc.occupied_count(), 1000u);
    if (n > 0 && inc.last_lines() > 0 && inc.last_lines() < full.last_lines()) ++small_updates;
  }
  EXPECT_EQ(small_updates, 4u);
}
