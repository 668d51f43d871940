#include "skinaid/sim/operator.hpp"

#include <algorithm>
#include <cmath>

#include "skinaid/aid/feedback.hpp"
#include "skinaid/core/yaml.hpp"
#include "skinaid/sim/geometry.hpp"

namespace skinaid::sim {

namespace {

// Minimum-jerk speed profile (Flash & Hogan 1985): ds/dtau for s = 10 tau^3 - 15 tau^4 + 6 tau^5.
double min_jerk_rate(double tau) noexcept {
  if (tau <= 0.0 || tau >= 1.0) return 0.0;
  const double u = tau * (1.0 - tau);
  return 30.0 * u * u;
}
constexpr double kPeakFactor = 1.875;  // peak / mean speed of a minimum-jerk movement
constexpr int kMaxBackups = 3;         // realignments per trial before accepting the offset

struct Field {
  const char* name;
  double OperatorParams::*member;
  bool decision = false;  // read by the decision model only
};
const Field kFields[] = {
    {"speed", &OperatorParams::speed},
    {"rate", &OperatorParams::rate},
    {"fitts_a", &OperatorParams::fitts_a},
    {"fitts_b", &OperatorParams::fitts_b},
    {"reaction", &OperatorParams::reaction},
    {"noise", &OperatorParams::noise},
    {"speed_ref", &OperatorParams::speed_ref},
    {"undershoot", &OperatorParams::undershoot},
    {"stiffness", &OperatorParams::stiffness},
    {"backoff", &OperatorParams::backoff},
    {"caution", &OperatorParams::caution},
    {"adapt_up", &OperatorParams::adapt_up},
    {"adapt_down", &OperatorParams::adapt_down},
    {"speed_min", &OperatorParams::speed_min},
    {"speed_max", &OperatorParams::speed_max},
    {"delay_estimate", &OperatorParams::delay_estimate},
    {"still_speed", &OperatorParams::still_speed},
    {"gain", &OperatorParams::gain},
    {"max_wait", &OperatorParams::max_wait},
    {"steer", &OperatorParams::steer},
    {"explore", &OperatorParams::explore},
    {"comfort", &OperatorParams::comfort},
    {"percept_lateral", &OperatorParams::percept_lateral, true},
    {"depth_ratio", &OperatorParams::depth_ratio, true},
    {"choice_temp", &OperatorParams::choice_temp, true},
    {"steer_tau", &OperatorParams::steer_tau, true},
    {"stylus_x", &OperatorParams::stylus_x, true},
    {"stylus_z", &OperatorParams::stylus_z, true},
    {"risk_prior", &OperatorParams::risk_prior, true},
    {"risk_discount", &OperatorParams::risk_discount, true},
    {"near_miss", &OperatorParams::near_miss, true},
    {"trust0", &OperatorParams::trust0, true},
    {"trust_up", &OperatorParams::trust_up, true},
    {"trust_down", &OperatorParams::trust_down, true},
    {"aid_effect", &OperatorParams::aid_effect, true},
    {"trust_window", &OperatorParams::trust_window, true},
    {"rt_haptic", &OperatorParams::rt_haptic, true},
    {"rt_audio", &OperatorParams::rt_audio, true},
};

// Decision model: points of the gripper in the tip frame whose clearance the operator judges
// (the asibot5 URDF's link5: finger pads at y = +-0.055 m, palm 0.14 m wide and about 0.08 m
// high behind the tip), and the half-thickness taken off their distances [m].
const Eigen::Vector3d kHand[] = {{0.0, 0.0, 0.0},    {0.0, 0.055, 0.0},   {0.0, -0.055, 0.0},
                                 {-0.07, 0.0, 0.04}, {-0.07, 0.0, -0.04}, {-0.07, 0.07, 0.0},
                                 {-0.07, -0.07, 0.0}};
constexpr double kHandRadius = 0.01;
constexpr double kClearanceHorizon = 0.3;  // clearances are looked for within this [m]
constexpr int kSpeedGrid = 32;             // candidate peak speeds per sub-movement
constexpr double kMinSpeed = 0.01;         // slowest candidate [m/s]
constexpr int kPathSamples = 4;            // clearance samples along a planned sub-movement
constexpr double kFramePeriod = 0.04;      // the operator's video: 25 frames per second [s]

double normal_tail(double z) noexcept {
  return 0.5 * std::erfc(z / std::sqrt(2.0));
}

}  // namespace

const std::vector<std::string>& operator_param_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const Field& f : kFields) n.emplace_back(f.name);
    return n;
  }();
  return names;
}

const std::vector<std::string>& decision_param_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const Field& f : kFields)
      if (f.decision) n.emplace_back(f.name);
    return n;
  }();
  return names;
}

OperatorPopulation without_decision_params(const OperatorPopulation& pop) {
  OperatorPopulation out;
  const auto& names = decision_param_names();
  for (const auto& entry : pop.params)
    if (std::find(names.begin(), names.end(), entry.first) == names.end())
      out.params.push_back(entry);
  return out;
}

