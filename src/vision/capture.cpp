#include "skinaid/vision/capture.hpp"

#include <visp3/io/vpImageIo.h>

#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <random>

#include "skinaid/core/diagnostics.hpp"
#include "skinaid/core/run_log.hpp"
#include "skinaid/core/run_log_reader.hpp"
#include "skinaid/core/yaml.hpp"
#include "skinaid/sim/depth_render.hpp"

namespace skinaid::vision {

namespace {

std::string view_name(std::size_t k) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "view-%04zu.pgm", k + 1);
  return buf;
}

std::string today() {
  char buf[16];
  const std::time_t t = std::time(nullptr);
  std::strftime(buf, sizeof(buf), "%Y-%m-%d", std::gmtime(&t));
  return buf;
}

}  // namespace

void write_capture(const std::string& dir, const TagBoard& board,
                   const std::vector<vpImage<unsigned char>>& images,
                   const std::vector<Eigen::Isometry3d>& bMe, const std::string& produced_by) {
  if (images.size() != bMe.size() || images.empty())
    throw ConfigError(SourceLoc{dir, 0, 0}, "capture: " + std::to_string(images.size()) +
                                                " images but " + std::to_string(bMe.size()) +
                                                " poses (need the same number, >= 1)");
  std::error_code ec;
  std::filesystem::create_directories(dir + "/images", ec);
  if (ec) throw ConfigError(SourceLoc{dir, 0, 0}, "capture: cannot create " + dir + "/images");
  for (std::size_t k = 0; k < images.size(); ++k)
    vpImageIo::write(images[k], dir + "/images/" + view_name(k));
  {
    RunLogWriter poses(dir + "/poses.csv",
                       {{"view", "1"},
                        {"x", "m"},
                        {"y", "m"},
                        {"z", "m"},
                        {"qw", "1"},
                        {"qx", "1"},
                        {"qy", "1"},
                        {"qz", "1"}},
                       {{"produced_by", produced_by}, {"frame", "bMe: end effector in the base"}});
    for (std::size_t k = 0; k < bMe.size(); ++k) {
      const Eigen::Quaterniond q(bMe[k].linear());
      const Eigen::Vector3d t = bMe[k].translation();
      const double row[8] = {
          static_cast<double>(k + 1), t.x(), t.y(), t.z(), q.w(), q.x(), q.y(), q.z()};
      if (poses.write_row(row, 8) != Status::kOk)
        throw ConfigError(SourceLoc{dir + "/poses.csv", 0, 0}, "capture: cannot write poses");
    }
    poses.flush();
  }
  std::ofstream y(dir + "/capture.yaml");
  y << "# A calibration capture (skinaid vision/capture.hpp). Units: m.\n"
    << "format: skinaid-capture\nversion: 1\n"
    << "image: {width: " << images[0].getWidth() << ", height: " << images[0].getHeight() << "}\n"
    << "board: {rows: " << board.rows << ", cols: " << board.cols
    << ", first_id: " << board.first_id << ", size: " << board.size << ", pitch: " << board.pitch
    << "}\n"
    << "views: " << images.size() << "\n"
    << "produced_by: \"" << produced_by << "\"\n"
    << "date: " << today() << "\n";
  if (!y) throw ConfigError(SourceLoc{dir + "/capture.yaml", 0, 0}, "capture: cannot write");
}

