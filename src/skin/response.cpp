#include "skinaid/skin/response.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <set>
#include <utility>

#include "skinaid/core/yaml.hpp"

namespace skinaid::skin {

// ---------------------------------------------------------------------------------------------
// Small helpers
// ---------------------------------------------------------------------------------------------

namespace {

std::string num(double v) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

std::string pair_text(double a, double b) {
  return "[" + num(a) + ", " + num(b) + "]";
}

bool known(const SourceLoc& loc) {
  return !loc.file.empty() || loc.line > 0;
}

const SourceLoc& pick(const SourceLoc& loc, const SourceLoc& fallback) {
  return known(loc) ? loc : fallback;
}

bool is_identifier(const std::string& s) {
  if (s.empty()) return false;
  for (const char c : s) {
    const auto u = static_cast<unsigned char>(c);
    if (!std::isalnum(u) && c != '_' && c != '-') return false;
  }
  return true;
}

bool is_date(const std::string& s) {
  if (s.size() != 10 || s[4] != '-' || s[7] != '-') return false;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (i == 4 || i == 7) continue;
    if (!std::isdigit(static_cast<unsigned char>(s[i]))) return false;
  }
  return true;
}

int sign(double v) {
  return (v > 0.0) - (v < 0.0);
}

// Monotone cubic Hermite tangents (Fritsch-Carlson family, PCHIP variant of Fritsch and
// Butland): interior tangents are the weighted harmonic mean of the neighbouring secants (zero
// at a local extremum of the data), end tangents a one-sided three-point estimate limited so
// the end intervals stay monotone. With these tangents every interval of monotone data gives a
// monotone cubic.
std::vector<double> pchip_tangents(const std::vector<ResponsePoint>& p) {
  const std::size_t n = p.size();
  std::vector<double> m(n, 0.0);
  if (n < 2) return m;
  std::vector<double> h(n - 1), delta(n - 1);
  for (std::size_t k = 0; k + 1 < n; ++k) {
    h[k] = p[k + 1].distance - p[k].distance;
    delta[k] = (p[k + 1].signal - p[k].signal) / h[k];
  }
  if (n == 2) {
    m[0] = m[1] = delta[0];
    return m;
  }
  for (std::size_t k = 1; k + 1 < n; ++k) {
    if (delta[k - 1] * delta[k] <= 0.0) continue;  // extremum or flat: tangent 0
    const double w1 = 2.0 * h[k] + h[k - 1];
    const double w2 = h[k] + 2.0 * h[k - 1];
    m[k] = (w1 + w2) / (w1 / delta[k - 1] + w2 / delta[k]);
  }
  // One-sided end tangent from the two secants next to the end, shape-preserving.
  auto end_tangent = [](double h0, double h1, double d0, double d1) {
    double t = ((2.0 * h0 + h1) * d0 - h0 * d1) / (h0 + h1);
    if (sign(t) != sign(d0)) {
      t = 0.0;
    } else if (sign(d0) != sign(d1) && std::fabs(t) > 3.0 * std::fabs(d0)) {
      t = 3.0 * d0;
    }
    return t;
  };
  m[0] = end_tangent(h[0], h[1], delta[0], delta[1]);
  m[n - 1] = end_tangent(h[n - 2], h[n - 3], delta[n - 2], delta[n - 3]);
  return m;
}

// Hermite evaluation for x in [p.front().distance, p.back().distance]. Exact at the points:
// a point starts its interval, so t = 0 there and only the y_k term survives.
double hermite(const std::vector<ResponsePoint>& p, const std::vector<double>& m,
               double x) noexcept {
  const std::size_t n = p.size();
  if (x >= p[n - 1].distance) return p[n - 1].signal;
  if (x <= p[0].distance) return p[0].signal;
  const auto it = std::upper_bound(p.begin(), p.end(), x,
                                   [](double v, const ResponsePoint& q) { return v < q.distance; });
  const std::size_t k = static_cast<std::size_t>(it - p.begin()) - 1;
  const double h = p[k + 1].distance - p[k].distance;
  const double t = (x - p[k].distance) / h;
  const double u = 1.0 - t;
  const double h00 = (1.0 + 2.0 * t) * u * u;
  const double h10 = t * u * u;
  const double h01 = t * t * (3.0 - 2.0 * t);
  const double h11 = t * t * (t - 1.0);
  return h00 * p[k].signal + h10 * h * m[k] + h01 * p[k + 1].signal + h11 * h * m[k + 1];
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Enums
// ---------------------------------------------------------------------------------------------

const char* to_string(SignalKind kind) noexcept {
  switch (kind) {
    case SignalKind::kAnalogVoltage:
      return "analog_voltage";
    case SignalKind::kPhotocurrent:
      return "photocurrent";
    case SignalKind::kCounts:
      return "counts";
    case SignalKind::kDepthProximity:
      return "depth_proximity";
  }
  return "unknown";
}

bool parse_signal_kind(const std::string& text, SignalKind& out) noexcept {
  if (text == "analog_voltage") {
    out = SignalKind::kAnalogVoltage;
  } else if (text == "photocurrent") {
    out = SignalKind::kPhotocurrent;
  } else if (text == "counts") {
    out = SignalKind::kCounts;
  } else if (text == "depth_proximity") {
    out = SignalKind::kDepthProximity;
  } else {
    return false;
  }
  return true;
}

// ---------------------------------------------------------------------------------------------
// Validation
// ---------------------------------------------------------------------------------------------

Diagnostics ResponseParams::validate(const SourceLoc& where) const {
  Diagnostics d;
  const ResponseOrigins& o = origins;
  auto point_loc = [&](std::size_t i) -> const SourceLoc& {
    return i < o.point.size() ? pick(o.point[i], pick(o.points, where)) : pick(o.points, where);
  };

  if (!is_identifier(type)) {
    d.add(pick(o.sensor, where),
          "sensor: type name must be a non-empty identifier (letters, digits, '_', '-'), got '" +
              type + "'");
  }
  if (unit.empty()) d.add(pick(o.signal, where), "signal: unit must not be empty");

  // Points: count, finiteness, increasing distances.
  bool points_ok = true;
  if (points.size() < 2) {
    d.add(pick(o.points, where), "points: expected at least 2 [distance_m, signal] points, got " +
                                     std::to_string(points.size()));
    points_ok = false;
  }
  if (!point_notes.empty() && point_notes.size() != points.size()) {
    d.add(pick(o.points, where), "points: expected one note per point (" +
                                     std::to_string(points.size()) + "), got " +
                                     std::to_string(point_notes.size()));
  }
  for (std::size_t i = 0; i < points.size(); ++i) {
    const ResponsePoint& p = points[i];
    const std::string ctx = "points[" + std::to_string(i) + "]";
    if (!std::isfinite(p.distance) || !std::isfinite(p.signal)) {
      d.add(point_loc(i),
            ctx + ": distance and signal must be finite, got " + pair_text(p.distance, p.signal));
      points_ok = false;
      continue;
    }
    if (p.distance < 0.0) {
      d.add(point_loc(i), ctx + ": distance must be >= 0 m, got " + num(p.distance));
      points_ok = false;
    }
    if (i > 0 && std::isfinite(points[i - 1].distance) && p.distance <= points[i - 1].distance) {
      d.add(point_loc(i), ctx + ": distances must increase strictly, got " + num(p.distance) +
                              " m after " + num(points[i - 1].distance) + " m");
      points_ok = false;
    }
  }

  // Valid range.
  bool range_ok = true;
  const std::string range_text = pair_text(range_min, range_max);
  if (!std::isfinite(range_min) || !std::isfinite(range_max)) {
    d.add(pick(o.valid_range, where), "valid_range: min and max must be finite, got " + range_text);
    range_ok = false;
  } else {
    if (range_min <= 0.0) {
      d.add(pick(o.valid_range, where), "valid_range: min must be > 0 m, got " + range_text);
      range_ok = false;
    }
    if (range_max <= range_min) {
      d.add(pick(o.valid_range, where),
            "valid_range: max must be greater than min, got " + range_text);
      range_ok = false;
    }
  }
  if (points_ok && range_ok &&
      (range_min < points.front().distance || range_max > points.back().distance)) {
    d.add(pick(o.valid_range, where),
          "valid_range: must lie within the points' distances " +
              pair_text(points.front().distance, points.back().distance) + " m, got " + range_text);
    range_ok = false;
  }

  // Strict monotonicity over the intervals covering the valid range.
  bool monotone_ok = false;
  if (points_ok && range_ok) {
    std::size_t i0 = 0;
    while (i0 + 1 < points.size() && points[i0 + 1].distance <= range_min) ++i0;
    std::size_t i1 = points.size() - 1;
    while (i1 > 0 && points[i1 - 1].distance >= range_max) --i1;
    const int trend = sign(points[i1].signal - points[i0].signal);
    if (trend == 0) {
      d.add(pick(o.points, where), "points: signal must change over valid_range " + range_text +
                                       " m, got " + num(points[i0].signal) + " at both ends");
    } else {
      monotone_ok = true;
      const char* dir = trend > 0 ? "increasing" : "decreasing";
      for (std::size_t k = i0; k < i1; ++k) {
        const double ds = points[k + 1].signal - points[k].signal;
        if (sign(ds) == trend) continue;
        monotone_ok = false;
        d.add(point_loc(k + 1), "points[" + std::to_string(k + 1) + "]: signal must be strictly " +
                                    dir + " with distance over valid_range " + range_text +
                                    " m (as between its ends), got " + num(points[k + 1].signal) +
                                    " at " + num(points[k + 1].distance) + " m after " +
                                    num(points[k].signal) + " at " + num(points[k].distance) +
                                    " m");
      }
    }
  }

  // Saturation values must be finite and continue the monotone trend.
  const SaturationParams& s = saturation;
  bool sat_finite = true;
  if (s.near_mode == SaturationMode::kValue && !std::isfinite(s.near_value)) {
    d.add(pick(o.saturation_near, where),
          "saturation: near must be 'clamp' or a finite number, got " + num(s.near_value));
    sat_finite = false;
  }
  if (s.far_mode == SaturationMode::kValue && !std::isfinite(s.far_value)) {
    d.add(pick(o.saturation_far, where),
          "saturation: far must be 'clamp' or a finite number, got " + num(s.far_value));
    sat_finite = false;
  }
  if (monotone_ok && sat_finite) {
    const std::vector<double> m = pchip_tangents(points);
    const double s_min = hermite(points, m, range_min);
    const double s_max = hermite(points, m, range_max);
    const bool decreasing = s_min > s_max;
    if (s.near_mode == SaturationMode::kValue &&
        (decreasing ? s.near_value < s_min : s.near_value > s_min)) {
      d.add(pick(o.saturation_near, where),
            std::string("saturation: near must be ") + (decreasing ? ">=" : "<=") +
                " the signal at valid_range min (" + num(s_min) + " " + unit +
                ") to keep the response monotone, got " + num(s.near_value));
    }
    if (s.far_mode == SaturationMode::kValue &&
        (decreasing ? s.far_value > s_max : s.far_value < s_max)) {
      d.add(pick(o.saturation_far, where),
            std::string("saturation: far (no-object value) must be ") + (decreasing ? "<=" : ">=") +
                " the signal at valid_range max (" + num(s_max) + " " + unit +
                ") to keep the response monotone, got " + num(s.far_value));
    }
  }

  // Noise.
  if (!std::isfinite(noise.sd) || noise.sd < 0.0) {
    d.add(pick(o.noise, where), "noise: sd must be a finite number >= 0, got " + num(noise.sd));
  }
  if (!std::isfinite(noise.relative) || noise.relative < 0.0) {
    d.add(pick(o.noise, where),
          "noise: relative must be a finite number >= 0, got " + num(noise.relative));
  }

  // Materials.
  std::set<std::string> names;
  for (const MaterialParams& mat : materials) {
    const std::string ctx = "materials '" + mat.name + "'";
    if (mat.name.empty()) {
      d.add(pick(o.materials, where), "materials: name must not be empty");
    } else if (!names.insert(mat.name).second) {
      d.add(pick(o.materials, where),
            ctx + ": names must be unique, got a second '" + mat.name + "'");
    }
    if (!std::isfinite(mat.signal_scale) || mat.signal_scale <= 0.0) {
      d.add(pick(o.materials, where),
            ctx + ": signal_scale must be a finite number > 0, got " + num(mat.signal_scale));
    }
    if (!std::isfinite(mat.noise_scale) || mat.noise_scale < 0.0) {
      d.add(pick(o.materials, where),
            ctx + ": noise_scale must be a finite number >= 0, got " + num(mat.noise_scale));
    }
  }

  if (!date.empty() && !is_date(date)) {
    d.add(pick(o.date, where), "date: expected YYYY-MM-DD, got '" + date + "'");
  }
  return d;
}

// ---------------------------------------------------------------------------------------------
// Model
// ---------------------------------------------------------------------------------------------

ResponseModel::ResponseModel(ResponseParams params) : params_(std::move(params)) {
  const Diagnostics d = params_.validate(SourceLoc{});
  d.throw_if_any("invalid response model '" + params_.type + "'");
  tangents_ = pchip_tangents(params_.points);
  s_at_min_ = curve(params_.range_min);
  s_at_max_ = curve(params_.range_max);
  const SaturationParams& s = params_.saturation;
  near_ = s.near_mode == SaturationMode::kClamp ? s_at_min_ : s.near_value;
  far_ = s.far_mode == SaturationMode::kClamp ? s_at_max_ : s.far_value;
}

double ResponseModel::curve(double distance_m) const noexcept {
  return hermite(params_.points, tangents_, distance_m);
}

double ResponseModel::signal(double distance_m) const noexcept {
  if (std::isnan(distance_m)) return far_;
  // Exact at the range ends, so signal(min) == signal_at_min() bit for bit.
  if (distance_m < params_.range_min) return near_;
  if (distance_m > params_.range_max) return far_;
  return curve(distance_m);
}

Status ResponseModel::distance(double signal, double& distance_m) const noexcept {
  if (!std::isfinite(signal)) return Status::kNonFinite;
  const double lo_s = std::min(s_at_min_, s_at_max_);
  const double hi_s = std::max(s_at_min_, s_at_max_);
  if (signal < lo_s || signal > hi_s) return Status::kOutOfRange;
  if (signal == s_at_min_) {
    distance_m = params_.range_min;
    return Status::kOk;
  }
  if (signal == s_at_max_) {
    distance_m = params_.range_max;
    return Status::kOk;
  }
  // Bisection on the strictly monotone curve; the bracket halves every step, so 64 steps
  // exhaust double precision for any range below a kilometre.
  const bool decreasing = s_at_min_ > s_at_max_;
  double a = params_.range_min;
  double b = params_.range_max;
  for (int i = 0; i < 64 && b - a > 1e-12; ++i) {
    const double mid = 0.5 * (a + b);
    if (mid <= a || mid >= b) break;
    const double sm = curve(mid);
    if (sm == signal) {
      a = b = mid;
      break;
    }
    // Target farther than mid when the curve at mid is still "closer-looking" than it.
    const bool farther = decreasing ? (sm > signal) : (sm < signal);
    (farther ? a : b) = mid;
  }
  distance_m = 0.5 * (a + b);
  return Status::kOk;
}

double ResponseModel::noise_sd(double signal) const noexcept {
  if (std::isnan(signal)) return signal;
  return std::hypot(params_.noise.sd, params_.noise.relative * signal);
}

// ---------------------------------------------------------------------------------------------
// Loading
// ---------------------------------------------------------------------------------------------

namespace {

const char* const kCtx = "response model";

std::string describe(const YAML::Node& node) {
  if (!node.IsDefined() || node.IsNull()) return "nothing";
  if (node.IsScalar()) return "'" + node.Scalar() + "'";
  if (node.IsSequence()) return "a list of " + std::to_string(node.size());
  return "a map";
}

// A required map under `key`; records why when absent or not a map. (Returned by value:
// assigning to an existing YAML::Node would write through it.)
YAML::Node sub_map(YamlReader& r, const YAML::Node& root, const char* key, bool& ok) {
  const YAML::Node n = root[key];
  if (!n) {
    r.error(root, kCtx, std::string("missing required key '") + key + "'");
    ok = false;
  } else {
    ok = r.expect_map(n, key);
  }
  return n;
}

// `near` / `far`: the word clamp or a finite number.
bool read_saturation(YamlReader& r, const YAML::Node& sat, const char* key, SaturationMode& mode,
                     double& value, SourceLoc& loc) {
  const YAML::Node n = sat[key];
  if (!n) {
    r.error(sat, "saturation", std::string("missing required key '") + key + "'");
    return false;
  }
  loc = r.loc(n);
  const std::string expected = std::string(key) + " must be 'clamp' or a finite number, got ";
  if (!n.IsScalar()) {
    r.error(n, "saturation", expected + describe(n));
    return false;
  }
  if (n.Scalar() == "clamp") {
    mode = SaturationMode::kClamp;
    return true;
  }
  try {
    const double v = n.as<double>();
    if (!std::isfinite(v)) throw YAML::Exception(n.Mark(), "non-finite");
    mode = SaturationMode::kValue;
    value = v;
    return true;
  } catch (const YAML::Exception&) {
    r.error(n, "saturation", expected + describe(n));
    return false;
  }
}

bool read_points(YamlReader& r, const YAML::Node& root, ResponseParams& p) {
  const YAML::Node pts = root["points"];
  if (!pts) {
    r.error(root, kCtx, "missing required key 'points'");
    return false;
  }
  p.origins.points = r.loc(pts);
  if (!r.expect_sequence(pts, "points")) return false;
  bool ok = true;
  bool any_note = false;
  std::vector<std::string> notes;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const YAML::Node e = pts[i];
    const std::string ctx = "points[" + std::to_string(i) + "]";
    if (!e.IsSequence() || (e.size() != 2 && e.size() != 3)) {
      r.error(e, ctx,
              "expected [distance_m, signal] or [distance_m, signal, note], got " + describe(e));
      ok = false;
      continue;
    }
    ResponsePoint q{0.0, 0.0};
    bool q_ok = r.to_double(e[0], ctx, "distance", q.distance);
    q_ok = r.to_double(e[1], ctx, "signal", q.signal) && q_ok;
    std::string note;
    if (e.size() == 3) {
      if (e[2].IsScalar()) {
        note = e[2].Scalar();
        any_note = true;
      } else {
        r.error(e[2], ctx, "note must be a string, got " + describe(e[2]));
        q_ok = false;
      }
    }
    if (!q_ok) {
      ok = false;
      continue;
    }
    p.points.push_back(q);
    p.origins.point.push_back(r.loc(e));
    notes.push_back(note);
  }
  if (any_note) p.point_notes = std::move(notes);
  return ok;
}

bool read_materials(YamlReader& r, const YAML::Node& root, ResponseParams& p) {
  const YAML::Node mats = root["materials"];
  if (!mats) return true;
  p.origins.materials = r.loc(mats);
  if (mats.IsNull()) return true;  // `materials:` with nothing: none yet
  if (!r.expect_map(mats, "materials")) return false;
  bool ok = true;
  for (const auto& kv : mats) {
    MaterialParams m;
    m.name = kv.first.as<std::string>("");
    const std::string ctx = "materials '" + m.name + "'";
    if (!r.expect_map(kv.second, ctx)) {
      ok = false;
      continue;
    }
    r.reject_unknown_keys(kv.second, ctx, {"signal_scale", "noise_scale"});
    ok &= r.read_optional(kv.second, "signal_scale", ctx, m.signal_scale);
    ok &= r.read_optional(kv.second, "noise_scale", ctx, m.noise_scale);
    p.materials.push_back(m);
  }
  return ok;
}

}  // namespace

ResponseModel load_response_model(const std::string& path) {
  const YAML::Node root = load_yaml_file(path);  // missing file, malformed YAML
  Diagnostics diag;
  YamlReader r(path, diag);
  const std::string summary = "invalid response model file '" + path + "'";
  if (!r.expect_map(root, kCtx)) diag.throw_if_any(summary);
  r.reject_unknown_keys(root, kCtx,
                        {"sensor", "description", "signal", "source", "points", "valid_range",
                         "saturation", "noise", "materials", "units", "produced_by", "date"});

  ResponseParams p;
  bool core_ok = true;  // the parts validate() depends on were read

  if (r.read(root, "sensor", kCtx, p.type)) p.origins.sensor = r.loc(root["sensor"]);
  r.read_optional(root, "description", kCtx, p.description);

  bool sig_ok = false;
  const YAML::Node sig = sub_map(r, root, "signal", sig_ok);
  if (sig_ok) {
    p.origins.signal = r.loc(sig);
    r.reject_unknown_keys(sig, "signal", {"kind", "unit"});
    std::string kind;
    if (r.read(sig, "kind", "signal", kind) && !parse_signal_kind(kind, p.kind)) {
      r.error(sig["kind"], "signal",
              "kind must be one of analog_voltage, photocurrent, counts, depth_proximity; got '" +
                  kind + "'");
    }
    r.read(sig, "unit", "signal", p.unit);
  }

  bool src_ok = false;
  const YAML::Node src = sub_map(r, root, "source", src_ok);
  if (src_ok) {
    r.reject_unknown_keys(src, "source", {"document", "figure", "conditions", "url", "notes"});
    if (r.read(src, "document", "source", p.source.document) && p.source.document.empty()) {
      r.error(src["document"], "source", "document must name the data sheet, got ''");
    }
    r.read_optional(src, "figure", "source", p.source.figure);
    r.read_optional(src, "conditions", "source", p.source.conditions);
    r.read_optional(src, "url", "source", p.source.url);
    r.read_optional(src, "notes", "source", p.source.notes);
  }

  core_ok &= read_points(r, root, p);

  std::vector<double> range;
  if (r.read(root, "valid_range", kCtx, range)) {
    p.origins.valid_range = r.loc(root["valid_range"]);
    if (range.size() == 2) {
      p.range_min = range[0];
      p.range_max = range[1];
    } else {
      r.error(root["valid_range"], "valid_range",
              "expected [min_m, max_m], got a list of " + std::to_string(range.size()));
      core_ok = false;
    }
  } else {
    core_ok = false;
  }

  bool sat_ok = false;
  const YAML::Node sat = sub_map(r, root, "saturation", sat_ok);
  if (sat_ok) {
    r.reject_unknown_keys(sat, "saturation", {"near", "far"});
    SaturationParams& s = p.saturation;
    core_ok &=
        read_saturation(r, sat, "near", s.near_mode, s.near_value, p.origins.saturation_near);
    core_ok &= read_saturation(r, sat, "far", s.far_mode, s.far_value, p.origins.saturation_far);
  } else {
    core_ok = false;
  }

  bool noise_ok = false;
  const YAML::Node noise = sub_map(r, root, "noise", noise_ok);
  if (noise_ok) {
    p.origins.noise = r.loc(noise);
    r.reject_unknown_keys(noise, "noise", {"sd", "relative"});
    r.read(noise, "sd", "noise", p.noise.sd);
    r.read_optional(noise, "relative", "noise", p.noise.relative);
  }

  read_materials(r, root, p);

  bool units_ok = false;
  const YAML::Node units = sub_map(r, root, "units", units_ok);
  if (units_ok) {
    p.origins.units = r.loc(units);
    r.reject_unknown_keys(units, "units", {"distance", "signal"});
    std::string du, su;
    if (r.read(units, "distance", "units", du) && du != "m") {
      r.error(units["distance"], "units", "distance must be 'm' (metres), got '" + du + "'");
    }
    if (r.read(units, "signal", "units", su) && !p.unit.empty() && su != p.unit) {
      r.error(units["signal"], "units",
              "signal must match signal.unit '" + p.unit + "', got '" + su + "'");
    }
  }
  r.read(root, "produced_by", kCtx, p.produced_by);
  if (r.read(root, "date", kCtx, p.date)) p.origins.date = r.loc(root["date"]);

  // Semantic checks (monotonicity, ranges, noise, ...) only on a complete structure, so a
  // missing section is reported once rather than as a cascade.
  if (core_ok) diag.append(p.validate(SourceLoc{path, 0, 0}));
  diag.throw_if_any(summary);
  return ResponseModel(std::move(p));
}

ResponseModel response_model_for_type(const std::string& type, const std::string& sensors_dir) {
  namespace fs = std::filesystem;
  if (!is_identifier(type)) {
    throw ConfigError(
        SourceLoc{sensors_dir, 0, 0},
        "sensor type must be a plain name (letters, digits, '_', '-'), got '" + type + "'");
  }
  const std::string name = to_lower(type);
  const std::string path = (fs::path(sensors_dir) / (name + ".yaml")).string();
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) {
    std::vector<std::string> files;
    for (fs::directory_iterator it(sensors_dir, ec), end; !ec && it != end; it.increment(ec)) {
      if (it->path().extension() == ".yaml") files.push_back(it->path().filename().string());
    }
    std::sort(files.begin(), files.end());
    std::string list;
    for (const std::string& f : files) list += (list.empty() ? "" : ", ") + f;
    if (list.empty()) list = "none";
    throw ConfigError(SourceLoc{path, 0, 0},
                      "no response model for sensor type '" + type + "': expected file '" + path +
                          "', known files in '" + sensors_dir + "': " + list);
  }
  ResponseModel model = load_response_model(path);
  if (to_lower(model.type()) != name) {
    throw ConfigError(
        pick(model.params().origins.sensor, SourceLoc{path, 0, 0}),
        "sensor must be '" + type + "' to match the file name, got '" + model.type() + "'");
  }
  return model;
}

}  // namespace skinaid::skin
