#pragma once
//! \file sim_skin_source.hpp
//! The simulated skin (sim::SkinSimulator) as the skin source of arm::AidedRobot, so that ViSP
//! robot code (visual servoing, teleoperation) runs with the aid in a simulated scene. Lives in
//! vision, the first module above both arm and sim.

#include "skinaid/arm/skin_source.hpp"
#include "skinaid/model/data.hpp"
#include "skinaid/model/model.hpp"
#include "skinaid/sim/sensors.hpp"

namespace skinaid::vision {

class SimulatedSkinSource final : public arm::SkinSource {
 public:
  //! The model and the simulator are referenced and must outlive this source.
  SimulatedSkinSource(const model::Model& model, sim::SkinSimulator& skin);
  //! Forward kinematics at q, then the simulated taxels and proximity signals (status codes).
  Status read(const Eigen::VectorXd& q, Eigen::VectorXd& taxels,
              Eigen::VectorXd& proximity) noexcept override;
  //! Contacts of the last read().
  const sim::ContactReport& contacts() const noexcept { return report_; }

 private:
  const model::Model& model_;
  sim::SkinSimulator& skin_;
  model::Data data_;
  sim::ContactReport report_;
};

}  // namespace skinaid::vision
