// The only translation unit of skinaid that includes PCL headers (they pull in Boost and VTK-era
// code and are slow to compile).
#include "skinaid/sim/cloud_io.hpp"

#include <pcl/PCLPointCloud2.h>
#include <pcl/console/print.h>
#include <pcl/conversions.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>
#include <unordered_set>

namespace skinaid::sim {

namespace {

enum class Format { kPcd, kPly, kUnknown };

Format format_of(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".pcd") return Format::kPcd;
  if (ext == ".ply") return Format::kPly;
  return Format::kUnknown;
}

// PCL reports parse problems on its console; our ConfigError says it better, once.
class QuietPcl {
 public:
  QuietPcl() : level_(pcl::console::getVerbosityLevel()) {
    pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
  }
  ~QuietPcl() { pcl::console::setVerbosityLevel(level_); }
  QuietPcl(const QuietPcl&) = delete;
  QuietPcl& operator=(const QuietPcl&) = delete;

 private:
  pcl::console::VERBOSITY_LEVEL level_;
};

bool has_field(const pcl::PCLPointCloud2& c, const char* name) {
  return std::any_of(c.fields.begin(), c.fields.end(),
                     [&](const pcl::PCLPointField& f) { return f.name == name; });
}

// ---- structural checks before PCL sees a file ----------------------------------------------
// PCL 1.13 crashes on some malformed PCD headers (e.g. no DATA line) and silently reads
// non-numeric ASCII values, so the header and the data size are checked here first; errors name
// the file and, where it helps, the line.

constexpr long long kMaxFilePoints = 1'000'000'000LL;
// PCL keeps a point's size and the compressed data sizes in 32-bit unsigned fields.
constexpr long long kMaxPointBytes = 0xFFFFFFFFLL;

[[noreturn]] void fail(const std::string& path, int line, const std::string& message) {
  throw ConfigError(SourceLoc{path, line, 0}, message);
}

// Splits `bytes` into lines on demand; line numbers are 1-based.
class LineReader {
 public:
  explicit LineReader(const std::string& bytes) : bytes_(bytes) {}
  bool next(std::string& line) {
    if (pos_ >= bytes_.size()) return false;
    std::size_t end = bytes_.find('\n', pos_);
    if (end == std::string::npos) end = bytes_.size();
    line.assign(bytes_, pos_, end - pos_);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    pos_ = end + 1;
    ++line_;
    return true;
  }
  int line() const { return line_; }
  std::size_t offset() const { return std::min(pos_, bytes_.size()); }

