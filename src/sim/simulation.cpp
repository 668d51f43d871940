#include "skinaid/sim/simulation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <thread>

#include "skinaid/aid/replay.hpp"
#include "skinaid/core/clock.hpp"
#include "skinaid/core/run_log_reader.hpp"
#include "skinaid/model/kinematics.hpp"
#include "skinaid/perception/depth_mapper.hpp"
#include "skinaid/perception/depth_proximity.hpp"
#include "skinaid/sim/depth_render.hpp"

namespace skinaid::sim {

ScriptedCommands::ScriptedCommands(const std::string& path) {
  const RunLog log = RunLog::load(path);
  std::vector<std::string> need{"t"};
  for (const char* c : aid::kTwistColumns) need.push_back(c);
  log.require(need);
  const int ct = log.column("t");
  int cv[6];
  for (int i = 0; i < 6; ++i) cv[i] = log.column(aid::kTwistColumns[i]);
  for (std::size_t r = 0; r < log.rows(); ++r) {
    const double t = log.at(r, ct);
    if (!t_.empty() && !(t > t_.back())) {
      throw ConfigError(
          SourceLoc{path, 0, 0},
          "row " + std::to_string(r + 1) + ": time must increase, got " + std::to_string(t));
    }
    model::Vector6 v;
    for (int i = 0; i < 6; ++i) v[i] = log.at(r, cv[i]);
    t_.push_back(t);
    v_.push_back(v);
  }
  if (t_.empty()) throw ConfigError(SourceLoc{path, 0, 0}, "command file has no rows");
}

Status ScriptedCommands::command(double t, const model::Model&, const model::Data&,
                                 const Eigen::Isometry3d&, model::Vector6& twist,
                                 bool& done) noexcept {
  while (i_ + 1 < t_.size() && t >= t_[i_ + 1]) ++i_;
  twist = t < t_.front() ? model::Vector6::Zero() : v_[i_];
  done = t >= t_.back();
  return Status::kOk;
}

TargetApproach::TargetApproach(const Eigen::Isometry3d& wMgoal, const Params& params)
    : wMgoal_(wMgoal), p_(params) {}

Status TargetApproach::command(double, const model::Model&, const model::Data& data,
                               const Eigen::Isometry3d& wMb, model::Vector6& twist,
                               bool& done) noexcept {
  const Eigen::Isometry3d wMe = wMb * data.bMl.back();
  // Two phases, as a careful operator does: first to a stand-off point `standoff` metres back
  // along the goal's approach axis, then straight in.
  const Eigen::Vector3d standoff = wMgoal_.translation() - p_.standoff * wMgoal_.linear().col(0);
  if (!at_standoff_ && (standoff - wMe.translation()).norm() < p_.standoff_tolerance)
    at_standoff_ = true;
  const Eigen::Vector3d aim = at_standoff_ ? wMgoal_.translation() : standoff;
  // Error in the tip frame: position and rotation (axis-angle) towards the goal.
  const Eigen::Vector3d dp = wMe.linear().transpose() * (aim - wMe.translation());
  const Eigen::AngleAxisd aa(wMe.linear().transpose() * wMgoal_.linear());
  const Eigen::Vector3d dr = aa.angle() * aa.axis();
  pos_err_ = (wMe.linear().transpose() * (wMgoal_.translation() - wMe.translation())).norm();
  Eigen::Vector3d v = p_.gain * dp, w = p_.gain * dr;
  // The paper's operator commands x, z, pitch and yaw only: steer the approach axis (tip x)
  // towards the goal with yaw, so a lateral offset is closed by turning and moving forward.
  if (p_.steer && !at_standoff_ && dp.norm() > p_.position_tolerance)
    w.z() += p_.gain * std::atan2(dp.y(), std::max(dp.x(), 0.05));
  if (v.norm() > p_.max_speed) v *= p_.max_speed / v.norm();
  if (w.norm() > p_.max_rate) w *= p_.max_rate / w.norm();
  twist.head<3>() = v;
  twist.tail<3>() = w;
  // Done when the tip is there and its approach axis (x) points like the goal's; roll about the
  // approach axis is not commanded on the paper's arm and does not count.
  const double axis_err =
      std::acos(std::clamp(wMe.linear().col(0).dot(wMgoal_.linear().col(0)), -1.0, 1.0));
  done = pos_err_ < p_.position_tolerance && axis_err < p_.angle_tolerance;
  return Status::kOk;
}

Diagnostics SimulationParams::validate() const {
  Diagnostics d;
  const SourceLoc at{"simulation", 0, 0};
  for (auto [name, v] : {std::pair<const char*, double>{"control_rate", control_rate},
                         {"sensor_rate", sensor_rate},
                         {"log_rate", log_rate},
                         {"duration", duration}}) {
    if (!(v > 0.0) || !std::isfinite(v))
      d.add(at, std::string(name) + " must be > 0, got " + std::to_string(v));
  }
  if (sensor_rate > control_rate) d.add(at, "sensor_rate must not exceed control_rate");
  if (log_rate > control_rate) d.add(at, "log_rate must not exceed control_rate");
  d.append(sensors.validate(at));
  return d;
}

Simulation::Simulation(const Scene& scene, const model::Model& model,
                       const model::RobotConfig& robot, const skin::SkinLayout& layout,
                       const aid::AidParams& aid_params, const std::string& sensors_dir,
                       const SimulationParams& params)
    : scene_(scene),
      model_(model),
      robot_(robot),
      params_(params),
      data_(model),
      q_(Eigen::VectorXd::Zero(model.nq())) {
  params.validate().throw_if_any("invalid simulation parameters");
  geometry_ = std::make_unique<SceneGeometry>(scene_);
  skin_ = std::make_unique<SkinSimulator>(model, layout, *geometry_, sensors_dir, params.sensors);
  aid_ = std::make_unique<aid::AidController>(model, robot, layout, aid_params, sensors_dir);
  taxels_ = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(skin_->taxel_count()));
  prox_ = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(skin_->proximity_count()));
  qdot_ = Eigen::VectorXd::Zero(model.nq());
  contacts_ = skin_->make_report();
  res_ = aid_->make_result();
  sensor_every_ = std::max<std::size_t>(
      1, static_cast<std::size_t>(std::llround(params_.control_rate / params_.sensor_rate)));
  depth_prox_ = std::make_unique<perception::DepthProximity>(model, layout, sensors_dir);
  forward_kinematics(model_, data_, q_);
}

