// Intrinsic and eye-in-hand calibration on simulated images of an AprilTag board with known
// ground truth (calibration.hpp): focal lengths within 1 %, reprojection RMS < 0.5 px, with a
// distorted lens kud too (lens.hpp); hand-eye within 2 mm and 0.2 deg; bad data refused.
#include "skinaid/vision/calibration.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <random>

#include "skinaid/sim/depth_render.hpp"
#include "skinaid/vision/lens.hpp"
#include "support/aid_fixtures.hpp"

using namespace skinaid;
using namespace skinaid::vision;
using skinaid::testing::calib;

namespace {

constexpr double kPi = 3.14159265358979323846;

using sim::look_at;

struct BoardRig {
  sim::Scene scene;  // empty: only the board
  sim::SceneGeometry geo{scene};
  vpCameraParameters cam = load_visp_camera(calib("cameras/hand-rgb.xml"), "hand_rgb", 640, 480);
  TagBoard board;  // 3 x 4 tags of 4 cm
  // The board upright in the plane x = 0.8 m, facing -x (towards the origin).
  Eigen::Isometry3d wMo = [] {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear().col(0) = -Eigen::Vector3d::UnitY();  // board x: right as seen from the origin
    T.linear().col(1) = Eigen::Vector3d::UnitZ();   // board y: up
    T.linear().col(2) = -Eigen::Vector3d::UnitX();  // out of the face, towards the origin
    T.translation() = Eigen::Vector3d(0.8, 0.0, 0.0);
    return T;
  }();
  BoardView view(const Eigen::Isometry3d& wMc, std::uint64_t seed) { return view(wMc, seed, cam); }
  BoardView view(const Eigen::Isometry3d& wMc, std::uint64_t seed, const vpCameraParameters& c) {
    ImageSimParams ip;
    ip.seed = seed;
    ImageSimulator imager(geo, c, ip, board.placed(wMo));
    TagDetectorParams dp;
    dp.quad_decimate = 1.0f;
    TagDetector det(dp);
    std::vector<TagObservation> seen;
    EXPECT_EQ(det.detect(imager.render(wMc), c, seen), Status::kOk);
    return observe_board(board, seen);
  }
  // Viewpoints around the board: distance 0.35-0.6 m, up to ~35 deg off its normal, rolled;
  // with `aim` > 0 the camera looks at a point up to aim [m] beside the board's centre (in the
  // board's plane), so that the board also fills the image's edges and corners.
  std::vector<Eigen::Isometry3d> viewpoints(int n, std::uint64_t seed, double aim = 0.0) const {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> dist(0.35, 0.6), ang(-0.6, 0.6), roll(-0.4, 0.4),
        off(-1.0, 1.0);
    std::vector<Eigen::Isometry3d> out;
    const Eigen::Vector3d c = wMo.translation();
    for (int k = 0; k < n; ++k) {
      const double d = dist(rng), a = ang(rng), b = ang(rng), r = roll(rng);
      const Eigen::Vector3d from =
          c + d * Eigen::Vector3d(-std::cos(a) * std::cos(b), std::sin(a), std::sin(b));
      const Eigen::Vector3d up =
          Eigen::AngleAxisd(r, (c - from).normalized()) * Eigen::Vector3d::UnitZ();
      Eigen::Vector3d target = c;
      if (aim > 0.0)
        target += wMo.linear() * Eigen::Vector3d(aim * off(rng), 0.75 * aim * off(rng), 0.0);
      out.push_back(look_at(from, target, up));
    }
    return out;
  }
};

}  // namespace

TEST(Calibration, BoardPoseFromOneView) {
  BoardRig rig;
  const Eigen::Isometry3d wMc = look_at({0.35, 0.05, 0.05}, rig.wMo.translation());
  const BoardView v = rig.view(wMc, 1);
  EXPECT_EQ(v.tags, 12);
  const Eigen::Isometry3d cMo = board_pose(v, rig.cam);
  const Eigen::Isometry3d truth = wMc.inverse() * rig.wMo;
  EXPECT_LT((cMo.translation() - truth.translation()).norm(), 0.002);
  EXPECT_LT(Eigen::AngleAxisd(cMo.linear().transpose() * truth.linear()).angle(),
            0.2 * kPi / 180.0);
}