 private:
  const std::string& bytes_;
  std::size_t pos_ = 0;
  int line_ = 0;
};

std::vector<std::string> tokens(const std::string& line) {
  std::vector<std::string> out;
  std::istringstream ss(line);
  std::string t;
  while (ss >> t) out.push_back(t);
  return out;
}

bool is_number(const std::string& t) {
  if (t.empty()) return false;
  char* end = nullptr;
  std::strtod(t.c_str(), &end);
  return end == t.c_str() + t.size();
}

bool to_count(const std::string& t, long long& out) {
  if (t.empty() || t.find_first_not_of("0123456789") != std::string::npos || t.size() > 12)
    return false;
  out = std::stoll(t);
  return true;
}

// ASCII data: `expected` lines of `per_line` numbers each (per_line < 0: any count >= 1).
void check_ascii_rows(const std::string& path, LineReader& in, long long expected, int per_line,
                      const char* what) {
  std::string line;
  long long rows = 0;
  while (rows < expected && in.next(line)) {
    const auto t = tokens(line);
    if (t.empty()) continue;
    if (per_line >= 0 && static_cast<int>(t.size()) != per_line)
      fail(path, in.line(),
           std::string(what) + " row has " + std::to_string(t.size()) + " values, expected " +
               std::to_string(per_line));
    for (const auto& v : t) {
      if (!is_number(v))
        fail(path, in.line(), std::string(what) + " value '" + v + "' is not a number");
    }
    ++rows;
  }
  if (rows < expected)
    fail(path, in.line(),
         "truncated: the header declares " + std::to_string(expected) + " " + what +
             " rows, the file holds " + std::to_string(rows));
}

void check_pcd(const std::string& path, const std::string& bytes) {
  LineReader in(bytes);
  std::vector<std::string> fields;
  std::vector<long long> sizes, counts;
  std::vector<std::string> types;
  long long width = -1, height = 1, points = -1;
  std::string data, line;
  int fields_line = 0, sizes_line = 0, counts_line = 0, width_line = 0, height_line = 0,
      points_line = 0, data_line = 0;
  std::map<std::string, int> seen;  // header keyword -> its line
  while (data.empty() && in.next(line)) {
    // PCL's own header reader misbehaves on repeated keywords (a use after free in PCL 1.13
    // when FIELDS comes twice) and on binary bytes: the header is plain printable text, each
    // keyword once.
    for (unsigned char ch : line)
      if ((ch < 0x20 && ch != '\t') || ch > 0x7e)
        fail(path, in.line(), "PCD header line has a byte that is not printable ASCII");
    const auto t = tokens(line);
    if (t.empty() || t[0][0] == '#') continue;
    const std::string& key = t[0];
    if (const auto [it, fresh] = seen.emplace(key, in.line()); !fresh)
      fail(path, in.line(),
           "PCD header: " + key + " again (first on line " + std::to_string(it->second) + ")");
    const std::vector<std::string> rest(t.begin() + 1, t.end());
    auto counts_of = [&](std::vector<long long>& out) {
      for (const auto& v : rest) {
        long long n = 0;
        if (!to_count(v, n))
          fail(path, in.line(), key + " entries must be counts, got '" + v + "'");
        out.push_back(n);
      }
    };
    auto one_count = [&](long long& out) {
      if (rest.size() != 1 || !to_count(rest[0], out))
        fail(path, in.line(), key + " must be one count, got '" + line + "'");
    };
    if (key == "VERSION" || key == "VIEWPOINT") {
      continue;
    } else if (key == "FIELDS") {
      fields = rest;
      fields_line = in.line();
    } else if (key == "SIZE") {
      counts_of(sizes);
      sizes_line = in.line();
    } else if (key == "COUNT") {
      counts_of(counts);
      counts_line = in.line();
    } else if (key == "TYPE") {
      types = rest;
    } else if (key == "WIDTH") {
      one_count(width);
      width_line = in.line();
    } else if (key == "HEIGHT") {
      one_count(height);
      height_line = in.line();
    } else if (key == "POINTS") {
      one_count(points);
      points_line = in.line();
    } else if (key == "DATA") {
      if (rest.size() != 1) fail(path, in.line(), "DATA must name one encoding");
      data = rest[0];
      data_line = in.line();
    } else {
      fail(path, in.line(), "not a PCD header line: '" + line.substr(0, 60) + "'");
    }
  }
  if (data.empty()) fail(path, 0, "not a PCD file: no DATA line in the header");
  if (fields.empty()) fail(path, 0, "PCD header has no FIELDS");
  for (const char* axis : {"x", "y", "z"}) {
    if (std::find(fields.begin(), fields.end(), axis) == fields.end())
      fail(path, fields_line, "PCD file has no x, y, z fields");
  }
  if (counts.empty()) counts.assign(fields.size(), 1);
  if (sizes.size() != fields.size() || types.size() != fields.size() ||
      counts.size() != fields.size())
    fail(path, fields_line, "PCD header: FIELDS, SIZE, TYPE and COUNT have different lengths");
  // Sizes are counts of at most 12 digits (< 10^12), so each product below fits 64 bits; sums
  // and products of them are bounded before they could overflow.
  long long step = 0, values = 0;
  const int step_line = counts_line > 0 ? counts_line : sizes_line;
  for (std::size_t i = 0; i < fields.size(); ++i) {
    const long long sz = sizes[i];
    if (!(sz == 1 || sz == 2 || sz == 4 || sz == 8) ||
        !(types[i] == "F" || types[i] == "I" || types[i] == "U") || (types[i] == "F" && sz < 4) ||
        counts[i] < 1)
      fail(path, fields_line,
           "PCD header: field '" + fields[i] + "' has an invalid SIZE/TYPE/COUNT");
    step += sz * counts[i];  // <= 8 x 10^12 more
    values += counts[i];
    if (step > kMaxPointBytes)
      fail(path, step_line,
           "PCD header: a point of " + std::to_string(step) + " bytes, expected at most " +
               std::to_string(kMaxPointBytes));
  }
  if (width < 0) fail(path, 0, "PCD header has no WIDTH");
  if (height < 1) fail(path, height_line, "PCD header: HEIGHT must be >= 1");
  // width <= kMaxFilePoints / height keeps width * height <= kMaxFilePoints: no overflow.
  if (width > kMaxFilePoints / height)
    fail(path, width_line,
         "PCD header declares too many points: WIDTH x HEIGHT = " + std::to_string(width) + " x " +
             std::to_string(height) + ", expected at most " + std::to_string(kMaxFilePoints));
  if (points < 0) points = width * height;
  if (points != width * height)
    fail(path, points_line,
         "PCD header: POINTS (" + std::to_string(points) + ") is not WIDTH x HEIGHT (" +
             std::to_string(width * height) + ")");
  // points <= 10^9 and step <= 2^32 - 1: points * step < 2^62 fits 64 bits.
  const long long need = points * step;
  const std::string needs = std::to_string(points) + " points x " + std::to_string(step) + " bytes";
  const std::size_t remaining = bytes.size() - in.offset();
  if (data == "ascii") {
    // values <= step <= 2^32 - 1; a row of more numbers than an int holds cannot be real.
    if (values > std::numeric_limits<int>::max())
      fail(path, step_line,
           "PCD header: " + std::to_string(values) + " values per point, expected at most " +
               std::to_string(std::numeric_limits<int>::max()) + " for ASCII data");
    check_ascii_rows(path, in, points, static_cast<int>(values), "point");
  } else if (data == "binary") {
    if (static_cast<unsigned long long>(remaining) < static_cast<unsigned long long>(need))
      fail(path, data_line,
           "truncated: binary data holds " + std::to_string(remaining) +
               " bytes, the header needs " + std::to_string(need) + " (" + needs + ")");
  } else if (data == "binary_compressed") {
    std::uint32_t sizes_le[2] = {0, 0};
    if (remaining < 8) fail(path, data_line, "truncated: compressed data has no size header");
    std::memcpy(sizes_le, bytes.data() + in.offset(), 8);
    if (sizes_le[0] > remaining - 8 || static_cast<long long>(sizes_le[1]) != need)
      fail(path, data_line,
           "truncated or inconsistent compressed PCD data: the header needs " + needs +
               ", the data declares " + std::to_string(sizes_le[1]) + " bytes uncompressed (" +
               std::to_string(sizes_le[0]) + " compressed, " + std::to_string(remaining - 8) +
               " present)");
  } else {
    fail(path, in.line(), "DATA must be ascii, binary or binary_compressed, got '" + data + "'");
  }
}

int ply_type_size(const std::string& t) {
  if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
  if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
  if (t == "int" || t == "uint" || t == "int32" || t == "uint32" || t == "float" || t == "float32")
    return 4;
  if (t == "double" || t == "float64") return 8;
  return 0;
}

void check_ply(const std::string& path, const std::string& bytes) {
  struct Element {
    std::string name;
    long long count = 0;
    int properties = 0;
    long long stride = 0;  // bytes per row, -1 with list properties
    int line = 0;          // of the element declaration
    bool x = false, y = false, z = false;
  };
  LineReader in(bytes);
  std::string line;
  if (!in.next(line) || line != "ply") fail(path, 1, "not a PLY file: the first line is not 'ply'");
  std::string format;
  std::vector<Element> elements;
  bool end = false;
  while (!end && in.next(line)) {
    const auto t = tokens(line);
    if (t.empty()) continue;
    if (t[0] == "comment" || t[0] == "obj_info") continue;
    if (t[0] == "format") {
      if (t.size() != 3 ||
          !(t[1] == "ascii" || t[1] == "binary_little_endian" || t[1] == "binary_big_endian"))
        fail(path, in.line(),
             "PLY format must be ascii, binary_little_endian or binary_big_endian");
      format = t[1];
    } else if (t[0] == "element") {
      Element e;
      if (t.size() != 3 || !to_count(t[2], e.count))
        fail(path, in.line(), "PLY element line must be 'element <name> <count>'");
      if (e.count > kMaxFilePoints) fail(path, in.line(), "PLY element declares too many rows");
      e.name = t[1];
      e.line = in.line();
      elements.push_back(e);
    } else if (t[0] == "property") {
      if (elements.empty()) fail(path, in.line(), "PLY property before any element");
      Element& e = elements.back();
      if (t.size() == 5 && t[1] == "list") {
        if (ply_type_size(t[2]) == 0 || ply_type_size(t[3]) == 0)
          fail(path, in.line(), "PLY list property has an unknown type");
        e.stride = -1;
      } else if (t.size() == 3 && ply_type_size(t[1]) > 0) {
        if (e.stride >= 0) e.stride += ply_type_size(t[1]);
        e.x |= t[2] == "x";
        e.y |= t[2] == "y";
        e.z |= t[2] == "z";
      } else {
        fail(path, in.line(), "PLY property line not understood: '" + line.substr(0, 60) + "'");
      }
      ++e.properties;
    } else if (t[0] == "end_header") {
      end = true;
    } else {
      fail(path, in.line(), "not a PLY header line: '" + line.substr(0, 60) + "'");
    }
  }
  if (!end) fail(path, 0, "not a PLY file: no end_header");
  if (format.empty()) fail(path, 0, "PLY header has no format line");
  const auto vertex = std::find_if(elements.begin(), elements.end(),
                                   [](const Element& e) { return e.name == "vertex"; });
  if (vertex == elements.end()) fail(path, 0, "PLY file has no vertex element");
  if (!(vertex->x && vertex->y && vertex->z))
    fail(path, 0, "PLY file has no x, y, z vertex properties");
  // Check every element's rows while their layout is known (binary: up to the first list).
  // Binary: `left` bytes remain for the elements not yet checked; comparing count with
  // left / stride cannot overflow, however large the header's counts and strides.
  const std::size_t remaining = bytes.size() - in.offset();
  std::size_t left = remaining;
  for (auto e = elements.begin(); e != elements.end(); ++e) {
    if (format == "ascii") {
      check_ascii_rows(path, in, e->count, e->stride >= 0 ? e->properties : -1, "PLY");
    } else {
      if (e->stride < 0) break;
      if (e->stride == 0) continue;
      const auto count = static_cast<unsigned long long>(e->count);
      const auto stride = static_cast<unsigned long long>(e->stride);
      if (count > left / stride)
        fail(path, e->line,
             "truncated: binary data holds " + std::to_string(remaining) + " bytes, element '" +
                 e->name + "' needs " + std::to_string(e->count) + " rows x " +
                 std::to_string(e->stride) + " bytes (" + std::to_string(left) + " left for it)");
      left -= static_cast<std::size_t>(count * stride);
    }
  }
}

std::string read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(SourceLoc{path, 0, 0}, "cannot open file for reading");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

std::vector<Eigen::Vector3f> load_cloud(const std::string& path) {
  const SourceLoc where{path, 0, 0};
  const Format format = format_of(path);
  if (format == Format::kUnknown)
    throw ConfigError(where, "point cloud files must end in .pcd or .ply");
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw ConfigError(where, "file not found");
  if (!std::filesystem::is_regular_file(path, ec)) throw ConfigError(where, "not a regular file");
  {
    const std::string bytes = read_all(path);
    if (format == Format::kPcd) {
      check_pcd(path, bytes);
    } else {
      check_ply(path, bytes);
    }
  }
  pcl::PCLPointCloud2 blob;
  int rc = -1;
  {
    QuietPcl quiet;
    try {
      rc = format == Format::kPcd ? pcl::io::loadPCDFile(path, blob)
                                  : pcl::io::loadPLYFile(path, blob);
    } catch (const std::exception& e) {
      throw ConfigError(where, std::string("cannot parse point cloud: ") + e.what());
    }
  }
  const char* kind = format == Format::kPcd ? "PCD" : "PLY";
  if (rc < 0) {
    throw ConfigError(where, std::string("cannot parse ") + kind +
                                 " file (corrupt, truncated or not a " + kind + " file)");
  }
  if (!has_field(blob, "x") || !has_field(blob, "y") || !has_field(blob, "z"))
    throw ConfigError(where, std::string(kind) + " file has no x, y, z fields");
  const std::size_t n = static_cast<std::size_t>(blob.width) * blob.height;
  if (n > 0 && blob.data.size() < n * blob.point_step)
    throw ConfigError(where, std::string(kind) + " file is truncated");
  pcl::PointCloud<pcl::PointXYZ> cloud;
  // No points: an empty cloud. (PCL's conversion indexes point 0 of the empty output when the
  // header says 0 points but data follows.)
  if (n == 0) return {};
  {
    QuietPcl quiet;
    pcl::fromPCLPointCloud2(blob, cloud);
  }
  std::vector<Eigen::Vector3f> out;
  out.reserve(cloud.size());
  for (const auto& p : cloud.points) {
    if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z))
      out.emplace_back(p.x, p.y, p.z);
  }
  return out;
}

