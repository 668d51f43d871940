// Depth proximity (perception/depth_proximity.hpp) on the depth mapper's map
// (perception/depth_mapper.hpp) of simulated Kinect frames of the fridge: the depth inputs of the
// experiment-1 skin read the distance to the surfaces in their cones.
#define SKINAID_DEFINE_ALLOC_COUNTER
#include "skinaid/perception/depth_proximity.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "skinaid/model/kinematics.hpp"
#include "skinaid/model/robot_config.hpp"
#include "skinaid/model/urdf_loader.hpp"
#include "skinaid/perception/cloud.hpp"
#include "skinaid/perception/depth_mapper.hpp"
#include "skinaid/perception/self_filter.hpp"
#include "skinaid/sim/depth_render.hpp"
#include "skinaid/sim/scene.hpp"
#include "skinaid/skin/layout_io.hpp"
#include "support/aid_fixtures.hpp"
#include "support/alloc_counter.hpp"
#include "support/perception_fixtures.hpp"

using namespace skinaid;
using namespace skinaid::perception;
using skinaid::testing::calib;

namespace {

constexpr double kPi = 3.14159265358979323846;

// Voxels whose state or log-odds differ between two grids of the same box.
std::size_t voxel_differences(const OccupancyGrid& a, const OccupancyGrid& b) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < a.size(); ++i)
    n += a.state(i) != b.state(i) || a.log_odds(i) != b.log_odds(i) ? 1 : 0;
  return n;
}

struct FridgeRig {
  sim::Scene scene = sim::load_scene(std::string(SKINAID_SOURCE_DIR) + "/scenes/fridge/scene.yaml");
  sim::SceneGeometry geo{scene};
  model::RobotConfig config = model::robot_config_from(calib("robots/asibot5.yaml"));
  model::Model model = model::load_urdf_file(config.urdf, config.chain);
  model::Data data{model};
  skin::SkinLayout layout =
      skin::with_depth_inputs(skin::load_layout(calib("skins/asibot5-exp1.yaml")), 30.0);
  DepthCameraModel cam = skinaid::testing::kinect();
  Eigen::Isometry3d wMc = scene.cameras.at("behind_user");

  //! Forward kinematics at the experiments' rest pose (the arm in view of the camera), and
  //! `posed` updated to it; false when either fails.
  bool pose_at_rest(RobotGeometry& posed) {
    Eigen::VectorXd q(5);
    q << 0, -0.84, 2.5, -0.09, 0;
    return model::forward_kinematics(model, data, q) == Status::kOk &&
           posed.update(data, scene.wMb);
  }

  Eigen::AlignedBox3d box() const {
    Eigen::AlignedBox3d b = geo.scene_bounds();
    b.extend(wMc.translation());
    return Eigen::AlignedBox3d(b.min().array() - 0.1, b.max().array() + 0.1);
  }
};

// The true distance from o to the scene inside the cone (axis d, half angle h, length range):
// the smallest hit over a dense grid of rays (the nearest surface point in a cone lies on a ray
// from its apex inside it). +inf when nothing is within range.
double cone_truth(const sim::SceneGeometry& geo, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                  double h, double range, Eigen::Vector3d* at) {
  const Eigen::Vector3d a =
      std::abs(d.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d u = d.cross(a).normalized(), v = d.cross(u);
  double best = std::numeric_limits<double>::infinity();
  const int n = 24;
  for (int i = 0; i <= n; ++i) {  // polar rings
    const double th = h * i / n;
    const int m = i == 0 ? 1 : 6 * i;
    for (int k = 0; k < m; ++k) {
      const double ph = 2.0 * kPi * k / m;
      const Eigen::Vector3d r =
          (std::cos(th) * d + std::sin(th) * (std::cos(ph) * u + std::sin(ph) * v)).normalized();
      sim::RayHit hit;
      if (geo.raycast(o, r, range, hit) && hit.distance < best) {
        best = hit.distance;
        if (at) *at = hit.point;
      }
    }
  }
  return best;
}

}  // namespace