TEST(Calibration, IntrinsicsFromBoardViewsRecoverTheCamera) {
  BoardRig rig;
  std::vector<BoardView> views;
  std::uint64_t seed = 10;
  for (const Eigen::Isometry3d& wMc : rig.viewpoints(10, 77))
    views.push_back(rig.view(wMc, ++seed));
  vpCameraParameters guess(550.0, 560.0, 310.0, 250.0);  // 8 % off, 10 px off
  const IntrinsicsResult r = calibrate_intrinsics(views, guess);
  EXPECT_GE(r.views, 8);
  EXPECT_LT(r.rms_px, 0.5);
  EXPECT_NEAR(r.cam.get_px(), rig.cam.get_px(), 0.01 * rig.cam.get_px());
  EXPECT_NEAR(r.cam.get_py(), rig.cam.get_py(), 0.01 * rig.cam.get_py());
  EXPECT_NEAR(r.cam.get_u0(), rig.cam.get_u0(), 3.0);
  EXPECT_NEAR(r.cam.get_v0(), rig.cam.get_v0(), 3.0);
  std::printf(
      "intrinsics: px %.2f py %.2f u0 %.2f v0 %.2f (true 600, 600, 319.5, 239.5), RMS %.3f px, "
      "%d views, %d points\n",
      r.cam.get_px(), r.cam.get_py(), r.cam.get_u0(), r.cam.get_v0(), r.rms_px, r.views, r.points);
  // Too few views are refused with the count.
  const std::vector<BoardView> two(views.begin(), views.begin() + 2);
  try {
    calibrate_intrinsics(two, guess);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(">= 3 views"), std::string::npos) << e.what();
  }
}

TEST(Calibration, EyeInHandRecoversTheCameraOnTheHand) {
  BoardRig rig;
  // The true camera on the end effector.
  Eigen::Isometry3d eMc = Eigen::Isometry3d::Identity();
  eMc.linear() = (Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitX()) *
                  Eigen::AngleAxisd(-0.2, Eigen::Vector3d::UnitY()))
                     .toRotationMatrix();
  eMc.translation() = Eigen::Vector3d(0.03, -0.05, 0.08);
  std::vector<Eigen::Isometry3d> bMe, cMo;
  std::uint64_t seed = 40;
  for (const Eigen::Isometry3d& wMc : rig.viewpoints(10, 5)) {  // base = world
    bMe.push_back(wMc * eMc.inverse());
    cMo.push_back(board_pose(rig.view(wMc, ++seed), rig.cam));
  }
  const HandEyeResult r = calibrate_eye_in_hand(bMe, cMo);
  const double dt = (r.eMc.translation() - eMc.translation()).norm();
  const double dr = Eigen::AngleAxisd(r.eMc.linear().transpose() * eMc.linear()).angle();
  EXPECT_LT(dt, 0.002) << dt;
  EXPECT_LT(dr, 0.2 * kPi / 180.0) << dr;
  EXPECT_LT(r.residual_m, 0.003);
  std::printf(
      "hand-eye: translation error %.2f mm, rotation error %.3f deg; residual %.2f mm, "
      "%.3f deg\n",
      1e3 * dt, dr * 180.0 / kPi, 1e3 * r.residual_m, r.residual_rad * 180.0 / kPi);
  // Bad data.
  EXPECT_THROW(calibrate_eye_in_hand({bMe[0], bMe[1]}, {cMo[0], cMo[1]}), ConfigError);
  EXPECT_THROW(calibrate_eye_in_hand(bMe, {cMo[0], cMo[1], cMo[2]}), ConfigError);
  // Rotations all about one axis: refused as degenerate.
  std::vector<Eigen::Isometry3d> flat_e, flat_c;
  for (int k = 0; k < 5; ++k) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = Eigen::AngleAxisd(0.2 * k, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    T.translation() = Eigen::Vector3d(0.1 * k, 0.0, 0.0);
    flat_e.push_back(T);
    flat_c.push_back((T * eMc).inverse() * rig.wMo);
  }
  try {
    calibrate_eye_in_hand(flat_e, flat_c);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("about one axis"), std::string::npos) << e.what();
  }
}

