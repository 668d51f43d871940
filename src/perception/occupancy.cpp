#include "skinaid/perception/occupancy.hpp"

#include <octomap/OcTree.h>

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <condition_variable>
#include <cstring>
#include <limits>
#include <mutex>
#include <thread>

namespace skinaid::perception {

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

bool in_open_unit(double p) {
  return std::isfinite(p) && p > 0.0 && p < 1.0;
}

// Log-odds in quanta of kLogOddsQuantum (rounded to nearest). p must be in (0, 1) and its log-odds
// within +-31 (validate()).
std::int32_t quantised_logit(double p) {
  return static_cast<std::int32_t>(std::lround(std::log(p / (1.0 - p)) / kLogOddsQuantum));
}

// The stored log-odds must stay far inside int16 (+-32 in log-odds): sums of a clamped value and
// one increment are formed in int32 and clamped before they are stored.
bool representable(double p) {
  return std::abs(std::log(p / (1.0 - p))) <= 31.0;
}

// One helper thread shared by every grid and field of the process, so that an insert or a
// distance transform can use both cores of the target machine. Started on first use (the only
// allocation); when it cannot start, when there is a single core, when another caller is using it
// or in a forked child (which has no copy of the thread), the caller runs both parts itself, so
// results never depend on it: the parts write disjoint data or settle races by compare-exchange.
class Helper {
 public:
  using Job = void (*)(void* ctx, int part);

  static Helper& get() noexcept {
    static Helper h;
    return h;
  }

  // job(ctx, 1) on the helper and job(ctx, 0) on the caller; returns when both are done.
  void run(Job job, void* ctx) noexcept {
    std::unique_lock<std::mutex> owner(busy_, std::try_to_lock);
    if (!owner.owns_lock() || !started_ || ::getpid() != pid_) {
      job(ctx, 0);
      job(ctx, 1);
      return;
    }
    {
      std::lock_guard<std::mutex> l(m_);
      job_ = job;
      ctx_ = ctx;
      pending_ = true;
    }
    start_.notify_one();
    job(ctx, 0);
    std::unique_lock<std::mutex> l(m_);
    done_.wait(l, [this] { return !pending_; });
  }

  Helper(const Helper&) = delete;
  Helper& operator=(const Helper&) = delete;
  ~Helper() {
    if (!started_) return;
    {
      std::lock_guard<std::mutex> l(m_);
      stop_ = true;
    }
    start_.notify_one();
    if (::getpid() == pid_) {
      thread_.join();
    } else {
      thread_.detach();  // a forked child: the thread does not exist here
    }
  }

 private:
  Helper() noexcept : pid_(::getpid()) {
    if (std::thread::hardware_concurrency() < 2) return;
    try {
      thread_ = std::thread([this] { loop(); });
      started_ = true;
    } catch (...) {
      started_ = false;  // serial then
    }
  }

  void loop() {
    std::unique_lock<std::mutex> l(m_);
    for (;;) {
      start_.wait(l, [this] { return pending_ || stop_; });
      if (stop_) return;
      const Job job = job_;
      void* const ctx = ctx_;
      l.unlock();
      job(ctx, 1);
      l.lock();
      pending_ = false;
      done_.notify_one();
    }
  }

  std::mutex busy_;  // held by the caller using the helper
  std::mutex m_;
  std::condition_variable start_, done_;
  Job job_ = nullptr;
  void* ctx_ = nullptr;
  bool pending_ = false, stop_ = false, started_ = false;
  pid_t pid_;
  std::thread thread_;
};

std::atomic<bool> g_parallel{true};

// Below this many points an insert runs on the caller alone (waking the helper costs more).
constexpr std::size_t kParallelPoints = 4096;
// Entries of the hit pass's table of the voxels hit last.
constexpr std::size_t kRecentHits = 1024;

}  // namespace

// Runs job(ctx, 0) and job(ctx, 1), on two threads when allowed.
void run_parts(ParallelJob job, void* ctx, bool large) noexcept {
  if (large && g_parallel.load(std::memory_order_relaxed)) {
    Helper::get().run(job, ctx);
  } else {
    job(ctx, 0);
    job(ctx, 1);
  }
}

void set_parallel(bool enabled) noexcept {
  g_parallel.store(enabled, std::memory_order_relaxed);
}

bool parallel() noexcept {
  return g_parallel.load(std::memory_order_relaxed);
}

Diagnostics OccupancyParams::validate() const {
  Diagnostics d;
  const SourceLoc here{"OccupancyParams", 0, 0};
  if (!(std::isfinite(resolution) && resolution > 0.0))
    d.add(here, "resolution: expected a finite value > 0 [m], got " + std::to_string(resolution));
  if (!in_open_unit(occupancy_threshold))
    d.add(here, "occupancy_threshold: expected a probability in (0, 1), got " +
                    std::to_string(occupancy_threshold));
  if (!(in_open_unit(prob_hit) && prob_hit > occupancy_threshold))
    d.add(here, "prob_hit: expected a probability in (occupancy_threshold, 1), got " +
                    std::to_string(prob_hit));
  if (!(in_open_unit(prob_miss) && prob_miss < occupancy_threshold))
    d.add(here, "prob_miss: expected a probability in (0, occupancy_threshold), got " +
                    std::to_string(prob_miss));
  if (!(in_open_unit(clamp_min) && clamp_min < occupancy_threshold))
    d.add(here, "clamp_min: expected a probability in (0, occupancy_threshold), got " +
                    std::to_string(clamp_min));
  if (!(in_open_unit(clamp_max) && clamp_max > occupancy_threshold))
    d.add(here, "clamp_max: expected a probability in (occupancy_threshold, 1), got " +
                    std::to_string(clamp_max));
  // The stored log-odds are 16-bit multiples of kLogOddsQuantum (occupancy.hpp).
  const struct {
    const char* name;
    double p;
    bool increment;
  } stored[] = {{"prob_hit", prob_hit, true},
                {"prob_miss", prob_miss, true},
                {"clamp_min", clamp_min, false},
                {"clamp_max", clamp_max, false},
                {"occupancy_threshold", occupancy_threshold, false}};
  for (const auto& f : stored) {
    if (!in_open_unit(f.p)) continue;  // reported above
    if (!representable(f.p)) {
      d.add(here,
            std::string(f.name) + ": expected log-odds within +-31, got " + std::to_string(f.p));
    } else if (f.increment && quantised_logit(f.p) == 0) {
      d.add(here, std::string(f.name) +
                      ": expected log-odds at least 1/2048 away from 0 (the stored quantum is "
                      "1/1024), got " +
                      std::to_string(f.p));
    }
  }
  return d;
}

// ---- OccupancyGrid -----------------------------------------------------------------------------

