#include "skinaid/sim/experiment.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <map>
#include <memory>
#include <mutex>
#include <numeric>
#include <optional>
#include <random>
#include <set>
#include <thread>

#include "skinaid/aid/feedback.hpp"
#include "skinaid/aid/weight_set.hpp"
#include "skinaid/core/clock.hpp"
#include "skinaid/core/run_log.hpp"
#include "skinaid/core/yaml.hpp"
#include "skinaid/model/urdf_loader.hpp"
#include "skinaid/skin/layout_io.hpp"

namespace skinaid::sim {

namespace {

// splitmix64: independent, reproducible seeds from a tuple of integers.
std::uint64_t mix(std::uint64_t x) noexcept {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}
std::uint64_t seed_of(std::uint64_t base, std::initializer_list<std::uint64_t> parts) noexcept {
  std::uint64_t s = mix(base);
  for (std::uint64_t p : parts) s = mix(s ^ p);
  return s;
}

const char* const kConditionNames[] = {"none",       "learned", "distance",
                                       "pretrained", "fused",   "servo"};
constexpr int kConditions = 6;

}  // namespace

const char* to_string(Condition c) noexcept {
  return kConditionNames[static_cast<int>(c)];
}

bool parse_condition(const std::string& text, Condition& out) noexcept {
  for (int i = 0; i < kConditions; ++i) {
    if (text == kConditionNames[i]) {
      out = static_cast<Condition>(i);
      return true;
    }
  }
  return false;
}

std::vector<int> condition_order(int operator_index, int n) {
  // Williams design: first row 0, 1, n-1, 2, n-2, ...; row r adds r (mod n). For odd n the
  // mirrored rows follow, so every condition precedes every other equally often.
  std::vector<int> first;
  for (int k = 0, lo = 1, hi = n - 1; k < n; ++k) {
    if (k == 0) {
      first.push_back(0);
    } else if (k % 2 == 1) {
      first.push_back(lo++);
    } else {
      first.push_back(hi--);
    }
  }
  const int rows = n % 2 == 0 ? n : 2 * n;
  const int r = operator_index % rows;
  std::vector<int> order(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k)
    order[static_cast<std::size_t>(k)] = (first[static_cast<std::size_t>(k)] + r) % n;
  if (r >= n) std::reverse(order.begin(), order.end());
  return order;
}

Diagnostics ExperimentConfig::validate() const {
  Diagnostics d;
  const SourceLoc at{file, 0, 0};
  if (operators < 1) d.add(at, "operators must be >= 1");
  if (conditions.empty()) d.add(at, "conditions must not be empty");
  if (std::find(conditions.begin(), conditions.end(), reference) == conditions.end())
    d.add(at, std::string("reference '") + to_string(reference) + "' is not among the conditions");
  for (std::size_t i = 0; i < conditions.size(); ++i)
    for (std::size_t j = i + 1; j < conditions.size(); ++j)
      if (conditions[i] == conditions[j]) d.add(at, "conditions must not repeat");
  if (tasks.empty()) d.add(at, "tasks must not be empty");
  if (training_tasks.empty()) d.add(at, "training_tasks must not be empty");
  for (const PhaseSpec* p : {&familiarization, &training, &measured}) {
    if (p->sessions < 0 || p->repetitions < 0) d.add(at, "sessions and repetitions must be >= 0");
  }
  if (measured.sessions < 1 || measured.repetitions < 1)
    d.add(at, "measured needs at least one session with one repetition");
  if (pretrain_trials < 0) d.add(at, "pretrain_trials must be >= 0");
  if (!(timeout > 0.0)) d.add(at, "trial.timeout must be > 0");
  if (!(control_rate > 0.0) || !(sensor_rate > 0.0) || sensor_rate > control_rate)
    d.add(at, "trial: need 0 < sensor_rate <= control_rate");
  if (!(log_rate > 0.0) || log_rate > control_rate)
    d.add(at, "trial: need 0 < log_rate <= control_rate");
  if (!(distance_threshold > 0.0)) d.add(at, "distance.threshold must be > 0");
  const bool fused =
      std::find(conditions.begin(), conditions.end(), Condition::kFused) != conditions.end();
  if (fused && !depth.present) d.add(at, "condition fused needs a depth section (the camera)");
  if (distance_source == DistanceSource::kDepth && !depth.present)
    d.add(at, "distance.source depth needs a depth section (the camera)");
  if (depth.present) {
    if (depth.scene_camera.empty() == depth.link.empty())
      d.add(at, "depth: give exactly one of scene_camera and link");
    if (!(depth.rate >= 0.0)) d.add(at, "depth.rate must be >= 0 Hz");
    if (!(depth.resolution > 0.0)) d.add(at, "depth.resolution must be > 0 m");
    if (!(depth.leaf >= 0.0)) d.add(at, "depth.leaf must be >= 0 m");
    if (!(depth.window >= 0.0)) d.add(at, "depth.window must be >= 0 m");
    if (!(depth.padding >= 0.0)) d.add(at, "depth.padding must be >= 0 m");
    if (depth.decimate < 1) d.add(at, "depth.decimate must be >= 1");
    if (!(depth.fov_deg > 0.0 && depth.fov_deg < 180.0))
      d.add(at, "depth.fov_deg must be in (0, 180) deg");
  }
  if (servo.present) {
    if (!(servo.rate > 0.0) || servo.rate > control_rate)
      d.add(at, "servo.rate must be in (0, trial.control_rate] Hz");
    if (servo.decimate < 1) d.add(at, "servo.decimate must be >= 1");
    for (double x : {servo.tag_size, servo.lambda, servo.max_v, servo.max_w, servo.authority_v,
                     servo.authority_w, servo.engage})
      if (!(x > 0.0)) {
        d.add(at,
              "servo: tag_size, lambda, max_v, max_w, authority_v, authority_w, engage must "
              "be > 0");
        break;
      }
  }
  if (log_operator < 0 || log_operator > operators)
    d.add(at, "logs.operator must be 0 or an operator number");
  d.append(delay.validate(at));
  d.append(approach.validate(at));
  d.append(completion.validate(at));
  return d;
}

ExperimentConfig load_experiment_config(const std::string& path) {
  const YAML::Node root = load_yaml_file(path);
  Diagnostics diag;
  YamlReader r(path, diag);
  ExperimentConfig c;
  c.file = path;
  if (!r.expect_map(root, "experiment")) diag.throw_if_any("invalid experiment " + path);
  r.reject_unknown_keys(root, "experiment", {"name",      "description",    "seed",
                                             "scene",     "robot",          "layout",
                                             "aid",       "sensors",        "population",
                                             "operators", "conditions",     "reference",
                                             "tasks",     "training_tasks", "familiarization",
                                             "training",  "measured",       "pretrain_trials",
                                             "delay",     "trial",          "distance",
                                             "approach",  "completion",     "logs",
                                             "paper",     "depth",          "servo"});
  r.read(root, "name", "experiment", c.name);
  r.read_optional(root, "description", "experiment", c.description);
  int seed = 1;
  r.read_optional(root, "seed", "experiment", seed);
  if (seed < 0) r.error(root["seed"], "experiment.seed", "must be >= 0");
  c.seed = static_cast<std::uint64_t>(seed);
  auto path_of = [&](const char* key, std::string& out) {
    std::string rel;
    if (r.read(root, key, "experiment", rel)) out = resolve_relative(path, rel);
  };
  path_of("scene", c.scene);
  path_of("robot", c.robot);
  path_of("layout", c.layout);
  path_of("aid", c.aid);
  path_of("sensors", c.sensors);
  path_of("population", c.population);
  r.read(root, "operators", "experiment", c.operators);
  if (root["conditions"] && r.expect_sequence(root["conditions"], "experiment.conditions")) {
    c.conditions.clear();
    c.conditions_line = r.loc(root["conditions"]).line;
    for (const auto& n : root["conditions"]) {
      Condition cond;
      if (!n.IsScalar() || !parse_condition(n.as<std::string>(), cond)) {
        r.error(n, "experiment.conditions",
                "expected none, learned, distance, pretrained, fused or servo");
      } else {
        c.conditions.push_back(cond);
      }
    }
  }
  std::string ref = "none";
  r.read_optional(root, "reference", "experiment", ref);
  if (!parse_condition(ref, c.reference))
    r.error(root["reference"], "experiment.reference",
            "expected a condition name, got '" + ref + "'");
  auto int_list = [&](const char* key, std::vector<int>& out) {
    std::vector<double> v;
    if (!root[key]) return;
    if (!r.read(root, key, "experiment", v)) return;
    out.clear();
    for (double x : v) {
      if (x != std::floor(x) || x < 1) {
        r.error(root[key], std::string("experiment.") + key, "task ids must be integers >= 1");
        return;
      }
      out.push_back(static_cast<int>(x));
    }
  };
  int_list("tasks", c.tasks);
  c.training_tasks = c.tasks;
  int_list("training_tasks", c.training_tasks);
  auto phase = [&](const char* key, PhaseSpec& p) {
    const YAML::Node n = root[key];
    if (!n) return;
    const std::string ctx = std::string("experiment.") + key;
    if (!r.expect_map(n, ctx)) return;
    r.reject_unknown_keys(n, ctx, {"sessions", "repetitions"});
    r.read(n, "sessions", ctx, p.sessions);
    r.read(n, "repetitions", ctx, p.repetitions);
  };
  phase("familiarization", c.familiarization);
  phase("training", c.training);
  phase("measured", c.measured);
  r.read_optional(root, "pretrain_trials", "experiment", c.pretrain_trials);
  if (const YAML::Node n = root["delay"]; n && r.expect_map(n, "experiment.delay")) {
    r.reject_unknown_keys(n, "experiment.delay", {"mean", "sd", "cutoff", "command_share"});
    r.read(n, "mean", "experiment.delay", c.delay.mean);
    r.read(n, "sd", "experiment.delay", c.delay.sd);
    r.read_optional(n, "cutoff", "experiment.delay", c.delay.cutoff);
    r.read_optional(n, "command_share", "experiment.delay", c.delay.command_share);
  }
  if (const YAML::Node n = root["trial"]; n && r.expect_map(n, "experiment.trial")) {
    r.reject_unknown_keys(
        n, "experiment.trial",
        {"timeout", "control_rate", "sensor_rate", "log_rate", "rest_q", "sensor_noise"});
    r.read_optional(n, "timeout", "experiment.trial", c.timeout);
    r.read_optional(n, "control_rate", "experiment.trial", c.control_rate);
    r.read_optional(n, "sensor_rate", "experiment.trial", c.sensor_rate);
    r.read_optional(n, "log_rate", "experiment.trial", c.log_rate);
    r.read_optional(n, "rest_q", "experiment.trial", c.rest_q);
    r.read_optional(n, "sensor_noise", "experiment.trial", c.sensor_noise);
  }
  if (const YAML::Node n = root["distance"]; n && r.expect_map(n, "experiment.distance")) {
    r.reject_unknown_keys(n, "experiment.distance", {"threshold", "source"});
    r.read(n, "threshold", "experiment.distance", c.distance_threshold);
    std::string source = "geometry";
    r.read_optional(n, "source", "experiment.distance", source);
    if (source == "depth") {
      c.distance_source = DistanceSource::kDepth;
    } else if (source != "geometry") {
      r.error(n["source"], "experiment.distance",
              "source must be geometry or depth, got '" + source + "'");
    }
  }
  if (const YAML::Node n = root["depth"]; n && r.expect_map(n, "experiment.depth")) {
    const std::string ctx = "experiment.depth";
    r.reject_unknown_keys(
        n, ctx,
        {"camera", "scene_camera", "link", "lMc", "rate", "resolution", "leaf", "padding",
         "fov_deg", "noise", "discretize", "decimate", "window", "aid"});
    DepthConfig& d = c.depth;
    d.present = true;
    std::string rel;
    if (r.read(n, "camera", ctx, rel)) d.camera = resolve_relative(path, rel);
    if (n["link"]) {
      d.scene_camera.clear();
      r.read(n, "link", ctx, d.link);
    }
    r.read_optional(n, "scene_camera", ctx, d.scene_camera);
    if (const YAML::Node m = n["lMc"]; m && r.expect_map(m, ctx + ".lMc")) {
      r.reject_unknown_keys(m, ctx + ".lMc", {"xyz", "rpy"});
      std::vector<double> xyz{0, 0, 0}, rpy{0, 0, 0};
      r.read(m, "xyz", ctx + ".lMc", xyz);
      r.read(m, "rpy", ctx + ".lMc", rpy);
      if (xyz.size() == 3 && rpy.size() == 3) {
        d.lMc = pose_from_xyz_rpy({xyz[0], xyz[1], xyz[2]}, {rpy[0], rpy[1], rpy[2]});
      } else {
        r.error(m, ctx + ".lMc", "xyz and rpy need 3 values each");
      }
    }
    r.read_optional(n, "rate", ctx, d.rate);
    r.read_optional(n, "resolution", ctx, d.resolution);
    r.read_optional(n, "leaf", ctx, d.leaf);
    r.read_optional(n, "padding", ctx, d.padding);
    r.read_optional(n, "fov_deg", ctx, d.fov_deg);
    r.read_optional(n, "noise", ctx, d.noise);
    r.read_optional(n, "discretize", ctx, d.discretize);
    r.read_optional(n, "decimate", ctx, d.decimate);
    r.read_optional(n, "window", ctx, d.window);
    if (n["aid"] && r.read(n, "aid", ctx, rel)) d.aid = resolve_relative(path, rel);
  }
  if (const YAML::Node n = root["servo"]; n && r.expect_map(n, "experiment.servo")) {
    const std::string ctx = "experiment.servo";
    r.reject_unknown_keys(n, ctx,
                          {"camera", "camera_name", "rate", "decimate", "tag_size", "lambda",
                           "max_v", "max_w", "authority_v", "authority_w", "engage"});
    ServoAssistConfig& v = c.servo;
    v.present = true;
    std::string rel;
    if (n["camera"] && r.read(n, "camera", ctx, rel)) v.camera = resolve_relative(path, rel);
    r.read_optional(n, "camera_name", ctx, v.camera_name);
    r.read_optional(n, "rate", ctx, v.rate);
    r.read_optional(n, "decimate", ctx, v.decimate);
    r.read_optional(n, "tag_size", ctx, v.tag_size);
    r.read_optional(n, "lambda", ctx, v.lambda);
    r.read_optional(n, "max_v", ctx, v.max_v);
    r.read_optional(n, "max_w", ctx, v.max_w);
    r.read_optional(n, "authority_v", ctx, v.authority_v);
    r.read_optional(n, "authority_w", ctx, v.authority_w);
    r.read_optional(n, "engage", ctx, v.engage);
  }
  if (const YAML::Node n = root["approach"]; n && r.expect_map(n, "experiment.approach")) {
    const std::string ctx = "experiment.approach";
    r.reject_unknown_keys(n, ctx,
                          {"standoffs", "tolerances", "final_tolerance", "lateral_tolerance",
                           "angle_tolerance", "hold"});
    r.read_optional(n, "standoffs", ctx, c.approach.standoffs);
    r.read_optional(n, "tolerances", ctx, c.approach.tolerances);
    r.read_optional(n, "final_tolerance", ctx, c.approach.final_tolerance);
    r.read_optional(n, "lateral_tolerance", ctx, c.approach.lateral_tolerance);
    r.read_optional(n, "angle_tolerance", ctx, c.approach.angle_tolerance);
    r.read_optional(n, "hold", ctx, c.approach.hold);
  }
  if (const YAML::Node n = root["completion"]; n && r.expect_map(n, "experiment.completion")) {
    const std::string ctx = "experiment.completion";
    r.reject_unknown_keys(n, ctx,
                          {"finger_left", "finger_right", "pad_length", "height_margin",
                           "axis_fraction", "max_speed", "max_rate", "penalty", "episode_gap"});
    CompletionParams& p = c.completion;
    r.read_optional(n, "finger_left", ctx, p.finger_left);
    r.read_optional(n, "finger_right", ctx, p.finger_right);
    r.read_optional(n, "pad_length", ctx, p.pad_length);
    r.read_optional(n, "height_margin", ctx, p.height_margin);
    r.read_optional(n, "axis_fraction", ctx, p.axis_fraction);
    r.read_optional(n, "max_speed", ctx, p.max_speed);
    r.read_optional(n, "max_rate", ctx, p.max_rate);
    r.read_optional(n, "penalty", ctx, p.penalty);
    r.read_optional(n, "episode_gap", ctx, p.episode_gap);
  }
  if (const YAML::Node n = root["logs"]; n && r.expect_map(n, "experiment.logs")) {
    r.reject_unknown_keys(n, "experiment.logs", {"operator", "all"});
    r.read_optional(n, "operator", "experiment.logs", c.log_operator);
    r.read_optional(n, "all", "experiment.logs", c.log_all);
  }
  if (const YAML::Node n = root["paper"]; n && r.expect_map(n, "experiment.paper")) {
    const std::string ctx = "experiment.paper";
    r.reject_unknown_keys(n, ctx,
                          {"overall_relative_change", "overall_z", "overall_p", "tasks", "source"});
    r.read_optional(n, "overall_relative_change", ctx, c.paper.overall_relative_change);
    r.read_optional(n, "overall_z", ctx, c.paper.overall_z);
    r.read_optional(n, "overall_p", ctx, c.paper.overall_p);
    if (const YAML::Node t = n["tasks"]; t && r.expect_map(t, ctx + ".tasks")) {
      for (const auto& kv : t) {
        int task = 0;
        double z = 0.0, p = 1.0;
        try {
          task = kv.first.as<int>();
        } catch (const YAML::Exception&) {
          r.error(kv.first, ctx + ".tasks", "keys must be task numbers");
          continue;
        }
        r.read(kv.second, "z", ctx + ".tasks", z);
        r.read(kv.second, "p", ctx + ".tasks", p);
        c.paper.tasks.push_back({task, {z, p}});
      }
    }
  }
  diag.append(c.validate());
  diag.throw_if_any("invalid experiment " + path);
  return c;
}

namespace {

struct Command {
  model::Vector6 twist = model::Vector6::Zero();
  Eigen::Vector3d stylus = Eigen::Vector3d::Zero();
};

struct Seen {
  Eigen::Isometry3d wMe = Eigen::Isometry3d::Identity();
  int collisions = 0;
  double r_max = 0.0;
};

// The aided training of one condition (paper 4.3.5, 5.4): learning is on and the operator
// explores the aid until a clean trial in which the aid was felt for at least `comfort` seconds;
// then the operator ends the learning ("could decide when the training should be ended") and
// trains on with frozen weights at the normal speed.
struct TrainingState {
  bool ended = false;
  // Before a trial: whether it learns (rec.learning; the operator explores while it does).
  void begin(OperatorModel& op, bool learning_phase, TrialRecord& rec) noexcept {
    rec.learning = learning_phase && !ended;
    op.set_exploring(rec.learning);
  }
  void end(OperatorModel& op, const TrialRecord& rec) noexcept {
    const double comfort = op.params().comfort;
    if (rec.learning && comfort > 0.0 && rec.collisions == 0 &&
        rec.assisted_pct / 100.0 * rec.time_s >= comfort)
      ended = true;
    op.set_exploring(false);
  }
};

// Everything one worker needs for one operator (or the pretraining run).
class OperatorRun {
 public:
  // With `depth` (the fused condition or distance.source depth in the config): extra simulations
  // with the depth camera, so the other conditions do not pay for depth frames.
  struct DepthSetup {
    DepthParams params;
    skin::SkinLayout fused_layout;
    aid::AidParams fused_aid;
  };
  OperatorRun(const ExperimentConfig& c, const Scene& scene, const model::Model& model,
              const model::RobotConfig& robot, const skin::SkinLayout& layout,
              const aid::AidParams& aid_params, const OperatorParams& op,
              const DepthSetup* depth = nullptr, const AssistFactory* assist = nullptr)
      : c_(c),
        scene_(scene),
        layout_(layout),
        dt_(1.0 / c.control_rate),
        sim_(scene, model, robot, layout, aid_params, c.sensors, sim_params(c)),
        op_(op, c.approach, aid_params.feedback, 1.0 / c.control_rate),
        delay_(c.delay, 1.0 / c.control_rate, 1),
        commands_(static_cast<std::size_t>(std::ceil(5.0 * c.control_rate)) + 16),
        seen_(static_cast<std::size_t>(std::ceil(6.0 * c.control_rate)) + 16) {
    sim_.set_distance_threshold(c.distance_threshold);
    if (assist && *assist &&
        std::find(c.conditions.begin(), c.conditions.end(), Condition::kServo) !=
            c.conditions.end()) {
      assist_ = (*assist)(c, scene, robot);
      if (!assist_)
        throw ConfigError(SourceLoc{c.file, c.conditions_line, 0},
                          "condition servo: the assist factory returned no assist");
    }
    if (depth) {
      const bool fused = std::find(c.conditions.begin(), c.conditions.end(), Condition::kFused) !=
                         c.conditions.end();
      if (fused) {
        fused_ = std::make_unique<Simulation>(scene, model, robot, depth->fused_layout,
                                              depth->fused_aid, c.sensors, sim_params(c));
        fused_->enable_depth(depth->params);
      }
      if (c.distance_source == DistanceSource::kDepth) {
        distance_ = std::make_unique<Simulation>(scene, model, robot, layout, aid_params, c.sensors,
                                                 sim_params(c));
        distance_->set_distance_threshold(c.distance_threshold);
        distance_->enable_depth(depth->params);
        distance_->set_distance_source(DistanceSource::kDepth);
      }
    }
    rest_ = Eigen::VectorXd::Zero(model.nq());
    if (!c.rest_q.empty()) {
      if (static_cast<int>(c.rest_q.size()) != model.nq()) {
        throw ConfigError(SourceLoc{c.file, 0, 0},
                          "trial.rest_q has " + std::to_string(c.rest_q.size()) +
                              " values, the robot has " + std::to_string(model.nq()) + " joints");
      }
      for (int j = 0; j < model.nq(); ++j) rest_[j] = c.rest_q[static_cast<std::size_t>(j)];
    }
    ratios_.reserve(static_cast<std::size_t>(c.timeout * c.control_rate) + 2);
  }

