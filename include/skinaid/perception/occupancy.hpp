#pragma once
//! \file occupancy.hpp
//! Occupancy map and distance field of the depth pipeline (issue 6): a dense log-odds voxel grid
//! updated from world-frame point clouds with free-space clearing (3D DDA ray traversal), an
//! exact Euclidean distance transform of its occupied voxels, cone queries for the proximity
//! sensors' fields of view, and OctoMap `.bt` export.
//!
//! Frames and units: everything is in the world frame `w`, metres and radians. Log-odds are
//! natural logarithms of p / (1 - p).
//!
//! Voxels: the grid covers an axis-aligned world box, grown outwards so that both corners are
//! integer multiples of the resolution; voxel (i, j, k) spans
//! [min + (i, j, k) res, min + (i + 1, j + 1, k + 1) res), so its boundaries coincide with those
//! of an octomap::OcTree of the same resolution (OctoMap keys are floor(x / res) + 2^15) and every
//! voxel of ours is exactly one OctoMap voxel. Index layout: x fastest, then y, then z.
//!
//! Cell states: unknown (never observed by any ray), free (observed, log-odds below the
//! occupancy threshold) and occupied (observed, log-odds at or above it, as OctoMap's
//! isNodeOccupied). The update rule is OctoMap's (OcTree::insertPointCloud,
//! OccupancyOcTreeBase::updateNodeLogOdds) and so are the defaults, except the upper clamp:
//! hit +logit(0.7) = +0.847, miss +logit(0.4) = -0.405, occupied at >= logit(0.5) = 0, log-odds
//! clamped to [logit(0.1192), logit(0.85)] = [-2.0, 1.73]. OctoMap clamps at logit(0.971) = 3.51,
//! which takes 9 consecutive misses to clear a saturated voxel (0.3 s at 30 Hz); at 0.85 a
//! saturated voxel is free after 5 misses (the issue's "a removed object is cleared within a
//! few frames") and a newly seen surface is occupied after one hit, saturated after three.
//!
//! Storage: log-odds are kept as 16-bit integers in units of kLogOddsQuantum = 1/1024 (range
//! +-32): the increments, the clamps and the threshold are each rounded once to the nearest
//! quantum (defaults: hit 868/1024 = 0.8477 for 0.8473, miss -415/1024 = -0.4053 for -0.4055,
//! clamps [-2048, 1776]/1024 = [-2.0, 1.7344] for [-1.9998, 1.7346], threshold 0 exactly), and
//! the sums are exact integers (no float rounding drift). A voxel is 4 bytes (log-odds and a
//! 16-bit insert stamp) instead of 8, halving the memory a ray step or a hit touches; the
//! occupied/free decisions agree voxel for voxel with OctoMap's float arithmetic on the tests
//! and on the benchmark's frames (an integer sum of k hits and m misses changes sign differently
//! only for m / k within 0.1 % of 2.0896, i.e. hundreds of unclamped updates).

#include <Eigen/Geometry>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "skinaid/core/diagnostics.hpp"

namespace skinaid::perception {

//! Whether OccupancyGrid::insert and DistanceField::update may split their work with one
//! process-wide helper thread (started at the first grid or field construction; default on). The
//! results are identical either way (tested); when the helper is busy with another caller or there
//! is a single core, the caller does all the work. Thread-safe.
void set_parallel(bool enabled) noexcept;
bool parallel() noexcept;

//! A job in two parts, part 0 and part 1, that write disjoint data.
using ParallelJob = void (*)(void* ctx, int part);
//! Runs job(ctx, 0) on the caller and job(ctx, 1) on the helper thread, when `large`, parallel()
//! and the helper is free; otherwise both on the caller, part 0 first. Returns when both are
//! done. No allocation, no exceptions (for DepthMapper's front end).
void run_parts(ParallelJob job, void* ctx, bool large) noexcept;

//! Probabilities of the occupancy update (OctoMap's defaults). Converted once to log-odds.
struct OccupancyParams {
  double resolution = 0.02;   //!< voxel edge [m], > 0
  double prob_hit = 0.7;      //!< P(occupied | endpoint in voxel) [1], in (0.5, 1)
  double prob_miss = 0.4;     //!< P(occupied | ray crossed voxel) [1], in (0, 0.5)
  double clamp_min = 0.1192;  //!< lower probability clamp [1], in (0, threshold)
  double clamp_max = 0.85;    //!< upper probability clamp [1], in (threshold, 1) (OctoMap: 0.971)
  double occupancy_threshold = 0.5;  //!< occupied at or above this probability [1], in (0, 1)