TEST(DepthProximity, InputsFacingSeenSurfacesReadTheirDistanceWithinAVoxel) {
  FridgeRig rig;
  DepthProximity dp(rig.model, rig.layout, calib("sensors"));
  ASSERT_GT(dp.size(), 60u);  // 68 IR sensors and their virtual sensors, shared poses merged
  DepthCameraModel cam = rig.cam;
  cam.quantisation = 0.0;
  MapperParams mp;
  DepthMapper mapper(cam, rig.model, rig.box(), mp);
  sim::DepthRenderer renderer(cam, rig.geo, 1, /*noise=*/false);
  RobotGeometry posed(rig.model);
  const double res = mp.occupancy.resolution, diag = std::sqrt(3.0) * res;
  Eigen::VectorXd prox = Eigen::VectorXd::Constant(dp.proximity_size(), -1.0);
  int compared = 0, near_compared = 0, within = 0;
  // The rest pose and two poses reaching towards the shelves.
  for (const Eigen::VectorXd& q : {(Eigen::VectorXd(5) << 0, -0.84, 2.5, -0.09, 0).finished(),
                                   (Eigen::VectorXd(5) << 0.1, -0.2, 1.6, -0.3, 0).finished(),
                                   (Eigen::VectorXd(5) << -0.2, 0.2, 1.2, -0.2, 0.3).finished()}) {
    ASSERT_EQ(model::forward_kinematics(rig.model, rig.data, q), Status::kOk);
    ASSERT_TRUE(posed.update(rig.data, rig.scene.wMb));
    mapper.clear();
    ASSERT_EQ(mapper.process(renderer.render(rig.wMc, &posed), rig.wMc, rig.data, rig.scene.wMb),
              Status::kOk);
    EXPECT_GT(mapper.stats().self_removed, 0u);  // the arm is in view and filtered out
    ASSERT_EQ(dp.update(rig.data, rig.scene.wMb, mapper.field(), prox), Status::kOk);
    const skin::ResponseModel depth_model =
        skin::response_model_for_type("depth", calib("sensors"));
    std::size_t i = 0;
    for (const auto& l : rig.layout.links) {
      const int li = rig.model.link_index(l.link);
      const Eigen::Isometry3d wMl = rig.scene.wMb * rig.data.bMl[static_cast<std::size_t>(li)];
      for (const auto& s : l.proximity) {
        if (s.type != "depth") continue;
        ASSERT_LT(i, dp.size());
        const double measured = dp.distance(i);
        EXPECT_DOUBLE_EQ(prox[dp.index(i)], depth_model.signal(measured));
        Eigen::Vector3d at = Eigen::Vector3d::Zero();
        const double truth = cone_truth(rig.geo, wMl * s.position, wMl.linear() * s.direction,
                                        0.5 * s.fov_deg * kPi / 180.0, 0.30, &at);
        // Compare where the camera saw the surface point the input should find (voxel of the
        // point just inside the surface occupied); elsewhere the map rightly does not know.
        const Eigen::Vector3d inside = at + 0.25 * res * (at - wMl * s.position).normalized();
        if (std::isfinite(truth) && mapper.grid().state_at(inside) == VoxelState::kOccupied) {
          // Upper bound: the map holds a voxel at the true point. Lower bound: the input counts
          // voxel centres within half a diagonal of its cone (DistanceField::nearest_in_cone), so
          // it may find a surface up to a diagonal outside it: the truth of the cone widened by
          // that much at the measured distance.
          EXPECT_LE(measured, truth + diag) << s.id << " at q " << q.transpose();
          const double widen = std::asin(std::min(1.0, diag / std::max(measured, diag)));
          const double lower = cone_truth(
              rig.geo, wMl * s.position, wMl.linear() * s.direction,
              std::min(0.5 * s.fov_deg * kPi / 180.0 + widen, 0.49 * kPi), 0.30, nullptr);
          EXPECT_GE(measured, lower - diag) << s.id << " at q " << q.transpose();
          // Within 5 cm of the truth where the geometry is not grazing, i.e. where widening
          // the cone by the voxel dilation moves the truth by less than a voxel diagonal (a
          // surface just outside an oblique cone is then the right answer for a voxel map).
          if (truth - lower <= diag) {
            EXPECT_NEAR(measured, truth, 0.05) << s.id << " at q " << q.transpose();
            ++within;
          }
          ++compared;
          near_compared += truth < 0.15;
        }
        ++i;
      }
    }
    EXPECT_EQ(i, dp.size());
    for (int j = 0; j < dp.proximity_size(); ++j) {
      if (!dp.is_depth_input(j)) {
        EXPECT_EQ(prox[j], -1.0) << "IR entry " << j << " was written";
      }
    }
  }
  EXPECT_GE(compared, 20);
  EXPECT_GE(within, 20);
  EXPECT_GE(near_compared, 5);
}