void save_cloud(const std::string& path, const std::vector<Eigen::Vector3f>& points) {
  const SourceLoc where{path, 0, 0};
  const Format format = format_of(path);
  if (format == Format::kUnknown)
    throw ConfigError(where, "point cloud files must end in .pcd or .ply");
  if (points.empty()) throw ConfigError(where, "no points to write");
  pcl::PointCloud<pcl::PointXYZ> cloud;
  cloud.width = static_cast<std::uint32_t>(points.size());
  cloud.height = 1;
  cloud.is_dense = true;
  cloud.points.resize(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    cloud.points[i].x = points[i].x();
    cloud.points[i].y = points[i].y();
    cloud.points[i].z = points[i].z();
    if (!points[i].allFinite()) cloud.is_dense = false;
  }
  const std::string tmp = path + ".tmp";
  int rc = -1;
  {
    QuietPcl quiet;
    try {
      rc = format == Format::kPcd ? pcl::io::savePCDFileBinary(tmp, cloud)
                                  : pcl::io::savePLYFileBinary(tmp, cloud);
    } catch (const std::exception& e) {
      std::error_code ec;
      std::filesystem::remove(tmp, ec);
      throw ConfigError(where, std::string("cannot write point cloud: ") + e.what());
    }
  }
  std::error_code ec;
  if (rc < 0) {
    std::filesystem::remove(tmp, ec);
    throw ConfigError(where, "cannot write point cloud (directory missing or not writable?)");
  }
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw ConfigError(where, "cannot rename " + tmp + ": " + ec.message());
  }
}