  //! Every problem at once, each message naming the field. Besides the ranges above, the
  //! log-odds of prob_hit, prob_miss, the clamps and the threshold must lie within +-31 and those
  //! of prob_hit and prob_miss must be at least half a quantum (1/2048) away from 0.
  Diagnostics validate() const;
};

//! Resolution of the stored log-odds [1] (see the file comment).
constexpr float kLogOddsQuantum = 1.0f / 1024.0f;

//! Voxel states. kUnknown: never observed.
enum class VoxelState : std::uint8_t { kUnknown = 0, kFree = 1, kOccupied = 2 };

//! A dense 3D log-odds occupancy grid over a fixed world box. Construction allocates everything;
//! insert() allocates nothing and throws nothing. Not thread-safe. Large inserts (>= 4096 points)
//! trace their rays on two threads (see set_parallel()).
class OccupancyGrid {
 public:
  //! Covers `box_w` [m] (grown outwards to multiples of params.resolution). Throws ConfigError
  //! for invalid params, an empty or non-finite box, or more than 2^31 voxels.
  OccupancyGrid(const Eigen::AlignedBox3d& box_w, const OccupancyParams& params = {});

  //! Integrate one scan: a cloud of world-frame points [m] measured from `sensor_origin_w` [m].
  //! For each finite point p (NaN points skipped): every voxel the segment origin -> p crosses
  //! (Amanatides & Woo 3D DDA, clipped to the grid box; the origin may lie outside the grid)
  //! gets a miss, except p's own voxel, which gets a hit. A point farther than `max_range` [m]
  //! (> 0) from the origin clears the segment origin -> origin + max_range * (p - origin) / |p -
  //! origin| and records no hit. Per insert, each voxel is updated at most once: hits first, then
  //! misses only for voxels neither hit nor missed yet in this insert (OctoMap's occupied and free
  //! key sets, where a hit wins), tracked by a per-voxel insert stamp. Endpoints outside the grid
  //! record no hit (their rays still clear the part inside the grid). Returns the number of
  //! points used (finite ones).
  //!
  //! discretize = true (OctoMap's insertPointCloud `discretize` option): one ray per distinct
  //! endpoint voxel inside max range, traced to that voxel's centre, instead of one per point. Hits
  //! are the same; free space differs only where rays graze voxels. Far faster on dense clouds
  //! (many pixels per voxel); the default traces every point.
  //!
  //! thin_rays = true (with discretize; ignored without): thinned rays. All rays of a scan share
  //! the sensor origin, so near it each voxel is crossed by many rays. Every endpoint voxel's ray
  //! is traced only over the half of its length next to the endpoint, from origin + 1/2 (c -
  //! origin) to its centre c; the first endpoint voxel (in point order) of each coarse block of
  //! 2^l x 2^l x 2^l voxels, l = 1..4, extends its ray to origin + 2^-(l+1) (c - origin), and a
  //! level-4 representative to the origin. On a surface the level-l rays are 2^l voxels apart,
  //! hence at most a voxel apart on the part of their length they cover. The hits are the same;
  //! about 44 % fewer voxel steps than discretize alone on a 640x480 Kinect frame, free space
  //! within 0.2 % of discretize's agreement with the exact insert (bench_perception: free voxels
  //! |A∩B|/|A∪B| 96.5 % vs 96.6 % on one frame). The result depends on the point order
  //! (deterministic for a given cloud), not on the threads.
  std::size_t insert(const pcl::PointCloud<pcl::PointXYZ>& world_cloud,
                     const Eigen::Vector3d& sensor_origin_w, double max_range,
                     bool discretize = false, bool thin_rays = false) noexcept;