const char* to_string(OperatorKind k) noexcept {
  return k == OperatorKind::kDecision ? "decision" : "fixed-speed";
}

Eigen::Isometry3d OperatorPerception::default_hand_camera() {
  // Behind and above the gripper, looking along the approach direction (tip x): optical z =
  // tip x, optical x = -tip y, optical y = -tip z.
  Eigen::Isometry3d eMc = Eigen::Isometry3d::Identity();
  Eigen::Matrix3d r;
  r << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  eMc.linear() = r;
  eMc.translation() = Eigen::Vector3d(-0.12, 0.0, 0.05);
  return eMc;
}

Diagnostics OperatorParams::validate(const SourceLoc& where) const {
  Diagnostics d;
  auto positive = [&](const char* name, double v) {
    if (!(v > 0.0) || !std::isfinite(v))
      d.add(where, std::string("operator.") + name + " must be > 0, got " + std::to_string(v));
  };
  auto non_negative = [&](const char* name, double v) {
    if (!(v >= 0.0) || !std::isfinite(v))
      d.add(where, std::string("operator.") + name + " must be >= 0, got " + std::to_string(v));
  };
  auto fraction = [&](const char* name, double v) {
    if (!(v > 0.0 && v <= 1.0))
      d.add(where,
            std::string("operator.") + name + " must be in (0, 1], got " + std::to_string(v));
  };
  positive("speed", speed);
  positive("rate", rate);
  non_negative("fitts_a", fitts_a);
  positive("fitts_b", fitts_b);
  non_negative("reaction", reaction);
  non_negative("noise", noise);
  positive("speed_ref", speed_ref);
  fraction("undershoot", undershoot);
  positive("stiffness", stiffness);
  positive("backoff", backoff);
  fraction("caution", caution);
  non_negative("adapt_up", adapt_up);
  if (!(adapt_down >= 0.0 && adapt_down < 1.0))
    d.add(where, "operator.adapt_down must be in [0, 1), got " + std::to_string(adapt_down));
  positive("speed_min", speed_min);
  positive("speed_max", speed_max);
  if (speed_min > speed_max) d.add(where, "operator.speed_min must not exceed speed_max");
  non_negative("delay_estimate", delay_estimate);
  positive("still_speed", still_speed);
  positive("gain", gain);
  positive("max_wait", max_wait);
  non_negative("steer", steer);
  if (!(explore >= 1.0) || !std::isfinite(explore))
    d.add(where, "operator.explore must be >= 1, got " + std::to_string(explore));
  non_negative("comfort", comfort);
  positive("percept_lateral", percept_lateral);
  if (!(depth_ratio >= 1.0) || !std::isfinite(depth_ratio))
    d.add(where, "operator.depth_ratio must be >= 1, got " + std::to_string(depth_ratio));
  positive("choice_temp", choice_temp);
  positive("steer_tau", steer_tau);
  positive("stylus_x", stylus_x);
  positive("stylus_z", stylus_z);
  positive("risk_prior", risk_prior);
  fraction("risk_discount", risk_discount);
  positive("near_miss", near_miss);
  if (!(trust0 >= 0.0 && trust0 <= 1.0))
    d.add(where, "operator.trust0 must be in [0, 1], got " + std::to_string(trust0));
  fraction("trust_up", trust_up);
  fraction("trust_down", trust_down);
  if (!(aid_effect >= 0.0 && aid_effect <= 1.0))
    d.add(where, "operator.aid_effect must be in [0, 1], got " + std::to_string(aid_effect));
  non_negative("trust_window", trust_window);
  non_negative("rt_haptic", rt_haptic);
  non_negative("rt_audio", rt_audio);
  return d;
}

Diagnostics ApproachPlan::validate(const SourceLoc& where) const {
  Diagnostics d;
  if (standoffs.size() != tolerances.size())
    d.add(where, "approach: standoffs and tolerances must have the same length");
  for (std::size_t i = 0; i < standoffs.size(); ++i) {
    if (!(standoffs[i] > 0.0) || (i > 0 && !(standoffs[i] < standoffs[i - 1])))
      d.add(where, "approach: standoffs must be > 0 and decreasing");
  }
  for (double w : tolerances) {
    if (!(w > 0.0)) d.add(where, "approach: tolerances must be > 0");
  }
  if (!(final_tolerance > 0.0)) d.add(where, "approach: final_tolerance must be > 0");
  if (!(lateral_tolerance > 0.0)) d.add(where, "approach: lateral_tolerance must be > 0");
  if (!(angle_tolerance > 0.0)) d.add(where, "approach: angle_tolerance must be > 0");
  if (!(hold >= 0.0)) d.add(where, "approach: hold must be >= 0");
  return d;
}

