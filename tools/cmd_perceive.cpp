// skinaid perceive: the depth pipeline (perception::DepthMapper) on simulated frames (or a
// fakenect recording): depth image -> organised cloud -> robot self-filter -> crop box -> voxel
// grid -> occupancy map -> distance field; writes the cloud (PCD), the map (OctoMap .bt) and PNGs
// of the depth image and of a horizontal map slice. With --openni2 [URI] the frames come from an
// OpenNI2 device or .oni recording (hw/openni2.hpp; built when SKINAID_WITH_OPENNI2 is ON).
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>

#include "commands.hpp"
#include "skinaid/core/clock.hpp"
#include "skinaid/hw/kinect.hpp"
#ifdef SKINAID_HAVE_OPENNI2
#include "skinaid/hw/openni2.hpp"
#endif
#include "skinaid/model/kinematics.hpp"
#include "skinaid/model/robot_config.hpp"
#include "skinaid/model/urdf_loader.hpp"
#include "skinaid/perception/cloud.hpp"
#include "skinaid/perception/depth_mapper.hpp"
#include "skinaid/perception/occupancy.hpp"
#include "skinaid/perception/self_filter.hpp"
#include "skinaid/sim/cloud_io.hpp"
#include "skinaid/sim/depth_render.hpp"
#include "skinaid/sim/geometry.hpp"
#include "skinaid/sim/scene.hpp"