  //! hit_voxel() for a point whose ray insert() traces per point (no hit).
  static constexpr std::uint32_t kNoVoxel = 0xFFFFFFFFu;
  //! The voxel a finite point (x, y, z) [m] hits in a discretized insert from `origin_w` [m]: its
  //! linear index, or kNoVoxel when the point is farther than sqrt(max2) [m] from the origin or
  //! outside the grid (then its ray is traced per point). The same arithmetic as insert().
  std::uint32_t hit_voxel(float x, float y, float z, const Eigen::Vector3d& origin_w,
                          double max2) const noexcept {
    const double px = x, py = y, pz = z;
    const double dx = px - origin_w.x(), dy = py - origin_w.y(), dz = pz - origin_w.z();
    const double tx = px * inv_res_, ty = py * inv_res_, tz = pz * inv_res_;
    if (dx * dx + dy * dy + dz * dz > max2 || !(tx >= kmin_.x() && tx < kmin_.x() + dims_.x()) ||
        !(ty >= kmin_.y() && ty < kmin_.y() + dims_.y()) ||
        !(tz >= kmin_.z() && tz < kmin_.z() + dims_.z()))
      return kNoVoxel;
    auto floor_int = [](double t) {
      const int f = static_cast<int>(t);
      return f - (static_cast<double>(f) > t ? 1 : 0);
    };
    return static_cast<std::uint32_t>(
        index(floor_int(tx) - kmin_.x(), floor_int(ty) - kmin_.y(), floor_int(tz) - kmin_.z()));
  }
  //! The discretized insert (discretize = true) of a cloud given as its hit voxels: `lists[n]`
  //! (n < nlists) holds `sizes[n]` voxel indices (hit_voxel() != kNoVoxel) of the cloud's points
  //! in point order, list after list, repeats allowed (only the first occurrence of a voxel
  //! counts); `per_point` holds the cloud's points whose hit_voxel() is kNoVoxel (any order).
  //! The map afterwards is the same as insert(cloud, sensor_origin_w, max_range, true, thin_rays)
  //! (tested voxel for voxel): for DepthMapper, whose front end finds the hit voxels in its pass
  //! over the image instead of writing the cloud. Returns the number of voxel entries plus
  //! per_point's finite points. Allocation-free.
  std::size_t insert_voxels(const std::uint32_t* const* lists, const std::size_t* sizes, int nlists,
                            const pcl::PointCloud<pcl::PointXYZ>& per_point,
                            const Eigen::Vector3d& sensor_origin_w, double max_range,
                            bool thin_rays) noexcept;

  //! Forget everything: every voxel unknown again.
  void clear() noexcept;

  //! Number of voxels along x, y, z.
  const Eigen::Vector3i& dims() const noexcept { return dims_; }
  std::size_t size() const noexcept { return cells_.size(); }
  double resolution() const noexcept { return res_; }
  //! The (grown) grid box [m].
  const Eigen::AlignedBox3d& box() const noexcept { return box_; }
  const OccupancyParams& params() const noexcept { return params_; }
  //! box().min() / resolution(): voxel (i, j, k) is OctoMap's key (i, j, k) + key_offset() + 2^15.
  const Eigen::Vector3i& key_offset() const noexcept { return kmin_; }

