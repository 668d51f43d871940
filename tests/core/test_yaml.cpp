#include "skinaid/core/yaml.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

using namespace skinaid;
using ::testing::HasSubstr;

namespace {
std::string thrown(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(Yaml, MissingFileNamesTheFile) {
  EXPECT_THAT(thrown([] { load_yaml_file("/nonexistent/params.yaml"); }),
              HasSubstr("/nonexistent/params.yaml: file not found"));
}

TEST(Yaml, MalformedYamlGivesLine) {
  const std::string msg = thrown([] { load_yaml_string("a: 1\nb: [1, 2\nc: 3\n", "p.yaml"); });
  EXPECT_THAT(msg, HasSubstr("p.yaml:"));
  EXPECT_THAT(msg, HasSubstr("malformed YAML"));
}

TEST(Yaml, ReaderCollectsEveryErrorWithLines) {
  const YAML::Node root = load_yaml_string(
      "gain: fast\n"
      "normal: [0, 0]\n"
      "count: 2.5\n"
      "typo_key: 1\n"
      "ok: 3.5\n"
      "flag: maybe\n",
      "params.yaml");
  Diagnostics d;
  YamlReader r("params.yaml", d);
  double gain = 0, okv = 0, missing = 7;
  int count = 0;
  bool flag = false;
  Eigen::Vector3d n;
  EXPECT_FALSE(r.read(root, "gain", "controller", gain));
  EXPECT_FALSE(r.read(root, "normal", "taxel 't1'", n));
  EXPECT_FALSE(r.read(root, "count", "controller", count));
  EXPECT_TRUE(r.read(root, "ok", "controller", okv));
  EXPECT_FALSE(r.read(root, "flag", "controller", flag));
  EXPECT_FALSE(r.read(root, "absent", "controller", missing));
  EXPECT_TRUE(r.read_optional(root, "absent", "controller", missing));
  r.reject_unknown_keys(root, "controller", {"gain", "normal", "count", "ok", "flag"});
  EXPECT_DOUBLE_EQ(okv, 3.5);
  EXPECT_DOUBLE_EQ(missing, 7.0);
  const std::string all = d.to_string();
  EXPECT_EQ(d.size(), 6u) << all;
  EXPECT_THAT(all, HasSubstr("params.yaml:1: controller: gain must be a number, got 'fast'"));
  EXPECT_THAT(all, HasSubstr("params.yaml:2: taxel 't1': normal must be a list of 3 numbers"));
  EXPECT_THAT(all, HasSubstr("params.yaml:3: controller: count must be an integer, got '2.5'"));
  EXPECT_THAT(all, HasSubstr("params.yaml:6: controller: flag must be true or false"));
  EXPECT_THAT(all, HasSubstr("missing required key 'absent'"));
  EXPECT_THAT(all, HasSubstr("params.yaml:4: controller: unknown key 'typo_key'"));
}

TEST(Yaml, RejectsNonFiniteNumbers) {
  const YAML::Node root = load_yaml_string("x: .nan\ny: .inf\n", "n.yaml");
  Diagnostics d;
  YamlReader r("n.yaml", d);
  double x = 0, y = 0;
  EXPECT_FALSE(r.read(root, "x", "", x));
  EXPECT_FALSE(r.read(root, "y", "", y));
  EXPECT_THAT(d.to_string(), HasSubstr("n.yaml:1: x must be finite"));
  EXPECT_THAT(d.to_string(), HasSubstr("n.yaml:2: y must be finite"));
}

TEST(Yaml, ResolveRelative) {
  EXPECT_EQ(resolve_relative("calib/skins/a.yaml", "../robots/r.urdf"), "calib/robots/r.urdf");
  EXPECT_EQ(resolve_relative("calib/skins/a.yaml", "/abs/r.urdf"), "/abs/r.urdf");
  EXPECT_EQ(format_vector(Eigen::Vector3d(0, 0.5, -1)), "[0, 0.5, -1]");
}

TEST(Yaml, DuplicateKeysAreErrorsWithTheirLine) {
  try {
    load_yaml_string("a: 1\nb:\n  c: 2\n  c: 3\n", "dup.yaml");
    FAIL() << "duplicate key accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("dup.yaml:4"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("duplicate key 'c'"), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(load_yaml_string("a: 1\nb: [{c: 1}, {c: 2}]\n", "ok.yaml"));
}

// An alias inside its own anchor makes yaml-cpp's node graph cyclic; walking it recursed until
// the stack overflowed. Found by tests/fuzz/fuzz_weight_set.
TEST(Yaml, RecursiveAliasIsAnErrorNotAStackOverflow) {
  EXPECT_THAT(thrown([] { load_yaml_string("a: &x {b: *x}\n", "loop.yaml"); }),
              HasSubstr("loop.yaml:1:"));
  EXPECT_THAT(thrown([] { load_yaml_string("a: &x [1, *x]\n", "loop.yaml"); }),
              HasSubstr("expected at most 64 levels of nesting, got more"));
  // 64 levels are fine.
  const std::string deep = std::string(63, '[') + std::string(63, ']');
  EXPECT_NO_THROW(load_yaml_string(deep, "deep.yaml"));
  EXPECT_THAT(
      thrown([] { load_yaml_string(std::string(80, '[') + std::string(80, ']'), "d.yaml"); }),
      HasSubstr("levels of nesting"));
}

// Nested aliases expand exponentially (10^7 nodes here from a few hundred bytes): refused.
TEST(Yaml, AliasExpansionIsBounded) {
  std::string text = "l0: &l0 [x, x, x, x, x, x, x, x, x, x]\n";
  for (int i = 1; i <= 7; ++i) {
    const std::string prev = "*l" + std::to_string(i - 1);
    text += "l" + std::to_string(i) + ": &l" + std::to_string(i) + " [";
    for (int k = 0; k < 10; ++k) text += (k ? ", " : "") + prev;
    text += "]\n";
  }
  EXPECT_THAT(thrown([&] { load_yaml_string(text, "laughs.yaml"); }),
              HasSubstr("expected at most 1000000 YAML nodes (aliases expanded), got more"));
}
