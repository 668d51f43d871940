#pragma once
//! \file depth_mapper.hpp
//! The depth pipeline after the camera, in its fixed order (issue 6):
//!   depth image -> organised cloud (world frame, every stride-th pixel) -> robot self-filter ->
//!   crop box -> exclusion box (optional) -> voxel grid -> occupancy update with free-space
//!   clearing -> distance field.
//! One DepthMapper serves any depth source: simulated frames (sim/depth_render.hpp), the Kinect
//! driver and fakenect replays (hw/kinect.hpp). The robot self-filter runs on the organised cloud,
//! so its removals are counted per pixel.
//!
//! The stages before the voxel grid (back-projection, self-filter, crop box, exclusion box) run as
//! one pass over the image, without intermediate clouds (the same arithmetic as depth_to_cloud,
//! SelfFilter::filter and crop_box in sequence, tested point for point); the self-filter tests
//! only pixels inside the image rectangles of the robot's padded bounding spheres. Without a voxel
//! grid and with the discretized insert (the fast configurations), that pass also finds each kept
//! point's hit voxel and hands the voxels to OccupancyGrid::insert_voxels (MapperParams::
//! direct_hits), so the cropped cloud is neither written nor read again; organised() is written
//! either way.
//!
//! Cost and allocation: construction allocates the grid, the field and the clouds; with a voxel
//! grid (leaf > 0) process() runs PCL's filter, which allocates; without one (leaf 0) process()
//! allocates nothing (tested). It belongs in the perception thread (camera rate, 30 Hz for a
//! Kinect), never in the control step. The control step only reads field() (depth_proximity.hpp).

#include <Eigen/Geometry>

#include <cstddef>
#include <cstdint>
#include <vector>

#include "skinaid/core/status.hpp"
#include "skinaid/model/data.hpp"
#include "skinaid/model/model.hpp"
#include "skinaid/perception/camera.hpp"
#include "skinaid/perception/cloud.hpp"
#include "skinaid/perception/depth_image.hpp"
#include "skinaid/perception/occupancy.hpp"
#include "skinaid/perception/self_filter.hpp"

namespace skinaid::perception {

struct MapperParams {
  OccupancyParams occupancy;  //!< map resolution [m] and update probabilities
  //! Voxel-grid filter leaf [m], >= 0; 0: no PCL voxel grid (with `discretize`, the map's own
  //! one-ray-per-endpoint-voxel insert is then the voxel filter, at the map resolution).
  double leaf = 0.01;
  double padding = SelfFilter::kDefaultPadding;  //!< self-filter padding [m], >= 0
  bool discretize = false;  //!< one ray per endpoint voxel (OccupancyGrid::insert), faster
  //! Distance-field window [m], >= 0: compute the field only within the robot's bounds grown by
  //! this (exact there for distances up to it, DistanceField::update with a window); 0: the whole
  //! grid. Queries near the arm (depth inputs up to 0.30 m, clearance) need window >= their
  //! range plus a voxel diagonal.
  double window = 0.0;
  //! Organised-image downsample, >= 1: read every stride-th pixel of every stride-th row
  //! (depth_to_cloud_strided), each on its own ray. 2 keeps a quarter of a Kinect frame, still
  //! 7 mm apart at 2 m, several points per 2 cm voxel face; 1: every pixel.
  int stride = 1;
  //! With `discretize`: thinned rays (OccupancyGrid::insert thin_rays). Every endpoint voxel's ray
  //! covers only the half of its length next to the endpoint; the first endpoint voxel of each
  //! coarse block of 2^l voxels per side (l = 1..4) extends its ray to 2^-(l+1) of the way from
  //! the camera, the coarsest ones to the camera, where the rays are dense anyway. Same hits. On
  //! by default (it matters only with discretize): measured 12 % less CPU per frame in the fast
  //! configuration (interleaved with the plain discretized one), free voxels agreeing with
  //! OctoMap's exact insert at 96.45 % instead of 96.59 % (|A∩B|/|A∪B|, one Kinect frame,
  //! bench_perception).
  bool thin_rays = true;
  //! With leaf 0 and `discretize`: the front end finds each point's hit voxel in its pass over the
  //! image and hands the voxels to OccupancyGrid::insert_voxels, instead of writing the cropped
  //! cloud for OccupancyGrid::insert to read again (organised() is still written). The same map
  //! and distance field either way (tested voxel for voxel); false: the cloud path.
  bool direct_hits = true;
  //! Every problem at once, each message naming the field.
  Diagnostics validate() const;
};

//! What the last process() did.
struct MapperStats {
  std::size_t valid_pixels = 0;  //!< finite depths among the pixels read (see stride)
  std::size_t self_removed = 0;  //!< points dropped by the self-filter
  std::size_t excluded = 0;      //!< points dropped inside the exclusion box
  std::size_t points = 0;        //!< points after crop and voxel grid (inserted)
  std::size_t frames = 0;        //!< frames processed since construction / clear()
};

class DepthMapper {
 public:
  //! A map of the world box `box_w` [m] for images of `camera`, self-filtering the robot
  //! `model`. Throws ConfigError for invalid parameters or camera.
  DepthMapper(const DepthCameraModel& camera, const model::Model& model,
              const Eigen::AlignedBox3d& box_w, const MapperParams& params = {});

