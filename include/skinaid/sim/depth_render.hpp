#pragma once
//! \file depth_render.hpp
//! Simulated depth frames: one ray per pixel cast into a SceneGeometry, then the camera's
//! noise model, quantisation, range limits and per-material invalid pixels
//! (perception/camera.hpp). Images are perception::DepthImage (perception/depth_image.hpp), as
//! the Kinect driver delivers them, so the same pipeline runs on both. Also: the pose of a
//! mounted camera in a scene (camera_pose).
//!
//! Order of the per-pixel steps (fixed): ray cast (true depth z) -> material dropout (uniform
//! draw, probability DepthCameraModel::invalid_probability of the object hit) -> noise
//! z + N(0, sd(z)) -> quantisation -> range check on the measured depth. With noise off, the
//! dropout and noise steps are skipped (only geometry, quantisation and range remain).
//!
//! Self-rendering: render(wMc, robot) also casts each pixel's ray against the robot's posed
//! collision primitives (perception::RobotGeometry, perception/self_filter.hpp; the caller
//! update()s it first); a pixel whose ray hits the robot before the scene gets the robot's depth,
//! with the robot treated as a matte surface (dropout probability of NoiseClass::kMatte). Without a
//! robot the scene alone is rendered, exactly as before.

#include <Eigen/Geometry>

#include <cstdint>
#include <random>
#include <vector>

#include "skinaid/perception/camera.hpp"
#include "skinaid/perception/depth_image.hpp"
#include "skinaid/sim/geometry.hpp"
#include "skinaid/sim/scene.hpp"

namespace skinaid::perception {
class RobotGeometry;  // perception/self_filter.hpp
}  // namespace skinaid::perception

namespace skinaid::sim {

using perception::DepthImage;

//! Renders depth frames of one scene with one camera model. Construction precomputes the pixel
//! rays and the per-object dropout probabilities and allocates the image; render() allocates
//! nothing and throws nothing. The geometry is referenced, not copied: it must outlive the
//! renderer. Not thread-safe (one renderer per thread).
class DepthRenderer {
 public:
  //! Throws ConfigError when camera.validate() reports problems.
  DepthRenderer(const perception::DepthCameraModel& camera, const SceneGeometry& geometry,
                std::uint64_t seed = 1, bool noise = true);

  //! Render the scene seen from camera pose wMc (optical frame in the world, see camera.hpp)
  //! into the internal image and return it (valid until the next render()).
  const DepthImage& render(const Eigen::Isometry3d& wMc) noexcept;
  //! Same, with the robot in view: pixels whose ray hits `robot` (posed primitives, world frame)
  //! before the scene see the robot (matte). robot == nullptr: identical to render(wMc). The
  //! robot is referenced for this call only.
  const DepthImage& render(const Eigen::Isometry3d& wMc,
                           const perception::RobotGeometry* robot) noexcept;

  //! Restart the random generator (dropouts and noise) from `seed`: the same seed, pose and
  //! scene give the identical image.
  void reseed(std::uint64_t seed) noexcept;
  //! Noise and material dropouts on (true) or off (ideal geometry + quantisation + range).
  void set_noise(bool on) noexcept { noise_ = on; }
  bool noise() const noexcept { return noise_; }

  const DepthImage& image() const noexcept { return image_; }
  const perception::DepthCameraModel& camera() const noexcept { return camera_; }

 private:
  perception::DepthCameraModel camera_;
  const SceneGeometry* geometry_;
  std::vector<Eigen::Vector3d> rays_c_;  // unit ray per pixel, camera frame
  std::vector<double> dropout_;          // per scene object: invalid-pixel probability [1]
  DepthImage image_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> gauss_{0.0, 1.0};
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};
  bool noise_ = true;
};

//! World pose wMc of a mounted camera (perception::CameraMount): scene.cameras[scene_camera], or
//! scene.wMb * bMl * lMc for a link mount (bMl: the link pose in the robot base frame, ignored for
//! scene cameras). Throws ConfigError when both or neither of scene_camera and link are set, or
//! when the scene has no camera of that name (the message lists the scene's cameras).
Eigen::Isometry3d camera_pose(const perception::CameraMount& mount, const Scene& scene,
                              const Eigen::Isometry3d& bMl = Eigen::Isometry3d::Identity());

//! An optical camera frame (x right, y down, z along the view, as every camera in skinaid) at
//! `from` looking at `to`, the image's up direction towards `up` (projected; it must not be
//! parallel to the view): z = (to - from) normalised, x = z cross up normalised, y = z cross x.
Eigen::Isometry3d look_at(const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                          const Eigen::Vector3d& up = Eigen::Vector3d::UnitZ());

}  // namespace skinaid::sim
