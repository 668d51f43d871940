#pragma once
//! \file output_stage.hpp
//! A stage after the aid, on the joint velocities about to be sent to the arm: the place for
//! limits that must bound what the arm actually executes (e.g. the robot station's stop
//! envelope, net/stop_ramp.hpp). The drivers that run the aid (sim::Simulation,
//! arm::AidedRobot) call it last, after the aid and every other limiter, when one is set.

#include <Eigen/Core>

#include "skinaid/core/status.hpp"

namespace skinaid::aid {

class OutputStage {
 public:
  virtual ~OutputStage() = default;
  //! Limit qdot [rad/s, or m/s for prismatic joints] in place, once per tick. May only reduce
  //! the velocity; must not allocate or throw. A non-OK status makes the caller send zero.
  virtual Status apply(Eigen::VectorXd& qdot) noexcept = 0;
};

}  // namespace skinaid::aid