TEST(Calibration, EyeToHandRecoversTheStaticCamera) {
  // A camera fixed in the base frame sees the board carried by the end effector.
  BoardRig rig;
  const Eigen::Isometry3d bMc = look_at({0.0, 0.3, 0.5}, {0.5, 0.0, 0.2});  // 0.66 m away
  Eigen::Isometry3d eMo = Eigen::Isometry3d::Identity();                    // board on the hand
  eMo.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY()).toRotationMatrix();
  eMo.translation() = Eigen::Vector3d(0.0, 0.02, 0.05);
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> jitter(-0.5, 0.5);
  std::vector<Eigen::Isometry3d> bMe, cMo;
  std::uint64_t seed = 70;
  for (int k = 0; k < 16; ++k) {
    // Board poses in front of the camera facing it, varied.
    const Eigen::Vector3d at(0.5 + 0.1 * jitter(rng), 0.1 * jitter(rng), 0.2 + 0.1 * jitter(rng));
    // z (out of the board's face) towards the camera; turned half a turn about z so that x is
    // right and y up as the camera sees it; then tilted and rolled at random.
    Eigen::Isometry3d bMo = look_at(at, bMc.translation());
    bMo.linear() = bMo.linear() * Eigen::Vector3d(-1, -1, 1).asDiagonal() *
                   (Eigen::AngleAxisd(jitter(rng), Eigen::Vector3d::UnitX()) *
                    Eigen::AngleAxisd(jitter(rng), Eigen::Vector3d::UnitY()) *
                    Eigen::AngleAxisd(jitter(rng), Eigen::Vector3d::UnitZ()))
                       .toRotationMatrix();
    bMe.push_back(bMo * eMo.inverse());
    ImageSimParams ip;
    ip.seed = ++seed;
    ImageSimulator imager(rig.geo, rig.cam, ip, rig.board.placed(bMo));  // base = world
    TagDetectorParams dp;
    dp.quad_decimate = 1.0f;
    TagDetector det(dp);
    std::vector<TagObservation> seen;
    ASSERT_EQ(det.detect(imager.render(bMc), rig.cam, seen), Status::kOk);
    const BoardView v = observe_board(rig.board, seen);
    ASSERT_GE(v.tags, 6) << "view " << k;
    cMo.push_back(board_pose(v, rig.cam));
  }
  const EyeToHandResult r = calibrate_eye_to_hand(bMe, cMo);
  const double dt = (r.bMc.translation() - bMc.translation()).norm();
  const double dr = Eigen::AngleAxisd(r.bMc.linear().transpose() * bMc.linear()).angle();
  EXPECT_LT(dt, 0.002) << dt;
  EXPECT_LT(dr, 0.2 * kPi / 180.0) << dr;
  std::printf("eye-to-hand: translation error %.2f mm, rotation error %.3f deg\n", 1e3 * dt,
              dr * 180.0 / kPi);
}

// ---- lens distortion ----

namespace {

vpCameraParameters distorted_camera() {
  return load_visp_camera(calib("cameras/hand-rgb-distorted.xml"), "hand_rgb_distorted", 640, 480,
                          vpCameraParameters::perspectiveProjWithDistortion);
}

}  // namespace