  static SimulationParams sim_params(const ExperimentConfig& c) {
    SimulationParams p;
    p.control_rate = c.control_rate;
    p.sensor_rate = c.sensor_rate;
    p.log_rate = c.log_rate;
    p.duration = c.timeout;
    p.sensors.noise = c.sensor_noise;
    return p;
  }

  Simulation& sim() noexcept { return sim_; }
  //! The simulation that runs trials of condition `cond`.
  Simulation& sim(Condition cond) noexcept {
    if (cond == Condition::kFused && fused_) return *fused_;
    if (cond == Condition::kDistance && distance_) return *distance_;
    return sim_;
  }
  OperatorModel& op() noexcept { return op_; }

  std::vector<LogColumn> log_columns() {
    std::vector<LogColumn> cols{{"t", "s"}};
    const model::Model& m = sim_.aid().model();
    for (int j = 0; j < m.nq(); ++j)
      cols.push_back({"q:" + m.joints()[static_cast<std::size_t>(m.joint_of_dof(j))].name, "rad"});
    for (const char* n : {"op:vx", "op:vz"}) cols.push_back({n, "m/s"});
    for (const char* n : {"op:wy", "op:wz"}) cols.push_back({n, "rad/s"});
    for (const char* n : {"twist:vx", "twist:vy", "twist:vz"}) cols.push_back({n, "m/s"});
    for (const char* n : {"twist:wx", "twist:wy", "twist:wz"}) cols.push_back({n, "rad/s"});
    for (const char* n : {"tip:x", "tip:y", "tip:z"}) cols.push_back({n, "m"});
    for (const char* n : {"f_prox:x", "f_prox:y", "f_prox:z", "f_tot:x", "f_tot:y", "f_tot:z"})
      cols.push_back({n, "N"});
    cols.push_back({"r_max", "1"});
    cols.push_back({"assisted", "1"});
    cols.push_back({"contacts", "1"});
    cols.push_back({"delay", "s"});
    cols.push_back({"collisions", "1"});
    return cols;
  }

