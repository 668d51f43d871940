#include "skinaid/vision/servo.hpp"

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

}  // namespace skinaid::vision
