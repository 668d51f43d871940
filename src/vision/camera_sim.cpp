#include "skinaid/vision/camera_sim.hpp"

#include <visp3/core/vpMatrix.h>
#include <visp3/core/vpXmlParserCamera.h>
#include <visp3/robot/vpImageSimulator.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <limits>
#include <sstream>

#include "skinaid/arm/visp_eigen.hpp"
#include "skinaid/core/diagnostics.hpp"
#include "skinaid/vision/lens.hpp"
#include "skinaid/vision/tags.hpp"

namespace skinaid::vision {

// ---- lens model (lens.hpp) ----

double radial_kud(const vpCameraParameters& cam) noexcept {
  return cam.get_projModel() == vpCameraParameters::perspectiveProjWithDistortion ? cam.get_kud()
                                                                                  : 0.0;
}

Eigen::Vector2d project_pixel(const vpCameraParameters& cam, const Eigen::Vector3d& p_c) noexcept {
  const double x = p_c.x() / p_c.z(), y = p_c.y() / p_c.z();
  const double k = 1.0 + radial_kud(cam) * (x * x + y * y);
  return {cam.get_u0() + cam.get_px() * x * k, cam.get_v0() + cam.get_py() * y * k};
}

Eigen::Vector2d undistort_pixel(const vpCameraParameters& cam, const Eigen::Vector2d& uv) noexcept {
  const Eigen::Vector2d xd((uv.x() - cam.get_u0()) / cam.get_px(),
                           (uv.y() - cam.get_v0()) / cam.get_py());
  const double kud = radial_kud(cam);
  const double rd = xd.norm();
  if (kud == 0.0 || rd == 0.0) return xd;
  // Solve r (1 + kud r^2) = rd for the undistorted radius r, starting from rd.
  double r = rd;
  for (int it = 0; it < 50; ++it) {
    const double slope = 1.0 + 3.0 * kud * r * r;
    if (!(slope > 0.0))
      return {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN()};
    const double step = (r * (1.0 + kud * r * r) - rd) / slope;
    r -= step;
    if (std::abs(step) < 1e-15 * (1.0 + r)) break;
  }
  if (!(r > 0.0 && 1.0 + 3.0 * kud * r * r > 0.0 && std::abs(r * (1.0 + kud * r * r) - rd) < 1e-12))
    return {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN()};
  return xd * (r / rd);
}

bool lens_monotonic_over(const vpCameraParameters& cam, int width, int height) noexcept {
  const double kud = radial_kud(cam);
  if (kud >= 0.0) return true;
  // r (1 + kud r^2) peaks at r* = 1 / sqrt(-3 kud) with the value 2 r* / 3: every image pixel's
  // distorted radius must stay below it.
  double rd = 0.0;
  for (double u : {-0.5, width - 0.5})
    for (double v : {-0.5, height - 0.5})
      rd = std::max(
          rd, std::hypot((u - cam.get_u0()) / cam.get_px(), (v - cam.get_v0()) / cam.get_py()));
  return rd < (2.0 / 3.0) / std::sqrt(-3.0 * kud);
}

PlacedTag tag_on_can(const sim::SceneObject& can, int id, double size) {
  PlacedTag t;
  t.id = id;
  t.size = size;
  const Eigen::Vector3d approach = can.wMpregrasp.linear().col(0).normalized();
  const Eigen::Vector3d centre = can.wMo.translation();  // cylinder frame at its centre
  // Tag z out of its face (against the approach, towards the arriving gripper); y up; x = y x z.
  const Eigen::Vector3d z = -approach;
  Eigen::Vector3d y = Eigen::Vector3d::UnitZ();
  y = (y - y.dot(z) * z).normalized();
  const Eigen::Vector3d x = y.cross(z);
  t.wMt.linear().col(0) = x;
  t.wMt.linear().col(1) = y;
  t.wMt.linear().col(2) = z;
  t.wMt.translation() = centre - (can.radius + 0.001) * approach;
  return t;
}

ImageSimulator::ImageSimulator(const sim::SceneGeometry& geometry, const vpCameraParameters& cam,
                               const ImageSimParams& params, std::vector<PlacedTag> tags)
    : geometry_(&geometry), cam_(cam), params_(params), tags_(std::move(tags)), rng_(params.seed) {
  Diagnostics d;
  const SourceLoc at{"image simulator", 0, 0};
  if (params.width < 1 || params.height < 1) d.add(at, "image size must be >= 1 x 1 px");
  if (!(params.ambient >= 0.0 && params.ambient <= 1.0)) d.add(at, "ambient must be in [0, 1]");
  if (!(params.noise_sd >= 0.0)) d.add(at, "noise_sd must be >= 0");
  if (!(cam.get_px() > 0.0 && cam.get_py() > 0.0)) d.add(at, "focal lengths must be > 0 px");
  for (const PlacedTag& t : tags_)
    if (!(t.size > 0.0)) d.add(at, "tag " + std::to_string(t.id) + ": size must be > 0 m");
  if (!std::isfinite(radial_kud(cam)))
    d.add(at, "the lens distortion kud must be finite");
  else if (params.width >= 1 && params.height >= 1 &&
           !lens_monotonic_over(cam, params.width, params.height))
    d.add(at, "lens distortion kud = " + std::to_string(radial_kud(cam)) +
                  " folds the image over before its corners (need 1 + 3 kud r^2 > 0 up to the "
                  "farthest corner)");
  d.throw_if_any("invalid image simulation");
  for (const PlacedTag& t : tags_) textures_.push_back(tag36h11_texture(t.id, 8));
  image_.resize(static_cast<unsigned int>(params.height), static_cast<unsigned int>(params.width));
  distorted_ = radial_kud(cam) != 0.0;
  if (!distorted_) {
    ideal_.initPersProjWithoutDistortion(cam.get_px(), cam.get_py(), cam.get_u0(), cam.get_v0());
    return;
  }
  // Where each output pixel's ray meets an ideal pinhole image of the same px, py; the canvas
  // spans all of them plus a 2 px border, its principal point shifted accordingly.
  const int W = params.width, H = params.height;
  map_u_.resize(static_cast<std::size_t>(W) * static_cast<std::size_t>(H));
  map_v_.resize(map_u_.size());
  double umin = 0, umax = 0, vmin = 0, vmax = 0;
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      const Eigen::Vector2d x = undistort_pixel(cam, Eigen::Vector2d(u, v));
      const double U = cam.get_px() * x.x(), V = cam.get_py() * x.y();  // relative to (u0, v0)
      const std::size_t k =
          static_cast<std::size_t>(v) * static_cast<std::size_t>(W) + static_cast<std::size_t>(u);
      map_u_[k] = static_cast<float>(U);
      map_v_[k] = static_cast<float>(V);
      umin = std::min(umin, U);
      umax = std::max(umax, U);
      vmin = std::min(vmin, V);
      vmax = std::max(vmax, V);
    }
  const double ou = std::ceil(-umin) + 2.0, ov = std::ceil(-vmin) + 2.0;
  const int cw = static_cast<int>(ou + std::ceil(umax) + 3.0);
  const int ch = static_cast<int>(ov + std::ceil(vmax) + 3.0);
  for (std::size_t k = 0; k < map_u_.size(); ++k) {
    map_u_[k] += static_cast<float>(ou);
    map_v_[k] += static_cast<float>(ov);
  }
  ideal_.initPersProjWithoutDistortion(cam.get_px(), cam.get_py(), ou, ov);
  canvas_.resize(static_cast<unsigned int>(ch), static_cast<unsigned int>(cw));
}

