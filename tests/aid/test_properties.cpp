// Generative property tests (RapidCheck) for the learned limiter and the speed and separation
// envelope (docs/ssm.md). Deterministic: every property runs with a fixed seed (kSeed) unless
// RC_PARAMS sets one, e.g. RC_PARAMS="seed=42 max_success=2000" to explore further.
#include <gtest/gtest.h>
#include <rapidcheck.h>
#include <rapidcheck/gtest.h>

#include <cmath>
#include <cstdlib>
#include <limits>
#include <memory>
#include <sstream>
#include <string>

#include "skinaid/aid/controller.hpp"
#include "skinaid/aid/limiter.hpp"
#include "skinaid/aid/ssm.hpp"
#include "skinaid/model/urdf_loader.hpp"
#include "ssm_fixtures.hpp"
#include "support/aid_fixtures.hpp"

using namespace skinaid;
using namespace skinaid::aid;
using skinaid::testing::calib;

namespace {

constexpr std::uint64_t kSeed = 0x5eed2026;
constexpr double kInf = std::numeric_limits<double>::infinity();

// Runs `property` as a RapidCheck property with kSeed (or RC_PARAMS' seed) and `cases` cases.
template <typename Property>
void check_property(Property&& property, int cases) {
  rc::detail::TestParams params = rc::detail::configuration().testParams;
  const char* env = std::getenv("RC_PARAMS");
  if (env == nullptr || std::string(env).find("seed") == std::string::npos) params.seed = kSeed;
  if (env == nullptr || std::string(env).find("max_success") == std::string::npos)
    params.maxSuccess = cases;
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  rc::detail::TestMetadata meta;
  meta.id = std::string(info->test_suite_name()) + "/" + info->name();
  meta.description = info->name();
  const rc::detail::TestResult result =
      rc::detail::checkTestable(std::forward<Property>(property), meta, params);
  if (!result.template is<rc::detail::SuccessResult>()) {
    std::ostringstream os;
    rc::detail::printResultMessage(result, os);
    FAIL() << "seed " << params.seed << ": " << os.str();
  }
}

// A value in [lo, hi] on a grid of 1e6 steps (shrinks toward lo).
double uniform(double lo, double hi) {
  const int k = *rc::gen::inRange(0, 1000001);
  return lo + (hi - lo) * (static_cast<double>(k) / 1e6);
}

// Any finite double, extremes included.
double any_finite() {
  return *rc::gen::oneOf(
      rc::gen::suchThat(rc::gen::arbitrary<double>(), [](double v) { return std::isfinite(v); }),
      rc::gen::element(0.0, -0.0, 1e-300, -1e-300, 5e-324, 1e300, -1e300, 1.0, -1.0));
}

Eigen::VectorXd any_vector(int n, double scale) {
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i) v[i] = uniform(-scale, scale);
  return v;
}

SsmParams any_ssm_params() {
  SsmParams p;
  p.enabled = true;
  p.sensor_period = uniform(0.0, 0.05);
  p.loop_period = uniform(0.001, 0.03);
  p.latency = uniform(0.0, 0.1);
  p.stop_deceleration = uniform(0.2, 10.0);
  p.uncertainty = uniform(0.0, 0.05);
  return p;
}

// |out_j| <= |cmd_j| for every joint and out = s * cmd with s in [0, 1].
void require_scaled_copy(const Eigen::VectorXd& cmd, const Eigen::VectorXd& out) {
  RC_ASSERT(out.allFinite());
  for (Eigen::Index j = 0; j < cmd.size(); ++j) RC_ASSERT(std::abs(out[j]) <= std::abs(cmd[j]));
  const double cc = cmd.squaredNorm();
  if (cc == 0.0) {
    RC_ASSERT(out.squaredNorm() == 0.0);
    return;
  }
  const double s = out.dot(cmd) / cc;
  RC_ASSERT(s >= -1e-15);
  RC_ASSERT(s <= 1.0 + 1e-15);
  RC_ASSERT((out - s * cmd).norm() <= 1e-12 * cmd.norm());  // direction kept
}

}  // namespace

TEST(AidProperties, GlobalLimiterNeverSpeedsUpAJointAndKeepsTheDirection) {
  check_property(
      [] {
        const int n = *rc::gen::inRange(1, 8);
        const Eigen::VectorXd q = any_vector(n, 3.0);
        const double r = *rc::gen::oneOf(rc::gen::just(uniform(-5.0, 1e6)),
                                         rc::gen::just(any_finite()), rc::gen::just(-kInf));
        Eigen::VectorXd out(n);
        RC_ASSERT(limit_global(q, r, out) == Status::kOk);
        require_scaled_copy(q, out);
      },
      1000);
}