OperatorParams OperatorPopulation::draw(std::mt19937_64& rng) const {
  OperatorParams p;
  std::normal_distribution<double> normal(0.0, 1.0);
  for (const auto& [name, dist] : params) {
    const double z = normal(rng);
    double v = dist.kind == ParamDistribution::Kind::kNormal
                   ? dist.center + dist.spread * z
                   : dist.center * std::exp(dist.spread * z);
    v = std::clamp(v, dist.min, dist.max);
    for (const Field& f : kFields) {
      if (name == f.name) p.*(f.member) = v;
    }
  }
  return p;
}

OperatorPopulation load_population(const std::string& path) {
  const YAML::Node root = load_yaml_file(path);
  Diagnostics diag;
  YamlReader r(path, diag);
  OperatorPopulation pop;
  if (r.expect_map(root, "population")) {
    r.reject_unknown_keys(root, "population", {"description", "parameters"});
    const YAML::Node ps = root["parameters"];
    if (!ps) {
      r.error(root, "population", "missing key 'parameters'");
    } else if (r.expect_map(ps, "population.parameters")) {
      for (const auto& kv : ps) {
        const std::string name = kv.first.as<std::string>();
        const std::string ctx = "population.parameters." + name;
        const auto& names = operator_param_names();
        if (std::find(names.begin(), names.end(), name) == names.end()) {
          r.error(kv.first, ctx,
                  "unknown operator parameter (expected one of the OperatorParams fields)");
          continue;
        }
        const YAML::Node n = kv.second;
        if (!r.expect_map(n, ctx)) continue;
        ParamDistribution d;
        std::string kind = "normal";
        r.read_optional(n, "dist", ctx, kind);
        if (kind == "normal" || kind == "constant") {
          r.reject_unknown_keys(n, ctx, {"dist", "mean", "sd", "min", "max", "source", "value"});
          d.kind = ParamDistribution::Kind::kNormal;
          if (kind == "constant") {
            r.read(n, "value", ctx, d.center);
          } else {
            r.read(n, "mean", ctx, d.center);
            r.read(n, "sd", ctx, d.spread);
          }
        } else if (kind == "lognormal") {
          r.reject_unknown_keys(n, ctx, {"dist", "median", "sigma", "min", "max", "source"});
          d.kind = ParamDistribution::Kind::kLognormal;
          r.read(n, "median", ctx, d.center);
          r.read(n, "sigma", ctx, d.spread);
          if (!(d.center > 0.0)) r.error(n, ctx, "lognormal median must be > 0");
        } else {
          r.error(n, ctx, "dist must be normal, lognormal or constant, got '" + kind + "'");
          continue;
        }
        r.read_optional(n, "min", ctx, d.min);
        r.read_optional(n, "max", ctx, d.max);
        r.read_optional(n, "source", ctx, d.source);
        if (!(d.spread >= 0.0)) r.error(n, ctx, "spread (sd or sigma) must be >= 0");
        if (d.min > d.max) r.error(n, ctx, "min must not exceed max");
        if (d.kind == ParamDistribution::Kind::kNormal && kind != "constant" && !n["sd"])
          r.error(n, ctx, "missing key 'sd'");
        pop.params.emplace_back(name, d);
      }
    }
  }
  diag.throw_if_any("invalid operator population " + path);
  // Every operator the population can produce must validate: check the bounds' corners by
  // drawing a few seeded samples (cheap, catches e.g. a negative lower bound on a speed).
  std::mt19937_64 rng(1);
  for (int i = 0; i < 64; ++i) {
    const Diagnostics d = pop.draw(rng).validate(SourceLoc{path, 0, 0});
    if (!d.empty()) {
      throw ConfigError(std::string("operator population ") + path +
                            " draws operators that do not validate (tighten min/max)",
                        d);
    }
  }
  return pop;
}

OperatorModel::OperatorModel(const OperatorParams& params, const ApproachPlan& plan,
                             const aid::FeedbackParams& feedback, double dt, OperatorKind kind)
    : p_(params), plan_(plan), feedback_(feedback), dt_(dt), speed_(params.speed) {
  kind_ = kind;
  for (ConditionState& cs : conditions_) cs.trust = params.trust0;
  Diagnostics d = params.validate();
  d.append(plan.validate());
  if (!(dt > 0.0)) d.add(SourceLoc{}, "operator: dt must be > 0");
  d.throw_if_any("invalid operator");
}

const char* OperatorModel::phase() const noexcept {
  switch (phase_) {
    case Phase::kPlan:
      return "plan";
    case Phase::kMove:
      return "move";
    case Phase::kWait:
      return "wait";
    case Phase::kHold:
      return "hold";
    case Phase::kBackoff:
      return "backoff";
  }
  return "?";
}

