// Skin against camera (skin_calibration.hpp): the IR sensors of the experiment-1 skin read
// through perturbed responses (gain, offset) and one sensor mounted 25 degrees off its nominal
// direction; the depth map of the Kinect behind the user (its sub-voxel surface, SurfaceMap)
// predicts what they should read. The fit flags the misaligned sensor with its tilt and no other,
// and recovers the gains within 5 % (median and 90th percentile) and the offsets to about 1 % of
// the signal span.
#include "skinaid/vision/skin_calibration.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>
#include <vector>

#include "skinaid/model/kinematics.hpp"
#include "skinaid/model/robot_config.hpp"
#include "skinaid/model/urdf_loader.hpp"
#include "skinaid/perception/depth_mapper.hpp"
#include "skinaid/sim/depth_render.hpp"
#include "skinaid/sim/sensors.hpp"
#include "skinaid/skin/layout_io.hpp"
#include "skinaid/vision/capture.hpp"
#include "support/aid_fixtures.hpp"
#include "support/skin_capture_fixtures.hpp"

using namespace skinaid;
using skinaid::testing::calib;

TEST(SkinCalibration, RecoversResponsesAndFlagsTheMisalignedSensor) {
  const sim::Scene scene =
      sim::load_scene(std::string(SKINAID_SOURCE_DIR) + "/scenes/fridge/scene.yaml");
  const sim::SceneGeometry geo(scene);
  const model::RobotConfig rc = model::robot_config_from(calib("robots/asibot5.yaml"));
  const model::Model m = model::load_urdf_file(rc.urdf, rc.chain);
  const skin::SkinLayout nominal = skin::load_layout(calib("skins/asibot5-exp1.yaml"));
  // The hardware: one gripper GP2D120 turned 25 deg about its link's z axis.
  skin::SkinLayout truth = nominal;
  const std::string rotated = "link5_p1";
  for (auto& l : truth.links)
    for (auto& p : l.proximity)
      if (p.id == rotated)
        p.direction =
            Eigen::AngleAxisd(25.0 * M_PI / 180.0, Eigen::Vector3d::UnitZ()) * p.direction;
  sim::SensorSimParams sp;
  sp.seed = 3;
  sim::SkinSimulator hardware(m, truth, geo, calib("sensors"), sp);
  const std::size_t n = hardware.proximity_count();
  // Perturbed responses: reading = g (model reading) + o, seeded.
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> ug(0.85, 1.15), uo(-0.05, 0.05);
  Eigen::VectorXd gain(static_cast<Eigen::Index>(n)), offset(static_cast<Eigen::Index>(n));
  for (std::size_t j = 0; j < n; ++j) {
    gain[static_cast<Eigen::Index>(j)] = ug(rng);
    offset[static_cast<Eigen::Index>(j)] = uo(rng);
  }
  // The depth map: 5 noisy Kinect frames from behind the user, arm at rest, 1 cm voxels.
  perception::DepthCameraModel cam = perception::load_camera_model(calib("cameras/kinect-v1.yaml"));
  const Eigen::Isometry3d wMc = scene.cameras.at("behind_user");
  Eigen::AlignedBox3d box = geo.scene_bounds();
  box.extend(wMc.translation());
  perception::MapperParams mp;
  mp.occupancy.resolution = 0.01;
  mp.leaf = 0.005;
  perception::DepthMapper mapper(cam, m, box, mp);
  model::Data data(m);
  Eigen::VectorXd q(5);
  q << 0, -0.84, 2.5, -0.09, 0;
  model::forward_kinematics(m, data, q);
  perception::RobotGeometry posed(m);
  posed.update(data, scene.wMb);
  sim::DepthRenderer renderer(cam, geo, 5, /*noise=*/true);
  vision::SurfaceMap surface(mapper.grid());
  for (int f = 0; f < 5; ++f) {
    renderer.reseed(100 + static_cast<std::uint64_t>(f));
    ASSERT_EQ(mapper.process(renderer.render(wMc, &posed), wMc, data, scene.wMb), Status::kOk);
    surface.integrate(mapper, wMc);
  }
  std::printf("grid %d x %d x %d voxels, surface map %zu blocks\n", mapper.grid().dims().x(),
              mapper.grid().dims().y(), mapper.grid().dims().z(), surface.blocks());
  // Samples: seeded arm poses in front of and into the fridge, contact-free.
  vision::SkinCalibrator calibrator(m, nominal, calib("sensors"));
  std::uniform_real_distribution<double> u1(-0.5, 0.5), u2(-0.4, 0.9), u3(0.5, 2.3), u4(-0.7, 0.7),
      u5(-1.2, 1.2);
  Eigen::VectorXd taxels = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(hardware.taxel_count()));
  Eigen::VectorXd prox = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(n));
  sim::ContactReport contacts = hardware.make_report();
  int used = 0;
  for (int k = 0; k < 3000 && used < 1200; ++k) {
    q << u1(rng), u2(rng), u3(rng), u4(rng), u5(rng);
    model::forward_kinematics(m, data, q);
    hardware.simulate(data, taxels, prox, &contacts);
    if (contacts.count > 0) continue;
    for (std::size_t j = 0; j < n; ++j) {
      const auto J = static_cast<Eigen::Index>(j);
      prox[J] = gain[J] * prox[J] + offset[J];
    }
    calibrator.add(data, scene.wMb, prox, mapper.grid(), mapper.field(), &surface);
    ++used;
  }
  ASSERT_GT(used, 500);
  const std::vector<vision::SensorFit> fits = calibrator.fit();
  ASSERT_EQ(fits.size(), n);
  int fitted = 0, recovered = 0, false_flags = 0;
  std::vector<double> gain_err, offset_err;
  bool rotated_flagged = false;
  for (std::size_t j = 0; j < n; ++j) {
    const vision::SensorFit& f = fits[j];
    if (!f.fitted) continue;
    ++fitted;
    const auto J = static_cast<Eigen::Index>(j);
    if (f.id == rotated) {
      rotated_flagged = f.flagged;
      std::printf(
          "%s: flagged %d, rms %.3f, unexplained %.3f (limit %.3f), likely tilt %.1f deg (rms "
          "%.3f)\n",
          f.id.c_str(), f.flagged, f.rms, f.unexplained, f.flag_limit, f.likely_tilt_deg,
          f.likely_rms);
      if (f.flagged) {
        EXPECT_NEAR(f.likely_tilt_deg, 25.0, 5.0);
      }
      continue;
    }
    if (f.flagged) {
      ++false_flags;
      std::printf(
          "%s wrongly flagged: %d samples, rms %.3f, unexplained %.3f (limit %.3f), gain "
          "%.3f (true %.3f)\n",
          f.id.c_str(), f.samples, f.rms, f.unexplained, f.flag_limit, f.gain,
          gain[static_cast<Eigen::Index>(j)]);
    }
    if (f.samples >= 40) {
      gain_err.push_back(std::abs(f.gain - gain[J]) / gain[J]);
      offset_err.push_back(std::abs(f.offset - offset[J]) / 2.35);  // of the GP2D120 span
      ++recovered;
    }
  }
  std::sort(gain_err.begin(), gain_err.end());
  std::sort(offset_err.begin(), offset_err.end());
  auto quant = [](const std::vector<double>& v, double p) {
    return v.empty() ? 0.0 : v[static_cast<std::size_t>(p * static_cast<double>(v.size() - 1))];
  };
  std::printf(
      "%d samples, %d of %zu sensors fitted, %d with >= 40 samples; gain error median "
      "%.1f %%, 90th %.1f %%, max %.1f %%; offset error median %.1f %% of the span; %d "
      "sensors with the right pose flagged\n",
      used, fitted, n, recovered, 100 * quant(gain_err, 0.5), 100 * quant(gain_err, 0.9),
      100 * quant(gain_err, 1.0), 100 * quant(offset_err, 0.5), false_flags);
  EXPECT_TRUE(rotated_flagged);
  EXPECT_EQ(false_flags, 0);
  EXPECT_GE(fitted, 20);
  ASSERT_GE(recovered, 10);
  // The target: gains within 5 % (here for the median and 90 % of the sensors).
  EXPECT_LE(quant(gain_err, 0.5), 0.05);
  EXPECT_LE(quant(gain_err, 0.9), 0.05);
  EXPECT_LE(quant(offset_err, 0.5), 0.02);
}

