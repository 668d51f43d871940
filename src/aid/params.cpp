#include "skinaid/aid/params.hpp"

#include <cmath>
#include <cstdio>

#include "skinaid/core/yaml.hpp"

namespace skinaid::aid {

namespace {

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

bool finite_positive(double v) {
  return std::isfinite(v) && v > 0.0;
}

}  // namespace

const char* to_string(LimiterMode mode) noexcept {
  return mode == LimiterMode::kGlobal ? "global" : "per_link";
}

const char* to_string(ProximityInput mode) noexcept {
  return mode == ProximityInput::kNormalized ? "normalized" : "raw";
}

Diagnostics AidParams::validate() const {
  Diagnostics d;
  auto at = [&](const SourceLoc& section) { return section.file.empty() ? loc : section; };
  const SourceLoc L = at(origins.learning), I = at(origins.inputs), R = at(origins.ratio),
                  F = at(origins.feedback), T = at(origins.ttc), A = at(origins.audio);
  const LearningParams& l = learning;
  if (!finite_positive(l.gamma)) d.add(L, "learning: gamma must be > 0, got " + num(l.gamma));
  if (!(std::isfinite(l.eta) && l.eta >= 0.0))
    d.add(L, "learning: eta must be >= 0, got " + num(l.eta));
  if (!finite_positive(l.epsilon)) d.add(L, "learning: epsilon must be > 0, got " + num(l.epsilon));
  if (!(l.w_max > 0.0)) d.add(L, "learning: w_max must be > 0, got " + num(l.w_max));
  if (!finite_positive(l.reference_dt)) {
    d.add(L, "learning: reference_dt must be > 0 s, got " + num(l.reference_dt));
  }
  // Single input (m = 1) forms of the stability conditions; validate_for() uses the layout.
  if (finite_positive(l.gamma) && finite_positive(l.epsilon) && l.gamma * l.epsilon > 1.0) {
    d.add(L,
          "learning: gamma * epsilon must be <= 1 so one step never overshoots (weights "
          "would oscillate instead of decaying), got " +
              num(l.gamma * l.epsilon));
  }
  if (!finite_positive(inputs.proximity_max)) {
    d.add(I, "inputs: proximity_max must be > 0, got " + num(inputs.proximity_max));
  } else if (std::isfinite(l.eta) && finite_positive(l.epsilon) &&
             !(l.eta * inputs.proximity_max * inputs.proximity_max < l.epsilon)) {
    d.add(L,
          "learning: eta * proximity_max^2 must be < epsilon, or weights grow without any "
          "collision (got " +
              num(l.eta * inputs.proximity_max * inputs.proximity_max) + " >= " + num(l.epsilon) +
              ")");
  }
  if (!(std::isfinite(inputs.taxel_scale) && inputs.taxel_scale > 0.0)) {
    d.add(I, "inputs: taxel_scale must be > 0 1/N, got " + num(inputs.taxel_scale));
  }
  if (!(std::isfinite(inputs.collision_threshold) && inputs.collision_threshold >= 0.0)) {
    d.add(I, "inputs: collision_threshold must be >= 0, got " + num(inputs.collision_threshold));
  }
  if (!std::isfinite(ratio.alpha) || ratio.alpha < 0.0) {
    d.add(R, "ratio: alpha must be >= 0, got " + num(ratio.alpha));
  }
  if (!finite_positive(ratio.beta)) d.add(R, "ratio: beta must be > 0 s/m, got " + num(ratio.beta));
  if (!finite_positive(ratio.epsilon_k)) {
    d.add(R,
          "ratio: epsilon_k must be > 0 (e_k = 1/(epsilon_k + o_k)), got " + num(ratio.epsilon_k));
  }
  for (const auto& [id, v] : ratio.epsilon_k_overrides) {
    if (!finite_positive(v))
      d.add(R, "ratio: epsilon_k for '" + id + "' must be > 0, got " + num(v));
  }
  if (!(std::isfinite(feedback.k_spring) && feedback.k_spring >= 0.0)) {
    d.add(F, "feedback: k_spring must be >= 0 N/m, got " + num(feedback.k_spring));
  }
  if (!feedback.k_prox.allFinite() || feedback.k_prox.minCoeff() < 0.0) {
    d.add(F, "feedback: k_prox must be three values >= 0 N, got " + format_vector(feedback.k_prox));
  }
  if (!(std::isfinite(feedback.r_sat) && feedback.r_sat > 1.0)) {
    d.add(F, "feedback: r_sat must be > 1, got " + num(feedback.r_sat));
  }
  if (!(std::isfinite(feedback.min_displacement) && feedback.min_displacement >= 0.0)) {
    d.add(F, "feedback: min_displacement must be >= 0 m, got " + num(feedback.min_displacement));
  }
  if (!finite_positive(ttc.tau_ref))
    d.add(T, "ttc: tau_ref must be > 0 s, got " + num(ttc.tau_ref));
  d.append(audio.validate(A));
  const SourceLoc S = at(origins.ssm);
  const SsmParams& m = ssm;
  if (!(std::isfinite(m.sensor_period) && m.sensor_period >= 0.0))
    d.add(S, "ssm: sensor_period must be >= 0 s, got " + num(m.sensor_period));
  if (!finite_positive(m.loop_period))
    d.add(S, "ssm: loop_period must be > 0 s, got " + num(m.loop_period));
  if (!(std::isfinite(m.latency) && m.latency >= 0.0))
    d.add(S, "ssm: latency must be >= 0 s, got " + num(m.latency));
  if (!finite_positive(m.stop_deceleration))
    d.add(S, "ssm: stop_deceleration must be > 0 m/s^2, got " + num(m.stop_deceleration));
  if (!(std::isfinite(m.uncertainty) && m.uncertainty >= 0.0))
    d.add(S, "ssm: uncertainty must be >= 0 m, got " + num(m.uncertainty));
  if (finite_positive(m.loop_period) && std::isfinite(m.measurement_age()) &&
      m.measurement_age() > 1000.0 * m.loop_period) {
    d.add(S,
          "ssm: sensor_period + latency must be at most 1000 loop periods (the envelope keeps "
          "that much motion history), got " +
              num(m.measurement_age()) + " s for loop_period " + num(m.loop_period) + " s");
  }
  if (scenario.empty()) d.add(loc, "scenario must be a non-empty name");
  return d;
}

int max_connected_inputs(const skin::SkinLayout& layout) {
  int best = 0;
  for (const auto& l : layout.links) {
    const auto mask = skin::connectivity_mask(l, layout.connectivity);
    for (Eigen::Index k = 0; k < mask.rows(); ++k) {
      best = std::max(best, static_cast<int>(mask.row(k).count()));
    }
  }
  return best;
}

Diagnostics AidParams::validate_for(const skin::SkinLayout& layout) const {
  Diagnostics d = validate();
  if (!d.empty()) return d;
  const int m_conn = max_connected_inputs(layout);
  const double pm2 = inputs.proximity_max * inputs.proximity_max;
  if (!(learning.eta * m_conn * pm2 < learning.epsilon)) {
    d.add(origins.learning.file.empty() ? loc : origins.learning,
          "learning: eta * m_conn * proximity_max^2 must be < epsilon for the weights to decay "
          "to zero without collisions; layout '" +
              layout.name + "' connects up to " + std::to_string(m_conn) +
              " proximity inputs to one virtual sensor, giving " +
              num(learning.eta * m_conn * pm2) + " >= " + num(learning.epsilon));
  }
  return d;
}

AidParams load_aid_params(const std::string& path) {
  const YAML::Node root = load_yaml_file(path);
  Diagnostics d;
  YamlReader r(path, d);
  AidParams p;
  p.loc = SourceLoc{path, 1, 1};
  const std::string what = path + ": invalid aid parameters";
  if (!r.expect_map(root, "aid parameters")) d.throw_if_any(what);
  r.reject_unknown_keys(root, "aid parameters",
                        {"description", "produced_by", "date", "scenario", "learning", "inputs",
                         "ratio", "limiter", "feedback", "ttc", "audio", "ssm"});
  r.read_optional(root, "scenario", "aid parameters", p.scenario);
  auto section = [&](const char* key, std::initializer_list<const char*> keys) -> YAML::Node {
    const YAML::Node n = root[key];
    if (!n) return YAML::Node();
    if (!r.expect_map(n, key)) return YAML::Node();
    const SourceLoc at = r.loc(n);
    const std::string k = key;
    if (k == "learning") p.origins.learning = at;
    if (k == "inputs") p.origins.inputs = at;
    if (k == "ratio") p.origins.ratio = at;
    if (k == "limiter") p.origins.limiter = at;
    if (k == "feedback") p.origins.feedback = at;
    if (k == "ttc") p.origins.ttc = at;
    if (k == "ssm") p.origins.ssm = at;
    r.reject_unknown_keys(n, key, keys);
    return n;
  };
  if (const YAML::Node n =
          section("learning", {"enabled", "gamma", "eta", "epsilon", "reference_dt", "w_max"})) {
    r.read_optional(n, "enabled", "learning", p.learning.enabled);
    r.read_optional(n, "gamma", "learning", p.learning.gamma);
    r.read_optional(n, "eta", "learning", p.learning.eta);
    r.read_optional(n, "epsilon", "learning", p.learning.epsilon);
    r.read_optional(n, "reference_dt", "learning", p.learning.reference_dt);
    r.read_optional(n, "w_max", "learning", p.learning.w_max);
  }
  if (const YAML::Node n = section("inputs", {"taxel_scale", "collision_threshold", "proximity",
                                              "proximity_max", "sensors_dir"})) {
    r.read_optional(n, "taxel_scale", "inputs", p.inputs.taxel_scale);
    r.read_optional(n, "collision_threshold", "inputs", p.inputs.collision_threshold);
    r.read_optional(n, "proximity_max", "inputs", p.inputs.proximity_max);
    std::string mode = to_string(p.inputs.proximity);
    if (r.read_optional(n, "proximity", "inputs", mode)) {
      if (mode == "normalized") {
        p.inputs.proximity = ProximityInput::kNormalized;
      } else if (mode == "raw") {
        p.inputs.proximity = ProximityInput::kRaw;
      } else {
        r.error(n["proximity"], "inputs",
                "proximity must be 'normalized' or 'raw', got '" + mode + "'");
      }
    }
    std::string dir;
    if (r.read_optional(n, "sensors_dir", "inputs", dir) && !dir.empty()) {
      p.inputs.sensors_dir = resolve_relative(path, dir);
    }
  }
  if (const YAML::Node n =
          section("ratio", {"alpha", "beta", "epsilon_k", "epsilon_k_overrides"})) {
    r.read_optional(n, "alpha", "ratio", p.ratio.alpha);
    r.read_optional(n, "beta", "ratio", p.ratio.beta);
    r.read_optional(n, "epsilon_k", "ratio", p.ratio.epsilon_k);
    if (const YAML::Node o = n["epsilon_k_overrides"];
        o && r.expect_map(o, "ratio epsilon_k_overrides")) {
      for (const auto& kv : o) {
        double v = 0.0;
        if (r.to_double(kv.second, "ratio epsilon_k_overrides",
                        kv.first.as<std::string>("").c_str(), v)) {
          p.ratio.epsilon_k_overrides[kv.first.as<std::string>("")] = v;
        }
      }
    }
  }
  if (const YAML::Node n = section("limiter", {"mode"})) {
    std::string mode = to_string(p.limiter.mode);
    if (r.read_optional(n, "mode", "limiter", mode)) {
      if (mode == "global") {
        p.limiter.mode = LimiterMode::kGlobal;
      } else if (mode == "per_link") {
        p.limiter.mode = LimiterMode::kPerLink;
      } else {
        r.error(n["mode"], "limiter", "mode must be 'global' or 'per_link', got '" + mode + "'");
      }
    }
  }
  if (const YAML::Node n =
          section("feedback", {"k_spring", "k_prox", "r_sat", "min_displacement"})) {
    r.read_optional(n, "k_spring", "feedback", p.feedback.k_spring);
    r.read_optional(n, "k_prox", "feedback", p.feedback.k_prox);
    r.read_optional(n, "r_sat", "feedback", p.feedback.r_sat);
    r.read_optional(n, "min_displacement", "feedback", p.feedback.min_displacement);
  }
  if (const YAML::Node n = section("ttc", {"enabled", "tau_ref"})) {
    r.read_optional(n, "enabled", "ttc", p.ttc.enabled);
    r.read_optional(n, "tau_ref", "ttc", p.ttc.tau_ref);
  }
  if (const YAML::Node n =
          section("ssm", {"enabled", "sensor_period", "loop_period", "latency", "reaction_time",
                          "stop_deceleration", "uncertainty", "contact"})) {
    r.read_optional(n, "enabled", "ssm", p.ssm.enabled);
    r.read_optional(n, "sensor_period", "ssm", p.ssm.sensor_period);
    r.read_optional(n, "loop_period", "ssm", p.ssm.loop_period);
    r.read_optional(n, "latency", "ssm", p.ssm.latency);
    r.read_optional(n, "stop_deceleration", "ssm", p.ssm.stop_deceleration);
    r.read_optional(n, "uncertainty", "ssm", p.ssm.uncertainty);
    r.read_optional(n, "contact", "ssm", p.ssm.contact);
    if (n["reaction_time"]) {
      r.error(n["reaction_time"], "ssm",
              "reaction_time is not set directly: it is sensor_period + loop_period + latency "
              "[s]; set those three instead");
    }
  }
  if (const YAML::Node n = root["audio"]) {
    p.origins.audio = r.loc(n);
    read_audio_params(r, n, p.audio);
  }
  d.throw_if_any(what);
  p.validate().throw_if_any(what);
  return p;
}

}  // namespace skinaid::aid