void OperatorModel::start_trial(const Eigen::Isometry3d& wMgoal, std::uint64_t seed) noexcept {
  wMgoal_ = wMgoal;
  rng_.seed(seed);
  normal_.reset();
  phase_ = Phase::kPlan;
  waypoint_ = 0;
  tol_scale_ = 1.0;
  trial_factor_ = 1.0;
  collisions_seen_ = 0;
  submovements_ = 0;
  backups_ = 0;
  primary_ = true;
  have_seen_ = false;
  seen_speed_ = 0.0;
  force_.setZero();
  last_dir_ = Eigen::Vector2d::UnitX();
  percept_err_.setZero();
  clear_err_ = 0.0;
  sub_open_ = false;
  sub_collided_ = false;
  last_cue_t_ = -1e9;
  r_cue_prev_ = 0.0;
  speed_sum_ = 0.0;
  speed_count_ = 0;
  last_frame_t_ = -1e9;
}

OperatorModel::Memory OperatorModel::memory() const noexcept {
  Memory m;
  m.speed = speed_;
  std::copy(std::begin(conditions_), std::end(conditions_), std::begin(m.conditions));
  m.key = key_;
  return m;
}

void OperatorModel::restore(const Memory& memory) noexcept {
  speed_ = memory.speed;
  std::copy(std::begin(memory.conditions), std::end(memory.conditions), std::begin(conditions_));
  key_ = std::clamp(memory.key, 0, kMaxConditions - 1);
}

void OperatorModel::begin_condition(int key, bool aided) noexcept {
  key = std::clamp(key, 0, kMaxConditions - 1);
  ConditionState& cs = conditions_[key];
  if (!cs.used) {
    // A new condition (a new day in the paper): the evidence of the familiarization day, the
    // initial trust.
    const ConditionState& fam = conditions_[0];
    cs.events = key != 0 && fam.used ? fam.events : 0.0;
    cs.predicted = key != 0 && fam.used ? fam.predicted : 0.0;
    cs.trust = p_.trust0;
    cs.used = true;
  }
  cs.aided = aided;
  key_ = key;
}

double OperatorModel::risk(int key) const noexcept {
  const ConditionState& cs = conditions_[std::clamp(key, 0, kMaxConditions - 1)];
  return (p_.risk_prior + cs.events) / (p_.risk_prior + cs.predicted);
}

double OperatorModel::trust(int key) const noexcept {
  return conditions_[std::clamp(key, 0, kMaxConditions - 1)].trust;
}

double OperatorModel::perceived_factor() const noexcept {
  const ConditionState& cs = conditions_[key_];
  return risk(key_) * (cs.aided ? 1.0 - cs.trust * p_.aid_effect : 1.0);
}

void OperatorModel::observe(double predicted, bool event, bool warned, bool collision) noexcept {
  ConditionState& cs = conditions_[key_];
  cs.events += event ? 1.0 : 0.0;
  cs.predicted += predicted;
  if (cs.aided) {
    if (event && !collision && warned) ++cs.successes;
    if (collision && !warned) ++cs.failures;
  }
}

Eigen::Matrix3d OperatorModel::perceptual_covariance(const Eigen::Vector3d& p_w,
                                                     const Eigen::Isometry3d& wMe) const noexcept {
  Eigen::Matrix3d info = Eigen::Matrix3d::Zero();
  auto add = [&](const Eigen::Isometry3d& wMc) {
    const Eigen::Vector3d a = wMc.linear().col(2);
    const double dist = std::max((p_w - wMc.translation()).norm(), 0.05);
    const double lat = p_.percept_lateral * dist;
    const double dep = p_.depth_ratio * lat;
    const Eigen::Matrix3d aa = a * a.transpose();
    info += (Eigen::Matrix3d::Identity() - aa) / (lat * lat) + aa / (dep * dep);
  };
  if (perception_.has_scene_camera) add(perception_.wMc_scene);
  add(wMe * perception_.eMc_hand);
  return info.inverse();
}

double OperatorModel::clearance_at(const Eigen::Isometry3d& wMe,
                                   Eigen::Vector3d* closest) const noexcept {
  double best = kClearanceHorizon;
  if (perception_.geometry == nullptr) return best;
  const SceneGeometry& g = *perception_.geometry;
  int near[64];
  for (const Eigen::Vector3d& h : kHand) {
    const Eigen::Vector3d p = wMe * h;
    const int n = g.objects_near(p, kClearanceHorizon + kHandRadius, near, 64);
    for (int i = 0; i < n; ++i) {
      if (near[i] == target_object_) continue;
      const double dist = g.object_signed_distance(near[i], p) - kHandRadius;
      if (dist < best) {
        best = dist;
        if (closest) *closest = p;
      }
    }
  }
  return best;
}

double OperatorModel::speed_cap(const Eigen::Vector2d& u, const Percept& percept) const noexcept {
  // Device: the stylus cannot be displaced beyond its range, velocity = gain x displacement.
  double cap = 1e9;
  if (std::abs(u.x()) > 1e-9) cap = std::min(cap, p_.gain * p_.stylus_x / std::abs(u.x()));
  if (std::abs(u.y()) > 1e-9) cap = std::min(cap, p_.gain * p_.stylus_z / std::abs(u.y()));
  // Arm: joint velocities per unit tip velocity, already divided by the limits.
  const double worst =
      (percept.arm.col(0) * u.x() + percept.arm.col(1) * u.y()).cwiseAbs().maxCoeff();
  if (worst > 1e-9) cap = std::min(cap, 1.0 / worst);
  return cap;
}