  // One trial; fills the record's outcome fields.
  void trial(Condition cond, bool learning, int task, std::uint64_t seed, TrialRecord& rec,
             RunLogWriter* log) {
    const SceneObject* target = scene_.target(task);
    TaskMonitor monitor(*target, c_.completion);
    const AidMode mode = cond == Condition::kNone       ? AidMode::kOff
                         : cond == Condition::kDistance ? AidMode::kDistance
                                                        : AidMode::kLearned;
    const bool feel = mode == AidMode::kLearned;
    Simulation& sim = this->sim(cond);
    CommandAssist* assist = cond == Condition::kServo ? assist_.get() : nullptr;
    if (cond == Condition::kServo && !assist)
      throw ConfigError(SourceLoc{c_.file, c_.conditions_line, 0},
                        "condition servo needs a command assist");
    if (assist) assist->start_trial(task, seed_of(seed, {4}));
    TrialView view_now;
    view_now.task = task;
    view_now.wMpregrasp = target->wMpregrasp;
    model::Vector6 blended = model::Vector6::Zero();
    std::size_t assist_ticks = 0;
    sim.aid().set_learning(learning);
    sim.set_distance_ignore(scene_.find(target->id));
    sim.reset(rest_, seed_of(seed, {1}));
    op_.start_trial(target->wMpregrasp, seed_of(seed, {2}));
    delay_.reset(seed_of(seed, {3}));
    commands_.clear();
    seen_head_ = 0;
    seen_count_ = 0;
    ratios_.clear();
    rec.collided.clear();
    rec.operator_speed = op_.speed();
    const auto n_steps = static_cast<std::size_t>(std::llround(c_.timeout * c_.control_rate));
    const auto log_every = std::max<std::size_t>(
        1, static_cast<std::size_t>(std::llround(c_.control_rate / c_.log_rate)));
    std::vector<double> row;
    if (log) row.resize(log->columns());
    const Eigen::Isometry3d& wMb = scene_.wMb;
    Eigen::Isometry3d wMe = wMb * sim.data().bMl.back();
    Command held;
    double perceived_t = -1.0, r_max_fb = 0.0;
    std::size_t assisted = 0;
    double force_sum = 0.0;
    bool done = false;
    std::size_t k = 0;
    for (; k < n_steps && !done; ++k) {
      const double t = static_cast<double>(k) * dt_;
      delay_.next();
      push_seen(Seen{wMe, monitor.collisions(), sim.result().r_max});
      // What the operator sees: the scene lagged by the reaction time and the feedback delay
      // (never going back in time); the force is felt after the feedback delay only.
      const double fb = delay_.feedback_delay();
      const double want = std::max(perceived_t, t - op_.params().reaction - fb);
      perceived_t = want;
      const Seen& view = seen_at(t - want);
      r_max_fb = seen_at(fb).r_max;
      Percept p;
      p.wMe = view.wMe;
      p.collisions = view.collisions;
      p.r_max = feel ? r_max_fb : 0.0;
      Command cmd;
      op_.command(t, p, feel, cmd.twist, cmd.stylus);
      commands_.push(t, cmd, delay_.command_delay());
      if (!commands_.latest(t, held)) held = Command{};
      if (assist) {
        // Robot side: the delayed operator twist blended with the assist's, then the aid.
        view_now.t = t;
        view_now.wMe = wMe;
        if (assist->twist(view_now, held.twist, blended) != Status::kOk) blended = held.twist;
        if (assist->active()) ++assist_ticks;
        sim.step(blended, held.stylus, mode);
      } else {
        sim.step(held.twist, held.stylus, mode);
      }
      const Eigen::Isometry3d next = wMb * sim.data().bMl.back();
      const double speed = (next.translation() - wMe.translation()).norm() / dt_;
      const double rate = Eigen::AngleAxisd(wMe.linear().transpose() * next.linear()).angle() / dt_;
      wMe = next;
      const bool contact = sim.contacts().count > 0;
      const int before = monitor.collisions();
      done = monitor.update(t + dt_, wMe, speed, rate, contact);
      if (monitor.collisions() > before && sim.contacts().count > 0) {
        // Name the episode by its deepest contact: link:object.
        const Contact* deepest = &sim.contacts().contacts[0];
        for (int i = 1; i < sim.contacts().count; ++i)
          if (sim.contacts().contacts[static_cast<std::size_t>(i)].depth > deepest->depth)
            deepest = &sim.contacts().contacts[static_cast<std::size_t>(i)];
        const std::string what =
            sim.aid().model().links()[static_cast<std::size_t>(deepest->link)].name + ":" +
            scene_.objects[static_cast<std::size_t>(deepest->object)].id;
        rec.collided += (rec.collided.empty() ? "" : ";") + what;
      }
      const aid::AidResult& res = sim.result();
      if (res.assisted) ++assisted;
      ratios_.push_back(res.r_max);
      if (contact) force_sum += sim.taxels().sum() * dt_;
      if (log && k % log_every == 0) {
        std::size_t col = 0;
        row[col++] = t;
        for (int j = 0; j < sim.q().size(); ++j) row[col++] = sim.q()[j];
        row[col++] = cmd.twist[0];
        row[col++] = cmd.twist[2];
        row[col++] = cmd.twist[4];
        row[col++] = cmd.twist[5];
        const model::Vector6& sent = assist ? blended : held.twist;  // what the aid got
        for (int i = 0; i < 6; ++i) row[col++] = sent[i];
        for (int i = 0; i < 3; ++i) row[col++] = wMe.translation()[i];
        aid::HapticForce hf;
        aid::haptic_force(sim.aid().params().feedback, cmd.stylus, feel ? r_max_fb : 0.0, hf);
        for (int i = 0; i < 3; ++i) row[col++] = hf.prox[i];
        for (int i = 0; i < 3; ++i) row[col++] = hf.total[i];
        row[col++] = res.r_max;
        row[col++] = res.assisted ? 1.0 : 0.0;
        row[col++] = sim.contacts().count;
        row[col++] = delay_.current();
        row[col++] = monitor.collisions();
        if (log->write_row(row.data(), col) != Status::kOk)
          throw ConfigError(SourceLoc{log->path(), 0, 0}, "cannot write the run log");
      }
    }
    const double t_end = static_cast<double>(k) * dt_;
    rec.completed = done;
    rec.time_s = done ? t_end : c_.timeout;
    rec.collisions = monitor.collisions();
    rec.penalty_s = monitor.penalty();
    rec.score_s = rec.time_s + rec.penalty_s;
    rec.assisted_pct = k > 0 ? 100.0 * static_cast<double>(assisted) / static_cast<double>(k) : 0.0;
    if (!ratios_.empty()) {
      const auto idx = static_cast<std::size_t>(0.9 * static_cast<double>(ratios_.size() - 1));
      std::nth_element(ratios_.begin(), ratios_.begin() + static_cast<std::ptrdiff_t>(idx),
                       ratios_.end());
      rec.r_max_p90 = ratios_[idx];
    }
    rec.collision_force_n = force_sum;
    rec.assist_pct =
        k > 0 ? 100.0 * static_cast<double>(assist_ticks) / static_cast<double>(k) : 0.0;
    rec.submovements = op_.submovements();
    rec.w_mean.clear();
    rec.w_max.clear();
    for (std::size_t l = 0; l < layout_.links.size(); ++l) {
      const aid::LinkNetwork& net = sim.aid().network(static_cast<int>(l));
      rec.w_mean.push_back(net.mean_weight());
      rec.w_max.push_back(net.max_weight());
    }
    op_.end_trial(rec.collisions);
  }

