// skinaid scene info | export: what a simulated scene holds, and its surfaces as a point cloud.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <string>

#include "commands.hpp"
#include "skinaid/model/inverse.hpp"
#include "skinaid/model/kinematics.hpp"
#include "skinaid/model/robot_config.hpp"
#include "skinaid/model/urdf_loader.hpp"
#include "skinaid/sim/cloud_io.hpp"
#include "skinaid/sim/geometry.hpp"
#include "skinaid/sim/scene.hpp"

namespace skinaid::tools {

namespace {

std::string vec(Eigen::Vector3d v) {
  for (int i = 0; i < 3; ++i) v[i] = std::abs(v[i]) < 5e-5 ? 0.0 : v[i];  // no "-0.0000"
  char buf[96];
  std::snprintf(buf, sizeof buf, "[%.4f, %.4f, %.4f]", v.x(), v.y(), v.z());
  return buf;
}

std::string pose(const Eigen::Isometry3d& T) {
  return "xyz " + vec(T.translation()) + " rpy " + vec(sim::rpy_of(T.linear()));
}

std::string shape_text(const sim::SceneObject& o, const sim::Scene& s) {
  char buf[160];
  switch (o.kind) {
    case sim::ShapeKind::kBox:
      std::snprintf(buf, sizeof buf, "box %.3f x %.3f x %.3f", o.size.x(), o.size.y(), o.size.z());
      break;
    case sim::ShapeKind::kCylinder:
      std::snprintf(buf, sizeof buf, "cylinder r %.3f h %.3f", o.radius, o.length);
      break;
    case sim::ShapeKind::kSphere:
      std::snprintf(buf, sizeof buf, "sphere r %.3f", o.radius);
      break;
    case sim::ShapeKind::kCapsule:
      std::snprintf(buf, sizeof buf, "capsule r %.3f l %.3f", o.radius, o.length);
      break;
    case sim::ShapeKind::kPlane:
      std::snprintf(buf, sizeof buf, "plane");
      break;
    case sim::ShapeKind::kCloud:
      std::snprintf(buf, sizeof buf, "cloud %zu pts r %.4f",
                    s.clouds[static_cast<std::size_t>(o.cloud)].size(), o.point_radius);
      break;
  }
  return buf;
}

void print_info(const std::string& path, const sim::Scene& s) {
  const sim::SceneGeometry g(s);
  std::printf("scene '%s': %s\nfile: %s\n", s.name.c_str(), s.description.c_str(), path.c_str());
  std::printf("units: m, rad; poses xyz + rpy (URDF: R = Rz Ry Rx) in the world frame\n\n");
  std::printf("robot base wMb: %s\n", pose(s.wMb).c_str());
  for (const auto& [name, c] : s.cameras)
    std::printf("camera %-14s wMc: %s\n", name.c_str(), pose(c).c_str());

  std::map<std::string, int> uses;
  for (const auto& o : s.objects) ++uses[o.material.name];
  std::printf("\nmaterials (%zu):\n  %-14s %12s  %-12s %s\n", s.materials.size(), "name",
              "reflectivity", "noise", "objects");
  for (const auto& [name, m] : s.materials) {
    std::printf("  %-14s %12.3f  %-12s %d\n", name.c_str(), m.reflectivity, sim::to_string(m.noise),
                uses[name]);
  }

  for (const sim::Role role : {sim::Role::kObstacle, sim::Role::kUser}) {
    int n = 0;
    for (const auto& o : s.objects) n += o.role == role;
    std::printf("\n%ss (%d):\n", sim::to_string(role), n);
    for (const auto& o : s.objects) {
      if (o.role != role) continue;
      std::printf("  %-22s %-28s %-12s at %s\n", o.id.c_str(), shape_text(o, s).c_str(),
                  o.material.name.c_str(), vec(o.wMo.translation()).c_str());
    }
  }

  const auto ids = s.targets();
  std::printf(
      "\ntargets (%zu): task, object, shape, material, object origin; pre-grasp tcp "
      "pose (x = approach) and its distance from the robot base\n",
      ids.size());
  for (int id : ids) {
    const sim::SceneObject& t = *s.target(id);
    std::printf("  %2d  %-10s %-26s %-12s at %s\n      pregrasp %s  %.3f m\n", id, t.id.c_str(),
                shape_text(t, s).c_str(), t.material.name.c_str(), vec(t.wMo.translation()).c_str(),
                pose(t.wMpregrasp).c_str(),
                (t.wMpregrasp.translation() - s.wMb.translation()).norm());
  }

  const Eigen::AlignedBox3d& b = g.scene_bounds();
  if (b.isEmpty()) {
    std::printf("\nbounding box: none (no bounded objects)\n");
  } else {
    std::printf("\nbounding box (planes excluded): min %s max %s size %s\n", vec(b.min()).c_str(),
                vec(b.max()).c_str(), vec(b.sizes()).c_str());
  }
  int planes = 0;
  for (const auto& o : s.objects) planes += o.kind == sim::ShapeKind::kPlane;
  std::printf("objects: %zu (%d unbounded planes), clouds: %zu\n", s.objects.size(), planes,
              s.clouds.size());
}

// Whether the arm can bring its tip to each target's pre-grasp position with its x axis along
// the target's approach axis (what the task's completion needs, to within 5 mm and 0.05 rad):
// damped least squares from the rest posture within the joint limits, as the arm's own
// inverse-kinematics stage does. An unreachable target is a scene error; this does not look
// for collisions on the way. Prints one line per
// target; returns how many are out of reach.
int print_reach(const sim::Scene& s, const std::string& robot_file, const Eigen::VectorXd& rest) {
  const model::RobotConfig robot = model::robot_config_from(robot_file);
  const model::Model m = model::load_urdf_file(robot.urdf, robot.chain);
  if (rest.size() != m.nq())
    throw std::runtime_error("--rest-q has " + std::to_string(rest.size()) + " values, " +
                             robot_file + "'s arm has " + std::to_string(m.nq()) + " joints");
  model::InverseParams ip;
  model::InverseSolver solver(m, ip);
  model::Data d(m);
  Eigen::VectorXd q(m.nq()), qdot(m.nq());
  constexpr double kDt = 0.02, kGain = 2.0;            // [s], [1/s]
  constexpr double kReached = 0.005, kAligned = 0.05;  // [m], [rad]
  int out_of_reach = 0;
  std::printf(
      "scene '%s', robot %s: tip to each target's pre-grasp position and approach axis, from "
      "the rest posture, within the joint limits\n",
      s.name.c_str(), robot_file.c_str());
  for (int task : s.targets()) {
    const sim::SceneObject& t = *s.target(task);
    const Eigen::Isometry3d bMgoal = s.wMb.inverse() * t.wMpregrasp;
    const Eigen::Vector3d goal_b = bMgoal.translation(), axis_b = bMgoal.linear().col(0);
    q = rest;
    double err = 0.0, angle = 0.0;
    for (int k = 0; k < 3000; ++k) {
      (void)model::forward_kinematics(m, d, q);
      const Eigen::Vector3d e = goal_b - d.bMl.back().translation();
      const Eigen::Vector3d tip_x = d.bMl.back().linear().col(0);
      const Eigen::Vector3d w = tip_x.cross(axis_b);  // turns tip x onto the approach axis
      err = e.norm();
      angle = std::atan2(w.norm(), tip_x.dot(axis_b));
      if (err < kReached && angle < kAligned) break;
      model::Vector6 v;
      v.head<3>() = kGain * e;
      v.tail<3>() = kGain * (w.norm() > 1e-12 ? (angle * w / w.norm()).eval()
                                              : Eigen::Vector3d::Zero().eval());
      const Status st = solver.solve(m, d, v, model::TaskFrame::kBase, model::kAllRows, qdot);
      if (st != Status::kOk && st != Status::kJointLimit) break;
      q += qdot * kDt;
    }
    std::string limits;
    for (int j = 0; j < m.nq(); ++j) {
      const double lo = m.q_lower()[j], hi = m.q_upper()[j];
      if (q[j] <= lo + 1e-3 || q[j] >= hi - 1e-3)
        limits += (limits.empty() ? "" : ", ") +
                  m.joints()[static_cast<std::size_t>(m.joint_of_dof(j))].name + " at " +
                  (q[j] <= lo + 1e-3 ? "its lower" : "its upper") + " limit";
    }
    const bool ok = err < kReached && angle < kAligned;
    out_of_reach += ok ? 0 : 1;
    std::printf("  task %d (%s): %s, %.1f mm from the pre-grasp position, axis %.3f rad off%s%s\n",
                task, t.id.c_str(), ok ? "reachable" : "OUT OF REACH", 1e3 * err, angle,
                limits.empty() ? "" : "; ", limits.c_str());
  }
  return out_of_reach;
}

std::string lower_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext.empty() ? ext : ext.substr(1);
}

}  // namespace