  //! Linear index of voxel (i, j, k) (no bounds check): i + nx (j + ny k).
  std::size_t index(int i, int j, int k) const noexcept {
    return static_cast<std::size_t>(i) +
           static_cast<std::size_t>(dims_.x()) *
               (static_cast<std::size_t>(j) +
                static_cast<std::size_t>(dims_.y()) * static_cast<std::size_t>(k));
  }
  //! Voxel containing p_w: floor(p_w / res) - key_offset() (OctoMap's coordToKey rule); false
  //! (ijk untouched) outside the grid or for non-finite p_w.
  bool voxel_of(const Eigen::Vector3d& p_w, Eigen::Vector3i& ijk) const noexcept;
  //! Centre of voxel (i, j, k) [m].
  Eigen::Vector3d centre(int i, int j, int k) const noexcept {
    return box_.min() + res_ * Eigen::Vector3d(i + 0.5, j + 0.5, k + 0.5);
  }
  //! Centre of the voxel with linear index `idx` [m].
  Eigen::Vector3d centre(std::size_t idx) const noexcept;

  //! State of a voxel by linear index (no bounds check).
  VoxelState state(std::size_t idx) const noexcept {
    const Cell& c = cells_[idx];
    if (c.stamp == 0) return VoxelState::kUnknown;
    return c.log_odds >= threshold_ ? VoxelState::kOccupied : VoxelState::kFree;
  }
  //! State of the voxel containing p_w; kUnknown outside the grid.
  VoxelState state_at(const Eigen::Vector3d& p_w) const noexcept;
  //! Log-odds of a voxel [1] (0 for unknown voxels), a multiple of kLogOddsQuantum.
  float log_odds(std::size_t idx) const noexcept {
    return static_cast<float>(cells_[idx].log_odds) * kLogOddsQuantum;
  }
  bool occupied(std::size_t idx) const noexcept {
    return cells_[idx].stamp != 0 && cells_[idx].log_odds >= threshold_;
  }
  //! Number of voxels in each state.
  std::size_t count(VoxelState s) const noexcept;

  //! Log-odds increments and limits derived from params [1], rounded to kLogOddsQuantum.
  float hit_log_odds() const noexcept { return static_cast<float>(hit_) * kLogOddsQuantum; }
  float miss_log_odds() const noexcept { return static_cast<float>(miss_) * kLogOddsQuantum; }
  float clamp_min_log_odds() const noexcept { return static_cast<float>(lo_) * kLogOddsQuantum; }
  float clamp_max_log_odds() const noexcept { return static_cast<float>(hi_) * kLogOddsQuantum; }
  float threshold_log_odds() const noexcept {
    return static_cast<float>(threshold_) * kLogOddsQuantum;
  }

 private:
  //! Misses along a -> b from the point a + s0 (b - a), s0 in [0, 1] (see insert()).
  //! kAtomic: the voxels' stamps are claimed by compare-exchange (two threads tracing at once).
  template <bool kAtomic>
  void trace(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double s0 = 0.0) noexcept;
  //! The hit pass of an insert (stamps 4 s): returns the number of finite points; with a hit list
  //! capacity > 0, newly hit voxels are listed (stamp 4 s + 1). `per_point` counts the points whose
  //! rays the list does not cover (beyond max range, outside the grid, list full).
  std::size_t mark_hits(const pcl::PointCloud<pcl::PointXYZ>& cloud, const Eigen::Vector3d& origin,
                        double max_range, std::size_t capacity, bool thin, std::size_t& listed,
                        std::size_t& per_point) noexcept;
  //! Hit of voxel idx in the hit pass (see mark_hits); recent: the table of voxels hit last.
  void mark_hit(std::uint32_t idx, std::uint32_t* recent, std::size_t capacity, bool thin,
                std::size_t& listed, std::size_t& per_point) noexcept;
  //! The ray pass of a discretized insert after the hit pass (see insert()).
  void trace_rays(const pcl::PointXYZ* points, std::size_t n, const Eigen::Vector3d& origin,
                  double max_range, bool discretize, std::size_t listed, bool thin) noexcept;
  template <bool kAtomic>
  void miss(std::size_t idx) noexcept;
  void next_stamp() noexcept;

