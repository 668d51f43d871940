#include "skinaid/net/stop_ramp.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

namespace skinaid::net {

namespace {

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

void check_list(const std::vector<double>& list, const char* field, const char* unit,
                std::size_t axes, const SourceLoc& where, Diagnostics& d) {
  const std::string name = std::string("stop_ramp.") + field;
  if (list.empty()) {
    d.add(where, name + " must have 1 value or one per axis, got none");
    return;
  }
  if (list.size() > kMaxRampAxes) {
    d.add(where, name + " must have at most " + std::to_string(kMaxRampAxes) + " values, got " +
                     std::to_string(list.size()));
  }
  if (axes > 0 && list.size() != 1 && list.size() != axes) {
    d.add(where, name + " must have 1 value or " + std::to_string(axes) + " (one per axis), got " +
                     std::to_string(list.size()));
  }
  for (std::size_t i = 0; i < list.size(); ++i) {
    if (!(std::isfinite(list[i]) && list[i] > 0.0)) {
      d.add(where, name + "[" + std::to_string(i) + "] must be finite and > 0 " + unit + ", got " +
                       num(list[i]));
    }
  }
}

}  // namespace

Diagnostics StopRampParams::validate(std::size_t axes, const SourceLoc& where) const {
  Diagnostics d;
  check_list(deceleration, "deceleration", "[/s^2]", axes, where, d);
  check_list(max_velocity, "max_velocity", "[/s]", axes, where, d);
  return d;
}

StopRamp::StopRamp(const StopRampParams& params, std::size_t axes) : axes_(axes) {
  Diagnostics d;
  if (axes == 0 || axes > kMaxRampAxes) {
    d.add(SourceLoc{}, "stop ramp: axes must be in 1.." + std::to_string(kMaxRampAxes) + ", got " +
                           std::to_string(axes));
    d.throw_if_any("invalid stop ramp");
  }
  d.append(params.validate(axes));
  d.throw_if_any("invalid stop ramp");
  for (std::size_t i = 0; i < axes_; ++i) {
    a_[i] = params.deceleration.size() == 1 ? params.deceleration[0] : params.deceleration[i];
    vmax_[i] = params.max_velocity.size() == 1 ? params.max_velocity[0] : params.max_velocity[i];
  }
}

Status StopRamp::track(const double* v, std::size_t n, double now) noexcept {
  if (n != axes_ || v == nullptr) return Status::kSizeMismatch;
  bool finite = std::isfinite(now);
  for (std::size_t i = 0; i < axes_; ++i) finite = finite && std::isfinite(v[i]);
  running_ = false;
  if (!finite) {
    v0_.fill(0.0);
    at_rest_ = true;
    return Status::kNonFinite;
  }
  bool zero = true;
  for (std::size_t i = 0; i < axes_; ++i) {
    v0_[i] = v[i];
    zero = zero && v[i] == 0.0;
  }
  at_rest_ = zero;
  last_ = now;
  return Status::kOk;
}

double StopRamp::stop_time() const noexcept {
  double T = 0.0;
  for (std::size_t i = 0; i < axes_; ++i) T = std::max(T, std::fabs(v0_[i]) / a_[i]);
  return T;
}

double StopRamp::stop_time_bound() const noexcept {
  double T = 0.0;
  for (std::size_t i = 0; i < axes_; ++i) T = std::max(T, vmax_[i] / a_[i]);
  return T;
}

Status StopRamp::start(double now) noexcept {
  if (!std::isfinite(now)) return Status::kNonFinite;
  if (running_) return Status::kOk;
  running_ = true;
  t0_ = now;
  last_ = now;
  T_ = stop_time();
  return Status::kOk;
}

Status StopRamp::velocity_at(double now, double* out, std::size_t n) noexcept {
  if (n != axes_ || out == nullptr) return Status::kSizeMismatch;
  if (!std::isfinite(now)) {
    for (std::size_t i = 0; i < axes_; ++i) out[i] = 0.0;
    reset();
    return Status::kNonFinite;
  }
  if (!running_) start(now);
  // Time running backwards (a clock fault) holds the current value instead of re-accelerating.
  const double t = std::max(now, last_);
  last_ = t;
  const double elapsed = t - t0_;
  if (elapsed >= T_) {
    // Exactly 0 at and after T_ (also when T_ == 0: already at rest). The ramp is over: forget
    // its start velocity so a later velocity_at() cannot restart it.
    for (std::size_t i = 0; i < axes_; ++i) out[i] = 0.0;
    v0_.fill(0.0);
    running_ = false;
    at_rest_ = true;
    return Status::kOk;
  }
  const double s = 1.0 - elapsed / T_;
  bool zero = true;
  for (std::size_t i = 0; i < axes_; ++i) {
    out[i] = v0_[i] * s;
    zero = zero && out[i] == 0.0;
  }
  at_rest_ = zero;
  return Status::kOk;
}

StopEnvelope::StopEnvelope(std::size_t axes) : axes_(axes) {
  if (axes == 0 || axes > kMaxRampAxes) {
    Diagnostics d;
    d.add(SourceLoc{}, "stop envelope: axes must be in 1.." + std::to_string(kMaxRampAxes) +
                           ", got " + std::to_string(axes));
    d.throw_if_any("invalid stop envelope");
  }
}

namespace {

// Euclidean norm of v[0..n), or NaN when an entry is not finite.
double speed_of(const double* v, std::size_t n) noexcept {
  double s2 = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(v[i])) return std::numeric_limits<double>::quiet_NaN();
    s2 += v[i] * v[i];
  }
  return std::sqrt(s2);
}

}  // namespace

Status StopEnvelope::pass(double* v, std::size_t n) noexcept {
  return apply(v, n, false);
}

Status StopEnvelope::limit(double* v, std::size_t n) noexcept {
  return apply(v, n, true);
}

Status StopEnvelope::apply(double* v, std::size_t n, bool stopping) noexcept {
  if (n != axes_ || v == nullptr) return Status::kSizeMismatch;
  const double s = speed_of(v, n);
  if (!std::isfinite(s)) {
    for (std::size_t i = 0; i < n; ++i) v[i] = 0.0;
    envelope_ = 0.0;
    return Status::kNonFinite;
  }
  if (stopping && s > envelope_) {
    const double k = envelope_ > 0.0 ? envelope_ / s : 0.0;
    for (std::size_t i = 0; i < n; ++i) v[i] *= k;
    // Rounding may leave the scaled speed a hair above E: keep E as the bound itself.
    return Status::kOk;
  }
  envelope_ = s;
  return Status::kOk;
}

void StopRamp::reset() noexcept {
  v0_.fill(0.0);
  running_ = false;
  at_rest_ = true;
  T_ = 0.0;
}

}  // namespace skinaid::net
