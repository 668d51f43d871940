// Safe defaults of the robot station file: DDS Security beyond loopback (cyclone_network_reach,
// the refusal at load time and the `insecure: true` opt-out with its periodic warning) and the
// Kinect depth keys (max_age, required). Domain 214.
#include <gtest/gtest.h>
#include <poll.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "skinaid/core/diagnostics.hpp"
#include "skinaid/net/station_config.hpp"
#include "skinaid/net/stations.hpp"

namespace skinaid::net {
namespace {

const std::string kStations = SKINAID_CALIB_DIR "/stations/";

std::string tmp_path(const std::string& name) {
  return ::testing::TempDir() + "skinaid_safety_" + std::to_string(getpid()) + "_" + name;
}

std::string write_tmp(const std::string& name, const std::string& text) {
  const std::string p = tmp_path(name);
  std::ofstream(p) << text;
  return p;
}

std::string error_of(const std::string& path) {
  try {
    load_robot_station_params(path);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

std::string cyclone(const std::string& general, const std::string& peers) {
  return "<CycloneDDS><Domain id=\"any\"><General>" + general + "</General><Discovery><Peers>" +
         peers + "</Peers></Discovery></Domain></CycloneDDS>";
}

const std::string kLo = "<Interfaces><NetworkInterface name=\"lo\"/></Interfaces>";
const std::string kNoMc = "<AllowMulticast>false</AllowMulticast>";
const std::string kPeer = "<Peer address=\"127.0.0.1\"/>";

TEST(NetworkReach, LoopbackOnlyConfigurationsAreLoopback) {
  for (const std::string& x :
       {cyclone(kLo + kNoMc, kPeer), cyclone(kLo + kNoMc, ""),
        cyclone("<Interfaces><NetworkInterface address=\"127.0.0.1\"/></Interfaces>" + kNoMc,
                "<Peer address=\"localhost:7400\"/><Peer address=\"[::1]\"/>"),
        cyclone("<NetworkInterfaceAddress>lo</NetworkInterfaceAddress>" + kNoMc, kPeer),
        // case-insensitive, comments ignored
        std::string("<cyclonedds><domain><general><!-- <NetworkInterface name=\"eth0\"/> -->"
                    "<interfaces><networkinterface name=\"lo\"/></interfaces>"
                    "<allowmulticast> FALSE </allowmulticast></general></domain></cyclonedds>")}) {
    const NetworkReach r = cyclone_network_reach(x, "c.xml");
    EXPECT_TRUE(r.loopback()) << x << "\n" << r.reason;
  }
  EXPECT_TRUE(cyclone_network_reach(
                  [] {
                    std::ifstream in(kStations + "cyclone-loopback.xml");
                    return std::string(std::istreambuf_iterator<char>(in), {});
                  }(),
                  "loopback.xml")
                  .loopback());
}

TEST(NetworkReach, EachWayOutIsNamedWithItsLine) {
  struct Case {
    std::string xml, needle;
    int line;
  };
  const std::string lo_line2 = "<CycloneDDS><Domain>\n<General>";
  for (const Case& c : std::vector<Case>{
           {"", "Cyclone's defaults", 0},
           {cyclone("<Interfaces><NetworkInterface name=\"eth0\"/></Interfaces>" + kNoMc, kPeer),
            "name=\"eth0\" is not the loopback interface", 1},
           {cyclone("<Interfaces><NetworkInterface autodetermine=\"true\"/></Interfaces>" + kNoMc,
                    kPeer),
            "autodetermine", 1},
           {cyclone("<Interfaces><NetworkInterface address=\"192.0.2.2\"/></Interfaces>" + kNoMc,
                    kPeer),
            "192.0.2.2", 1},
           {cyclone("<NetworkInterfaceAddress>auto</NetworkInterfaceAddress>" + kNoMc, kPeer),
            "NetworkInterfaceAddress auto", 1},
           {cyclone(kNoMc, kPeer), "no NetworkInterface", 1},
           {cyclone(kLo, kPeer), "AllowMulticast", 1},
           {cyclone(kLo + "<AllowMulticast>spdp</AllowMulticast>", kPeer), "AllowMulticast spdp",
            1},
           {lo_line2 + kLo + kNoMc +
                "</General><Discovery><Peers>\n\n<Peer address=\"10.0.0.7\"/>"
                "</Peers></Discovery></Domain></CycloneDDS>",
            "Peer address=\"10.0.0.7\"", 4}}) {
    const NetworkReach r = cyclone_network_reach(c.xml, "c.xml");
    EXPECT_FALSE(r.loopback()) << c.xml;
    EXPECT_NE(r.reason.find(c.needle), std::string::npos) << c.xml << "\n" << r.reason;
    EXPECT_EQ(r.loc.line, c.line) << c.xml;
  }
  // The shipped two-machine file reaches beyond loopback (its interface).
  std::ifstream in(kStations + "cyclone-two-machines.xml");
  const std::string two(std::istreambuf_iterator<char>(in), {});
  const NetworkReach r = cyclone_network_reach(two, "two.xml");
  EXPECT_FALSE(r.loopback());
  EXPECT_NE(r.reason.find("eth0"), std::string::npos) << r.reason;
}

// Every shipped robot and operator file that talks beyond loopback has security on; the robot
// files all load (none is refused).
TEST(StationSafety, ShippedStationsBeyondLoopbackHaveSecurityOn) {
  int beyond = 0;
  for (const char* f : {"robot-sim.yaml", "robot-two-machines.yaml", "robot-bench.yaml",
                        "robot-boards.yaml", "robot-emulated-boards.yaml", "robot-kinect.yaml",
                        "robot-sim-depth.yaml", "robot-viper850-sim.yaml",
                        "robot-viper850-si1143.yaml", "robot-viper850-si1143-emulated.yaml"}) {
    RobotStationParams p;
    ASSERT_NO_THROW(p = load_robot_station_params(kStations + f)) << f;
    if (p.dds.non_loopback.empty()) continue;
    ++beyond;
    EXPECT_TRUE(p.dds.security) << f << ": " << p.dds.non_loopback;
    EXPECT_FALSE(p.dds.insecure_network()) << f;
  }
  EXPECT_GE(beyond, 1);  // robot-two-machines.yaml
  for (const char* f : {"operator.yaml", "operator-two-machines.yaml"}) {
    const OperatorStationParams p = load_operator_station_params(kStations + f);
    std::ifstream in(p.dds.config);
    const std::string xml(std::istreambuf_iterator<char>(in), {});
    if (!cyclone_network_reach(xml, p.dds.config).loopback()) {
      EXPECT_TRUE(p.dds.security) << f;
    }
  }
}

// robot-sim.yaml on `xml` (a Cyclone file next to it), with `security` as its security section.
std::string robot_file(const std::string& name, const std::string& xml, const std::string& security,
                       double duration = 0) {
  const std::string cyc = write_tmp(name + ".xml", xml);
  std::ifstream in(kStations + "robot-sim.yaml");
  std::string text(std::istreambuf_iterator<char>(in), {});
  const auto rep = [&](const std::string& from, const std::string& to) {
    const std::size_t p = text.find(from);
    EXPECT_NE(p, std::string::npos) << from;
    if (p != std::string::npos) text.replace(p, from.size(), to);
  };
  rep("config: cyclone-loopback.xml", "config: " + cyc);
  rep("security:\n  enabled: false\n  dir: keystore\n", security);
  for (const char* k : {"robot: ../", "layout: ../", "scene: ../", "aid: ../"}) {
    const std::string key = k;
    rep(key, key.substr(0, key.size() - 3) + kStations + "../");
  }
  rep("  duration: 0 ", "  duration: " + std::to_string(duration) + " ");
  return write_tmp(name + ".yaml", text);
}

const std::string kEth0 =
    cyclone("<Interfaces><NetworkInterface name=\"eth0\"/></Interfaces>" + kNoMc,
            "<Peer address=\"192.0.2.10\"/>");

TEST(StationSafety, SecurityOffBeyondLoopbackIsRefusedAtLoad) {
  const std::string path =
      robot_file("refused", kEth0, "security:\n  enabled: false\n  dir: keystore\n");
  const std::string e = error_of(path);
  ASSERT_NE(e, "");
  // file:line of dds.config (robot-sim.yaml line 9), what, where in the Cyclone file, the way out
  EXPECT_NE(e.find(path + ":9"), std::string::npos) << e;
  EXPECT_NE(e.find("DDS Security is off, but the Cyclone configuration reaches beyond loopback"),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("name=\"eth0\""), std::string::npos) << e;
  EXPECT_NE(e.find("refused.xml:1"), std::string::npos) << e;
  EXPECT_NE(e.find("insecure: true"), std::string::npos) << e;
  EXPECT_NE(e.find("skinaid security init"), std::string::npos) << e;
  // No security section at all: the same.
  EXPECT_NE(error_of(robot_file("refused2", kEth0, "")).find("reaches beyond loopback"),
            std::string::npos);
  // insecure together with enabled security is contradictory.
  const std::string both =
      robot_file("both", kEth0, "security:\n  enabled: true\n  dir: keystore\n  insecure: true\n");
  EXPECT_NE(error_of(both).find(both + ":14"), std::string::npos) << error_of(both);
  EXPECT_NE(error_of(both).find("contradicts enabled: true"), std::string::npos);
}

TEST(StationSafety, InsecureTrueIsAcceptedAndRecorded) {
  const std::string path = robot_file(
      "insecure", kEth0, "security:\n  enabled: false\n  dir: keystore\n  insecure: true\n");
  RobotStationParams p;
  ASSERT_NO_THROW(p = load_robot_station_params(path));
  EXPECT_TRUE(p.dds.insecure);
  EXPECT_TRUE(p.dds.insecure_network());
  EXPECT_NE(p.dds.non_loopback.find("eth0"), std::string::npos) << p.dds.non_loopback;
  // On loopback nothing is insecure beyond the host: no warning is due.
  const RobotStationParams lo = load_robot_station_params(kStations + "robot-sim.yaml");
  EXPECT_TRUE(lo.dds.non_loopback.empty()) << lo.dds.non_loopback;
  EXPECT_FALSE(lo.dds.insecure_network());
}

// The station with insecure: true prints the warning at start and every 10 s. Its Cyclone
// configuration stays on this host (lo) but allows multicast, which makes it "beyond loopback".
TEST(StationSafety, InsecureStationWarnsAtStartAndEveryTenSeconds) {
  const std::string xml = cyclone(kLo + "<AllowMulticast>true</AllowMulticast>", kPeer);
  const std::string path = robot_file(
      "warn", xml, "security:\n  enabled: false\n  dir: keystore\n  insecure: true\n", 10.6);
  RobotStationParams p = load_robot_station_params(path);
  p.dds.domain = 214;
  ASSERT_TRUE(p.dds.insecure_network());
  int fds[2];
  ASSERT_EQ(pipe(fds), 0);
  RobotSummary sum;
  {
    RobotStation station(p, fds[1]);
    std::atomic<bool> stop{false};
    sum = station.run(stop);  // duration 10.6 s
  }
  close(fds[1]);
  std::string out;
  char buf[4096];
  for (ssize_t n; (n = read(fds[0], buf, sizeof buf)) > 0;)
    out.append(buf, static_cast<std::size_t>(n));
  close(fds[0]);
  std::vector<double> t;
  for (std::size_t pos = 0;
       (pos = out.find("robot: warning insecure t=", pos)) != std::string::npos;) {
    pos += std::string("robot: warning insecure t=").size();
    t.push_back(std::atof(out.c_str() + pos));
    const std::size_t eol = out.find('\n', pos);
    const std::string line = out.substr(pos, eol - pos);
    EXPECT_NE(line.find("DDS Security is off beyond loopback (AllowMulticast true"),
              std::string::npos)
        << line;
  }
  ASSERT_EQ(t.size(), 2u) << out;
  EXPECT_LT(t[0], 0.05);
  EXPECT_NEAR(t[1] - t[0], kInsecureWarningPeriod, 0.05);
  EXPECT_GT(sum.ticks, 0);
}

TEST(StationSafety, KinectDepthAgeKeysAreValidated) {
  const std::string head =
      "station: robot\ndds: {domain: 1, config: " + kStations +
      "cyclone-loopback.xml}\nrobot: r.yaml\nlayout: l.yaml\nscene: s.yaml\naid: a.yaml\n";
  const std::string ok =
      write_tmp("depth_ok.yaml",
                head + "depth: {source: kinect, camera: c.yaml, max_age: 0.2, required: true}\n");
  // Only the camera / robot files are missing later; the depth keys themselves load.
  RobotStationParams p;
  ASSERT_NO_THROW(p = load_robot_station_params(ok));
  EXPECT_DOUBLE_EQ(p.depth_backend.max_age, 0.2);
  EXPECT_TRUE(p.depth_backend.required);
  const RobotStationParams k = load_robot_station_params(kStations + "robot-kinect.yaml");
  EXPECT_DOUBLE_EQ(k.depth_backend.max_age, 0.5);  // the default
  EXPECT_FALSE(k.depth_backend.required);
  for (const std::string& bad :
       {std::string("depth: {source: kinect, camera: c.yaml, max_age: 0}\n"),
        std::string("depth: {source: kinect, camera: c.yaml, max_age: 11}\n"),
        std::string("depth: {source: kinect, camera: c.yaml, max_age: .nan}\n"),
        std::string("depth: {source: simulated, camera: c.yaml, required: true}\n")}) {
    const std::string path = write_tmp("depth_bad.yaml", head + bad);
    const std::string e = error_of(path);
    EXPECT_NE(e.find(path + ":7"), std::string::npos) << bad << e;
    EXPECT_TRUE(e.find("max_age") != std::string::npos || e.find("required") != std::string::npos)
        << bad << e;
  }
}

}  // namespace
}  // namespace skinaid::net
