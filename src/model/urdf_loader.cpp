#include "skinaid/model/urdf_loader.hpp"

#include <console_bridge/console.h>
#include <tinyxml.h>
#include <urdf_parser/urdf_parser.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <mutex>
#include <set>
#include <sstream>

#include "skinaid/core/diagnostics.hpp"

namespace skinaid::model {

namespace {

// Captures urdfdom's console_bridge messages for the duration of one parse.
class CaptureHandler : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN) {
      if (!text_.empty()) text_ += "; ";
      text_ += text;
    }
  }
  const std::string& text() const { return text_; }

 private:
  std::string text_;
};

std::mutex& parse_mutex() {
  static std::mutex m;
  return m;
}

struct XmlIndex {
  std::map<std::string, int> link_line;
  std::map<std::string, int> joint_line;
};

// Structural checks with line numbers, before urdfdom (whose messages carry none).
// TinyXML 2.6 skips whole UTF-8 sequences by their lead byte, so a truncated sequence at the end
// (or before a NUL) makes it read past the buffer: the text must be valid UTF-8 without NUL
// bytes before TinyXML (or urdfdom, which uses it) sees it.
void check_utf8(const std::string& xml, const std::string& label) {
  int line = 1, col = 1;
  for (std::size_t i = 0; i < xml.size();) {
    const auto b = static_cast<unsigned char>(xml[i]);
    int more = -1;
    if (b == 0)
      more = -1;
    else if (b < 0x80)
      more = 0;
    else if (b >= 0xC2 && b <= 0xDF)
      more = 1;
    else if (b >= 0xE0 && b <= 0xEF)
      more = 2;
    else if (b >= 0xF0 && b <= 0xF4)
      more = 3;
    bool ok = more >= 0 && i + static_cast<std::size_t>(more) < xml.size();
    for (int k = 1; ok && k <= more; ++k) {
      const auto c = static_cast<unsigned char>(xml[i + static_cast<std::size_t>(k)]);
      ok = c >= 0x80 && c <= 0xBF;
    }
    if (!ok)
      throw ConfigError(SourceLoc{label, line, col},
                        b == 0 ? "malformed XML: a NUL byte" : "malformed XML: not valid UTF-8");
    if (b == '\n') {
      ++line;
      col = 1;
    } else {
      ++col;
    }
    i += static_cast<std::size_t>(more) + 1;
  }
}