TEST(AidProperties, PerLinkLimiterNeverSpeedsUpAJointOrFlipsItsSign) {
  static const model::Model m = model::load_urdf_file(calib("robots/asibot5.urdf"), {"", "tcp"});
  check_property(
      [] {
        const Eigen::VectorXd q = any_vector(m.nq(), 3.0);
        Eigen::VectorXd ratio(static_cast<Eigen::Index>(m.links().size()));
        for (Eigen::Index l = 0; l < ratio.size(); ++l)
          ratio[l] = *rc::gen::oneOf(rc::gen::just(uniform(-5.0, 1e4)), rc::gen::just(any_finite()),
                                     rc::gen::just(-kInf));
        Eigen::VectorXd out(m.nq());
        RC_ASSERT(limit_per_link(m, q, ratio, out) == Status::kOk);
        RC_ASSERT(out.allFinite());
        for (int j = 0; j < m.nq(); ++j) {
          RC_ASSERT(std::abs(out[j]) <= std::abs(q[j]));
          RC_ASSERT(out[j] * q[j] >= 0.0);
        }
      },
      1000);
}

TEST(AidProperties, AllowedSpeedIsFiniteNonNegativeMonotoneAndStopsInTime) {
  check_property(
      [] {
        const SsmParams p = any_ssm_params();
        const double d1 =
            *rc::gen::oneOf(rc::gen::just(uniform(-1.0, 5.0)), rc::gen::just(any_finite()));
        const double d2 = d1 + *rc::gen::oneOf(rc::gen::just(uniform(0.0, 1.0)),
                                               rc::gen::just(std::abs(any_finite())));
        const double v1 = ssm_allowed_speed(d1, p);
        const double v2 = ssm_allowed_speed(d2, p);
        RC_ASSERT(std::isfinite(v1));  // finite distance in, finite speed out
        RC_ASSERT(v1 >= 0.0);
        if (std::isfinite(d2)) RC_ASSERT(std::isfinite(v2));
        RC_ASSERT(v1 <= v2);  // monotone (non-decreasing) in distance
        // v T_r + v^2 / (2 a) <= d - Z: the arm at v stops short of the margin.
        if (std::isfinite(v1) && std::abs(d1) < 1e6) {
          const double room = d1 - p.uncertainty;
          const double need = v1 * p.reaction_time() + v1 * v1 / (2.0 * p.stop_deceleration);
          RC_ASSERT(need <= std::max(0.0, room) * (1.0 + 1e-12) + 1e-15);
        }
        RC_ASSERT(ssm_allowed_speed(kInf, p) == kInf);
      },
      2000);
}

TEST(AidProperties, EnvelopeScaleIsInUnitRangeAndBringsEveryPointWithinItsAllowedSpeed) {
  static const skin::SkinLayout L = skinaid::testing::one_sensor_layout();
  static const skin::LayoutResponses R = skinaid::testing::one_sensor_responses();
  check_property(
      [] {
        const SsmParams p = any_ssm_params();
        SsmEnvelope env(L, R, p);
        Eigen::Matrix<double, 6, Eigen::Dynamic> tw(6, 1);
        for (int i = 0; i < 6; ++i)
          tw(i, 0) =
              *rc::gen::oneOf(rc::gen::just(uniform(-3.0, 3.0)), rc::gen::just(any_finite()));
        const Eigen::VectorXd prox = Eigen::VectorXd::Constant(
            1, *rc::gen::oneOf(rc::gen::just(uniform(-0.5, 1.5)), rc::gen::just(any_finite())));
        const Eigen::VectorXd taxel = Eigen::VectorXd::Constant(1, uniform(0.0, 1.0));
        SsmResult r;
        const Status s = env.evaluate(tw, prox, taxel, 0.5, r);
        if (!tw.allFinite() || !(tw.cwiseAbs().maxCoeff() < 1e150)) {
          // Overflowing twists may give non-finite speeds: reported, never passed on.
          RC_ASSERT(s == Status::kOk || s == Status::kNonFinite);
          if (s != Status::kOk) return;
        }
        RC_ASSERT(s == Status::kOk);
        RC_ASSERT(r.scale >= 0.0);
        RC_ASSERT(r.scale <= 1.0);
        // After scaling, the sensor's speed toward its obstacle is within v_allow (first tick:
        // no history, so the distance is the measured one).
        const double d = ssm_measured_distance(R.models[0], prox[0]);
        const double toward = env.toward()[0] * r.scale;
        RC_ASSERT(toward <= ssm_allowed_speed(d, p) * (1.0 + 1e-12) + 1e-300);
        if (taxel[0] > 0.5) RC_ASSERT(tw(1, 0) * r.scale <= 0.0);  // never into a contact
      },
      2000);
}

