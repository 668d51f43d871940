#pragma once
//! \file depth_proximity.hpp
//! Depth proximity (issue 6): for every depth input of a skin layout (proximity sensors whose
//! response model has signal kind depth_proximity, skin::with_depth_inputs), the distance [m]
//! from the sensor to the nearest occupied voxel of the depth map inside its field of view, and
//! the network input that distance gives through the depth response model
//! (calib/sensors/depth.yaml).
//!
//! The cone of a depth input: apex at the sensor, axis its direction, half angle fov_deg / 2,
//! length the response model's valid-range end; dilated by half a voxel diagonal so that a
//! narrow cone cannot pass between voxel centres (DistanceField::nearest_in_cone). Cells never
//! observed are not obstacles (the field measures distance to what was seen): an input facing
//! unknown space reads "nothing" (the model's far value), not "near".
//!
//! update() is the control-step part: no allocation, no exceptions.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <string>
#include <vector>

#include "skinaid/core/status.hpp"
#include "skinaid/model/data.hpp"
#include "skinaid/model/model.hpp"
#include "skinaid/perception/occupancy.hpp"
#include "skinaid/skin/layout.hpp"
#include "skinaid/skin/response.hpp"

namespace skinaid::perception {

class DepthProximity {
 public:
  //! The depth inputs of `layout` on `model`, with response models from `sensors_dir`
  //! (calib/sensors). A layout without depth inputs gives size() 0. Throws ConfigError for a
  //! layout that does not fit the model or missing response models.
  DepthProximity(const model::Model& model, const skin::SkinLayout& layout,
                 const std::string& sensors_dir);

  //! Distances and inputs at the robot pose in `data` (base at wMb) against `field`.
  //! `proximity` is the whole proximity vector in the aid's order (layout links in order, as
  //! skin simulators produce it); only the depth-input entries are written. kSizeMismatch for a
  //! wrong size, kNotReady for invalid data.
  Status update(const model::Data& data, const Eigen::Isometry3d& wMb, const DistanceField& field,
                Eigen::Ref<Eigen::VectorXd> proximity) noexcept;

  //! Number of depth inputs.
  std::size_t size() const noexcept { return inputs_.size(); }
  //! Index of depth input i in the proximity vector.
  int index(std::size_t i) const noexcept { return inputs_[i].index; }
  //! Distance [m] of depth input i at the last update (+inf: nothing in its cone).
  double distance(std::size_t i) const noexcept { return distance_[i]; }
  //! Whether proximity-vector entry j is a depth input.
  bool is_depth_input(int j) const noexcept {
    return j >= 0 && static_cast<std::size_t>(j) < is_input_.size() &&
           is_input_[static_cast<std::size_t>(j)] != 0;
  }
  //! Length of the proximity vector this layout gives.
  int proximity_size() const noexcept { return static_cast<int>(is_input_.size()); }

 private:
  struct Input {
    int index = 0;  // in the proximity vector
    int link = 0;   // model link index
    Eigen::Vector3d p = Eigen::Vector3d::Zero(), d = Eigen::Vector3d::UnitZ();  // link frame
    double half_angle = 0.0;                                                    // [rad]
    double range = 0.0;                                                         // [m]
    int response = 0;                                                           // into models_
  };
  std::vector<Input> inputs_;
  std::vector<skin::ResponseModel> models_;
  std::vector<double> distance_;
  std::vector<char> is_input_;
};

}  // namespace skinaid::perception