double OperatorModel::predicted_probability(double distance, double v_peak, double clearance,
                                            double sigma_percept) const noexcept {
  // The operator's self-model: the signal-dependent motor noise it has (relative error
  // noise * v_peak / speed_ref of the amplitude) and its perceptual sd of the clearance.
  const double rel = p_.noise * v_peak / p_.speed_ref;
  const double sm = rel * distance;
  const double s = std::sqrt(sm * sm + sigma_percept * sigma_percept + 1e-12);
  return normal_tail(clearance / s);
}

double OperatorModel::optimal_speed(double distance, double width, double clearance,
                                    double sigma_percept, double v_cap) const noexcept {
  double best_v = v_cap, best = 1e300;
  const double lo = std::min(kMinSpeed, v_cap);
  for (int i = 0; i < kSpeedGrid; ++i) {
    const double v = lo * std::pow(v_cap / lo, static_cast<double>(i) / (kSpeedGrid - 1));
    const double mt = std::max({fitts(distance, width), kPeakFactor * distance / v, 0.2});
    const double vp = kPeakFactor * distance / mt;
    const double pc = std::min(
        1.0, predicted_probability(distance, vp, clearance, sigma_percept) * perceived_factor());
    const double cost = mt + perception_.penalty * pc;
    if (cost < best) {
      best = cost;
      best_v = v;
    }
  }
  return best_v;
}

void OperatorModel::finish_submovement(double t) noexcept {
  if (!sub_open_) return;
  sub_open_ = false;
  const bool event = sub_collided_ || sub_min_clear_ < p_.near_miss;
  const bool warned = t - last_cue_t_ <= p_.trust_window || sub_warned_;
  observe(sub_predicted_, event, warned, sub_collided_);
  sub_collided_ = false;
}

void OperatorModel::decide(double t, const Eigen::Isometry3d& wMe_seen, const Eigen::Vector3d& dp,
                           double aim, double dxz, double theta, double w, const Percept& percept,
                           double& speed) noexcept {
  const Eigen::Vector2d u = dxz > 1e-9 ? Eigen::Vector2d(dp.x(), dp.z()) / dxz : last_dir_;
  // Clearance along the planned motion (the hand carried along the sub-movement, orientation
  // kept), from the true scene, then seen through this look's perceptual error.
  Eigen::Isometry3d pose = wMe_seen;
  pose.translation() -= percept_err_;  // where the hand really is (the geometry is true)
  const Eigen::Vector3d step = pose.linear() * Eigen::Vector3d(aim * dp.x(), 0.0, aim * dp.z());
  double c_true = kClearanceHorizon;
  Eigen::Vector3d closest = pose.translation();
  for (int i = 0; i < kPathSamples; ++i) {
    Eigen::Isometry3d q = pose;
    q.translation() += step * (static_cast<double>(i) / (kPathSamples - 1));
    Eigen::Vector3d c;
    const double ci = clearance_at(q, &c);
    if (ci < c_true) {
      c_true = ci;
      closest = c;
    }
  }
  double sigma_p = 0.0;
  if (c_true < kClearanceHorizon) {
    Eigen::Vector3d n = closest - pose.translation();
    n = n.norm() > 1e-9 ? n.normalized() : Eigen::Vector3d::UnitZ();
    sigma_p = std::sqrt(std::max(0.0, n.dot(perceptual_covariance(closest, pose) * n)));
    clear_err_ = sigma_p * normal_(rng_);
  } else {
    clear_err_ = 0.0;
  }
  const double c_seen = std::max(1e-3, c_true + clear_err_);
  const double explore = exploring_ ? p_.explore : 1.0;
  // Caps: the device and the arm, the steering law on the free width (twice the clearance).
  // No preferred-speed ceiling: in free space the expected cost is flat above the Fitts-limited
  // speed, so the device's range is what stops the operator.
  double cap = std::min(speed_cap(u, percept), 2.0 * c_seen / p_.steer_tau);
  cap = std::max(cap, kMinSpeed);
  // Expected cost of each candidate peak speed, softmax choice.
  const double amp = aim * dxz;
  double cost[kSpeedGrid], v[kSpeedGrid], pnm[kSpeedGrid];
  double best = 1e300;
  const double lo = std::min(kMinSpeed, cap);
  for (int i = 0; i < kSpeedGrid; ++i) {
    v[i] = lo * std::pow(cap / lo, static_cast<double>(i) / (kSpeedGrid - 1));
    const double mt = std::max(
        {fitts(dp.norm(), w), kPeakFactor * amp / v[i], kPeakFactor * theta / p_.rate, 0.2});
    const double vp = kPeakFactor * amp / mt;
    const double pc =
        std::min(1.0, predicted_probability(amp, vp, c_seen, sigma_p) * perceived_factor());
    pnm[i] = predicted_probability(amp, vp, c_seen - p_.near_miss, sigma_p);
    cost[i] = mt + perception_.penalty * pc;
    best = std::min(best, cost[i]);
  }
  double total = 0.0;
  for (double& c : cost) {
    c = std::exp(-(c - best) / p_.choice_temp);
    total += c;
  }
  const double pick = uniform_(rng_) * total;
  int k = kSpeedGrid - 1;
  double acc = 0.0;
  for (int i = 0; i < kSpeedGrid; ++i) {
    acc += cost[i];
    if (pick <= acc) {
      k = i;
      break;
    }
  }
  speed = v[k] * explore;
  speed_sum_ += speed;
  ++speed_count_;
  sub_open_ = true;
  sub_collided_ = false;
  sub_warned_ = t - last_cue_t_ <= p_.trust_window;
  sub_predicted_ = pnm[k];
  sub_min_clear_ = 1e9;
}