void add_scene_commands(CLI::App& app) {
  CLI::App* scene = app.add_subcommand("scene", "simulated scenes: objects, targets, materials");
  scene->require_subcommand(1);

  auto file = std::make_shared<std::string>();
  CLI::App* info = scene->add_subcommand(
      "info", "objects by role, targets with pre-grasp poses, materials, bounding box");
  info->add_option("--scene", *file, "scene YAML file (scenes/<name>/scene.yaml)")
      ->required()
      ->check(CLI::ExistingFile);
  info->callback([file] { print_info(*file, sim::load_scene(*file)); });

  auto rfile = std::make_shared<std::string>(), rrobot = std::make_shared<std::string>();
  auto rest = std::make_shared<std::vector<double>>(std::vector<double>{0, -0.84, 2.5, -0.09, 0});
  CLI::App* reach = scene->add_subcommand(
      "reach",
      "whether the arm can reach each target's pre-grasp position from the rest posture within "
      "its joint limits (exit 1 when a target is out of reach)");
  reach->add_option("--scene", *rfile, "scene YAML file")->required()->check(CLI::ExistingFile);
  reach->add_option("--robot", *rrobot, "robot configuration (calib/robots/<name>.yaml)")
      ->required()
      ->check(CLI::ExistingFile);
  reach->add_option("--rest-q", *rest, "rest posture [rad], one value per joint")
      ->capture_default_str();
  reach->callback([=] {
    const Eigen::VectorXd q0 =
        Eigen::Map<const Eigen::VectorXd>(rest->data(), static_cast<Eigen::Index>(rest->size()));
    if (print_reach(sim::load_scene(*rfile), *rrobot, q0) > 0) throw CLI::RuntimeError(1);
  });

  auto efile = std::make_shared<std::string>();
  auto format = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto spacing = std::make_shared<double>(0.01);
  auto planes = std::make_shared<double>(2.0);
  CLI::App* exp = scene->add_subcommand(
      "export", "sample every object surface into a world-frame point cloud (binary PCD/PLY)");
  exp->add_option("--scene", *efile, "scene YAML file")->required()->check(CLI::ExistingFile);
  exp->add_option("--format", *format, "pcd or ply (default: from --out)")
      ->check(CLI::IsMember({"pcd", "ply"}));
  exp->add_option("--spacing", *spacing, "distance between samples [m]")
      ->check(CLI::Range(1e-4, 1.0));
  exp->add_option("--planes", *planes,
                  "half-size of the square sampled on each plane [m] (0: leave planes out)")
      ->check(CLI::Range(0.0, 100.0));
  exp->add_option("--out", *out, "output file (.pcd or .ply)")->required();
  exp->callback([=] {
    const std::string ext = lower_extension(*out);
    const std::string fmt = format->empty() ? ext : *format;
    if (fmt != "pcd" && fmt != "ply")
      throw std::runtime_error("--out must end in .pcd or .ply (or give --format), got '" + *out +
                               "'");
    if (ext != fmt)
      throw std::runtime_error("--out '" + *out + "' does not end in ." + fmt +
                               " as --format asks");
    const sim::Scene s = sim::load_scene(*efile);
    std::vector<int> src;
    const auto pts = sim::sample_scene_surface(s, *spacing, *planes, &src);
    sim::save_cloud(*out, pts);
    std::printf("scene '%s': %zu points on %zu objects, spacing %g m, planes within %g m -> %s\n",
                s.name.c_str(), pts.size(), s.objects.size(), *spacing, *planes, out->c_str());
  });
}

}  // namespace skinaid::tools
