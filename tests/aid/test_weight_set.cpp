#include "skinaid/aid/weight_set.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "skinaid/skin/layout_io.hpp"
#include "support/aid_fixtures.hpp"

using namespace skinaid;
using namespace skinaid::aid;
using ::testing::HasSubstr;

namespace {
std::filesystem::path temp_dir() {
  const auto dir = std::filesystem::temp_directory_path() / "skinaid_weights";
  std::filesystem::create_directories(dir);
  return dir;
}
WeightSet random_set(const skin::SkinLayout& L, const std::string& scenario, unsigned seed) {
  WeightSet s = empty_weight_set(L, scenario);
  s.robot = "asibot5";
  s.date = "2026-12-14T00:00:00Z";
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (auto& l : s.links) {
    for (Eigen::Index k = 0; k < l.w.rows(); ++k) {
      for (Eigen::Index j = 0; j < l.w.cols(); ++j) l.w(k, j) = u(rng) < 0.3 ? u(rng) : 0.0;
    }
  }
  return s;
}
}  // namespace

TEST(WeightSet, RoundTripIsExact) {
  const skin::SkinLayout L = skin::load_layout(skinaid::testing::calib("skins/asibot5-exp2.yaml"));
  const WeightSet a = random_set(L, "fridge", 3);
  const std::string path = (temp_dir() / "fridge.weights.yaml").string();
  save_weight_set(a, path);
  const WeightSet b = load_weight_set(path);
  EXPECT_EQ(b.scenario, "fridge");
  EXPECT_EQ(b.layout_hash, skin::layout_hash(L));
  EXPECT_EQ(b.version, kWeightFormatVersion);
  ASSERT_EQ(b.links.size(), a.links.size());
  for (std::size_t i = 0; i < a.links.size(); ++i) {
    EXPECT_EQ(b.links[i].w, a.links[i].w) << a.links[i].link;
    EXPECT_EQ(b.links[i].virtual_ids, a.links[i].virtual_ids);
  }
  EXPECT_TRUE(check_compatible(b, L).empty());
}

TEST(WeightSet, MismatchedLayoutIsRefused) {
  const skin::SkinLayout L1 = skin::load_layout(skinaid::testing::calib("skins/asibot5-exp1.yaml"));
  const skin::SkinLayout L2 = skin::load_layout(skinaid::testing::calib("skins/asibot5-exp2.yaml"));
  const WeightSet s = random_set(L1, "fridge", 4);
  const std::string m = check_compatible(s, L2).to_string();
  EXPECT_THAT(m, HasSubstr("was learned on layout 'asibot5-exp1'"));
  EXPECT_THAT(m, HasSubstr("not on layout 'asibot5-exp2'"));
  // The hash sees a moved sensor.
  skin::SkinLayout moved = L2;
  moved.links[0].proximity[0].position.x() += 1e-4;
  EXPECT_NE(skin::layout_hash(moved), skin::layout_hash(L2));
  moved = L2;
  moved.meta.description = "changed words only";
  EXPECT_EQ(skin::layout_hash(moved), skin::layout_hash(L2));
}

TEST(WeightSet, BadFilesAreRefusedWithLines) {
  const auto p = (temp_dir() / "bad.weights.yaml").string();
  std::ofstream(p)
      << "format: skinaid-weights\nversion: 2\nscenario: x\nlayout: l\nlayout_hash: h\nlinks: []\n";
  try {
    load_weight_set(p);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr(p + ":2: weight set: version 2 is not supported"));
  }
  std::ofstream(p)
      << "format: skinaid-weights\nversion: 1\nscenario: x\nlayout: l\nlayout_hash: h\n"
         "links:\n  - link: a\n    virtual: [v0]\n    proximity: [p0]\n"
         "    weights:\n      - [0, 3, 0.5]\n      - [0, 0, -1]\n";
  try {
    load_weight_set(p);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_THAT(
        e.what(),
        HasSubstr(p +
                  ":11: link 'a': entry [0.000000, 3.000000] is outside the 1 x 1 weight matrix"));
    EXPECT_THAT(e.what(), HasSubstr(p + ":12: link 'a': weights must be >= 0"));
  }
}

