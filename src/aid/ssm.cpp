#include "skinaid/aid/ssm.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace skinaid::aid {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
}  // namespace

double ssm_allowed_speed(double distance, double reaction_time, double stop_deceleration,
                         double uncertainty) noexcept {
  if (std::isnan(distance)) return distance;
  if (distance == kInf) return kInf;
  const double x = distance - uncertainty;  // room left before the protective margin [m]
  if (!(x > 0.0)) return 0.0;
  const double T = reaction_time;
  const double a = stop_deceleration;
  const double xa = x / a;
  // Astronomical distances: the braking term alone, sqrt(2 a x), without overflowing 2 x / a.
  if (!(xa < 1e300)) return std::sqrt(2.0 * a) * std::sqrt(x);
  // Root of v^2 / (2 a) + v T - x = 0, written without the cancellation of -T + sqrt(...).
  return x / (0.5 * (T + std::sqrt(T * T + 2.0 * xa)));
}

double ssm_allowed_speed(double distance, const SsmParams& p) noexcept {
  return ssm_allowed_speed(distance, p.reaction_time(), p.stop_deceleration, p.uncertainty);
}

double ssm_scale(double toward, double allowed) noexcept {
  if (std::isnan(toward) || std::isnan(allowed)) return std::numeric_limits<double>::quiet_NaN();
  if (toward <= allowed) return 1.0;  // includes toward <= 0: away or sideways
  return std::max(0.0, allowed) / toward;
}

double ssm_measured_distance(const skin::ResponseModel& model, double signal) noexcept {
  if (std::isnan(signal)) return signal;
  const bool closer_up = model.increases_when_closer();
  const double s_min = model.signal_at_min();
  if (closer_up ? signal >= s_min : signal <= s_min) return 0.0;
  double d = 0.0;
  if (model.distance(signal, d) == Status::kOk) return d;
  return kInf;  // beyond the far end of the valid range: nothing in range
}

const char* to_string(Clamp clamp) noexcept {
  switch (clamp) {
    case Clamp::kNone:
      return "none";
    case Clamp::kLearned:
      return "learned";
    case Clamp::kSsm:
      return "ssm";
    case Clamp::kBoth:
      return "both";
  }
  return "none";
}

SsmEnvelope::SsmEnvelope(const skin::SkinLayout& layout, const skin::LayoutResponses& responses,
                         const SsmParams& params)
    : params_(params), responses_(responses) {
  int np = 0, nt = 0;
  for (const auto& l : layout.links) {
    prox_offset_.push_back(np);
    taxel_offset_.push_back(nt);
    np += static_cast<int>(l.proximity.size());
    nt += static_cast<int>(l.taxels.size());
  }
  prox_offset_.push_back(np);
  taxel_offset_.push_back(nt);
  prox_pos_.resize(3, np);
  prox_dir_.resize(3, np);
  taxel_pos_.resize(3, nt);
  taxel_dir_.resize(3, nt);
  int j = 0, i = 0;
  for (const auto& l : layout.links) {
    for (const auto& p : l.proximity) {
      prox_pos_.col(j) = p.position;
      prox_dir_.col(j++) = p.direction.normalized();
    }
    for (const auto& t : l.taxels) {
      taxel_pos_.col(i) = t.position;
      taxel_dir_.col(i++) = t.normal.normalized();
    }
  }
  toward_ = Eigen::VectorXd::Zero(np);
  // Enough ticks to cover the measurement age at the configured loop period, plus slack for
  // shorter ticks (beyond it the last speed is extrapolated, see travelled()).
  const double ticks = params.loop_period > 0.0 ? params.measurement_age() / params.loop_period : 0;
  const int capacity = 2 + static_cast<int>(std::ceil(std::min(ticks, 1000.0)));
  hist_ = Eigen::MatrixXd::Zero(np, capacity);
  hist_dt_ = Eigen::VectorXd::Zero(capacity);
}

void SsmEnvelope::reset() noexcept {
  head_ = count_ = 0;
  hist_.setZero();
  hist_dt_.setZero();
  toward_.setZero();
}

