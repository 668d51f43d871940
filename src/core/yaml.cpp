#include "skinaid/core/yaml.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

namespace skinaid {

namespace {

std::string describe(const YAML::Node& node) {
  if (!node.IsDefined() || node.IsNull()) return "nothing";
  if (node.IsScalar()) return "'" + node.Scalar() + "'";
  if (node.IsSequence()) return "a list of " + std::to_string(node.size());
  return "a map";
}

std::string prefix(const std::string& context) {
  return context.empty() ? std::string() : context + ": ";
}

}  // namespace

YAML::Node load_yaml_file(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    throw ConfigError(SourceLoc{path, 0, 0}, "file not found");
  }
  std::ifstream in(path);
  if (!in) throw ConfigError(SourceLoc{path, 0, 0}, "cannot open file for reading");
  std::stringstream ss;
  ss << in.rdbuf();
  return load_yaml_string(ss.str(), path);
}

namespace {

// Bounds of the node walk below. An alias inside its own anchor (`a: &x {b: *x}`) makes the
// node graph cyclic and nested aliases expand exponentially; configuration files are a few levels
// deep and a few thousand nodes, so documents beyond these bounds are refused before any reader
// walks them.
constexpr int kMaxYamlDepth = 64;
constexpr std::size_t kMaxYamlNodes = 1'000'000;

struct NodeWalk {
  const std::string& label;
  Diagnostics& d;
  std::size_t nodes = 0;
};

SourceLoc mark_of(const YAML::Node& node, const std::string& label) {
  const YAML::Mark m = node.Mark();
  if (m.is_null()) return SourceLoc{label, 0, 0};
  return SourceLoc{label, m.line + 1, m.column + 1};
}

// yaml-cpp keeps duplicate map keys and operator[] silently returns the first: report them.
// Also enforces the depth and size bounds. Returns false when a bound stopped the walk.
bool check_nodes(const YAML::Node& node, int depth, NodeWalk& w) {
  if (++w.nodes > kMaxYamlNodes) {
    w.d.add(mark_of(node, w.label), "expected at most " + std::to_string(kMaxYamlNodes) +
                                        " YAML nodes (aliases expanded), got more");
    return false;
  }
  if (depth > kMaxYamlDepth) {
    w.d.add(mark_of(node, w.label),
            "expected at most " + std::to_string(kMaxYamlDepth) +
                " levels of nesting, got more (an alias used inside its own anchor?)");
    return false;
  }
  if (node.IsMap()) {
    std::vector<std::string> seen;
    for (const auto& kv : node) {
      if (kv.first.IsScalar()) {
        const std::string key = kv.first.Scalar();
        if (std::find(seen.begin(), seen.end(), key) != seen.end()) {
          w.d.add(mark_of(kv.first, w.label), "duplicate key '" + key + "' (only one is allowed)");
        }
        seen.push_back(key);
      } else if (!check_nodes(kv.first, depth + 1, w)) {
        return false;
      }
      if (!check_nodes(kv.second, depth + 1, w)) return false;
    }
  } else if (node.IsSequence()) {
    for (const auto& item : node) {
      if (!check_nodes(item, depth + 1, w)) return false;
    }
  }
  return true;
}

}  // namespace

YAML::Node load_yaml_string(const std::string& text, const std::string& label) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(SourceLoc{label, e.mark.line + 1, e.mark.column + 1},
                      "malformed YAML: " + e.msg);
  }
  Diagnostics d;
  NodeWalk walk{label, d};
  check_nodes(root, 0, walk);
  d.throw_if_any("invalid YAML " + label);
  return root;
}

YamlReader::YamlReader(std::string file, Diagnostics& diagnostics)
    : file_(std::move(file)), diag_(diagnostics) {}

SourceLoc YamlReader::loc(const YAML::Node& node) const {
  if (!node.IsDefined()) return SourceLoc{file_, 0, 0};
  const YAML::Mark m = node.Mark();
  if (m.is_null()) return SourceLoc{file_, 0, 0};
  return SourceLoc{file_, m.line + 1, m.column + 1};
}

void YamlReader::error(const YAML::Node& node, const std::string& context,
                       const std::string& message) {
  diag_.add(loc(node), prefix(context) + message);
}

bool YamlReader::expect_map(const YAML::Node& node, const std::string& context) {
  if (node.IsDefined() && node.IsMap()) return true;
  error(node, context, "expected a map, got " + describe(node));
  return false;
}

bool YamlReader::expect_sequence(const YAML::Node& node, const std::string& context) {
  if (node.IsDefined() && node.IsSequence()) return true;
  error(node, context, "expected a list, got " + describe(node));
  return false;
}

