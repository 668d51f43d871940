// Writes the emulated OpenNI2 camera's frame file (sim_format.hpp) for the CLI test: scenes/fridge
// seen by the noise-free Kinect v1 model from the scene camera "behind_user", with the ASIBOT arm
// at the experiments' rest pose rendered in front of the scene, exactly as `skinaid perceive
// --camera kinect-static --camera-model OUT_CAMERA --no-noise` renders it; depths are quantised
// to the 1 mm pixels of a DEPTH_1_MM stream (invalid -> 0) and the field of view is the model's
// (2 atan(w / 2 fx)).
//
// OUT_CAMERA: calib/cameras/kinect-v1.yaml with the principal point moved from (319.5, 239.5) to
// OpenNI2's (w / 2, h / 2) = (320, 240), the only intrinsics an OpenNI2 stream can express. On
// these noise-free frames of axis-aligned surfaces the 1 cm voxel grid is sensitive to half a
// pixel (points exactly on a voxel boundary plane touch two layers), so both runs must use the
// same intrinsics to be comparable. Usage: openni2_sim_write_fridge OUT_FILE OUT_CAMERA [FRAMES]
#include <Eigen/Geometry>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <sstream>
#include <string>

#include "sim_format.hpp"
#include "skinaid/model/kinematics.hpp"
#include "skinaid/model/robot_config.hpp"
#include "skinaid/model/urdf_loader.hpp"
#include "skinaid/perception/camera.hpp"
#include "skinaid/perception/self_filter.hpp"
#include "skinaid/sim/depth_render.hpp"
#include "skinaid/sim/geometry.hpp"
#include "skinaid/sim/scene.hpp"

int main(int argc, char** argv) {
  using namespace skinaid;
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s OUT_FILE OUT_CAMERA [FRAMES]\n", argv[0]);
    return 2;
  }
  try {
    const int frames = argc > 3 ? std::atoi(argv[3]) : 1;
    const std::string src = SKINAID_SOURCE_DIR;
    {
      std::ifstream in(src + "/calib/cameras/kinect-v1.yaml");
      std::stringstream text;
      text << in.rdbuf();
      std::string yaml = text.str();
      const std::string from = "cx: 319.5, cy: 239.5", to = "cx: 320.0, cy: 240.0";
      const std::size_t at = yaml.find(from);
      if (at == std::string::npos) {
        std::fprintf(stderr, "kinect-v1.yaml: '%s' not found\n", from.c_str());
        return 1;
      }
      yaml.replace(at, from.size(), to);
      std::ofstream out(argv[2]);
      out << yaml;
      if (!out) {
        std::fprintf(stderr, "cannot write %s\n", argv[2]);
        return 1;
      }
    }
    const sim::Scene scene = sim::load_scene(src + "/scenes/fridge/scene.yaml");
    const sim::SceneGeometry geo(scene);
    const perception::DepthCameraModel cam = perception::load_camera_model(argv[2]);
    const model::RobotConfig rc = model::robot_config_from(src + "/calib/robots/asibot5.yaml");
    const model::Model m = model::load_urdf_file(rc.urdf, rc.chain);
    Eigen::VectorXd q = Eigen::VectorXd::Zero(m.nq());
    if (m.nq() == 5) q << 0, -0.84, 2.5, -0.09, 0;  // as tools/cmd_perceive.cpp
    model::Data d(m);
    model::forward_kinematics(m, d, q);
    perception::RobotGeometry robot(m);
    robot.update(d, scene.wMb);
    perception::CameraMount mount;
    mount.scene_camera = "behind_user";
    const Eigen::Isometry3d wMc = sim::camera_pose(mount, scene, Eigen::Isometry3d::Identity());
    sim::DepthRenderer renderer(cam, geo, 1, /*noise=*/false);
    const perception::Intrinsics& k = cam.intrinsics;

    test::oni_sim::Sequence s;
    s.width = static_cast<std::uint32_t>(k.width);
    s.height = static_cast<std::uint32_t>(k.height);
    s.fps = 30;
    s.pixel_format = 100;
    s.hfov = static_cast<float>(2.0 * std::atan(0.5 * k.width / k.fx));
    s.vfov = static_cast<float>(2.0 * std::atan(0.5 * k.height / k.fy));
    s.min_value = static_cast<std::uint32_t>(std::lround(cam.min_range * 1e3));
    s.max_value = static_cast<std::uint32_t>(std::lround(cam.max_range * 1e3));
    s.modes = {{100, s.width, s.height, 30}};
    for (int f = 0; f < std::max(1, frames); ++f) {
      const perception::DepthImage& img = renderer.render(wMc, &robot);
      std::vector<std::uint16_t> px(img.data.size(), 0);
      for (std::size_t i = 0; i < px.size(); ++i) {
        const float z = img.data[i];
        if (std::isfinite(z) && z > 0.0f && z * 1e3f < 65535.0f)
          px[i] = static_cast<std::uint16_t>(std::lround(z * 1e3f));
      }
      s.depth.push_back(std::move(px));
    }
    if (!test::oni_sim::write_sequence(argv[1], s)) {
      std::fprintf(stderr, "cannot write %s\n", argv[1]);
      return 1;
    }
    std::printf("wrote %s: %zu frame(s) %ux%u, hfov %.4f rad, vfov %.4f rad\n", argv[1],
                s.depth.size(), s.width, s.height, static_cast<double>(s.hfov),
                static_cast<double>(s.vfov));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  return 0;
}