 private:
  void push_seen(const Seen& s) {
    seen_[seen_head_] = s;
    seen_head_ = (seen_head_ + 1) % seen_.size();
    seen_count_ = std::min(seen_count_ + 1, seen_.size());
  }
  // The entry `lag` seconds before the newest (the oldest kept when the lag is longer).
  const Seen& seen_at(double lag) const {
    auto back = static_cast<std::size_t>(std::max(0.0, std::round(lag / dt_)));
    back = std::min(back, seen_count_ - 1);
    return seen_[(seen_head_ + seen_.size() - 1 - back) % seen_.size()];
  }

  const ExperimentConfig& c_;
  const Scene& scene_;
  const skin::SkinLayout& layout_;
  double dt_;
  Simulation sim_;
  std::unique_ptr<Simulation> fused_, distance_;
  std::unique_ptr<CommandAssist> assist_;  // the servo condition's command assist
  OperatorModel op_;
  DelayProcess delay_;
  DelayLine<Command> commands_;
  std::vector<Seen> seen_;
  std::size_t seen_head_ = 0, seen_count_ = 0;
  std::vector<double> ratios_;
  Eigen::VectorXd rest_;
};

// The session plan of one phase: `reps` trials of every task per session, seeded order.
std::vector<int> session_tasks(const std::vector<int>& tasks, int reps, std::uint64_t seed) {
  std::vector<int> v;
  for (int r = 0; r < reps; ++r) v.insert(v.end(), tasks.begin(), tasks.end());
  std::mt19937_64 rng(seed);
  std::shuffle(v.begin(), v.end(), rng);
  return v;
}

OperatorParams nominal_operator(const OperatorPopulation& pop) {
  OperatorPopulation centre = pop;
  for (auto& [name, d] : centre.params) d.spread = 0.0;
  std::mt19937_64 rng(1);
  return centre.draw(rng);
}

}  // namespace

ExperimentResult run_experiment(const ExperimentConfig& c, const RunOptions& options) {
  MonotonicClock wall;
  ExperimentResult out;
  out.config = c;
  if (std::find(c.conditions.begin(), c.conditions.end(), Condition::kServo) !=
          c.conditions.end() &&
      !options.assist) {
    throw ConfigError(SourceLoc{c.file, c.conditions_line, 0},
                      "condition servo needs a command assist (the hand camera's visual servo): "
                      "run it with `skinaid experiment` or give RunOptions::assist");
  }
  const Scene scene = load_scene(c.scene);
  for (const std::vector<int>* list : {&c.tasks, &c.training_tasks}) {
    for (int t : *list) {
      if (scene.target(t) == nullptr) {
        throw ConfigError(SourceLoc{c.file, 0, 0},
                          "task " + std::to_string(t) + " has no target in scene " + c.scene);
      }
      TaskMonitor check(*scene.target(t), c.completion);  // throws for unsupported shapes
    }
  }
  const model::RobotConfig robot = model::robot_config_from(c.robot);
  const model::Model model = model::load_urdf_file(robot.urdf, robot.chain);
  const skin::SkinLayout layout = skin::load_layout_checked(c.layout);
  const aid::AidParams aid_params = aid::load_aid_params(c.aid);
  const OperatorPopulation pop = load_population(c.population);
  for (const auto& l : layout.links) out.links.push_back(l.link);
  // The depth camera (fused condition, depth distance): camera and parameters checked here, once.
  std::optional<OperatorRun::DepthSetup> depth_setup;
  if (c.depth.present) {
    OperatorRun::DepthSetup d;
    d.params.camera = perception::load_camera_model(c.depth.camera);
    d.params.mount.scene_camera = c.depth.scene_camera;
    d.params.mount.link = c.depth.link;
    d.params.mount.lMc = c.depth.lMc;
    d.params.rate = c.depth.rate;
    d.params.resolution = c.depth.resolution;
    d.params.leaf = c.depth.leaf;
    d.params.padding = c.depth.padding;
    d.params.noise = c.depth.noise;
    d.params.discretize = c.depth.discretize;
    d.params.decimate = c.depth.decimate;
    d.params.window = c.depth.window;
    // Problems of the section are reported at the experiment file, like the loader's.
    Diagnostics problems;
    const Diagnostics own = d.params.validate();
    for (const Diagnostic& item : own.items())
      problems.add(SourceLoc{c.file, 0, 0}, "depth: " + item.message);
    d.fused_layout = skin::with_depth_inputs(layout, c.depth.fov_deg);
    d.fused_aid = c.depth.aid.empty() ? aid_params : aid::load_aid_params(c.depth.aid);
    const Diagnostics fit = d.fused_aid.validate_for(d.fused_layout);
    for (const Diagnostic& item : fit.items())
      problems.add(SourceLoc{c.file, 0, 0},
                   "depth.aid (" + (c.depth.aid.empty() ? c.aid : c.depth.aid) +
                       ") does not suit the layout with depth inputs: " + item.message);
    problems.throw_if_any("invalid depth section in " + c.file);
    depth_setup = std::move(d);
  }

  // Operators and their condition orders.
  std::mt19937_64 pop_rng(seed_of(c.seed, {100}));
  for (int i = 0; i < c.operators; ++i) {
    OperatorParams op = pop.draw(pop_rng);
    op.delay_estimate = c.delay.mean;  // practised on the same link (familiarization)
    out.operators.push_back(op);
    std::vector<Condition> order;
    for (int k : condition_order(i, static_cast<int>(c.conditions.size())))
      order.push_back(c.conditions[static_cast<std::size_t>(k)]);
    out.orders.push_back(order);
  }

  // The plan: every trial of every operator, so progress has a total.
  struct Planned {
    TrialRecord rec;
    bool learning = false;
  };
  std::vector<std::vector<Planned>> plans(static_cast<std::size_t>(c.operators));
  for (int i = 0; i < c.operators; ++i) {
    auto& plan = plans[static_cast<std::size_t>(i)];
    auto add_phase = [&](Condition cond, int order, const char* phase, const PhaseSpec& spec,
                         const std::vector<int>& tasks, bool learning) {
      for (int s = 1; s <= spec.sessions; ++s) {
        // Common random numbers: the same operator meets the same task order and the same
        // noise in every condition (session by session), so conditions differ only by what the
        // robot does and by how the operator has adapted: a paired comparison.
        const std::uint64_t sseed =
            seed_of(c.seed, {static_cast<std::uint64_t>(i), static_cast<std::uint64_t>(phase[0]),
                             static_cast<std::uint64_t>(s)});
        const std::vector<int> order_tasks = session_tasks(tasks, spec.repetitions, sseed);
        std::map<int, int> reps_seen;  // task -> repetitions so far in this session
        for (std::size_t k = 0; k < order_tasks.size(); ++k) {
          Planned p;
          p.rec.operator_id = i + 1;
          p.rec.condition = cond;
          p.rec.order = order;
          p.rec.phase = phase;
          p.rec.session = s;
          p.rec.trial = static_cast<int>(k) + 1;
          p.rec.task = order_tasks[k];
          p.rec.repetition = ++reps_seen[p.rec.task] + (s - 1) * spec.repetitions;
          p.rec.seed = seed_of(sseed, {k});
          p.learning = learning;
          plan.push_back(p);
        }
      }
    };
    add_phase(Condition::kNone, 0, "familiarize", c.familiarization, c.training_tasks, false);
    int order = 0;
    for (Condition cond : out.orders[static_cast<std::size_t>(i)]) {
      ++order;
      const bool aided = cond == Condition::kLearned || cond == Condition::kPretrained ||
                         cond == Condition::kFused || cond == Condition::kServo;
      add_phase(cond, order, "train", c.training, c.training_tasks, aided);
      add_phase(cond, order, "measure", c.measured, c.tasks, false);
    }
  }
  std::size_t total = 0;
  for (const auto& p : plans) total += p.size();

  // Pretrained weights: the nominal operator on the training tasks, learning on.
  const bool need_pretrain = std::find(c.conditions.begin(), c.conditions.end(),
                                       Condition::kPretrained) != c.conditions.end();
  aid::WeightSet pretrained = aid::empty_weight_set(layout, "pretrained");
  if (need_pretrain && c.pretrain_trials > 0) {
    OperatorParams nominal = nominal_operator(pop);
    nominal.delay_estimate = c.delay.mean;
    OperatorRun run(c, scene, model, robot, layout, aid_params, nominal);
    run.sim().aid().reset_weights();
    TrainingState training;
    for (int k = 0; k < c.pretrain_trials; ++k) {
      TrialRecord rec;
      const int task = c.training_tasks[static_cast<std::size_t>(k) % c.training_tasks.size()];
      training.begin(run.op(), true, rec);
      run.trial(Condition::kLearned, rec.learning, task,
                seed_of(c.seed, {200, static_cast<std::uint64_t>(k)}), rec, nullptr);
      training.end(run.op(), rec);
    }
    pretrained = run.sim().aid().weights("pretrained");
  }

  // Workers: one operator at a time each; results stay in operator order.
  int jobs =
      options.jobs > 0 ? options.jobs : static_cast<int>(std::thread::hardware_concurrency());
  jobs = std::clamp(jobs, 1, c.operators);
  out.jobs = jobs;
  std::atomic<int> next{0};
  std::atomic<std::size_t> done{0};
  std::mutex progress_mutex;
  std::vector<std::string> errors(static_cast<std::size_t>(c.operators));
  auto worker = [&] {
    for (int i = next++; i < c.operators; i = next++) {
      auto& plan = plans[static_cast<std::size_t>(i)];
      try {
        OperatorRun run(c, scene, model, robot, layout, aid_params,
                        out.operators[static_cast<std::size_t>(i)],
                        depth_setup ? &*depth_setup : nullptr, &options.assist);
        Condition current = Condition::kNone;
        bool first = true;
        TrainingState training;
        std::set<std::pair<Condition, int>> logged;  // (condition, task) with a measured log
        for (Planned& p : plan) {
          // Each condition starts from its own weights.
          if (first || p.rec.condition != current) {
            if (p.rec.condition == Condition::kPretrained) {
              run.sim().aid().set_weights(pretrained);
            } else {
              run.sim(p.rec.condition).aid().reset_weights();
            }
            current = p.rec.condition;
            first = false;
            training = TrainingState{};
          }
          std::unique_ptr<RunLogWriter> log;
          const std::pair<Condition, int> key{p.rec.condition, p.rec.task};
          if (!options.logs_dir.empty() && p.rec.operator_id == c.log_operator &&
              ((p.rec.phase == "measure" && !logged.count(key)) || c.log_all)) {
            logged.insert(key);
            p.rec.log_file = "op" + std::to_string(p.rec.operator_id) + "-" +
                             to_string(p.rec.condition) + "-task" + std::to_string(p.rec.task);
            if (c.log_all)
              p.rec.log_file += "-" + p.rec.phase + "-s" + std::to_string(p.rec.session) + "-t" +
                                std::to_string(p.rec.trial);
            p.rec.log_file += ".csv";
            log = std::make_unique<RunLogWriter>(
                options.logs_dir + "/" + p.rec.log_file, run.log_columns(),
                std::vector<std::pair<std::string, std::string>>{
                    {"produced_by", "skinaid experiment"},
                    {"experiment", c.name},
                    {"operator", std::to_string(p.rec.operator_id)},
                    {"condition", to_string(p.rec.condition)},
                    {"task", std::to_string(p.rec.task)},
                    {"seed", std::to_string(p.rec.seed)}});
          }
          training.begin(run.op(), p.learning, p.rec);
          run.trial(p.rec.condition, p.rec.learning, p.rec.task, p.rec.seed, p.rec, log.get());
          training.end(run.op(), p.rec);
          if (log) log->flush();
          const std::size_t n = ++done;
          if (options.progress) {
            std::lock_guard<std::mutex> lock(progress_mutex);
            options.progress(n, total);
          }
        }
      } catch (const std::exception& e) {
        errors[static_cast<std::size_t>(i)] = e.what();
      }
    }
  };
  std::vector<std::thread> threads;
  for (int j = 1; j < jobs; ++j) threads.emplace_back(worker);
  worker();
  for (auto& t : threads) t.join();
  for (std::size_t i = 0; i < errors.size(); ++i) {
    if (!errors[i].empty()) {
      throw ConfigError(SourceLoc{c.file, 0, 0},
                        "operator " + std::to_string(i + 1) + ": " + errors[i]);
    }
  }
  for (auto& plan : plans)
    for (Planned& p : plan) out.trials.push_back(std::move(p.rec));
  out.wall_s = wall.now();
  return out;
}

}  // namespace skinaid::sim
