#include "skinaid/vision/servo.hpp"

#include <algorithm>
#include <cmath>

#include "skinaid/arm/visp_eigen.hpp"
#include "skinaid/core/diagnostics.hpp"

namespace skinaid::vision {

TagServo::TagServo(const ServoParams& params) : p_(params) {
  Diagnostics d;
  const SourceLoc at{"visual servo", 0, 0};
  if (!(params.lambda > 0.0)) d.add(at, "lambda must be > 0");
  if (!(params.max_v > 0.0) || !(params.max_w > 0.0)) d.add(at, "max_v and max_w must be > 0");
  d.throw_if_any("invalid visual servo parameters");
  task_.setServo(vpServo::EYEINHAND_CAMERA);
  task_.setInteractionMatrixType(vpServo::CURRENT);
  task_.setLambda(params.lambda);
  task_.addFeature(t_, td_);
  task_.addFeature(tu_, tud_);
}

Status TagServo::update(const std::vector<TagObservation>& seen, vpColVector& v) {
  if (v.size() != 6) v.resize(6);
  v = 0.0;
  const TagObservation* target = nullptr;
  for (const TagObservation& o : seen)
    if (o.id == p_.target_id && o.has_pose) target = &o;
  if (!target) return Status::kNotReady;
  const Eigen::Isometry3d cdMc = p_.cdMt * target->cMt.inverse();
  const vpHomogeneousMatrix M = arm::to_visp_pose(cdMc);
  t_.buildFrom(M);
  tu_.buildFrom(M);
  t_err_ = cdMc.translation().norm();
  r_err_ = Eigen::AngleAxisd(cdMc.linear()).angle();
  v = task_.computeControlLaw();
  // Saturate the whole twist (direction kept).
  double s = 1.0;
  const double nv = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  const double nw = std::sqrt(v[3] * v[3] + v[4] * v[4] + v[5] * v[5]);
  if (nv > p_.max_v) s = std::min(s, p_.max_v / nv);
  if (nw > p_.max_w) s = std::min(s, p_.max_w / nw);
  v *= s;
  return Status::kOk;
}

Status blend_shared(const vpColVector& v_op, const vpColVector& v_servo, double authority_v,
                    double authority_w, vpColVector& v) {
  if (v.size() != 6) v.resize(6);
  v = 0.0;
  if (v_op.size() != 6 || v_servo.size() != 6 || !(authority_v > 0.0) || !(authority_w > 0.0))
    return Status::kInvalidArgument;
  for (unsigned int i = 0; i < 6; ++i)
    if (!std::isfinite(v_op[i]) || !std::isfinite(v_servo[i])) return Status::kInvalidArgument;
  const double lin = std::sqrt(v_op[0] * v_op[0] + v_op[1] * v_op[1] + v_op[2] * v_op[2]);
  const double ang = std::sqrt(v_op[3] * v_op[3] + v_op[4] * v_op[4] + v_op[5] * v_op[5]);
  const double a = std::min(1.0, std::max(lin / authority_v, ang / authority_w));
  for (unsigned int i = 0; i < 6; ++i) v[i] = v_op[i] + (1.0 - a) * v_servo[i];
  return Status::kOk;
}

}  // namespace skinaid::vision
