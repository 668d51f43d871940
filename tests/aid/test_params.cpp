#include "skinaid/aid/params.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "skinaid/skin/layout_io.hpp"
#include "support/aid_fixtures.hpp"

using namespace skinaid;
using namespace skinaid::aid;
using ::testing::HasSubstr;

namespace {
std::string write_temp(const std::string& name, const std::string& text) {
  const auto dir = std::filesystem::temp_directory_path() / "skinaid_aid_params";
  std::filesystem::create_directories(dir);
  const std::string p = (dir / name).string();
  std::ofstream(p) << text;
  return p;
}
std::string error_of(const std::string& path) {
  try {
    load_aid_params(path);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "<no error>";
}
}  // namespace

TEST(AidParams, ShippedFilesLoadAndAreStableForTheirLayouts) {
  for (const char* n : {"exp1", "exp2"}) {
    const AidParams p =
        load_aid_params(skinaid::testing::calib(std::string("aid/paper-") + n + ".yaml"));
    const skin::SkinLayout L =
        skin::load_layout(skinaid::testing::calib(std::string("skins/asibot5-") + n + ".yaml"));
    EXPECT_TRUE(p.validate_for(L).empty()) << p.validate_for(L).to_string();
    EXPECT_EQ(p.ratio.alpha, 0.0);
    EXPECT_EQ(p.limiter.mode, LimiterMode::kGlobal);
    EXPECT_FALSE(p.ttc.enabled);
  }
  const skin::SkinLayout L1 = skin::load_layout(skinaid::testing::calib("skins/asibot5-exp1.yaml"));
  const skin::SkinLayout L2 = skin::load_layout(skinaid::testing::calib("skins/asibot5-exp2.yaml"));
  EXPECT_EQ(max_connected_inputs(L1), 22);
  EXPECT_LT(max_connected_inputs(L2), 22);
}

TEST(AidParams, StabilityConditionIsEnforced) {
  AidParams p;
  p.learning.eta = 0.02;
  p.learning.epsilon = 0.3;
  EXPECT_TRUE(p.validate().empty());  // single input: 0.02 < 0.3
  const skin::SkinLayout L = skin::load_layout(skinaid::testing::calib("skins/asibot5-exp1.yaml"));
  const std::string m = p.validate_for(L).to_string();
  EXPECT_THAT(m, HasSubstr("eta * m_conn * proximity_max^2 must be < epsilon"));
  EXPECT_THAT(m, HasSubstr("connects up to 22 proximity inputs"));
  p.learning.eta = 0.5;
  EXPECT_THAT(p.validate().to_string(), HasSubstr("eta * proximity_max^2 must be < epsilon"));
  p.learning.eta = 0.01;
  p.learning.gamma = 5.0;
  EXPECT_THAT(p.validate().to_string(), HasSubstr("gamma * epsilon must be <= 1"));
}

TEST(AidParams, EveryErrorWithItsLine) {
  const std::string path = write_temp("bad.yaml",
                                      "scenario: test\n"
                                      "learning:\n"
                                      "  gamma: -1\n"
                                      "  speed: 3\n"
                                      "ratio: {beta: 0, epsilon_k: 0}\n"
                                      "limiter: {mode: sometimes}\n"
                                      "feedback: {r_sat: 1.0, k_prox: [1, -1, 1]}\n"
                                      "inputs: {proximity: volts}\n");
  const std::string m = error_of(path);
  EXPECT_THAT(m, HasSubstr(path + ":4: learning: unknown key 'speed'"));
  EXPECT_THAT(
      m, HasSubstr(path + ":6: limiter: mode must be 'global' or 'per_link', got 'sometimes'"));
  EXPECT_THAT(m,
              HasSubstr(path + ":8: inputs: proximity must be 'normalized' or 'raw', got 'volts'"));
  const std::string fixed = write_temp("bad2.yaml",
                                       "learning:\n  gamma: -1\n  w_max: 0\n"
                                       "ratio: {beta: 0, epsilon_k: 0}\n"
                                       "feedback: {r_sat: 1.0, k_prox: [1, -1, 1]}\n");
  const std::string m2 = error_of(fixed);
  EXPECT_THAT(m2, HasSubstr(fixed + ":2: learning: gamma must be > 0, got -1"));
  EXPECT_THAT(m2, HasSubstr(fixed + ":2: learning: w_max must be > 0, got 0"));
  EXPECT_THAT(m2, HasSubstr(fixed + ":4: ratio: beta must be > 0 s/m, got 0"));
  EXPECT_THAT(m2, HasSubstr(fixed + ":4: ratio: epsilon_k must be > 0"));
  EXPECT_THAT(m2, HasSubstr(fixed + ":5: feedback: k_prox must be three values >= 0 N"));
  EXPECT_THAT(m2, HasSubstr(fixed + ":5: feedback: r_sat must be > 1, got 1"));
  EXPECT_THAT(error_of("/no/aid.yaml"), HasSubstr("/no/aid.yaml: file not found"));
}

TEST(AidParams, SsmIsOffByDefaultAndInThePapersFiles) {
  EXPECT_FALSE(AidParams{}.ssm.enabled);
  for (const char* n : {"paper-exp1", "paper-exp2", "fused-exp1"}) {
    const AidParams p = load_aid_params(skinaid::testing::calib(std::string("aid/") + n + ".yaml"));
    EXPECT_FALSE(p.ssm.enabled) << n;
  }
}

TEST(AidParams, SsmSectionLoadsWithUnitsAndRejectsBadValuesWithLines) {
  const std::string ok = write_temp("ssm_ok.yaml",
                                    "ssm:\n  enabled: true\n  sensor_period: 0.03\n"
                                    "  loop_period: 0.001\n  latency: 0.015\n"
                                    "  stop_deceleration: 2.5\n  uncertainty: 0.04\n"
                                    "  contact: false\n");
  const AidParams p = load_aid_params(ok);
  EXPECT_TRUE(p.ssm.enabled);
  EXPECT_DOUBLE_EQ(p.ssm.reaction_time(), 0.03 + 0.001 + 0.015);
  EXPECT_DOUBLE_EQ(p.ssm.measurement_age(), 0.045);
  EXPECT_DOUBLE_EQ(p.ssm.stop_deceleration, 2.5);
  EXPECT_DOUBLE_EQ(p.ssm.uncertainty, 0.04);
  EXPECT_FALSE(p.ssm.contact);
  const std::string bad = write_temp("ssm_bad.yaml",
                                     "scenario: s\nssm:\n  sensor_period: -0.01\n"
                                     "  loop_period: 0\n  latency: -1\n"
                                     "  stop_deceleration: 0\n  uncertainty: -0.1\n");
  const std::string m = error_of(bad);
  EXPECT_THAT(m, HasSubstr(bad + ":3: ssm: sensor_period must be >= 0 s, got -0.01"));
  EXPECT_THAT(m, HasSubstr(bad + ":3: ssm: loop_period must be > 0 s, got 0"));
  EXPECT_THAT(m, HasSubstr(bad + ":3: ssm: latency must be >= 0 s, got -1"));
  EXPECT_THAT(m, HasSubstr(bad + ":3: ssm: stop_deceleration must be > 0 m/s^2, got 0"));
  EXPECT_THAT(m, HasSubstr(bad + ":3: ssm: uncertainty must be >= 0 m, got -0.1"));
  const std::string keys =
      write_temp("ssm_keys.yaml", "ssm:\n  enabled: true\n  reaction_time: 0.1\n  speed: 3\n");
  const std::string mk = error_of(keys);
  EXPECT_THAT(mk, HasSubstr(keys + ":3: ssm: reaction_time is not set directly: it is "
                                   "sensor_period + loop_period + latency"));
  EXPECT_THAT(mk, HasSubstr(keys + ":4: ssm: unknown key 'speed'"));
  const std::string long_age =
      write_temp("ssm_age.yaml", "ssm:\n  loop_period: 0.0001\n  latency: 0.5\n");
  EXPECT_THAT(error_of(long_age), HasSubstr("at most 1000 loop periods"));
}
