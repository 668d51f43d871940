#pragma once
//! \file servo.hpp
//! A pose-based visual servo (ViSP vpServo, eye-in-hand, PBVS) to a tagged target (issue 7):
//! features the translation and theta-u rotation of c*Mc = c*Mt (cMt)^-1, where cMt is the
//! detected pose of the target tag and c*Mt the tag pose the camera should see at the goal
//! (from the target's pre-grasp pose and the camera's eMc). The output is a camera twist [m/s,
//! rad/s] in the camera frame, to be sent to an arm::AidedRobot with setVelocity(CAMERA_FRAME,
//! v) so that the aid still limits it.
//!
//! Control law (vpServo, EYEINHAND_CAMERA, current interaction matrix): v = -lambda L^+ e,
//! saturated to max_v / max_w (scaling the whole twist).

#include <visp3/core/vpColVector.h>
#include <visp3/visual_features/vpFeatureThetaU.h>
#include <visp3/visual_features/vpFeatureTranslation.h>
#include <visp3/vs/vpServo.h>

#include <Eigen/Geometry>

#include <vector>

#include "skinaid/core/status.hpp"
#include "skinaid/vision/tags.hpp"

namespace skinaid::vision {

struct ServoParams {
  int target_id = 1;                                       //!< tag id of the target
  double lambda = 0.6;                                     //!< gain [1/s], > 0
  double max_v = 0.08;                                     //!< translation speed limit [m/s], > 0
  double max_w = 0.4;                                      //!< rotation speed limit [rad/s], > 0
  Eigen::Isometry3d cdMt = Eigen::Isometry3d::Identity();  //!< tag pose seen at the goal
};

class TagServo {
 public:
  //! Throws ConfigError for non-positive gains or limits.
  explicit TagServo(const ServoParams& params);
  //! One camera frame: kOk and the camera twist when the target tag (with pose) is among `seen`;
  //! kNotReady (v zero) when it is not. v is resized to 6 on the first call only.
  Status update(const std::vector<TagObservation>& seen, vpColVector& v);
  //! Errors of the last update: |c*tc| [m] and the rotation angle of c*Rc [rad].
  double translation_error() const noexcept { return t_err_; }
  double rotation_error() const noexcept { return r_err_; }

 private:
  ServoParams p_;
  vpServo task_;
  vpFeatureTranslation t_{vpFeatureTranslation::cdMc}, td_{vpFeatureTranslation::cdMc};
  vpFeatureThetaU tu_{vpFeatureThetaU::cdRc}, tud_{vpFeatureThetaU::cdRc};
  double t_err_ = 0.0, r_err_ = 0.0;
};

//! Shared control: the operator's twist v_op blended with the servo's v_servo (both camera
//! frame, [m/s, rad/s]), the operator keeping authority:
//!   v = v_op + (1 - a) v_servo,  a = min(1, max(|v_op,lin| / authority_v, |v_op,ang| /
//!   authority_w))
//! The servo's share fades linearly as the operator's input grows and vanishes at authority_v
//! (or authority_w): any deliberate operator motion overrides the servo, a still stylus lets
//! it finish the approach. v is resized to 6. Returns kInvalidArgument (v zero) for wrong sizes,
//! non-finite input or non-positive authority speeds.
Status blend_shared(const vpColVector& v_op, const vpColVector& v_servo, double authority_v,
                    double authority_w, vpColVector& v);

}  // namespace skinaid::vision