// The same calibration from a capture on disk (capture.hpp version 2, as `skinaid calibrate
// capture --skin` writes it and `skinaid calibrate skin` reads it): readings and joints in
// skin.csv, the map from 16-bit depth frames, capture seed 3 (where the older unexplained-variance
// rule missed the rotated sensor). The misaligned sensor is flagged (a tilted direction explains
// its readings far better), no correctly mounted one is, and the gains are within 5 %.
TEST(SkinCalibration, FromACaptureOnDisk) {
  vision::SkinHardwareSim hw;
  hw.rotated = "link5_p1";
  const skinaid::testing::SimulatedSkinCapture sim_capture =
      skinaid::testing::FridgeSkinCaptureSetup{}.simulate(5, 1200, hw, 3);
  const vision::SkinCapture& skin = sim_capture.skin;
  const std::vector<perception::DepthImage>& frames = sim_capture.frames;
  const Eigen::VectorXd& gain = sim_capture.gain;
  const std::string dir = std::string(SKINAID_BINARY_DIR) + "/capture_skin_calibration";
  std::filesystem::remove_all(dir);
  vision::write_capture(dir, vision::TagBoard{}, {}, {}, "test", &skin, &frames);
  const vision::Capture cap = vision::load_capture(dir);
  const std::string root = std::string(SKINAID_SOURCE_DIR) + "/calib";
  const std::vector<vision::SensorFit> fits = vision::calibrate_skin_capture(cap, root);
  ASSERT_EQ(fits.size(), skin.sensor_ids.size());
  int flagged_right = 0, fitted = 0;
  bool rotated_flagged = false;
  std::vector<double> gain_err;
  for (std::size_t j = 0; j < fits.size(); ++j) {
    const vision::SensorFit& f = fits[j];
    if (!f.fitted) continue;
    ++fitted;
    if (f.id == hw.rotated) {
      rotated_flagged = f.flagged;
      std::printf(
          "%s from the capture: flagged %d, rms %.3f, unexplained %.3f (limit %.3f), likely "
          "tilt %.1f deg\n",
          f.id.c_str(), f.flagged, f.rms, f.unexplained, f.flag_limit, f.likely_tilt_deg);
      if (f.flagged) {
        EXPECT_NEAR(f.likely_tilt_deg, hw.rotation_deg, 5.0);
      }
      continue;
    }
    if (f.flagged) {
      ++flagged_right;
      std::printf("%s wrongly flagged: unexplained %.3f (limit %.3f)\n", f.id.c_str(),
                  f.unexplained, f.flag_limit);
    }
    if (f.samples >= 40)
      gain_err.push_back(std::abs(f.gain - gain[static_cast<Eigen::Index>(j)]) /
                         gain[static_cast<Eigen::Index>(j)]);
  }
  std::sort(gain_err.begin(), gain_err.end());
  ASSERT_GE(gain_err.size(), 10u);
  const double med = gain_err[gain_err.size() / 2];
  std::printf(
      "from the capture: %d sensors fitted, gain error median %.1f %% over %zu sensors, "
      "%d correctly mounted sensors flagged\n",
      fitted, 100 * med, gain_err.size(), flagged_right);
  EXPECT_TRUE(rotated_flagged);
  EXPECT_EQ(flagged_right, 0);
  EXPECT_LE(med, 0.05);
  // A capture without a skin part is refused with what to do.
  vision::Capture no_skin = cap;
  no_skin.has_skin = false;
  try {
    vision::calibrate_skin_capture(no_skin, root);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("has no skin part"), std::string::npos) << e.what();
  }
  // Sensor columns that are not the layout's.
  vision::Capture renamed = cap;
  renamed.skin.sensor_ids[0] = "other";
  EXPECT_THROW(vision::calibrate_skin_capture(renamed, root), std::runtime_error);
}
