#pragma once
//! \file camera.hpp
//! Depth camera models (issue 6): pinhole intrinsics, working range, depth quantisation, a
//! quadratic noise model, frame rate and per-material invalid pixels; loaded from
//! calib/cameras/*.yaml. Plus the camera mounting: a fixed camera of the scene or a camera
//! carried by a robot link (its world pose in a simulated scene: sim::camera_pose,
//! sim/depth_render.hpp).
//!
//! Frames: the optical frame `c` has x right, y down, z along the viewing direction (as the
//! scene's `cameras` map, scene.hpp). Units: metres, pixels, hertz.
//!
//! Pixel convention (OpenCV / ROS): pixel (u, v) is column u, row v, its centre at integer
//! coordinates; a camera point (x, y, z), z > 0, projects to u = fx x / z + cx, v = fy y / z + cy.
//! Depth is the z coordinate in the camera frame (what Kinect-like cameras report), not the
//! length of the ray.

#include <Eigen/Geometry>

#include <array>
#include <string>

#include "skinaid/core/diagnostics.hpp"

namespace skinaid::perception {

//! Pinhole intrinsics of the depth image (no lens distortion: depth images of the modelled
//! cameras are delivered rectified).
struct Intrinsics {
  int width = 0;    //!< image width [px], > 0
  int height = 0;   //!< image height [px], > 0
  double fx = 0.0;  //!< focal length along x [px], > 0
  double fy = 0.0;  //!< focal length along y [px], > 0
  double cx = 0.0;  //!< principal point x [px], inside the image
  double cy = 0.0;  //!< principal point y [px], inside the image
};

//! A depth camera model. A depth measurement of a surface at true depth z is
//!   z' = quantise(z + N(0, sd(z))),   sd(z) = noise_a + noise_b z^2,
//! quantise(z) = step * round(z / step) (step 0: none); the pixel is invalid (NaN) when z' is
//! outside [min_range, max_range] or, with probability invalid_probability(material), when the
//! surface hit is black, shiny or transparent (no return, speckle pattern lost, specular).
struct DepthCameraModel {
  std::string name;         //!< e.g. "kinect-v1"
  std::string description;  //!< free text
  Intrinsics intrinsics;
  double min_range = 0.0;     //!< nearest valid depth [m], >= 0
  double max_range = 0.0;     //!< farthest valid depth [m], > min_range
  double quantisation = 0.0;  //!< depth step [m], >= 0 (0: continuous)
  double noise_a = 0.0;       //!< depth noise sd at z = 0 [m], >= 0
  double noise_b = 0.0;       //!< quadratic depth noise coefficient [1/m], >= 0
  double rate = 0.0;          //!< frame rate [Hz], > 0
  //! Probability [1] in [0, 1] that a pixel seeing a surface of that noise class is invalid,
  //! indexed 0 matte, 1 black, 2 shiny, 3 transparent (the order of sim::NoiseClass).
  std::array<double, 4> invalid{{0.0, 0.0, 0.0, 0.0}};
  SourceLoc loc;  //!< the file it was loaded from (line 0 when built in code)

  //! Every problem at once (sizes, focal lengths, principal point, range, quantisation, noise,
  //! rate, probabilities), each message naming the field, at `loc`.
  Diagnostics validate() const;

  //! Depth noise standard deviation at depth z [m]: noise_a + noise_b z^2.
  double noise_sd(double z) const noexcept { return noise_a + noise_b * z * z; }
  //! Probability [1] of an invalid pixel on a surface of noise class `noise_class` (index as
  //! `invalid`; 0 for an index out of range).
  double invalid_probability(std::size_t noise_class) const noexcept {
    return noise_class < invalid.size() ? invalid[noise_class] : 0.0;
  }
  //! Horizontal and vertical field of view [rad] (pixel-edge to pixel-edge).
  double horizontal_fov() const noexcept;
  double vertical_fov() const noexcept;

  //! Camera-frame direction of the ray through pixel (u, v), scaled to z = 1.
  Eigen::Vector3d pixel_ray(double u, double v) const noexcept {
    return {(u - intrinsics.cx) / intrinsics.fx, (v - intrinsics.cy) / intrinsics.fy, 1.0};
  }
  //! The camera-frame point at depth z [m] (z coordinate) seen by pixel (u, v).
  Eigen::Vector3d back_project(double u, double v, double z) const noexcept {
    return z * pixel_ray(u, v);
  }
  //! Pinhole projection of a camera-frame point; false (u, v untouched) unless p_c.z() > 0.
  bool project(const Eigen::Vector3d& p_c, double& u, double& v) const noexcept;
};

//! The camera read out at every n-th pixel in both directions (n >= 1; binning-free decimation,
//! as drivers offer to save bandwidth): width and height divided by n (rounded down), focal
//! lengths divided by n, principal point mapped so that pixel centres keep their rays,
//! c' = (c + 0.5) / n - 0.5; range, noise and rate unchanged; name gets "/n". Throws ConfigError
//! for n < 1 or an image smaller than one pixel.
DepthCameraModel decimated(const DepthCameraModel& camera, int n);

//! Load and validate a camera file (format: see the header comment of
//! calib/cameras/kinect-v1.yaml).
//! Unknown keys, missing keys and invalid values are all reported in one ConfigError, each as
//! `file:line: ...`; nothing is returned unless the whole file is valid.
DepthCameraModel load_camera_model(const std::string& path);

//! Where a camera sits. Exactly one of the two must be set:
//!  - `scene_camera`: the name of a fixed camera of the scene (sim::Scene::cameras, pose wMc), e.g.
//!    "behind_user" in scenes/fridge;
//!  - `link`: the name of a robot link carrying the camera (hand-mounted), with `lMc` the optical
//!    frame in that link's frame; the caller supplies the link pose bMl from forward kinematics.
struct CameraMount {
  std::string scene_camera;                               //!< name in Scene::cameras, or empty
  std::string link;                                       //!< robot link name, or empty
  Eigen::Isometry3d lMc = Eigen::Isometry3d::Identity();  //!< camera in link frame [m]
};

}  // namespace skinaid::perception
