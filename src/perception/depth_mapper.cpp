#include "skinaid/perception/depth_mapper.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace skinaid::perception {

Diagnostics MapperParams::validate() const {
  Diagnostics d = occupancy.validate();
  const SourceLoc at{"depth mapper", 0, 0};
  if (!(std::isfinite(leaf) && leaf >= 0.0))
    d.add(at, "leaf must be >= 0 m, got " + std::to_string(leaf));
  if (!(std::isfinite(window) && window >= 0.0))
    d.add(at, "window must be >= 0 m, got " + std::to_string(window));
  if (stride < 1) d.add(at, "stride must be >= 1, got " + std::to_string(stride));
  if (!(std::isfinite(padding) && padding >= 0.0))
    d.add(at, "padding must be >= 0 m, got " + std::to_string(padding));
  return d;
}

DepthMapper::DepthMapper(const DepthCameraModel& camera, const model::Model& model,
                         const Eigen::AlignedBox3d& box_w, const MapperParams& params)
    : camera_(camera),
      params_(params),
      robot_(model),
      grid_(box_w, params.occupancy),
      field_(grid_) {
  camera.validate().throw_if_any("invalid camera model '" + camera.name + "'");
  params.validate().throw_if_any("invalid depth mapper parameters");
  crop_.min = box_w.min().cast<float>();
  crop_.max = box_w.max().cast<float>();
  const Intrinsics& k = camera.intrinsics;
  const int s = params.stride;
  organised_.resize(static_cast<std::uint32_t>((k.width + s - 1) / s),
                    static_cast<std::uint32_t>((k.height + s - 1) / s));
  organised_.is_dense = false;
  cropped_.points.reserve(organised_.size());
  upper_.points.reserve(organised_.size());
  direct_ = params.leaf == 0.0 && params.discretize && params.direct_hits;
  if (direct_)
    for (auto& v : voxels_) v.assign(organised_.size(), 0u);
  ray_x_.resize(static_cast<std::size_t>(k.width));
  ray_y_.resize(static_cast<std::size_t>(k.height));
  for (int u = 0; u < k.width; ++u)
    ray_x_[static_cast<std::size_t>(u)] = camera.pixel_ray(u, 0).x();
  for (int v = 0; v < k.height; ++v)
    ray_y_[static_cast<std::size_t>(v)] = camera.pixel_ray(0, v).y();
  row_lo_.assign(static_cast<std::size_t>(k.height), 0);
  row_hi_.assign(static_cast<std::size_t>(k.height), -1);
}

void DepthMapper::robot_rows(const Eigen::Isometry3d& wMc) noexcept {
  // The image rectangle of each primitive's bounding sphere grown by the padding (every point the
  // self-filter can remove lies in one: RobotGeometry::closer_than tests only points inside these
  // spheres), as one column interval per image row. For a point (x, z) of the camera-frame box
  // [c - r, c + r] with z > 0, x / z is extreme at the box's corners.
  const Intrinsics& k = camera_.intrinsics;
  std::fill(row_lo_.begin(), row_lo_.end(), k.width);
  std::fill(row_hi_.begin(), row_hi_.end(), -1);
  if (!robot_.posed() || robot_.size() == 0) return;
  const Eigen::Isometry3d cMw = wMc.inverse(Eigen::Isometry);
  for (const RobotGeometry::Primitive& g : robot_.primitives()) {
    const Eigen::Vector3d c = cMw * g.centre_w;
    const double r = (g.bound + params_.padding) * (1.0 + 1e-9) + 1e-9;
    int u0 = 0, u1 = k.width - 1, v0 = 0, v1 = k.height - 1;
    if (c.z() - r > 1e-6) {
      const double zn = c.z() - r, zf = c.z() + r;
      const double xlo = std::min((c.x() - r) / zn, (c.x() - r) / zf);
      const double xhi = std::max((c.x() + r) / zn, (c.x() + r) / zf);
      const double ylo = std::min((c.y() - r) / zn, (c.y() - r) / zf);
      const double yhi = std::max((c.y() + r) / zn, (c.y() + r) / zf);
      // One pixel of margin for rounding; clamped before the conversion to int.
      auto clamp_px = [](double x, int n) {
        return static_cast<int>(std::min(std::max(x, -1.0), static_cast<double>(n)));
      };
      u0 = std::max(0, clamp_px(std::floor(k.fx * xlo + k.cx) - 1.0, k.width));
      u1 = std::min(k.width - 1, clamp_px(std::ceil(k.fx * xhi + k.cx) + 1.0, k.width));
      v0 = std::max(0, clamp_px(std::floor(k.fy * ylo + k.cy) - 1.0, k.height));
      v1 = std::min(k.height - 1, clamp_px(std::ceil(k.fy * yhi + k.cy) + 1.0, k.height));
    }
    for (int v = v0; v <= v1; ++v) {
      row_lo_[static_cast<std::size_t>(v)] = std::min(row_lo_[static_cast<std::size_t>(v)], u0);
      row_hi_[static_cast<std::size_t>(v)] = std::max(row_hi_[static_cast<std::size_t>(v)], u1);
    }
  }
}

