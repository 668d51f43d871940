// skinaid calibrate: captures (simulated now), camera intrinsics and eye-in-hand hand-eye from
// a capture folder (vision/capture.hpp, vision/calibration.hpp), with self-describing outputs.
#include <visp3/core/vpXmlParserCamera.h>
#include <visp3/io/vpImageIo.h>

#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <memory>

#include "commands.hpp"
#include "skinaid/vision/capture.hpp"
#include "skinaid/vision/servo_sim.hpp"

namespace skinaid::tools {

namespace {

std::string now_utc() {
  char buf[32];
  const std::time_t t = std::time(nullptr);
  std::strftime(buf, sizeof(buf), "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buf;
}

// Detect the board in every image of a capture (full-resolution quads).
std::vector<vision::BoardView> observe(const vision::Capture& cap, const vpCameraParameters& cam) {
  vision::TagDetectorParams dp;
  dp.quad_decimate = 1.0f;
  vision::TagDetector det(dp);
  std::vector<vision::BoardView> views;
  for (const std::string& f : cap.images) {
    vpImage<unsigned char> I;
    vpImageIo::read(I, f);
    if (static_cast<int>(I.getWidth()) != cap.width ||
        static_cast<int>(I.getHeight()) != cap.height)
      throw std::runtime_error(f + ": image is " + std::to_string(I.getWidth()) + "x" +
                               std::to_string(I.getHeight()) + ", capture.yaml says " +
                               std::to_string(cap.width) + "x" + std::to_string(cap.height));
    std::vector<vision::TagObservation> seen;
    det.detect(I, cam, seen);
    views.push_back(vision::observe_board(cap.board, seen));
  }
  return views;
}

}  // namespace

void add_calibrate_commands(CLI::App& app) {
  CLI::App* cal = app.add_subcommand("calibrate", "camera calibration from tag-board captures");
  cal->require_subcommand(1);
  const std::string camera_file = calib_dir() + "/cameras/hand-rgb.xml";

  // capture (simulated)
  struct CaptureArgs {
    std::string out, camera = "hand_rgb";
    int views = 12;
    std::uint64_t seed = 1;
  };
  auto ca = std::make_shared<CaptureArgs>();
  CLI::App* c = cal->add_subcommand(
      "capture", "simulate an eye-in-hand capture of the tag board (images + robot poses)");
  c->add_option("--out", ca->out, "capture folder")->required();
  c->add_option("--views", ca->views, "number of views")->capture_default_str();
  c->add_option("--seed", ca->seed, "viewpoint and noise seed");
  c->add_option("--camera", ca->camera, "camera of calib/cameras/hand-rgb.xml");
  c->callback([ca, camera_file] {
    const vpCameraParameters cam = vision::load_visp_camera(camera_file, ca->camera, 640, 480);
    vision::ServoSimConfig defaults;  // its eMc: the hand camera of skinaid servo
    std::vector<vpImage<unsigned char>> images;
    std::vector<Eigen::Isometry3d> bMe;
    vision::simulate_capture(cam, 640, 480, vision::TagBoard{}, defaults.eMc, ca->views, ca->seed,
                             images, bMe);
    vision::write_capture(ca->out, vision::TagBoard{}, images, bMe,
                          "skinaid calibrate capture --views " + std::to_string(ca->views) +
                              " --seed " + std::to_string(ca->seed));
    std::printf("wrote %d views to %s (capture.yaml, poses.csv, images/)\n", ca->views,
                ca->out.c_str());
  });

  // intrinsics
  struct IntrinsicsArgs {
    std::string dir, out, guess = "hand_rgb";
  };
  auto ia = std::make_shared<IntrinsicsArgs>();
  CLI::App* i = cal->add_subcommand("intrinsics", "px, py, u0, v0 from a capture folder");
  i->add_option("dir", ia->dir, "capture folder")->required()->check(CLI::ExistingDirectory);
  i->add_option("--out", ia->out, "write the camera as ViSP XML (camera name 'calibrated')");
  i->add_option("--guess", ia->guess, "starting camera of calib/cameras/hand-rgb.xml");
  i->callback([ia, camera_file] {
    const vision::Capture cap = vision::load_capture(ia->dir);
    const vpCameraParameters guess =
        vision::load_visp_camera(camera_file, ia->guess, cap.width, cap.height);
    const std::vector<vision::BoardView> views = observe(cap, guess);
    const vision::IntrinsicsResult r = vision::calibrate_intrinsics(views, guess);
    std::printf(
        "intrinsics from %d views (%d points): px %.3f py %.3f u0 %.3f v0 %.3f [px], "
        "reprojection RMS %.3f px\n",
        r.views, r.points, r.cam.get_px(), r.cam.get_py(), r.cam.get_u0(), r.cam.get_v0(),
        r.rms_px);
    if (!ia->out.empty()) {
      vpXmlParserCamera xml;
      const std::string info = "produced_by: skinaid calibrate intrinsics " + ia->dir +
                               "; date: " + now_utc() + "; views: " + std::to_string(r.views) +
                               "; points: " + std::to_string(r.points) +
                               "; reprojection_rms_px: " + std::to_string(r.rms_px) +
                               "; model: pinhole without distortion; units: px";
      if (xml.save(r.cam, ia->out, "calibrated", static_cast<unsigned int>(cap.width),
                   static_cast<unsigned int>(cap.height), info) != vpXmlParserCamera::SEQUENCE_OK)
        throw std::runtime_error("cannot write " + ia->out);
      std::printf("wrote %s (camera 'calibrated')\n", ia->out.c_str());
    }
  });

  // handeye (eye-in-hand)
  struct HandEyeArgs {
    std::string dir, out, camera = "hand_rgb";
  };
  auto ha = std::make_shared<HandEyeArgs>();
  CLI::App* h = cal->add_subcommand("handeye", "eye-in-hand eMc from a capture folder");
  h->add_option("dir", ha->dir, "capture folder")->required()->check(CLI::ExistingDirectory);
  h->add_option("--camera", ha->camera, "camera of calib/cameras/hand-rgb.xml (intrinsics)");
  h->add_option("--out", ha->out, "write eMc as a self-describing YAML file");
  h->callback([ha, camera_file] {
    const vision::Capture cap = vision::load_capture(ha->dir);
    const vpCameraParameters cam =
        vision::load_visp_camera(camera_file, ha->camera, cap.width, cap.height);
    const std::vector<vision::BoardView> views = observe(cap, cam);
    std::vector<Eigen::Isometry3d> bMe, cMo;
    for (std::size_t k = 0; k < views.size(); ++k) {
      if (views[k].tags < 2) continue;  // too weak a view
      bMe.push_back(cap.bMe[k]);
      cMo.push_back(vision::board_pose(views[k], cam));
    }
    const vision::HandEyeResult r = vision::calibrate_eye_in_hand(bMe, cMo);
    const Eigen::Vector3d t = r.eMc.translation();
    const Eigen::Quaterniond q(r.eMc.linear());
    std::printf(
        "eMc from %zu views: t = (%.4f, %.4f, %.4f) m, q = (%.5f, %.5f, %.5f, %.5f); "
        "residual %.2f mm, %.3f deg\n",
        bMe.size(), t.x(), t.y(), t.z(), q.w(), q.x(), q.y(), q.z(), 1e3 * r.residual_m,
        r.residual_rad * 180.0 / M_PI);
    if (!ha->out.empty()) {
      std::ofstream f(ha->out);
      f << "# Camera on the end effector (eye-in-hand). Frames: eMc = camera frame c (optical: x "
           "right, y down, z forward) in the end-effector frame e.\n"
        << "frame: eMc\nunits: {translation: m, quaternion: 1}\n"
        << "translation: [" << t.x() << ", " << t.y() << ", " << t.z() << "]\n"
        << "quaternion_wxyz: [" << q.w() << ", " << q.x() << ", " << q.y() << ", " << q.z() << "]\n"
        << "residual: {translation_m: " << r.residual_m << ", rotation_rad: " << r.residual_rad
        << ", views: " << bMe.size() << "}\n"
        << "produced_by: \"skinaid calibrate handeye " << ha->dir << "\"\n"
        << "date: " << now_utc() << "\n";
      if (!f) throw std::runtime_error("cannot write " + ha->out);
      std::printf("wrote %s\n", ha->out.c_str());
    }
  });
}

}  // namespace skinaid::tools