TEST(WeightSet, StoreHoldsOneSetPerScenario) {
  const skin::SkinLayout L = skin::load_layout(skinaid::testing::calib("skins/asibot5-exp2.yaml"));
  WeightStore store;
  store.put(random_set(L, "fridge", 1));
  store.put(random_set(L, "office", 2));
  store.put(random_set(L, "fridge", 3));  // replaces
  EXPECT_THAT(store.scenarios(), ::testing::ElementsAre("fridge", "office"));
  EXPECT_EQ(store.get("fridge").links[1].w, random_set(L, "fridge", 3).links[1].w);
  try {
    store.get("kitchen");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("no weight set for scenario 'kitchen' (have: fridge, office)"));
  }
  const auto dir = (temp_dir() / "store").string();
  std::filesystem::remove_all(dir);
  store.save_dir(dir);
  const WeightStore back = WeightStore::load_dir(dir);
  EXPECT_EQ(back.scenarios(), store.scenarios());
  EXPECT_EQ(back.get("office").links[2].w, store.get("office").links[2].w);
}

TEST(WeightSet, WeightsAboveTheAidCapAreRefusedNamingFileLineAndEntry) {
  const auto p = (temp_dir() / "capped.weights.yaml").string();
  std::ofstream(p)
      << "format: skinaid-weights\nversion: 1\nscenario: x\nlayout: l\nlayout_hash: h\n"
         "links:\n  - link: a\n    virtual: [v0, v1]\n    proximity: [p0, p1]\n"
         "    weights:\n      - [0, 1, 0.5]\n      - [1, 0, 7.25]\n";
  // The file itself is well formed (no cap of its own) ...
  EXPECT_EQ(load_weight_set(p).links[0].w(1, 0), 7.25);
  // ... but not for an aid capped at 1.
  try {
    load_weight_set(p, 1.0);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr(p + ":12: link 'a': weight [1, 0] (virtual 'v1' <- proximity "
                                        "'p0') = 7.25 exceeds the aid's weight cap "
                                        "learning.w_max = 1"));
    EXPECT_THAT(e.what(), ::testing::Not(HasSubstr(":11:")));  // 0.5 is within the cap
  }
  EXPECT_NO_THROW(load_weight_set(p, 7.25));  // at the cap is allowed
  const auto dir = (temp_dir() / "capped_store").string();
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  std::filesystem::copy_file(p, dir + "/x.weights.yaml");
  EXPECT_THROW(WeightStore::load_dir(dir, 1.0), ConfigError);
  EXPECT_NO_THROW(WeightStore::load_dir(dir));
}

TEST(WeightSet, NonFiniteWeightsAndEntriesAboveTheFilesOwnCapAreRefused) {
  const auto p = (temp_dir() / "nonfinite.weights.yaml").string();
  std::ofstream(p)
      << "format: skinaid-weights\nversion: 1\nscenario: x\nlayout: l\nlayout_hash: h\n"
         "learning: {w_max: 0.5}\n"
         "links:\n  - link: a\n    virtual: [v0, v1]\n    proximity: [p0, p1]\n"
         "    weights:\n      - [0, 1, .nan]\n      - [1, 0, .inf]\n"
         "      - [1, 1, 0.75]\n";
  try {
    load_weight_set(p);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr(p + ":12: link 'a': weight must be finite"));
    EXPECT_THAT(e.what(), HasSubstr(p + ":13: link 'a': weight must be finite"));
    EXPECT_THAT(e.what(), HasSubstr(p + ":14: link 'a': weight [1, 1] = 0.75 exceeds the file's "
                                        "own learning.w_max = 0.5"));
  }
  // Built in code (no file): the set is named instead, NaN included.
  WeightSet s;
  s.scenario = "code";
  LinkWeights lw;
  lw.link = "a";
  lw.virtual_ids = {"v0"};
  lw.proximity_ids = {"p0", "p1"};
  lw.w = Eigen::MatrixXd::Zero(1, 2);
  lw.w(0, 0) = std::nan("");
  lw.w(0, 1) = 2.0;
  s.links.push_back(lw);
  const std::string m = check_weights(s, 1.0).to_string();
  EXPECT_THAT(m, HasSubstr("weight set 'code': link 'a': weight [0, 0] (virtual 'v0' <- "
                           "proximity 'p0') = nan must be finite and >= 0"));
  EXPECT_THAT(m, HasSubstr("weight [0, 1] (virtual 'v0' <- proximity 'p1') = 2 exceeds"));
  EXPECT_TRUE(check_weights(s, 1.0).size() == 2);
}

TEST(WeightSet, SavedCapRoundTrips) {
  const skin::SkinLayout L = skin::load_layout(skinaid::testing::calib("skins/asibot5-exp2.yaml"));
  WeightSet a = random_set(L, "fridge", 5);
  a.learning.w_max = 1.0;  // random_set draws weights in [0, 1)
  const std::string path = (temp_dir() / "cap_roundtrip.weights.yaml").string();
  save_weight_set(a, path);
  const WeightSet b = load_weight_set(path, 1.0);
  EXPECT_EQ(b.learning.w_max, 1.0);
  EXPECT_EQ(b.links[1].w, a.links[1].w);
}