// ---------------------------------------------------------------------------------------------
// Surface sampling

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr std::size_t kMaxPoints = 50'000'000;

class Sampler {
 public:
  Sampler(double spacing, std::vector<Eigen::Vector3f>& out, std::vector<int>* objects)
      : h_(spacing), out_(out), objects_(objects) {}

  void set_object(int index, const Eigen::Isometry3d& wMo) {
    index_ = index;
    wMo_ = wMo;
  }

  // Number of cells of about h_ over a length (at least 1).
  std::size_t cells(double length) const {
    const double n = std::ceil(length / h_ - 1e-9);
    if (!(n < static_cast<double>(kMaxPoints))) throw std::invalid_argument("too many points");
    return std::max<std::size_t>(1, static_cast<std::size_t>(n));
  }

  // Refuse before sampling anything that would exceed the point budget.
  void budget(double more) const {
    if (static_cast<double>(out_.size()) + more > static_cast<double>(kMaxPoints))
      throw std::invalid_argument("surface sampling would exceed 50 million points");
  }

  void add(const Eigen::Vector3d& p_o) {
    if (out_.size() >= kMaxPoints)
      throw std::invalid_argument("surface sampling would exceed 50 million points");
    out_.push_back((wMo_ * p_o).cast<float>());
    if (objects_) objects_->push_back(index_);
  }

