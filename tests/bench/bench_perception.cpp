//! bench_perception: the occupancy map and distance field of the depth pipeline (issue 6).
//!  - map/insert, map/distance_field, map/insert+edt: one simulated 640x480 Kinect v1 frame of
//!    scenes/fridge from the `behind_user` camera (noise on, seed 1), world frame, into a 2 cm
//!    OccupancyGrid over the scene's working volume, max range 4 m; then the exact EDT update;
//!  - map/octomap_insertPointCloud: the same cloud (finite points as an octomap::Pointcloud), same
//!    origin, resolution, probabilities and max range, through octomap::OcTree::insertPointCloud
//!    in the same run. Both insert into a map that already holds the frame (steady state, as in
//!    a running pipeline). Target: ours (insert + EDT) >= 10x faster;
//!  - agreement with OctoMap's exact insert inside our grid box (OctoMap's map is unbounded), for
//!    each of our insert modes (exact, discretized, discretized with thinned rays), after one
//!    frame and after four noisy frames into fresh maps: occupied and free voxels,
//!    |ours ∩ OctoMap| / |ours ∪ OctoMap|, target >= 95 % for the occupied ones; computed and
//!    reported before timing;
//!  - map/insert_discretized+edt, map/insert_thin+edt: our discretized insert (one ray per endpoint
//!    voxel), without and with thinned rays, then the field, against OctoMap's exact insert (the
//!    target's comparison, with the agreement above) and map/octomap_insertPointCloud_discretized
//!    (OctoMap's discretize flag);
//!  - cone/exp1: DistanceField::nearest_in_cone for all 68 IR sensors of calib/skins/asibot5-exp1
//!    (half angle fov / 2, range = the response model's max distance, margin half a voxel
//!    diagonal) at a seeded arm pose, sensor world poses from model FK; target <= 0.5 ms total.
//!  - map/distance_field_steady(_full): the field alone between the maps of successive noisy
//!    frames, incremental (the default) and full;
//!  - pipeline/*: DepthMapper::process on four noisy frames with the arm in view, in five
//!    configurations (see pipeline_params); before timing, each configuration's map after the
//!    four frames is compared with the default one's (occupied voxels, |A∩B|/|A∪B|).
//! `--serial` turns the helper thread off (perception::set_parallel) to measure one core.
//! Medians of 5 repetitions. CPU times are the process's (MeasureProcessCPUTime: both threads of
//! ours, OctoMap's one), wall times depend on the machine's load; the summary gives both ratios.
//! Speed is reported here, never asserted in unit tests.

#include <benchmark/benchmark.h>
#include <octomap/octomap.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <random>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "skinaid/model/kinematics.hpp"
#include "skinaid/model/robot_config.hpp"
#include "skinaid/model/urdf_loader.hpp"
#include "skinaid/perception/cloud.hpp"
#include "skinaid/perception/depth_mapper.hpp"
#include "skinaid/perception/depth_proximity.hpp"
#include "skinaid/perception/occupancy.hpp"
#include "skinaid/sim/depth_render.hpp"
#include "skinaid/sim/geometry.hpp"
#include "skinaid/sim/scene.hpp"
#include "skinaid/skin/layout_io.hpp"
#include "skinaid/skin/response.hpp"

