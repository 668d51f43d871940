#include "skinaid/aid/weight_set.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "skinaid/core/yaml.hpp"
#include "skinaid/skin/layout_io.hpp"

namespace skinaid::aid {

WeightSet empty_weight_set(const skin::SkinLayout& layout, const std::string& scenario) {
  WeightSet s;
  s.scenario = scenario;
  s.layout = layout.name;
  s.layout_hash = skin::layout_hash(layout);
  for (const auto& l : layout.links) {
    LinkWeights lw;
    lw.link = l.link;
    for (const auto& v : l.virtual_sensors) lw.virtual_ids.push_back(v.id);
    for (const auto& p : l.proximity) lw.proximity_ids.push_back(p.id);
    lw.w = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(l.virtual_sensors.size()),
                                 static_cast<Eigen::Index>(l.proximity.size()));
    s.links.push_back(std::move(lw));
  }
  return s;
}

Diagnostics check_compatible(const WeightSet& set, const skin::SkinLayout& layout) {
  Diagnostics d;
  const SourceLoc at{"weight set '" + set.scenario + "'", 0, 0};
  const std::string hash = skin::layout_hash(layout);
  if (set.layout_hash != hash) {
    d.add(at, "was learned on layout '" + set.layout + "' (hash " + set.layout_hash +
                  "), not on layout '" + layout.name + "' (hash " + hash +
                  "): weights of a different skin cannot be used");
  }
  if (set.links.size() != layout.links.size()) {
    d.add(at, "has " + std::to_string(set.links.size()) + " links, layout '" + layout.name +
                  "' has " + std::to_string(layout.links.size()));
    return d;
  }
  for (std::size_t i = 0; i < set.links.size(); ++i) {
    const LinkWeights& lw = set.links[i];
    const skin::LinkSkin& ls = layout.links[i];
    if (lw.link != ls.link)
      d.add(at,
            "link " + std::to_string(i) + " is '" + lw.link + "', layout has '" + ls.link + "'");
    if (lw.w.rows() != static_cast<Eigen::Index>(ls.virtual_sensors.size()) ||
        lw.w.cols() != static_cast<Eigen::Index>(ls.proximity.size())) {
      d.add(at, "link '" + lw.link + "': weights are " + std::to_string(lw.w.rows()) + " x " +
                    std::to_string(lw.w.cols()) + ", layout needs " +
                    std::to_string(ls.virtual_sensors.size()) + " x " +
                    std::to_string(ls.proximity.size()));
      continue;
    }
    for (std::size_t k = 0; k < ls.virtual_sensors.size() && k < lw.virtual_ids.size(); ++k) {
      if (lw.virtual_ids[k] != ls.virtual_sensors[k].id) {
        d.add(at, "link '" + lw.link + "': row " + std::to_string(k) + " is '" + lw.virtual_ids[k] +
                      "', layout has '" + ls.virtual_sensors[k].id + "'");
        break;
      }
    }
    for (std::size_t j = 0; j < ls.proximity.size() && j < lw.proximity_ids.size(); ++j) {
      if (lw.proximity_ids[j] != ls.proximity[j].id) {
        d.add(at, "link '" + lw.link + "': column " + std::to_string(j) + " is '" +
                      lw.proximity_ids[j] + "', layout has '" + ls.proximity[j].id + "'");
        break;
      }
    }
  }
  return d;
}

namespace {
std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}
}  // namespace

Diagnostics check_weights(const WeightSet& set, double w_max) {
  Diagnostics d;
  const SourceLoc fallback{"weight set '" + set.scenario + "'", 0, 0};
  for (const LinkWeights& lw : set.links) {
    for (Eigen::Index k = 0; k < lw.w.rows(); ++k) {
      for (Eigen::Index j = 0; j < lw.w.cols(); ++j) {
        const double v = lw.w(k, j);
        const bool bad_value = !std::isfinite(v) || v < 0.0;
        if (!bad_value && within_weight_cap(v, w_max)) continue;
        SourceLoc at = fallback;
        for (const WeightOrigin& o : lw.origins) {
          if (o.k == k && o.j == j) at = o.loc;
        }
        auto id = [](const std::vector<std::string>& ids, Eigen::Index i) {
          return i < static_cast<Eigen::Index>(ids.size())
                     ? "'" + ids[static_cast<std::size_t>(i)] + "'"
                     : std::string("?");
        };
        const std::string entry = "link '" + lw.link + "': weight [" + std::to_string(k) + ", " +
                                  std::to_string(j) + "] (virtual " + id(lw.virtual_ids, k) +
                                  " <- proximity " + id(lw.proximity_ids, j) + ") = " + num(v);
        if (bad_value) {
          d.add(at, entry + " must be finite and >= 0");
        } else {
          d.add(at, entry + " exceeds the aid's weight cap learning.w_max = " + num(w_max) +
                        " (weights are never learned above it)");
        }
      }
    }
  }
  return d;
}