namespace skinaid::tools {

namespace {

// Depth image -> false-colour PNG (near = warm), invalid pixels black.
void write_depth_png(const perception::DepthImage& img, double max_range, const std::string& path) {
  cv::Mat grey(img.height, img.width, CV_8UC1, cv::Scalar(0));
  cv::Mat mask(img.height, img.width, CV_8UC1, cv::Scalar(0));
  for (int v = 0; v < img.height; ++v) {
    for (int u = 0; u < img.width; ++u) {
      const float z = img.at(u, v);
      if (!std::isfinite(z)) continue;
      grey.at<unsigned char>(v, u) =
          static_cast<unsigned char>(std::clamp(255.0 * (1.0 - z / max_range), 0.0, 255.0));
      mask.at<unsigned char>(v, u) = 255;
    }
  }
  cv::Mat colour;
  cv::applyColorMap(grey, colour, cv::COLORMAP_JET);
  cv::Mat out(img.height, img.width, CV_8UC3, cv::Scalar(0, 0, 0));
  colour.copyTo(out, mask);
  if (!cv::imwrite(path, out)) throw std::runtime_error("cannot write " + path);
}

// Horizontal slice of the map at height z: occupied black, free white, unknown grey; 4 px per
// voxel, x to the right, y up.
void write_slice_png(const perception::OccupancyGrid& grid, double z, const std::string& path) {
  const Eigen::Vector3i d = grid.dims();
  Eigen::Vector3i ijk;
  Eigen::Vector3d probe = grid.box().center();
  probe.z() = z;
  if (!grid.voxel_of(probe, ijk)) ijk.z() = d.z() / 2;
  const int k = ijk.z(), s = 4;
  cv::Mat out(d.y() * s, d.x() * s, CV_8UC3, cv::Scalar(160, 160, 160));
  for (int j = 0; j < d.y(); ++j) {
    for (int i = 0; i < d.x(); ++i) {
      const perception::VoxelState st = grid.state(grid.index(i, j, k));
      const cv::Scalar c = st == perception::VoxelState::kOccupied ? cv::Scalar(0, 0, 0)
                           : st == perception::VoxelState::kFree   ? cv::Scalar(255, 255, 255)
                                                                   : cv::Scalar(160, 160, 160);
      cv::rectangle(out, cv::Rect(i * s, (d.y() - 1 - j) * s, s, s), c, cv::FILLED);
    }
  }
  if (!cv::imwrite(path, out)) throw std::runtime_error("cannot write " + path);
}

}  // namespace

void add_perceive_command(CLI::App& app) {
  struct Args {
    std::string scene, camera = "kinect-static", camera_model, mount, robot, q, out, fakenect;
    std::string openni2;  // device URI or .oni path; empty: any device
    int frames = 3;
    double resolution = 0.02, padding = 0.02, leaf = 0.01, slice_z = NAN, max_range = 0.0;
    std::uint64_t seed = 1;
    bool no_noise = false;
    bool discretize = false;
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "perceive", "depth pipeline: frames -> cloud -> filters -> self-filter -> map -> distances");
  a->scene = calib_dir() + "/../scenes/fridge/scene.yaml";
  a->robot = calib_dir() + "/robots/asibot5.yaml";
  cmd->add_option("--scene", a->scene, "scene file")->check(CLI::ExistingFile);
  cmd->add_option("--camera", a->camera,
                  "kinect-static (Kinect v1 at the scene camera behind_user), pmd-static, "
                  "kinect-hand or pmd-hand (on the tip, looking along it)")
      ->capture_default_str();
  cmd->add_option("--camera-model", a->camera_model, "camera file (overrides --camera's model)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--mount", a->mount, "scene camera name or link:NAME (overrides --camera's)");
  cmd->add_option("--robot", a->robot, "robot configuration")->check(CLI::ExistingFile);
  cmd->add_option("--q", a->q,
                  "joint positions a,b,... [rad] (default: the experiments' rest pose)");
  cmd->add_option("--frames", a->frames, "simulated frames (noise reseeded per frame)");
  cmd->add_option("--resolution", a->resolution, "map voxel edge [m]");
  cmd->add_option("--leaf", a->leaf, "voxel-grid filter leaf [m]");
  cmd->add_option("--padding", a->padding, "self-filter padding [m]");
  cmd->add_option("--slice-z", a->slice_z, "height of the PNG map slice [m] (default: camera)");
  cmd->add_option("--seed", a->seed, "noise seed");
  cmd->add_flag("--no-noise", a->no_noise, "noise-free frames");
  cmd->add_flag("--discretize", a->discretize,
                "one ray per endpoint voxel in the map update (faster; OctoMap's discretize)");
  CLI::Option* fakenect_opt =
      cmd->add_option("--fakenect", a->fakenect,
                      "replay this fakenect recording through libfreenect instead of simulating "
                      "(run with LD_LIBRARY_PATH=/usr/lib/x86_64-linux-gnu/fakenect)")
          ->check(CLI::ExistingDirectory);
  CLI::Option* openni2_opt =
      cmd->add_option("--openni2", a->openni2,
                      "read depth frames from an OpenNI2 device instead of simulating: a device "
                      "URI, an .oni recording (played back completely), or nothing for the first "
                      "device; live devices give --frames frames; the camera model comes from "
                      "the device (640x480 1 mm mode, intrinsics from its field of view)")
          ->expected(0, 1)
          ->excludes(fakenect_opt);
  cmd->add_option("--out", a->out, "output directory")->required();
  cmd->callback([a, openni2_opt] {
    const bool use_openni2 = openni2_opt->count() > 0;
#ifdef SKINAID_HAVE_OPENNI2
    // Open the device first: its camera model replaces the camera file's.
    std::unique_ptr<hw::OpenNI2Depth> openni2;
    if (use_openni2) {
      hw::OpenNI2Config oc;
      oc.uri = a->openni2;
      oc.playback_speed = -1.0;  // recordings: one frame per read, none dropped
      oc.playback_repeat = false;
      openni2 = std::make_unique<hw::OpenNI2Depth>(oc);
    }
#else
    if (use_openni2)
      throw std::runtime_error(
          "--openni2: this skinaid was built without OpenNI2 (SKINAID_WITH_OPENNI2=OFF; install "
          "libopenni2-dev and reconfigure)");
#endif
    const sim::Scene scene = sim::load_scene(a->scene);
    const sim::SceneGeometry geo(scene);
    const model::RobotConfig rc = model::robot_config_from(a->robot);
    const model::Model m = model::load_urdf_file(rc.urdf, rc.chain);
    Eigen::VectorXd q = Eigen::VectorXd::Zero(m.nq());
    if (!a->q.empty()) {
      const std::vector<double> v = parse_list(a->q);
      if (static_cast<int>(v.size()) != m.nq())
        throw std::runtime_error("--q needs " + std::to_string(m.nq()) + " values");
      for (int j = 0; j < m.nq(); ++j) q[j] = v[static_cast<std::size_t>(j)];
    } else if (m.nq() == 5) {
      q << 0, -0.84, 2.5, -0.09, 0;  // calib/experiments/*.yaml trial.rest_q
    }
    model::Data d(m);
    model::forward_kinematics(m, d, q);
    // Camera: model and mount.
    const bool pmd = a->camera.rfind("pmd", 0) == 0;
    if (a->camera != "kinect-static" && a->camera != "pmd-static" && a->camera != "kinect-hand" &&
        a->camera != "pmd-hand")
      throw std::runtime_error(
          "--camera must be kinect-static, pmd-static, kinect-hand or pmd-hand");
    const std::string model_file =
        !a->camera_model.empty()
            ? a->camera_model
            : calib_dir() + (pmd ? "/cameras/pmd-nano.yaml" : "/cameras/kinect-v1.yaml");
#ifdef SKINAID_HAVE_OPENNI2
    const perception::DepthCameraModel cam =
        openni2 ? openni2->camera_model() : perception::load_camera_model(model_file);
#else
    const perception::DepthCameraModel cam = perception::load_camera_model(model_file);
#endif
    perception::CameraMount mount;
    std::string mount_text = a->mount;
    if (mount_text.empty())
      mount_text = a->camera.find("hand") != std::string::npos ? "link:" + m.links().back().name
                                                               : "behind_user";
    Eigen::Isometry3d bMl = Eigen::Isometry3d::Identity();
    if (mount_text.rfind("link:", 0) == 0) {
      mount.link = mount_text.substr(5);
      const int li = m.link_index(mount.link);
      if (li < 0) throw std::runtime_error("--mount: the robot has no link '" + mount.link + "'");
      bMl = d.bMl[static_cast<std::size_t>(li)];
      // Optical z along the tip's x (approach), optical x along -y, optical y along -z.
      Eigen::Matrix3d R;
      R.col(0) = -Eigen::Vector3d::UnitY();
      R.col(1) = -Eigen::Vector3d::UnitZ();
      R.col(2) = Eigen::Vector3d::UnitX();
      mount.lMc.linear() = R;
      mount.lMc.translation() = Eigen::Vector3d(-0.10, 0.0, 0.05);  // behind the fingers, above
    } else {
      mount.scene_camera = mount_text;
    }
    const Eigen::Isometry3d wMc = sim::camera_pose(mount, scene, bMl);
    // The pipeline (perception/depth_mapper.hpp), over the scene and the camera.
    Eigen::AlignedBox3d box = geo.scene_bounds();
    box.extend(wMc.translation());
    box = Eigen::AlignedBox3d(box.min().array() - 0.1, box.max().array() + 0.1);
    perception::MapperParams mp;
    mp.occupancy.resolution = a->resolution;
    mp.leaf = a->leaf;
    mp.padding = a->padding;
    mp.discretize = a->discretize;
    perception::DepthMapper mapper(cam, m, box, mp);
    perception::RobotGeometry robot(m);
    robot.update(d, scene.wMb);
    sim::DepthRenderer renderer(cam, geo, a->seed, !a->no_noise);
    make_directories(a->out);
    std::unique_ptr<hw::KinectDriver> kinect;
    if (!a->fakenect.empty()) {
      ::setenv("FAKENECT_PATH", a->fakenect.c_str(), 1);
      kinect = std::make_unique<hw::KinectDriver>(hw::KinectConfig{});
      if (kinect->library_path().find("fakenect") == std::string::npos)
        throw std::runtime_error("--fakenect: this process uses " + kinect->library_path() +
                                 ", not fakenect's libfreenect.so; run with "
                                 "LD_LIBRARY_PATH=/usr/lib/x86_64-linux-gnu/fakenect");
    }
    perception::DepthImage depth;
    std::size_t frames = 0;
    double t_pipeline = 0.0;
#ifdef SKINAID_HAVE_OPENNI2
    const bool until_end = openni2 && openni2->is_playback();
#else
    const bool until_end = false;
#endif
    for (int f = 0; kinect || until_end ? true : f < a->frames; ++f) {
#ifdef SKINAID_HAVE_OPENNI2
      if (openni2) {
        hw::OpenNI2FrameInfo info;
        const Status st = openni2->read_depth(depth, &info, 2.0);
        if (st == Status::kTimeout && until_end) break;  // end of the recording
        if (st != Status::kOk)
          throw std::runtime_error("--openni2: reading depth frame " + std::to_string(frames + 1) +
                                   " from " + openni2->uri() + " failed: " + to_string(st));
      }
#endif
      if (use_openni2) {
        // the frame was read above
      } else if (kinect) {
        if (kinect->poll(1.0) != Status::kOk) break;  // end of the recording
        hw::FrameInfo info;
        if (kinect->latest_depth(depth, &info) != Status::kOk ||
            info.sequence != static_cast<std::uint64_t>(frames + 1))
          continue;  // a video frame, or no new depth frame yet
      } else {
        renderer.reseed(a->seed + static_cast<std::uint64_t>(f));
        depth = renderer.render(wMc, &robot);
      }
      MonotonicClock clock;
      if (mapper.process(depth, wMc, d, scene.wMb) != Status::kOk)
        throw std::runtime_error("depth frame " + std::to_string(frames + 1) +
                                 " does not fit the camera model " + cam.name);
      t_pipeline += clock.now();
      ++frames;
    }
    if (frames == 0) throw std::runtime_error("no depth frame to process");
    const perception::OccupancyGrid& grid = mapper.grid();
    const std::size_t removed = mapper.stats().self_removed, points = mapper.stats().points;
    std::vector<Eigen::Vector3f> pts;
    for (const auto& p : mapper.filtered().points) pts.emplace_back(p.x, p.y, p.z);
    sim::save_cloud(a->out + "/cloud.pcd", pts);
    const std::size_t bt = perception::write_bt(grid, a->out + "/map.bt");
    write_depth_png(depth, cam.max_range, a->out + "/depth.png");
    const double z = std::isfinite(a->slice_z) ? a->slice_z : wMc.translation().z();
    write_slice_png(grid, z, a->out + "/map_slice.png");
    std::size_t occ = 0, fre = 0;
    for (std::size_t i = 0; i < grid.size(); ++i) {
      occ += grid.state(i) == perception::VoxelState::kOccupied;
      fre += grid.state(i) == perception::VoxelState::kFree;
    }
    std::printf(
        "perceive: %zu frame(s) from %s, %dx%d, %zu valid pixels in the last frame\n"
        "  self-filter removed %zu points (padding %.3f m); %zu points after crop and %.3f m "
        "voxel grid\n"
        "  map %dx%dx%d at %.3f m: %zu occupied, %zu free, %zu unknown voxels\n"
        "  pipeline %.1f ms per frame (cloud, filters, self-filter, map, distance field)\n"
        "  wrote %s/cloud.pcd, map.bt (%zu voxels), depth.png, map_slice.png (z = %.2f m)\n",
        frames,
        kinect        ? "fakenect"
        : use_openni2 ? "openni2"
                      : a->camera.c_str(),
        depth.width, depth.height, depth.valid_count(), removed, a->padding, points, a->leaf,
        grid.dims().x(), grid.dims().y(), grid.dims().z(), grid.resolution(), occ, fre,
        grid.size() - occ - fre, 1e3 * t_pipeline / static_cast<double>(frames), a->out.c_str(), bt,
        z);
  });
}

}  // namespace skinaid::tools
