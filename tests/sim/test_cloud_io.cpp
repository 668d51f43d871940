#include "skinaid/sim/cloud_io.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <random>

#include "skinaid/sim/geometry.hpp"

using namespace skinaid;
using namespace skinaid::sim;
using ::testing::HasSubstr;

namespace {

std::string temp_dir() {
  const auto dir = std::filesystem::temp_directory_path() / "skinaid_test_cloud_io";
  std::filesystem::create_directories(dir);
  return dir.string();
}

std::string write_file(const std::string& name, const std::string& bytes) {
  const std::string p = temp_dir() + "/" + name;
  std::ofstream(p, std::ios::binary) << bytes;
  return p;
}

std::vector<Eigen::Vector3f> random_points(std::uint32_t seed, int n) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-3.0f, 3.0f);
  std::vector<Eigen::Vector3f> pts;
  for (int i = 0; i < n; ++i) pts.emplace_back(u(rng), u(rng), u(rng));
  return pts;
}

std::string load_error(const std::string& path) {
  try {
    load_cloud(path);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

const char* kPcdHeader =
    "# .PCD v0.7\n"
    "VERSION 0.7\n"
    "FIELDS x y z\n"
    "SIZE 4 4 4\n"
    "TYPE F F F\n"
    "COUNT 1 1 1\n"
    "WIDTH 3\n"
    "HEIGHT 1\n"
    "VIEWPOINT 0 0 0 1 0 0 0\n"
    "POINTS 3\n";

const char* kPlyHeader =
    "ply\n"
    "format ascii 1.0\n"
    "comment test\n"
    "element vertex 3\n"
    "property float x\n"
    "property float y\n"
    "property float z\n"
    "end_header\n";

}  // namespace

TEST(CloudIo, RoundTripPcdAndPly) {
  const auto pts = random_points(1, 1000);
  for (const char* name : {"round.pcd", "round.ply", "UPPER.PCD", "UPPER.PLY"}) {
    SCOPED_TRACE(name);
    const std::string p = temp_dir() + "/" + name;
    std::filesystem::remove(p);
    save_cloud(p, pts);
    EXPECT_FALSE(std::filesystem::exists(p + ".tmp"));
    const auto back = load_cloud(p);
    ASSERT_EQ(back.size(), pts.size());
    for (std::size_t i = 0; i < pts.size(); ++i) ASSERT_EQ(back[i], pts[i]) << i;  // exact floats
  }
  // Binary files, as documented.
  std::ifstream in(temp_dir() + "/round.pcd");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_THAT(text, HasSubstr("DATA binary"));
  std::ifstream in2(temp_dir() + "/round.ply");
  std::string text2((std::istreambuf_iterator<char>(in2)), std::istreambuf_iterator<char>());
  EXPECT_THAT(text2, HasSubstr("format binary_little_endian"));
  // Overwriting replaces the file.
  const std::string p = temp_dir() + "/round.pcd";
  save_cloud(p, random_points(2, 10));
  EXPECT_EQ(load_cloud(p).size(), 10u);
}

TEST(CloudIo, AsciiFilesAndNonFinitePoints) {
  const std::string pcd = write_file(
      "nan.pcd", std::string(kPcdHeader) + "DATA ascii\n1 2 3\nnan nan nan\n-1 0.5 2e-3\n");
  const auto a = load_cloud(pcd);
  ASSERT_EQ(a.size(), 2u) << "the NaN point is dropped";
  EXPECT_EQ(a[1], Eigen::Vector3f(-1.0f, 0.5f, 0.002f));
  const std::string ply =
      write_file("ascii.ply", std::string(kPlyHeader) + "1 2 3\n4 5 6\n7 8 9\n");
  const auto b = load_cloud(ply);
  ASSERT_EQ(b.size(), 3u);
  EXPECT_EQ(b[2], Eigen::Vector3f(7, 8, 9));
  // A mesh PLY: vertices are read, faces ignored.
  const std::string mesh =
      write_file("mesh.ply",
                 "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                 "property float z\nproperty uchar red\nelement face 1\nproperty list uchar int "
                 "vertex_indices\n"
                 "end_header\n0 0 0 255\n1 0 0 255\n0 1 0 255\n3 0 1 2\n");
  EXPECT_EQ(load_cloud(mesh).size(), 3u);
}

TEST(CloudIo, ShippedSceneClouds) {
  const std::string dir = std::string(SKINAID_SOURCE_DIR) + "/scenes/";
  const auto cabbage = load_cloud(dir + "fridge/cabbage.pcd");
  EXPECT_EQ(cabbage.size(), 2000u);
  const auto bowl = load_cloud(dir + "table/fruit_bowl.ply");
  EXPECT_EQ(bowl.size(), 2439u);
  for (const auto& p : cabbage) {
    ASSERT_NEAR((p - Eigen::Vector3f(0, 0, 0.075f)).norm(), 0.075, 0.075 * 0.061);
  }
}

TEST(CloudIo, MissingAndCorruptFilesGiveConfigErrors) {
  const std::string dir = temp_dir();
  EXPECT_THAT(load_error(dir + "/absent.pcd"), HasSubstr(dir + "/absent.pcd: file not found"));
  EXPECT_THAT(load_error(dir + "/cloud.xyz"), HasSubstr("must end in .pcd or .ply"));
  // Garbage and empty PCD files (PCL 1.13 itself crashes on these).
  EXPECT_THAT(load_error(write_file("garbage.pcd", "this is not a point cloud\n")),
              HasSubstr("garbage.pcd:1: not a PCD header line: 'this is not a point cloud'"));
  EXPECT_THAT(load_error(write_file("empty.pcd", "")), HasSubstr("no DATA line"));
  EXPECT_THAT(load_error(write_file("nofields.pcd", "VERSION 0.7\nDATA ascii\n")),
              HasSubstr("no FIELDS"));
  EXPECT_THAT(load_error(write_file("mismatch.pcd",
                                    "FIELDS x y z\nSIZE 4 4\nTYPE F F F\nWIDTH 1\nDATA ascii\n")),
              HasSubstr("mismatch.pcd:1: PCD header: FIELDS, SIZE, TYPE and COUNT have different"));
  EXPECT_THAT(load_error(write_file("points.pcd",
                                    "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 2\n"
                                    "POINTS 3\nDATA ascii\n")),
              HasSubstr("POINTS (3) is not WIDTH x HEIGHT"));
  // Truncated ASCII data and a non-number.
  EXPECT_THAT(load_error(write_file("short.pcd", std::string(kPcdHeader) + "DATA ascii\n0 0 0\n")),
              HasSubstr("truncated: the header declares 3 point rows, the file holds 1"));
  EXPECT_THAT(load_error(write_file(
                  "word.pcd", std::string(kPcdHeader) + "DATA ascii\n0 0 0\n1 one 1\n2 2 2\n")),
              HasSubstr("word.pcd:13: point value 'one' is not a number"));
  EXPECT_THAT(load_error(write_file("cols.pcd",
                                    std::string(kPcdHeader) + "DATA ascii\n0 0 0\n1 1\n2 2 2\n")),
              HasSubstr("cols.pcd:13: point row has 2 values, expected 3"));
  // Truncated binary data: a saved file cut short.
  const std::string cut = dir + "/cut.pcd";
  save_cloud(cut, random_points(3, 100));
  std::filesystem::resize_file(cut, std::filesystem::file_size(cut) - 40);
  EXPECT_THAT(load_error(cut), HasSubstr("truncated: binary data holds"));
  const std::string cut_ply = dir + "/cut.ply";
  save_cloud(cut_ply, random_points(3, 100));
  std::filesystem::resize_file(cut_ply, std::filesystem::file_size(cut_ply) - 40);
  EXPECT_THAT(load_error(cut_ply), HasSubstr("truncated: binary data holds"));
  // No x, y, z.
  EXPECT_THAT(load_error(write_file("intensity.pcd",
                                    "FIELDS intensity\nSIZE 4\nTYPE F\nWIDTH 1\n"
                                    "DATA ascii\n0.5\n")),
              HasSubstr("has no x, y, z fields"));
  // PLY problems.
  EXPECT_THAT(load_error(write_file("garbage.ply", "garbage garbage\n")),
              HasSubstr("garbage.ply:1: not a PLY file"));
  EXPECT_THAT(load_error(write_file("noend.ply", "ply\nformat ascii 1.0\nelement vertex 1\n")),
              HasSubstr("no end_header"));
  EXPECT_THAT(load_error(write_file("nox.ply",
                                    "ply\nformat ascii 1.0\nelement vertex 1\nproperty float "
                                    "y\nend_header\n5\n")),
              HasSubstr("no x, y, z vertex properties"));
  EXPECT_THAT(
      load_error(write_file("word.ply", std::string(kPlyHeader) + "0 0 0\n1 1 zz\n2 2 2\n")),
      HasSubstr("word.ply:10: PLY value 'zz' is not a number"));
  EXPECT_THAT(load_error(write_file("short.ply", std::string(kPlyHeader) + "0 0 0\n")),
              HasSubstr("truncated: the header declares 3 PLY rows, the file holds 1"));
  EXPECT_THAT(
      load_error(write_file("huge.ply",
                            "ply\nformat binary_little_endian 1.0\nelement vertex 100000000\n"
                            "property float x\nproperty float y\nproperty float z\n"
                            "end_header\nabcdefgh")),
      HasSubstr("truncated: binary data holds 8 bytes"));
  EXPECT_THAT(load_error(write_file("fmt.ply", "ply\nformat text 1.0\nend_header\n")),
              HasSubstr("fmt.ply:2: PLY format must be"));
  // Directories are not files.
  EXPECT_THAT(load_error(dir + "/subdir.pcd"), HasSubstr("file not found"));
  std::filesystem::create_directories(dir + "/adir.pcd");
  EXPECT_THAT(load_error(dir + "/adir.pcd"), HasSubstr("not a regular file"));
}

// Header sizes whose products do not fit 64 bits (WIDTH x HEIGHT, POINTS x point size) must be
// refused with the line that declares them, not wrap around into a small number that passes the
// size checks and hands PCL a header it would act on.
TEST(CloudIo, HeaderSizesThatOverflowAreRejected) {
  const std::string fields = "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\n";
  // 2^32 x 2^32 wraps to 0 in 64 bits, which matched POINTS 0.
  EXPECT_THAT(load_error(write_file("wrap.pcd", fields + "WIDTH 4294967296\nHEIGHT 4294967296\n"
                                                         "POINTS 0\nDATA ascii\n")),
              HasSubstr("wrap.pcd:4: PCD header declares too many points: WIDTH x HEIGHT = "
                        "4294967296 x 4294967296, expected at most 1000000000"));
  // (2^32 - 1)^2 is negative as a signed 64-bit number; without POINTS it became the count.
  EXPECT_THAT(load_error(write_file("negative.pcd",
                                    fields + "WIDTH 4294967295\nHEIGHT 4294967295\nDATA ascii\n")),
              HasSubstr("negative.pcd:4: PCD header declares too many points"));
  EXPECT_THAT(
      load_error(write_file("points.pcd", fields + "WIDTH 2\nHEIGHT 3\nPOINTS 5\nDATA ascii\n")),
      HasSubstr("points.pcd:6: PCD header: POINTS (5) is not WIDTH x HEIGHT (6)"));
  // 2^29 points of 2^35 bytes: the binary size check computed 2^64 = 0 bytes needed.
  const std::string wide =
      "FIELDS x y z pad\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 8589934589\n"
      "WIDTH 536870912\nHEIGHT 1\nPOINTS 536870912\n";
  EXPECT_THAT(load_error(write_file("wide.pcd", wide + "DATA binary\n")),
              HasSubstr("wide.pcd:4: PCD header: a point of 34359738368 bytes, expected at most "
                        "4294967295"));
  // A point size PCL accepts, times a count that still overflows a 32-bit size.
  EXPECT_THAT(
      load_error(write_file("compressed.pcd",
                            "FIELDS x y z pad\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1073741820\n"
                            "WIDTH 4\nHEIGHT 1\nPOINTS 4\nDATA binary_compressed\n" +
                                std::string("\x10\0\0\0\0\0\0\0", 8) + std::string(16, 'a'))),
      HasSubstr("compressed.pcd:8: truncated or inconsistent compressed PCD data: the header "
                "needs 4 points x 4294967292 bytes"));
  // PLY: the binary size check names the element line and what it needs.
  EXPECT_THAT(
      load_error(write_file("rows.ply",
                            "ply\nformat binary_little_endian 1.0\ncomment c\nelement vertex "
                            "1000000000\nproperty double x\nproperty double y\nproperty double "
                            "z\nend_header\nabcdefgh")),
      HasSubstr("rows.ply:4: truncated: binary data holds 8 bytes, element 'vertex' needs "
                "1000000000 rows x 24 bytes"));
}

// Found by fuzz_cloud: a header with 0 points but data after it made PCL's conversion index point
// 0 of an empty cloud (undefined behaviour); it is an empty cloud.
TEST(CloudIo, ZeroPointsWithTrailingDataIsAnEmptyCloud) {
  const std::string pcd = write_file(
      "zero.pcd",
      "VERSION 0.7\nFIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F U\nCOUNT 1 1 1 1\nWIDTH 0\n"
      "HEIGHT 1\nPOINTS 0\nDATA ascii\n1 2 3 4278190335\n");
  EXPECT_TRUE(load_cloud(pcd).empty());
}

TEST(CloudIo, SaveErrors) {
  const std::string dir = temp_dir();
  EXPECT_THROW(save_cloud(dir + "/empty.pcd", {}), ConfigError);
  EXPECT_THROW(save_cloud(dir + "/cloud.txt", random_points(1, 3)), ConfigError);
  try {
    save_cloud(dir + "/no/such/dir/cloud.pcd", random_points(1, 3));
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr(dir + "/no/such/dir/cloud.pcd: cannot write point cloud"));
  }
  EXPECT_FALSE(std::filesystem::exists(dir + "/no/such/dir/cloud.pcd.tmp"));
}

