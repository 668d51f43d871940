#include "skinaid/aid/link_network.hpp"

#include <algorithm>
#include <cmath>

#include "skinaid/core/yaml.hpp"

namespace skinaid::aid {

LinkNetwork::LinkNetwork(const skin::LinkSkin& link, const skin::Connectivity& connectivity,
                         const LearningParams& learning, const RatioParams& ratio)
    : n_(static_cast<int>(link.taxels.size())),
      m_(static_cast<int>(link.proximity.size())),
      q_(static_cast<int>(link.virtual_sensors.size())),
      learning_(learning),
      mask_(skin::connectivity_mask(link, connectivity)),
      closest_(skin::closest_virtual(link)),
      o_(Eigen::VectorXd::Zero(q_)),
      e_(Eigen::VectorXd::Zero(q_)),
      eps_k_(q_) {
  if (n_ > 0 && q_ == 0) {
    throw ConfigError(
        link.loc, "link '" + link.link + "': has taxels but no virtual sensor to connect them to");
  }
  connected_ = static_cast<int>(mask_.count());
  colptr_.assign(static_cast<std::size_t>(m_) + 1, 0);
  rows_.reserve(static_cast<std::size_t>(connected_));
  for (int j = 0; j < m_; ++j) {
    for (int k = 0; k < q_; ++k) {
      if (mask_(k, j)) rows_.push_back(k);
    }
    colptr_[static_cast<std::size_t>(j) + 1] = static_cast<int>(rows_.size());
  }
  wt_.assign(rows_.size(), 0.0);
  active_.assign(static_cast<std::size_t>(m_), 0);
  for (int k = 0; k < q_; ++k) {
    const auto it =
        ratio.epsilon_k_overrides.find(link.virtual_sensors[static_cast<std::size_t>(k)].id);
    eps_k_[k] = it != ratio.epsilon_k_overrides.end() ? it->second : ratio.epsilon_k;
  }
}

Status LinkNetwork::evaluate(const Eigen::Ref<const Eigen::VectorXd>& c,
                             const Eigen::Ref<const Eigen::VectorXd>& p) noexcept {
  if (c.size() != n_ || p.size() != m_) return Status::kSizeMismatch;
  o_.setZero();
  for (int i = 0; i < n_; ++i) {
    const int k = closest_[static_cast<std::size_t>(i)];
    if (c[i] != 0.0 && k >= 0) o_[k] += c[i];  // fixed unity weight to the closest virtual
  }
  n_active_ = 0;
  const int* __restrict rows = rows_.data();
  const double* __restrict wt = wt_.data();
  double* __restrict o = o_.data();
  for (int j = 0; j < m_; ++j) {
    if (p[j] == 0.0) continue;
    active_[static_cast<std::size_t>(n_active_++)] = j;
    const double g = scale_ * p[j];
    const int end = colptr_[static_cast<std::size_t>(j) + 1];
    for (int t = colptr_[static_cast<std::size_t>(j)]; t < end; ++t) o[rows[t]] += g * wt[t];
  }
  for (int k = 0; k < q_; ++k) e_[k] = 1.0 / (eps_k_[k] + o_[k]);
  evaluated_ = true;
  return Status::kOk;
}

Status LinkNetwork::learn(const Eigen::Ref<const Eigen::VectorXd>& p, double dt) noexcept {
  if (!evaluated_) return Status::kNotReady;
  if (p.size() != m_) return Status::kSizeMismatch;
  if (!(dt >= 0.0) || !std::isfinite(dt)) return Status::kInvalidArgument;
  if (m_ == 0 || dt == 0.0) return Status::kOk;
  // A step longer than reference_dt / (gamma eps) would overshoot; cap it (stability).
  const double a =
      std::min(learning_.gamma / m_ * (dt / learning_.reference_dt), 1.0 / learning_.epsilon);
  scale_ *= (1.0 - a * learning_.epsilon);
  if (!(scale_ > 1e-150)) renormalize();
  if (!(scale_ > 0.0)) reset();  // a * eps == 1: everything forgotten in one step
  const double coef = a * learning_.eta / scale_;
  const double cap = learning_.w_max / scale_;  // w_max in the stored (unscaled) units
  const int* __restrict rows = rows_.data();
  double* __restrict wt = wt_.data();
  const double* __restrict o = o_.data();
  for (int t = 0; t < n_active_; ++t) {
    const int j = active_[static_cast<std::size_t>(t)];
    const double g = coef * p[j];
    if (g == 0.0) continue;
    double added = 0.0;
    const int end = colptr_[static_cast<std::size_t>(j) + 1];
    for (int x = colptr_[static_cast<std::size_t>(j)]; x < end; ++x) {
      const double before = wt[x];
      wt[x] = std::min(before + g * o[rows[x]], cap);
      added += wt[x] - before;
    }
    sum_wt_ += added;
  }
  return Status::kOk;
}

void LinkNetwork::renormalize() noexcept {
  for (double& w : wt_) w *= scale_;
  sum_wt_ *= scale_;
  scale_ = 1.0;
}

double LinkNetwork::weight(int k, int j) const noexcept {
  if (j < 0 || j >= m_ || k < 0 || k >= q_) return 0.0;
  const auto begin = rows_.begin() + colptr_[static_cast<std::size_t>(j)];
  const auto end = rows_.begin() + colptr_[static_cast<std::size_t>(j) + 1];
  const auto it = std::lower_bound(begin, end, k);
  return it != end && *it == k ? scale_ * wt_[static_cast<std::size_t>(it - rows_.begin())] : 0.0;
}

Eigen::MatrixXd LinkNetwork::weights() const {
  Eigen::MatrixXd w = Eigen::MatrixXd::Zero(q_, m_);
  for (int j = 0; j < m_; ++j) {
    for (int x = colptr_[static_cast<std::size_t>(j)]; x < colptr_[static_cast<std::size_t>(j) + 1];
         ++x) {
      w(rows_[static_cast<std::size_t>(x)], j) = scale_ * wt_[static_cast<std::size_t>(x)];
    }
  }
  return w;
}

void LinkNetwork::set_weights(const Eigen::MatrixXd& w) {
  Diagnostics d;
  if (w.rows() != q_ || w.cols() != m_) {
    d.add(SourceLoc{}, "weights must be " + std::to_string(q_) + " x " + std::to_string(m_) +
                           ", got " + std::to_string(w.rows()) + " x " + std::to_string(w.cols()));
    d.throw_if_any("cannot set link weights");
  }
  for (int k = 0; k < q_; ++k) {
    for (int j = 0; j < m_; ++j) {
      const double v = w(k, j);
      if (!std::isfinite(v) || v < 0.0) {
        d.add(SourceLoc{}, "weight (" + std::to_string(k) + ", " + std::to_string(j) +
                               ") must be finite and >= 0, got " + std::to_string(v));
      } else if (!within_weight_cap(v, learning_.w_max)) {
        d.add(SourceLoc{}, "weight (" + std::to_string(k) + ", " + std::to_string(j) +
                               ") = " + std::to_string(v) +
                               " exceeds learning.w_max = " + std::to_string(learning_.w_max));
      } else if (v != 0.0 && !mask_(k, j)) {
        d.add(SourceLoc{}, "weight (" + std::to_string(k) + ", " + std::to_string(j) +
                               ") connects a pair the connectivity rule excludes");
      }
    }
  }
  d.throw_if_any("cannot set link weights");
  for (int j = 0; j < m_; ++j) {
    for (int x = colptr_[static_cast<std::size_t>(j)]; x < colptr_[static_cast<std::size_t>(j) + 1];
         ++x) {
      wt_[static_cast<std::size_t>(x)] = w(rows_[static_cast<std::size_t>(x)], j);
    }
  }
  scale_ = 1.0;
  sum_wt_ = w.sum();
}

void LinkNetwork::reset() noexcept {
  std::fill(wt_.begin(), wt_.end(), 0.0);
  scale_ = 1.0;
  sum_wt_ = 0.0;
}

double LinkNetwork::mean_weight() const noexcept {
  return connected_ > 0 ? scale_ * sum_wt_ / connected_ : 0.0;
}

double LinkNetwork::max_weight() const noexcept {
  double m = 0.0;
  for (double w : wt_) m = std::max(m, w);
  return scale_ * m;
}

}  // namespace skinaid::aid