TEST(DepthProximity, NothingObservedMeansNoInputAndBadCallsAreRefused) {
  FridgeRig rig;
  DepthProximity dp(rig.model, rig.layout, calib("sensors"));
  DepthMapper mapper(rig.cam, rig.model, rig.box());
  ASSERT_EQ(model::forward_kinematics(rig.model, rig.data, Eigen::VectorXd::Zero(5)), Status::kOk);
  Eigen::VectorXd prox = Eigen::VectorXd::Constant(dp.proximity_size(), 0.5);
  // An empty map: unknown space is not an obstacle, every depth input reads "nothing".
  ASSERT_EQ(dp.update(rig.data, rig.scene.wMb, mapper.field(), prox), Status::kOk);
  for (std::size_t i = 0; i < dp.size(); ++i) {
    EXPECT_TRUE(std::isinf(dp.distance(i)));
    EXPECT_EQ(prox[dp.index(i)], 0.0);
  }
  Eigen::VectorXd wrong(3);
  EXPECT_EQ(dp.update(rig.data, rig.scene.wMb, mapper.field(), wrong), Status::kSizeMismatch);
  model::Data invalid(rig.model);
  EXPECT_EQ(dp.update(invalid, rig.scene.wMb, mapper.field(), prox), Status::kNotReady);
  // The mapper refuses images of the wrong size and non-finite poses, leaving the map as it was.
  EXPECT_EQ(mapper.process(DepthImage(4, 3), rig.wMc, rig.data, rig.scene.wMb),
            Status::kSizeMismatch);
  Eigen::Isometry3d bad = rig.wMc;
  bad.translation().x() = std::nan("");
  EXPECT_EQ(mapper.process(DepthImage(rig.cam.intrinsics.width, rig.cam.intrinsics.height), bad,
                           rig.data, rig.scene.wMb),
            Status::kNonFinite);
  EXPECT_EQ(mapper.stats().frames, 0u);
  // A layout without depth inputs has none.
  const DepthProximity none(rig.model, skin::load_layout(calib("skins/asibot5-exp1.yaml")),
                            calib("sensors"));
  EXPECT_EQ(none.size(), 0u);
  MapperParams bad_params;
  bad_params.leaf = -0.01;
  EXPECT_THROW(DepthMapper(rig.cam, rig.model, rig.box(), bad_params), ConfigError);
  bad_params.leaf = 0.0;  // allowed: no voxel grid
  bad_params.window = std::nan("");
  EXPECT_THROW(DepthMapper(rig.cam, rig.model, rig.box(), bad_params), ConfigError);
}

