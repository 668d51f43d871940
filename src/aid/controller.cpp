#include "skinaid/aid/controller.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>

#include "skinaid/aid/limiter.hpp"
#include "skinaid/model/kinematics.hpp"
#include "skinaid/skin/layout_io.hpp"

namespace skinaid::aid {

namespace {
constexpr double kNegInf = -std::numeric_limits<double>::infinity();
}  // namespace

AidController::AidController(const model::Model& model, const model::RobotConfig& robot,
                             const skin::SkinLayout& layout, const AidParams& params,
                             const std::string& sensors_dir)
    : model_(model),
      robot_(robot),
      layout_(layout),
      params_(params),
      learning_(params.learning.enabled),
      data_(model),
      inverse_(model, robot.inverse) {
  params.validate_for(layout).throw_if_any("aid parameters do not suit layout '" + layout.name +
                                           "'");
  layout.validate_against(model).throw_if_any("layout '" + layout.name + "' does not fit robot '" +
                                              model.name() + "'");
  responses_ = skin::load_layout_responses(layout_, sensors_dir);
  for (const auto& l : layout_.links) {
    chain_link_.push_back(model.link_index(l.link));
    taxel_offset_.push_back(taxels_total_);
    prox_offset_.push_back(prox_total_);
    taxels_total_ += static_cast<int>(l.taxels.size());
    prox_total_ += static_cast<int>(l.proximity.size());
    for (const auto& t : l.taxels) taxel_names_.push_back(t.id);
    for (const auto& p : l.proximity) {
      const skin::ResponseModel& rm = responses_.at(prox_names_.size());
      prox_names_.push_back(p.id);
      const double near = std::max(rm.near_signal(), rm.signal_at_min());
      const double far = rm.far_signal();
      p_far_.push_back(far);
      p_inv_span_.push_back(near != far ? 1.0 / (near - far) : 0.0);
    }
    nets_.emplace_back(l, layout_.connectivity, params_.learning, params_.ratio);
    ratios_.emplace_back(l);
    // Extension B: the proximity sensor at the virtual sensor's pose (1 mm, ~1 deg), if any.
    for (const auto& v : l.virtual_sensors) {
      int found = -1;
      for (std::size_t j = 0; j < l.proximity.size(); ++j) {
        if ((l.proximity[j].position - v.position).norm() < 1e-3 &&
            l.proximity[j].direction.normalized().dot(v.direction.normalized()) > 0.9998) {
          found = prox_offset_.back() + static_cast<int>(j);
          break;
        }
      }
      colocated_.push_back(found);
    }
  }
  c_ = Eigen::VectorXd::Zero(taxels_total_);
  p_ = Eigen::VectorXd::Zero(prox_total_);
  std::size_t max_q = 0;
  for (const auto& l : layout_.links) max_q = std::max(max_q, l.virtual_sensors.size());
  ttc_distance_ = Eigen::VectorXd::Constant(static_cast<Eigen::Index>(max_q),
                                            std::numeric_limits<double>::infinity());
  chain_ratio_ =
      Eigen::VectorXd::Constant(static_cast<Eigen::Index>(model.links().size()), kNegInf);
  audio_ = std::make_unique<AudioCue>(params_.audio);
  ssm_ = std::make_unique<SsmEnvelope>(layout_, responses_, params_.ssm);
  ssm_twist_ = Eigen::Matrix<double, 6, Eigen::Dynamic>::Zero(
      6, static_cast<Eigen::Index>(layout_.links.size()));
}

AidResult AidController::make_result() const {
  AidResult r;
  r.qdot_cmd = Eigen::VectorXd::Zero(model_.nq());
  r.qdot_out = Eigen::VectorXd::Zero(model_.nq());
  r.link_r_max =
      Eigen::VectorXd::Constant(static_cast<Eigen::Index>(layout_.links.size()), kNegInf);
  return r;
}

void AidController::stop(AidResult& out) noexcept {
  if (params_.ssm.enabled) ssm_->commit(0.0, step_dt_);  // the arm is held: nothing travelled
  out.limiter_scale = 0.0;
  out.ssm = SsmResult{};
  out.ssm.scale = 0.0;
  out.clamp = Clamp::kNone;
  out.qdot_out.setZero();
  out.qdot_cmd.setZero();
  out.r_max = 0.0;
  out.assisted = false;
  out.limiting_link = out.limiting_sensor = -1;
  out.force = HapticForce{};
  out.stopped = true;
}

Status AidController::step(const AidInput& in, AidResult& out) noexcept {
  const int n = model_.nq();
  if (out.qdot_out.size() != n || out.qdot_cmd.size() != n ||
      out.link_r_max.size() != static_cast<Eigen::Index>(layout_.links.size())) {
    return Status::kSizeMismatch;  // out was not made by make_result(); nothing to zero safely
  }
  // 1. inputs
  if (in.q.size() != n || in.taxels.size() != taxels_total_ || in.proximity.size() != prox_total_ ||
      (in.joint_command != nullptr && in.joint_command->size() != n)) {
    stop(out);
    return Status::kSizeMismatch;
  }
  if (!in.q.allFinite() || !in.taxels.allFinite() || !in.proximity.allFinite() ||
      !in.stylus_displacement.allFinite() || !std::isfinite(in.dt) || in.dt < 0.0 ||
      (in.joint_command != nullptr ? !in.joint_command->allFinite() : !in.twist.allFinite())) {
    stop(out);
    return Status::kNonFinite;
  }
  out.stopped = false;
  step_dt_ = in.dt;
  // 2. forward kinematics
  if (model::forward_kinematics(model_, data_, in.q) != Status::kOk) {
    stop(out);
    return Status::kNonFinite;
  }
  // 3. inverse kinematics
  if (in.joint_command != nullptr) {
    out.qdot_cmd = *in.joint_command;
    out.inverse_status = Status::kOk;
  } else {
    out.inverse_status =
        inverse_.solve(model_, data_, in.twist, robot_.task_frame, robot_.task_rows, out.qdot_cmd);
    if (out.inverse_status != Status::kOk && out.inverse_status != Status::kJointLimit) {
      stop(out);
      return out.inverse_status;
    }
  }
  // 4. inputs and link networks
  out.collision = false;
  for (int i = 0; i < taxels_total_; ++i) {
    c_[i] = params_.inputs.taxel_scale * in.taxels[i];
    if (c_[i] > params_.inputs.collision_threshold) out.collision = true;
  }
  if (params_.inputs.proximity == ProximityInput::kNormalized) {
    const double* far = p_far_.data();
    const double* inv_span = p_inv_span_.data();
    for (int j = 0; j < prox_total_; ++j) {
      const double v = (in.proximity[j] - far[j]) * inv_span[j];
      p_[j] = v > 0.0 ? (v < 1.0 ? v : 1.0) : 0.0;  // clamp to [0, 1]
    }
  } else {
    p_ = in.proximity;
  }
  out.r_max = kNegInf;
  out.limiting_link = out.limiting_sensor = -1;
  chain_ratio_.setConstant(kNegInf);
  int vbase = 0;  // global virtual sensor index of this link's first
  for (std::size_t l = 0; l < nets_.size(); ++l) {
    LinkNetwork& net = nets_[l];
    const auto c = c_.segment(taxel_offset_[l], net.n());
    const auto p = p_.segment(prox_offset_[l], net.m());
    net.evaluate(c, p);
    if (learning_) net.learn(p, in.dt);
    if (!net.e().allFinite()) {
      stop(out);
      return Status::kNonFinite;
    }
    // 5. proximity ratios: the link frame's twist under qdot_cmd, in the link frame.
    const int ml = chain_link_[l];
    model::Vector6 tw;
    model::point_velocity(model_, data_, ml, Eigen::Vector3d::Zero(), out.qdot_cmd, tw);
    const Eigen::Matrix3d Rt = data_.bMl[static_cast<std::size_t>(ml)].linear().transpose();
    int best = -1;
    // A non-finite ratio (or twist) stops the arm: skipping it in the maximum would let the
    // motion continue as if the sensor saw nothing.
    if (!tw.allFinite() || ratios_[l].evaluate(Rt * tw.head<3>(), Rt * tw.tail<3>(), net.e(),
                                               params_.ratio, best) != Status::kOk) {
      stop(out);
      return Status::kNonFinite;
    }
    if (params_.ttc.enabled) {
      for (int k = 0; k < net.q(); ++k) {
        const int j = colocated_[static_cast<std::size_t>(vbase + k)];
        double dist = std::numeric_limits<double>::infinity();
        if (j >= 0) {
          const auto& rm = responses_.at(static_cast<std::size_t>(j));
          double d = 0.0;
          if (rm.distance(in.proximity[j], d) == Status::kOk) dist = d;
        }
        ttc_distance_[k] = dist;
      }
      if (ratios_[l].apply_ttc(ttc_distance_.head(net.q()), params_.ttc, best) != Status::kOk) {
        stop(out);
        return Status::kNonFinite;
      }
    }
    vbase += net.q();
    const double lr = best >= 0 ? ratios_[l].r()[best] : kNegInf;
    out.link_r_max[static_cast<Eigen::Index>(l)] = lr;
    chain_ratio_[ml] = std::max(chain_ratio_[ml], lr);
    if (lr > out.r_max) {
      out.r_max = lr;
      out.limiting_link = static_cast<int>(l);
      out.limiting_sensor = best;
    }
  }
  if (out.limiting_link < 0) out.r_max = 0.0;
  // 6. limiter
  out.assisted = out.r_max > 1.0;
  const Status ls = params_.limiter.mode == LimiterMode::kGlobal
                        ? limit_global(out.qdot_cmd, out.r_max, out.qdot_out)
                        : limit_per_link(model_, out.qdot_cmd, chain_ratio_, out.qdot_out);
  if (ls != Status::kOk) {
    stop(out);
    return ls;
  }
  out.limiter_scale = out.assisted ? 1.0 / out.r_max : 1.0;
  // 6b. speed and separation envelope on the limited velocity
  out.ssm = SsmResult{};
  if (params_.ssm.enabled) {
    for (std::size_t l = 0; l < nets_.size(); ++l) {
      const int ml = chain_link_[l];
      model::Vector6 tw;
      model::point_velocity(model_, data_, ml, Eigen::Vector3d::Zero(), out.qdot_out, tw);
      const Eigen::Matrix3d Rt = data_.bMl[static_cast<std::size_t>(ml)].linear().transpose();
      ssm_twist_.col(static_cast<Eigen::Index>(l)).head<3>() = Rt * tw.head<3>();
      ssm_twist_.col(static_cast<Eigen::Index>(l)).tail<3>() = Rt * tw.tail<3>();
    }
    const Status ss =
        ssm_->evaluate(ssm_twist_, in.proximity, c_, params_.inputs.collision_threshold, out.ssm);
    if (ss != Status::kOk) {
      stop(out);
      return ss;
    }
    if (out.ssm.scale < 1.0) out.qdot_out *= out.ssm.scale;
    ssm_->commit(out.ssm.scale, in.dt);
  }
  out.clamp = static_cast<Clamp>((out.assisted ? 1 : 0) | (out.ssm.scale < 1.0 ? 2 : 0));
  // 7. feedback
  haptic_force(params_.feedback, in.stylus_displacement, out.r_max, out.force);
  audio_->update(out.r_max, out.collision);
  out.cue = audio_->state();
  return Status::kOk;
}

WeightSet AidController::weights(const std::string& scenario) const {
  WeightSet s = empty_weight_set(layout_, scenario);
  s.robot = model_.name();
  s.learning = params_.learning;
  for (std::size_t l = 0; l < nets_.size(); ++l) s.links[l].w = nets_[l].weights();
  return s;
}

void AidController::set_weights(const WeightSet& set) {
  Diagnostics d = check_compatible(set, layout_);
  d.append(check_weights(set, params_.learning.w_max));
  d.throw_if_any("cannot use weight set '" + set.scenario + "'");
  for (std::size_t l = 0; l < nets_.size(); ++l) nets_[l].set_weights(set.links[l].w);
}

void AidController::reset_weights() noexcept {
  for (auto& n : nets_) n.reset();
}

std::string AidController::sensor_name(int link, int sensor) const {
  if (link < 0 || link >= static_cast<int>(layout_.links.size())) return "";
  const auto& v = layout_.links[static_cast<std::size_t>(link)].virtual_sensors;
  if (sensor < 0 || sensor >= static_cast<int>(v.size())) return "";
  return v[static_cast<std::size_t>(sensor)].id;
}

}  // namespace skinaid::aid