Simulation::~Simulation() = default;

namespace {
perception::MapperParams mapper_params(const DepthParams& p) {
  perception::MapperParams m;
  m.occupancy.resolution = p.resolution;
  m.leaf = p.leaf;
  m.padding = p.padding;
  m.discretize = p.discretize;
  m.window = p.window;
  return m;
}
}  // namespace

Diagnostics DepthParams::validate() const {
  Diagnostics d = camera.validate();
  d.append(mapper_params(*this).validate());
  const SourceLoc at{"depth", 0, 0};
  if (!(std::isfinite(rate) && rate >= 0.0 && rate <= camera.rate))
    d.add(at, "rate must be in [0, camera rate " + std::to_string(camera.rate) + "] Hz, got " +
                  std::to_string(rate));
  if (decimate < 1) d.add(at, "decimate must be >= 1, got " + std::to_string(decimate));
  if (!(std::isfinite(box_margin) && box_margin >= 0.0))
    d.add(at, "box_margin must be >= 0 m, got " + std::to_string(box_margin));
  return d;
}

const char* to_string(DistanceSource source) noexcept {
  return source == DistanceSource::kDepth ? "depth" : "geometry";
}

void Simulation::enable_depth(const DepthParams& params) {
  params.validate().throw_if_any("invalid depth perception parameters");
  const int link = params.mount.link.empty() ? -1 : model_.link_index(params.mount.link);
  if (!params.mount.link.empty() && link < 0)
    throw ConfigError(SourceLoc{"depth", 0, 0},
                      "depth camera mount: the robot has no link '" + params.mount.link + "'");
  const Eigen::Isometry3d bMl =
      link >= 0 ? data_.bMl[static_cast<std::size_t>(link)] : Eigen::Isometry3d::Identity();
  wMc_ = camera_pose(params.mount, scene_, bMl);  // throws for an unknown scene camera
  depth_link_ = link;
  Eigen::AlignedBox3d box = geometry_->scene_bounds();
  box.extend(wMc_.translation());
  box = Eigen::AlignedBox3d(box.min().array() - params.box_margin,
                            box.max().array() + params.box_margin);
  depth_ = params;
  depth_.camera = perception::decimated(params.camera, params.decimate);
  robot_pose_ = std::make_unique<perception::RobotGeometry>(model_);
  renderer_ = std::make_unique<DepthRenderer>(depth_.camera, *geometry_, 1, params.noise);
  mapper_ =
      std::make_unique<perception::DepthMapper>(depth_.camera, model_, box, mapper_params(params));
  depth_every_ =
      params.rate > 0.0
          ? std::max<std::size_t>(
                1, static_cast<std::size_t>(std::llround(params_.control_rate / params.rate)))
          : 0;
  depth_reach_ = std::max(0.30, 2.0 * distance_threshold_) + std::sqrt(3.0) * params.resolution;
  if (params.window > 0.0 && params.window < depth_reach_)
    throw ConfigError(SourceLoc{"depth", 0, 0},
                      "depth window " + std::to_string(params.window) +
                          " m is smaller than the farthest query from the arm (" +
                          std::to_string(depth_reach_) + " m)");
  update_exclusion();
}