  OccupancyParams params_;
  double res_ = 0.0;
  Eigen::AlignedBox3d box_;
  double inv_res_ = 0.0;
  Eigen::Vector3i kmin_ = Eigen::Vector3i::Zero();  // box min / res (integer voxel offset)
  Eigen::Vector3i dims_ = Eigen::Vector3i::Zero();
  //! One voxel, 4 bytes. log_odds in units of kLogOddsQuantum. stamp: 0 never observed;
  //! 4 s hit in insert s, 4 s + 1 hit and its discretised ray traced, 4 s + 2 missed in insert s;
  //! anything else (< 4 s): observed in an earlier insert. The insert number s runs 1..16383;
  //! then one pass over the grid resets the stamps (once every 16383 inserts, 9 min at 30 Hz).
  struct Cell {
    std::int16_t log_odds = 0;
    std::uint16_t stamp = 0;
  };
  std::vector<Cell> cells_;
  //! Voxels newly hit in the current discretized insert, whose rays are traced from this list.
  static constexpr std::size_t kHitListCapacity = std::size_t{1} << 18;
  std::vector<std::uint32_t> hit_list_;
  //! Thinned rays: coarse block levels 1..kThinLevels (blocks of 2^l voxels per side), per level
  //! the block dims and the insert that last picked a representative hit voxel in each block;
  //! hit_level_[n]: the coarsest level hit_list_[n] represents (0: none).
  static constexpr int kThinLevels = 4;
  Eigen::Vector3i thin_dims_[kThinLevels + 1];
  std::vector<std::uint32_t> thin_stamps_[kThinLevels + 1];
  std::vector<std::uint8_t> hit_level_;
  std::uint32_t insert_ = 0;  // current insert number s
  //! Increments, clamps and threshold in units of kLogOddsQuantum.
  std::int32_t hit_ = 0, miss_ = 0, lo_ = 0, hi_ = 0, threshold_ = 0;
};

//! Euclidean distance [m] from every voxel centre of a grid to the centre of the nearest occupied
//! voxel (exact, not a chamfer approximation). Unknown voxels count as not occupied: the field
//! measures distance to what has been seen, so unobserved space is not an obstacle here (callers
//! wanting caution about the unknown check OccupancyGrid::state separately). A voxel that is
//! itself occupied has distance 0.
//!
//! Method: Felzenszwalb & Huttenlocher (2012), "Distance Transforms of Sampled Functions": the
//! squared EDT separates into three 1D lower-envelope-of-parabolas passes (x, then y, then z),
//! each O(n) per line (the first, on the binary occupancy, as two nearest-sample sweeps); exact on
//! the voxel lattice. Construction allocates; update() does not. Windows of >= 32768 voxels are
//! transformed on two threads (see set_parallel()).
//!
//! Incremental updates (default, set_incremental()): the field keeps the results of the x and
//! the x-y passes, and an update whose window is unchanged recomputes only the lines whose input
//! changed: the x lines whose occupancy changed, the y lines of a plane whose x-pass output
//! changed, the z lines whose x-y output changed. Each recomputed line goes through the same 1D
//! transform as in a full update, so the field is bit-identical to a full recomputation (tested
//! on random changes and frame by frame on noisy Kinect frames). When more than a quarter of the
//! window's y or z lines are affected the remaining passes run in full (on two threads). It pays
//! off for small changes (an object moving, a static scene); on noisy Kinect frames at 2 m
//! (noise sd about 12 mm against 2 cm voxels) hundreds of voxels flicker all over the visible
//! surfaces, most y and z lines are affected and it saves little (bench_perception). The kept
//! passes cost 8 bytes per voxel. The 1D pass runs in integer arithmetic (the inputs are squared
//! lattice distances): parabola intersections as exact fractions, compared by
//! cross-multiplication, no division.
class DistanceField {
 public:
  //! Sized for `grid` (same box, resolution, dims); every distance +inf until update().
  explicit DistanceField(const OccupancyGrid& grid);

