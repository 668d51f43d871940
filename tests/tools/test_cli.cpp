// The `skinaid` program end to end: output formats, exit codes and error messages.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "skinaid/aid/replay.hpp"
#include "skinaid/aid/weight_set.hpp"
#include "skinaid/core/run_log_reader.hpp"
#include "skinaid/model/data.hpp"
#include "skinaid/model/kinematics.hpp"
#include "skinaid/model/urdf_loader.hpp"
#include "skinaid/sim/cloud_io.hpp"
#include "skinaid/skin/layout_io.hpp"

using ::testing::HasSubstr;
using ::testing::Not;

namespace {

struct CliRun {
  int code;
  std::string out;
};

CliRun run(const std::string& args) {
  const std::string cmd = std::string(SKINAID_EXE) + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  CliRun r{-1, {}};
  if (!p) return r;
  std::array<char, 4096> buf{};
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

const std::string kCalib = SKINAID_CALIB_DIR;

}  // namespace

TEST(Cli, ModelInfoListsChainLimitsAndGeometry) {
  const CliRun r = run("model info --robot " + kCalib + "/robots/asibot5.urdf --tip tcp");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("robot 'asibot5': 7 chain links, 5 DOF"));
  EXPECT_THAT(r.out, HasSubstr("joint2"));
  EXPECT_THAT(r.out, HasSubstr("q in [-2.094, 2.094]"));
  EXPECT_THAT(r.out, HasSubstr("link5 (merged: finger_left finger_right)"));
  EXPECT_THAT(r.out, HasSubstr("box      palm"));
}

TEST(Cli, ModelFkJsonMatchesLibrary) {
  const std::string urdf = kCalib + "/robots/viper850.urdf";
  const CliRun r = run("model fk --robot " + urdf + " --q 0.1,-0.5,0.7,0.2,-0.3,1.0");
  ASSERT_EQ(r.code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  const auto m = skinaid::model::load_urdf_file(urdf);
  skinaid::model::Data d(m);
  Eigen::VectorXd q(6);
  q << 0.1, -0.5, 0.7, 0.2, -0.3, 1.0;
  ASSERT_EQ(skinaid::model::forward_kinematics(m, d, q), skinaid::Status::kOk);
  ASSERT_EQ(j["links"].size(), m.links().size());
  const auto& last = j["links"].back();
  EXPECT_EQ(last["name"], "flange");
  for (int r_ = 0; r_ < 4; ++r_) {
    for (int c = 0; c < 4; ++c) {
      EXPECT_NEAR(last["bMl"][r_ * 4 + c].get<double>(), d.bMl.back().matrix()(r_, c), 1e-15);
    }
  }
  skinaid::model::Matrix6X J(6, 6);
  skinaid::model::tip_jacobian(m, d, J);
  ASSERT_EQ(j["tip_jacobian"]["data"].size(), 6u);
  EXPECT_EQ(j["tip_jacobian"]["rows"][3], "wx");
  for (int r_ = 0; r_ < 6; ++r_) {
    for (int c = 0; c < 6; ++c)
      EXPECT_NEAR(j["tip_jacobian"]["data"][r_][c].get<double>(), J(r_, c), 1e-15);
  }
}

TEST(Cli, ModelFkRejectsBadQ) {
  const std::string urdf = kCalib + "/robots/asibot5.urdf --tip tcp";
  CliRun r = run("model fk --robot " + urdf + " --q 1,2");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.out, HasSubstr("--q: robot 'asibot5' has 5 DOF, got 2 values"));
  r = run("model fk --robot " + urdf + " --q 1,2,nan,4,5");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.out, HasSubstr("item 3 'nan' is not a finite number"));
  r = run("model fk --robot " + urdf + " --q 1,x,3,4,5");
  EXPECT_THAT(r.out, HasSubstr("item 2 'x' is not a finite number"));
  r = run("model info --robot /no/such.urdf");
  EXPECT_NE(r.code, 0);
  EXPECT_THAT(r.out, HasSubstr("/no/such.urdf"));
}

TEST(Cli, SkinInfoCountsPerLinkAndType) {
  const CliRun r = run("skin info --layout " + kCalib + "/skins/asibot5-exp1.yaml");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("GP2D120  TCND5000"));
  EXPECT_THAT(r.out, ::testing::ContainsRegex("total +229 +50 +18 +68 +63"));
  EXPECT_THAT(r.out, ::testing::ContainsRegex("link5 +37 +4 +18 +22 +15"));
}

TEST(Cli, SkinGenerateWritesALoadableLayout) {
  const std::string out = ::testing::TempDir() + "skinaid_cli_gen.yaml";
  const CliRun r =
      run("skin generate --spec " + kCalib + "/skins/asibot5-exp2.spec.yaml --output " + out);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("wrote " + out));
  const CliRun info = run("skin info --no-check --layout " + out);
  EXPECT_EQ(info.code, 0) << info.out;
  EXPECT_THAT(info.out, ::testing::ContainsRegex("total +229 +68 +68 +63"));
}

