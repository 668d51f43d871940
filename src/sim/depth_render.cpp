#include "skinaid/sim/depth_render.hpp"

#include "skinaid/perception/self_filter.hpp"

#include <cmath>
#include <limits>

namespace skinaid::sim {

using perception::DepthCameraModel;
using perception::Intrinsics;
using perception::RobotGeometry;

static_assert(static_cast<int>(NoiseClass::kMatte) == 0 &&
                  static_cast<int>(NoiseClass::kBlack) == 1 &&
                  static_cast<int>(NoiseClass::kShiny) == 2 &&
                  static_cast<int>(NoiseClass::kTransparent) == 3,
              "DepthCameraModel::invalid is indexed by NoiseClass");

DepthRenderer::DepthRenderer(const DepthCameraModel& camera, const SceneGeometry& geometry,
                             std::uint64_t seed, bool noise)
    : camera_(camera), geometry_(&geometry), rng_(seed), noise_(noise) {
  camera.validate().throw_if_any("invalid camera model '" + camera.name + "'");
  const Intrinsics& k = camera_.intrinsics;
  image_ = DepthImage(k.width, k.height);
  rays_c_.resize(image_.data.size());
  for (int v = 0; v < k.height; ++v) {
    for (int u = 0; u < k.width; ++u) {
      rays_c_[static_cast<std::size_t>(v) * static_cast<std::size_t>(k.width) +
              static_cast<std::size_t>(u)] = camera_.pixel_ray(u, v).normalized();
    }
  }
  const Scene& scene = geometry.scene();
  dropout_.resize(scene.objects.size());
  for (std::size_t i = 0; i < scene.objects.size(); ++i)
    dropout_[i] =
        camera_.invalid_probability(static_cast<std::size_t>(scene.objects[i].material.noise));
}

void DepthRenderer::reseed(std::uint64_t seed) noexcept {
  rng_.seed(seed);
  gauss_.reset();
  uniform_.reset();
}

const DepthImage& DepthRenderer::render(const Eigen::Isometry3d& wMc) noexcept {
  return render(wMc, nullptr);
}

const DepthImage& DepthRenderer::render(const Eigen::Isometry3d& wMc,
                                        const RobotGeometry* robot) noexcept {
  constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
  const Eigen::Matrix3d wRc = wMc.linear();
  const Eigen::Vector3d origin = wMc.translation();
  const double z_min = camera_.min_range, z_max = camera_.max_range;
  // Cast a little beyond max_range so that noise can bring a surface just behind it into range.
  const double z_cast = noise_ ? z_max + 4.0 * camera_.noise_sd(z_max) : z_max;
  const double step = camera_.quantisation;
  const double robot_dropout =
      camera_.invalid_probability(static_cast<std::size_t>(NoiseClass::kMatte));
  sim::RayHit hit;
  for (std::size_t i = 0; i < rays_c_.size(); ++i) {
    const Eigen::Vector3d& d_c = rays_c_[i];
    const Eigen::Vector3d d_w = wRc * d_c;
    float& out = image_.data[i];
    out = kNaN;
    const double max_t = z_cast / d_c.z();
    const bool scene_hit = geometry_->raycast(origin, d_w, max_t, hit);
    double t_robot = 0.0;
    const bool robot_hit = robot != nullptr &&
                           robot->raycast(origin, d_w, scene_hit ? hit.distance : max_t, t_robot) &&
                           (!scene_hit || t_robot < hit.distance);
    if (!scene_hit && !robot_hit) continue;
    double z = (robot_hit ? t_robot : hit.distance) * d_c.z();
    if (noise_) {
      const double p = robot_hit ? robot_dropout
                       : hit.object >= 0 && static_cast<std::size_t>(hit.object) < dropout_.size()
                           ? dropout_[static_cast<std::size_t>(hit.object)]
                           : 0.0;
      // Always draw both numbers, so a pixel's noise does not depend on the dropout outcome.
      const double drop = uniform_(rng_);
      const double n = gauss_(rng_);
      if (drop < p) continue;
      z += camera_.noise_sd(z) * n;
    }
    if (step > 0.0) z = step * std::round(z / step);
    if (!(z >= z_min && z <= z_max)) continue;
    out = static_cast<float>(z);
  }
  return image_;
}

Eigen::Isometry3d camera_pose(const perception::CameraMount& mount, const Scene& scene,
                              const Eigen::Isometry3d& bMl) {
  const bool by_scene = !mount.scene_camera.empty();
  const bool by_link = !mount.link.empty();
  if (by_scene == by_link)
    throw ConfigError(scene.loc, "camera mount: set exactly one of scene_camera and link (got " +
                                     std::string(by_scene ? "both" : "neither") + ")");
  if (by_link) return scene.wMb * bMl * mount.lMc;
  auto it = scene.cameras.find(mount.scene_camera);
  if (it == scene.cameras.end()) {
    std::string known;
    for (const auto& kv : scene.cameras) known += (known.empty() ? "" : ", ") + kv.first;
    throw ConfigError(scene.loc, "scene '" + scene.name + "' has no camera '" + mount.scene_camera +
                                     "' (defined: " + (known.empty() ? "none" : known) + ")");
  }
  return it->second;
}

Eigen::Isometry3d look_at(const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                          const Eigen::Vector3d& up) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  const Eigen::Vector3d z = (to - from).normalized();
  const Eigen::Vector3d x = z.cross(up).normalized();
  T.linear().col(0) = x;
  T.linear().col(1) = z.cross(x);
  T.linear().col(2) = z;
  T.translation() = from;
  return T;
}

}  // namespace skinaid::sim