namespace {

using namespace skinaid;
using namespace skinaid::perception;
using skinaid::sim::DepthRenderer;
const std::string kCalib = SKINAID_CALIB_DIR;
const std::string kScene = std::string(SKINAID_SOURCE_DIR) + "/scenes/fridge/scene.yaml";
constexpr double kMaxRange = 4.0;  // [m], Kinect v1 far limit

struct Sensor {
  Eigen::Vector3d origin, dir;
  double half_angle, range;
};

octomap::OcTree make_tree(const OccupancyParams& p) {
  octomap::OcTree t(p.resolution);
  t.setProbHit(p.prob_hit);
  t.setProbMiss(p.prob_miss);
  t.setClampingThresMin(p.clamp_min);
  t.setClampingThresMax(p.clamp_max);
  t.setOccupancyThres(p.occupancy_threshold);
  return t;
}

// Occupied and free voxels of our grid and of an OctoMap tree inside our grid box (OctoMap's map is
// unbounded), and how many of each both maps share.
struct Agreement {
  std::size_t ours_occ = 0, oct_occ = 0, both_occ = 0;
  std::size_t ours_free = 0, oct_free = 0, both_free = 0;
  static double jaccard(std::size_t a, std::size_t b, std::size_t both) {
    return a + b > both ? double(both) / double(a + b - both) : 1.0;
  }
  double occupied() const { return jaccard(ours_occ, oct_occ, both_occ); }
  double free() const { return jaccard(ours_free, oct_free, both_free); }
};

Agreement compare(const OccupancyGrid& g, const octomap::OcTree& tree) {
  Agreement a;
  const Eigen::Vector3i& dims = g.dims();
  const Eigen::Vector3i key0 = g.key_offset() + Eigen::Vector3i::Constant(32768);
  for (std::size_t i = 0; i < g.size(); ++i) {
    a.ours_occ += g.state(i) == VoxelState::kOccupied ? 1 : 0;
    a.ours_free += g.state(i) == VoxelState::kFree ? 1 : 0;
  }
  // OctoMap prunes: a leaf above the finest depth stands for 2^(16 - depth) voxels per side.
  for (auto it = tree.begin_leafs(); it != tree.end_leafs(); ++it) {
    const octomap::OcTreeKey key = it.getIndexKey();  // lowest corner key of the leaf
    const int side = 1 << (tree.getTreeDepth() - it.getDepth());
    const bool occ = tree.isNodeOccupied(*it);
    const VoxelState want = occ ? VoxelState::kOccupied : VoxelState::kFree;
    int lo[3], hi[3];
    for (int ax = 0; ax < 3; ++ax) {
      lo[ax] = std::max(0, key[ax] - key0[ax]);
      hi[ax] = std::min(dims[ax], key[ax] - key0[ax] + side);
    }
    for (int k = lo[2]; k < hi[2]; ++k)
      for (int j = lo[1]; j < hi[1]; ++j)
        for (int i = lo[0]; i < hi[0]; ++i) {
          const bool same = g.state(g.index(i, j, k)) == want;
          if (occ) {
            ++a.oct_occ;
            a.both_occ += same ? 1 : 0;
          } else {
            ++a.oct_free;
            a.both_free += same ? 1 : 0;
          }
        }
  }
  return a;
}

struct World {
  sim::Scene scene = sim::load_scene(kScene);
  sim::SceneGeometry geo{scene};
  DepthCameraModel cam = load_camera_model(kCalib + "/cameras/kinect-v1.yaml");
  Eigen::Isometry3d wMc = scene.cameras.at("behind_user");
  Eigen::AlignedBox3d box{Eigen::Vector3d(-0.8, -1.5, -0.1), Eigen::Vector3d(1.5, 1.2, 2.2)};
  OccupancyParams params;  // 2 cm
  Cloud cloud;
  std::vector<Cloud> frames;  // the same view, four noise seeds (a static scene seen at 30 Hz)
  octomap::Pointcloud oct_cloud;
  std::unique_ptr<OccupancyGrid> grid;
  std::unique_ptr<DistanceField> field;
  std::unique_ptr<octomap::OcTree> tree;
  std::vector<Sensor> sensors;
  std::size_t valid = 0;
  World() {
    DepthRenderer r(cam, geo, 1, /*noise=*/true);
    valid = depth_to_cloud(cam, r.render(wMc), wMc, cloud);
    for (std::uint64_t seed = 11; seed < 15; ++seed) {
      r.reseed(seed);
      frames.emplace_back();
      depth_to_cloud(cam, r.render(wMc), wMc, frames.back());
    }
    for (const auto& p : cloud.points)
      if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z))
        oct_cloud.push_back(p.x, p.y, p.z);
    grid = std::make_unique<OccupancyGrid>(box, params);
    field = std::make_unique<DistanceField>(*grid);
    tree = std::make_unique<octomap::OcTree>(make_tree(params));
    grid->insert(cloud, wMc.translation(), kMaxRange);
    field->update(*grid);
    // The experiment-1 IR sensors at a seeded arm pose (as bench_sim draws its poses).
    const model::RobotConfig robot = model::load_robot_config(kCalib + "/robots/asibot5.yaml");
    const model::Model m = model::load_urdf_file(robot.urdf, robot.chain);
    const skin::SkinLayout layout = skin::load_layout(kCalib + "/skins/asibot5-exp1.yaml");
    std::mt19937 rng(20261214u);
    Eigen::VectorXd q(m.nq());
    for (int k = 0; k < m.nq(); ++k) {
      std::uniform_real_distribution<double> u(0.3 * m.q_lower()[k], 0.3 * m.q_upper()[k]);
      q[k] = u(rng);
    }
    q[1] += 0.6;
    q[2] += 0.9;
    model::Data d(m);
    model::forward_kinematics(m, d, q);
    std::map<std::string, double> range;
    for (const auto& l : layout.links) {
      const Eigen::Isometry3d wMl =
          scene.wMb * d.bMl[static_cast<std::size_t>(m.link_index(l.link))];
      for (const auto& s : l.proximity) {
        if (!range.count(s.type)) {
          std::string file = s.type;
          std::transform(file.begin(), file.end(), file.begin(),
                         [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
          range[s.type] =
              skin::load_response_model(kCalib + "/sensors/" + file + ".yaml").max_distance();
        }
        sensors.push_back({wMl * s.position, (wMl.linear() * s.direction).normalized(),
                           0.5 * s.fov_deg * M_PI / 180.0, range[s.type]});
      }
    }
  }
};

World& world() {
  static World w;
  return w;
}

void BM_insert(benchmark::State& state) {
  World& w = world();
  for (auto _ : state) {
    benchmark::DoNotOptimize(w.grid->insert(w.cloud, w.wMc.translation(), kMaxRange));
  }
}

void BM_edt(benchmark::State& state) {
  // The full transform every time: alternate between the map and a copy with one more occupied
  // voxel, so update() never finds the occupied set unchanged.
  World& w = world();
  OccupancyGrid other = *w.grid;
  Cloud one;
  one.points.push_back({0.3f, 0.0f, 1.0f});
  other.insert(one, w.wMc.translation(), kMaxRange);
  other.insert(one, w.wMc.translation(), kMaxRange);
  bool flip = false;
  w.field->set_incremental(false);
  for (auto _ : state) {
    benchmark::DoNotOptimize(w.field->update(flip ? other : *w.grid));
    flip = !flip;
  }
  w.field->set_incremental(true);
}

// The field's steady state on its own: the maps after four successive noisy frames, in turn (a
// few hundred voxels flicker between them), incremental updates (the default) or full ones.
void BM_edt_steady(benchmark::State& state) {
  World& w = world();
  static std::vector<OccupancyGrid> maps;
  if (maps.empty()) {
    OccupancyGrid g = *w.grid;
    for (const Cloud& f : w.frames) {
      g.insert(f, w.wMc.translation(), kMaxRange);
      maps.push_back(g);
    }
  }
  DistanceField field(maps.back());
  field.set_incremental(state.range(0) != 0);
  field.update(maps.back());
  std::size_t f = 0, lines = 0, n = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(field.update(maps[f++ % maps.size()]));
    lines += field.last_lines();
    ++n;
  }
  state.counters["lines"] = n ? static_cast<double>(lines) / static_cast<double>(n) : 0.0;
}