void OperatorModel::end_trial(int collisions) noexcept {
  if (kind_ == OperatorKind::kDecision) {
    finish_submovement(last_t_);
    ConditionState& cs = conditions_[key_];
    // Trust (Lee & See 2004): towards 1 after each warned near-miss, towards 0 by the larger
    // step after each unwarned collision; applied once per trial.
    for (int i = 0; i < cs.successes; ++i) cs.trust += p_.trust_up * (1.0 - cs.trust);
    for (int i = 0; i < cs.failures; ++i) cs.trust -= p_.trust_down * cs.trust;
    cs.successes = cs.failures = 0;
    // Forgetting of the risk evidence (exponential forgetting of a conjugate estimate).
    cs.events *= p_.risk_discount;
    cs.predicted *= p_.risk_discount;
    return;
  }
  speed_ *= collisions == 0 ? 1.0 + p_.adapt_up : 1.0 - p_.adapt_down;
  speed_ = std::clamp(speed_, p_.speed_min, p_.speed_max);
}

Eigen::Vector3d OperatorModel::waypoint_position(int i) const noexcept {
  const double back = i < static_cast<int>(plan_.standoffs.size())
                          ? plan_.standoffs[static_cast<std::size_t>(i)]
                          : 0.0;
  return wMgoal_.translation() - back * wMgoal_.linear().col(0);
}

double OperatorModel::waypoint_tolerance(int i) const noexcept {
  const double w = i < static_cast<int>(plan_.tolerances.size())
                       ? plan_.tolerances[static_cast<std::size_t>(i)]
                       : plan_.final_tolerance;
  return w * tol_scale_;
}

void OperatorModel::errors(const Eigen::Isometry3d& wMe, int i, Eigen::Vector3d& dp,
                           Eigen::Vector2d& rot) const noexcept {
  dp = wMe.linear().transpose() * (waypoint_position(i) - wMe.translation());
  const Eigen::AngleAxisd aa(wMe.linear().transpose() * wMgoal_.linear());
  const Eigen::Vector3d dr = aa.angle() * aa.axis();
  rot = Eigen::Vector2d(dr.y(), dr.z());
  // Only x and z can be commanded: optionally (steer > 0) a lateral (tip y) offset is closed by
  // turning towards the waypoint while moving forward. On the final leg the goal's orientation
  // rules (a lateral miss is handled by backing up).
  if (p_.steer > 0.0 && i < static_cast<int>(plan_.standoffs.size()) &&
      dp.norm() > waypoint_tolerance(i))
    rot.y() += p_.steer * std::atan2(dp.y(), std::max(dp.x(), 0.05));
}

double OperatorModel::fitts(double distance, double width) const noexcept {
  return p_.fitts_a + p_.fitts_b * std::log2(distance / width + 1.0);
}