Capture load_capture(const std::string& dir) {
  Capture c;
  c.dir = dir;
  const std::string file = dir + "/capture.yaml";
  if (!std::filesystem::exists(file))
    throw ConfigError(SourceLoc{file, 0, 0}, "capture: no capture.yaml in " + dir);
  const YAML::Node root = load_yaml_file(file);
  Diagnostics d;
  YamlReader r(file, d);
  if (!r.expect_map(root, "capture")) d.throw_if_any("invalid capture " + dir);
  r.reject_unknown_keys(root, "capture",
                        {"format", "version", "image", "board", "views", "produced_by", "date"});
  std::string format;
  int version = 0, views = 0;
  if (r.read(root, "format", "capture", format) && format != "skinaid-capture")
    r.error(root["format"], "capture", "format must be skinaid-capture, got '" + format + "'");
  if (r.read(root, "version", "capture", version) && version != 1)
    r.error(root["version"], "capture", "version must be 1");
  if (const YAML::Node n = root["image"]; n && r.expect_map(n, "capture.image")) {
    r.read(n, "width", "capture.image", c.width);
    r.read(n, "height", "capture.image", c.height);
  }
  if (const YAML::Node n = root["board"]; n && r.expect_map(n, "capture.board")) {
    r.read(n, "rows", "capture.board", c.board.rows);
    r.read(n, "cols", "capture.board", c.board.cols);
    r.read(n, "first_id", "capture.board", c.board.first_id);
    r.read(n, "size", "capture.board", c.board.size);
    r.read(n, "pitch", "capture.board", c.board.pitch);
  } else {
    r.error(root, "capture", "missing board");
  }
  r.read(root, "views", "capture", views);
  r.read_optional(root, "produced_by", "capture", c.produced_by);
  r.read_optional(root, "date", "capture", c.date);
  d.throw_if_any("invalid capture " + dir);
  const std::string pfile = dir + "/poses.csv";
  if (!std::filesystem::exists(pfile))
    throw ConfigError(SourceLoc{pfile, 0, 0}, "capture: no poses.csv in " + dir);
  const RunLog log = RunLog::load(pfile);
  log.require({"view", "x", "y", "z", "qw", "qx", "qy", "qz"});
  Diagnostics p;
  if (static_cast<int>(log.rows()) != views)
    p.add(SourceLoc{pfile, 0, 0}, "poses.csv has " + std::to_string(log.rows()) +
                                      " rows, capture.yaml says " + std::to_string(views) +
                                      " views");
  for (std::size_t k = 0; k < log.rows(); ++k) {
    const Eigen::Quaterniond q(log.at(k, log.column("qw")), log.at(k, log.column("qx")),
                               log.at(k, log.column("qy")), log.at(k, log.column("qz")));
    if (!(std::abs(q.norm() - 1.0) < 1e-6)) {
      p.add(SourceLoc{pfile, static_cast<int>(k) + 1, 0},
            "pose of view " + std::to_string(k + 1) + ": quaternion not of unit norm");
      continue;
    }
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = q.toRotationMatrix();
    T.translation() = Eigen::Vector3d(log.at(k, log.column("x")), log.at(k, log.column("y")),
                                      log.at(k, log.column("z")));
    c.bMe.push_back(T);
    const std::string img = dir + "/images/" + view_name(k);
    if (!std::filesystem::exists(img)) p.add(SourceLoc{img, 0, 0}, "missing image " + img);
    c.images.push_back(img);
  }
  if (views < 3)
    p.add(SourceLoc{file, 0, 0}, "a capture needs >= 3 views, got " + std::to_string(views));
  p.throw_if_any("invalid capture " + dir);
  return c;
}

void simulate_capture(const vpCameraParameters& cam, int width, int height, const TagBoard& board,
                      const Eigen::Isometry3d& eMc, int views, std::uint64_t seed,
                      std::vector<vpImage<unsigned char>>& images,
                      std::vector<Eigen::Isometry3d>& bMe) {
  sim::Scene scene;
  scene.name = "calibration";
  const sim::SceneGeometry geo(scene);
  Eigen::Isometry3d wMo = Eigen::Isometry3d::Identity();
  wMo.linear().col(0) = -Eigen::Vector3d::UnitY();
  wMo.linear().col(1) = Eigen::Vector3d::UnitZ();
  wMo.linear().col(2) = -Eigen::Vector3d::UnitX();
  wMo.translation() = Eigen::Vector3d(0.8, 0.0, 0.0);
  ImageSimParams ip;
  ip.width = width;
  ip.height = height;
  ip.seed = seed;
  ImageSimulator imager(geo, cam, ip, board.placed(wMo));
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> dist(0.35, 0.6), ang(-0.6, 0.6), roll(-0.4, 0.4);
  const Eigen::Vector3d c = wMo.translation();
  images.clear();
  bMe.clear();
  for (int k = 0; k < views; ++k) {
    const double dd = dist(rng), a = ang(rng), b = ang(rng), r = roll(rng);
    const Eigen::Vector3d from =
        c + dd * Eigen::Vector3d(-std::cos(a) * std::cos(b), std::sin(a), std::sin(b));
    const Eigen::Vector3d up =
        Eigen::AngleAxisd(r, (c - from).normalized()) * Eigen::Vector3d::UnitZ();
    const Eigen::Isometry3d wMc = sim::look_at(from, c, up);
    images.push_back(imager.render(wMc));
    bMe.push_back(wMc * eMc.inverse());
  }
}

}  // namespace skinaid::vision