// The fast configurations of the benchmark (no PCL voxel grid, discretized insert, field in a
// 0.4 m window) on a noise-free frame with the arm in view: the occupied voxels lie on the
// scene's surfaces, and on every pixel it finds the voxels the default configuration finds and
// its windowed field is exact near the arm. Reading every 2nd pixel of every 2nd row
// (stride 2) keeps the precision but misses voxels holding only a sliver of surface (edges,
// surfaces seen at grazing angles): a measured recall, not a target.
TEST(DepthMapper, FastConfigurationMapsTheSameSurfacesAsTheDefaultOne) {
  FridgeRig rig;
  DepthCameraModel cam = rig.cam;
  cam.quantisation = 0.0;
  RobotGeometry posed(rig.model);
  ASSERT_TRUE(rig.pose_at_rest(posed));
  sim::DepthRenderer renderer(cam, rig.geo, 1, /*noise=*/false);
  const DepthImage img = renderer.render(rig.wMc, &posed);
  MapperParams fast;
  fast.leaf = 0.0;
  fast.discretize = true;
  fast.thin_rays = false;
  fast.window = 0.4;
  MapperParams strided = fast;
  strided.stride = 2;
  DepthMapper reference(cam, rig.model, rig.box(), MapperParams{}),
      mapper(cam, rig.model, rig.box(), fast);
  ASSERT_EQ(reference.process(img, rig.wMc, rig.data, rig.scene.wMb), Status::kOk);
  ASSERT_EQ(mapper.process(img, rig.wMc, rig.data, rig.scene.wMb), Status::kOk);
  EXPECT_GT(mapper.stats().self_removed, 0u);
  MapperParams thin = fast;
  thin.thin_rays = true;
  DepthMapper thinned(cam, rig.model, rig.box(), thin);
  ASSERT_EQ(thinned.process(img, rig.wMc, rig.data, rig.scene.wMb), Status::kOk);
  DepthMapper half(cam, rig.model, rig.box(), strided);
  ASSERT_EQ(half.process(img, rig.wMc, rig.data, rig.scene.wMb), Status::kOk);
  EXPECT_EQ(half.organised().width, 320u);
  EXPECT_EQ(half.organised().height, 240u);
  const OccupancyGrid& g = mapper.grid();
  const OccupancyGrid& r = reference.grid();
  const double diag = std::sqrt(3.0) * g.resolution();
  std::size_t occupied = 0, on_surface = 0, ref_occupied = 0, common = 0;
  for (std::size_t i = 0; i < g.size(); ++i) {
    const bool a = g.occupied(i), b = r.occupied(i);
    ref_occupied += b ? 1 : 0;
    common += a && b ? 1 : 0;
    if (!a) continue;
    ++occupied;
    int obj = -1;
    on_surface += std::abs(rig.geo.signed_distance(g.centre(i), obj)) <= diag ? 1 : 0;
  }
  ASSERT_GT(occupied, 1000u);
  const double precision = double(on_surface) / double(occupied);
  const double recall = double(common) / double(ref_occupied);
  std::printf(
      "fast configuration: %zu occupied (default %zu, common %zu), precision %.4f, "
      "recall of the default map %.4f\n",
      occupied, ref_occupied, common, precision, recall);
  EXPECT_GE(precision, 0.95);
  EXPECT_GE(recall, 0.95);
  // Thinned rays change free space only: the same occupied voxels.
  std::size_t thin_differ = 0;
  for (std::size_t i = 0; i < g.size(); ++i)
    thin_differ += thinned.grid().occupied(i) != g.occupied(i) ? 1 : 0;
  EXPECT_EQ(thin_differ, 0u);
  std::size_t half_occupied = 0, half_on_surface = 0, half_common = 0;
  for (std::size_t i = 0; i < g.size(); ++i) {
    if (!half.grid().occupied(i)) continue;
    ++half_occupied;
    half_common += r.occupied(i) ? 1 : 0;
    int obj = -1;
    half_on_surface += std::abs(rig.geo.signed_distance(g.centre(i), obj)) <= diag ? 1 : 0;
  }
  ASSERT_GT(half_occupied, 1000u);
  std::printf("stride 2: %zu occupied, precision %.4f, recall of the default map %.4f\n",
              half_occupied, double(half_on_surface) / double(half_occupied),
              double(half_common) / double(ref_occupied));
  EXPECT_GE(double(half_on_surface), 0.95 * double(half_occupied));
  EXPECT_LT(half_occupied, occupied);  // fewer samples, fewer voxels
  // Near the arm (inside its bounds grown by 0.3 m, within 0.3 m of a surface) the windowed field
  // equals a full field of the same map.
  DistanceField whole(g);
  ASSERT_TRUE(whole.update(g));
  const Eigen::AlignedBox3d& b = mapper.robot().bounds();
  const Eigen::AlignedBox3d inner(b.min().array() - 0.3, b.max().array() + 0.3);
  int compared = 0;
  for (std::size_t i = 0; i < g.size(); ++i) {
    const Eigen::Vector3d x = g.centre(i);
    if (!inner.contains(x) || !(whole.distance(i) <= 0.1)) continue;
    ASSERT_EQ(mapper.field().distance(i), whole.distance(i)) << i;
    ++compared;
  }
  EXPECT_GT(compared, 1000);
}