TEST(Cli, ReportRunsOnTheDefaults) {
  const CliRun r = run("report");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("'asibot5', 5 DOF"));
  EXPECT_THAT(r.out, HasSubstr("229 taxels, 68 proximity sensors (50 GP2D120, 18 TCND5000)"));
  EXPECT_THAT(r.out, HasSubstr("status ok"));
}

TEST(Cli, AudioRenderWritesAWav) {
  const std::string out = ::testing::TempDir() + "skinaid_cli_cue.wav";
  const CliRun r = run("audio render --rmax-profile " + std::string(SKINAID_TEST_DATA_DIR) +
                       "/rmax-profile.csv --out " + out);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr(out));
  FILE* f = std::fopen(out.c_str(), "rb");
  ASSERT_NE(f, nullptr);
  char riff[4];
  ASSERT_EQ(std::fread(riff, 1, 4, f), 4u);
  std::fclose(f);
  EXPECT_EQ(std::string(riff, 4), "RIFF");
  const CliRun bad =
      run("audio render --rmax-profile " + kCalib + "/robots/asibot5.yaml --out " + out);
  EXPECT_EQ(bad.code, 2);
}

TEST(Cli, ReplayRejectsALogWithoutTheLayoutsColumns) {
  const std::string log = ::testing::TempDir() + "skinaid_cli_bad_log.csv";
  {
    FILE* f = std::fopen(log.c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fputs("t [s],q:joint1 [rad]\n0,0\n", f);
    std::fclose(f);
  }
  const CliRun r =
      run("replay --robot " + kCalib + "/robots/asibot5.yaml --layout " + kCalib +
          "/skins/asibot5-exp1.yaml --params " + kCalib + "/aid/paper-exp1.yaml --log " + log +
          " --out " + ::testing::TempDir() + "skinaid_cli_steps.csv");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.out, HasSubstr("expected a column named 'q:joint2'"));
}

TEST(Cli, ReplayWritesOneRowPerStepAndSavesWeights) {
  using namespace skinaid;
  const model::RobotConfig rc = model::load_robot_config(kCalib + "/robots/asibot5.yaml");
  const model::Model m = model::load_urdf_file(rc.urdf, rc.chain);
  const skin::SkinLayout L = skin::load_layout(kCalib + "/skins/asibot5-exp2.yaml");
  const aid::AidParams p = aid::load_aid_params(kCalib + "/aid/paper-exp2.yaml");
  aid::AidController ctl(m, rc, L, p, kCalib + "/sensors");
  const std::string log = ::testing::TempDir() + "skinaid_cli_log.csv";
  {
    const auto cols = aid::run_log_columns(ctl, true);
    RunLogWriter w(log, cols);
    std::vector<double> row(cols.size(), 0.0);
    for (int i = 0; i < 120; ++i) {
      row[0] = 0.02 * i;
      row[1 + 5 + 1] = 0.1;  // qdot:joint2
      // Every sensor sees something at 20 cm, every 10th tick the taxels touch.
      for (std::size_t j = 0; j < ctl.proximity_count(); ++j)
        row[1 + 10 + ctl.taxel_count() + j] = 2756.0;
      for (std::size_t t = 0; t < ctl.taxel_count(); ++t) row[11 + t] = (i % 10 == 0) ? 15.0 : 0.0;
      ASSERT_EQ(w.write_row(row.data(), row.size()), Status::kOk);
    }
  }
  const std::string out = ::testing::TempDir() + "skinaid_cli_steps.csv";
  const std::string weights = ::testing::TempDir() + "skinaid_cli.weights.yaml";
  const CliRun r =
      run("replay --quiet --robot " + kCalib + "/robots/asibot5.yaml --layout " + kCalib +
          "/skins/asibot5-exp2.yaml --params " + kCalib + "/aid/paper-exp2.yaml --log " + log +
          " --out " + out + " --learning on --save-weights " + weights + " --scenario demo");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("replayed 120 steps"));
  EXPECT_EQ(RunLog::load(out).rows(), 120u);
  const aid::WeightSet ws = aid::load_weight_set(weights);
  EXPECT_EQ(ws.scenario, "demo");
  EXPECT_TRUE(aid::check_compatible(ws, L).empty());
  EXPECT_GT(ws.links[2].w.sum(), 0.0);
  // Frozen replay from the saved weights leaves them as they are.
  const std::string weights2 = ::testing::TempDir() + "skinaid_cli2.weights.yaml";
  const CliRun r2 =
      run("replay --quiet --robot " + kCalib + "/robots/asibot5.yaml --layout " + kCalib +
          "/skins/asibot5-exp2.yaml --params " + kCalib + "/aid/paper-exp2.yaml --log " + log +
          " --out " + out + " --learning off --weights " + weights + " --save-weights " + weights2);
  ASSERT_EQ(r2.code, 0) << r2.out;
  EXPECT_EQ(aid::load_weight_set(weights2).links[2].w, ws.links[2].w);
}