namespace {
std::string list(const std::vector<std::string>& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + yaml_quote(v[i]);
  return s + "]";
}
}  // namespace

void save_weight_set(const WeightSet& set, const std::string& path) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    if (!out) throw ConfigError(SourceLoc{path, 0, 0}, "cannot write weight set");
    char buf[64];
    out << "# skinaid learned proximity weights (paper eq. 4); rows: virtual sensors, columns: "
           "proximity sensors\n";
    out << "format: skinaid-weights\nversion: " << set.version << "\n";
    out << "scenario: " << yaml_quote(set.scenario) << "\nlayout: " << yaml_quote(set.layout)
        << "\nlayout_hash: " << yaml_quote(set.layout_hash) << "\nrobot: " << yaml_quote(set.robot)
        << "\ndate: " << yaml_quote(set.date) << "\nproduced_by: " << yaml_quote(set.produced_by)
        << "\n";
    std::snprintf(buf, sizeof buf, "%.17g", set.learning.gamma);
    out << "learning: {gamma: " << buf;
    std::snprintf(buf, sizeof buf, "%.17g", set.learning.eta);
    out << ", eta: " << buf;
    std::snprintf(buf, sizeof buf, "%.17g", set.learning.epsilon);
    out << ", epsilon: " << buf;
    std::snprintf(buf, sizeof buf, "%.17g", set.learning.reference_dt);
    out << ", reference_dt: " << buf;
    if (std::isfinite(set.learning.w_max)) {
      std::snprintf(buf, sizeof buf, "%.17g", set.learning.w_max);
      out << ", w_max: " << buf;
    }
    out << "}\nlinks:\n";
    for (const LinkWeights& lw : set.links) {
      out << "  - link: " << yaml_quote(lw.link) << "\n    virtual: " << list(lw.virtual_ids)
          << "\n    proximity: " << list(lw.proximity_ids) << "\n    weights:";
      bool any = false;
      for (Eigen::Index j = 0; j < lw.w.cols(); ++j) {
        for (Eigen::Index k = 0; k < lw.w.rows(); ++k) {
          if (lw.w(k, j) == 0.0) continue;
          std::snprintf(buf, sizeof buf, "%.17g", lw.w(k, j));
          out << "\n      - [" << k << ", " << j << ", " << buf << "]";
          any = true;
        }
      }
      out << (any ? "\n" : " []\n");
    }
    out.flush();
    if (!out) throw ConfigError(SourceLoc{path, 0, 0}, "write failed");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw ConfigError(SourceLoc{path, 0, 0}, "cannot replace weight set: " + ec.message());
}