double SsmEnvelope::travelled(int j, double age) const noexcept {
  if (j < 0 || j >= hist_.rows() || !(age > 0.0)) return 0.0;
  const int cap = static_cast<int>(hist_dt_.size());
  double remaining = age, sum = 0.0, last = 0.0;
  for (int n = 0; n < count_ && remaining > 0.0; ++n) {
    const int slot = (head_ - 1 - n + cap) % cap;
    const double dt = hist_dt_[slot];
    const double take = std::min(dt, remaining);
    last = hist_(j, slot);
    sum += last * take;
    remaining -= take;
  }
  // Ticks shorter than loop_period: the history ends before `age`; assume the oldest speed.
  if (remaining > 0.0 && count_ == cap) sum += last * remaining;
  return sum;
}

Status SsmEnvelope::evaluate(
    const Eigen::Ref<const Eigen::Matrix<double, 6, Eigen::Dynamic>>& link_twist,
    const Eigen::Ref<const Eigen::VectorXd>& proximity,
    const Eigen::Ref<const Eigen::VectorXd>& taxel_input, double collision_threshold,
    SsmResult& out) noexcept {
  out = SsmResult{};
  const Eigen::Index links = static_cast<Eigen::Index>(prox_offset_.size()) - 1;
  if (link_twist.cols() != links || proximity.size() != toward_.size() ||
      taxel_input.size() != taxel_pos_.cols()) {
    return Status::kSizeMismatch;
  }
  const double age = params_.measurement_age();
  for (Eigen::Index l = 0; l < links; ++l) {
    const Eigen::Vector3d v_o = link_twist.col(l).head<3>();
    const Eigen::Vector3d w = link_twist.col(l).tail<3>();
    if (!v_o.allFinite() || !w.allFinite()) return Status::kNonFinite;
    const int li = static_cast<int>(l);
    for (int j = prox_offset_[static_cast<std::size_t>(l)];
         j < prox_offset_[static_cast<std::size_t>(l) + 1]; ++j) {
      const Eigen::Vector3d v = v_o + w.cross(prox_pos_.col(j));
      const double toward = v.dot(prox_dir_.col(j));
      toward_[j] = toward;
      if (!(toward > 0.0)) continue;  // away or sideways: never limited
      const double measured = ssm_measured_distance(
          responses_
              .models[static_cast<std::size_t>(responses_.of_sensor[static_cast<std::size_t>(j)])],
          proximity[j]);
      if (std::isnan(measured)) return Status::kNonFinite;
      if (measured == kInf) continue;  // nothing in range
      const double d = std::max(0.0, measured - travelled(j, age));
      const double allowed = ssm_allowed_speed(d, params_);
      const double s = ssm_scale(toward, allowed);
      if (!std::isfinite(s)) return Status::kNonFinite;
      if (s < out.scale) {
        out.scale = s;
        out.link = li;
        out.sensor = j - prox_offset_[static_cast<std::size_t>(l)];
        out.contact = false;
        out.distance = d;
        out.allowed = allowed;
        out.toward = toward;
      }
    }
    if (!params_.contact) continue;
    for (int i = taxel_offset_[static_cast<std::size_t>(l)];
         i < taxel_offset_[static_cast<std::size_t>(l) + 1]; ++i) {
      if (!(taxel_input[i] > collision_threshold)) continue;
      const Eigen::Vector3d v = v_o + w.cross(taxel_pos_.col(i));
      const double toward = v.dot(taxel_dir_.col(i));  // into the touched surface
      if (!std::isfinite(toward)) return Status::kNonFinite;
      if (!(toward > 0.0)) continue;
      const double allowed = ssm_allowed_speed(0.0, params_);  // 0
      const double s = ssm_scale(toward, allowed);
      if (s < out.scale) {
        out.scale = s;
        out.link = li;
        out.sensor = i - taxel_offset_[static_cast<std::size_t>(l)];
        out.contact = true;
        out.distance = 0.0;
        out.allowed = allowed;
        out.toward = toward;
      }
    }
  }
  return Status::kOk;
}

void SsmEnvelope::commit(double scale, double dt) noexcept {
  if (!(dt > 0.0) || !std::isfinite(dt)) return;
  const double s = std::isfinite(scale) ? std::clamp(scale, 0.0, 1.0) : 0.0;
  const int cap = static_cast<int>(hist_dt_.size());
  hist_.col(head_) = (toward_.array() * s).max(0.0).matrix();  // motion away is not credited
  hist_dt_[head_] = dt;
  head_ = (head_ + 1) % cap;
  count_ = std::min(count_ + 1, cap);
}

}  // namespace skinaid::aid
