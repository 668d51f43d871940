#pragma once
//! \file skin_capture_fixtures.hpp
//! Shared set-up for the skin-vs-camera tests: a simulated skin capture of the experiment-1 skin
//! in the fridge scene, seen by the Kinect behind the user (vision::simulate_skin_capture), with
//! the capture's file references set as `skinaid calibrate capture --skin` writes them
//! (relative to calib/).

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "skinaid/model/robot_config.hpp"
#include "skinaid/model/urdf_loader.hpp"
#include "skinaid/skin/layout_io.hpp"
#include "skinaid/vision/capture.hpp"
#include "support/aid_fixtures.hpp"

namespace skinaid::testing {

//! A simulated skin capture: the sampled readings and poses, the depth frames, and the true
//! response gains and offsets the capture was made with.
struct SimulatedSkinCapture {
  vision::SkinCapture skin;
  std::vector<perception::DepthImage> frames;
  Eigen::VectorXd gain, offset;  //!< per proximity sensor, in skin.sensor_ids order
};

//! The fridge scene, the ASIBOT-like arm, the experiment-1 skin and joint ranges around the rest
//! pose that keep the arm clear of the scene.
struct FridgeSkinCaptureSetup {
  sim::Scene scene = sim::load_scene(std::string(SKINAID_SOURCE_DIR) + "/scenes/fridge/scene.yaml");
  model::RobotConfig rc = model::robot_config_from(calib("robots/asibot5.yaml"));
  model::Model model = model::load_urdf_file(rc.urdf, rc.chain);
  skin::SkinLayout layout = skin::load_layout(calib("skins/asibot5-exp1.yaml"));
  Eigen::VectorXd q_rest = (Eigen::VectorXd(5) << 0, -0.84, 2.5, -0.09, 0).finished();
  Eigen::VectorXd q_low = (Eigen::VectorXd(5) << -0.5, -0.4, 0.5, -0.7, -1.2).finished();
  Eigen::VectorXd q_high = (Eigen::VectorXd(5) << 0.5, 0.9, 2.3, 0.7, 1.2).finished();

  //! `samples` arm poses, `frames` depth frames, hardware perturbations `hw`, seeded.
  SimulatedSkinCapture simulate(int frames, int samples, const vision::SkinHardwareSim& hw,
                                std::uint64_t seed) const {
    SimulatedSkinCapture c;
    vision::simulate_skin_capture(
        scene, model, layout, calib("sensors"), calib("cameras/kinect-v1.yaml"), "behind_user",
        frames, q_rest, q_low, q_high, samples, hw, seed, c.skin, c.frames, c.gain, c.offset);
    c.skin.robot = "robots/asibot5.yaml";
    c.skin.layout = "skins/asibot5-exp1.yaml";
    c.skin.sensors = "sensors";
    c.skin.depth_camera = "cameras/kinect-v1.yaml";
    return c;
  }
};

}  // namespace skinaid::testing
