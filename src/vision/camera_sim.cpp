#include "skinaid/vision/camera_sim.hpp"

#include <visp3/core/vpMatrix.h>
#include <visp3/core/vpXmlParserCamera.h>
#include <visp3/robot/vpImageSimulator.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>

#include "skinaid/arm/visp_eigen.hpp"
#include "skinaid/core/diagnostics.hpp"
#include "skinaid/vision/tags.hpp"

namespace skinaid::vision {

PlacedTag tag_on_can(const sim::SceneObject& can, int id, double size) {
  PlacedTag t;
  t.id = id;
  t.size = size;
  const Eigen::Vector3d approach = can.wMpregrasp.linear().col(0).normalized();
  const Eigen::Vector3d centre = can.wMo.translation();  // cylinder frame at its centre
  // Tag z out of its face (against the approach, towards the arriving gripper); y up; x = y x z.
  const Eigen::Vector3d z = -approach;
  Eigen::Vector3d y = Eigen::Vector3d::UnitZ();
  y = (y - y.dot(z) * z).normalized();
  const Eigen::Vector3d x = y.cross(z);
  t.wMt.linear().col(0) = x;
  t.wMt.linear().col(1) = y;
  t.wMt.linear().col(2) = z;
  t.wMt.translation() = centre - (can.radius + 0.001) * approach;
  return t;
}

ImageSimulator::ImageSimulator(const sim::SceneGeometry& geometry, const vpCameraParameters& cam,
                               const ImageSimParams& params, std::vector<PlacedTag> tags)
    : geometry_(&geometry), cam_(cam), params_(params), tags_(std::move(tags)), rng_(params.seed) {
  Diagnostics d;
  const SourceLoc at{"image simulator", 0, 0};
  if (params.width < 1 || params.height < 1) d.add(at, "image size must be >= 1 x 1 px");
  if (!(params.ambient >= 0.0 && params.ambient <= 1.0)) d.add(at, "ambient must be in [0, 1]");
  if (!(params.noise_sd >= 0.0)) d.add(at, "noise_sd must be >= 0");
  if (!(cam.get_px() > 0.0 && cam.get_py() > 0.0)) d.add(at, "focal lengths must be > 0 px");
  for (const PlacedTag& t : tags_)
    if (!(t.size > 0.0)) d.add(at, "tag " + std::to_string(t.id) + ": size must be > 0 m");
  d.throw_if_any("invalid image simulation");
  for (const PlacedTag& t : tags_) textures_.push_back(tag36h11_texture(t.id, 8));
  image_.resize(static_cast<unsigned int>(params.height), static_cast<unsigned int>(params.width));
}

const vpImage<unsigned char>& ImageSimulator::render(const Eigen::Isometry3d& wMc) {
  const int W = params_.width, H = params_.height;
  vpMatrix zbuffer(static_cast<unsigned int>(H), static_cast<unsigned int>(W),
                   std::numeric_limits<double>::max());
  const Eigen::Matrix3d wRc = wMc.linear();
  const Eigen::Vector3d o = wMc.translation();
  const double px = cam_.get_px(), py = cam_.get_py(), u0 = cam_.get_u0(), v0 = cam_.get_v0();
  for (int v = 0; v < H; ++v) {
    for (int u = 0; u < W; ++u) {
      const Eigen::Vector3d d_c((u - u0) / px, (v - v0) / py, 1.0);
      const Eigen::Vector3d d_w = (wRc * d_c).normalized();
      sim::RayHit hit;
      double grey = params_.background;
      if (geometry_->raycast(o, d_w, 10.0, hit)) {
        const double refl = hit.object >= 0 ? geometry_->scene()
                                                  .objects[static_cast<std::size_t>(hit.object)]
                                                  .material.reflectivity
                                            : 0.5;
        const double lambert = std::abs(hit.normal.dot(d_w));
        grey = 255.0 * refl * (params_.ambient + (1.0 - params_.ambient) * lambert);
        zbuffer[static_cast<unsigned int>(v)][static_cast<unsigned int>(u)] =
            hit.distance * (wRc.transpose() * d_w).z();  // depth along the optical axis
      }
      image_[static_cast<unsigned int>(v)][static_cast<unsigned int>(u)] =
          static_cast<unsigned char>(std::clamp(grey, 0.0, 255.0));
    }
  }
  // Tags: textured quads behind the z-buffer (vpImageSimulator), corners in the tag frame.
  // vpImageSimulator maps the centres of the texture's corner pixels to the given corners, so
  // they sit half a texture pixel inside the texture's edge.
  for (std::size_t i = 0; i < tags_.size(); ++i) {
    const double n = static_cast<double>(textures_[i].getWidth());
    const double e = 0.5 * tag36h11_texture_edge(tags_[i].size) * (n - 1.0) / n;
    std::vector<vpPoint> corners{vpPoint(-e, e, 0), vpPoint(e, e, 0), vpPoint(e, -e, 0),
                                 vpPoint(-e, -e, 0)};  // texture top-left, top-right, ... (y up)
    vpImageSimulator sim;
    sim.setInterpolationType(vpImageSimulator::BILINEAR_INTERPOLATION);
    sim.init(textures_[i], corners);
    const Eigen::Isometry3d cMt = wMc.inverse() * tags_[i].wMt;
    if (cMt.translation().z() <= 0.0) continue;  // behind the camera
    sim.setCameraPosition(arm::to_visp_pose(cMt));
    sim.getImage(image_, cam_, zbuffer);
  }
  if (params_.noise_sd > 0.0) {
    std::normal_distribution<double> n(0.0, params_.noise_sd);
    for (unsigned int k = 0; k < image_.getSize(); ++k) {
      const double g = image_.bitmap[k] + n(rng_);
      image_.bitmap[k] = static_cast<unsigned char>(std::clamp(std::round(g), 0.0, 255.0));
    }
  }
  return image_;
}

vpCameraParameters load_visp_camera(const std::string& path, const std::string& name, int width,
                                    int height) {
  if (!std::filesystem::exists(path))
    throw ConfigError(SourceLoc{path, 0, 0}, "camera file not found: " + path);
  vpXmlParserCamera parser;
  vpCameraParameters cam;
  if (parser.parse(cam, path, name, vpCameraParameters::perspectiveProjWithoutDistortion,
                   static_cast<unsigned int>(width),
                   static_cast<unsigned int>(height)) != vpXmlParserCamera::SEQUENCE_OK)
    throw ConfigError(SourceLoc{path, 0, 0},
                      "no camera '" + name + "' of " + std::to_string(width) + "x" +
                          std::to_string(height) +
                          " px with a perspectiveProjWithoutDistortion model in " + path);
  if (!(cam.get_px() > 0.0 && cam.get_py() > 0.0))
    throw ConfigError(SourceLoc{path, 0, 0},
                      "camera '" + name + "' in " + path + ": px and py must be > 0");
  return cam;
}

}  // namespace skinaid::vision