// Frames of the same view with fresh noise, one after the other (the map's steady state).
void BM_insert_edt(benchmark::State& state) {
  World& w = world();
  std::size_t f = 0, recomputed = w.field->recomputations(), n = 0;
  for (auto _ : state) {
    w.grid->insert(w.frames[f++ % w.frames.size()], w.wMc.translation(), kMaxRange);
    benchmark::DoNotOptimize(w.field->update(*w.grid));
    ++n;
  }
  state.counters["edt_share"] =
      n ? static_cast<double>(w.field->recomputations() - recomputed) / static_cast<double>(n) : 0;
}

// Discretized insert (range 0) or discretized with thinned rays (range 1), then the field.
void BM_insert_disc_edt(benchmark::State& state) {
  World& w = world();
  std::size_t f = 0;
  for (auto _ : state) {
    w.grid->insert(w.frames[f++ % w.frames.size()], w.wMc.translation(), kMaxRange,
                   /*discretize=*/true, /*thin_rays=*/state.range(0) != 0);
    benchmark::DoNotOptimize(w.field->update(*w.grid));
  }
}

// The whole pipeline (perception::DepthMapper::process: cloud, self-filter, crop, voxel grid,
// map, distance field) on 640x480 depth images of the fridge with the arm in view, fresh noise
// per frame.
struct PipelineRig {
  model::RobotConfig robot = model::load_robot_config(kCalib + "/robots/asibot5.yaml");
  model::Model model = model::load_urdf_file(robot.urdf, robot.chain);
  model::Data data{model};
  std::vector<DepthImage> images;
  PipelineRig(World& w) {
    Eigen::VectorXd q(5);
    q << 0, -0.84, 2.5, -0.09, 0;  // the experiments' rest pose
    model::forward_kinematics(model, data, q);
    RobotGeometry posed(model);
    posed.update(data, w.scene.wMb);
    DepthRenderer r(w.cam, w.geo, 21, /*noise=*/true);
    for (int k = 0; k < 4; ++k) images.push_back(r.render(w.wMc, &posed));
  }
};