// The 1-D approach: a point on a straight line toward a static obstacle at distance d0, the
// operator commanding a constant speed toward it. The sensor samples the true distance every
// sensor_period; a tick sees the reading `latency` later; every loop_period the envelope picks
// the speed the arm then holds for the tick. Two claims, for any start distance and command:
// (1) the point never gets closer than Z_d; (2) at every tick, a protective stop (hold the
// speed for the reaction time T_r, then brake at a_stop) ends before reaching d - Z_d, i.e. at
// a distance >= Z_d from the obstacle. The brake is integrated numerically, not by the formula.
TEST(AidProperties, SsmNeverLetsAPointReachAnObstacleFasterThanItCanStop) {
  static const skin::SkinLayout L = skinaid::testing::one_sensor_layout();
  static const skin::LayoutResponses R = skinaid::testing::one_sensor_responses();
  check_property(
      [] {
        const SsmParams p = any_ssm_params();
        const double d0 = uniform(0.0, 1.9);
        const double v_cmd = uniform(0.0, 3.0);
        const double P = p.loop_period;
        SsmEnvelope env(L, R, p);
        const skin::ResponseModel& m = R.models[0];
        // True distance at each tick start (the point is at rest at d0 before t = 0).
        std::vector<double> x{d0};
        const auto x_at = [&](double t) {
          if (t <= 0.0) return d0;
          const auto k = static_cast<std::size_t>(std::floor(t / P));
          if (k + 1 >= x.size()) return x.back();
          const double f = (t - static_cast<double>(k) * P) / P;  // constant speed within a tick
          return x[k] + f * (x[k + 1] - x[k]);
        };
        Eigen::Matrix<double, 6, Eigen::Dynamic> tw =
            Eigen::Matrix<double, 6, Eigen::Dynamic>::Zero(6, 1);
        tw(0, 0) = v_cmd;  // along the sensor's viewing direction, +x
        const Eigen::VectorXd no_contact = Eigen::VectorXd::Zero(1);
        const double tol = 1e-9;
        const int ticks = static_cast<int>(std::ceil(4.0 / P));
        for (int i = 0; i < ticks; ++i) {
          const double t = i * P;
          // Newest sample the tick sees: taken at a multiple of sensor_period, latency ago.
          const double seen = t - p.latency;
          const double t_sample =
              p.sensor_period > 0.0 ? std::floor(seen / p.sensor_period) * p.sensor_period : seen;
          const Eigen::VectorXd prox = Eigen::VectorXd::Constant(1, m.signal(x_at(t_sample)));
          SsmResult r;
          RC_ASSERT(env.evaluate(tw, prox, no_contact, 0.5, r) == Status::kOk);
          const double v = v_cmd * r.scale;
          env.commit(r.scale, P);
          const double now = x.back();
          // (2) a protective stop from here: hold v for T_r, then brake at a_stop.
          double xs = now - v * p.reaction_time(), vs = v;
          for (int b = 0; b < 20 && vs > 0.0; ++b) {
            const double dv = b < 19 ? v / 20.0 : vs;  // 20 braking steps of dv / a_stop each
            xs -= (vs - 0.5 * dv) * (dv / p.stop_deceleration);  // exact for constant braking
            vs -= dv;
          }
          RC_ASSERT(xs >= std::min(p.uncertainty, d0) - tol);
          x.push_back(now - v * P);
          // (1) never closer than the protective margin (or the start, if it began inside).
          RC_ASSERT(x.back() >= std::min(p.uncertainty, d0) - tol);
        }
      },
      300);
}

TEST(AidProperties, ControllerOutputIsFiniteAndNeverFasterThanTheCommandWithSsmOn) {
  struct Rig {
    model::RobotConfig robot = model::load_robot_config(calib("robots/asibot5.yaml"));
    model::Model model = model::load_urdf_file(robot.urdf, robot.chain);
    skin::SkinLayout layout = skin::load_layout(calib("skins/asibot5-exp1.yaml"));
    AidParams params = load_aid_params(calib("aid/paper-exp1.yaml"));
    std::unique_ptr<AidController> aid;
    Rig() {
      params.ssm.enabled = true;
      aid = std::make_unique<AidController>(model, robot, layout, params, calib("sensors"));
      aid->set_learning(false);
    }
  };
  static Rig rig;
  check_property(
      [] {
        const int n = rig.model.nq();
        Eigen::VectorXd q = any_vector(n, 1.0);
        const Eigen::VectorXd cmd = any_vector(n, 1.0);
        Eigen::VectorXd taxels =
            Eigen::VectorXd::Zero(static_cast<Eigen::Index>(rig.aid->taxel_count()));
        Eigen::VectorXd prox(static_cast<Eigen::Index>(rig.aid->proximity_count()));
        for (Eigen::Index j = 0; j < prox.size(); ++j) prox[j] = uniform(-0.5, 3.5);  // volts
        for (int k = *rc::gen::inRange(0, 4); k > 0; --k)
          taxels[*rc::gen::inRange<Eigen::Index>(0, taxels.size())] = uniform(0.0, 2.0);
        AidResult r = rig.aid->make_result();
        AidInput in{q, model::Vector6::Zero(), taxels, prox};
        in.joint_command = &cmd;
        const Status s = rig.aid->step(in, r);
        RC_ASSERT(s == Status::kOk);
        RC_ASSERT(r.ssm.scale >= 0.0);
        RC_ASSERT(r.ssm.scale <= 1.0);
        require_scaled_copy(cmd, r.qdot_out);  // global mode: one factor for the whole vector
      },
      300);
}