TEST(Lens, ProjectionAndExactInverseAgree) {
  const vpCameraParameters cam = distorted_camera();
  ASSERT_DOUBLE_EQ(radial_kud(cam), -0.12);
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> u(-0.35, 0.35), z(0.2, 2.0);
  for (int k = 0; k < 200; ++k) {
    const Eigen::Vector3d p_c(u(rng), 0.8 * u(rng), 1.0);  // normalised coordinates, z = 1
    const double s = z(rng);
    const Eigen::Vector2d uv = project_pixel(cam, s * p_c);
    const Eigen::Vector2d x = undistort_pixel(cam, uv);
    EXPECT_NEAR(x.x(), p_c.x(), 1e-10);
    EXPECT_NEAR(x.y(), p_c.y(), 1e-10);
  }
  // Barrel distortion: a point towards the corner lands closer to the centre than the pinhole.
  const Eigen::Vector2d corner = project_pixel(cam, Eigen::Vector3d(0.5, 0.38, 1.0));
  EXPECT_LT(corner.x(), 319.5 + 600.0 * 0.5 - 10.0);
  // The same camera without distortion is the pinhole.
  const vpCameraParameters pin =
      load_visp_camera(calib("cameras/hand-rgb-distorted.xml"), "hand_rgb_distorted", 640, 480);
  EXPECT_DOUBLE_EQ(radial_kud(pin), 0.0);
  EXPECT_NEAR(project_pixel(pin, Eigen::Vector3d(0.5, 0.38, 1.0)).x(), 319.5 + 300.0, 1e-9);
  // A lens that folds over inside the image is refused by the simulator; hand_rgb has no
  // distortion model in its file.
  vpCameraParameters folded;
  folded.initPersProjWithDistortion(600, 600, 319.5, 239.5, -1.0, 1.0);
  EXPECT_FALSE(lens_monotonic_over(folded, 640, 480));
  EXPECT_TRUE(lens_monotonic_over(cam, 640, 480));
  sim::Scene empty;
  sim::SceneGeometry geo(empty);
  EXPECT_THROW({ ImageSimulator bad(geo, folded, ImageSimParams{}); }, ConfigError);
  EXPECT_TRUE(std::isnan(undistort_pixel(folded, Eigen::Vector2d(0.0, 0.0)).x()));
  try {
    load_visp_camera(calib("cameras/hand-rgb.xml"), "hand_rgb", 640, 480,
                     vpCameraParameters::perspectiveProjWithDistortion);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("perspectiveProjWithDistortion"), std::string::npos)
        << e.what();
  }
}

TEST(Calibration, DistortedImagesPutTheCornersWhereTheLensModelSays) {
  BoardRig rig;
  const vpCameraParameters cam = distorted_camera();
  // The board off to one side and the top, so its corners are far from the image centre.
  const Eigen::Isometry3d wMc =
      look_at({0.35, 0.0, 0.0}, rig.wMo * Eigen::Vector3d(-0.09, -0.06, 0.0));
  const BoardView v = rig.view(wMc, 3, cam);
  ASSERT_EQ(v.tags, 12);
  const Eigen::Isometry3d cMo = wMc.inverse() * rig.wMo;
  vpCameraParameters pinhole;
  pinhole.initPersProjWithoutDistortion(cam.get_px(), cam.get_py(), cam.get_u0(), cam.get_v0());
  double lens = 0.0, pin = 0.0, r_max = 0.0;
  for (std::size_t i = 0; i < v.pixels.size(); ++i) {
    const Eigen::Vector3d p = cMo * v.points_o[i];
    lens += (project_pixel(cam, p) - v.pixels[i]).squaredNorm();
    pin += (project_pixel(pinhole, p) - v.pixels[i]).squaredNorm();
    r_max = std::max(r_max, std::hypot(p.x() / p.z(), p.y() / p.z()));
  }
  lens = std::sqrt(lens / static_cast<double>(v.pixels.size()));
  // The same view rendered through the pinhole: its corners are where the pinhole puts them
  // (this also checks the detector's half-pixel convention, kAprilTagPixelOffset).
  const BoardView w = rig.view(wMc, 3, pinhole);
  double plain = 0.0;
  for (std::size_t i = 0; i < w.pixels.size(); ++i)
    plain += (project_pixel(pinhole, cMo * w.points_o[i]) - w.pixels[i]).squaredNorm();
  plain = std::sqrt(plain / static_cast<double>(std::max<std::size_t>(1, w.pixels.size())));
  EXPECT_EQ(w.tags, 12);
  EXPECT_LT(plain, 0.3);
  pin = std::sqrt(pin / static_cast<double>(v.pixels.size()));
  std::printf(
      "distorted image: corner RMS %.3f px against the lens model, %.2f px against the "
      "pinhole (r up to %.2f); pinhole image: %.3f px against the pinhole\n",
      lens, pin, r_max, plain);
  EXPECT_LT(lens, 0.3);
  EXPECT_GT(pin, 2.0);
  // The board pose through the lens model is right; through the pinhole it is not.
  const Eigen::Isometry3d est = board_pose(v, cam);
  EXPECT_LT((est.translation() - cMo.translation()).norm(), 0.002);
  EXPECT_GT((board_pose(v, pinhole).translation() - cMo.translation()).norm(), 0.003);
}