const vpImage<unsigned char>& ImageSimulator::render(const Eigen::Isometry3d& wMc) {
  if (!distorted_) {
    render_pinhole(wMc, ideal_, image_);
  } else {
    render_pinhole(wMc, ideal_, canvas_);
    // Bilinear samples of the pinhole canvas where the distorted pixels' rays land.
    const int cw = static_cast<int>(canvas_.getWidth()), ch = static_cast<int>(canvas_.getHeight());
    for (unsigned int k = 0; k < image_.getSize(); ++k) {
      const double U = map_u_[k], V = map_v_[k];
      const int iu = std::clamp(static_cast<int>(std::floor(U)), 0, cw - 2);
      const int iv = std::clamp(static_cast<int>(std::floor(V)), 0, ch - 2);
      const double a = U - iu, b = V - iv;
      const auto at = [&](int r, int c) {
        return static_cast<double>(
            canvas_[static_cast<unsigned int>(r)][static_cast<unsigned int>(c)]);
      };
      const double g = (1 - b) * ((1 - a) * at(iv, iu) + a * at(iv, iu + 1)) +
                       b * ((1 - a) * at(iv + 1, iu) + a * at(iv + 1, iu + 1));
      image_.bitmap[k] = static_cast<unsigned char>(std::clamp(std::round(g), 0.0, 255.0));
    }
  }
  if (params_.noise_sd > 0.0) {
    std::normal_distribution<double> n(0.0, params_.noise_sd);
    for (unsigned int k = 0; k < image_.getSize(); ++k) {
      const double g = image_.bitmap[k] + n(rng_);
      image_.bitmap[k] = static_cast<unsigned char>(std::clamp(std::round(g), 0.0, 255.0));
    }
  }
  return image_;
}