void OperatorModel::plan(double t, const Eigen::Isometry3d& wMe_true,
                         const Percept& percept) noexcept {
  const int last = static_cast<int>(plan_.standoffs.size());
  Eigen::Isometry3d wMe = wMe_true;
  if (kind_ == OperatorKind::kDecision) {
    // The previous sub-movement's outcome is in; a new look at the scene: the fused
    // perceptual error of the tip relative to what it is aimed at.
    finish_submovement(t);
    const Eigen::Matrix3d cov = perceptual_covariance(waypoint_position(waypoint_), wMe_true);
    const Eigen::LLT<Eigen::Matrix3d> llt(cov);
    const Eigen::Vector3d z(normal_(rng_), normal_(rng_), normal_(rng_));
    percept_err_ =
        llt.info() == Eigen::Success ? Eigen::Vector3d(llt.matrixL() * z) : Eigen::Vector3d::Zero();
    wMe.translation() += percept_err_;
  }
  for (int guard = 0; guard <= last; ++guard) {
    Eigen::Vector3d dp;
    Eigen::Vector2d rot;
    errors(wMe, waypoint_, dp, rot);
    const double w = waypoint_tolerance(waypoint_);
    const double axis_err =
        std::acos(std::clamp(wMe.linear().col(0).dot(wMgoal_.linear().col(0)), -1.0, 1.0));
    const double dxz_err = std::hypot(dp.x(), dp.z());
    if (waypoint_ == last && dxz_err < w && std::abs(dp.y()) > plan_.lateral_tolerance) {
      // At the goal but beside it: only x and z can be commanded, so back up to the stand-off
      // point and come in again, steering (what operators of this mode do).
      if (last > 0 && backups_ < kMaxBackups) {
        ++backups_;
        --waypoint_;
        primary_ = true;
        continue;
      }
    }
    // An intermediate waypoint also counts when x and z are there and the orientation is
    // aligned: what is left sideways cannot be commanded directly.
    const bool reached = waypoint_ < last
                             ? dp.norm() < w || (dxz_err < w && rot.norm() < plan_.angle_tolerance)
                             : dxz_err < w && std::abs(dp.y()) <= plan_.lateral_tolerance &&
                                   axis_err < plan_.angle_tolerance * tol_scale_;
    if (reached) {
      if (waypoint_ < last) {
        ++waypoint_;
        primary_ = true;
        continue;
      }
      phase_ = Phase::kHold;
      wait_start_ = t;
      return;
    }
    const double dxz = std::hypot(dp.x(), dp.z());
    const double theta = rot.norm();
    const double rate = p_.rate * pace();
    const double aim = primary_ && dp.norm() > 3.0 * w ? p_.undershoot : 1.0;
    double speed = speed_ * pace();
    if (kind_ == OperatorKind::kDecision) decide(t, wMe, dp, aim, dxz, theta, w, percept, speed);
    double mt = std::max(
        {fitts(dp.norm(), w), kPeakFactor * aim * dxz / speed, kPeakFactor * theta / rate, 0.2});
    // Signal-dependent noise: the relative error grows with the peak speed.
    const double v_peak = kPeakFactor * aim * dxz / mt;
    const double w_peak = kPeakFactor * theta / mt;
    const double rel = p_.noise * v_peak / p_.speed_ref;
    const double rel_rot = p_.noise * w_peak / p_.rate;
    gain_err_ = std::max(0.0, 1.0 + rel * normal_(rng_));
    dir_err_ = Eigen::Vector2d(rel * normal_(rng_), 0.0);  // angle of the x-z direction [rad]
    rot_gain_err_ = std::max(0.0, 1.0 + rel_rot * normal_(rng_));
    amp_ = aim * dxz * gain_err_;
    rot_amp_ = theta * rot_gain_err_;
    t0_ = t;
    mt_ = mt;
    phase_ = Phase::kMove;
    primary_ = false;
    ++submovements_;
    if (dxz > 1e-9) last_dir_ = Eigen::Vector2d(dp.x(), dp.z()) / dxz;
    return;
  }
  phase_ = Phase::kHold;
  wait_start_ = t;
}