PipelineRig& pipeline_rig() {
  static PipelineRig rig(world());
  return rig;
}

int g_depth_inputs = 0;  // reported in the summary

// Depth proximity for every depth input of the experiment-1 skin (62 cones of 30 deg, 0.30 m) on
// the map of the frame, arm at the rest pose in front of the fridge.
void BM_depth_inputs(benchmark::State& state) {
  World& w = world();
  PipelineRig& rig = pipeline_rig();
  static const skin::SkinLayout layout =
      skin::with_depth_inputs(skin::load_layout(kCalib + "/skins/asibot5-exp1.yaml"), 30.0);
  static DepthProximity dp(rig.model, layout, kCalib + "/sensors");
  Eigen::VectorXd prox = Eigen::VectorXd::Zero(dp.proximity_size());
  for (auto _ : state) {
    benchmark::DoNotOptimize(dp.update(rig.data, w.scene.wMb, *w.field, prox));
  }
  int seeing = 0;
  for (std::size_t i = 0; i < dp.size(); ++i) seeing += std::isfinite(dp.distance(i)) ? 1 : 0;
  g_depth_inputs = static_cast<int>(dp.size());
  state.counters["inputs"] = static_cast<double>(dp.size());
  state.counters["seeing"] = seeing;
}

// Pipeline configurations: 0 default (1 cm PCL voxel grid, exact insert, whole-map field);
// 1 discretized insert; 2 fast (no PCL voxel grid, discretized insert, field in a 0.4 m window
// around the arm); 3 the fast one on every 2nd pixel of every 2nd row (DepthMapper stride 2);
// 4 the fast one with thinned rays (MapperParams::thin_rays); 5 that one through the cropped
// cloud instead of the front end's direct hits (MapperParams::direct_hits false: the same map).
// Configs 2-4 use the direct hits (the default).
constexpr int kPipelineConfigs = 6;
MapperParams pipeline_params(std::int64_t config) {
  MapperParams mp;
  mp.discretize = config != 0;
  mp.thin_rays = config == 4 || config == 5;
  mp.direct_hits = config != 5;
  if (config >= 2) {
    mp.leaf = 0.0;
    mp.window = 0.4;
    mp.stride = config == 3 ? 2 : 1;
  }
  return mp;
}

void BM_pipeline(benchmark::State& state) {
  World& w = world();
  PipelineRig& rig = pipeline_rig();
  DepthMapper mapper(w.cam, rig.model, w.box, pipeline_params(state.range(0)));
  std::size_t f = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        mapper.process(rig.images[f++ % rig.images.size()], w.wMc, rig.data, w.scene.wMb));
  }
  state.counters["points"] = static_cast<double>(mapper.stats().points);
  state.counters["edt_share"] =
      static_cast<double>(mapper.field().recomputations()) / static_cast<double>(f);
}

void BM_octomap_disc(benchmark::State& state) {
  World& w = world();
  const Eigen::Vector3d& o = w.wMc.translation();
  const octomap::point3d origin(float(o.x()), float(o.y()), float(o.z()));
  for (auto _ : state) w.tree->insertPointCloud(w.oct_cloud, origin, kMaxRange, false, true);
}