// ---------------------------------------------------------------------------------------------
// Surface sampling

namespace {

Scene primitives_scene() {
  Scene s;
  s.name = "primitives";
  auto add = [&](ShapeKind kind, const Eigen::Vector3d& xyz, const Eigen::Vector3d& rpy) {
    SceneObject o;
    o.id = "o" + std::to_string(s.objects.size());
    o.kind = kind;
    o.wMo = pose_from_xyz_rpy(xyz, rpy);
    o.size = {0.3, 0.2, 0.05};
    o.radius = 0.07;
    o.length = 0.25;
    s.objects.push_back(o);
  };
  add(ShapeKind::kBox, {0, 0, 0}, {0.3, 0.2, 0.1});
  add(ShapeKind::kCylinder, {1, 0, 0}, {0.5, -0.4, 1.0});
  add(ShapeKind::kSphere, {0, 1, 0}, {0, 0, 0});
  add(ShapeKind::kCapsule, {1, 1, 0}, {-0.7, 0.2, 0.4});
  add(ShapeKind::kPlane, {0, 0, -1}, {0.1, 0, 0});
  return s;
}

// Largest distance from fine samples of every bounded surface to the nearest coarse sample.
double coverage_gap(const Scene& scene, const std::vector<Eigen::Vector3f>& coarse, double fine) {
  Scene cloud;
  cloud.name = "samples";
  cloud.clouds.push_back(coarse);
  SceneObject o;
  o.id = "samples";
  o.kind = ShapeKind::kCloud;
  o.cloud = 0;
  o.point_radius = 1e-9;
  cloud.objects.push_back(o);
  const SceneGeometry g(cloud);
  const auto dense = sample_scene_surface(scene, fine, 0.2);
  double gap = 0.0;
  for (const auto& p : dense) gap = std::max(gap, g.object_signed_distance(0, p.cast<double>()));
  return gap;
}

}  // namespace