// The fused front end of DepthMapper::process (back-projection, self-filter, crop box, exclusion
// box in one pass) against the separate stages: depth_to_cloud(_strided), SelfFilter::filter,
// crop_box and the exclusion test, on a noisy frame with the arm in view, at strides 1 and 3 (3
// does not divide 640: a partial last column). The organised
// cloud is equal point for point (NaN at the same pixels), the counts are equal, and the maps of
// the inserted points are equal voxel for voxel (exact insert, no voxel grid).
TEST(DepthMapper, FusedFrontEndEqualsTheSeparateStages) {
  FridgeRig rig;
  RobotGeometry posed(rig.model);
  ASSERT_TRUE(rig.pose_at_rest(posed));
  sim::DepthRenderer renderer(rig.cam, rig.geo, 7, /*noise=*/true);
  const DepthImage img = renderer.render(rig.wMc, &posed);
  // A box around the middle shelf's front: some points fall inside it.
  const Eigen::AlignedBox3d exclusion(Eigen::Vector3d(0.3, -0.4, 0.6),
                                      Eigen::Vector3d(0.7, 0.2, 1.1));
  for (int stride : {1, 3}) {
    MapperParams mp;
    mp.leaf = 0.0;
    mp.stride = stride;
    DepthMapper mapper(rig.cam, rig.model, rig.box(), mp);
    mapper.set_exclusion(exclusion);
    ASSERT_EQ(mapper.process(img, rig.wMc, rig.data, rig.scene.wMb), Status::kOk);
    Cloud organised, cropped;
    const std::size_t valid = depth_to_cloud_strided(rig.cam, img, rig.wMc, stride, organised);
    const std::size_t removed = SelfFilter(mp.padding).filter(posed, organised);
    CropBoxParams crop;  // the map box as given (the grid grows it to voxel multiples)
    const Eigen::AlignedBox3d b = rig.box();
    crop.min = b.min().cast<float>();
    crop.max = b.max().cast<float>();
    crop_box(organised, crop, cropped);
    Cloud kept;
    std::size_t excluded = 0;
    for (const pcl::PointXYZ& p : cropped.points) {
      if (exclusion.contains(Eigen::Vector3d(p.x, p.y, p.z))) {
        ++excluded;
      } else {
        kept.points.push_back(p);
      }
    }
    EXPECT_EQ(mapper.stats().valid_pixels, valid) << stride;
    EXPECT_EQ(mapper.stats().self_removed, removed) << stride;
    EXPECT_GT(removed, 1000u);
    EXPECT_EQ(mapper.stats().excluded, excluded) << stride;
    EXPECT_GT(excluded, 100u);
    EXPECT_EQ(mapper.stats().points, kept.size()) << stride;
    const Cloud& got = mapper.organised();
    ASSERT_EQ(got.width, organised.width);
    ASSERT_EQ(got.height, organised.height);
    std::size_t differ = 0;
    for (std::size_t i = 0; i < got.size(); ++i) {
      const pcl::PointXYZ &a = got.points[i], &e = organised.points[i];
      const bool same = std::isnan(e.x) ? std::isnan(a.x) && std::isnan(a.y) && std::isnan(a.z)
                                        : a.x == e.x && a.y == e.y && a.z == e.z;
      differ += same ? 0 : 1;
    }
    EXPECT_EQ(differ, 0u) << stride;
    OccupancyGrid g(rig.box(), mp.occupancy);
    g.insert(kept, rig.wMc.translation(), rig.cam.max_range);
    EXPECT_EQ(voxel_differences(g, mapper.grid()), 0u) << stride;
  }
}