XmlIndex check_xml(const std::string& xml, const std::string& label) {
  check_utf8(xml, label);
  TiXmlDocument doc;
  doc.Parse(xml.c_str(), nullptr, TIXML_ENCODING_UTF8);
  if (doc.Error()) {
    throw ConfigError(SourceLoc{label, doc.ErrorRow(), doc.ErrorCol()},
                      std::string("malformed XML: ") + doc.ErrorDesc());
  }
  const TiXmlElement* robot = doc.FirstChildElement("robot");
  if (robot == nullptr) {
    throw ConfigError(SourceLoc{label, 1, 0}, "not a URDF: no <robot> root element");
  }
  Diagnostics d;
  XmlIndex idx;
  for (const TiXmlElement* e = robot->FirstChildElement("link"); e;
       e = e->NextSiblingElement("link")) {
    const char* name = e->Attribute("name");
    if (name == nullptr || *name == '\0') {
      d.add(SourceLoc{label, e->Row(), e->Column()}, "<link> without a name attribute");
      continue;
    }
    if (!idx.link_line.emplace(name, e->Row()).second) {
      d.add(SourceLoc{label, e->Row(), e->Column()}, std::string("link '") + name +
                                                         "' is declared twice (first on line " +
                                                         std::to_string(idx.link_line[name]) + ")");
    }
  }
  std::map<std::string, std::pair<std::string, int>> parent_of;  // child -> (joint, line)
  std::map<std::string, std::string> parent_link;
  for (const TiXmlElement* e = robot->FirstChildElement("joint"); e;
       e = e->NextSiblingElement("joint")) {
    const SourceLoc at{label, e->Row(), e->Column()};
    const char* name = e->Attribute("name");
    const std::string jname = name ? name : "";
    if (jname.empty()) {
      d.add(at, "<joint> without a name attribute");
      continue;
    }
    idx.joint_line.emplace(jname, e->Row());
    const TiXmlElement* p = e->FirstChildElement("parent");
    const TiXmlElement* c = e->FirstChildElement("child");
    const char* pl = p ? p->Attribute("link") : nullptr;
    const char* cl = c ? c->Attribute("link") : nullptr;
    if (!pl || !cl) {
      d.add(at, "joint '" + jname + "': needs <parent link=...> and <child link=...>");
      continue;
    }
    for (const char* l : {pl, cl}) {
      if (idx.link_line.count(l) == 0) {
        d.add(at, "joint '" + jname + "': unknown link '" + std::string(l) + "'");
      }
    }
    if (std::string(pl) == cl) {
      d.add(at, "joint '" + jname + "': link '" + std::string(pl) + "' is its own parent (loop)");
    }
    auto [it, inserted] = parent_of.emplace(cl, std::make_pair(jname, e->Row()));
    if (!inserted) {
      d.add(at, "link '" + std::string(cl) + "' has a second parent joint '" + jname +
                    "' (first: '" + it->second.first + "' on line " +
                    std::to_string(it->second.second) +
                    "): a URDF must be a tree, loops are not allowed");
    } else {
      parent_link[cl] = pl;
    }
  }
  if (d.empty()) {
    // Cycles: follow parents from each link; a path longer than the link count loops.
    for (const auto& [link, line] : idx.link_line) {
      std::string cur = link;
      std::size_t steps = 0;
      while (parent_link.count(cur) && steps <= idx.link_line.size()) {
        cur = parent_link[cur];
        ++steps;
      }
      if (steps > idx.link_line.size()) {
        d.add(SourceLoc{label, line, 0},
              "link '" + link + "' lies on a loop of joints: a URDF must be a tree");
        break;
      }
    }
  }
  d.throw_if_any(label + ": invalid URDF");
  return idx;
}

Eigen::Isometry3d to_iso(const urdf::Pose& p) {
  double x, y, z, w;
  p.rotation.getQuaternion(x, y, z, w);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Quaterniond(w, x, y, z).normalized().toRotationMatrix();
  T.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
  return T;
}

void add_geometry(const urdf::Link& link, const Eigen::Isometry3d& lMo, const SourceLoc& at,
                  std::vector<Geometry>& out, Diagnostics& d) {
  for (const auto& col : link.collision_array) {
    if (!col || !col->geometry) continue;
    Geometry g;
    g.origin_link = link.name;
    g.name = col->name;
    g.lMg = lMo * to_iso(col->origin);
    const std::string ctx = "link '" + link.name + "' collision '" + col->name + "'";
    switch (col->geometry->type) {
      case urdf::Geometry::BOX: {
        const auto& b = static_cast<const urdf::Box&>(*col->geometry);
        g.kind = Geometry::Kind::kBox;
        g.size = Eigen::Vector3d(b.dim.x, b.dim.y, b.dim.z);
        if (!(g.size.minCoeff() > 0.0)) d.add(at, ctx + ": box size must be > 0 in x, y and z");
        break;
      }
      case urdf::Geometry::CYLINDER: {
        const auto& c = static_cast<const urdf::Cylinder&>(*col->geometry);
        const bool capsule = col->name.rfind("capsule", 0) == 0;
        g.kind = capsule ? Geometry::Kind::kCapsule : Geometry::Kind::kCylinder;
        g.radius = c.radius;
        g.length = c.length;
        if (!(g.radius > 0.0) || !(g.length > 0.0)) {
          d.add(at, ctx + ": cylinder radius and length must be > 0");
        }
        break;
      }
      case urdf::Geometry::SPHERE: {
        const auto& s = static_cast<const urdf::Sphere&>(*col->geometry);
        g.kind = Geometry::Kind::kSphere;
        g.radius = s.radius;
        if (!(g.radius > 0.0)) d.add(at, ctx + ": sphere radius must be > 0");
        break;
      }
      default:
        d.add(at, ctx +
                      ": meshes are not supported (the skin needs box, cylinder, sphere or "
                      "capsule primitives)");
        continue;
    }
    out.push_back(g);
  }
}

}  // namespace

