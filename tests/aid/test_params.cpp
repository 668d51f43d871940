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
