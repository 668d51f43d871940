#pragma once
//! \file link_network.hpp
//! The link-local linear network of paper section 3.3 (Fig. 5), one per link:
//! n collision inputs c_i, m proximity inputs p_j, q linear outputs o_k (virtual proximity
//! sensors).
//!
//!   o_k  = sum_i w_ki c_i + sum_j w_kj p_j                      (3)
//!   dw_kj = (gamma/m) (dt/dt_ref) (eta o_k p_j - eps w_kj)      (4)  learning on, connected pairs
//!   e_k  = 1 / (eps_k + o_k)                                    (5)
//!
//! Collision weights w_ki are fixed: 1 from each taxel to its closest virtual sensor, 0
//! otherwise. Proximity weights start at zero and only change on pairs allowed by the layout's
//! connectivity rule. Learning uses o_k as evaluated in the same step (before the update).
//!
//! Storage and cost: only connected pairs are stored, column by column (compressed sparse
//! columns, rows sorted). evaluate() and learn() touch only the columns of active inputs
//! (p_j != 0) and the taxels that touch (c_i != 0): O(connected pairs of active inputs). The
//! discount applies to every weight each step; it is kept as one scale factor (W = scale * W~),
//! so it costs O(1). Nothing here allocates after construction.

#include <Eigen/Core>

#include <string>
#include <vector>

#include "skinaid/aid/params.hpp"
#include "skinaid/core/status.hpp"
#include "skinaid/skin/layout.hpp"

namespace skinaid::aid {

class LinkNetwork {
 public:
  //! Sizes everything from the layout link. eps_k per virtual sensor from `ratio` (default and
  //! overrides by id). Throws ConfigError when the link has taxels but no virtual sensor.
  LinkNetwork(const skin::LinkSkin& link, const skin::Connectivity& connectivity,
              const LearningParams& learning, const RatioParams& ratio);

  int n() const noexcept { return n_; }  //!< collision inputs
  int m() const noexcept { return m_; }  //!< proximity inputs
  int q() const noexcept { return q_; }  //!< virtual sensors (outputs)

  //! Equation 3 and 5 for inputs c (size n) and p (size m). kSizeMismatch on wrong sizes.
  Status evaluate(const Eigen::Ref<const Eigen::VectorXd>& c,
                  const Eigen::Ref<const Eigen::VectorXd>& p) noexcept;

  //! Equation 4 with the o_k of the last evaluate() and the same p; dt [s] >= 0.
  //! kNotReady before the first evaluate(), kInvalidArgument for negative or non-finite dt.
  Status learn(const Eigen::Ref<const Eigen::VectorXd>& p, double dt) noexcept;

  const Eigen::VectorXd& o() const noexcept { return o_; }  //!< outputs o_k [input units]
  const Eigen::VectorXd& e() const noexcept { return e_; }  //!< learned "distance" e_k
  const Eigen::VectorXd& epsilon_k() const noexcept { return eps_k_; }

  //! Learned weight w_kj (0 for pairs that are not connected).
  double weight(int k, int j) const noexcept;
  //! All proximity weights (q x m), a copy (setup/diagnostics, allocates).
  Eigen::MatrixXd weights() const;
  //! Replace the weights (q x m, finite, >= 0, <= learning.w_max, zero outside the connectivity
  //! mask); throws ConfigError listing what is wrong. Not loop code.
  void set_weights(const Eigen::MatrixXd& w);
  //! Zero every weight.
  void reset() noexcept;
  //! Mean weight over connected pairs (0 if none) [1].
  double mean_weight() const noexcept;
  //! Largest weight over connected pairs (0 if none) [1]. O(connected pairs); not loop code.
  double max_weight() const noexcept;
  //! true where w_kj may be non-zero (q x m).
  const Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic>& mask() const noexcept { return mask_; }
  //! Index of the virtual sensor each taxel feeds (-1: none).
  const std::vector<int>& taxel_target() const noexcept { return closest_; }
  //! Number of connected pairs.
  int connected_pairs() const noexcept { return connected_; }

 private:
  void renormalize() noexcept;

  int n_ = 0, m_ = 0, q_ = 0, connected_ = 0;
  LearningParams learning_;
  Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic> mask_;
  std::vector<int> colptr_;  // m + 1 offsets into rows_ / wt_
  std::vector<int> rows_;    // row k of each connected pair, sorted within a column
  std::vector<double> wt_;   // W / scale_ for each connected pair
  double scale_ = 1.0;
  double sum_wt_ = 0.0;  // sum of Wt_ (for the mean)
  std::vector<int> closest_;
  std::vector<int> active_;  // active proximity inputs of the last evaluate()
  int n_active_ = 0;
  Eigen::VectorXd o_, e_, eps_k_;
  bool evaluated_ = false;
};

}  // namespace skinaid::aid