  // Cell centres of the rectangle [-a, a] x [-b, b] spanned by axes u, v at offset c.
  void rectangle(const Eigen::Vector3d& c, const Eigen::Vector3d& u, double a,
                 const Eigen::Vector3d& v, double b) {
    const std::size_t nu = cells(2 * a), nv = cells(2 * b);
    budget(static_cast<double>(nu) * static_cast<double>(nv));
    for (std::size_t i = 0; i < nu; ++i) {
      const double s = -a + (2 * a) * (static_cast<double>(i) + 0.5) / static_cast<double>(nu);
      for (std::size_t j = 0; j < nv; ++j) {
        const double t = -b + (2 * b) * (static_cast<double>(j) + 0.5) / static_cast<double>(nv);
        add(c + s * u + t * v);
      }
    }
  }

  void box(const Eigen::Vector3d& half) {
    for (int axis = 0; axis < 3; ++axis) {
      const int ua = (axis + 1) % 3, va = (axis + 2) % 3;
      const Eigen::Vector3d u = Eigen::Vector3d::Unit(ua), v = Eigen::Vector3d::Unit(va);
      for (const double sgn : {-1.0, 1.0}) {
        Eigen::Vector3d c = Eigen::Vector3d::Zero();
        c[axis] = sgn * half[axis];
        rectangle(c, u, half[ua], v, half[va]);
      }
    }
  }