void ImageSimulator::render_pinhole(const Eigen::Isometry3d& wMc, const vpCameraParameters& cam,
                                    vpImage<unsigned char>& image) {
  const int W = static_cast<int>(image.getWidth()), H = static_cast<int>(image.getHeight());
  vpMatrix zbuffer(static_cast<unsigned int>(H), static_cast<unsigned int>(W),
                   std::numeric_limits<double>::max());
  const Eigen::Matrix3d wRc = wMc.linear();
  const Eigen::Vector3d o = wMc.translation();
  const double px = cam.get_px(), py = cam.get_py(), u0 = cam.get_u0(), v0 = cam.get_v0();
  for (int v = 0; v < H; ++v) {
    for (int u = 0; u < W; ++u) {
      const Eigen::Vector3d d_c((u - u0) / px, (v - v0) / py, 1.0);
      const Eigen::Vector3d d_w = (wRc * d_c).normalized();
      sim::RayHit hit;
      double grey = params_.background;
      if (geometry_->raycast(o, d_w, 10.0, hit)) {
        const double refl = hit.object >= 0 ? geometry_->scene()
                                                  .objects[static_cast<std::size_t>(hit.object)]
                                                  .material.reflectivity
                                            : 0.5;
        const double lambert = std::abs(hit.normal.dot(d_w));
        grey = 255.0 * refl * (params_.ambient + (1.0 - params_.ambient) * lambert);
        zbuffer[static_cast<unsigned int>(v)][static_cast<unsigned int>(u)] =
            hit.distance * (wRc.transpose() * d_w).z();  // depth along the optical axis
      }
      image[static_cast<unsigned int>(v)][static_cast<unsigned int>(u)] =
          static_cast<unsigned char>(std::clamp(grey, 0.0, 255.0));
    }
  }
  // Tags: textured quads behind the z-buffer (vpImageSimulator), corners in the tag frame.
  // vpImageSimulator maps the centres of the texture's corner pixels to the given corners, so
  // they sit half a texture pixel inside the texture's edge.
  for (std::size_t i = 0; i < tags_.size(); ++i) {
    const double n = static_cast<double>(textures_[i].getWidth());
    const double e = 0.5 * tag36h11_texture_edge(tags_[i].size) * (n - 1.0) / n;
    std::vector<vpPoint> corners{vpPoint(-e, e, 0), vpPoint(e, e, 0), vpPoint(e, -e, 0),
                                 vpPoint(-e, -e, 0)};  // texture top-left, top-right, ... (y up)
    vpImageSimulator sim;
    sim.setInterpolationType(vpImageSimulator::BILINEAR_INTERPOLATION);
    sim.init(textures_[i], corners);
    const Eigen::Isometry3d cMt = wMc.inverse() * tags_[i].wMt;
    if (cMt.translation().z() <= 0.0) continue;  // behind the camera
    sim.setCameraPosition(arm::to_visp_pose(cMt));
    sim.getImage(image, cam, zbuffer);
  }
  // Other textured rectangles, the same way (corner pixel centres half a pixel inside).
  for (const PlacedTexture& q : quads_) {
    const double nx = static_cast<double>(q.image.getWidth());
    const double ny = static_cast<double>(q.image.getHeight());
    const double ex = 0.5 * q.width * (nx - 1.0) / nx, ey = 0.5 * q.height * (ny - 1.0) / ny;
    std::vector<vpPoint> corners{vpPoint(-ex, ey, 0), vpPoint(ex, ey, 0), vpPoint(ex, -ey, 0),
                                 vpPoint(-ex, -ey, 0)};
    vpImageSimulator sim;
    sim.setInterpolationType(vpImageSimulator::BILINEAR_INTERPOLATION);
    sim.init(q.image, corners);
    const Eigen::Isometry3d cMo = wMc.inverse() * q.wMo;
    if (cMo.translation().z() <= 0.0) continue;
    sim.setCameraPosition(arm::to_visp_pose(cMo));
    sim.getImage(image, cam, zbuffer);
  }
}

