#pragma once
//! \file proximity_ratio.hpp
//! Algorithm 1 of the paper: the proximity ratio of each virtual sensor of a link,
//!   proj_k = v_k . d_k,   r_k = (alpha_proj + beta_proj proj_k) / e_k,
//! with v_k the translational velocity of virtual sensor k [m/s] under the operator's joint
//! velocities and d_k its unit direction. A high ratio means a short time to collision.

#include <Eigen/Core>

#include "skinaid/aid/params.hpp"
#include "skinaid/core/status.hpp"
#include "skinaid/skin/layout.hpp"

namespace skinaid::aid {

//! Algorithm 1 for one sensor. e > 0.
inline double proximity_ratio(double alpha, double beta, double proj, double e) noexcept {
  return (alpha + beta * proj) / e;
}

//! Per-link evaluator: sensor positions and directions in the link frame, ratios for a link
//! twist. No allocation after construction.
class LinkRatios {
 public:
  explicit LinkRatios(const skin::LinkSkin& link);

  int q() const noexcept { return static_cast<int>(r_.size()); }

  //! v_link, w_link: linear velocity of the link frame origin [m/s] and angular velocity
  //! [rad/s], both expressed in the link frame. e: the link network's e_k (size q).
  //! Fills proj() and r(); returns the index of the largest ratio in `best` (-1 if q == 0).
  //! kNonFinite when a ratio is NaN or infinite (e.g. e_k = 0 from an overflowing network
  //! output): `best` is then that sensor and the caller must stop, never skip it.
  Status evaluate(const Eigen::Vector3d& v_link, const Eigen::Vector3d& w_link,
                  const Eigen::Ref<const Eigen::VectorXd>& e, const RatioParams& params,
                  int& best) noexcept;

  //! Extension B (see TtcParams): rescale r_k by the measured time to collision.
  //! distance_k [m] per virtual sensor (+inf or NaN: nothing measured). Call after evaluate().
  //! kNonFinite (best = that sensor) when a rescaled ratio is NaN or infinite.
  Status apply_ttc(const Eigen::Ref<const Eigen::VectorXd>& distance, const TtcParams& ttc,
                   int& best) noexcept;

  const Eigen::VectorXd& proj() const noexcept { return proj_; }  //!< v_k . d_k [m/s]
  const Eigen::VectorXd& r() const noexcept { return r_; }        //!< r_k [1]
  const Eigen::Matrix3Xd& positions() const noexcept { return pos_; }
  const Eigen::Matrix3Xd& directions() const noexcept { return dir_; }

 private:
  Eigen::Matrix3Xd pos_, dir_;
  Eigen::VectorXd proj_, r_;
};

}  // namespace skinaid::aid