void BM_octomap(benchmark::State& state) {
  World& w = world();
  const Eigen::Vector3d& o = w.wMc.translation();
  const octomap::point3d origin(float(o.x()), float(o.y()), float(o.z()));
  for (auto _ : state) w.tree->insertPointCloud(w.oct_cloud, origin, kMaxRange);
}

void BM_cone(benchmark::State& state) {
  World& w = world();
  const double margin = w.field->half_voxel_diagonal();
  double sum = 0.0;
  int seen = 0;
  for (auto _ : state) {
    seen = 0;
    for (const Sensor& s : w.sensors) {
      const double d = w.field->nearest_in_cone(s.origin, s.dir, s.half_angle, s.range, margin);
      seen += std::isfinite(d) ? 1 : 0;
      sum += std::isfinite(d) ? d : 0.0;
    }
  }
  benchmark::DoNotOptimize(sum);
  state.counters["sensors"] = static_cast<double>(w.sensors.size());
  state.counters["seeing"] = seen;
}

class Summary : public benchmark::ConsoleReporter {
 public:
  using ConsoleReporter::ConsoleReporter;
  std::map<std::string, double> ns;   // median real time per iteration [ns]
  std::map<std::string, double> cpu;  // median process CPU time per iteration (all threads) [ns]
  void ReportRuns(const std::vector<Run>& reports) override {
    ConsoleReporter::ReportRuns(reports);
    for (const Run& r : reports) {
      // Repetitions end with their aggregates, so the median (when there is one) is written last.
      const bool median = r.run_type == Run::RT_Aggregate && r.aggregate_name == "median";
      if (r.run_type != Run::RT_Iteration && !median) continue;
      double t = r.GetAdjustedRealTime(), c = r.GetAdjustedCPUTime();
      const double unit = r.time_unit == benchmark::kMicrosecond   ? 1e3
                          : r.time_unit == benchmark::kMillisecond ? 1e6
                                                                   : 1.0;
      ns[r.run_name.function_name] = t * unit;
      cpu[r.run_name.function_name] = c * unit;
    }
  }
};

}  // namespace