TEST(CloudIo, SampledPointsLieOnEveryPrimitive) {
  const Scene s = primitives_scene();
  const SceneGeometry g(s);
  const double spacing = 0.01;
  std::vector<int> src;
  const auto pts = sample_scene_surface(s, spacing, 0.5, &src);
  ASSERT_EQ(src.size(), pts.size());
  std::vector<int> per(s.objects.size(), 0);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const double d = g.object_signed_distance(src[i], pts[i].cast<double>());
    ASSERT_NEAR(d, 0.0, 1e-6) << to_string(s.objects[static_cast<std::size_t>(src[i])].kind);
    ++per[static_cast<std::size_t>(src[i])];
  }
  // About one point per spacing^2 of area.
  const double areas[] = {2 * (0.3 * 0.2 + 0.2 * 0.05 + 0.3 * 0.05),
                          2 * M_PI * 0.07 * 0.25 + 2 * M_PI * 0.07 * 0.07, 4 * M_PI * 0.07 * 0.07,
                          2 * M_PI * 0.07 * 0.25 + 4 * M_PI * 0.07 * 0.07, 1.0 * 1.0};
  for (std::size_t k = 0; k < 5; ++k) {
    const double expected = areas[k] / (spacing * spacing);
    EXPECT_GT(per[k], 0.8 * expected) << k;
    EXPECT_LT(per[k], 1.6 * expected) << k;
  }
  // Every bit of surface has a sample within one spacing.
  EXPECT_LT(coverage_gap(s, pts, spacing / 4), spacing);
  // Planes are clipped to the square, or left out.
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (src[i] != 4) continue;
    const Eigen::Vector3d local = s.objects[4].wMo.inverse() * pts[i].cast<double>();
    ASSERT_LE(std::max(std::abs(local.x()), std::abs(local.y())), 0.5);
  }
  std::vector<int> src0;
  const auto no_planes = sample_scene_surface(s, spacing, 0.0, &src0);
  EXPECT_EQ(std::count(src0.begin(), src0.end(), 4), 0);
  EXPECT_EQ(no_planes.size() + static_cast<std::size_t>(per[4]), pts.size());
  EXPECT_THROW(sample_scene_surface(s, 0.0), std::invalid_argument);
  EXPECT_THROW(sample_scene_surface(s, -1.0), std::invalid_argument);
  EXPECT_THROW(sample_scene_surface(s, 1e-6), std::invalid_argument) << "too many points";
}