void Simulation::set_distance_ignore(int object) noexcept {
  distance_ignore_ = object;
  update_exclusion();
}

void Simulation::set_distance_source(DistanceSource source) {
  if (source == DistanceSource::kDepth && !mapper_)
    throw ConfigError(SourceLoc{"simulation", 0, 0},
                      "distance source 'depth' needs the depth camera (enable_depth)");
  distance_source_ = source;
  update_exclusion();
}

void Simulation::update_exclusion() noexcept {
  if (!mapper_) return;
  Eigen::AlignedBox3d box;  // empty
  if (distance_source_ == DistanceSource::kDepth && distance_ignore_ >= 0 &&
      static_cast<std::size_t>(distance_ignore_) < scene_.objects.size()) {
    box = geometry_->bounds(distance_ignore_);
    const double pad = depth_.padding;
    box = Eigen::AlignedBox3d(box.min().array() - pad, box.max().array() + pad);
  }
  mapper_->set_exclusion(box);
}

void Simulation::depth_frame() noexcept {
  // A link-mounted camera moves with the arm; a scene camera stays where enable_depth put it.
  if (depth_link_ >= 0)
    wMc_ = scene_.wMb * data_.bMl[static_cast<std::size_t>(depth_link_)] * depth_.mount.lMc;
  robot_pose_->update(data_, scene_.wMb);
  const perception::DepthImage& img = renderer_->render(wMc_, robot_pose_.get());
  try {
    mapper_->process(img, wMc_, data_, scene_.wMb);
  } catch (...) {
    // PCL filters allocate; on allocation failure the map keeps its previous state.
  }
}

const char* to_string(AidMode mode) noexcept {
  switch (mode) {
    case AidMode::kOff:
      return "off";
    case AidMode::kLearned:
      return "learned";
    case AidMode::kDistance:
      return "distance";
  }
  return "?";
}

void Simulation::set_distance_threshold(double d0) {
  if (!(d0 > 0.0) || !std::isfinite(d0)) {
    throw ConfigError(SourceLoc{"simulation", 0, 0},
                      "distance threshold must be > 0 and finite, got " + std::to_string(d0));
  }
  distance_threshold_ = d0;
}