std::size_t DepthMapper::front_end(const DepthImage& depth, const Eigen::Isometry3d& wMc) noexcept {
  // Back-projection, self-filter, crop box and exclusion box in one pass over the image, the
  // same arithmetic as depth_to_cloud(_strided), SelfFilter::filter, crop_box and the exclusion
  // test in sequence (tested point for point), without the intermediate clouds. The image rows
  // are split in two halves, on two threads when allowed (run_parts); the second half's points
  // are appended after the first's, so the cloud is the same either way.
  robot_rows(wMc);
  cropped_.points.clear();  // keeps the capacity reserved at construction (a full image)
  upper_.points.clear();
  const int rows = (camera_.intrinsics.height + params_.stride - 1) / params_.stride;
  struct Part {
    DepthMapper* self;
    const DepthImage* depth;
    const Eigen::Isometry3d* wMc;
    int row_split;  // first organised row of part 1
    std::size_t valid[2], removed[2], excluded[2], kept[2];
  };
  Part part{this, &depth, &wMc, rows / 2, {0, 0}, {0, 0}, {0, 0}, {0, 0}};
  const ParallelJob job = [](void* ctx, int which) {
    Part& pt = *static_cast<Part*>(ctx);
    DepthMapper& m = *pt.self;
    const Intrinsics& k = m.camera_.intrinsics;
    const int s = m.params_.stride;
    constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
    const float x0 = m.crop_.min.x(), y0 = m.crop_.min.y(), z0 = m.crop_.min.z();
    const float x1 = m.crop_.max.x(), y1 = m.crop_.max.y(), z1 = m.crop_.max.z();
    const bool exclude = !m.exclusion_.isEmpty();
    const double padding = m.params_.padding;
    const Eigen::Isometry3d& cam_pose = *pt.wMc;
    const float* data = pt.depth->data.data();
    auto& out = which == 0 ? m.cropped_.points : m.upper_.points;
    const std::size_t cols = m.organised_.width;
    const int r0 = which == 0 ? 0 : pt.row_split;
    const int r1 = which == 0 ? pt.row_split : static_cast<int>(m.organised_.height);
    std::size_t valid = 0, removed = 0, excluded = 0, kept = 0;
    // Direct hits: the voxel of each kept point (OccupancyGrid::hit_voxel), repeats of the
    // voxels listed last dropped by a small direct-mapped table (the grid's hit pass skips
    // repeats anyway, so only the order of first occurrences matters, and it is kept).
    const bool direct = m.direct_;
    const OccupancyGrid& grid = m.grid_;
    const Eigen::Vector3d origin = cam_pose.translation();
    const double max2 = m.camera_.max_range * m.camera_.max_range;
    std::uint32_t* voxels = m.voxels_[which].data();
    std::size_t nvox = 0;
    constexpr std::size_t kRecent = 256;
    std::uint32_t recent[kRecent];
    std::fill(recent, recent + kRecent, OccupancyGrid::kNoVoxel);
    for (int r = r0; r < r1; ++r) {
      const int v = r * s;
      const std::size_t row = static_cast<std::size_t>(v) * static_cast<std::size_t>(k.width);
      const double ry = m.ray_y_[static_cast<std::size_t>(v)];
      const int rlo = m.row_lo_[static_cast<std::size_t>(v)],
                rhi = m.row_hi_[static_cast<std::size_t>(v)];
      pcl::PointXYZ* org = m.organised_.points.data() + static_cast<std::size_t>(r) * cols;
      for (int u = 0; u < k.width; u += s, ++org) {
        const float z = data[row + static_cast<std::size_t>(u)];
        pcl::PointXYZ& p = *org;
        if (!std::isfinite(z)) {
          p.x = p.y = p.z = kNaN;
          continue;
        }
        ++valid;
        const double zd = static_cast<double>(z);
        const Eigen::Vector3d q =
            cam_pose * Eigen::Vector3d(zd * m.ray_x_[static_cast<std::size_t>(u)], zd * ry, zd);
        p.x = static_cast<float>(q.x());
        p.y = static_cast<float>(q.y());
        p.z = static_cast<float>(q.z());
        if (u >= rlo && u <= rhi && m.robot_.closer_than(Eigen::Vector3d(p.x, p.y, p.z), padding)) {
          p.x = p.y = p.z = kNaN;
          ++removed;
          continue;
        }
        if (!(p.x >= x0 && p.x <= x1 && p.y >= y0 && p.y <= y1 && p.z >= z0 && p.z <= z1)) continue;
        if (exclude && m.exclusion_.contains(Eigen::Vector3d(p.x, p.y, p.z))) {
          ++excluded;
          continue;
        }
        ++kept;
        if (direct) {
          const std::uint32_t idx = grid.hit_voxel(p.x, p.y, p.z, origin, max2);
          if (idx != OccupancyGrid::kNoVoxel) {
            std::uint32_t& seen = recent[idx % kRecent];
            if (seen != idx) {
              seen = idx;
              voxels[nvox++] = idx;  // within the size allocated at construction
            }
            continue;
          }
        }
        out.push_back(p);  // within the capacity reserved at construction
      }
    }
    pt.valid[which] = valid;
    pt.removed[which] = removed;
    pt.excluded[which] = excluded;
    pt.kept[which] = kept;
    m.voxel_count_[which] = nvox;
  };
  run_parts(job, &part, true);
  cropped_.points.insert(cropped_.points.end(), upper_.points.begin(), upper_.points.end());
  cropped_.width = static_cast<std::uint32_t>(cropped_.points.size());
  cropped_.height = 1;
  cropped_.is_dense = true;
  stats_.self_removed = part.removed[0] + part.removed[1];
  stats_.excluded = part.excluded[0] + part.excluded[1];
  inserted_ = part.kept[0] + part.kept[1];
  return part.valid[0] + part.valid[1];
}