void ImageSimulator::add_texture(PlacedTexture texture) {
  if (texture.image.getSize() == 0 || !(texture.width > 0.0) || !(texture.height > 0.0))
    throw ConfigError(SourceLoc{"image simulator", 0, 0},
                      "a textured rectangle needs a non-empty image and a size > 0 m");
  quads_.push_back(std::move(texture));
}

vpImage<unsigned char> chessboard_texture(int cols, int rows, int px_per_square, int margin) {
  if (cols < 2 || rows < 2 || px_per_square < 2 || margin < 0)
    throw ConfigError(SourceLoc{"chessboard", 0, 0},
                      "a chessboard needs >= 2 x 2 squares of >= 2 px and a margin >= 0");
  const int w = (cols + 2 * margin) * px_per_square, h = (rows + 2 * margin) * px_per_square;
  vpImage<unsigned char> img(static_cast<unsigned int>(h), static_cast<unsigned int>(w), 255);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      if ((r + c) % 2 != 0) continue;  // white
      for (int y = 0; y < px_per_square; ++y)
        for (int x = 0; x < px_per_square; ++x)
          img[static_cast<unsigned int>((r + margin) * px_per_square + y)]
             [static_cast<unsigned int>((c + margin) * px_per_square + x)] = 0;
    }
  return img;
}

namespace {
const char* model_name(vpCameraParameters::vpCameraParametersProjType model) {
  return model == vpCameraParameters::perspectiveProjWithDistortion
             ? "perspectiveProjWithDistortion"
             : "perspectiveProjWithoutDistortion";
}
}  // namespace

