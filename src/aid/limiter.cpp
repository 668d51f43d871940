#include "skinaid/aid/limiter.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace skinaid::aid {

Status limit_global(const Eigen::Ref<const Eigen::VectorXd>& qdot, double r_max,
                    Eigen::Ref<Eigen::VectorXd> out) noexcept {
  if (out.size() != qdot.size()) return Status::kSizeMismatch;
  // +inf would silently give qdot / inf = 0 with kOk; it is a fault like NaN, not a ratio.
  if (std::isnan(r_max) || r_max == std::numeric_limits<double>::infinity() || !qdot.allFinite()) {
    out.setZero();
    return Status::kNonFinite;
  }
  if (r_max > 1.0) {
    out = qdot / r_max;
  } else {
    out = qdot;
  }
  return Status::kOk;
}

Status limit_per_link(const model::Model& model, const Eigen::Ref<const Eigen::VectorXd>& qdot,
                      const Eigen::Ref<const Eigen::VectorXd>& link_ratio,
                      Eigen::Ref<Eigen::VectorXd> out) noexcept {
  const int n = model.nq();
  const int links = static_cast<int>(model.links().size());
  if (qdot.size() != n || out.size() != n || link_ratio.size() != links) {
    return Status::kSizeMismatch;
  }
  // -inf marks a link without sensors; NaN and +inf are faults.
  if (!qdot.allFinite() || link_ratio.hasNaN() ||
      (link_ratio.array() == std::numeric_limits<double>::infinity()).any()) {
    out.setZero();
    return Status::kNonFinite;
  }
  // Walk from the tip to the base: the scale of dof j is the max ratio over the links it moves.
  double running = 1.0;
  int next_dof = n - 1;
  for (int l = links - 1; l >= 0; --l) {
    running = std::max(running, link_ratio[l]);
    const int moving = model.dofs_moving_link(l);
    const int below = l > 0 ? model.dofs_moving_link(l - 1) : 0;
    // dofs in [below, moving) are the ones whose joint is the parent joint of link l.
    for (; next_dof >= below && next_dof < moving; --next_dof) {
      out[next_dof] = running > 1.0 ? qdot[next_dof] / running : qdot[next_dof];
    }
  }
  return Status::kOk;
}

}  // namespace skinaid::aid
