// DDS Security enforced by the robot station on a *remote* participant (the local refusal of a
// writer is tested in test_security.cpp): an intruder with its own identity, certified by the
// stations' CA, whose permissions (also signed by the stations' permissions CA) grant no command
// publication. Its own writer is created anyway: its local governance, re-signed with write
// access control off for the command topics, does not check it (with the real governance the
// writer cannot be created: test_security.cpp). The intruder runs the real operator station, finds
// the secure robot (it may read), and publishes valid, enabled commands; the robot station's access
// control must refuse them: nothing reaches the command gate (the gate prints a line for the
// first accepted command and for every run of drops: none comes) and the arm never moves (no
// moving line, joint positions in the run log constant). Afterwards the authenticated operator
// drives the arm through the same station (the set-up works). Stations are real processes (the
// built `skinaid`); waits are bounded reads of their event lines (poll()). Domain 213.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "skinaid/core/run_log_reader.hpp"
#include "skinaid/net/security.hpp"
#include "support/child_process.hpp"

extern char** environ;

namespace skinaid::net {
namespace {

namespace fs = std::filesystem;

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void spit(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary | std::ios::trunc) << text;
}

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
  for (std::size_t p = 0; (p = s.find(from, p)) != std::string::npos; p += to.size())
    s.replace(p, from.size(), to);
  return s;
}

using skinaid::testing::Child;
using skinaid::testing::since;
using skinaid::testing::Steady;

double field(const std::string& line, const std::string& key) {
  const auto p = line.find(key + "=");
  if (p == std::string::npos) return std::nan("");
  return std::atof(line.c_str() + p + key.size() + 1);
}

int sh(const std::string& cmd) {
  return std::system((cmd + " >/dev/null 2>&1").c_str());
}

// The intruder: keystore `ks`'s robot credentials (permissions: robot topics only, no command
// topic) re-issued for its own identity CN=/skinaid/intruder (key and certificate from the
// stations' CA, permissions re-signed by the permissions CA), with a local governance that turns
// write access control off, re-signed by the permissions CA. Laid out as the "operator" of `dir`
// so the operator station loads it. Needs the openssl CLI.
void make_intruder(const std::string& ks, const std::string& dir, int domain) {
  const fs::path src = fs::path(ks) / "enclaves/skinaid/robot";
  const fs::path id = fs::path(dir) / "enclaves/skinaid/operator";
  fs::create_directories(id);
  for (const char* f : {"identity_ca.cert.pem", "permissions_ca.cert.pem"})
    fs::copy_file(src / f, id / f, fs::copy_options::overwrite_existing);
  const std::string ca = (fs::path(ks) / "public/ca.cert.pem").string();
  const std::string ca_key = (fs::path(ks) / "private/ca.key.pem").string();
  const std::string key = (id / "key.pem").string(), cert = (id / "cert.pem").string();
  const std::string csr = (fs::path(dir) / "intruder.csr").string();
  ASSERT_EQ(sh("openssl genpkey -algorithm EC -pkeyopt ec_paramgen_curve:P-256 -out " + key), 0);
  ASSERT_EQ(sh("openssl req -new -key " + key + " -subj '/CN=\\/skinaid\\/intruder' -out " + csr),
            0);
  ASSERT_EQ(sh("openssl x509 -req -in " + csr + " -CA " + ca + " -CAkey " + ca_key +
               " -CAcreateserial -CAserial " + dir + "/ca.srl -days 30 -sha256 -out " + cert),
            0);
  std::string perm = slurp((src / "permissions.xml").string());
  ASSERT_NE(perm.find("CN=/skinaid/robot"), std::string::npos);
  ASSERT_EQ(perm.find("rt/skinaid/cmd"), std::string::npos) << "robot may not publish commands";
  perm = replace_all(replace_all(perm, "CN=/skinaid/robot", "CN=/skinaid/intruder"),
                     "/skinaid/robot", "/skinaid/intruder");
  spit((id / "permissions.xml").string(), perm);
  spit((id / "permissions.p7s").string(), smime_sign(perm, ca, ca_key));
  // Write access control off in the command topics' rules only (the other rules unchanged, so
  // that everything else still matches the robot's endpoints).
  std::string gov = slurp((fs::path(ks) / "enclaves/governance.xml").string());
  int relaxed = 0;
  for (std::size_t p = 0; (p = gov.find("<topic_rule>", p)) != std::string::npos; ++p) {
    const std::size_t end = gov.find("</topic_rule>", p);
    ASSERT_NE(end, std::string::npos);
    std::string rule = gov.substr(p, end - p);
    if (rule.find("<topic_expression>rt/skinaid/cmd") == std::string::npos) continue;
    rule = replace_all(rule, "<enable_write_access_control>true",
                       "<enable_write_access_control>false");
    gov.replace(p, end - p, rule);
    ++relaxed;
  }
  ASSERT_GE(relaxed, 1) << gov;
  spit((id / "governance.xml").string(), gov);
  spit((id / "governance.p7s").string(), smime_sign(gov, ca, ca_key));
  Diagnostics d;
  ASSERT_TRUE(check_security(security_files(dir, StationRole::kOperator), d, domain))
      << d.to_string();
}

std::string tmp_path(const std::string& name) {
  return ::testing::TempDir() + "skinaid_secst_" + std::to_string(getpid()) + "_" + name;
}

