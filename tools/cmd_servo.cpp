// skinaid servo: the AprilTag visual-servo approach to a can in simulation, through the aid.
#include <cstdio>
#include <memory>

#include "commands.hpp"
#include "skinaid/aid/weight_set.hpp"
#include "skinaid/core/run_log.hpp"
#include "skinaid/vision/servo_sim.hpp"

namespace skinaid::tools {

void add_servo_command(CLI::App& app) {
  struct Args {
    std::string scene, robot, layout, params, sensors, camera, weights, out;
    int target = 3;
    double standoff = 0.15, rate = 20.0, timeout = 20.0, tag_size = 0.03;
    int decimate = 2;
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "servo", "visual-servo the gripper to a tagged can's pre-grasp pose, through the aid");
  a->scene = calib_dir() + "/../scenes/fridge/scene.yaml";
  a->robot = calib_dir() + "/robots/asibot5.yaml";
  a->layout = calib_dir() + "/skins/asibot5-exp1.yaml";
  a->params = calib_dir() + "/aid/paper-exp1.yaml";
  a->sensors = calib_dir() + "/sensors";
  a->camera = calib_dir() + "/cameras/hand-rgb.xml";
  cmd->add_option("--scene", a->scene, "scene file (tags are put on its target cans)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--target", a->target, "target task / tag id")->capture_default_str();
  cmd->add_option("--robot", a->robot, "robot configuration")->check(CLI::ExistingFile);
  cmd->add_option("--layout", a->layout, "skin layout")->check(CLI::ExistingFile);
  cmd->add_option("--params", a->params, "aid parameters")->check(CLI::ExistingFile);
  cmd->add_option("--camera", a->camera, "ViSP XML camera file (camera hand_rgb, 640x480)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--weights", a->weights, "aid weight set to load (learning off)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--standoff", a->standoff, "start this far back from the goal [m]");
  cmd->add_option("--rate", a->rate, "camera frame rate [Hz]");
  cmd->add_option("--timeout", a->timeout, "servo time limit [s]");
  cmd->add_option("--tag-size", a->tag_size, "tag black-square edge [m]");
  cmd->add_option("--decimate", a->decimate, "read the image out at every n-th pixel");
  cmd->add_option("--out", a->out, "write servo.csv (per control tick) into this directory");
  cmd->callback([a] {
    vision::ServoSimConfig c;
    c.scene = a->scene;
    c.robot = a->robot;
    c.layout = a->layout;
    c.aid = a->params;
    c.sensors = a->sensors;
    c.camera_file = a->camera;
    c.target = a->target;
    c.standoff = a->standoff;
    c.rate = a->rate;
    c.timeout = a->timeout;
    c.tag_size = a->tag_size;
    c.decimate = a->decimate;
    aid::WeightSet w;
    if (!a->weights.empty()) {
      w = aid::load_weight_set(a->weights);
      c.weights = &w;
    }
    std::unique_ptr<RunLogWriter> log;
    if (!a->out.empty()) {
      make_directories(a->out);
      log = std::make_unique<RunLogWriter>(
          a->out + "/servo.csv", vision::servo_log_columns(),
          std::vector<std::pair<std::string, std::string>>{{"produced_by", "skinaid servo"},
                                                           {"target", std::to_string(a->target)}});
    }
    const vision::ServoSimResult r = vision::run_servo_simulation(c, log.get());
    if (log) log->flush();
    std::printf(
        "servo to target %d: %s after %.2f s (%d camera frames, %d without the tag); final error "
        "%.1f mm, %.2f deg; aid: %d assisted ticks, r_max up to %.2f\n",
        a->target, r.converged ? "converged" : "NOT converged", r.time_s, r.frames, r.lost,
        1e3 * r.position_error, r.rotation_error * 57.29577951308232, r.assisted, r.r_max);
    if (!a->out.empty()) std::printf("wrote %s/servo.csv\n", a->out.c_str());
    if (!r.converged) throw std::runtime_error("the servo did not converge");
  });
}

}  // namespace skinaid::tools