OccupancyGrid::OccupancyGrid(const Eigen::AlignedBox3d& box_w, const OccupancyParams& params)
    : params_(params) {
  Diagnostics d = params.validate();
  const SourceLoc here{"OccupancyGrid", 0, 0};
  if (box_w.isEmpty() || !box_w.min().allFinite() || !box_w.max().allFinite())
    d.add(here, "box: expected a finite, non-empty box [m]");
  d.throw_if_any("invalid occupancy grid");
  res_ = params.resolution;
  inv_res_ = 1.0 / res_;
  Eigen::Vector3i kmax;
  double total = 1.0;
  for (int a = 0; a < 3; ++a) {
    const double lo = std::floor(box_w.min()[a] * inv_res_ + 1e-9);
    const double hi = std::ceil(box_w.max()[a] * inv_res_ - 1e-9);
    if (!(std::abs(lo) < 32767.0 && std::abs(hi) < 32767.0))
      d.add(here, "box: farther than 32767 voxels from the origin (OctoMap's key range)");
    kmin_[a] = static_cast<int>(lo);
    kmax[a] = std::max(static_cast<int>(hi), kmin_[a] + 1);
    dims_[a] = kmax[a] - kmin_[a];
    total *= dims_[a];
  }
  if (total > 2147483647.0) d.add(here, "box: more than 2^31 voxels at this resolution");
  d.throw_if_any("invalid occupancy grid");
  box_ = Eigen::AlignedBox3d(kmin_.cast<double>() * res_, kmax.cast<double>() * res_);
  const std::size_t n = static_cast<std::size_t>(total);
  cells_.assign(n, Cell{});
  hit_list_.assign(std::min<std::size_t>(n, kHitListCapacity), 0u);
  hit_level_.assign(hit_list_.size(), 0u);
  for (int l = 1; l <= kThinLevels; ++l) {
    thin_dims_[l] = ((dims_.array() - 1) / (1 << l) + 1).matrix();
    thin_stamps_[l].assign(static_cast<std::size_t>(thin_dims_[l].prod()), 0u);
  }
  hit_ = quantised_logit(params.prob_hit);
  miss_ = quantised_logit(params.prob_miss);
  lo_ = quantised_logit(params.clamp_min);
  hi_ = quantised_logit(params.clamp_max);
  threshold_ = quantised_logit(params.occupancy_threshold);
  Helper::get();  // start the helper thread now: insert() must not allocate
}

void OccupancyGrid::clear() noexcept {
  std::fill(cells_.begin(), cells_.end(), Cell{});
  insert_ = 0;
}

bool OccupancyGrid::voxel_of(const Eigen::Vector3d& p_w, Eigen::Vector3i& ijk) const noexcept {
  Eigen::Vector3i q;
  for (int a = 0; a < 3; ++a) {
    // floor(t) in [kmin, kmin + n) <=> t in [kmin, kmin + n) for integer bounds; then floor by
    // truncation (std::floor is a libm call on baseline x86-64, and this runs once per point).
    const double t = p_w[a] * inv_res_;
    if (!(t >= kmin_[a] && t < kmin_[a] + dims_[a])) return false;  // also rejects NaN
    int f = static_cast<int>(t);
    f -= static_cast<double>(f) > t ? 1 : 0;
    q[a] = f - kmin_[a];
  }
  ijk = q;
  return true;
}

Eigen::Vector3d OccupancyGrid::centre(std::size_t idx) const noexcept {
  const std::size_t nx = static_cast<std::size_t>(dims_.x());
  const std::size_t ny = static_cast<std::size_t>(dims_.y());
  return centre(static_cast<int>(idx % nx), static_cast<int>((idx / nx) % ny),
                static_cast<int>(idx / (nx * ny)));
}

VoxelState OccupancyGrid::state_at(const Eigen::Vector3d& p_w) const noexcept {
  Eigen::Vector3i q;
  if (!voxel_of(p_w, q)) return VoxelState::kUnknown;
  return state(index(q.x(), q.y(), q.z()));
}

std::size_t OccupancyGrid::count(VoxelState s) const noexcept {
  std::size_t n = 0;
  for (std::size_t i = 0; i < cells_.size(); ++i) n += state(i) == s ? 1 : 0;
  return n;
}

void OccupancyGrid::next_stamp() noexcept {
  // Stamps 4 s, 4 s + 1, 4 s + 2 must exceed every stamp of earlier inserts; on wrap-around the
  // observed voxels keep stamp 1 (observed, not in this insert).
  if (insert_ >= 16383u) {  // 4 s + 2 must fit the 16-bit stamp
    for (Cell& c : cells_) c.stamp = static_cast<std::uint16_t>(c.stamp != 0 ? 1u : 0u);
    for (auto& stamps : thin_stamps_) std::fill(stamps.begin(), stamps.end(), 0u);
    insert_ = 0;
  }
  ++insert_;
}

// Thread-safe across the two parts of one insert: the stamp is read and claimed atomically, and
// only the part that claims a voxel updates its log-odds (once per insert, from the value before
// the insert, so the result does not depend on which part claims it).
template <bool kAtomic>
inline void OccupancyGrid::miss(std::size_t idx) noexcept {
  Cell& c = cells_[idx];
  const std::uint32_t s = 4u * insert_;
  const std::uint16_t missed = static_cast<std::uint16_t>(s + 2u);
  if (!kAtomic) {  // one thread: plain read and write (a locked compare-exchange costs more)
    if (c.stamp >= s) return;
    c.stamp = missed;
    c.log_odds = static_cast<std::int16_t>(std::max(lo_, c.log_odds + miss_));
    return;
  }
  std::uint16_t old = __atomic_load_n(&c.stamp, __ATOMIC_RELAXED);
  if (old >= s) return;  // already hit or missed in this insert
  if (!__atomic_compare_exchange_n(&c.stamp, &old, missed, false, __ATOMIC_RELAXED,
                                   __ATOMIC_RELAXED))
    return;  // the other part missed it first
  c.log_odds = static_cast<std::int16_t>(std::max(lo_, c.log_odds + miss_));
}