// A station file of calib/stations (absolute paths) on `domain` with security on from `dir`,
// and `extra` appended.
std::string write_station(const std::string& name, const char* base, int domain,
                          const std::string& dir, const std::string& extra) {
  const std::string st = SKINAID_CALIB_DIR "/stations/";
  std::string text = slurp(st + base);
  text = replace_all(text, " ../", " " + st + "../");
  text =
      replace_all(text, "config: cyclone-loopback.xml", "config: " + st + "cyclone-loopback.xml");
  text = replace_all(text, "script: operator-script.csv", "script: " + st + "operator-script.csv");
  text = replace_all(text, "  domain: 0\n", "  domain: " + std::to_string(domain) + "\n");
  const std::string sec = "security:\n  enabled: false\n  dir: keystore\n";
  EXPECT_NE(text.find(sec), std::string::npos) << base;
  text = replace_all(text, sec, "security:\n  enabled: true\n  dir: " + dir + "\n");
  const std::string path = tmp_path(name);
  spit(path, text + extra);
  return path;
}

TEST(SecurityStation, RemoteIdentityWithoutCommandPermissionMovesNothing) {
  if (sh("command -v openssl") != 0) GTEST_SKIP() << "no openssl CLI";
  const int domain = 213;
  const std::string ks = tmp_path("ks"), intruder_ks = tmp_path("intruder");
  fs::remove_all(ks);
  fs::remove_all(intruder_ks);
  SecurityInitOptions opt;
  opt.domain_id = domain;
  security_init(ks, opt);
  make_intruder(ks, intruder_ks, domain);
  if (HasFatalFailure()) return;

  const std::string robot_yaml = write_station("robot.yaml", "robot-sim.yaml", domain, ks, "");
  const std::string rlog = tmp_path("robot.csv");
  Child robot({SKINAID_BINARY_DIR "/skinaid", "robot", "--config", robot_yaml, "--log", rlog,
               "--duration", "120"},
              tmp_path("robot.err"));
  ASSERT_NE(robot.wait_for("robot: ready", 60), "") << robot.all() << slurp(tmp_path("robot.err"));

  // The intruder: the operator station with the intruder's credentials, the scripted operator
  // (enable held, handle pushed: it would move the arm), started once it sees the robot.
  std::string intr_yaml = write_station("intruder.yaml", "operator.yaml", domain, intruder_ks, "");
  {
    // It cannot wait for the robot the usual way (a matched command reader: never), so it
    // sends as soon as it starts.
    std::string t = slurp(intr_yaml);
    const std::string w = "wait_for_robot: true";
    ASSERT_NE(t.find(w), std::string::npos);
    spit(intr_yaml, replace_all(t, w, "wait_for_robot: false"));
  }
  {
    Child intr({SKINAID_BINARY_DIR "/skinaid", "operator", "--config", intr_yaml, "--no-status",
                "--duration", "6"},
               tmp_path("intruder.err"));
    const std::string summary = intr.wait_for("operator: summary", 60);
    EXPECT_EQ(intr.wait_exit(20), 0) << slurp(tmp_path("intruder.err"));
    ASSERT_NE(summary, "") << intr.all() << slurp(tmp_path("intruder.err"));
    EXPECT_GT(field(summary, "sent"), 100.0) << summary;  // its writer existed and wrote
    // Its session was never adopted (no sample reached the gate), so the robot's feedback
    // never named it and the operator software held enable released throughout.
    EXPECT_EQ(field(summary, "enabled"), 0.0) << summary;
    // It authenticated (same CA) and may use the clock-sync topics: it answered the robot.
    EXPECT_GT(field(summary, "syncs"), 0.0) << summary;
    // The robot's access control refused its command writer.
    EXPECT_NE(slurp(tmp_path("intruder.err")).find("security_attributes mismatch"),
              std::string::npos);
  }
  // Nothing reached the gate, nothing moved.
  EXPECT_FALSE(robot.saw("robot: accepted")) << robot.all();
  EXPECT_FALSE(robot.saw("robot: drop")) << robot.all();
  EXPECT_FALSE(robot.saw("robot: moving")) << robot.all();

  // Control: the authenticated operator drives the arm through the same robot station.
  const std::string op_yaml = write_station("operator.yaml", "operator.yaml", domain, ks, "");
  Child op({SKINAID_BINARY_DIR "/skinaid", "operator", "--config", op_yaml, "--no-status"},
           tmp_path("operator.err"));
  const std::string accepted = robot.wait_for("robot: accepted", 60);
  ASSERT_NE(accepted, "") << robot.all();
  const double t_accepted = field(accepted, "t");
  ASSERT_NE(robot.wait_for("robot: moving", 30), "") << robot.all();
  EXPECT_EQ(op.wait_exit(60), 0);
  robot.signal(SIGTERM);
  const std::string summary = robot.wait_for("robot: summary", 20);
  EXPECT_EQ(robot.wait_exit(20), 0);
  EXPECT_GT(field(summary, "accepted"), 0.0) << summary;

  // The run log: the joint positions did not change before the operator's first command.
  const RunLog log = RunLog::load(rlog);
  const int t_col = log.column("t");
  const std::vector<int> q_cols = log.columns_with_prefix("q:");
  ASSERT_GE(t_col, 0);
  ASSERT_FALSE(q_cols.empty());
  std::size_t rows_before = 0;
  for (std::size_t r = 0; r < log.rows() && log.at(r, t_col) < t_accepted; ++r, ++rows_before)
    for (int c : q_cols) EXPECT_EQ(log.at(r, c), log.at(0, c)) << "moved at t=" << log.at(r, t_col);
  EXPECT_GT(rows_before, 100u);  // the intruder's whole run (6 s at the log rate) is covered
}

}  // namespace
}  // namespace skinaid::net
