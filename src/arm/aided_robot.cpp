#include "skinaid/arm/aided_robot.hpp"

#include <visp3/robot/vpRobotException.h>

#include <algorithm>
#include <cmath>

#include "skinaid/model/kinematics.hpp"

namespace skinaid::arm {

SkinSource::~SkinSource() = default;

AidedRobot::AidedRobot(vpRobot& robot, aid::AidController& aid, SkinSource& skin,
                       const model::InverseParams& inverse)
    : robot_(robot),
      aid_(aid),
      skin_(skin),
      data_(aid.model()),
      inverse_(aid.model(), inverse),
      result_(aid.make_result()),
      q_(Eigen::VectorXd::Zero(aid.model().nq())),
      qdot_cmd_(Eigen::VectorXd::Zero(aid.model().nq())),
      taxels_(Eigen::VectorXd::Zero(static_cast<Eigen::Index>(aid.taxel_count()))),
      prox_(Eigen::VectorXd::Zero(static_cast<Eigen::Index>(aid.proximity_count()))),
      q_visp_(static_cast<unsigned>(aid.model().nq())),
      sent_(static_cast<unsigned>(aid.model().nq())),
      dt_(aid.params().learning.reference_dt) {
  nDof = aid.model().nq();
  robot_.getPosition(vpRobot::ARTICULAR_FRAME, q_visp_);
  if (q_visp_.getRows() != static_cast<unsigned>(nDof)) {
    throw vpRobotException(vpRobotException::constructionError,
                           "AidedRobot: the wrapped robot has %u joints, the aid's model %d",
                           q_visp_.getRows(), nDof);
  }
  copy(q_visp_, q_);
}

AidedRobot::~AidedRobot() = default;

void AidedRobot::init() {
  robot_.init();
}

void AidedRobot::get_eJe(vpMatrix& eJe_out) {
  robot_.get_eJe(eJe_out);
}

void AidedRobot::get_fJe(vpMatrix& fJe_out) {
  robot_.get_fJe(fJe_out);
}

void AidedRobot::getDisplacement(const vpRobot::vpControlFrameType frame, vpColVector& d) {
  robot_.getDisplacement(frame, d);
}

void AidedRobot::getPosition(const vpRobot::vpControlFrameType frame, vpColVector& position) {
  robot_.getPosition(frame, position);
}

void AidedRobot::setPosition(const vpRobot::vpControlFrameType frame, const vpColVector& position) {
  robot_.setPosition(frame, position);
}

vpRobot::vpRobotStateType AidedRobot::getRobotState() const {
  return robot_.getRobotState();
}

vpRobot::vpRobotStateType AidedRobot::setRobotState(const vpRobot::vpRobotStateType state) {
  vpRobot::setRobotState(state);
  return robot_.setRobotState(state);
}

Status AidedRobot::set_dt(double dt) noexcept {
  if (!std::isfinite(dt) || dt < 0.0) return Status::kInvalidArgument;
  dt_ = dt;
  return Status::kOk;
}

void AidedRobot::set_eMc(const vpHomogeneousMatrix& eMc) {
  eVc_ = velocity_twist(to_eigen(eMc));
}

Status AidedRobot::set_cartesian_rows(std::uint8_t rows) noexcept {
  if ((rows & model::kAllRows) == 0) return Status::kInvalidArgument;
  rows_ = static_cast<std::uint8_t>(rows & model::kAllRows);
  return Status::kOk;
}

void AidedRobot::stop_tick(Status why) noexcept {
  result_.qdot_cmd.setZero();
  result_.qdot_out.setZero();
  result_.assisted = false;
  result_.stopped = true;
  last_status_ = why;
}

void AidedRobot::setVelocity(const vpRobot::vpControlFrameType frame, const vpColVector& vel) {
  // 1. Contract checks (throw, as ViSP does).
  if (robot_.getRobotState() != vpRobot::STATE_VELOCITY_CONTROL) {
    throw vpRobotException(vpRobotException::wrongStateError,
                           "AidedRobot: cannot send a velocity: call "
                           "setRobotState(vpRobot::STATE_VELOCITY_CONTROL) first");
  }
  if (frame == vpRobot::MIXT_FRAME) {
    throw vpRobotException(
        vpRobotException::notImplementedError,
        "AidedRobot: MIXT_FRAME velocities are not supported (use a single frame)");
  }
  const unsigned expected = frame == vpRobot::ARTICULAR_FRAME ? static_cast<unsigned>(nDof) : 6u;
  if (vel.getRows() != expected) {
    throw vpRobotException(vpRobotException::dimensionError,
                           "AidedRobot: velocity of size %u, expected %u", vel.getRows(), expected);
  }
  setRobotFrame(frame);
  last_status_ = Status::kOk;
  const model::Model& model = aid_.model();

  // 2. q from the wrapped robot; 3. the skin at q.
  robot_.getPosition(vpRobot::ARTICULAR_FRAME, q_visp_);
  Status s = copy(q_visp_, q_);
  if (s == Status::kOk) s = skin_.read(q_, taxels_, prox_);

  // 4. The operator's joint velocities.
  Status inverse_status = Status::kOk;
  if (s == Status::kOk) {
    const auto v = view(vel);
    if (!v.allFinite()) {
      s = Status::kNonFinite;
    } else if (frame == vpRobot::ARTICULAR_FRAME) {
      qdot_cmd_ = v;
    } else {
      model::Vector6 twist = v;
      const double vt = std::fabs(getMaxTranslationVelocity());
      const double vr = std::fabs(getMaxRotationVelocity());
      double scale = 1.0;
      for (int i = 0; i < 6; ++i) {
        const double a = std::fabs(twist[i]);
        const double m = i < 3 ? vt : vr;
        if (a > m) scale = std::min(scale, m / a);
      }
      if (scale < 1.0) twist *= scale;
      if (frame == vpRobot::CAMERA_FRAME) twist = eVc_ * twist;
      s = model::forward_kinematics(model, data_, q_);
      if (s == Status::kOk) {
        inverse_status = inverse_.solve(
            model, data_, twist,
            frame == vpRobot::REFERENCE_FRAME ? model::TaskFrame::kBase : model::TaskFrame::kTip,
            rows_, qdot_cmd_);
        if (inverse_status != Status::kOk && inverse_status != Status::kJointLimit) {
          s = inverse_status;
        }
      }
    }
  }

  // 5. The aid.
  if (s == Status::kOk) {
    aid::AidInput in{q_, zero_twist_, taxels_, prox_, dP_, dt_, &qdot_cmd_};
    s = aid_.step(in, result_);
    result_.inverse_status = inverse_status;
  }

  // 6. To the wrapped robot: the limited velocities, or zero when the tick stopped.
  if (s != Status::kOk || result_.stopped) {
    stop_tick(s == Status::kOk ? Status::kNonFinite : s);
    sent_ = 0.0;
  } else if (output_ != nullptr && output_->apply(result_.qdot_out) != Status::kOk) {
    stop_tick(Status::kNonFinite);
    sent_ = 0.0;
  } else {
    copy(result_.qdot_out, sent_);
    last_status_ = inverse_status;
  }
  robot_.setVelocity(vpRobot::ARTICULAR_FRAME, sent_);
  ++ticks_;
}

}  // namespace skinaid::arm
