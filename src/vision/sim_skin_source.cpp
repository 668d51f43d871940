#include "skinaid/vision/sim_skin_source.hpp"

#include "skinaid/model/kinematics.hpp"

namespace skinaid::vision {

SimulatedSkinSource::SimulatedSkinSource(const model::Model& model, sim::SkinSimulator& skin)
    : model_(model), skin_(skin), data_(model), report_(skin.make_report()) {}

Status SimulatedSkinSource::read(const Eigen::VectorXd& q, Eigen::VectorXd& taxels,
                                 Eigen::VectorXd& proximity) noexcept {
  const Status st = model::forward_kinematics(model_, data_, q);
  if (st != Status::kOk) return st;
  return skin_.simulate(data_, taxels, proximity, &report_);
}

}  // namespace skinaid::vision