WeightSet load_weight_set(const std::string& path) {
  const YAML::Node root = load_yaml_file(path);
  Diagnostics d;
  YamlReader r(path, d);
  const std::string what = path + ": invalid weight set";
  if (!r.expect_map(root, "weight set")) d.throw_if_any(what);
  r.reject_unknown_keys(root, "weight set",
                        {"format", "version", "scenario", "layout", "layout_hash", "robot", "date",
                         "produced_by", "learning", "links"});
  WeightSet s;
  std::string format;
  if (r.read(root, "format", "weight set", format) && format != "skinaid-weights") {
    r.error(root["format"], "weight set", "format must be 'skinaid-weights', got '" + format + "'");
  }
  if (r.read(root, "version", "weight set", s.version) && s.version != kWeightFormatVersion) {
    r.error(root["version"], "weight set",
            "version " + std::to_string(s.version) +
                " is not supported (this build reads version " +
                std::to_string(kWeightFormatVersion) + ")");
  }
  d.throw_if_any(what);
  r.read(root, "scenario", "weight set", s.scenario);
  r.read(root, "layout", "weight set", s.layout);
  r.read(root, "layout_hash", "weight set", s.layout_hash);
  r.read_optional(root, "robot", "weight set", s.robot);
  r.read_optional(root, "date", "weight set", s.date);
  r.read_optional(root, "produced_by", "weight set", s.produced_by);
  if (const YAML::Node l = root["learning"]; l && r.expect_map(l, "learning")) {
    r.read_optional(l, "gamma", "learning", s.learning.gamma);
    r.read_optional(l, "eta", "learning", s.learning.eta);
    r.read_optional(l, "epsilon", "learning", s.learning.epsilon);
    r.read_optional(l, "reference_dt", "learning", s.learning.reference_dt);
    if (r.read_optional(l, "w_max", "learning", s.learning.w_max) && !(s.learning.w_max > 0.0)) {
      r.error(l["w_max"], "learning", "w_max must be > 0, got " + num(s.learning.w_max));
    }
  }
  const YAML::Node links = root["links"];
  if (!links) {
    r.error(root, "weight set", "missing required key 'links'");
  } else if (r.expect_sequence(links, "links")) {
    for (const YAML::Node& ln : links) {
      LinkWeights lw;
      if (!r.expect_map(ln, "links entry")) continue;
      r.reject_unknown_keys(ln, "links entry", {"link", "virtual", "proximity", "weights"});
      r.read(ln, "link", "links entry", lw.link);
      const std::string ctx = "link '" + lw.link + "'";
      for (const char* key : {"virtual", "proximity"}) {
        const YAML::Node ids = ln[key];
        auto& dst = std::string(key) == "virtual" ? lw.virtual_ids : lw.proximity_ids;
        if (!ids) {
          r.error(ln, ctx, std::string("missing required key '") + key + "'");
        } else if (r.expect_sequence(ids, ctx + " " + key)) {
          for (const YAML::Node& id : ids) dst.push_back(id.as<std::string>(""));
        }
      }
      lw.w = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(lw.virtual_ids.size()),
                                   static_cast<Eigen::Index>(lw.proximity_ids.size()));
      const YAML::Node ws = ln["weights"];
      if (ws && r.expect_sequence(ws, ctx + " weights")) {
        for (const YAML::Node& e : ws) {
          if (!e.IsSequence() || e.size() != 3) {
            r.error(e, ctx, "weight entries must be [row, column, value]");
            continue;
          }
          double kk = 0, jj = 0, v = 0;
          if (!r.to_double(e[0], ctx, "row", kk) || !r.to_double(e[1], ctx, "column", jj) ||
              !r.to_double(e[2], ctx, "weight", v)) {
            continue;
          }
          if (kk < 0 || kk >= static_cast<double>(lw.w.rows()) || jj < 0 ||
              jj >= static_cast<double>(lw.w.cols()) || kk != std::floor(kk) ||
              jj != std::floor(jj)) {
            r.error(e, ctx,
                    "entry [" + std::to_string(kk) + ", " + std::to_string(jj) +
                        "] is outside the " + std::to_string(lw.w.rows()) + " x " +
                        std::to_string(lw.w.cols()) + " weight matrix");
            continue;
          }
          if (v < 0.0) {
            r.error(e[2], ctx, "weights must be >= 0, got " + std::to_string(v));
            continue;
          }
          if (!within_weight_cap(v, s.learning.w_max)) {
            r.error(e[2], ctx,
                    "weight [" + std::to_string(static_cast<int>(kk)) + ", " +
                        std::to_string(static_cast<int>(jj)) + "] = " + num(v) +
                        " exceeds the file's own learning.w_max = " + num(s.learning.w_max));
            continue;
          }
          lw.w(static_cast<Eigen::Index>(kk), static_cast<Eigen::Index>(jj)) = v;
          lw.origins.push_back(WeightOrigin{static_cast<int>(kk), static_cast<int>(jj), r.loc(e)});
        }
      }
      s.links.push_back(std::move(lw));
    }
  }
  d.throw_if_any(what);
  return s;
}

WeightSet load_weight_set(const std::string& path, double w_max) {
  WeightSet s = load_weight_set(path);
  check_weights(s, w_max).throw_if_any(path + ": invalid weight set");
  return s;
}

void WeightStore::put(const WeightSet& set) {
  sets_[set.scenario] = set;
}

bool WeightStore::has(const std::string& scenario) const {
  return sets_.count(scenario) > 0;
}

const WeightSet& WeightStore::get(const std::string& scenario) const {
  const auto it = sets_.find(scenario);
  if (it == sets_.end()) {
    std::string names;
    for (const auto& kv : sets_) names += (names.empty() ? "" : ", ") + kv.first;
    throw ConfigError(SourceLoc{}, "no weight set for scenario '" + scenario +
                                       "' (have: " + (names.empty() ? "none" : names) + ")");
  }
  return it->second;
}

std::vector<std::string> WeightStore::scenarios() const {
  std::vector<std::string> out;
  for (const auto& kv : sets_) out.push_back(kv.first);
  return out;
}

void WeightStore::save_dir(const std::string& dir) const {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw ConfigError(SourceLoc{dir, 0, 0}, "cannot create directory: " + ec.message());
  for (const auto& kv : sets_) {
    save_weight_set(kv.second,
                    (std::filesystem::path(dir) / (kv.first + ".weights.yaml")).string());
  }
}

WeightStore WeightStore::load_dir(const std::string& dir, double w_max) {
  WeightStore store;
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) {
    throw ConfigError(SourceLoc{dir, 0, 0}, "not a directory");
  }
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    const std::string suffix = ".weights.yaml";
    if (name.size() > suffix.size() &&
        name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0) {
      files.push_back(e.path().string());
    }
  }
  std::sort(files.begin(), files.end());
  for (const auto& f : files) store.put(load_weight_set(f, w_max));
  return store;
}

}  // namespace skinaid::aid