  //! Recompute from the grid's current occupied voxels. `grid` must have the dims this field was
  //! built for (otherwise nothing happens and false is returned). The transform runs only when
  //! the set of occupied voxels differs from the last update's (one pass over the grid decides;
  //! a static scene seen again costs that pass only).
  bool update(const OccupancyGrid& grid) noexcept;
  //! Windowed update: the transform over the voxels `window_w` touches (world box [m], clipped to
  //! the grid; an empty box means the whole grid) from the occupied voxels inside it; outside the
  //! window the field holds nothing (distances +inf, nothing occupied for nearest_in_cone, not
  //! counted in occupied_count). Exact inside the window for distances up to the window's
  //! margin: a voxel at least m inside the window gets its true distance whenever that is <= m
  //! (nearer obstacles lie in the window). Use a window = the robot's bounds grown by the largest
  //! query distance (depth inputs, clearance) plus a voxel diagonal. Cost scales with the window.
  bool update(const OccupancyGrid& grid, const Eigen::AlignedBox3d& window_w) noexcept;
  //! How many updates recomputed the transform (the others found the occupied set unchanged).
  std::size_t recomputations() const noexcept { return recomputations_; }
  //! Incremental updates on (default) or off (every change recomputes the whole window). The
  //! field's values are the same either way.
  void set_incremental(bool on) noexcept { incremental_ = on; }
  bool incremental() const noexcept { return incremental_; }
  //! Number of 1D lines (x, y and z) the last update() transformed (0 when nothing changed; the
  //! window's total line count for a full recomputation).
  std::size_t last_lines() const noexcept { return lines_; }

  //! Distance [m] at the centre of the voxel containing p_w (nearest-voxel lookup): +inf outside
  //! the grid, for non-finite p_w, or when no voxel is occupied.
  double distance(const Eigen::Vector3d& p_w) const noexcept;
  //! Distance [m] at voxel centre `idx` (no bounds check).
  double distance(std::size_t idx) const noexcept;

  //! Distance [m] from origin_w to the nearest occupied voxel centre c inside the cone with apex
  //! origin_w, axis dir_w (any non-zero length), half angle `half_angle` [rad] in [0, pi/2):
  //! angle(c - origin_w, dir_w) <= half_angle and |c - origin_w| <= max_range [m]; +inf when there
  //! is none (or for invalid input). The apex itself counts as inside (distance 0).
  //!
  //! `margin` [m] >= 0 dilates the cone: a centre within `margin` of the (infinite) cone counts,
  //! i.e. |c - o| sin(angle - half_angle) <= margin (|c - o| <= margin behind the apex). With
  //! margin 0 this is the strict "centre inside the cone" test; a narrow cone at short range can
  //! then pass between voxel centres and see nothing (a 10 degree cone is narrower than a 2 cm
  //! voxel up to 11 cm). For proximity sensors pass half_voxel_diagonal(): every voxel the cone
  //! may touch counts.
  //!
  //! Method: exact brute force over the voxels whose centres lie in the axis-aligned bounding box
  //! of the cone truncated at axial depth max_range (grown by margin), after an exact early exit
  //! when the distance field at the apex voxel shows no occupied centre within max_range
  //! (distance(apex voxel centre) - half voxel diagonal > max_range). Cost: O(bounding-box
  //! voxels) for sensors near obstacles, O(1) for the others.
  double nearest_in_cone(const Eigen::Vector3d& origin_w, const Eigen::Vector3d& dir_w,
                         double half_angle, double max_range, double margin = 0.0) const noexcept;
  //! Half the voxel diagonal, sqrt(3) / 2 resolution [m].
  double half_voxel_diagonal() const noexcept { return 0.5 * std::sqrt(3.0) * res_; }