  // Side of a cylinder of radius r between z0 and z1.
  void side(double r, double z0, double z1) {
    if (!(z1 > z0)) return;
    const std::size_t nt = std::max<std::size_t>(3, cells(2 * kPi * r));
    const std::size_t nz = cells(z1 - z0);
    budget(static_cast<double>(nt) * static_cast<double>(nz));
    for (std::size_t i = 0; i < nt; ++i) {
      const double th = 2 * kPi * (static_cast<double>(i) + 0.5) / static_cast<double>(nt);
      for (std::size_t j = 0; j < nz; ++j) {
        const double z = z0 + (z1 - z0) * (static_cast<double>(j) + 0.5) / static_cast<double>(nz);
        add({r * std::cos(th), r * std::sin(th), z});
      }
    }
  }

  // Flat disc of radius r at height z: concentric rings of cell centres.
  void disc(double r, double z) {
    const std::size_t nr = cells(r);
    budget(static_cast<double>(nr) * static_cast<double>(cells(2 * kPi * r)));
    for (std::size_t k = 0; k < nr; ++k) {
      const double rk = r * (static_cast<double>(k) + 0.5) / static_cast<double>(nr);
      const std::size_t n = std::max<std::size_t>(1, cells(2 * kPi * rk));
      for (std::size_t i = 0; i < n; ++i) {
        const double th = 2 * kPi * (static_cast<double>(i) + 0.5) / static_cast<double>(n);
        add({rk * std::cos(th), rk * std::sin(th), z});
      }
    }
  }

