#pragma once
//! \file camera_sim.hpp
//! Simulated grey images for the vision stack (issue 7): the scene ray-cast with a headlight
//! (Lambert shading from the object's reflectivity), AprilTag 36h11 textures placed in the world
//! (on the cans, on a calibration board) drawn with ViSP's vpImageSimulator behind a z-buffer so
//! that the scene occludes them, then seeded Gaussian pixel noise. Pinhole camera without lens
//! distortion (vpCameraParameters perspectiveProjWithoutDistortion); camera files are ViSP's XML
//! format (load_visp_camera).
//!
//! Frames: camera optical frame c (x right, y down, z forward) as everywhere in skinaid; tag
//! frame t as in tags.hpp. Units: metres, pixels, grey levels 0-255.

#include <visp3/core/vpCameraParameters.h>
#include <visp3/core/vpImage.h>

#include <Eigen/Geometry>

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "skinaid/sim/geometry.hpp"
#include "skinaid/sim/scene.hpp"

namespace skinaid::vision {

//! A tag in the world: id, black-square edge [m] and pose wMt (tags.hpp frame).
struct PlacedTag {
  int id = 0;
  double size = 0.04;
  Eigen::Isometry3d wMt = Eigen::Isometry3d::Identity();
};

//! A tag on the front of a target can (scene target `object`): centred on the can's axis at mid
//! height, on the surface facing the approach (the can's pre-grasp x axis points into the can),
//! 1 mm proud of it, upright (tag y up along world z, z out of the face against the approach).
PlacedTag tag_on_can(const sim::SceneObject& can, int id, double size);

struct ImageSimParams {
  int width = 640;           //!< [px]
  int height = 480;          //!< [px]
  double ambient = 0.25;     //!< shading floor [1], in [0, 1]
  double background = 40.0;  //!< grey level where no surface is hit
  double noise_sd = 2.0;     //!< Gaussian pixel noise [grey levels], >= 0
  std::uint64_t seed = 1;
};

//! Renders grey images of a scene with tags. Construction precomputes pixel rays and textures;
//! render() allocates only inside ViSP's vpImageSimulator (setup-rate use: calibration captures,
//! visual servoing at camera rate, not the 1 kHz loop).
class ImageSimulator {
 public:
  //! Throws ConfigError for invalid parameters or tags (bad id, size <= 0).
  ImageSimulator(const sim::SceneGeometry& geometry, const vpCameraParameters& cam,
                 const ImageSimParams& params, std::vector<PlacedTag> tags = {});
  //! The image seen from camera pose wMc.
  const vpImage<unsigned char>& render(const Eigen::Isometry3d& wMc);
  void reseed(std::uint64_t seed) { rng_.seed(seed); }
  const vpCameraParameters& camera() const noexcept { return cam_; }
  const std::vector<PlacedTag>& tags() const noexcept { return tags_; }

 private:
  const sim::SceneGeometry* geometry_;
  vpCameraParameters cam_;
  ImageSimParams params_;
  std::vector<PlacedTag> tags_;
  std::vector<vpImage<unsigned char>> textures_;
  vpImage<unsigned char> image_;
  std::mt19937_64 rng_;
};

//! Read camera `name` of size width x height from a ViSP XML camera file (vpXmlParserCamera,
//! perspective projection without distortion). Throws ConfigError naming the file, the camera
//! and what is wrong (missing file, no such camera or size, non-positive focal lengths).
vpCameraParameters load_visp_camera(const std::string& path, const std::string& name, int width,
                                    int height);

}  // namespace skinaid::vision