int main(int argc, char** argv) {
  // --serial: no helper thread (set_parallel(false)), to measure the total work on one core.
  for (int a = 1; a < argc; ++a) {
    if (std::string(argv[a]) != "--serial") continue;
    set_parallel(false);
    for (int b = a; b + 1 < argc; ++b) argv[b] = argv[b + 1];
    --argc;
    break;
  }
  World& w = world();
  // Agreement first: one frame, then four noisy frames (fresh noise each, the static scene seen at
  // 30 Hz) into fresh maps, ours in each insert mode against OctoMap's exact insert.
  const Eigen::Vector3i& dims = w.grid->dims();
  const Eigen::Vector3d& o = w.wMc.translation();
  const octomap::point3d oct_origin(float(o.x()), float(o.y()), float(o.z()));
  octomap::OcTree tree = make_tree(w.params);
  tree.insertPointCloud(w.oct_cloud, oct_origin, kMaxRange);
  octomap::OcTree tree4 = make_tree(w.params);
  for (const Cloud& f : w.frames) {
    octomap::Pointcloud pc;
    for (const auto& p : f.points)
      if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z))
        pc.push_back(p.x, p.y, p.z);
    tree4.insertPointCloud(pc, oct_origin, kMaxRange);
  }
  const char* mode_names[3] = {"exact", "discretized", "discretized+thin"};
  Agreement one[3], four[3];
  for (int mode = 0; mode < 3; ++mode) {
    OccupancyGrid g1(w.box, w.params), g4(w.box, w.params);
    g1.insert(w.cloud, o, kMaxRange, mode > 0, mode == 2);
    for (const Cloud& f : w.frames) g4.insert(f, o, kMaxRange, mode > 0, mode == 2);
    one[mode] = compare(g1, tree);
    four[mode] = compare(g4, tree4);
  }
  const double jaccard = one[0].occupied();

  // The pipeline configurations' maps after the four frames, against the default one's.
  std::vector<std::string> pipeline_agreement;
  {
    PipelineRig& rig = pipeline_rig();
    std::vector<std::set<std::size_t>> occupied;
    for (std::int64_t config = 0; config < kPipelineConfigs; ++config) {
      DepthMapper m(w.cam, rig.model, w.box, pipeline_params(config));
      for (const DepthImage& img : rig.images) m.process(img, w.wMc, rig.data, w.scene.wMb);
      occupied.emplace_back();
      for (std::size_t i = 0; i < m.grid().size(); ++i)
        if (m.grid().occupied(i)) occupied.back().insert(i);
      std::size_t common = 0;
      for (std::size_t i : occupied.back()) common += occupied[0].count(i);
      const double j =
          double(common) / double(occupied[0].size() + occupied.back().size() - common);
      char line[200];
      std::snprintf(line, sizeof line,
                    "pipeline config %d after 4 frames: %zu occupied voxels, |A∩B|/|A∪B| %.2f %% "
                    "with the default configuration's map",
                    static_cast<int>(config), occupied.back().size(), 100.0 * j);
      pipeline_agreement.push_back(line);
    }
  }

  benchmark::RegisterBenchmark("map/insert", BM_insert)
      ->Unit(benchmark::kMillisecond)
      ->Repetitions(5)
      ->MeasureProcessCPUTime();
  benchmark::RegisterBenchmark("map/distance_field", BM_edt)
      ->Unit(benchmark::kMillisecond)
      ->Repetitions(5)
      ->MeasureProcessCPUTime();
  benchmark::RegisterBenchmark("map/distance_field_steady", BM_edt_steady)
      ->Arg(1)
      ->Unit(benchmark::kMillisecond)
      ->Repetitions(5)
      ->MeasureProcessCPUTime();
  benchmark::RegisterBenchmark("map/distance_field_steady_full", BM_edt_steady)
      ->Arg(0)
      ->Unit(benchmark::kMillisecond)
      ->Repetitions(5)
      ->MeasureProcessCPUTime();
  benchmark::RegisterBenchmark("map/insert+edt", BM_insert_edt)
      ->Unit(benchmark::kMillisecond)
      ->Repetitions(5)
      ->MeasureProcessCPUTime();
  benchmark::RegisterBenchmark("map/octomap_insertPointCloud", BM_octomap)
      ->Unit(benchmark::kMillisecond)
      ->Iterations(1)
      ->Repetitions(5)
      ->MeasureProcessCPUTime();
  benchmark::RegisterBenchmark("map/insert_discretized+edt", BM_insert_disc_edt)
      ->Arg(0)
      ->Unit(benchmark::kMillisecond)
      ->Repetitions(5)
      ->MeasureProcessCPUTime();
  benchmark::RegisterBenchmark("map/insert_thin+edt", BM_insert_disc_edt)
      ->Arg(1)
      ->Unit(benchmark::kMillisecond)
      ->Repetitions(5)
      ->MeasureProcessCPUTime();
  benchmark::RegisterBenchmark("map/octomap_insertPointCloud_discretized", BM_octomap_disc)
      ->Unit(benchmark::kMillisecond)
      ->Iterations(1)
      ->Repetitions(5)
      ->MeasureProcessCPUTime();
  benchmark::RegisterBenchmark("cone/exp1", BM_cone)
      ->Unit(benchmark::kMicrosecond)
      ->Repetitions(5)
      ->MeasureProcessCPUTime();
  benchmark::RegisterBenchmark("cone/depth_inputs", BM_depth_inputs)
      ->Unit(benchmark::kMicrosecond)
      ->Repetitions(5)
      ->MeasureProcessCPUTime();
  benchmark::RegisterBenchmark("pipeline/mapper", BM_pipeline)
      ->Arg(0)
      ->Unit(benchmark::kMillisecond)
      ->Repetitions(5)
      ->MeasureProcessCPUTime();
  benchmark::RegisterBenchmark("pipeline/mapper_discretized", BM_pipeline)
      ->Arg(1)
      ->Unit(benchmark::kMillisecond)
      ->Repetitions(5)
      ->MeasureProcessCPUTime();
  benchmark::RegisterBenchmark("pipeline/mapper_fast", BM_pipeline)
      ->Arg(2)
      ->Unit(benchmark::kMillisecond)
      ->Repetitions(5)
      ->MeasureProcessCPUTime();
  benchmark::RegisterBenchmark("pipeline/mapper_fast_stride2", BM_pipeline)
      ->Arg(3)
      ->Unit(benchmark::kMillisecond)
      ->Repetitions(5)
      ->MeasureProcessCPUTime();
  benchmark::RegisterBenchmark("pipeline/mapper_fast_thin", BM_pipeline)
      ->Arg(4)
      ->Unit(benchmark::kMillisecond)
      ->Repetitions(5)
      ->MeasureProcessCPUTime();
  benchmark::RegisterBenchmark("pipeline/mapper_fast_thin_cloud", BM_pipeline)
      ->Arg(5)
      ->Unit(benchmark::kMillisecond)
      ->Repetitions(5)
      ->MeasureProcessCPUTime();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  Summary rep(isatty(STDOUT_FILENO) ? Summary::OO_ColorTabular : Summary::OO_Tabular);
  benchmark::RunSpecifiedBenchmarks(&rep);

  std::printf("\nsummary:\n");
  std::printf(
      "frame: fridge/behind_user, Kinect v1 640x480, %zu valid points, grid %dx%dx%d at %.2f m "
      "(%zu voxels), max range %.1f m\n",
      w.valid, dims.x(), dims.y(), dims.z(), w.params.resolution, w.grid->size(), kMaxRange);
  // Wall times depend on the machine's load (other processes share the two cores); the CPU
  // times are the process's (both threads of ours, OctoMap's one), so their ratio is the work
  // ratio.
  auto ms = [&rep](const char* name) { return rep.ns[name] / 1e6; };
  auto cpu = [&rep](const char* name) { return rep.cpu[name] / 1e6; };
  auto have = [&rep](const char* name) { return rep.ns.count(name) > 0; };
  if (have("map/insert") && have("map/distance_field"))
    std::printf(
        "ours: insert %.2f ms (CPU %.2f ms), full distance field %.2f ms (CPU %.2f ms) "
        "(medians)\n",
        ms("map/insert"), cpu("map/insert"), ms("map/distance_field"), cpu("map/distance_field"));
  if (have("map/distance_field_steady") && have("map/distance_field_steady_full"))
    std::printf(
        "distance field between successive noisy frames: incremental %.2f ms (CPU %.2f ms) vs "
        "full %.2f ms (CPU %.2f ms)\n",
        ms("map/distance_field_steady"), cpu("map/distance_field_steady"),
        ms("map/distance_field_steady_full"), cpu("map/distance_field_steady_full"));
  if (have("map/insert+edt") && have("map/octomap_insertPointCloud")) {
    const double r = ms("map/octomap_insertPointCloud") / ms("map/insert+edt");
    const double rc = cpu("map/octomap_insertPointCloud") / cpu("map/insert+edt");
    std::printf(
        "insert + distance field %.2f ms (CPU %.2f ms) vs OctoMap insertPointCloud %.1f ms (CPU "
        "%.1f ms) (medians): ratio %.1f wall, %.1f CPU (target >= 10: %s)\n",
        ms("map/insert+edt"), cpu("map/insert+edt"), ms("map/octomap_insertPointCloud"),
        cpu("map/octomap_insertPointCloud"), r, rc, r >= 10 ? "met" : "NOT met");
  }
  // Our faster insert modes against OctoMap's exact insert (the comparison: the same
  // frame, the same resolution, occupied-voxel agreement >= 95 %, agreement measured above).
  for (int mode = 1; mode < 3; ++mode) {
    const char* name = mode == 1 ? "map/insert_discretized+edt" : "map/insert_thin+edt";
    if (!have(name) || !have("map/octomap_insertPointCloud")) continue;
    const double r = ms("map/octomap_insertPointCloud") / ms(name);
    const double rc = cpu("map/octomap_insertPointCloud") / cpu(name);
    const bool met = rc >= 10 && one[mode].occupied() >= 0.95 && four[mode].occupied() >= 0.95;
    std::printf(
        "%s insert + distance field %.2f ms (CPU %.2f ms) vs OctoMap's exact insertPointCloud "
        "%.1f ms (CPU %.1f ms): ratio %.1f wall, %.1f CPU; occupied agreement %.2f %% (1 frame), "
        "%.2f %% (4 frames) (target >= 10x with >= 95 %%: %s)\n",
        mode_names[mode], ms(name), cpu(name), ms("map/octomap_insertPointCloud"),
        cpu("map/octomap_insertPointCloud"), r, rc, 100.0 * one[mode].occupied(),
        100.0 * four[mode].occupied(), met ? "met" : "NOT met");
  }
  if (have("map/insert_discretized+edt") && have("map/octomap_insertPointCloud_discretized")) {
    const char* disc = "map/insert_discretized+edt";
    const char* oct = "map/octomap_insertPointCloud_discretized";
    std::printf(
        "discretized (one ray per endpoint voxel): insert + distance field %.2f ms (CPU %.2f ms) "
        "vs OctoMap insertPointCloud(discretize) %.1f ms (CPU %.1f ms): ratio %.1f wall, %.1f "
        "CPU; vs OctoMap's exact insert: ratio %.1f wall, %.1f CPU\n",
        ms(disc), cpu(disc), ms(oct), cpu(oct), ms(oct) / ms(disc), cpu(oct) / cpu(disc),
        have("map/octomap_insertPointCloud") ? ms("map/octomap_insertPointCloud") / ms(disc) : 0.0,
        have("map/octomap_insertPointCloud") ? cpu("map/octomap_insertPointCloud") / cpu(disc)
                                             : 0.0);
  }
  for (int mode = 0; mode < 3; ++mode) {
    for (int frames = 1; frames <= 4; frames += 3) {
      const Agreement& a = frames == 1 ? one[mode] : four[mode];
      std::printf(
          "agreement with OctoMap's exact insert, ours %s, %d frame%s, in the grid box: occupied "
          "ours %zu, OctoMap %zu, both %zu, |A∩B|/|A∪B| %.2f %%; free ours %zu, OctoMap %zu, both "
          "%zu, |A∩B|/|A∪B| %.2f %%\n",
          mode_names[mode], frames, frames == 1 ? "" : "s", a.ours_occ, a.oct_occ, a.both_occ,
          100.0 * a.occupied(), a.ours_free, a.oct_free, a.both_free, 100.0 * a.free());
    }
  }
  std::printf(
      "occupied-voxel agreement of the exact insert (1 frame): %.2f %% (target >= 95 %%: %s)\n",
      100.0 * jaccard, jaccard >= 0.95 ? "met" : "NOT met");
  if (rep.ns.count("cone/exp1")) {
    const double t = ms("cone/exp1");
    std::printf("nearest_in_cone for all %zu exp-1 IR sensors: %.4f ms (target <= 0.5 ms: %s)\n",
                w.sensors.size(), t, t <= 0.5 ? "met" : "NOT met");
  }
  if (rep.ns.count("cone/depth_inputs")) {
    const double t = ms("cone/depth_inputs");
    std::printf(
        "depth proximity for all %d depth inputs of the exp-1 skin: %.4f ms (target <= "
        "0.5 ms: %s)\n",
        g_depth_inputs, t, t <= 0.5 ? "met" : "NOT met");
  }
  for (const auto& a : pipeline_agreement) std::printf("%s\n", a.c_str());
  for (const char* name : {"pipeline/mapper", "pipeline/mapper_discretized", "pipeline/mapper_fast",
                           "pipeline/mapper_fast_stride2", "pipeline/mapper_fast_thin",
                           "pipeline/mapper_fast_thin_cloud"}) {
    if (!rep.ns.count(name)) continue;
    const double t = rep.ns[name] / 1e6, c = rep.cpu[name] / 1e6;
    std::printf(
        "%s: one 640x480 frame through cloud, self-filter, crop, voxel grid, map and "
        "distance field %.1f ms (target <= 15 ms: %s), CPU %.1f ms (%s)\n",
        name, t, t <= 15.0 ? "met" : "NOT met", c, c <= 15.0 ? "<= 15 ms" : "> 15 ms");
  }
  benchmark::Shutdown();
  return 0;
}