Status OperatorModel::command(double t, const Percept& percept, bool aid_force,
                              model::Vector6& twist, Eigen::Vector3d& stylus) noexcept {
  twist.setZero();
  stylus.setZero();
  force_.setZero();
  if (!percept.wMe.matrix().allFinite() || !std::isfinite(t)) return Status::kNonFinite;
  if (have_seen_) seen_speed_ = (percept.wMe.translation() - last_seen_).norm() / dt_;
  last_seen_ = percept.wMe.translation();
  have_seen_ = true;
  last_t_ = t;
  const bool decision = kind_ == OperatorKind::kDecision;
  // What the operator sees of the tip: the decision model's look carries a perceptual error.
  Eigen::Isometry3d wMe = percept.wMe;
  if (decision) {
    wMe.translation() += percept_err_;
    // The aid's cue (force and sound) as noticed: a rising cue stops the sub-movement (the
    // operator lets go, waits and re-plans); recent cues count as warnings for trust.
    const double cue = std::isfinite(percept.r_cue) ? percept.r_cue : 0.0;
    if (cue > 1.0) {
      if (r_cue_prev_ <= 1.0 && phase_ == Phase::kMove) {
        phase_ = Phase::kWait;
        wait_start_ = t;
      }
      last_cue_t_ = t;
    }
    r_cue_prev_ = cue;
    // The outcome of the pending sub-movement as seen on the video (at its frame rate).
    if (sub_open_ && t - last_frame_t_ >= kFramePeriod - 1e-9) {
      last_frame_t_ = t;
      const double c = clearance_at(percept.wMe, nullptr) + clear_err_;
      sub_min_clear_ = std::min(sub_min_clear_, c);
    }
  }

  if (percept.collisions > collisions_seen_) {
    // A collision seen: abort and back off. Inside the approach corridor (past the first
    // waypoint along the goal's approach axis) the operator pulls straight back out to that
    // depth, keeping height and side, then starts the approach again from the first waypoint;
    // outside it, a short retreat along the reverse of the motion. Either way more cautiously.
    collisions_seen_ = percept.collisions;
    if (decision) {
      // The decision model's caution is its risk estimate, updated by this outcome now.
      if (!sub_open_) {  // no sub-movement pending (e.g. backing off): the collision alone
        sub_predicted_ = 0.0;
        sub_min_clear_ = 1e9;
        sub_warned_ = false;
        sub_open_ = true;
      }
      sub_collided_ = true;
      finish_submovement(t);
    } else {
      trial_factor_ *= p_.caution;
    }
    phase_ = Phase::kBackoff;
    t0_ = t;
    const Eigen::Vector3d axis = wMgoal_.linear().col(0);
    const double entry = plan_.standoffs.empty() ? p_.backoff : plan_.standoffs.front();
    const double depth = (wMe.translation() - wMgoal_.translation()).dot(axis) + entry;  // > 0: in
    Eigen::Vector2d away = -last_dir_;
    double dist = p_.backoff;
    if (depth > p_.backoff) {
      const Eigen::Vector3d back = wMe.linear().transpose() * (-depth * axis);
      const Eigen::Vector2d b(back.x(), back.z());
      if (b.norm() > 1e-6) {
        away = b.normalized();
        dist = b.norm();
      }
    }
    backoff_dir_ = away;
    amp_ = dist;
    mt_ = std::max(fitts(dist, 0.02), kPeakFactor * dist / (speed_ * pace()));
    waypoint_ = 0;
    primary_ = true;
  }

  Eigen::Vector2d v_xz = Eigen::Vector2d::Zero();  // tip x, z velocity intended [m/s]
  Eigen::Vector2d w_yz = Eigen::Vector2d::Zero();  // pitch, yaw rate [rad/s]
  switch (phase_) {
    case Phase::kPlan:
      plan(t, percept.wMe, percept);
      if (phase_ != Phase::kMove) break;
      [[fallthrough]];
    case Phase::kMove: {
      const double tau = (t - t0_) / mt_;
      if (tau >= 1.0) {
        phase_ = Phase::kWait;
        wait_start_ = t;
        break;
      }
      const double sdot = min_jerk_rate(tau) / mt_;
      // Continuous visual guidance of the direction (never reversing within a sub-movement);
      // the amplitude stays the planned one.
      Eigen::Vector3d dp;
      Eigen::Vector2d rot;
      errors(wMe, waypoint_, dp, rot);
      Eigen::Vector2d u(dp.x(), dp.z());
      if (u.norm() > 1e-6 && u.normalized().dot(last_dir_) > 0.0) {
        u.normalize();
        last_dir_ = u;
      } else {
        u = last_dir_;
      }
      const double c = std::cos(dir_err_.x()), s = std::sin(dir_err_.x());
      const Eigen::Vector2d ue(c * u.x() - s * u.y(), s * u.x() + c * u.y());
      v_xz = amp_ * sdot * ue;
      if (rot.norm() > 1e-9) w_yz = rot_amp_ * sdot * rot.normalized();
      break;
    }
    case Phase::kBackoff: {
      const double tau = (t - t0_) / mt_;
      if (tau >= 1.0) {
        phase_ = Phase::kWait;
        wait_start_ = t;
        break;
      }
      v_xz = amp_ * (min_jerk_rate(tau) / mt_) * backoff_dir_;
      break;
    }
    case Phase::kWait: {
      const double waited = t - wait_start_;
      if ((waited >= p_.delay_estimate + p_.reaction && seen_speed_ < p_.still_speed) ||
          waited > p_.max_wait + p_.delay_estimate) {
        phase_ = Phase::kPlan;
      }
      break;
    }
    case Phase::kHold:
      if (t - wait_start_ > plan_.hold + p_.delay_estimate) {
        // "There" but the task did not complete: aim tighter.
        tol_scale_ = std::max(0.25, 0.5 * tol_scale_);
        phase_ = Phase::kPlan;
      }
      break;
  }

  // Hybrid control mode: the stylus displacement the hand intends, the aid's force on it, and
  // the hand's yield (never past the origin).
  const Eigen::Vector3d intended(v_xz.x() / p_.gain, 0.0, v_xz.y() / p_.gain);
  Eigen::Vector3d dP = intended;
  if (aid_force && intended.norm() > 0.0) {
    aid::HapticForce hf;
    if (aid::haptic_force(feedback_, intended, percept.r_max, hf) == Status::kOk) {
      force_ = hf.prox;
      dP = intended + hf.prox / p_.stiffness;
      for (int i = 0; i < 3; ++i) {
        if (dP[i] * intended[i] < 0.0) dP[i] = 0.0;
      }
    }
  }
  stylus = dP;
  twist[0] = p_.gain * dP.x();
  twist[2] = p_.gain * dP.z();
  twist[4] = w_yz.x();
  twist[5] = w_yz.y();
  return Status::kOk;
}

}  // namespace skinaid::sim