  // Fibonacci lattice on the sphere of radius r at (0, 0, zc); hemisphere: +1 upper, -1 lower,
  // 0 whole.
  void sphere(double r, double zc, int hemisphere) {
    const double area = 4 * kPi * r * r;
    const std::size_t n = std::max<std::size_t>(4, cells(area / h_));
    budget(static_cast<double>(n));
    const double golden = kPi * (3.0 - std::sqrt(5.0));
    for (std::size_t i = 0; i < n; ++i) {
      const double z = 1.0 - 2.0 * (static_cast<double>(i) + 0.5) / static_cast<double>(n);
      if (hemisphere > 0 && z < 0.0) continue;
      if (hemisphere < 0 && z > 0.0) continue;
      const double rho = std::sqrt(std::max(0.0, 1.0 - z * z));
      const double th = golden * static_cast<double>(i);
      add({r * rho * std::cos(th), r * rho * std::sin(th), zc + r * z});
    }
  }

  void cloud(const std::vector<Eigen::Vector3f>& pts) {
    budget(static_cast<double>(pts.size()));
    struct KeyHash {
      std::size_t operator()(const std::array<std::int64_t, 3>& k) const {
        const auto u = [](std::int64_t v) { return static_cast<std::uint64_t>(v); };
        return static_cast<std::size_t>((u(k[0]) * 73856093ULL) ^ (u(k[1]) * 19349663ULL) ^
                                        (u(k[2]) * 83492791ULL));
      }
    };
    std::unordered_set<std::array<std::int64_t, 3>, KeyHash> seen;
    for (const auto& pf : pts) {
      const Eigen::Vector3d p = pf.cast<double>();
      const std::array<std::int64_t, 3> key{static_cast<std::int64_t>(std::floor(p.x() / h_)),
                                            static_cast<std::int64_t>(std::floor(p.y() / h_)),
                                            static_cast<std::int64_t>(std::floor(p.z() / h_))};
      if (seen.insert(key).second) add(p);
    }
  }

 private:
  double h_;
  std::vector<Eigen::Vector3f>& out_;
  std::vector<int>* objects_;
  int index_ = -1;
  Eigen::Isometry3d wMo_ = Eigen::Isometry3d::Identity();
};

}  // namespace

std::vector<Eigen::Vector3f> sample_scene_surface(const Scene& scene, double spacing,
                                                  double include_planes_within,
                                                  std::vector<int>* objects) {
  if (!(spacing > 0.0) || !std::isfinite(spacing))
    throw std::invalid_argument("surface sampling spacing must be > 0 m");
  std::vector<Eigen::Vector3f> out;
  if (objects) objects->clear();
  Sampler s(spacing, out, objects);
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    const SceneObject& o = scene.objects[i];
    s.set_object(static_cast<int>(i), o.wMo);
    const double r = o.radius, h = 0.5 * o.length;
    switch (o.kind) {
      case ShapeKind::kBox:
        s.box(0.5 * o.size);
        break;
      case ShapeKind::kCylinder:
        s.side(r, -h, h);
        s.disc(r, -h);
        s.disc(r, h);
        break;
      case ShapeKind::kSphere:
        s.sphere(r, 0.0, 0);
        break;
      case ShapeKind::kCapsule:
        s.side(r, -h, h);
        s.sphere(r, h, +1);
        s.sphere(r, -h, -1);
        break;
      case ShapeKind::kPlane:
        if (include_planes_within > 0.0) {
          s.rectangle(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX(), include_planes_within,
                      Eigen::Vector3d::UnitY(), include_planes_within);
        }
        break;
      case ShapeKind::kCloud:
        if (o.cloud >= 0 && o.cloud < static_cast<int>(scene.clouds.size()))
          s.cloud(scene.clouds[static_cast<std::size_t>(o.cloud)]);
        break;
    }
  }
  return out;
}

}  // namespace skinaid::sim
