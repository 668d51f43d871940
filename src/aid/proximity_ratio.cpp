#include "skinaid/aid/proximity_ratio.hpp"

#include <cmath>
#include <limits>

namespace skinaid::aid {

LinkRatios::LinkRatios(const skin::LinkSkin& link)
    : pos_(3, static_cast<Eigen::Index>(link.virtual_sensors.size())),
      dir_(3, static_cast<Eigen::Index>(link.virtual_sensors.size())),
      proj_(Eigen::VectorXd::Zero(static_cast<Eigen::Index>(link.virtual_sensors.size()))),
      r_(Eigen::VectorXd::Zero(static_cast<Eigen::Index>(link.virtual_sensors.size()))) {
  for (std::size_t k = 0; k < link.virtual_sensors.size(); ++k) {
    pos_.col(static_cast<Eigen::Index>(k)) = link.virtual_sensors[k].position;
    dir_.col(static_cast<Eigen::Index>(k)) = link.virtual_sensors[k].direction.normalized();
  }
}

Status LinkRatios::evaluate(const Eigen::Vector3d& v_link, const Eigen::Vector3d& w_link,
                            const Eigen::Ref<const Eigen::VectorXd>& e, const RatioParams& params,
                            int& best) noexcept {
  best = -1;
  const Eigen::Index q = r_.size();
  if (e.size() != q) return Status::kSizeMismatch;
  double top = -std::numeric_limits<double>::infinity();
  for (Eigen::Index k = 0; k < q; ++k) {
    // Velocity of the sensor point: v_o + w x p (all in the link frame), projected on d_k.
    const Eigen::Vector3d v = v_link + w_link.cross(pos_.col(k));
    proj_[k] = v.dot(dir_.col(k));
    r_[k] = proximity_ratio(params.alpha, params.beta, proj_[k], e[k]);
    if (!std::isfinite(r_[k])) {
      best = static_cast<int>(k);  // a NaN never wins a comparison: stop instead of skipping it
      return Status::kNonFinite;
    }
    if (r_[k] > top) {
      top = r_[k];
      best = static_cast<int>(k);
    }
  }
  return Status::kOk;
}

Status LinkRatios::apply_ttc(const Eigen::Ref<const Eigen::VectorXd>& distance,
                             const TtcParams& ttc, int& best) noexcept {
  best = -1;
  double top = -std::numeric_limits<double>::infinity();
  for (Eigen::Index k = 0; k < r_.size(); ++k) {
    if (proj_[k] <= 0.0) {
      r_[k] = 0.0;  // moving away (or sideways): never slowed
    } else if (k < distance.size() && std::isfinite(distance[k]) && distance[k] >= 0.0) {
      const double ttc_k = distance[k] / proj_[k];
      r_[k] *= std::max(1.0, ttc_k > 0.0 ? ttc.tau_ref / ttc_k : 1e9);
    }
    if (!std::isfinite(r_[k])) {
      best = static_cast<int>(k);
      return Status::kNonFinite;
    }
    if (r_[k] > top) {
      top = r_[k];
      best = static_cast<int>(k);
    }
  }
  return Status::kOk;
}

}  // namespace skinaid::aid