  //! Process one frame seen from camera pose wMc (world) while the robot, base at wMb, is at the
  //! joint positions of `data` (forward kinematics done). kSizeMismatch when the image is not the
  //! camera's size, kNotReady when data is not valid, kNonFinite for a non-finite pose; the map
  //! is unchanged then.
  Status process(const DepthImage& depth, const Eigen::Isometry3d& wMc, const model::Data& data,
                 const Eigen::Isometry3d& wMb);

  //! With a distance-field window: keep the field valid while the robot moves between frames.
  //! When the robot at `data` (base at wMb), grown by `reach` [m] (the farthest query from its
  //! surface), is no longer inside the field's window, the field is recomputed for a window
  //! around the robot's new bounds (no new frame). Returns whether it recomputed; a no-op
  //! without a window. Allocation-free.
  bool track(const model::Data& data, const Eigen::Isometry3d& wMb, double reach) noexcept;

  //! Forget the map (every voxel unknown, distances +inf).
  void clear();
  //! Drop the points inside this world box [m] before the map update (an object the map must not
  //! contain, e.g. the one being grasped); an empty box (the default) drops nothing.
  void set_exclusion(const Eigen::AlignedBox3d& box_w) noexcept { exclusion_ = box_w; }

  const OccupancyGrid& grid() const noexcept { return grid_; }
  const DistanceField& field() const noexcept { return field_; }
  const RobotGeometry& robot() const noexcept { return robot_; }
  const DepthCameraModel& camera() const noexcept { return camera_; }
  const MapperStats& stats() const noexcept { return stats_; }
  //! The last frame's world-frame organised cloud after the self-filter.
  const Cloud& organised() const noexcept { return organised_; }
  //! The last frame's voxel-filtered points (empty when leaf is 0: then the cropped points were
  //! inserted).
  const Cloud& filtered() const noexcept { return filtered_; }

 private:
  DepthCameraModel camera_;
  MapperParams params_;
  RobotGeometry robot_;
  OccupancyGrid grid_;
  DistanceField field_;
  CropBoxParams crop_;
  Eigen::AlignedBox3d exclusion_;  // empty: none
  Eigen::AlignedBox3d window_;     // the field's current window (empty: whole grid)
  void update_field() noexcept;
  //! Column interval [row_lo_, row_hi_] per image row that may hold robot points (self-filter).
  void robot_rows(const Eigen::Isometry3d& wMc) noexcept;
  //! Back-projection, self-filter, crop and exclusion in one pass: fills organised_ and cropped_,
  //! stats_.self_removed and stats_.excluded; returns the number of valid pixels read.
  std::size_t front_end(const DepthImage& depth, const Eigen::Isometry3d& wMc) noexcept;
  Cloud organised_, cropped_, filtered_;
  Cloud upper_;  // the front end's second half of the image (appended to cropped_)
  //! Direct hits (MapperParams::direct_hits): per half of the image, the hit voxels of the
  //! cropped points in point order (repeats of the last few dropped); cropped_ and upper_ then
  //! hold only the points whose rays are traced per point (OccupancyGrid::hit_voxel kNoVoxel).
  std::vector<std::uint32_t> voxels_[2];
  std::size_t voxel_count_[2] = {0, 0};
  std::size_t inserted_ = 0;           // points after crop and exclusion in the last front_end()
  bool direct_ = false;                // direct hits in use (leaf 0, discretize, direct_hits)
  std::vector<double> ray_x_, ray_y_;  // pixel rays at z = 1: x per column, y per row [1]
  std::vector<int> row_lo_, row_hi_;   // per image row [px]
  MapperStats stats_;
};

}  // namespace skinaid::perception
