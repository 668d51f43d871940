#include "skinaid/vision/servo_sim.hpp"

#include <algorithm>
#include <cmath>

#include "skinaid/aid/controller.hpp"
#include "skinaid/aid/params.hpp"
#include "skinaid/arm/aided_robot.hpp"
#include "skinaid/arm/simulated_arm.hpp"
#include "skinaid/arm/skin_source.hpp"
#include "skinaid/arm/visp_eigen.hpp"
#include "skinaid/model/kinematics.hpp"
#include "skinaid/model/robot_config.hpp"
#include "skinaid/model/urdf_loader.hpp"
#include "skinaid/sim/sensors.hpp"
#include "skinaid/skin/layout_io.hpp"
#include "skinaid/vision/camera_sim.hpp"
#include "skinaid/vision/servo.hpp"
#include "skinaid/vision/sim_skin_source.hpp"

namespace skinaid::vision {

namespace {

vpColVector towards(const Eigen::Isometry3d& wMe, const Eigen::Isometry3d& wMgoal, double k) {
  const Eigen::Vector3d et = wMe.linear().transpose() * (wMgoal.translation() - wMe.translation());
  const Eigen::AngleAxisd er(wMe.linear().transpose() * wMgoal.linear());
  vpColVector v(6);
  for (unsigned int i = 0; i < 3; ++i) {
    v[i] = k * et[static_cast<Eigen::Index>(i)];
    v[i + 3] = k * er.angle() * er.axis()[static_cast<Eigen::Index>(i)];
  }
  return v;
}

}  // namespace

ServoSimConfig::ServoSimConfig() {
  eMc.linear().col(0) = -Eigen::Vector3d::UnitY();
  eMc.linear().col(1) = -Eigen::Vector3d::UnitZ();
  eMc.linear().col(2) = Eigen::Vector3d::UnitX();
  eMc.translation() = Eigen::Vector3d(-0.15, 0.0, 0.02);
}

std::vector<LogColumn> servo_log_columns() {
  return {{"t", "s"},     {"tip:x", "m"},     {"tip:y", "m"},
          {"tip:z", "m"}, {"servo:e_t", "m"}, {"servo:e_r", "rad"},
          {"r_max", "1"}, {"assisted", "1"},  {"tag_seen", "1"}};
}

ServoSimResult run_servo_simulation(const ServoSimConfig& c, RunLogWriter* log) {
  const SourceLoc at{"servo", 0, 0};
  if (!(c.rate > 0.0) || !(c.dt > 0.0) || !(c.timeout > 0.0) || c.decimate < 1 ||
      !(c.standoff >= 0.0) || !(c.tag_size > 0.0))
    throw ConfigError(at,
                      "servo: rate, dt, timeout, tag_size must be > 0, decimate >= 1, "
                      "standoff >= 0");
  const sim::Scene scene = sim::load_scene(c.scene);
  const sim::SceneObject* can = scene.target(c.target);
  if (!can)
    throw ConfigError(
        scene.loc, "servo: scene '" + scene.name + "' has no target " + std::to_string(c.target));
  const sim::SceneGeometry geo(scene);
  const model::RobotConfig rc = model::robot_config_from(c.robot);
  const model::Model m = model::load_urdf_file(rc.urdf, rc.chain);
  const skin::SkinLayout layout = skin::load_layout_checked(c.layout);
  const aid::AidParams ap = aid::load_aid_params(c.aid);
  sim::SensorSimParams sp;
  sim::SkinSimulator skin_sim(m, layout, geo, c.sensors, sp);
  SimulatedSkinSource skin(m, skin_sim);
  aid::AidController ctl(m, rc, layout, ap, c.sensors);
  ctl.set_learning(false);
  if (c.weights) ctl.set_weights(*c.weights);
  arm::SimulatedArm robot(m, rc);
  robot.setRobotState(vpRobot::STATE_VELOCITY_CONTROL);
  arm::AidedRobot aided(robot, ctl, skin, rc.inverse);
  aided.set_dt(c.dt);
  aided.set_eMc(arm::to_visp_pose(c.eMc));
  std::vector<PlacedTag> tags;
  const PlacedTag* tag = nullptr;
  for (const auto& o : scene.objects)
    if (o.target_id >= 1) tags.push_back(tag_on_can(o, o.target_id, c.tag_size));
  for (const auto& t : tags)
    if (t.id == c.target) tag = &t;
  const Eigen::Isometry3d wMgoal = can->wMpregrasp;
  const vpCameraParameters full = load_visp_camera(c.camera_file, c.camera_name, 640, 480);
  const double k = static_cast<double>(c.decimate);
  const vpCameraParameters cam(full.get_px() / k, full.get_py() / k,
                               (full.get_u0() + 0.5) / k - 0.5, (full.get_v0() + 0.5) / k - 0.5);
  ImageSimParams ip;
  ip.width = 640 / c.decimate;
  ip.height = 480 / c.decimate;
  ImageSimulator imager(geo, cam, ip, tags);
  TagDetectorParams dp;
  dp.sizes[c.target] = c.tag_size;
  dp.quad_decimate = 1.0f;
  TagDetector detector(dp);
  ServoParams sv;
  sv.target_id = c.target;
  sv.cdMt = (wMgoal * c.eMc).inverse() * tag->wMt;
  TagServo servo(sv);

  ServoSimResult out;
  // Gross approach to the standoff (the operator; no aid, no camera).
  Eigen::Isometry3d standoff = wMgoal;
  standoff.translation() += -c.standoff * wMgoal.linear().col(0) + Eigen::Vector3d(0, 0, 0.03);
  Eigen::VectorXd rest = Eigen::VectorXd::Zero(m.nq());
  if (m.nq() == 5) rest << 0, -0.84, 2.5, -0.09, 0;  // the experiments' rest pose
  robot.set_q(rest);
  for (int i = 0; i < static_cast<int>(15.0 / c.dt); ++i) {
    robot.setVelocity(vpRobot::END_EFFECTOR_FRAME, towards(scene.wMb * robot.bMe(), standoff, 1.5));
    robot.step(c.dt);
  }
  out.standoff_error = ((scene.wMb * robot.bMe()).translation() - standoff.translation()).norm();
  // The servo.
  const int every = std::max(1, static_cast<int>(std::lround(1.0 / (c.rate * c.dt))));
  const int ticks = static_cast<int>(std::lround(c.timeout / c.dt));
  vpColVector v(6, 0.0);
  std::vector<TagObservation> seen;
  std::vector<double> row(servo_log_columns().size(), 0.0);
  bool seen_now = false;
  int i = 0;
  for (; i < ticks; ++i) {
    if (i % every == 0) {
      detector.detect(imager.render(scene.wMb * robot.bMe() * c.eMc), cam, seen);
      ++out.frames;
      seen_now = servo.update(seen, v) == Status::kOk;
      if (!seen_now) ++out.lost;
      if (seen_now && servo.translation_error() < 0.002 && servo.rotation_error() < 0.01) {
        out.converged = true;
        break;
      }
    }
    aided.setVelocity(vpRobot::CAMERA_FRAME, v);
    out.assisted += aided.last_result().assisted ? 1 : 0;
    out.r_max = std::max(out.r_max, aided.last_result().r_max);
    robot.step(c.dt);
    if (log) {
      const Eigen::Vector3d p = (scene.wMb * robot.bMe()).translation();
      row = {i * c.dt,
             p.x(),
             p.y(),
             p.z(),
             servo.translation_error(),
             servo.rotation_error(),
             aided.last_result().r_max,
             aided.last_result().assisted ? 1.0 : 0.0,
             seen_now ? 1.0 : 0.0};
      log->write_row(row.data(), row.size());
    }
  }
  out.time_s = i * c.dt;
  const Eigen::Isometry3d wMe = scene.wMb * robot.bMe();
  out.position_error = (wMe.translation() - wMgoal.translation()).norm();
  out.rotation_error = Eigen::AngleAxisd(wMe.linear().transpose() * wMgoal.linear()).angle();
  return out;
}

}  // namespace skinaid::vision