TEST(Calibration, IntrinsicsWithDistortionRecoverTheLens) {
  BoardRig rig;
  const vpCameraParameters truth = distorted_camera();
  std::vector<BoardView> views;
  std::uint64_t seed = 200;
  for (const Eigen::Isometry3d& wMc : rig.viewpoints(16, 31, 0.12)) {
    views.push_back(rig.view(wMc, ++seed, truth));
  }
  const vpCameraParameters guess(550.0, 560.0, 310.0, 250.0);  // pinhole, 8 % off, 10 px off
  const IntrinsicsResult r = calibrate_intrinsics(views, guess, /*distortion=*/true);
  ASSERT_TRUE(r.distortion);
  EXPECT_EQ(r.cam.get_projModel(), vpCameraParameters::perspectiveProjWithDistortion);
  EXPECT_GE(r.views, 12);
  std::printf(
      "intrinsics with distortion: px %.2f py %.2f u0 %.2f v0 %.2f kud %.4f kdu %.4f (true 600, "
      "600, 319.5, 239.5, -0.12, ~0.134), RMS %.3f px; pinhole stage RMS %.3f px (px %.2f); "
      "%d views, %d points\n",
      r.cam.get_px(), r.cam.get_py(), r.cam.get_u0(), r.cam.get_v0(), r.cam.get_kud(),
      r.cam.get_kdu(), r.rms_px, r.pinhole_rms_px, r.pinhole.get_px(), r.views, r.points);
  EXPECT_LT(r.rms_px, 0.5);
  EXPECT_NEAR(r.cam.get_px(), truth.get_px(), 0.01 * truth.get_px());
  EXPECT_NEAR(r.cam.get_py(), truth.get_py(), 0.01 * truth.get_py());
  EXPECT_NEAR(r.cam.get_u0(), truth.get_u0(), 3.0);
  EXPECT_NEAR(r.cam.get_v0(), truth.get_v0(), 3.0);
  EXPECT_NEAR(r.cam.get_kud(), truth.get_kud(), 0.01);
  // A pinhole cannot explain these images: its residual is several times larger.
  EXPECT_GT(r.pinhole_rms_px, 3.0 * r.rms_px);
  EXPECT_GT(r.pinhole_rms_px, 0.5);
  // The estimate written as ViSP XML reads back with both models.
  const std::string file = std::string(SKINAID_BINARY_DIR) + "/calibrated-distorted.xml";
  save_visp_camera(file, "calibrated", 640, 480, r.cam, r.pinhole, "test -- round trip");
  const vpCameraParameters back = load_visp_camera(
      file, "calibrated", 640, 480, vpCameraParameters::perspectiveProjWithDistortion);
  EXPECT_NEAR(back.get_kud(), r.cam.get_kud(), 1e-9);
  EXPECT_NEAR(back.get_px(), r.cam.get_px(), 1e-6);
  EXPECT_NEAR(load_visp_camera(file, "calibrated", 640, 480).get_px(), r.pinhole.get_px(), 1e-6);
}

