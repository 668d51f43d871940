#pragma once
//! \file capture.hpp
//! Calibration captures on disk (issue 7): one folder per session, written by the simulator
//! now and by hardware runs later.
//!   DIR/capture.yaml   format, version, image size, the tag board, the number of views, units,
//!                      produced_by, date
//!   DIR/images/view-NNNN.pgm   grey images (vpImageIo), NNNN from 0001
//!   DIR/poses.csv      run-log CSV (core/run_log.hpp): view, bMe as x y z [m] and a unit
//!                      quaternion qw qx qy qz [1] of the end effector in the robot base at each
//!                      image
//! load_capture() checks everything and reports each problem with the file (and line) and what
//! was expected. Units: metres.

#include <visp3/core/vpImage.h>

#include <Eigen/Geometry>

#include <string>
#include <vector>

#include "skinaid/vision/calibration.hpp"

namespace skinaid::vision {

struct Capture {
  std::string dir;
  TagBoard board;
  int width = 0, height = 0;           //!< [px]
  std::vector<std::string> images;     //!< paths, one per view
  std::vector<Eigen::Isometry3d> bMe;  //!< per view
  std::string produced_by, date;
};

//! Write a capture (creates DIR, DIR/images). Throws ConfigError when files cannot be written or
//! the counts differ.
void write_capture(const std::string& dir, const TagBoard& board,
                   const std::vector<vpImage<unsigned char>>& images,
                   const std::vector<Eigen::Isometry3d>& bMe, const std::string& produced_by);

//! Read and check a capture: every problem at once (missing or malformed capture.yaml, missing
//! images, image sizes, pose rows, counts, fewer than 3 views).
Capture load_capture(const std::string& dir);

//! A simulated eye-in-hand capture: the board upright 0.8 m in front of the base, `views`
//! seeded camera viewpoints 0.35-0.6 m from it and up to ~35 deg off its normal, the camera on
//! the end effector at eMc (bMe = wMc eMc^-1 with the base at the world origin).
void simulate_capture(const vpCameraParameters& cam, int width, int height, const TagBoard& board,
                      const Eigen::Isometry3d& eMc, int views, std::uint64_t seed,
                      std::vector<vpImage<unsigned char>>& images,
                      std::vector<Eigen::Isometry3d>& bMe);

}  // namespace skinaid::vision