  //! Number of occupied voxels at the last update().
  std::size_t occupied_count() const noexcept { return occupied_count_; }
  const Eigen::Vector3i& dims() const noexcept { return dims_; }

 private:
  //! Per-thread work space of the transform (two threads: the caller and one helper).
  struct Scratch {
    std::vector<float> d;              // one line: output
    std::vector<int> v, fv;            // one line: parabola roots and their values
    std::vector<std::int64_t> zn, zd;  // one line: segment boundaries (numerator, denominator)
    std::vector<float> block;  // a slab of lines, transposed so that each line is contiguous
  };
  //! x pass (into gx_, when with_x) and y pass (gx_ -> gy_) of planes [k0, k1) of the window.
  void xy_planes(int k0, int k1, bool with_x, Scratch& s) noexcept;
  void z_rows(int j0, int j1, Scratch& s) noexcept;  // z pass (gy_ -> d2_) of rows y in [j0, j1)
  //! x pass of one row (j, k) of the window from occ_ into out (absolute x indices).
  void x_row(int j, int k, float* out) const noexcept;
  //! 1D pass over the lines of a slab: rows of length hi_.x - lo_.x, contiguous in x, `nrows`
  //! rows `row_stride` floats apart, read from `in` and written to `out` (same layout); the lines
  //! run across the rows.
  void slab(const float* in, float* out, std::size_t row_stride, int nrows, Scratch& s) noexcept;
  //! Incremental y pass of plane k over the x range [i0, i1] for the columns set in ymask_;
  //! marks the changed outputs in zmask_. Returns the number of lines transformed.
  std::size_t y_plane_masked(int k, int i0, int i1, Scratch& s) noexcept;
  //! Incremental z pass of row j over the x range [i0, i1] for the columns set in zmask_.
  std::size_t z_row_masked(int j, int i0, int i1, Scratch& s) noexcept;
  void full_passes(bool with_x, bool with_y) noexcept;  // passes over the whole window

  double res_ = 0.0, inv_res_ = 0.0;
  Eigen::Vector3i kmin_ = Eigen::Vector3i::Zero();
  Eigen::Vector3i dims_ = Eigen::Vector3i::Zero();
  std::vector<float> d2_;            // squared distance [voxels^2], +inf: none
  std::vector<float> gx_, gy_;       // results of the x and the x-y passes [voxels^2] (window)
  std::vector<std::uint8_t> occ_;    // occupancy snapshot of the last update
  std::vector<std::uint8_t> ymask_;  // (i, k): x-pass output changed in column i of plane k
  std::vector<std::uint8_t> zmask_;  // (i, j): x-y output changed in column (i, j)
  std::vector<int> ylo_, yhi_;       // per plane k: x range of the set ymask_ entries
  std::vector<int> zlo_, zhi_;       // per row j: x range of the set zmask_ entries
  Scratch scratch_[2];
  std::size_t occupied_count_ = 0;
  std::size_t recomputations_ = 0;
  std::size_t lines_ = 0;
  bool computed_ = false;      // update() ran at least once
  bool stages_valid_ = false;  // gx_, gy_ and d2_ hold the passes of the current window
  bool incremental_ = true;
  Eigen::Vector3i lo_ = Eigen::Vector3i::Zero(), hi_ = Eigen::Vector3i::Zero();  // last window
};

//! Write the observed voxels of `grid` (occupied and free, with their log-odds; unknown voxels
//! are left out) into an octomap::OcTree of the same resolution and save it with writeBinary
//! (`.bt`, maximum-likelihood occupancy, pruned). Throws ConfigError naming `path` when the file
//! cannot be written. Returns the number of voxels written.
std::size_t write_bt(const OccupancyGrid& grid, const std::string& path);

}  // namespace skinaid::perception