void YamlReader::reject_unknown_keys(const YAML::Node& map, const std::string& context,
                                     std::initializer_list<const char*> allowed) {
  if (!map.IsMap()) return;
  std::set<std::string> ok(allowed.begin(), allowed.end());
  for (const auto& kv : map) {
    const std::string key = kv.first.as<std::string>("");
    if (ok.count(key) == 0) {
      std::string list;
      for (const char* a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
      error(kv.first, context, "unknown key '" + key + "' (expected one of: " + list + ")");
    }
  }
}

namespace {
bool missing(YamlReader& r, const YAML::Node& map, const char* key, const std::string& context) {
  if (!map.IsMap()) {
    r.error(map, context,
            std::string("expected a map with key '") + key + "', got " + describe(map));
    return true;
  }
  if (!map[key]) {
    r.error(map, context, std::string("missing required key '") + key + "'");
    return true;
  }
  return false;
}
}  // namespace

bool YamlReader::to_double(const YAML::Node& node, const std::string& context, const char* what,
                           double& out) {
  if (!node.IsScalar()) {
    error(node, context, std::string(what) + " must be a number, got " + describe(node));
    return false;
  }
  try {
    const double v = node.as<double>();
    if (!std::isfinite(v)) {
      error(node, context, std::string(what) + " must be finite, got " + describe(node));
      return false;
    }
    out = v;
    return true;
  } catch (const YAML::Exception&) {
    error(node, context, std::string(what) + " must be a number, got " + describe(node));
    return false;
  }
}

bool YamlReader::to_vector3(const YAML::Node& node, const std::string& context, const char* what,
                            Eigen::Vector3d& out) {
  if (!node.IsSequence() || node.size() != 3) {
    error(node, context,
          std::string(what) + " must be a list of 3 numbers [x, y, z], got " + describe(node));
    return false;
  }
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i) {
    if (!to_double(node[i], context, what, v[i])) return false;
  }
  out = v;
  return true;
}

bool YamlReader::read(const YAML::Node& map, const char* key, const std::string& context,
                      double& out) {
  if (missing(*this, map, key, context)) return false;
  return to_double(map[key], context, key, out);
}

bool YamlReader::read(const YAML::Node& map, const char* key, const std::string& context,
                      int& out) {
  if (missing(*this, map, key, context)) return false;
  const YAML::Node n = map[key];
  try {
    if (!n.IsScalar()) throw YAML::Exception(n.Mark(), "");
    out = n.as<int>();
    return true;
  } catch (const YAML::Exception&) {
    error(n, context, std::string(key) + " must be an integer, got " + describe(n));
    return false;
  }
}

bool YamlReader::read(const YAML::Node& map, const char* key, const std::string& context,
                      bool& out) {
  if (missing(*this, map, key, context)) return false;
  const YAML::Node n = map[key];
  try {
    if (!n.IsScalar()) throw YAML::Exception(n.Mark(), "");
    out = n.as<bool>();
    return true;
  } catch (const YAML::Exception&) {
    error(n, context, std::string(key) + " must be true or false, got " + describe(n));
    return false;
  }
}

bool YamlReader::read(const YAML::Node& map, const char* key, const std::string& context,
                      std::string& out) {
  if (missing(*this, map, key, context)) return false;
  const YAML::Node n = map[key];
  if (!n.IsScalar()) {
    error(n, context, std::string(key) + " must be a string, got " + describe(n));
    return false;
  }
  out = n.Scalar();
  return true;
}

bool YamlReader::read(const YAML::Node& map, const char* key, const std::string& context,
                      Eigen::Vector3d& out) {
  if (missing(*this, map, key, context)) return false;
  return to_vector3(map[key], context, key, out);
}

bool YamlReader::read(const YAML::Node& map, const char* key, const std::string& context,
                      std::vector<double>& out) {
  if (missing(*this, map, key, context)) return false;
  const YAML::Node n = map[key];
  if (!n.IsSequence()) {
    error(n, context, std::string(key) + " must be a list of numbers, got " + describe(n));
    return false;
  }
  std::vector<double> v(n.size());
  for (std::size_t i = 0; i < n.size(); ++i) {
    if (!to_double(n[i], context, key, v[i])) return false;
  }
  out = std::move(v);
  return true;
}

std::string format_vector(const Eigen::Vector3d& v) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "[%.6g, %.6g, %.6g]", v.x(), v.y(), v.z());
  return buf;
}

std::string yaml_quote(const std::string& text) {
  std::string out = "\"";
  for (char c : text) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

std::string to_lower(std::string text) {
  for (char& c : text) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return text;
}

std::string resolve_relative(const std::string& base_file, const std::string& path) {
  std::filesystem::path p(path);
  if (p.is_absolute()) return path;
  return (std::filesystem::path(base_file).parent_path() / p).lexically_normal().string();
}

}  // namespace skinaid
