#pragma once
//! \file sim_skin.hpp
//! The simulated skin (sim::SkinSimulator) as an arm::SkinSource, for tests that run
//! arm::AidedRobot in a simulated scene.

#include "skinaid/arm/skin_source.hpp"
#include "skinaid/model/kinematics.hpp"
#include "skinaid/sim/sensors.hpp"

namespace skinaid::testing {

class SimSkin final : public arm::SkinSource {
 public:
  SimSkin(const model::Model& m, sim::SkinSimulator& s)
      : model_(m), sim_(s), data_(m), report_(s.make_report()) {}
  Status read(const Eigen::VectorXd& q, Eigen::VectorXd& taxels,
              Eigen::VectorXd& proximity) noexcept override {
    const Status st = model::forward_kinematics(model_, data_, q);
    if (st != Status::kOk) return st;
    return sim_.simulate(data_, taxels, proximity, &report_);
  }
  //! Contacts of the last read().
  const sim::ContactReport& contacts() const { return report_; }

 private:
  const model::Model& model_;
  sim::SkinSimulator& sim_;
  model::Data data_;
  sim::ContactReport report_;
};

}  // namespace skinaid::testing
