// Station configuration files (include/skinaid/net/station_config.hpp).
#include "skinaid/net/station_config.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <system_error>
#include <utility>

#include "skinaid/core/yaml.hpp"
#include "skinaid/hw/serial_port.hpp"
#include "skinaid/net/security.hpp"
#include "skinaid/net/topics.hpp"

namespace skinaid::net {

namespace {

void read_dds(YamlReader& r, const YAML::Node& root, DdsParams& out) {
  const YAML::Node d = root["dds"];
  if (!d) {
    r.error(root, "dds", "section 'dds' is required (domain, config)");
    return;
  }
  if (!r.expect_map(d, "dds")) return;
  out.loc = r.loc(d);
  r.reject_unknown_keys(d, "dds", {"domain", "config", "partition"});
  if (r.read(d, "domain", "dds", out.domain) && (out.domain < 0 || out.domain > 230))
    r.error(d["domain"], "dds", "domain must be 0..230, got " + std::to_string(out.domain));
  if (r.read_optional(d, "config", "dds", out.config) && !out.config.empty())
    out.config = resolve_relative(r.file(), out.config);
  r.read_optional(d, "partition", "dds", out.partition);
  const YAML::Node s = root["security"];
  if (s) {
    if (!r.expect_map(s, "security")) return;
    r.reject_unknown_keys(s, "security", {"enabled", "dir", "insecure"});
    r.read_optional(s, "enabled", "security", out.security);
    r.read_optional(s, "insecure", "security", out.insecure);
    if (out.security && out.insecure)
      r.error(s["insecure"], "security",
              "insecure: true contradicts enabled: true (insecure allows running without DDS "
              "Security beyond loopback; drop one of them)");
    if (r.read_optional(s, "dir", "security", out.security_dir) && !out.security_dir.empty())
      out.security_dir = resolve_relative(r.file(), out.security_dir);
    if (out.security && out.security_dir.empty())
      r.error(s, "security",
              "enabled security needs 'dir' (a keystore from skinaid security init)");
  }
}

void check_rate(YamlReader& r, const YAML::Node& map, const char* key, double v, double lo,
                double hi) {
  if (!map[key]) return;
  if (!std::isfinite(v) || v < lo || v > hi)
    r.error(map[key], key,
            std::string(key) + " must be in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                "], got " + std::to_string(v));
}

std::string path_key(YamlReader& r, const YAML::Node& map, const char* key, bool required) {
  std::string v;
  if (required) {
    if (!r.read(map, key, key, v)) return v;
  } else if (!r.read_optional(map, key, key, v) || v.empty()) {
    return v;
  }
  return resolve_relative(r.file(), v);
}

void read_skin(YamlReader& r, const YAML::Node& root, SkinBackendParams& out) {
  const YAML::Node n = root["skin"];
  if (!n) return;
  out.loc = r.loc(n);
  if (n.IsScalar()) {
    r.read_optional(root, "skin", "skin", out.source);
  } else {
    if (!r.expect_map(n, "skin")) return;
    r.reject_unknown_keys(
        n, "skin",
        {"source", "serial", "baud", "map", "i2c", "reinit", "emulator_rate", "emulator_seed"});
    r.read(n, "source", "skin", out.source);
    r.read_optional(n, "serial", "skin", out.serial);
    if (r.read_optional(n, "baud", "skin", out.baud) && !hw::is_supported_baud(out.baud))
      r.error(n["baud"], "skin",
              "baud " + std::to_string(out.baud) +
                  " is not a standard termios rate (e.g. 115200, 460800, 921600)");
    out.map = path_key(r, n, "map", false);
    r.read_optional(n, "i2c", "skin", out.i2c);
    std::string reinit = "enable_toggle";
    if (r.read_optional(n, "reinit", "skin", reinit)) {
      if (reinit == "enable_toggle")
        out.reinit_on_enable = true;
      else if (reinit == "never")
        out.reinit_on_enable = false;
      else
        r.error(n["reinit"], "skin",
                "reinit must be 'enable_toggle' or 'never', got '" + reinit + "'");
    }
    r.read_optional(n, "emulator_rate", "skin", out.emulator_rate);
    check_rate(r, n, "emulator_rate", out.emulator_rate, 1.0, 1000.0);
    int seed = 1;
    if (r.read_optional(n, "emulator_seed", "skin", seed))
      out.emulator_seed = static_cast<std::uint64_t>(seed);
  }
  const std::string& s = out.source;
  if (s != "simulated" && s != "boards" && s != "emulated-boards" && s != "si1143" &&
      s != "si1143-emulated") {
    r.error(n, "skin",
            "skin source must be simulated, boards, emulated-boards, si1143 or si1143-emulated, "
            "got '" +
                s + "'");
    return;
  }
  if (s == "simulated") return;
  if (out.map.empty())
    r.error(n, "skin",
            "skin source '" + s +
                "' needs 'map' (a hardware-skin file, e.g. ../hw/asibot5-exp2-boards.yaml or "
                "../hw/viper850-si1143.yaml)");
  if (s == "boards" && out.serial.empty())
    r.error(n, "skin", "skin source 'boards' needs 'serial' (e.g. /dev/ttyUSB0 or a pty)");
  if (s == "si1143" && out.i2c.empty())
    r.error(n, "skin", "skin source 'si1143' needs 'i2c' (the adapter, e.g. /dev/i2c-1)");
}

void read_depth(YamlReader& r, const YAML::Node& root, DepthBackendParams& out) {
  const YAML::Node n = root["depth"];
  if (!n) return;
  out.loc = r.loc(n);
  if (n.IsScalar()) {
    r.read_optional(root, "depth", "depth", out.source);
  } else {
    if (!r.expect_map(n, "depth")) return;
    r.reject_unknown_keys(n, "depth",
                          {"source", "camera", "scene_camera", "fov_deg", "rate", "decimate",
                           "resolution", "leaf", "padding", "noise", "publish_rate", "max_points",
                           "jpeg_quality", "device", "fakenect", "max_age", "required"});
    r.read(n, "source", "depth", out.source);
    out.camera = path_key(r, n, "camera", false);
    r.read_optional(n, "scene_camera", "depth", out.scene_camera);
    r.read_optional(n, "fov_deg", "depth", out.fov_deg);
    r.read_optional(n, "rate", "depth", out.rate);
    r.read_optional(n, "decimate", "depth", out.decimate);
    r.read_optional(n, "resolution", "depth", out.resolution);
    r.read_optional(n, "leaf", "depth", out.leaf);
    r.read_optional(n, "padding", "depth", out.padding);
    r.read_optional(n, "noise", "depth", out.noise);
    r.read_optional(n, "publish_rate", "depth", out.publish_rate);
    r.read_optional(n, "max_points", "depth", out.max_points);
    r.read_optional(n, "jpeg_quality", "depth", out.jpeg_quality);
    r.read_optional(n, "device", "depth", out.device);
    out.fakenect = path_key(r, n, "fakenect", false);
    r.read_optional(n, "max_age", "depth", out.max_age);
    r.read_optional(n, "required", "depth", out.required);
    check_rate(r, n, "max_age", out.max_age, 0.01, 10.0);
    check_rate(r, n, "fov_deg", out.fov_deg, 1.0, 179.0);
    check_rate(r, n, "rate", out.rate, 0.0, 100.0);
    check_rate(r, n, "publish_rate", out.publish_rate, 0.0, 30.0);
    check_rate(r, n, "resolution", out.resolution, 1e-3, 1.0);
    check_rate(r, n, "leaf", out.leaf, 1e-3, 1.0);
    check_rate(r, n, "padding", out.padding, 0.0, 1.0);
    if (n["decimate"] && (out.decimate < 1 || out.decimate > 64))
      r.error(n["decimate"], "depth",
              "decimate must be 1..64, got " + std::to_string(out.decimate));
    if (n["max_points"] && (out.max_points < 1 || out.max_points > 10000000))
      r.error(n["max_points"], "depth",
              "max_points must be 1..10000000, got " + std::to_string(out.max_points));
    if (n["jpeg_quality"] && (out.jpeg_quality < 1 || out.jpeg_quality > 100))
      r.error(n["jpeg_quality"], "depth",
              "jpeg_quality must be 1..100, got " + std::to_string(out.jpeg_quality));
  }
  if (out.source == "none") return;
  if (out.source == "fakenect") {
    r.error(n, "depth",
            "depth source 'fakenect' does not exist: use source: kinect with fakenect: DIR (a "
            "fakenect recording, replayed through libfreenect)");
    return;
  }
  if (out.source != "simulated" && out.source != "kinect") {
    r.error(n, "depth", "depth source must be none, simulated or kinect, got '" + out.source + "'");
    return;
  }
  if (out.camera.empty())
    r.error(n, "depth",
            "depth source '" + out.source + "' needs 'camera' (e.g. ../cameras/kinect-v1.yaml)");
  if (out.source == "simulated") {
    if (n.IsMap() && (n["device"] || n["fakenect"] || n["max_age"] || n["required"]))
      r.error(n, "depth",
              "'device', 'fakenect', 'max_age' and 'required' are keys of depth source 'kinect' "
              "only");
    return;
  }
  if (out.device < 0)
    r.error(n["device"], "depth", "device must be >= 0, got " + std::to_string(out.device));
  if (!out.fakenect.empty()) {
    std::error_code ec;
    if (!std::filesystem::is_directory(out.fakenect, ec))
      r.error(n["fakenect"], "depth",
              "fakenect recording directory " + out.fakenect +
                  " does not exist (record one with libfreenect's recorder or "
                  "hw::FakenectRecorder)");
    else if (!std::filesystem::is_regular_file(out.fakenect + "/INDEX.txt", ec))
      r.error(n["fakenect"], "depth",
              "fakenect recording directory " + out.fakenect +
                  " has no INDEX.txt (not a fakenect recording)");
  }
}

// ---- Cyclone XML, just enough to see where it lets the station talk ----------------------------

// `xml` with every comment blanked (newlines kept: offsets still give lines) and lower-cased
// (Cyclone matches element names and keywords without regard to case).
std::string scannable(const std::string& xml) {
  std::string x = xml;
  for (std::size_t p = 0; (p = x.find("<!--", p)) != std::string::npos;) {
    const std::size_t e = x.find("-->", p + 4);
    const std::size_t end = e == std::string::npos ? x.size() : e + 3;
    for (std::size_t i = p; i < end; ++i)
      if (x[i] != '\n') x[i] = ' ';
    p = end;
  }
  std::transform(x.begin(), x.end(), x.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return x;
}

int line_at(const std::string& x, std::size_t pos) {
  return 1 + static_cast<int>(std::count(x.begin(), x.begin() + static_cast<long>(pos), '\n'));
}

std::string trim(const std::string& t) {
  const std::size_t b = t.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return "";
  return t.substr(b, t.find_last_not_of(" \t\r\n") - b + 1);
}

// One element <name ...> of x in [from, to): its start tag and, unless self-closing, its text.
struct XmlElement {
  std::size_t pos = 0;
  std::string tag;   // "<name a="v" ...>"
  std::string text;  // up to </name> ("" when self-closing)
};

std::vector<XmlElement> xml_elements(const std::string& x, const std::string& name,
                                     std::size_t from, std::size_t to) {
  std::vector<XmlElement> out;
  const std::string open = "<" + name;
  for (std::size_t p = x.find(open, from); p != std::string::npos && p < to;
       p = x.find(open, p + 1)) {
    const std::size_t after = p + open.size();
    if (after >= x.size()) break;
    const char c = x[after];
    if (!(c == '>' || c == '/' || std::isspace(static_cast<unsigned char>(c)))) continue;
    const std::size_t gt = x.find('>', after);
    if (gt == std::string::npos) break;
    XmlElement e;
    e.pos = p;
    e.tag = x.substr(p, gt - p + 1);
    if (x[gt - 1] != '/') {
      const std::size_t close = x.find("</" + name, gt);
      if (close != std::string::npos) e.text = trim(x.substr(gt + 1, close - gt - 1));
    }
    out.push_back(e);
  }
  return out;
}

// The value of attribute `a` in a start tag ("" when absent).
std::string xml_attribute(const std::string& tag, const std::string& a) {
  for (std::size_t p = tag.find(a); p != std::string::npos; p = tag.find(a, p + 1)) {
    if (p == 0 || !std::isspace(static_cast<unsigned char>(tag[p - 1]))) continue;
    std::size_t q = p + a.size();
    while (q < tag.size() && std::isspace(static_cast<unsigned char>(tag[q]))) ++q;
    if (q >= tag.size() || tag[q] != '=') continue;
    ++q;
    while (q < tag.size() && std::isspace(static_cast<unsigned char>(tag[q]))) ++q;
    if (q >= tag.size() || (tag[q] != '"' && tag[q] != '\'')) continue;
    const std::size_t end = tag.find(tag[q], q + 1);
    if (end == std::string::npos) return "";
    return trim(tag.substr(q + 1, end - q - 1));
  }
  return "";
}

// 127.x.x.x, ::1 or localhost, with an optional port (127.0.0.1:7400, [::1]:7400).
bool loopback_address(std::string a) {
  if (!a.empty() && a.front() == '[') {
    const std::size_t e = a.find(']');
    a = a.substr(1, e == std::string::npos ? std::string::npos : e - 1);
  } else if (std::count(a.begin(), a.end(), ':') == 1) {
    a = a.substr(0, a.find(':'));
  }
  return a == "localhost" || a == "::1" || a.rfind("127.", 0) == 0;
}

// The robot station's Cyclone configuration: the file of dds.config, else CYCLONEDDS_URI (a
// file:// URI, a path or inline XML), else Cyclone's defaults. Security off on a network beyond
// loopback is refused unless security.insecure is true.
void check_network_security(YamlReader& r, const YAML::Node& root, DdsParams& d) {
  const YAML::Node dds = root["dds"];
  if (!dds || !dds.IsMap()) return;
  const YAML::Node at = dds["config"] ? dds["config"] : dds;
  std::string xml, file = d.config;
  try {
    if (!d.config.empty()) {
      xml = load_cyclone_config(d.config);
    } else if (const char* uri = std::getenv("CYCLONEDDS_URI"); uri != nullptr && *uri != '\0') {
      const std::string u = trim(uri);
      if (!u.empty() && u.front() == '<') {
        xml = u;
        file = "CYCLONEDDS_URI";
      } else if (!u.empty()) {
        file = u.rfind("file://", 0) == 0 ? u.substr(7) : u;
        xml = load_cyclone_config(file);
      }
    }
  } catch (const ConfigError& e) {
    r.error(at, "dds", std::string("cannot read the Cyclone configuration: ") + e.what());
    return;
  }
  const NetworkReach reach = cyclone_network_reach(xml, file);
  if (reach.loopback()) return;
  d.non_loopback = reach.reason + (file.empty() ? "" : " (" + reach.loc.to_string() + ")");
  if (d.security || d.insecure) return;
  r.error(at, "dds",
          "DDS Security is off, but the Cyclone configuration reaches beyond loopback: " +
              d.non_loopback +
              ". Enable security (security: {enabled: true, dir: KEYSTORE}, the keystore from "
              "`skinaid security init KEYSTORE --domain N`), or set security: {insecure: true} "
              "to run unauthenticated and unencrypted on purpose");
}

}  // namespace

NetworkReach cyclone_network_reach(const std::string& xml, const std::string& file) {
  NetworkReach out;
  out.loc = SourceLoc{file, 0, 0};
  const std::string x = scannable(xml);
  const auto fail = [&](std::size_t pos, const std::string& why) {
    out.reason = why;
    out.loc = SourceLoc{file, line_at(x, pos), 0};
    return out;
  };
  if (trim(x).empty()) {
    out.reason = "no Cyclone configuration: Cyclone's defaults use every interface and multicast";
    return out;
  }
  // Each <Domain> (or the whole document when there is none) on its own.
  std::vector<std::pair<std::size_t, std::size_t>> domains;
  for (const XmlElement& d : xml_elements(x, "domain", 0, x.size())) {
    const std::size_t end = x.find("</domain", d.pos);
    domains.emplace_back(d.pos, end == std::string::npos ? x.size() : end);
  }
  if (domains.empty()) domains.emplace_back(0, x.size());
  for (const auto& [from, to] : domains) {
    std::size_t interfaces = 0;
    for (const XmlElement& e : xml_elements(x, "networkinterface", from, to)) {
      ++interfaces;
      const std::string name = xml_attribute(e.tag, "name");
      const std::string address = xml_attribute(e.tag, "address");
      if (xml_attribute(e.tag, "autodetermine") == "true")
        return fail(e.pos, "NetworkInterface autodetermine=\"true\" (Cyclone picks an interface)");
      if (!name.empty() && name != "lo")
        return fail(e.pos,
                    "NetworkInterface name=\"" + name + "\" is not the loopback interface lo");
      if (!address.empty() && !loopback_address(address))
        return fail(e.pos,
                    "NetworkInterface address=\"" + address + "\" is not a loopback address");
      if (name.empty() && address.empty())
        return fail(e.pos, "NetworkInterface names neither an interface nor an address");
    }
    for (const XmlElement& e : xml_elements(x, "networkinterfaceaddress", from, to)) {
      ++interfaces;
      const std::string list = e.text + ",";
      for (std::size_t p = 0, q; (q = list.find(',', p)) != std::string::npos; p = q + 1) {
        const std::string a = trim(list.substr(p, q - p));
        if (a != "lo" && !loopback_address(a))
          return fail(e.pos, "NetworkInterfaceAddress " + (a.empty() ? std::string("(empty)") : a) +
                                 " is not loopback");
      }
    }
    if (interfaces == 0)
      return fail(from, "no NetworkInterface: Cyclone picks a network interface itself");
    const std::vector<XmlElement> mc = xml_elements(x, "allowmulticast", from, to);
    if (mc.empty())
      return fail(from,
                  "no <AllowMulticast>false</AllowMulticast>: Cyclone's default allows multicast");
    for (const XmlElement& e : mc)
      if (e.text != "false") return fail(e.pos, "AllowMulticast " + e.text + " allows multicast");
    for (const XmlElement& e : xml_elements(x, "peer", from, to)) {
      const std::string address = xml_attribute(e.tag, "address");
      if (!loopback_address(address))
        return fail(e.pos, "Peer address=\"" + address + "\" is not a loopback address");
    }
  }
  return out;
}

std::string participant_config(const DdsParams& dds, const std::string& role) {
  std::string xml = dds.config.empty() ? std::string() : load_cyclone_config(dds.config);
  if (!dds.security) return xml;
  if (xml.empty()) xml = loopback_config_xml();
  const SecurityFiles files = security_files(dds.security_dir, parse_station_role(role));
  require_valid_security(files, dds.domain);
  const std::size_t end = xml.rfind("</Domain>");
  if (end == std::string::npos)
    throw ConfigError(SourceLoc{dds.config, 0, 0},
                      "Cyclone configuration has no <Domain> element to add <Security> to");
  xml.insert(end, cyclone_security_xml(files));
  return xml;
}

RobotStationParams load_robot_station_params(const std::string& path) {
  const YAML::Node root = load_yaml_file(path);
  Diagnostics diag;
  YamlReader r(path, diag);
  RobotStationParams p;
  if (!r.expect_map(root, "robot station")) diag.throw_if_any("invalid robot station " + path);
  r.reject_unknown_keys(root, "robot station",
                        {"station",
                         "produced_by",
                         "date",
                         "units",
                         "dds",
                         "security",
                         "arm",
                         "skin",
                         "depth",
                         "robot",
                         "layout",
                         "scene",
                         "aid",
                         "sensors",
                         "weights",
                         "q0",
                         "control",
                         "log",
                         "command_validity",
                         "ssm"});
  std::string station;
  if (r.read(root, "station", "robot station", station) && station != "robot")
    r.error(root["station"], "station", "station must be 'robot', got '" + station + "'");
  read_dds(r, root, p.dds);
  check_network_security(r, root, p.dds);
  r.read_optional(root, "arm", "arm", p.arm);
  if (p.arm != "simulated" && p.arm != "viper850-sim")
    r.error(root["arm"], "arm",
            "arm backend '" + p.arm +
                "' is not available in this build; expected 'simulated' or "
                "'viper850-sim'");
  read_skin(r, root, p.skin_backend);
  p.skin = p.skin_backend.source;
  read_depth(r, root, p.depth_backend);
  p.depth = p.depth_backend.source;
  if (p.depth == "kinect" && p.skin_backend.hardware())
    r.error(root["depth"], "depth",
            "depth source 'kinect' needs skin: simulated in this build (a hardware-skin map "
            "does not list the depth inputs)");
  else if (p.depth == "simulated" && (p.arm != "simulated" || p.skin_backend.hardware()))
    r.error(root["depth"], "depth",
            "depth source '" + p.depth +
                "' needs arm: simulated and skin: simulated in this build (the simulated arm's "
                "depth pipeline, sim::Simulation::enable_depth)");
  p.robot = path_key(r, root, "robot", true);
  p.layout = path_key(r, root, "layout", true);
  p.scene = path_key(r, root, "scene", true);
  p.aid = path_key(r, root, "aid", true);
  p.sensors = path_key(r, root, "sensors", false);
  p.weights = path_key(r, root, "weights", false);
  r.read_optional(root, "q0", "q0", p.q0);
  const YAML::Node c = root["control"];
  if (c && r.expect_map(c, "control")) {
    r.reject_unknown_keys(
        c, "control",
        {"rate", "sensor_rate", "feedback_rate", "skin_rate", "log_rate", "sync_rate", "duration",
         "seed", "noise", "trace_commands", "max_overruns", "watchdog_timeout"});
    r.read_optional(c, "rate", "control", p.control_rate);
    r.read_optional(c, "sensor_rate", "control", p.sensor_rate);
    r.read_optional(c, "feedback_rate", "control", p.feedback_rate);
    r.read_optional(c, "log_rate", "control", p.log_rate);
    r.read_optional(c, "skin_rate", "control", p.skin_rate);
    r.read_optional(c, "sync_rate", "control", p.sync_rate);
    r.read_optional(c, "duration", "control", p.duration);
    int seed = 1;
    if (r.read_optional(c, "seed", "control", seed)) p.seed = static_cast<std::uint64_t>(seed);
    r.read_optional(c, "noise", "control", p.noise);
    r.read_optional(c, "trace_commands", "control", p.trace_commands);
    r.read_optional(c, "max_overruns", "control", p.max_overruns);
    r.read_optional(c, "watchdog_timeout", "control", p.watchdog_timeout);
    if (c["max_overruns"] && p.max_overruns < 1)
      r.error(
          c["max_overruns"], "control",
          "max_overruns must be >= 1 consecutive overrun, got " + std::to_string(p.max_overruns));
    check_rate(r, c, "watchdog_timeout", p.watchdog_timeout, 1e-3, 10.0);
    check_rate(r, c, "rate", p.control_rate, 10.0, 2000.0);
    check_rate(r, c, "sensor_rate", p.sensor_rate, 1.0, p.control_rate);
    check_rate(r, c, "feedback_rate", p.feedback_rate, 1.0, p.control_rate);
    check_rate(r, c, "log_rate", p.log_rate, 1.0, p.control_rate);
    check_rate(r, c, "skin_rate", p.skin_rate, 0.1, p.feedback_rate);
    check_rate(r, c, "sync_rate", p.sync_rate, 0.1, 100.0);
    check_rate(r, c, "duration", p.duration, 0.0, 1e7);
  }
  p.log = path_key(r, root, "log", false);
  if (root["command_validity"]) read_command_validity(r, root["command_validity"], p.validity);
  if (const YAML::Node s = root["ssm"]; s && r.expect_map(s, "ssm")) {
    r.reject_unknown_keys(s, "ssm",
                          {"enabled", "latency", "stop_deceleration", "uncertainty", "contact"});
    r.read_optional(s, "enabled", "ssm", p.ssm.enabled);
    r.read_optional(s, "latency", "ssm", p.ssm.latency);
    r.read_optional(s, "stop_deceleration", "ssm", p.ssm.stop_deceleration);
    r.read_optional(s, "uncertainty", "ssm", p.ssm.uncertainty);
    r.read_optional(s, "contact", "ssm", p.ssm.contact);
    check_rate(r, s, "latency", p.ssm.latency, 0.0, 1.0);
    check_rate(r, s, "stop_deceleration", p.ssm.stop_deceleration, 1e-3, 100.0);
    check_rate(r, s, "uncertainty", p.ssm.uncertainty, 0.0, 1.0);
  }
  if (diag.empty()) diag.append(p.validity.validate());
  diag.throw_if_any("invalid robot station " + path);
  return p;
}

OperatorStationParams load_operator_station_params(const std::string& path) {
  const YAML::Node root = load_yaml_file(path);
  Diagnostics diag;
  YamlReader r(path, diag);
  OperatorStationParams p;
  if (!r.expect_map(root, "operator station"))
    diag.throw_if_any("invalid operator station " + path);
  r.reject_unknown_keys(
      root, "operator station",
      {"station", "produced_by", "date", "units", "dds", "security", "input", "aid", "hybrid",
       "command", "status_line", "log", "duration", "audio", "robot"});
  std::string station;
  if (r.read(root, "station", "operator station", station) && station != "operator")
    r.error(root["station"], "station", "station must be 'operator', got '" + station + "'");
  read_dds(r, root, p.dds);
  const YAML::Node in = root["input"];
  if (!in) {
    r.error(root, "input",
            "section 'input' is required (device: scripted|keyboard|evdev|"
            "spacemouse)");
  } else if (r.expect_map(in, "input")) {
    r.reject_unknown_keys(
        in, "input",
        {"device", "script", "evdev", "end_hold", "wait_for_robot", "robot_timeout", "record"});
    if (r.read(in, "device", "input", p.device) && p.device != "scripted" &&
        p.device != "keyboard" && p.device != "evdev" && p.device != "spacemouse")
      r.error(in["device"], "input",
              "device must be scripted, keyboard, evdev or spacemouse, got '" + p.device + "'");
    p.script = path_key(r, in, "script", false);
    r.read_optional(in, "evdev", "input", p.evdev);
    p.record = path_key(r, in, "record", false);
    if (!p.record.empty() && p.record == p.script)
      r.error(in["record"], "input", "record must not be the script it replays (" + p.record + ")");
    r.read_optional(in, "end_hold", "input", p.end_hold);
    r.read_optional(in, "wait_for_robot", "input", p.wait_for_robot);
    r.read_optional(in, "robot_timeout", "input", p.robot_timeout);
    if (p.device == "scripted" && p.script.empty())
      r.error(in, "input", "device 'scripted' needs 'script' (an input CSV)");
    if (p.device == "evdev" && p.evdev.empty())
      r.error(in, "input", "device 'evdev' needs 'evdev' (/dev/input/eventN)");
    check_rate(r, in, "end_hold", p.end_hold, 0.0, 1e6);
    check_rate(r, in, "robot_timeout", p.robot_timeout, 0.1, 1e6);
  }
  p.aid = path_key(r, root, "aid", true);
  if (root["hybrid"]) read_hybrid_params(r, root["hybrid"], p.hybrid);
  const YAML::Node c = root["command"];
  if (c && r.expect_map(c, "command")) {
    r.reject_unknown_keys(c, "command", {"rate", "ttl", "frame_id"});
    r.read_optional(c, "rate", "command", p.rate);
    r.read_optional(c, "ttl", "command", p.ttl);
    r.read_optional(c, "frame_id", "command", p.frame_id);
    check_rate(r, c, "rate", p.rate, 1.0, 1000.0);
    check_rate(r, c, "ttl", p.ttl, 1e-3, 10.0);
    if (c["ttl"] && std::isfinite(p.ttl) && p.ttl > kMaxWireTtl)
      r.error(c["ttl"], "command",
              "ttl must be <= " + std::to_string(kMaxWireTtl) +
                  " s: the command message carries it as uint32 nanoseconds, got " +
                  std::to_string(p.ttl));
  }
  r.read_optional(root, "status_line", "status_line", p.status_line);
  r.read_optional(root, "duration", "duration", p.duration);
  check_rate(r, root, "duration", p.duration, 0.0, 1e7);
  p.log = path_key(r, root, "log", false);
  const YAML::Node a = root["audio"];
  if (a && r.expect_map(a, "audio")) {
    r.reject_unknown_keys(a, "audio", {"device", "wav", "max_seconds"});
    r.read_optional(a, "device", "audio", p.audio_device);
    p.audio_wav = path_key(r, a, "wav", false);
    r.read_optional(a, "max_seconds", "audio", p.audio_max_seconds);
    check_rate(r, a, "max_seconds", p.audio_max_seconds, 1.0, 86400.0);
    if (!p.audio_device.empty() && !p.audio_wav.empty())
      r.error(a, "audio", "give either 'device' (ALSA) or 'wav' (a file), not both");
    if (p.audio_device.empty() && p.audio_wav.empty())
      r.error(a, "audio", "audio needs 'device' (an ALSA PCM, e.g. default) or 'wav' (a file)");
  }
  diag.throw_if_any("invalid operator station " + path);
  return p;
}

}  // namespace skinaid::net