// Chessboard targets (issue 7): a 9 x 7 board of 25 mm squares rendered like the tag board, its
// inner corners found by OpenCV (findChessboardCorners + cornerSubPix), the intrinsics by
// vpCalibration from the same seeded viewpoints as the tag-board test.
TEST(Calibration, IntrinsicsFromChessboardViewsRecoverTheCamera) {
  BoardRig rig;
  const ChessBoard board;
  ASSERT_EQ(board.corners().size(), 48u);
  std::vector<BoardView> views;
  std::uint64_t seed = 40;
  int tried = 0;
  for (const Eigen::Isometry3d& wMc : rig.viewpoints(12, 78)) {
    ImageSimParams ip;
    ip.seed = ++seed;
    ImageSimulator imager(rig.geo, rig.cam, ip);
    imager.add_texture(board.placed(rig.wMo));
    BoardView v;
    ++tried;
    if (observe_chessboard(board, imager.render(wMc), v)) views.push_back(v);
  }
  std::printf("chessboard found in %zu of %d views\n", views.size(), tried);
  ASSERT_GE(views.size(), 8u);
  const vpCameraParameters guess(550.0, 560.0, 310.0, 250.0);  // 8 % off, 10 px off
  const IntrinsicsResult r = calibrate_intrinsics(views, guess);
  std::printf(
      "chessboard intrinsics: px %.2f py %.2f u0 %.2f v0 %.2f (true 600, 600, 319.5, 239.5), "
      "RMS %.3f px, %d views, %d points\n",
      r.cam.get_px(), r.cam.get_py(), r.cam.get_u0(), r.cam.get_v0(), r.rms_px, r.views, r.points);
  EXPECT_LT(r.rms_px, 0.5);
  EXPECT_NEAR(r.cam.get_px(), rig.cam.get_px(), 0.01 * rig.cam.get_px());
  EXPECT_NEAR(r.cam.get_py(), rig.cam.get_py(), 0.01 * rig.cam.get_py());
  EXPECT_NEAR(r.cam.get_u0(), rig.cam.get_u0(), 3.0);
  EXPECT_NEAR(r.cam.get_v0(), rig.cam.get_v0(), 3.0);
  // No board in the image: nothing found, the view untouched.
  ImageSimulator empty(rig.geo, rig.cam, ImageSimParams{});
  BoardView none;
  EXPECT_FALSE(observe_chessboard(board, empty.render(rig.viewpoints(1, 5)[0]), none));
  EXPECT_TRUE(none.pixels.empty());
  // Bad textures are refused.
  EXPECT_THROW(chessboard_texture(1, 5), ConfigError);
}

// Found by fuzz_visp_camera (10-minute run): a <type>ProjWithKannalaBrandtDistortion</type>
// entry made ViSP 3.5's vpXmlParserCamera dereference a null vector (SEGV). Camera files with a
// model type other than the two perspective ones are refused, with the line, before ViSP.
TEST(Calibration, NonPerspectiveCameraTypesAreRefusedBeforeViSP) {
  const std::string path = ::testing::TempDir() + "skinaid_kannala.xml";
  {
    std::ofstream f(path);
    f << "<?xml version=\"1.0\"?>\n<root>\n  <camera>\n    <name>hand_rgb</name>\n"
         "    <image_width>640</image_width>\n    <image_height>480</image_height>\n"
         "    <model>\n      <type>ProjWithKannalaBrandtDistortion</type>\n"
         "      <px>600</px> <py>600</py> <u0>319.5</u0> <v0>239.5</v0>\n"
         "    </model>\n  </camera>\n</root>\n";
  }
  try {
    load_visp_camera(path, "hand_rgb", 640, 480, vpCameraParameters::perspectiveProjWithDistortion);
    FAIL() << "accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("skinaid_kannala.xml:8"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("'ProjWithKannalaBrandtDistortion'"), std::string::npos)
        << e.what();
  }
  // The shipped perspective files still load.
  EXPECT_GT(load_visp_camera(calib("cameras/hand-rgb.xml"), "hand_rgb", 640, 480).get_px(), 0.0);
}