void Simulation::reset(const Eigen::VectorXd& q, std::uint64_t seed) {
  set_q(q);
  skin_->reset_events();
  skin_->reseed(seed);
  if (mapper_) {
    mapper_->clear();
    renderer_->reseed(seed ^ 0x9e3779b97f4a7c15ULL);
    depth_frame();
    depth_prox_->update(data_, scene_.wMb, mapper_->field(), prox_);
  }
  tick_ = 0;
  qdot_.setZero();
  taxels_.setZero();
  contacts_.count = 0;
  contacts_.new_events = 0;
  clearance_ = 0.0;
  distance_scale_ = 1.0;
}

Status Simulation::step(const model::Vector6& twist, const Eigen::Vector3d& stylus,
                        AidMode mode) noexcept {
  const double dt = 1.0 / params_.control_rate;
  skin_->simulate_contacts(data_, taxels_, &contacts_);
  const bool sensor_tick = tick_ % sensor_every_ == 0;
  if (mapper_ && depth_every_ > 0 && tick_ > 0 && tick_ % depth_every_ == 0) depth_frame();
  if (sensor_tick) {
    skin_->simulate_proximity(data_, prox_);
    if (mapper_) {
      // A windowed field follows the arm between frames (the depth inputs reach 0.30 m plus the
      // cone dilation; the clearance 2 d_0).
      mapper_->track(data_, scene_.wMb, depth_reach_);
      depth_prox_->update(data_, scene_.wMb, mapper_->field(), prox_);
    }
  }
  aid::AidInput in{q_, twist, taxels_, prox_};
  in.dt = dt;
  in.stylus_displacement = stylus;
  Status st = aid_->step(in, res_);
  switch (mode) {
    case AidMode::kOff:
      qdot_ = res_.stopped ? res_.qdot_out : res_.qdot_cmd;
      break;
    case AidMode::kLearned:
      qdot_ = res_.qdot_out;
      break;
    case AidMode::kDistance: {
      if (sensor_tick) {
        // MoveIt Servo checks collisions at its own (lower) rate and holds the scale between.
        clearance_ = distance_source_ == DistanceSource::kDepth
                         ? skin_->clearance(data_, mapper_->field(), 2.0 * distance_threshold_)
                         : skin_->clearance(data_, 2.0 * distance_threshold_, distance_ignore_);
        const double k = -std::log(0.001) / distance_threshold_;
        distance_scale_ = clearance_ < distance_threshold_
                              ? std::exp(k * (clearance_ - distance_threshold_))
                              : 1.0;
      }
      if (res_.stopped) {
        qdot_ = res_.qdot_out;
      } else {
        qdot_ = res_.qdot_cmd * distance_scale_;
      }
      break;
    }
  }
  if (output_ != nullptr && output_->apply(qdot_) != Status::kOk) {
    qdot_.setZero();
    if (st == Status::kOk) st = Status::kNonFinite;
  }
  for (int j = 0; j < model_.nq(); ++j) {
    q_[j] = std::clamp(q_[j] + qdot_[j] * dt, model_.q_lower()[j], model_.q_upper()[j]);
  }
  forward_kinematics(model_, data_, q_);
  ++tick_;
  return st;
}

void Simulation::set_q(const Eigen::VectorXd& q) {
  if (q.size() != model_.nq() || !q.allFinite()) {
    throw ConfigError(SourceLoc{"simulation", 0, 0},
                      "initial q must have " + std::to_string(model_.nq()) + " finite values");
  }
  q_ = q;
  forward_kinematics(model_, data_, q_);
}

std::vector<LogColumn> Simulation::log_columns() const {
  std::vector<LogColumn> c = aid::run_log_columns(*aid_, false);
  c.push_back({"r_max", "1"});
  c.push_back({"assisted", "1"});
  c.push_back({"contacts", "1"});
  for (const LogColumn& k : clamp_log_columns()) c.push_back(k);
  return c;
}

