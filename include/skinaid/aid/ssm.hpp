#pragma once
//! \file ssm.hpp
//! Speed and separation envelope after the learned limiter (ISO/TS 15066 speed and separation
//! monitoring style; parameters and equation in params.hpp SsmParams, docs/ssm.md).
//!
//! Monitored points, in layout order: every proximity sensor of every link (IR sensors and
//! depth inputs alike: the distance is the sensor signal through the inverse of its response
//! model) along its viewing direction, then, when SsmParams::contact, every taxel along its
//! outward normal while it touches (distance 0). A point's speed toward the obstacle is the
//! velocity of the point projected on its direction (v . d, as Algorithm 1 computes v_k . d_k).
//!
//! Stale readings. A reading is up to measurement_age() = sensor_period + latency old when a
//! tick uses it, and the arm moved meanwhile at the speeds this envelope let through. Using the
//! reading as it is lets the arm close in faster than it can stop (a delayed loop overshoots).
//! The envelope therefore keeps, per proximity sensor, the toward speeds it let through over the
//! last ticks and evaluates v_allow at the predicted distance
//!     d_pred = d_measured - (distance travelled toward the obstacle over measurement_age()),
//! which is exact for a static obstacle and conservative otherwise (motion away is not credited).
//!
//! Everything after construction is allocation-free and noexcept.

#include <Eigen/Core>

#include <vector>

#include "skinaid/aid/params.hpp"
#include "skinaid/core/status.hpp"
#include "skinaid/skin/layout.hpp"
#include "skinaid/skin/layout_io.hpp"
#include "skinaid/skin/response.hpp"

namespace skinaid::aid {

//! v_allow [m/s] for a distance d [m]: the largest v >= 0 with
//! v T_r + v^2 / (2 a_stop) <= d - Z_d, i.e. 2 (d - Z_d) / (T_r + sqrt(T_r^2 + 2 (d - Z_d) /
//! a_stop)) (the cancellation-free form of a_stop (-T_r + sqrt(T_r^2 + 2 (d - Z_d) / a_stop))); 0
//! when d <= Z_d; +inf for d = +inf (nothing sensed); NaN for NaN. Non-decreasing in d.
//! reaction_time T_r [s] >= 0, stop_deceleration a_stop [m/s^2] > 0, uncertainty Z_d [m] >= 0.
double ssm_allowed_speed(double distance, double reaction_time, double stop_deceleration,
                         double uncertainty) noexcept;
//! The same with the parameters of `p` (T_r = p.reaction_time()).
double ssm_allowed_speed(double distance, const SsmParams& p) noexcept;

//! Factor in [0, 1] that brings a toward speed [m/s] within `allowed` [m/s]: 1 when
//! toward <= allowed (motion away or sideways is never limited), allowed / toward otherwise.
//! NaN for a NaN input.
double ssm_scale(double toward, double allowed) noexcept;

//! Distance [m] a proximity reading stands for: the inverse of the response model inside the
//! valid range; 0 at or beyond the near end of the valid range (the sensor cannot tell how much
//! closer: taken as touching); +inf beyond the far end (nothing in range); NaN for NaN. A
//! background equal to the signal at the far end (GP2D120: 0.30 V at 0.40 m and with nothing in
//! view) cannot be told from an obstacle there and reads as the far end's distance.
double ssm_measured_distance(const skin::ResponseModel& model, double signal) noexcept;

//! Which clamps changed the operator's velocity in a tick (bit flags).
enum class Clamp : unsigned char {
  kNone = 0,     //!< qdot_out == qdot_cmd
  kLearned = 1,  //!< the learned limiter (r_max > 1)
  kSsm = 2,      //!< the speed and separation envelope
  kBoth = 3,     //!< both
};
//! "none", "learned", "ssm", "both".
const char* to_string(Clamp clamp) noexcept;

//! What the envelope did in one tick.
struct SsmResult {
  double scale = 1.0;     //!< factor applied to the whole joint velocity vector [1], in [0, 1]
  int link = -1;          //!< layout link of the point that bound the scale (-1: none bound)
  int sensor = -1;        //!< index within that link: proximity sensor, or taxel when `contact`
  bool contact = false;   //!< the binding point is a touching taxel
  double distance = 0.0;  //!< distance used for the binding point (predicted) [m]
  double allowed = 0.0;   //!< v_allow at that distance [m/s]
  double toward = 0.0;    //!< its toward speed before the envelope [m/s]
};

class SsmEnvelope {
 public:
  //! Geometry of every monitored point and the motion history (sized from
  //! params.measurement_age() / params.loop_period). Keeps a copy of `responses`.
  SsmEnvelope(const skin::SkinLayout& layout, const skin::LayoutResponses& responses,
              const SsmParams& params);

  //! One tick. link_twist column l: (v, w) of layout link l's frame origin under the velocity
  //! about to be sent [m/s, rad/s], both in the link frame. proximity: raw signals (layout
  //! order); taxel_input: c_i (layout order), touching when > collision_threshold.
  //! Fills `out` (scale and the binding point); kNonFinite on a non-finite speed or distance,
  //! kSizeMismatch on wrong sizes. Call commit() with the velocity actually sent.
  Status evaluate(const Eigen::Ref<const Eigen::Matrix<double, 6, Eigen::Dynamic>>& link_twist,
                  const Eigen::Ref<const Eigen::VectorXd>& proximity,
                  const Eigen::Ref<const Eigen::VectorXd>& taxel_input, double collision_threshold,
                  SsmResult& out) noexcept;

  //! Record the tick: the toward speeds of the last evaluate() times `scale` (the velocity
  //! actually sent, 0 when the arm was stopped) held for dt [s].
  void commit(double scale, double dt) noexcept;

  //! Forget the history (e.g. after the arm was repositioned).
  void reset() noexcept;

  //! Distance travelled toward its obstacle by proximity sensor j over the last `age` [s],
  //! from the history (the last recorded speed extrapolated beyond it) [m].
  double travelled(int j, double age) const noexcept;

  //! Toward speed of each proximity sensor in the last evaluate() [m/s].
  const Eigen::VectorXd& toward() const noexcept { return toward_; }
  int proximity_count() const noexcept { return static_cast<int>(toward_.size()); }
  int history_capacity() const noexcept { return static_cast<int>(hist_dt_.size()); }
  const SsmParams& params() const noexcept { return params_; }

 private:
  SsmParams params_;
  skin::LayoutResponses responses_;
  std::vector<int> prox_offset_, taxel_offset_;
  Eigen::Matrix3Xd prox_pos_, prox_dir_, taxel_pos_, taxel_dir_;
  Eigen::VectorXd toward_;   // per proximity sensor, last evaluate()
  Eigen::MatrixXd hist_;     // proximity sensors x capacity: toward speeds let through [m/s]
  Eigen::VectorXd hist_dt_;  // tick lengths [s]
  int head_ = 0;             // next slot to write
  int count_ = 0;            // filled slots
};

}  // namespace skinaid::aid