Status DepthMapper::process(const DepthImage& depth, const Eigen::Isometry3d& wMc,
                            const model::Data& data, const Eigen::Isometry3d& wMb) {
  if (depth.width != camera_.intrinsics.width || depth.height != camera_.intrinsics.height ||
      depth.data.size() !=
          static_cast<std::size_t>(depth.width) * static_cast<std::size_t>(depth.height))
    return Status::kSizeMismatch;
  if (!data.valid) return Status::kNotReady;
  if (!wMc.matrix().allFinite() || !wMb.matrix().allFinite()) return Status::kNonFinite;
  if (!robot_.update(data, wMb)) return Status::kNotReady;
  stats_.valid_pixels = front_end(depth, wMc);
  const Cloud* to_insert = &cropped_;
  if (params_.leaf > 0.0) {
    voxel_grid(cropped_, static_cast<float>(params_.leaf), filtered_);
    to_insert = &filtered_;
  }
  if (direct_) {
    const std::uint32_t* lists[2] = {voxels_[0].data(), voxels_[1].data()};
    grid_.insert_voxels(lists, voxel_count_, 2, cropped_, wMc.translation(), camera_.max_range,
                        params_.thin_rays);
    stats_.points = inserted_;
  } else {
    grid_.insert(*to_insert, wMc.translation(), camera_.max_range, params_.discretize,
                 params_.thin_rays);
    stats_.points = to_insert->size();
  }
  update_field();
  ++stats_.frames;
  return Status::kOk;
}

void DepthMapper::update_field() noexcept {
  if (params_.window > 0.0) {
    const Eigen::AlignedBox3d& b = robot_.bounds();
    window_ =
        Eigen::AlignedBox3d(b.min().array() - params_.window, b.max().array() + params_.window);
    field_.update(grid_, window_);
  } else {
    field_.update(grid_);
  }
}

bool DepthMapper::track(const model::Data& data, const Eigen::Isometry3d& wMb,
                        double reach) noexcept {
  if (!(params_.window > 0.0) || !robot_.update(data, wMb)) return false;
  const Eigen::AlignedBox3d& b = robot_.bounds();
  const Eigen::AlignedBox3d needed(b.min().array() - reach, b.max().array() + reach);
  if (!window_.isEmpty() && window_.contains(needed)) return false;
  update_field();
  return true;
}

void DepthMapper::clear() {
  grid_.clear();
  field_.update(grid_);
  stats_ = MapperStats{};
}

}  // namespace skinaid::perception