// Direct hits (MapperParams::direct_hits: the front end hands the hit voxels to the grid instead
// of the cropped cloud) leave the same map and distance field as the cloud path, voxel for voxel,
// frame after frame (noisy frames, the arm in view, an exclusion box), thinned or not, every
// pixel or every 2nd, with a max range shorter than the scene's depths so that some points'
// rays are traced per point.
TEST(DepthMapper, DirectHitsGiveTheSameMapAsTheCloudPath) {
  FridgeRig rig;
  RobotGeometry posed(rig.model);
  ASSERT_TRUE(rig.pose_at_rest(posed));
  sim::DepthRenderer renderer(rig.cam, rig.geo, 5, /*noise=*/true);
  DepthImage frames[3];
  for (DepthImage& f : frames) f = renderer.render(rig.wMc, &posed);
  DepthCameraModel cam = rig.cam;
  cam.max_range = 1.8;  // the mapper's range, shorter than some of the rendered depths
  const Eigen::AlignedBox3d exclusion(Eigen::Vector3d(0.3, -0.4, 0.6),
                                      Eigen::Vector3d(0.7, 0.2, 1.1));
  for (int config = 0; config < 3; ++config) {
    MapperParams mp;
    mp.leaf = 0.0;
    mp.discretize = true;
    mp.thin_rays = config != 1;
    mp.stride = config == 2 ? 2 : 1;
    mp.window = config == 0 ? 0.4 : 0.0;
    MapperParams cloud_mp = mp;
    cloud_mp.direct_hits = false;
    DepthMapper direct(cam, rig.model, rig.box(), mp), cloud(cam, rig.model, rig.box(), cloud_mp);
    direct.set_exclusion(exclusion);
    cloud.set_exclusion(exclusion);
    for (int n = 0; n < 3; ++n) {
      ASSERT_EQ(direct.process(frames[n], rig.wMc, rig.data, rig.scene.wMb), Status::kOk);
      ASSERT_EQ(cloud.process(frames[n], rig.wMc, rig.data, rig.scene.wMb), Status::kOk);
      // Some kept points lie beyond the max range (their rays are traced per point).
      std::size_t beyond = 0;
      for (const pcl::PointXYZ& p : direct.organised().points) {
        const Eigen::Vector3d v(p.x, p.y, p.z);
        beyond += v.allFinite() && (v - rig.wMc.translation()).norm() > cam.max_range &&
                          rig.box().contains(v) && !exclusion.contains(v)
                      ? 1
                      : 0;
      }
      EXPECT_GT(beyond, 1000u) << config;
      EXPECT_EQ(direct.stats().points, cloud.stats().points);
      EXPECT_EQ(direct.stats().valid_pixels, cloud.stats().valid_pixels);
      EXPECT_EQ(direct.stats().excluded, cloud.stats().excluded);
      EXPECT_GT(direct.stats().excluded, 0u);
      const OccupancyGrid &a = direct.grid(), &b = cloud.grid();
      std::size_t field_differ = 0, occupied = 0;
      for (std::size_t i = 0; i < a.size(); ++i) {
        const double da = direct.field().distance(i), db = cloud.field().distance(i);
        field_differ += da == db || (std::isinf(da) && std::isinf(db)) ? 0 : 1;
        occupied += a.occupied(i) ? 1 : 0;
      }
      EXPECT_EQ(voxel_differences(a, b), 0u) << "config " << config << " frame " << n;
      EXPECT_EQ(field_differ, 0u) << "config " << config << " frame " << n;
      EXPECT_GT(occupied, 1000u);
      EXPECT_EQ(direct.field().occupied_count(), cloud.field().occupied_count());
    }
  }
}

// Without the PCL voxel grid (leaf 0) a frame through the whole pipeline allocates nothing after
// construction, in the fast configurations (discretized, thinned rays, windowed field).
TEST(DepthMapper, ProcessWithoutVoxelGridAllocatesNothing) {
  FridgeRig rig;
  RobotGeometry posed(rig.model);
  ASSERT_TRUE(rig.pose_at_rest(posed));
  sim::DepthRenderer renderer(rig.cam, rig.geo, 3, /*noise=*/true);
  const DepthImage a = renderer.render(rig.wMc, &posed), b = renderer.render(rig.wMc, &posed);
  for (bool thin : {false, true}) {
    MapperParams mp;
    mp.leaf = 0.0;
    mp.discretize = true;
    mp.thin_rays = thin;
    mp.window = 0.4;
    DepthMapper mapper(rig.cam, rig.model, rig.box(), mp);
    mapper.set_exclusion(
        Eigen::AlignedBox3d(Eigen::Vector3d(0.3, -0.4, 0.6), Eigen::Vector3d(0.7, 0.2, 1.1)));
    std::size_t allocs = 0;
    {
      skinaid::testing::AllocCounter counter;
      for (int n = 0; n < 3; ++n)
        ASSERT_EQ(mapper.process(n % 2 ? b : a, rig.wMc, rig.data, rig.scene.wMb), Status::kOk);
      allocs = counter.count();
    }
    EXPECT_EQ(allocs, 0u) << thin;
    EXPECT_GT(mapper.stats().points, 100000u);
    EXPECT_GT(mapper.field().occupied_count(), 100u);
  }
}