Model load_urdf_string(const std::string& xml, const std::string& label, const ChainSpec& spec) {
  const XmlIndex idx = check_xml(xml, label);
  auto line_of_link = [&](const std::string& n) {
    auto it = idx.link_line.find(n);
    return SourceLoc{label, it == idx.link_line.end() ? 0 : it->second, 0};
  };
  auto line_of_joint = [&](const std::string& n) {
    auto it = idx.joint_line.find(n);
    return SourceLoc{label, it == idx.joint_line.end() ? 0 : it->second, 0};
  };

  urdf::ModelInterfaceSharedPtr urdf;
  std::string parser_text;
  {
    std::lock_guard<std::mutex> lock(parse_mutex());
    CaptureHandler capture;
    console_bridge::useOutputHandler(&capture);
    try {
      urdf = urdf::parseURDF(xml);
    } catch (const std::exception& e) {
      parser_text = e.what();
    }
    console_bridge::restorePreviousOutputHandler();
    if (parser_text.empty()) parser_text = capture.text();
  }
  if (!urdf) {
    throw ConfigError(SourceLoc{label, 0, 0},
                      "urdfdom rejected the model: " +
                          (parser_text.empty() ? std::string("no reason given") : parser_text));
  }

  Diagnostics d;
  std::string all_links;
  for (const auto& kv : urdf->links_) all_links += (all_links.empty() ? "" : ", ") + kv.first;
  const std::string base = spec.base_link.empty() ? urdf->getRoot()->name : spec.base_link;
  urdf::LinkConstSharedPtr base_link = urdf->getLink(base);
  if (!base_link) {
    throw ConfigError(SourceLoc{label, 0, 0},
                      "base link '" + base + "' does not exist (links: " + all_links + ")");
  }
  std::string tip = spec.tip_link;
  if (tip.empty()) {
    urdf::LinkConstSharedPtr cur = base_link;
    while (!cur->child_links.empty()) {
      if (cur->child_links.size() > 1) {
        std::string kids;
        for (const auto& c : cur->child_links) kids += (kids.empty() ? "" : ", ") + c->name;
        throw ConfigError(line_of_link(cur->name), "the chain branches at link '" + cur->name +
                                                       "' (children: " + kids +
                                                       "); name the tip link explicitly (--tip)");
      }
      cur = cur->child_links.front();
    }
    tip = cur->name;
  }
  urdf::LinkConstSharedPtr tip_link = urdf->getLink(tip);
  if (!tip_link) {
    throw ConfigError(SourceLoc{label, 0, 0},
                      "tip link '" + tip + "' does not exist (links: " + all_links + ")");
  }
  // Path tip -> base through parents.
  std::vector<urdf::LinkConstSharedPtr> path;
  for (urdf::LinkConstSharedPtr cur = tip_link; cur; cur = cur->getParent()) {
    path.push_back(cur);
    if (cur->name == base) break;
  }
  if (path.back()->name != base) {
    throw ConfigError(line_of_link(tip),
                      "tip link '" + tip + "' is not below base link '" + base + "'");
  }
  std::reverse(path.begin(), path.end());
  std::set<std::string> on_chain;
  for (const auto& l : path) on_chain.insert(l->name);

  std::vector<Link> links;
  std::vector<Joint> joints;
  std::vector<std::string> notes;
  for (std::size_t i = 0; i < path.size(); ++i) {
    const urdf::Link& ul = *path[i];
    Link link;
    link.name = ul.name;
    add_geometry(ul, Eigen::Isometry3d::Identity(), line_of_link(ul.name), link.geometry, d);
    // Merge rigidly attached off-chain subtrees (fingers, covers, tool frames).
    std::function<void(const urdf::Link&, const Eigen::Isometry3d&)> merge =
        [&](const urdf::Link& parent, const Eigen::Isometry3d& lMp) {
          for (const auto& cj : parent.child_joints) {
            if (on_chain.count(cj->child_link_name)) continue;
            urdf::LinkConstSharedPtr child = urdf->getLink(cj->child_link_name);
            if (!child) continue;
            if (cj->type != urdf::Joint::FIXED) {
              notes.push_back("off-chain joint '" + cj->name + "' frozen at 0; link '" +
                              child->name + "' merged into '" + ul.name + "'");
            }
            const Eigen::Isometry3d lMc = lMp * to_iso(cj->parent_to_joint_origin_transform);
            link.merged_links.push_back(child->name);
            add_geometry(*child, lMc, line_of_link(child->name), link.geometry, d);
            merge(*child, lMc);
          }
        };
    merge(ul, Eigen::Isometry3d::Identity());
    links.push_back(std::move(link));

    if (i + 1 < path.size()) {
      const urdf::Joint& uj = *path[i + 1]->parent_joint;
      const SourceLoc at = line_of_joint(uj.name);
      Joint j;
      j.name = uj.name;
      j.pMj = to_iso(uj.parent_to_joint_origin_transform);
      j.axis = Eigen::Vector3d(uj.axis.x, uj.axis.y, uj.axis.z);
      switch (uj.type) {
        case urdf::Joint::FIXED:
          j.type = JointType::kFixed;
          break;
        case urdf::Joint::REVOLUTE:
          j.type = JointType::kRevolute;
          break;
        case urdf::Joint::CONTINUOUS:
          j.type = JointType::kContinuous;
          break;
        case urdf::Joint::PRISMATIC:
          j.type = JointType::kPrismatic;
          break;
        default:
          d.add(at, "joint '" + uj.name +
                        "': only revolute, continuous, prismatic and fixed joints are supported");
          break;
      }
      if (j.type != JointType::kFixed) {
        if (!(j.axis.norm() > 1e-9)) d.add(at, "joint '" + uj.name + "': axis must be non-zero");
        j.velocity = std::numeric_limits<double>::infinity();
        if (uj.limits) {
          j.lower = uj.limits->lower;
          j.upper = uj.limits->upper;
          if (uj.limits->velocity > 0.0) j.velocity = uj.limits->velocity;
          if (uj.limits->velocity < 0.0) {
            d.add(at, "joint '" + uj.name + "': velocity limit must be >= 0, got " +
                          std::to_string(uj.limits->velocity));
          }
          j.effort = uj.limits->effort;
        } else if (j.type != JointType::kContinuous) {
          d.add(at, "joint '" + uj.name + "': <limit> with lower and upper is required");
        }
        if (j.type != JointType::kContinuous && !(j.lower <= j.upper)) {
          d.add(at, "joint '" + uj.name + "': lower limit " + std::to_string(j.lower) +
                        " exceeds upper limit " + std::to_string(j.upper));
        }
      }
      joints.push_back(j);
    }
  }
  d.throw_if_any(label + ": cannot build the chain '" + base + "' -> '" + tip + "'");
  return Model(urdf->getName(), std::move(links), std::move(joints), std::move(notes));
}

Model load_urdf_file(const std::string& path, const ChainSpec& spec) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec))
    throw ConfigError(SourceLoc{path, 0, 0}, "file not found");
  std::ifstream in(path);
  if (!in) throw ConfigError(SourceLoc{path, 0, 0}, "cannot open file for reading");
  std::stringstream ss;
  ss << in.rdbuf();
  return load_urdf_string(ss.str(), path, spec);
}

}  // namespace skinaid::model
