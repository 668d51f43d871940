#include "skinaid/perception/camera.hpp"

#include <cmath>
#include <cstdio>
#include <functional>
#include <map>

#include "skinaid/core/yaml.hpp"

namespace skinaid::perception {

namespace {

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

bool positive(double v) {
  return std::isfinite(v) && v > 0.0;
}

bool non_negative(double v) {
  return std::isfinite(v) && v >= 0.0;
}

constexpr const char* kClassNames[4] = {"matte", "black", "shiny", "transparent"};

// Checks every field. `where(field, loc)` sets the location to report for a field and returns
// false to drop the complaint (the loader: fields that could not be read are reported already).
using Locator = std::function<bool(const char*, SourceLoc&)>;
Diagnostics check(const DepthCameraModel& c, const Locator& where) {
  Diagnostics d;
  auto report = [&](const char* field, const std::string& message) {
    SourceLoc loc;
    if (where(field, loc)) d.add(loc, message);
  };
  const std::string ctx = "camera '" + c.name + "': ";
  const Intrinsics& k = c.intrinsics;
  if (k.width <= 0) report("width", ctx + "intrinsics.width must be > 0 [px], got " + num(k.width));
  if (k.height <= 0)
    report("height", ctx + "intrinsics.height must be > 0 [px], got " + num(k.height));
  if (!positive(k.fx)) report("fx", ctx + "intrinsics.fx must be > 0 [px], got " + num(k.fx));
  if (!positive(k.fy)) report("fy", ctx + "intrinsics.fy must be > 0 [px], got " + num(k.fy));
  if (!(std::isfinite(k.cx) && k.cx >= 0.0 && k.cx <= k.width - 1.0))
    report("cx", ctx + "intrinsics.cx must be in [0, width - 1] [px], got " + num(k.cx));
  if (!(std::isfinite(k.cy) && k.cy >= 0.0 && k.cy <= k.height - 1.0))
    report("cy", ctx + "intrinsics.cy must be in [0, height - 1] [px], got " + num(k.cy));
  if (!non_negative(c.min_range))
    report("min", ctx + "range.min must be >= 0 [m], got " + num(c.min_range));
  if (!(std::isfinite(c.max_range) && c.max_range > c.min_range))
    report("max", ctx + "range: need min < max, got min " + num(c.min_range) + ", max " +
                      num(c.max_range));
  if (!non_negative(c.quantisation))
    report("quantisation", ctx + "quantisation must be >= 0 [m], got " + num(c.quantisation));
  if (!non_negative(c.noise_a))
    report("a", ctx + "noise.a must be >= 0 [m], got " + num(c.noise_a));
  if (!non_negative(c.noise_b))
    report("b", ctx + "noise.b must be >= 0 [1/m], got " + num(c.noise_b));
  if (!positive(c.rate)) report("rate", ctx + "rate must be > 0 [Hz], got " + num(c.rate));
  for (std::size_t i = 0; i < c.invalid.size(); ++i) {
    if (!(c.invalid[i] >= 0.0 && c.invalid[i] <= 1.0))
      report(kClassNames[i], ctx + "invalid." + kClassNames[i] +
                                 " must be a probability in [0, 1], got " + num(c.invalid[i]));
  }
  return d;
}

}  // namespace

Diagnostics DepthCameraModel::validate() const {
  return check(*this, [this](const char*, SourceLoc& at) {
    at = loc;
    return true;
  });
}

double DepthCameraModel::horizontal_fov() const noexcept {
  const Intrinsics& k = intrinsics;
  return std::atan((k.cx + 0.5) / k.fx) + std::atan((k.width - 0.5 - k.cx) / k.fx);
}

double DepthCameraModel::vertical_fov() const noexcept {
  const Intrinsics& k = intrinsics;
  return std::atan((k.cy + 0.5) / k.fy) + std::atan((k.height - 0.5 - k.cy) / k.fy);
}

bool DepthCameraModel::project(const Eigen::Vector3d& p_c, double& u, double& v) const noexcept {
  if (!(p_c.z() > 0.0) || !p_c.allFinite()) return false;
  u = intrinsics.fx * p_c.x() / p_c.z() + intrinsics.cx;
  v = intrinsics.fy * p_c.y() / p_c.z() + intrinsics.cy;
  return true;
}

DepthCameraModel load_camera_model(const std::string& path) {
  const YAML::Node root = load_yaml_file(path);
  Diagnostics diag;
  YamlReader r(path, diag);
  DepthCameraModel c;
  c.loc = SourceLoc{path, 1, 1};
  if (!r.expect_map(root, "camera file")) diag.throw_if_any("invalid camera " + path);
  // Where each checked field was written, for validation messages.
  std::map<std::string, SourceLoc> at;
  auto note = [&](const YAML::Node& map, const char* key, bool read_ok) {
    if (read_ok) at[key] = r.loc(map[key]);
  };

  r.reject_unknown_keys(root, "camera",
                        {"camera", "description", "intrinsics", "range", "quantisation", "noise",
                         "rate", "invalid", "source", "units", "produced_by", "date"});
  r.read(root, "camera", "camera", c.name);
  r.read_optional(root, "description", "camera", c.description);
  const std::string ctx = "camera '" + c.name + "'";

  if (const YAML::Node k = root["intrinsics"]; !k) {
    r.error(root, ctx, "missing key 'intrinsics'");
  } else if (r.expect_map(k, ctx + " intrinsics")) {
    r.reject_unknown_keys(k, ctx + " intrinsics", {"width", "height", "fx", "fy", "cx", "cy"});
    const std::string kctx = ctx + " intrinsics";
    note(k, "width", r.read(k, "width", kctx, c.intrinsics.width));
    note(k, "height", r.read(k, "height", kctx, c.intrinsics.height));
    note(k, "fx", r.read(k, "fx", kctx, c.intrinsics.fx));
    note(k, "fy", r.read(k, "fy", kctx, c.intrinsics.fy));
    note(k, "cx", r.read(k, "cx", kctx, c.intrinsics.cx));
    note(k, "cy", r.read(k, "cy", kctx, c.intrinsics.cy));
  }
  if (const YAML::Node n = root["range"]; !n) {
    r.error(root, ctx, "missing key 'range'");
  } else if (r.expect_map(n, ctx + " range")) {
    r.reject_unknown_keys(n, ctx + " range", {"min", "max"});
    note(n, "min", r.read(n, "min", ctx + " range", c.min_range));
    note(n, "max", r.read(n, "max", ctx + " range", c.max_range));
  }
  note(root, "quantisation", r.read(root, "quantisation", ctx, c.quantisation));
  if (const YAML::Node n = root["noise"]; !n) {
    r.error(root, ctx, "missing key 'noise'");
  } else if (r.expect_map(n, ctx + " noise")) {
    r.reject_unknown_keys(n, ctx + " noise", {"model", "a", "b"});
    std::string model = "a + b z^2";
    if (r.read_optional(n, "model", ctx + " noise", model) && model != "a + b z^2")
      r.error(n["model"], ctx + " noise", "model must be 'a + b z^2', got '" + model + "'");
    note(n, "a", r.read(n, "a", ctx + " noise", c.noise_a));
    note(n, "b", r.read(n, "b", ctx + " noise", c.noise_b));
  }
  note(root, "rate", r.read(root, "rate", ctx, c.rate));
  if (const YAML::Node n = root["invalid"]; !n) {
    r.error(root, ctx, "missing key 'invalid'");
  } else if (r.expect_map(n, ctx + " invalid")) {
    r.reject_unknown_keys(n, ctx + " invalid", {"matte", "black", "shiny", "transparent"});
    for (std::size_t i = 0; i < c.invalid.size(); ++i) {
      note(n, kClassNames[i], r.read(n, kClassNames[i], ctx + " invalid", c.invalid[i]));
    }
  }
  // Documentation keys: free-form, but present in every shipped file.
  for (const char* key : {"source", "units", "produced_by", "date"}) {
    if (!root[key]) r.error(root, ctx, std::string("missing key '") + key + "' (self-description)");
  }

  // Range checks only on values that were read; unread ones were reported above.
  diag.append(check(c, [&](const char* field, SourceLoc& loc) {
    auto it = at.find(field);
    if (it == at.end()) return false;
    loc = it->second;
    return true;
  }));
  diag.throw_if_any("invalid camera " + path);
  return c;
}

DepthCameraModel decimated(const DepthCameraModel& camera, int n) {
  if (n < 1 || camera.intrinsics.width / n < 1 || camera.intrinsics.height / n < 1)
    throw ConfigError(camera.loc, "camera '" + camera.name + "': cannot decimate " +
                                      std::to_string(camera.intrinsics.width) + "x" +
                                      std::to_string(camera.intrinsics.height) + " by " +
                                      std::to_string(n));
  if (n == 1) return camera;
  DepthCameraModel c = camera;
  const double k = static_cast<double>(n);
  c.name += "/" + std::to_string(n);
  c.intrinsics.width /= n;
  c.intrinsics.height /= n;
  c.intrinsics.fx /= k;
  c.intrinsics.fy /= k;
  c.intrinsics.cx = (camera.intrinsics.cx + 0.5) / k - 0.5;
  c.intrinsics.cy = (camera.intrinsics.cy + 0.5) / k - 0.5;
  return c;
}

}  // namespace skinaid::perception