TEST(CloudIo, FridgeExportLiesOnSurfaces) {
  const Scene s = load_scene(std::string(SKINAID_SOURCE_DIR) + "/scenes/fridge/scene.yaml");
  const SceneGeometry g(s);
  const double spacing = 0.01;
  std::vector<int> src;
  const auto pts = sample_scene_surface(s, spacing, 2.0, &src);
  ASSERT_GT(pts.size(), 50000u);
  std::size_t cloud_points = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const Eigen::Vector3d p = pts[i].cast<double>();
    const SceneObject& o = s.objects[static_cast<std::size_t>(src[i])];
    const double own = g.object_signed_distance(src[i], p);
    int obj = -1;
    const double scene_sd = g.signed_distance(p, obj);
    if (o.kind == ShapeKind::kCloud) {
      ++cloud_points;
      ASSERT_LE(std::abs(own), spacing) << o.id;
    } else {
      ASSERT_LE(std::abs(own), 1e-6) << o.id;
      ASSERT_LE(scene_sd, 1e-6) << o.id;  // on its own surface, so never outside the scene
    }
  }
  EXPECT_GT(cloud_points, 100u);
  EXPECT_LT(cloud_points, 2000u) << "cloud thinned to one point per spacing voxel";
  // Export and read back in both formats.
  for (const char* name : {"fridge.pcd", "fridge.ply"}) {
    const std::string p = temp_dir() + "/" + name;
    save_cloud(p, pts);
    EXPECT_EQ(load_cloud(p), pts) << name;
  }
}

