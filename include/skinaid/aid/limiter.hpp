#pragma once
//! \file limiter.hpp
//! The velocity limiter of paper section 3.4 (Fig. 7): the operator's joint velocities are
//! divided by the maximum proximity ratio when it exceeds one, unchanged (bit-identical)
//! otherwise. Extension A (paper section 7) limits, per link, only the joints moving it.

#include <Eigen/Core>

#include "skinaid/core/status.hpp"
#include "skinaid/model/model.hpp"

namespace skinaid::aid {

//! Paper mode: out = qdot / r_max if r_max > 1, else out = qdot (copied exactly). The direction
//! of qdot is preserved. kNonFinite (out zeroed) for a NaN or +inf ratio or a non-finite
//! velocity.
Status limit_global(const Eigen::Ref<const Eigen::VectorXd>& qdot, double r_max,
                    Eigen::Ref<Eigen::VectorXd> out) noexcept;

//! Extension A. link_ratio[l] is the largest ratio on chain link l (<= 1 or -inf when it has no
//! sensors). Dof j is divided by s_j = max(1, max over links l moved by j of link_ratio[l]),
//! where dof j moves link l when its joint lies between the base and l. A ratio on the
//! shoulder therefore limits only the shoulder joints; wrist joints keep the operator's speed.
//! A ratio on the gripper limits every joint (all of them move it). The Cartesian direction
//! is not preserved when the scales differ. kNonFinite (out zeroed) for a NaN or +inf ratio or
//! a non-finite velocity.
Status limit_per_link(const model::Model& model, const Eigen::Ref<const Eigen::VectorXd>& qdot,
                      const Eigen::Ref<const Eigen::VectorXd>& link_ratio,
                      Eigen::Ref<Eigen::VectorXd> out) noexcept;

}  // namespace skinaid::aid