// Amanatides & Woo (1987) traversal of the segment a -> b, clipped to the grid box. Every voxel
// crossed gets a miss except the one containing b (OctoMap's computeRayKeys leaves the end key
// out, for hits and for max-range ends alike).
template <bool kAtomic>
void OccupancyGrid::trace(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double s0) noexcept {
  const Eigen::Vector3d d = b - a;
  // One division per axis and ray (the reciprocal), multiplications after that.
  double inv_d[3] = {0.0, 0.0, 0.0};
  double t0 = s0, t1 = 1.0;
  for (int ax = 0; ax < 3; ++ax) {
    if (d[ax] == 0.0) {
      if (a[ax] < box_.min()[ax] || a[ax] >= box_.max()[ax]) return;
      continue;
    }
    inv_d[ax] = 1.0 / d[ax];
    double ta = (box_.min()[ax] - a[ax]) * inv_d[ax], tb = (box_.max()[ax] - a[ax]) * inv_d[ax];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  if (!(t0 <= t1)) return;
  const Eigen::Vector3d p = a + t0 * d;
  int cur[3], step[3], n[3];
  double t_max[3], t_delta[3];
  std::ptrdiff_t stride[3] = {1, dims_.x(), static_cast<std::ptrdiff_t>(dims_.x()) * dims_.y()};
  for (int ax = 0; ax < 3; ++ax) {
    n[ax] = dims_[ax];
    // floor by truncation (std::floor is a libm call on baseline x86-64); p is inside the grid
    // box up to rounding, far inside the int range.
    const double u = p[ax] * inv_res_;
    int f = static_cast<int>(u);
    f -= static_cast<double>(f) > u ? 1 : 0;
    cur[ax] = std::min(std::max(f - kmin_[ax], 0), n[ax] - 1);
    if (d[ax] > 0.0) {
      step[ax] = 1;
      t_max[ax] = ((cur[ax] + 1 + kmin_[ax]) * res_ - a[ax]) * inv_d[ax];
      t_delta[ax] = res_ * inv_d[ax];
    } else if (d[ax] < 0.0) {
      step[ax] = -1;
      t_max[ax] = ((cur[ax] + kmin_[ax]) * res_ - a[ax]) * inv_d[ax];
      t_delta[ax] = -res_ * inv_d[ax];
    } else {
      step[ax] = 0;
      t_max[ax] = std::numeric_limits<double>::infinity();
      t_delta[ax] = 0.0;
    }
    stride[ax] *= step[ax];
  }
  // The voxel where the traversal stops holds b (not cleared: OctoMap leaves the end key out)
  // unless the segment was clipped at the grid boundary (t1 < 1), where it is cleared.
  const bool clear_last = t1 < 1.0;
  std::size_t idx = index(cur[0], cur[1], cur[2]);
  const std::uintptr_t base = reinterpret_cast<std::uintptr_t>(cells_.data());
  // One branch per step with the state in registers (indexing t_max by the axis is slower).
  double tx = t_max[0], ty = t_max[1], tz = t_max[2];
  int cx = cur[0], cy = cur[1], cz = cur[2];
  for (;;) {
    // The next voxel is one of three neighbours; the one along x usually shares the cache line,
    // the ones along y and z are fetched ahead (the grid is mostly outside the caches; a lower
    // median in 5 of 7 alternating runs of a discretized insert, by 1-9 %, on a noisy machine).
    // (integer addresses: a neighbour may lie outside the grid, where no pointer may point)
    __builtin_prefetch(reinterpret_cast<const void*>(
        base +
        static_cast<std::uintptr_t>(static_cast<std::ptrdiff_t>(idx) + stride[1]) * sizeof(Cell)));
    __builtin_prefetch(reinterpret_cast<const void*>(
        base +
        static_cast<std::uintptr_t>(static_cast<std::ptrdiff_t>(idx) + stride[2]) * sizeof(Cell)));
    if (tx < ty && tx < tz) {
      if (tx > t1) break;
      miss<kAtomic>(idx);
      cx += step[0];
      if (static_cast<unsigned>(cx) >= static_cast<unsigned>(n[0])) return;
      idx = static_cast<std::size_t>(static_cast<std::ptrdiff_t>(idx) + stride[0]);
      tx += t_delta[0];
    } else if (ty < tz) {
      if (ty > t1) break;
      miss<kAtomic>(idx);
      cy += step[1];
      if (static_cast<unsigned>(cy) >= static_cast<unsigned>(n[1])) return;
      idx = static_cast<std::size_t>(static_cast<std::ptrdiff_t>(idx) + stride[1]);
      ty += t_delta[1];
    } else {
      if (tz > t1) break;
      miss<kAtomic>(idx);
      cz += step[2];
      if (static_cast<unsigned>(cz) >= static_cast<unsigned>(n[2])) return;
      idx = static_cast<std::size_t>(static_cast<std::ptrdiff_t>(idx) + stride[2]);
      tz += t_delta[2];
    }
  }
  if (clear_last) miss<kAtomic>(idx);
}

inline void OccupancyGrid::mark_hit(std::uint32_t idx, std::uint32_t* recent, std::size_t capacity,
                                    bool thin, std::size_t& listed,
                                    std::size_t& per_point) noexcept {
  const std::uint32_t hit_stamp = 4u * insert_;
  std::uint32_t& seen = recent[idx % kRecentHits];
  if (seen == idx) return;  // hit already in this insert
  seen = idx;
  Cell& c = cells_[idx];
  if (c.stamp >= hit_stamp) return;  // hit already in this insert (no misses yet)
  c.log_odds = static_cast<std::int16_t>(std::min(hi_, c.log_odds + hit_));
  if (listed < capacity) {
    if (thin) {
      // The first hit voxel of each coarse block of level l = 1..kThinLevels represents it:
      // its ray starts at 2^-(l+1) of the way (at the top level, at the origin).
      const std::size_t nx = static_cast<std::size_t>(dims_.x());
      const std::size_t nxy = nx * static_cast<std::size_t>(dims_.y());
      const std::size_t vx = idx % nx, vy = (idx / nx) % (nxy / nx), vz = idx / nxy;
      int level = 0;
      for (int l = 1; l <= kThinLevels; ++l) {
        const std::size_t b =
            (vx >> l) + static_cast<std::size_t>(thin_dims_[l].x()) *
                            ((vy >> l) + static_cast<std::size_t>(thin_dims_[l].y()) * (vz >> l));
        std::uint32_t& stamp = thin_stamps_[l][b];
        if (stamp == insert_) break;  // represented already (and so is every coarser block)
        stamp = insert_;
        level = l;
      }
      hit_level_[listed] = static_cast<std::uint8_t>(level);
    }
    hit_list_[listed++] = idx;
    c.stamp = static_cast<std::uint16_t>(hit_stamp + 1u);
  } else {
    c.stamp = static_cast<std::uint16_t>(hit_stamp);
    ++per_point;
  }
}

std::size_t OccupancyGrid::mark_hits(const pcl::PointCloud<pcl::PointXYZ>& cloud,
                                     const Eigen::Vector3d& origin, double max_range,
                                     std::size_t capacity, bool thin, std::size_t& listed,
                                     std::size_t& per_point) noexcept {
  const double max2 = max_range * max_range;
  std::size_t used = 0;
  // Neighbouring pixels mostly fall into the same voxel, and the next image rows into the voxels
  // of this one: a small direct-mapped table of the voxels hit last (on the stack, in L1) skips
  // them without touching the grid (14 MB for the benchmark's map, mostly outside the caches).
  std::uint32_t recent[kRecentHits];
  std::fill(recent, recent + kRecentHits, std::numeric_limits<std::uint32_t>::max());
  for (const pcl::PointXYZ& q : cloud.points) {
    if (!(std::isfinite(q.x) && std::isfinite(q.y) && std::isfinite(q.z))) continue;
    ++used;
    const std::uint32_t idx = hit_voxel(q.x, q.y, q.z, origin, max2);
    if (idx == kNoVoxel) {
      ++per_point;
      continue;
    }
    mark_hit(idx, recent, capacity, thin, listed, per_point);
  }
  return used;
}

std::size_t OccupancyGrid::insert(const pcl::PointCloud<pcl::PointXYZ>& world_cloud,
                                  const Eigen::Vector3d& sensor_origin_w, double max_range,
                                  bool discretize, bool thin_rays) noexcept {
  if (!sensor_origin_w.allFinite() || !(max_range > 0.0)) return 0;
  next_stamp();
  // Hits first, so that a voxel both hit and crossed in this scan counts as hit only. With
  // discretize, each newly hit voxel goes into the hit list (its stamp then says "hit, ray
  // taken"), so that the rays need no second pass over the points; only points beyond max range,
  // endpoints outside the grid and voxels that did not fit in the list need one.
  std::size_t listed = 0, per_point = 0;
  const bool thin = discretize && thin_rays;
  const std::size_t used = mark_hits(world_cloud, sensor_origin_w, max_range,
                                     discretize ? hit_list_.size() : 0, thin, listed, per_point);
  // Without per-point rays left (the usual discretized case) the point pass is skipped.
  trace_rays(world_cloud.points.data(),
             discretize && per_point == 0 ? 0 : world_cloud.points.size(), sensor_origin_w,
             max_range, discretize, listed, thin);
  return used;
}

std::size_t OccupancyGrid::insert_voxels(const std::uint32_t* const* lists,
                                         const std::size_t* sizes, int nlists,
                                         const pcl::PointCloud<pcl::PointXYZ>& per_point_cloud,
                                         const Eigen::Vector3d& sensor_origin_w, double max_range,
                                         bool thin_rays) noexcept {
  if (!sensor_origin_w.allFinite() || !(max_range > 0.0)) return 0;
  next_stamp();
  // The hit pass of insert() over the voxels (the first occurrence of each in the same order as
  // in the cloud, so the same hit list and thinning levels).
  std::size_t listed = 0, overflow = 0, used = 0;
  std::uint32_t recent[kRecentHits];
  std::fill(recent, recent + kRecentHits, std::numeric_limits<std::uint32_t>::max());
  for (int n = 0; n < nlists; ++n) {
    used += sizes[n];
    for (std::size_t e = 0; e < sizes[n]; ++e)
      mark_hit(lists[n][e], recent, hit_list_.size(), thin_rays, listed, overflow);
  }
  for (const pcl::PointXYZ& q : per_point_cloud.points)
    used += std::isfinite(q.x) && std::isfinite(q.y) && std::isfinite(q.z) ? 1 : 0;
  trace_rays(per_point_cloud.points.data(), per_point_cloud.points.size(), sensor_origin_w,
             max_range, true, listed, thin_rays);
  if (overflow > 0) {
    // Voxels beyond the hit list's capacity: one ray each to its centre, as insert()'s point
    // pass traces them (the misses do not depend on the order of the rays).
    const std::uint16_t hit = static_cast<std::uint16_t>(4u * insert_);
    for (int n = 0; n < nlists; ++n) {
      for (std::size_t e = 0; e < sizes[n]; ++e) {
        const std::size_t idx = lists[n][e];
        if (cells_[idx].stamp != hit) continue;
        cells_[idx].stamp = static_cast<std::uint16_t>(hit + 1u);
        trace<false>(sensor_origin_w, centre(idx));
      }
    }
  }
  return used;
}

void OccupancyGrid::trace_rays(const pcl::PointXYZ* points, std::size_t n,
                               const Eigen::Vector3d& sensor_origin_w, double max_range,
                               bool discretize, std::size_t listed, bool thin) noexcept {
  const std::uint32_t hit_stamp = 4u * insert_;
  const double max2 = max_range * max_range;
  // The rays, the points split in two halves traced in parallel (Helper): the misses of a
  // voxel are claimed by compare-exchange (miss()), so the map is the same as a serial insert.
  struct Rays {
    OccupancyGrid* grid;
    const pcl::PointXYZ* points;
    std::size_t n;
    Eigen::Vector3d origin;
    double max_range, max2;
    std::uint32_t hit_stamp;
    bool discretize;
    std::size_t listed;
    bool thin;
    bool atomic;  // the two parts may run concurrently
  };
  Rays rays{this,   points, n,    sensor_origin_w, max_range, max2, hit_stamp, discretize,
            listed, thin,   false};
  const bool large = rays.n + 8 * listed >= kParallelPoints;
  rays.atomic = large && g_parallel.load(std::memory_order_relaxed);
  const Helper::Job job = [](void* ctx, int part) {
    const Rays& r = *static_cast<const Rays*>(ctx);
    OccupancyGrid& g = *r.grid;
    auto ray = [&r, &g](const Eigen::Vector3d& a, const Eigen::Vector3d& b, double s0 = 0.0) {
      if (r.atomic) {
        g.trace<true>(a, b, s0);
      } else {
        g.trace<false>(a, b, s0);
      }
    };
    // The listed voxels' rays, to their centres (OctoMap's discretize).
    const std::size_t lmid = r.listed / 2;
    for (std::size_t l = part == 0 ? 0 : lmid, e = part == 0 ? lmid : r.listed; l < e; ++l) {
      const std::size_t idx = g.hit_list_[l];
      // Thinned: level-l rays start 2^-(l+1) of the way from the origin, top-level ones at it.
      const int level = r.thin ? g.hit_level_[l] : kThinLevels;
      ray(r.origin, g.centre(idx), level >= kThinLevels ? 0.0 : std::ldexp(1.0, -(level + 1)));
    }
    const std::size_t mid = r.n / 2;
    const pcl::PointXYZ* first = r.points + (part == 0 ? 0 : mid);
    const pcl::PointXYZ* last = r.points + (part == 0 ? mid : r.n);
    for (const pcl::PointXYZ* it = first; it != last; ++it) {
      const pcl::PointXYZ& q = *it;
      if (!(std::isfinite(q.x) && std::isfinite(q.y) && std::isfinite(q.z))) continue;
      const Eigen::Vector3d p(q.x, q.y, q.z);
      const Eigen::Vector3d d = p - r.origin;
      const double r2 = d.squaredNorm();
      if (r2 > r.max2) {
        ray(r.origin, r.origin + d * (r.max_range / std::sqrt(r2)));
        continue;
      }
      Eigen::Vector3i v;
      if (r.discretize && g.voxel_of(p, v)) {
        Cell& c = g.cells_[g.index(v.x(), v.y(), v.z())];
        // One ray per hit voxel: the part that moves its stamp from hit to hit-and-traced traces.
        std::uint16_t expected = static_cast<std::uint16_t>(r.hit_stamp);
        if (__atomic_load_n(&c.stamp, __ATOMIC_RELAXED) != expected ||
            !__atomic_compare_exchange_n(&c.stamp, &expected,
                                         static_cast<std::uint16_t>(r.hit_stamp + 1u), false,
                                         __ATOMIC_RELAXED, __ATOMIC_RELAXED))
          continue;  // this voxel's ray is traced already
        ray(r.origin, g.centre(v.x(), v.y(), v.z()));
      } else {
        ray(r.origin, p);
      }
    }
  };
  run_parts(job, &rays, large);
}

// ---- DistanceField -----------------------------------------------------------------------------

DistanceField::DistanceField(const OccupancyGrid& grid)
    : res_(grid.resolution()),
      inv_res_(1.0 / grid.resolution()),
      kmin_(grid.key_offset()),
      dims_(grid.dims()) {
  d2_.assign(grid.size(), kInf);
  gx_.assign(grid.size(), kInf);
  gy_.assign(grid.size(), kInf);
  occ_.assign(grid.size(), 0);
  const std::size_t nx = static_cast<std::size_t>(dims_.x());
  ymask_.assign(nx * static_cast<std::size_t>(dims_.z()), 0);
  zmask_.assign(nx * static_cast<std::size_t>(dims_.y()), 0);
  ylo_.assign(static_cast<std::size_t>(dims_.z()), std::numeric_limits<int>::max());
  yhi_.assign(static_cast<std::size_t>(dims_.z()), -1);
  zlo_.assign(static_cast<std::size_t>(dims_.y()), std::numeric_limits<int>::max());
  zhi_.assign(static_cast<std::size_t>(dims_.y()), -1);
  const std::size_t n = static_cast<std::size_t>(std::max({dims_.x(), dims_.y(), dims_.z()}));
  const std::size_t nyz = static_cast<std::size_t>(std::max(dims_.y(), dims_.z()));
  for (Scratch& s : scratch_) {
    s.d.assign(n, 0.0f);
    s.v.assign(n, 0);
    s.fv.assign(n, 0);
    s.zn.assign(n, 0);
    s.zd.assign(n, 0);
    s.block.assign(nx * nyz, 0.0f);
  }
  Helper::get();  // start the helper thread now: update() must not allocate
}

namespace {

// Felzenszwalb & Huttenlocher's 1D squared distance transform of f[0, n) into d[0, n):
// d(q) = min_p (q - p)^2 + f(p), as the lower envelope of the parabolas rooted at the finite
// samples (+inf samples have no parabola; all-inf lines stay +inf). The inputs are squared
// distances of lattice points, integers < 2^24 (exact in float), so the envelope is built in
// integer arithmetic: the intersection of parabolas p < q, s = (f(q) + q^2 - f(p) - p^2) /
// (2 (q - p)), is kept as numerator and denominator and compared by cross-multiplication (exact,
// no division). v, fv (n), zn, zd (n) are work space: parabola roots, their f, and the left
// boundaries of their envelope segments (segment 0 starts at -inf).
void edt_1d(const float* f, float* d, int n, int* v, int* fv, std::int64_t* zn,
            std::int64_t* zd) noexcept {
  int k = -1;
  for (int q = 0; q < n; ++q) {
    if (f[q] == kInf) continue;
    const int fq = static_cast<int>(f[q]);
    if (k < 0) {
      k = 0;
      v[0] = q;
      fv[0] = fq;
      continue;
    }
    const std::int64_t hq = static_cast<std::int64_t>(fq) + static_cast<std::int64_t>(q) * q;
    std::int64_t num, den;
    for (;;) {
      const int p = v[k];
      num = hq - (static_cast<std::int64_t>(fv[k]) + static_cast<std::int64_t>(p) * p);
      den = 2 * static_cast<std::int64_t>(q - p);
      // s <= z[k] (never for k = 0, whose segment starts at -inf): parabola k is hidden.
      if (k > 0 && num * zd[k] <= zn[k] * den) {
        --k;
      } else {
        break;
      }
    }
    ++k;
    v[k] = q;
    fv[k] = fq;
    zn[k] = num;
    zd[k] = den;
  }
  if (k < 0) {
    std::fill(d, d + n, kInf);
    return;
  }
  const int last = k;
  k = 0;
  for (int q = 0; q < n; ++q) {
    while (k < last && zn[k + 1] < static_cast<std::int64_t>(q) * zd[k + 1]) ++k;  // z[k+1] < q
    const int dq = q - v[k];
    d[q] = static_cast<float>(dq * dq + fv[k]);
  }
}

}  // namespace

// The y and z lines are strided in memory (a z line touches one cache line per plane): gather a
// slab of them row by row (contiguous reads) into a transposed block, transform each line there,
// scatter back row by row.
void DistanceField::slab(const float* in, float* out, std::size_t row_stride, int nrows,
                         Scratch& s) noexcept {
  const std::size_t xlen = static_cast<std::size_t>(hi_.x() - lo_.x());
  const std::size_t m = static_cast<std::size_t>(nrows);
  float* t = s.block.data();
  bool any = false;
  for (std::size_t r = 0; r < m; ++r) {
    const float* row = in + r * row_stride;
    for (std::size_t i = 0; i < xlen; ++i) {
      t[i * m + r] = row[i];
      any |= row[i] != kInf;
    }
  }
  if (!any) {  // every line +inf: so is the output
    for (std::size_t r = 0; r < m; ++r)
      std::fill(out + r * row_stride, out + r * row_stride + xlen, kInf);
    return;
  }
  for (std::size_t i = 0; i < xlen; ++i) {
    float* line = t + i * m;
    edt_1d(line, s.d.data(), nrows, s.v.data(), s.fv.data(), s.zn.data(), s.zd.data());
    std::copy(s.d.data(), s.d.data() + m, line);
  }
  for (std::size_t r = 0; r < m; ++r) {
    float* row = out + r * row_stride;
    for (std::size_t i = 0; i < xlen; ++i) row[i] = t[i * m + r];
  }
}

// On a binary image the 1D transform is the squared distance to the nearest occupied sample: two
// sweeps over the window's part of the row.
void DistanceField::x_row(int j, int k, float* out) const noexcept {
  const std::size_t nx = static_cast<std::size_t>(dims_.x());
  const std::size_t ny = static_cast<std::size_t>(dims_.y());
  const std::size_t x0 = static_cast<std::size_t>(lo_.x()), x1 = static_cast<std::size_t>(hi_.x());
  const std::uint8_t* o =
      occ_.data() + (static_cast<std::size_t>(j) + ny * static_cast<std::size_t>(k)) * nx;
  if (x1 > x0 && std::memchr(o + x0, 1, x1 - x0) == nullptr) {  // nothing occupied: all +inf
    std::fill(out + x0, out + x1, kInf);
    return;
  }
  float last = -kInf;
  for (std::size_t i = x0; i < x1; ++i) {
    if (o[i]) last = static_cast<float>(i);
    out[i] = static_cast<float>(i) - last;  // +inf before the first occupied sample
  }
  float next = kInf;
  for (std::size_t i = x1; i-- > x0;) {
    if (o[i]) next = static_cast<float>(i);
    const float m = std::min(out[i], next - static_cast<float>(i));
    out[i] = m * m;
  }
}

void DistanceField::xy_planes(int k0, int k1, bool with_x, Scratch& s) noexcept {
  const std::size_t nx = static_cast<std::size_t>(dims_.x());
  const std::size_t ny = static_cast<std::size_t>(dims_.y());
  for (int k = k0; k < k1; ++k) {
    const std::size_t plane0 =
        nx * (static_cast<std::size_t>(lo_.y()) + ny * static_cast<std::size_t>(k));
    if (with_x) {
      for (int j = lo_.y(); j < hi_.y(); ++j)
        x_row(j, k,
              gx_.data() + nx * (static_cast<std::size_t>(j) + ny * static_cast<std::size_t>(k)));
    }
    const std::size_t first = static_cast<std::size_t>(lo_.x()) + plane0;
    slab(gx_.data() + first, gy_.data() + first, nx, hi_.y() - lo_.y(), s);
  }
}

void DistanceField::z_rows(int j0, int j1, Scratch& s) noexcept {
  const std::size_t nx = static_cast<std::size_t>(dims_.x());
  const std::size_t plane = nx * static_cast<std::size_t>(dims_.y());
  for (int j = j0; j < j1; ++j) {
    const std::size_t first = static_cast<std::size_t>(lo_.x()) + nx * static_cast<std::size_t>(j) +
                              plane * static_cast<std::size_t>(lo_.z());
    slab(gy_.data() + first, d2_.data() + first, plane, hi_.z() - lo_.z(), s);
  }
}

std::size_t DistanceField::y_plane_masked(int k, int i0, int i1, Scratch& s) noexcept {
  const std::size_t nx = static_cast<std::size_t>(dims_.x());
  const std::size_t ny = static_cast<std::size_t>(dims_.y());
  const std::size_t m = static_cast<std::size_t>(hi_.y() - lo_.y());
  const std::size_t w = static_cast<std::size_t>(i1 - i0 + 1);
  const std::size_t base = static_cast<std::size_t>(i0) + nx * (static_cast<std::size_t>(lo_.y()) +
                                                                ny * static_cast<std::size_t>(k));
  std::uint8_t* mask =
      ymask_.data() + nx * static_cast<std::size_t>(k) + static_cast<std::size_t>(i0);
  float* t = s.block.data();
  for (std::size_t r = 0; r < m; ++r) {
    const float* row = gx_.data() + base + r * nx;
    for (std::size_t i = 0; i < w; ++i) t[i * m + r] = row[i];
  }
  std::size_t lines = 0;
  for (std::size_t i = 0; i < w; ++i) {
    if (!mask[i]) continue;
    mask[i] = 0;
    ++lines;
    edt_1d(t + i * m, s.d.data(), static_cast<int>(m), s.v.data(), s.fv.data(), s.zn.data(),
           s.zd.data());
    const int ia = i0 + static_cast<int>(i);
    float* out = gy_.data() + base + i;
    for (std::size_t r = 0; r < m; ++r) {
      if (out[r * nx] == s.d[r]) continue;
      out[r * nx] = s.d[r];
      const int j = lo_.y() + static_cast<int>(r);
      zmask_[static_cast<std::size_t>(ia) + nx * static_cast<std::size_t>(j)] = 1;
      zlo_[static_cast<std::size_t>(j)] = std::min(zlo_[static_cast<std::size_t>(j)], ia);
      zhi_[static_cast<std::size_t>(j)] = std::max(zhi_[static_cast<std::size_t>(j)], ia);
    }
  }
  return lines;
}

std::size_t DistanceField::z_row_masked(int j, int i0, int i1, Scratch& s) noexcept {
  const std::size_t nx = static_cast<std::size_t>(dims_.x());
  const std::size_t plane = nx * static_cast<std::size_t>(dims_.y());
  const std::size_t m = static_cast<std::size_t>(hi_.z() - lo_.z());
  const std::size_t w = static_cast<std::size_t>(i1 - i0 + 1);
  const std::size_t base = static_cast<std::size_t>(i0) + nx * static_cast<std::size_t>(j) +
                           plane * static_cast<std::size_t>(lo_.z());
  std::uint8_t* mask =
      zmask_.data() + nx * static_cast<std::size_t>(j) + static_cast<std::size_t>(i0);
  float* t = s.block.data();
  for (std::size_t r = 0; r < m; ++r) {
    const float* row = gy_.data() + base + r * plane;
    for (std::size_t i = 0; i < w; ++i) t[i * m + r] = row[i];
  }
  std::size_t lines = 0;
  for (std::size_t i = 0; i < w; ++i) {
    if (!mask[i]) continue;
    mask[i] = 0;
    ++lines;
    edt_1d(t + i * m, s.d.data(), static_cast<int>(m), s.v.data(), s.fv.data(), s.zn.data(),
           s.zd.data());
    float* out = d2_.data() + base + i;
    for (std::size_t r = 0; r < m; ++r) out[r * plane] = s.d[r];
  }
  return lines;
}

void DistanceField::full_passes(bool with_x, bool with_y) noexcept {
  // x and y passes plane by plane (a plane's y lines need only its own x lines), then z passes
  // row by row; each split in two halves for the two threads (disjoint voxels, same arithmetic as
  // a serial pass, so the field does not depend on the split).
  const Eigen::Vector3i n = hi_ - lo_;
  const std::size_t voxels = static_cast<std::size_t>(n.x()) * static_cast<std::size_t>(n.y()) *
                             static_cast<std::size_t>(n.z());
  const bool large = voxels >= 32768;
  if (with_y) {
    if (with_x) {
      const Helper::Job xy = [](void* ctx, int part) {
        DistanceField& f = *static_cast<DistanceField*>(ctx);
        const int mid = (f.lo_.z() + f.hi_.z()) / 2;
        f.xy_planes(part == 0 ? f.lo_.z() : mid, part == 0 ? mid : f.hi_.z(), true,
                    f.scratch_[part]);
      };
      run_parts(xy, this, large);
      lines_ += static_cast<std::size_t>(n.y()) * static_cast<std::size_t>(n.z());
    } else {
      const Helper::Job y = [](void* ctx, int part) {
        DistanceField& f = *static_cast<DistanceField*>(ctx);
        const int mid = (f.lo_.z() + f.hi_.z()) / 2;
        f.xy_planes(part == 0 ? f.lo_.z() : mid, part == 0 ? mid : f.hi_.z(), false,
                    f.scratch_[part]);
      };
      run_parts(y, this, large);
    }
    lines_ += static_cast<std::size_t>(n.x()) * static_cast<std::size_t>(n.z());
  }
  const Helper::Job z = [](void* ctx, int part) {
    DistanceField& f = *static_cast<DistanceField*>(ctx);
    const int mid = (f.lo_.y() + f.hi_.y()) / 2;
    f.z_rows(part == 0 ? f.lo_.y() : mid, part == 0 ? mid : f.hi_.y(), f.scratch_[part]);
  };
  run_parts(z, this, large);
  lines_ += static_cast<std::size_t>(n.x()) * static_cast<std::size_t>(n.y());
}

bool DistanceField::update(const OccupancyGrid& grid) noexcept {
  return update(grid, Eigen::AlignedBox3d());
}

bool DistanceField::update(const OccupancyGrid& grid, const Eigen::AlignedBox3d& window) noexcept {
  if (grid.dims() != dims_ || grid.size() != d2_.size()) return false;
  const std::size_t nx = static_cast<std::size_t>(dims_.x());
  const std::size_t ny = static_cast<std::size_t>(dims_.y());
  lines_ = 0;
  // The voxel window [lo, hi) (the whole grid for an empty box).
  Eigen::Vector3i lo = Eigen::Vector3i::Zero(), hi = dims_;
  if (!window.isEmpty()) {
    for (int a = 0; a < 3; ++a) {
      const double l = std::floor(window.min()[a] * inv_res_) - kmin_[a];
      const double h = std::floor(window.max()[a] * inv_res_) - kmin_[a] + 1.0;
      lo[a] = static_cast<int>(std::clamp(l, 0.0, static_cast<double>(dims_[a])));
      hi[a] = static_cast<int>(std::clamp(h, 0.0, static_cast<double>(dims_[a])));
    }
  }
  const bool moved = !computed_ || lo != lo_ || hi != hi_;
  if (moved && computed_) {
    // Forget the previous window: outside the window the field holds nothing.
    for (int k = lo_.z(); k < hi_.z(); ++k)
      for (int j = lo_.y(); j < hi_.y(); ++j) {
        const std::size_t row =
            nx * (static_cast<std::size_t>(j) + ny * static_cast<std::size_t>(k));
        std::fill(
            occ_.begin() + static_cast<std::ptrdiff_t>(row + static_cast<std::size_t>(lo_.x())),
            occ_.begin() + static_cast<std::ptrdiff_t>(row + static_cast<std::size_t>(hi_.x())), 0);
        std::fill(
            d2_.begin() + static_cast<std::ptrdiff_t>(row + static_cast<std::size_t>(lo_.x())),
            d2_.begin() + static_cast<std::ptrdiff_t>(row + static_cast<std::size_t>(hi_.x())),
            kInf);
      }
  }
  computed_ = true;
  lo_ = lo;
  hi_ = hi;
  const bool empty_window = (hi.array() <= lo.array()).any();
  // Incremental: same window, the stored passes valid. Then the x pass of each row whose
  // occupancy changed is recomputed right away and its changed outputs marked for the y pass.
  const bool incremental = incremental_ && stages_valid_ && !moved && !empty_window;
  // Snapshot of the occupancy inside the window.
  occupied_count_ = 0;
  bool changed = moved;
  std::size_t ycols = 0;  // marked (i, k) columns for the y pass
  float* const xrow = scratch_[0].d.data();
  for (int k = lo.z(); k < hi.z(); ++k)
    for (int j = lo.y(); j < hi.y(); ++j) {
      const std::size_t row = nx * (static_cast<std::size_t>(j) + ny * static_cast<std::size_t>(k));
      bool row_changed = false;
      for (std::size_t i = row + static_cast<std::size_t>(lo.x());
           i < row + static_cast<std::size_t>(hi.x()); ++i) {
        const std::uint8_t o = grid.occupied(i) ? 1 : 0;
        row_changed |= occ_[i] != o;
        occ_[i] = o;
        occupied_count_ += o;
      }
      changed |= row_changed;
      if (!incremental || !row_changed) continue;
      x_row(j, k, xrow);
      ++lines_;
      float* gx = gx_.data() + row;
      const std::size_t kk = static_cast<std::size_t>(k);
      for (int i = lo.x(); i < hi.x(); ++i) {
        if (gx[i] == xrow[i]) continue;
        gx[i] = xrow[i];
        std::uint8_t& m = ymask_[static_cast<std::size_t>(i) + nx * kk];
        ycols += m ? 0 : 1;
        m = 1;
        ylo_[kk] = std::min(ylo_[kk], i);
        yhi_[kk] = std::max(yhi_[kk], i);
      }
    }
  // Same occupied set and window as at the last update (a static scene seen again): unchanged.
  if (!changed) return true;
  ++recomputations_;
  if (occupied_count_ == 0 || empty_window) {
    for (int k = lo.z(); k < hi.z(); ++k)
      for (int j = lo.y(); j < hi.y(); ++j) {
        const std::size_t row =
            nx * (static_cast<std::size_t>(j) + ny * static_cast<std::size_t>(k));
        std::fill(d2_.begin() + static_cast<std::ptrdiff_t>(row + static_cast<std::size_t>(lo.x())),
                  d2_.begin() + static_cast<std::ptrdiff_t>(row + static_cast<std::size_t>(hi.x())),
                  kInf);
      }
    std::fill(ymask_.begin(), ymask_.end(), 0);
    std::fill(ylo_.begin(), ylo_.end(), std::numeric_limits<int>::max());
    std::fill(yhi_.begin(), yhi_.end(), -1);
    stages_valid_ = false;  // gx_ and gy_ were not kept: the next change recomputes everything
    return true;
  }
  if (!incremental) {
    full_passes(true, true);
    stages_valid_ = true;
    return true;
  }
  const std::size_t wx = static_cast<std::size_t>(hi.x() - lo.x());
  // Many columns affected: the y and z passes in full (two threads) cost less than line by line.
  if (4 * ycols > wx * static_cast<std::size_t>(hi.z() - lo.z())) {
    std::fill(ymask_.begin(), ymask_.end(), 0);
    std::fill(ylo_.begin(), ylo_.end(), std::numeric_limits<int>::max());
    std::fill(yhi_.begin(), yhi_.end(), -1);
    full_passes(false, true);
    return true;
  }
  Scratch& s = scratch_[0];
  for (int k = lo.z(); k < hi.z(); ++k) {
    const std::size_t kk = static_cast<std::size_t>(k);
    if (yhi_[kk] < 0) continue;
    lines_ += y_plane_masked(k, ylo_[kk], yhi_[kk], s);
    ylo_[kk] = std::numeric_limits<int>::max();
    yhi_[kk] = -1;
  }
  std::size_t zcols = 0;
  for (int j = lo.y(); j < hi.y(); ++j) {
    const std::size_t jj = static_cast<std::size_t>(j);
    if (zhi_[jj] < 0) continue;
    const std::uint8_t* m = zmask_.data() + nx * jj;
    for (int i = zlo_[jj]; i <= zhi_[jj]; ++i) zcols += m[i];
  }
  const bool full_z = 4 * zcols > wx * static_cast<std::size_t>(hi.y() - lo.y());
  for (int j = lo.y(); j < hi.y(); ++j) {
    const std::size_t jj = static_cast<std::size_t>(j);
    if (zhi_[jj] < 0) continue;
    if (full_z) {
      std::fill(zmask_.begin() + static_cast<std::ptrdiff_t>(nx * jj),
                zmask_.begin() + static_cast<std::ptrdiff_t>(nx * (jj + 1)), 0);
    } else {
      lines_ += z_row_masked(j, zlo_[jj], zhi_[jj], s);
    }
    zlo_[jj] = std::numeric_limits<int>::max();
    zhi_[jj] = -1;
  }
  if (full_z) full_passes(false, false);
  return true;
}

double DistanceField::distance(std::size_t idx) const noexcept {
  const float d2 = d2_[idx];
  return d2 == kInf ? std::numeric_limits<double>::infinity()
                    : res_ * std::sqrt(static_cast<double>(d2));
}

double DistanceField::distance(const Eigen::Vector3d& p_w) const noexcept {
  std::size_t idx = 0, mul = 1;
  for (int a = 0; a < 3; ++a) {
    const double f = std::floor(p_w[a] * inv_res_) - kmin_[a];
    if (!(f >= 0.0 && f < dims_[a])) return std::numeric_limits<double>::infinity();
    idx += static_cast<std::size_t>(f) * mul;
    mul *= static_cast<std::size_t>(dims_[a]);
  }
  return distance(idx);
}

double DistanceField::nearest_in_cone(const Eigen::Vector3d& origin_w, const Eigen::Vector3d& dir_w,
                                      double half_angle, double max_range,
                                      double margin) const noexcept {
  constexpr double inf = std::numeric_limits<double>::infinity();
  const double len = dir_w.norm();
  if (!origin_w.allFinite() || !(len > 0.0) || !std::isfinite(len) || !(max_range > 0.0) ||
      !std::isfinite(max_range) || !(half_angle >= 0.0 && half_angle < 0.5 * M_PI) ||
      !(margin >= 0.0 && std::isfinite(margin)) || occupied_count_ == 0)
    return inf;
  // Early exit: every occupied centre c satisfies |c - o| >= D(apex voxel) - half diagonal.
  const double half_diag = half_voxel_diagonal();
  const double d_apex = distance(origin_w);
  if (std::isfinite(d_apex) && d_apex - half_diag > max_range) return inf;
  const Eigen::Vector3d u = dir_w / len;
  const double cos_h = std::cos(half_angle), sin_h = std::sin(half_angle);
  // Bounding box of the cone truncated at axial depth max_range (contains the spherical sector).
  const Eigen::Vector3d base = origin_w + max_range * u;
  const double r = max_range * std::tan(half_angle);
  int lo[3], hi[3];
  for (int a = 0; a < 3; ++a) {
    const double e = r * std::sqrt(std::max(0.0, 1.0 - u[a] * u[a]));
    double bmin = std::min(origin_w[a], base[a] - e) - margin;
    double bmax = std::max(origin_w[a], base[a] + e) + margin;
    bmin = std::max(bmin, origin_w[a] - max_range);
    bmax = std::min(bmax, origin_w[a] + max_range);
    // Voxel i's centre is (kmin + i + 0.5) res.
    lo[a] = std::max(0, static_cast<int>(std::ceil(bmin * inv_res_ - kmin_[a] - 0.5)));
    hi[a] = std::min(dims_[a] - 1, static_cast<int>(std::floor(bmax * inv_res_ - kmin_[a] - 0.5)));
    if (lo[a] > hi[a]) return inf;
  }
  double best2 = max_range * max_range;
  bool found = false;
  const std::size_t nx = static_cast<std::size_t>(dims_.x());
  const std::size_t ny = static_cast<std::size_t>(dims_.y());
  const Eigen::Vector3d c0 = (kmin_.cast<double>() + Eigen::Vector3d::Constant(0.5)) * res_;
  for (int k = lo[2]; k <= hi[2]; ++k) {
    const double vz = c0.z() + k * res_ - origin_w.z();
    for (int j = lo[1]; j <= hi[1]; ++j) {
      const double vy = c0.y() + j * res_ - origin_w.y();
      const std::size_t row = nx * (static_cast<std::size_t>(j) + ny * static_cast<std::size_t>(k));
      const std::uint8_t* occ = occ_.data() + row;
      for (int i = lo[0]; i <= hi[0]; ++i) {
        if (!occ[i]) continue;
        const double vx = c0.x() + i * res_ - origin_w.x();
        const double dist2 = vx * vx + vy * vy + vz * vz;
        if (dist2 > best2) continue;
        const double axial = vx * u.x() + vy * u.y() + vz * u.z();
        if (margin == 0.0) {
          // Inside the cone: axial >= cos(half) |v| (the apex itself counts, at distance 0).
          if (axial < 0.0 || axial * axial < cos_h * cos_h * dist2) continue;
        } else {
          // Distance to the cone: |v| sin(angle - half) = radial cos(half) - axial sin(half) in
          // front of the apex's normal cone, |v| behind it (axial cos + radial sin <= 0).
          const double radial = std::sqrt(std::max(0.0, dist2 - axial * axial));
          const double front = axial * cos_h + radial * sin_h;
          const double to_cone = front > 0.0 ? radial * cos_h - axial * sin_h : std::sqrt(dist2);
          if (to_cone > margin) continue;
        }
        best2 = dist2;
        found = true;
      }
    }
  }
  return found ? std::sqrt(best2) : inf;
}

// ---- .bt export --------------------------------------------------------------------------------

std::size_t write_bt(const OccupancyGrid& grid, const std::string& path) {
  octomap::OcTree tree(grid.resolution());
  const OccupancyParams& p = grid.params();
  tree.setProbHit(p.prob_hit);
  tree.setProbMiss(p.prob_miss);
  tree.setClampingThresMin(p.clamp_min);
  tree.setClampingThresMax(p.clamp_max);
  tree.setOccupancyThres(p.occupancy_threshold);
  const Eigen::Vector3i& d = grid.dims();
  const Eigen::Vector3i& off = grid.key_offset();
  std::size_t written = 0;
  for (int k = 0; k < d.z(); ++k) {
    for (int j = 0; j < d.y(); ++j) {
      for (int i = 0; i < d.x(); ++i) {
        const std::size_t idx = grid.index(i, j, k);
        if (grid.state(idx) == VoxelState::kUnknown) continue;
        const octomap::OcTreeKey key(static_cast<octomap::key_type>(i + off.x() + 32768),
                                     static_cast<octomap::key_type>(j + off.y() + 32768),
                                     static_cast<octomap::key_type>(k + off.z() + 32768));
        tree.setNodeValue(key, grid.log_odds(idx), /*lazy_eval=*/true);
        ++written;
      }
    }
  }
  tree.updateInnerOccupancy();
  if (!tree.writeBinary(path))
    throw ConfigError(SourceLoc{path, 0, 0}, "cannot write the OctoMap .bt file " + path);
  return written;
}

}  // namespace skinaid::perception