std::vector<LogColumn> Simulation::clamp_log_columns() {
  return {{"limiter_scale", "1"}, {"ssm_scale", "1"},   {"ssm_link", "1"},
          {"ssm_sensor", "1"},    {"ssm_contact", "1"}, {"clamp", "1"}};
}

std::size_t Simulation::write_clamp_log(double* row) const noexcept {
  return write_clamp_log(res_, row);
}

std::size_t Simulation::write_clamp_log(const aid::AidResult& res, double* row) noexcept {
  std::size_t c = 0;
  row[c++] = res.limiter_scale;
  row[c++] = res.ssm.scale;
  row[c++] = res.ssm.link;
  row[c++] = res.ssm.sensor;
  row[c++] = res.ssm.contact ? 1.0 : 0.0;
  row[c++] = static_cast<double>(static_cast<int>(res.clamp));
  return c;
}

SimulationSummary Simulation::run(CommandSource& source, RunLogWriter* log,
                                  const std::function<void(double, double)>& progress) {
  const double dt = 1.0 / params_.control_rate;
  const auto n_steps =
      static_cast<std::size_t>(std::llround(params_.duration * params_.control_rate));
  const auto log_every = std::max<std::size_t>(
      1, static_cast<std::size_t>(std::llround(params_.control_rate / params_.log_rate)));
  const auto progress_every = static_cast<std::size_t>(std::llround(params_.control_rate));
  std::vector<LogColumn> cols = log_columns();
  std::vector<double> row(cols.size(), 0.0);
  std::vector<double> ratios;
  ratios.reserve(n_steps);
  SimulationSummary s;
  model::Vector6 twist = model::Vector6::Zero();
  Eigen::VectorXd q_tick = q_;
  tick_ = 0;
  MonotonicClock wall;
  double t = 0.0;
  for (std::size_t k = 0; k < n_steps; ++k) {
    t = static_cast<double>(k) * dt;
    bool done = false;
    source.command(t, model_, data_, scene_.wMb, twist, done);
    if (done) {
      s.done = true;
      break;
    }
    q_tick = q_;
    if (step(twist, Eigen::Vector3d::Zero(), AidMode::kLearned) != Status::kOk) ++s.stops;
    s.collisions += contacts_.new_events;
    if (res_.assisted) s.time_assisted += dt;
    ratios.push_back(res_.r_max);
    ++s.steps;
    if (log != nullptr && k % log_every == 0) {
      std::size_t c = 0;
      row[c++] = t;
      for (int j = 0; j < model_.nq(); ++j) row[c++] = q_tick[j];
      for (int i = 0; i < 6; ++i) row[c++] = twist[i];
      for (Eigen::Index i = 0; i < taxels_.size(); ++i) row[c++] = taxels_[i];
      for (Eigen::Index i = 0; i < prox_.size(); ++i) row[c++] = prox_[i];
      row[c++] = res_.r_max;
      row[c++] = res_.assisted ? 1.0 : 0.0;
      row[c++] = contacts_.count;
      c += write_clamp_log(row.data() + c);
      if (log->write_row(row.data(), c) != Status::kOk) {
        throw ConfigError(SourceLoc{log->path(), 0, 0}, "cannot write the run log");
      }
    }
    if (progress && (k + 1) % progress_every == 0) progress(t + dt, params_.duration);
    if (params_.realtime) {
      const double ahead = (t + dt) - wall.now();
      if (ahead > 0) std::this_thread::sleep_for(std::chrono::duration<double>(ahead));
    }
  }
  s.duration = static_cast<double>(s.steps) * dt;
  if (!ratios.empty()) {
    std::sort(ratios.begin(), ratios.end());
    auto pct = [&](double p) {
      return ratios[std::min(ratios.size() - 1,
                             static_cast<std::size_t>(p * static_cast<double>(ratios.size())))];
    };
    s.r_p50 = pct(0.50);
    s.r_p90 = pct(0.90);
    s.r_p99 = pct(0.99);
    s.r_max = ratios.back();
  }
  return s;
}

}  // namespace skinaid::sim