vpCameraParameters load_visp_camera(const std::string& path, const std::string& name, int width,
                                    int height,
                                    vpCameraParameters::vpCameraParametersProjType model) {
  if (!std::filesystem::exists(path))
    throw ConfigError(SourceLoc{path, 0, 0}, "camera file not found: " + path);
  // Only the perspective models are read. ViSP 3.5's parser dereferences a null vector on some
  // ProjWithKannalaBrandtDistortion entries (found by fuzz_visp_camera), so any other <type> is
  // refused here, with its line, before ViSP sees the file.
  {
    std::ifstream in(path, std::ios::binary);
    std::string line;
    for (int n = 1; std::getline(in, line); ++n) {
      for (std::size_t a = line.find("<type>"); a != std::string::npos;
           a = line.find("<type>", a + 1)) {
        const std::size_t b = line.find("</type>", a);
        std::string v = line.substr(a + 6, b == std::string::npos ? std::string::npos : b - a - 6);
        v.erase(0, v.find_first_not_of(" \t\r"));
        v.erase(v.find_last_not_of(" \t\r") + 1);
        if (v != "perspectiveProjWithoutDistortion" && v != "perspectiveProjWithDistortion")
          throw ConfigError(SourceLoc{path, n, 0},
                            "camera model type '" + v.substr(0, 60) +
                                "': expected perspectiveProjWithoutDistortion or "
                                "perspectiveProjWithDistortion");
      }
    }
  }
  vpXmlParserCamera parser;
  vpCameraParameters cam;
  int parsed = vpXmlParserCamera::SEQUENCE_ERROR;
  try {  // ViSP throws vpException for malformed values (e.g. a number that is not one)
    parsed = parser.parse(cam, path, name, model, static_cast<unsigned int>(width),
                          static_cast<unsigned int>(height));
  } catch (const std::exception& e) {
    throw ConfigError(SourceLoc{path, 0, 0},
                      "cannot read camera '" + name + "' from " + path + ": " + e.what());
  }
  if (parsed != vpXmlParserCamera::SEQUENCE_OK)
    throw ConfigError(SourceLoc{path, 0, 0}, "no camera '" + name + "' of " +
                                                 std::to_string(width) + "x" +
                                                 std::to_string(height) + " px with a " +
                                                 model_name(model) + " model in " + path);
  if (!(cam.get_px() > 0.0 && cam.get_py() > 0.0))
    throw ConfigError(SourceLoc{path, 0, 0},
                      "camera '" + name + "' in " + path + ": px and py must be > 0");
  if (!(std::isfinite(cam.get_kud()) && std::isfinite(cam.get_kdu())))
    throw ConfigError(SourceLoc{path, 0, 0},
                      "camera '" + name + "' in " + path + ": kud and kdu must be finite");
  return cam;
}

void save_visp_camera(const std::string& path, const std::string& name, int width, int height,
                      const vpCameraParameters& cam, const vpCameraParameters& pinhole,
                      const std::string& info) {
  std::string comment = info;  // "--" may not appear inside an XML comment
  for (std::size_t k = comment.find("--"); k != std::string::npos; k = comment.find("--", k))
    comment.replace(k, 2, "- -");
  std::ostringstream x;
  x << std::setprecision(12);
  x << "<?xml version=\"1.0\"?>\n<!--\n  " << comment << "\n-->\n<root>\n  <camera>\n"
    << "    <name>" << name << "</name>\n    <image_width>" << width
    << "</image_width>\n    <image_height>" << height << "</image_height>\n";
  const auto model = [&](const vpCameraParameters& c, bool dist) {
    x << "    <model>\n      <type>"
      << model_name(dist ? vpCameraParameters::perspectiveProjWithDistortion
                         : vpCameraParameters::perspectiveProjWithoutDistortion)
      << "</type>\n      <px>" << c.get_px() << "</px>\n      <py>" << c.get_py()
      << "</py>\n      <u0>" << c.get_u0() << "</u0>\n      <v0>" << c.get_v0() << "</v0>\n";
    if (dist)
      x << "      <kud>" << c.get_kud() << "</kud>\n      <kdu>" << c.get_kdu() << "</kdu>\n";
    x << "    </model>\n";
  };
  const bool dist = cam.get_projModel() == vpCameraParameters::perspectiveProjWithDistortion;
  model(dist ? pinhole : cam, false);
  if (dist) model(cam, true);
  x << "  </camera>\n</root>\n";
  std::ofstream f(path);
  f << x.str();
  if (!f) throw ConfigError(SourceLoc{path, 0, 0}, "cannot write camera file " + path);
}

}  // namespace skinaid::vision