TEST(Cli, PerceiveWritesCloudMapAndImages) {
  const std::string out = std::string(SKINAID_BINARY_DIR) + "/perceive-test";
  const CliRun r = run("perceive --frames 1 --no-noise --out " + out);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("self-filter removed"));
  EXPECT_THAT(r.out, HasSubstr("occupied"));
  const std::vector<Eigen::Vector3f> pts = skinaid::sim::load_cloud(out + "/cloud.pcd");
  EXPECT_GT(pts.size(), 1000u);
  for (const char* f : {"/map.bt", "/depth.png", "/map_slice.png"}) {
    FILE* fp = std::fopen((out + f).c_str(), "rb");
    ASSERT_NE(fp, nullptr) << f;
    std::fseek(fp, 0, SEEK_END);
    EXPECT_GT(std::ftell(fp), 1000) << f;
    std::fclose(fp);
  }
  // A hand-mounted PMD-like camera works too; bad names are refused with a clear message.
  EXPECT_EQ(run("perceive --camera pmd-hand --frames 1 --out " + out + "-pmd").code, 0);
  const CliRun bad = run("perceive --camera kinect-roof --out " + out);
  EXPECT_EQ(bad.code, 2);
  EXPECT_THAT(bad.out, HasSubstr("--camera must be"));
  const CliRun mount = run("perceive --mount nowhere --out " + out);
  EXPECT_EQ(mount.code, 2);
  EXPECT_THAT(mount.out, HasSubstr("nowhere"));
}

TEST(Cli, HwProbeFindsEmulatedSi1143sAndExplainsFailures) {
  CliRun r = run("hw probe --emulate 3");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("0x5A"));
  EXPECT_THAT(r.out, HasSubstr("0x5C"));
  EXPECT_THAT(r.out, HasSubstr("3 Si114x found"));
  r = run("hw probe --emulate 2 --emulate-fault nack");
  EXPECT_EQ(r.code, 3) << r.out;
  EXPECT_THAT(r.out, HasSubstr("no Si114x answered"));
  r = run("hw probe --i2c /dev/i2c-97");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_THAT(r.out, HasSubstr("/dev/i2c-97"));
  EXPECT_THAT(r.out, HasSubstr("No such file or directory"));
  r = run("hw probe");
  EXPECT_NE(r.code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("--i2c"));
}

TEST(Cli, SceneReachFindsEveryShippedTargetAndRefusesOneOutOfReach) {
  const std::string scenes = kCalib + "/../scenes/";
  for (const char* name : {"fridge", "table"}) {
    const CliRun r = run("scene reach --scene " + scenes + name + "/scene.yaml --robot " + kCalib +
                         "/robots/asibot5.yaml");
    EXPECT_EQ(r.code, 0) << r.out;
    EXPECT_THAT(r.out, HasSubstr("task 1 "));
    EXPECT_THAT(r.out, Not(HasSubstr("OUT OF REACH")));
  }
  // The fridge with can 1's pre-grasp pose 2 m further into the fridge: out of reach, exit 1.
  std::ifstream in(scenes + "fridge/scene.yaml");
  std::stringstream text;
  text << in.rdbuf();
  std::string yaml = text.str();
  const std::string from = "pregrasp: {frame: fridge, xyz: [0.15, 0.00, 0.74]";
  const std::size_t at = yaml.find(from);
  ASSERT_NE(at, std::string::npos);
  yaml.replace(at, from.size(), "pregrasp: {frame: fridge, xyz: [2.15, 0.00, 0.74]");
  // The copy lives in the temporary folder: its one relative path (a cloud) made absolute.
  const std::string cloud = "file: cabbage.pcd";
  const std::size_t c = yaml.find(cloud);
  ASSERT_NE(c, std::string::npos);
  yaml.replace(c, cloud.size(), "file: " + scenes + "fridge/cabbage.pcd");
  const std::string path =
      (std::filesystem::temp_directory_path() / "skinaid_reach_test_scene.yaml").string();
  { std::ofstream(path) << yaml; }
  const CliRun far =
      run("scene reach --scene " + path + " --robot " + kCalib + "/robots/asibot5.yaml");
  std::remove(path.c_str());
  EXPECT_EQ(far.code, 1) << far.out;
  EXPECT_THAT(far.out, HasSubstr("task 1 (can_1): OUT OF REACH"));
  EXPECT_THAT(far.out, HasSubstr("task 2 (can_2): reachable"));
}