// Found by fuzz_cloud (10-minute run): a header with FIELDS twice (and binary bytes in it) made
// PCL 1.13's PCDReader::readHeader use freed memory (ASan: heap-use-after-free). Repeated
// keywords and non-printable header bytes are refused with their line first.
TEST(CloudIo, RepeatedOrBinaryHeaderLinesAreRejectedBeforePcl) {
  const std::string rest =
      "SIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA ascii\n0 0 0\n";
  EXPECT_THAT(load_error(write_file("twice.pcd", "VERSION 0.7\nFIELDS x\nFIELDS x y z\n" + rest)),
              HasSubstr("twice.pcd:3: PCD header: FIELDS again (first on line 2)"));
  EXPECT_THAT(load_error(write_file("binary.pcd", "VERSION 0.7\nFIELDS x \xff y z\n" + rest)),
              HasSubstr("binary.pcd:2: PCD header line has a byte that is not printable ASCII"));
  EXPECT_THAT(
      load_error(write_file("nul.pcd", std::string("VERSION 0.7\0\nFIELDS x y z\n", 26) + rest)),
      HasSubstr("nul.pcd:1: PCD header line has a byte that is not printable ASCII"));
  // The fuzzer's input itself.
  std::ifstream crash(std::string(SKINAID_SOURCE_DIR) +
                          "/tests/fuzz/corpus/cloud/crash-repeated-fields-use-after-free",
                      std::ios::binary);
  ASSERT_TRUE(crash) << "the reproducer is in the corpus";
  std::string bytes((std::istreambuf_iterator<char>(crash)), std::istreambuf_iterator<char>());
  EXPECT_THAT(load_error(write_file("crash.pcd", bytes.substr(1))), HasSubstr("crash.pcd:"));
  // Comments stay allowed, and a clean file still loads.
  EXPECT_NO_THROW(
      load_cloud(write_file("ok.pcd", "# a comment\nVERSION 0.7\nFIELDS x y z\n" + rest)));
}
