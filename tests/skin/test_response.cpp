// Tests for skinaid/skin/response.hpp: shipped calibration curves, the inverse, loop safety,
// validation and the loader's error messages.

#define SKINAID_DEFINE_ALLOC_COUNTER
#include "support/alloc_counter.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include "skinaid/skin/response.hpp"

namespace {

using skinaid::ConfigError;
using skinaid::Diagnostics;
using skinaid::SourceLoc;
using skinaid::Status;
using skinaid::skin::load_response_model;
using skinaid::skin::response_model_for_type;
using skinaid::skin::ResponseModel;
using skinaid::skin::ResponseParams;
using skinaid::skin::ResponsePoint;
using skinaid::skin::SaturationMode;
using skinaid::skin::SignalKind;

const std::string kSensorsDir = std::string(SKINAID_CALIB_DIR) + "/sensors";
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

::testing::AssertionResult Contains(const std::string& text, const std::string& part) {
  if (text.find(part) != std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "expected to find\n  " << part << "\nin\n  " << text;
}

// what() of the ConfigError thrown by f, or a marker when nothing (or something else) is thrown.
template <typename F>
std::string config_error_of(F&& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  } catch (const std::exception& e) {
    return std::string("<other exception: ") + e.what() + ">";
  }
  return "<no exception>";
}

// ---------------------------------------------------------------------------------------------
// Shipped curves
// ---------------------------------------------------------------------------------------------

struct Shipped {
  const char* type;
  SignalKind kind;
  const char* unit;
  double min_m, max_m;
  double far;  // configured no-object value
};

std::ostream& operator<<(std::ostream& os, const Shipped& s) {
  return os << s.type;
}

class ShippedCurve : public ::testing::TestWithParam<Shipped> {
 protected:
  ResponseModel model() const { return response_model_for_type(GetParam().type, kSensorsDir); }
};

TEST_P(ShippedCurve, DescribesItself) {
  const Shipped& s = GetParam();
  const ResponseModel m = model();
  EXPECT_EQ(m.type(), s.type);
  EXPECT_EQ(m.signal_kind(), s.kind);
  EXPECT_EQ(m.unit(), s.unit);
  EXPECT_DOUBLE_EQ(m.min_distance(), s.min_m);
  EXPECT_DOUBLE_EQ(m.max_distance(), s.max_m);
  EXPECT_TRUE(m.increases_when_closer());
  EXPECT_EQ(m.params().date, "2026-12-14");
  EXPECT_FALSE(m.params().produced_by.empty());
  EXPECT_FALSE(m.source().document.empty());
  EXPECT_FALSE(m.source().notes.empty());
  // Every point says where it came from.
  ASSERT_EQ(m.params().point_notes.size(), m.points().size());
  for (const std::string& note : m.params().point_notes) EXPECT_FALSE(note.empty());
  EXPECT_GE(m.noise().sd, 0.0);
  EXPECT_GE(m.noise().relative, 0.0);
}

TEST_P(ShippedCurve, PassesThroughEveryDatasheetPoint) {
  const ResponseModel m = model();
  ASSERT_GE(m.points().size(), 2u);
  for (const ResponsePoint& p : m.points()) {
    ASSERT_GE(p.distance, m.min_distance());
    ASSERT_LE(p.distance, m.max_distance());
    EXPECT_NEAR(m.signal(p.distance), p.signal, 1e-12) << "at " << p.distance << " m";
  }
}

TEST_P(ShippedCurve, StrictlyMonotoneOnValidRange) {
  const ResponseModel m = model();
  const int n = 20000;
  const double a = m.min_distance();
  const double b = m.max_distance();
  double prev = m.signal(a);
  for (int i = 1; i <= n; ++i) {
    const double d = a + (b - a) * i / n;
    const double s = m.signal(d);
    ASSERT_LT(s, prev) << "not strictly decreasing at " << d << " m";
    prev = s;
  }
}

TEST_P(ShippedCurve, NeverOvershootsBetweenPoints) {
  const ResponseModel m = model();
  const auto& p = m.points();
  for (std::size_t k = 0; k + 1 < p.size(); ++k) {
    for (int i = 0; i <= 200; ++i) {
      const double d = p[k].distance + (p[k + 1].distance - p[k].distance) * i / 200.0;
      const double s = m.signal(d);
      EXPECT_LE(s, p[k].signal + 1e-12);
      EXPECT_GE(s, p[k + 1].signal - 1e-12);
    }
  }
}

TEST_P(ShippedCurve, SaturatesAsConfigured) {
  const Shipped& s = GetParam();
  const ResponseModel m = model();
  // Closer than min: clamp to the value at min.
  EXPECT_EQ(m.near_signal(), m.signal_at_min());
  EXPECT_EQ(m.signal(m.min_distance() - 1e-6), m.signal_at_min());
  EXPECT_EQ(m.signal(0.0), m.signal_at_min());
  EXPECT_EQ(m.signal(-1.0), m.signal_at_min());
  EXPECT_EQ(m.signal(-kInf), m.signal_at_min());
  // Farther than max, +inf and NaN: the configured no-object value.
  EXPECT_EQ(m.far_signal(), s.far);
  EXPECT_EQ(m.signal(m.max_distance() + 1e-6), s.far);
  EXPECT_EQ(m.signal(10.0), s.far);
  EXPECT_EQ(m.signal(kInf), s.far);
  EXPECT_EQ(m.signal(kNaN), s.far);
  // The no-object value never looks closer than the far end of the range.
  EXPECT_LE(s.far, m.signal_at_max());
}

TEST_P(ShippedCurve, InverseRoundTripsSeededRandomDistances) {
  const ResponseModel m = model();
  std::mt19937_64 rng(20261214u);
  std::uniform_real_distribution<double> u(m.min_distance(), m.max_distance());
  for (int i = 0; i < 5000; ++i) {
    const double d = u(rng);
    double back = -1.0;
    ASSERT_EQ(m.distance(m.signal(d), back), Status::kOk) << "d = " << d;
    ASSERT_NEAR(back, d, 1e-9) << "d = " << d;
  }
  for (const double d : {m.min_distance(), m.max_distance()}) {
    double back = -1.0;
    ASSERT_EQ(m.distance(m.signal(d), back), Status::kOk);
    EXPECT_NEAR(back, d, 1e-9);
  }
  for (const ResponsePoint& p : m.points()) {
    double back = -1.0;
    ASSERT_EQ(m.distance(p.signal, back), Status::kOk);
    EXPECT_NEAR(back, p.distance, 1e-9);
  }
}

TEST_P(ShippedCurve, InverseRejectsOutOfRangeAndNonFinite) {
  const ResponseModel m = model();
  const double span = m.signal_at_min() - m.signal_at_max();
  const double sentinel = 123.0;
  double out = sentinel;
  // Stronger than anything the range produces (closer than min).
  EXPECT_EQ(m.distance(m.signal_at_min() + 1e-6 * span, out), Status::kOutOfRange);
  EXPECT_EQ(m.distance(m.signal_at_min() * 10.0 + 1.0, out), Status::kOutOfRange);
  // Weaker than the far end: includes the no-object value when it differs from it.
  EXPECT_EQ(m.distance(m.signal_at_max() - 1e-6 * span, out), Status::kOutOfRange);
  if (m.far_signal() < m.signal_at_max()) {
    EXPECT_EQ(m.distance(m.far_signal(), out), Status::kOutOfRange);
  }
  EXPECT_EQ(m.distance(kNaN, out), Status::kNonFinite);
  EXPECT_EQ(m.distance(kInf, out), Status::kNonFinite);
  EXPECT_EQ(m.distance(-kInf, out), Status::kNonFinite);
  EXPECT_EQ(out, sentinel) << "output must be left unchanged on failure";
}

TEST_P(ShippedCurve, LoopCallsDoNotAllocate) {
  const ResponseModel m = model();
  std::vector<double> ds;
  for (int i = -10; i <= 110; ++i) {
    ds.push_back(m.min_distance() + (m.max_distance() - m.min_distance()) * i / 100.0);
  }
  ds.push_back(kNaN);
  double sink = 0.0;
  std::size_t allocations = 0;
  {
    skinaid::testing::AllocCounter counter;
    for (const double d : ds) {
      const double s = m.signal(d);
      double back = 0.0;
      if (m.distance(s, back) == Status::kOk) sink += back;
      sink += m.noise_sd(s);
    }
    (void)m.distance(kNaN, sink);
    allocations = counter.count();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_TRUE(std::isfinite(sink));
}

INSTANTIATE_TEST_SUITE_P(
    Sensors, ShippedCurve,
    ::testing::Values(Shipped{"GP2D120", SignalKind::kAnalogVoltage, "V", 0.04, 0.40, 0.30},
                      Shipped{"TCND5000", SignalKind::kPhotocurrent, "1", 0.006, 0.050, 0.0},
                      Shipped{"Si1143", SignalKind::kCounts, "counts", 0.05, 0.40, 256.0}),
    [](const ::testing::TestParamInfo<Shipped>& param_info) {
      return std::string(param_info.param.type);
    });

TEST(ResponseModel, LoopApiIsNoexcept) {
  const ResponseModel* m = nullptr;
  double d = 0.0;
  static_assert(noexcept(m->signal(0.1)), "signal() must be noexcept");
  static_assert(noexcept(m->distance(1.0, d)), "distance() must be noexcept");
  static_assert(noexcept(m->noise_sd(1.0)), "noise_sd() must be noexcept");
  (void)m;
  (void)d;
}

TEST(ResponseModel, GP2D120SpotValues) {
  const ResponseModel m = response_model_for_type("GP2D120", kSensorsDir);
  // Data sheet typicals (4 cm and 30 cm) and the no-object floor.
  EXPECT_DOUBLE_EQ(m.signal(0.04), 2.65);
  EXPECT_DOUBLE_EQ(m.signal(0.30), 0.40);
  EXPECT_DOUBLE_EQ(m.signal(0.50), 0.30);
  double d = 0.0;
  ASSERT_EQ(m.distance(1.30, d), Status::kOk);
  EXPECT_NEAR(d, 0.10, 1e-9);
}

// ---------------------------------------------------------------------------------------------
// Built in code: interpolation, noise, validation
// ---------------------------------------------------------------------------------------------

ResponseParams simple_params() {
  ResponseParams p;
  p.type = "TESTIR";
  p.kind = SignalKind::kAnalogVoltage;
  p.unit = "V";
  p.points = {{0.04, 2.6}, {0.10, 1.3}, {0.20, 0.7}, {0.30, 0.4}};
  p.range_min = 0.04;
  p.range_max = 0.30;
  p.saturation.far_mode = SaturationMode::kValue;
  p.saturation.far_value = 0.1;
  p.noise.sd = 0.01;
  p.noise.relative = 0.02;
  return p;
}

TEST(ResponseModel, TwoPointsGiveAStraightLine) {
  ResponseParams p = simple_params();
  p.points = {{0.1, 2.0}, {0.3, 1.0}};
  p.range_min = 0.1;
  p.range_max = 0.3;
  const ResponseModel m(p);
  EXPECT_NEAR(m.signal(0.2), 1.5, 1e-15);
  EXPECT_NEAR(m.signal(0.15), 1.75, 1e-15);
}

TEST(ResponseModel, NoOvershootOnStepLikeData) {
  // Data a natural cubic spline would overshoot: flat, sharp drop, flat.
  ResponseParams p = simple_params();
  p.points = {{0.01, 10.0}, {0.02, 9.99}, {0.03, 1.0}, {0.04, 0.99}, {0.05, 0.98}};
  p.range_min = 0.01;
  p.range_max = 0.05;
  p.saturation.far_value = 0.0;
  const ResponseModel m(p);
  double prev = m.signal(0.01);
  for (int i = 1; i <= 4000; ++i) {
    const double s = m.signal(0.01 + 0.04 * i / 4000.0);
    ASSERT_LT(s, prev);
    ASSERT_LE(s, 10.0);
    ASSERT_GE(s, 0.98);
    prev = s;
  }
}

TEST(ResponseModel, IncreasingCurveIsSupported) {
  ResponseParams p = simple_params();
  p.points = {{0.1, 1.0}, {0.2, 2.0}, {0.4, 3.0}};
  p.range_min = 0.1;
  p.range_max = 0.4;
  p.saturation.far_mode = SaturationMode::kClamp;
  p.saturation.near_mode = SaturationMode::kValue;
  p.saturation.near_value = 0.0;
  const ResponseModel m(p);
  EXPECT_FALSE(m.increases_when_closer());
  EXPECT_EQ(m.signal(0.05), 0.0);
  EXPECT_EQ(m.signal(1.0), 3.0);
  double d = 0.0;
  ASSERT_EQ(m.distance(m.signal(0.3), d), Status::kOk);
  EXPECT_NEAR(d, 0.3, 1e-9);
}

TEST(ResponseModel, NonMonotonePointsOutsideTheValidRangeAreAllowed) {
  ResponseParams p = simple_params();
  // The fold-back below the usable range (like the TCND5000 below 6 mm) may be recorded.
  p.points.insert(p.points.begin(), ResponsePoint{0.01, 1.0});
  const ResponseModel m(p);
  EXPECT_DOUBLE_EQ(m.signal(0.04), 2.6);
  EXPECT_DOUBLE_EQ(m.signal(0.02), 2.6);  // clamped, not the fold-back
}

TEST(ResponseModel, NoiseSd) {
  const ResponseModel m(simple_params());
  EXPECT_DOUBLE_EQ(m.noise_sd(0.0), 0.01);
  EXPECT_NEAR(m.noise_sd(2.0), std::sqrt(0.01 * 0.01 + 0.04 * 0.04), 1e-15);
  EXPECT_TRUE(std::isnan(m.noise_sd(kNaN)));
}

TEST(ResponseParamsValidate, ValidParamsHaveNoErrors) {
  EXPECT_TRUE(simple_params().validate(SourceLoc{"<test>", 0, 0}).empty());
}

TEST(ResponseParamsValidate, CollectsEveryError) {
  ResponseParams p = simple_params();
  p.type = "";
  p.unit = "";
  p.points = {{0.10, 1.0}, {0.05, 2.0}, {0.20, kNaN}, {-0.3, 1.0}};
  p.range_min = -0.1;
  p.range_max = -0.2;
  p.noise.sd = -1.0;
  p.noise.relative = kNaN;
  p.materials = {{"black", 0.0, -1.0}, {"black", 1.0, 1.0}};
  p.date = "14.12.2026";
  const Diagnostics d = p.validate(SourceLoc{"where.yaml", 7, 0});
  const std::string all = d.to_string();
  EXPECT_TRUE(Contains(all, "where.yaml:7: sensor: type name must be a non-empty identifier"));
  EXPECT_TRUE(Contains(all, "signal: unit must not be empty"));
  EXPECT_TRUE(Contains(all, "points[1]: distances must increase strictly, got 0.05 m after 0.1 m"));
  EXPECT_TRUE(Contains(all, "points[2]: distance and signal must be finite, got [0.2, nan]"));
  EXPECT_TRUE(Contains(all, "points[3]: distance must be >= 0 m, got -0.3"));
  EXPECT_TRUE(Contains(all, "valid_range: min must be > 0 m, got [-0.1, -0.2]"));
  EXPECT_TRUE(Contains(all, "valid_range: max must be greater than min, got [-0.1, -0.2]"));
  EXPECT_TRUE(Contains(all, "noise: sd must be a finite number >= 0, got -1"));
  EXPECT_TRUE(Contains(all, "noise: relative must be a finite number >= 0, got nan"));
  EXPECT_TRUE(Contains(all, "materials 'black': signal_scale must be a finite number > 0, got 0"));
  EXPECT_TRUE(Contains(all, "materials 'black': noise_scale must be a finite number >= 0, got -1"));
  EXPECT_TRUE(Contains(all, "materials 'black': names must be unique"));
  EXPECT_TRUE(Contains(all, "date: expected YYYY-MM-DD, got '14.12.2026'"));
  EXPECT_EQ(d.size(), 14u) << all;
}

TEST(ResponseParamsValidate, TooFewPoints) {
  ResponseParams p = simple_params();
  p.points = {{0.1, 1.0}};
  const std::string all = p.validate(SourceLoc{"f.yaml", 3, 0}).to_string();
  EXPECT_TRUE(
      Contains(all, "f.yaml:3: points: expected at least 2 [distance_m, signal] points, got 1"));
}

TEST(ResponseParamsValidate, NonMonotoneSignalInRange) {
  ResponseParams p = simple_params();
  p.points[2].signal = 1.5;  // 2.6, 1.3, 1.5, 0.4: bump at 0.20 m
  const std::string all = p.validate(SourceLoc{}).to_string();
  EXPECT_TRUE(Contains(all,
                       "points[2]: signal must be strictly decreasing with distance over "
                       "valid_range [0.04, 0.3] m (as between its ends), got 1.5 at 0.2 m "
                       "after 1.3 at 0.1 m"));
}

TEST(ResponseParamsValidate, FlatSegmentIsNotStrictlyMonotone) {
  ResponseParams p = simple_params();
  p.points[2].signal = 1.3;
  const std::string all = p.validate(SourceLoc{}).to_string();
  EXPECT_TRUE(Contains(all, "points[2]: signal must be strictly decreasing"));
}

TEST(ResponseParamsValidate, RangeOutsidePoints) {
  ResponseParams p = simple_params();
  p.range_max = 0.5;
  const std::string all = p.validate(SourceLoc{}).to_string();
  EXPECT_TRUE(Contains(all,
                       "valid_range: must lie within the points' distances [0.04, 0.3] m, "
                       "got [0.04, 0.5]"));
}

TEST(ResponseParamsValidate, SaturationMustKeepTheTrend) {
  ResponseParams p = simple_params();
  p.saturation.far_value = 0.5;  // above the 0.4 V at max: would look closer than max
  p.saturation.near_mode = SaturationMode::kValue;
  p.saturation.near_value = 2.0;  // below the 2.6 V at min
  const std::string all = p.validate(SourceLoc{}).to_string();
  EXPECT_TRUE(Contains(all,
                       "saturation: far (no-object value) must be <= the signal at "
                       "valid_range max (0.4 V) to keep the response monotone, got 0.5"));
  EXPECT_TRUE(Contains(all,
                       "saturation: near must be >= the signal at valid_range min (2.6 V) "
                       "to keep the response monotone, got 2"));
}

TEST(ResponseModel, ConstructorThrowsOnInvalidParams) {
  ResponseParams p = simple_params();
  p.range_min = 0.3;
  p.range_max = 0.1;
  const std::string what = config_error_of([&] { ResponseModel m(p); });
  EXPECT_TRUE(Contains(what, "invalid response model 'TESTIR'"));
  EXPECT_TRUE(Contains(what, "<code>: valid_range: max must be greater than min, got [0.3, 0.1]"));
}

// ---------------------------------------------------------------------------------------------
// Loader errors
// ---------------------------------------------------------------------------------------------

const char* const kGoodYaml =
    "# test response model\n"
    "sensor: TESTIR\n"
    "signal: {kind: analog_voltage, unit: V}\n"
    "source: {document: unit test, notes: synthetic}\n"
    "points:\n"
    "  - [0.04, 2.6, first]\n"
    "  - [0.10, 1.3]\n"
    "  - [0.20, 0.7]\n"
    "  - [0.30, 0.4]\n"
    "valid_range: [0.04, 0.30]\n"
    "saturation: {near: clamp, far: 0.3}\n"
    "noise: {sd: 0.01, relative: 0.0}\n"
    "units: {distance: m, signal: V}\n"
    "produced_by: test_response.cpp\n"
    "date: 2026-12-14\n";

class LoaderErrors : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = std::filesystem::temp_directory_path() /
           ("skinaid_test_response_" + std::string(info->name()));
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::string write(const std::string& name, const std::string& text) const {
    const std::string path = (dir_ / name).string();
    std::ofstream(path) << text;
    return path;
  }
  // The good file with one line replaced (the line must exist).
  static std::string replace(const std::string& from, const std::string& to) {
    std::string text = kGoodYaml;
    const auto at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) text.replace(at, from.size(), to);
    return text;
  }
  // 1-based line of the first line containing `marker`.
  static int line_of(const std::string& text, const std::string& marker) {
    std::istringstream in(text);
    std::string line;
    for (int n = 1; std::getline(in, line); ++n) {
      if (line.find(marker) != std::string::npos) return n;
    }
    ADD_FAILURE() << "marker not found: " << marker;
    return -1;
  }
  static std::string at(const std::string& path, int line) {
    return path + ":" + std::to_string(line) + ": ";
  }

  std::filesystem::path dir_;
};

TEST_F(LoaderErrors, GoodFileLoads) {
  const std::string path = write("good.yaml", kGoodYaml);
  const ResponseModel m = load_response_model(path);
  EXPECT_EQ(m.type(), "TESTIR");
  ASSERT_EQ(m.params().point_notes.size(), 4u);
  EXPECT_EQ(m.params().point_notes[0], "first");
  EXPECT_EQ(m.params().point_notes[1], "");
  EXPECT_EQ(m.far_signal(), 0.3);
}

TEST_F(LoaderErrors, MissingFile) {
  const std::string path = (dir_ / "nope.yaml").string();
  const std::string what = config_error_of([&] { load_response_model(path); });
  EXPECT_TRUE(Contains(what, path + ": file not found"));
}

TEST_F(LoaderErrors, MalformedYaml) {
  const std::string text = replace("valid_range: [0.04, 0.30]\n", "valid_range: [0.04, 0.30\n");
  const std::string path = write("malformed.yaml", text);
  const std::string what = config_error_of([&] { load_response_model(path); });
  EXPECT_TRUE(Contains(what, path + ":"));
  EXPECT_TRUE(Contains(what, ": malformed YAML: "));
  // The parser names a line inside the file.
  const auto colon = what.find(':', path.size());
  ASSERT_EQ(colon, path.size());
  const int line = std::atoi(what.c_str() + colon + 1);
  EXPECT_GE(line, line_of(text, "valid_range"));
}

TEST_F(LoaderErrors, NonMonotonePoints) {
  const std::string text = replace("  - [0.20, 0.7]\n", "  - [0.20, 1.5]\n");
  const std::string path = write("bump.yaml", text);
  const std::string what = config_error_of([&] { load_response_model(path); });
  EXPECT_TRUE(Contains(what, "invalid response model file '" + path + "' (1 error)"));
  EXPECT_TRUE(Contains(what, at(path, line_of(text, "[0.20, 1.5]")) +
                                 "points[2]: signal must be strictly decreasing with distance "
                                 "over valid_range [0.04, 0.3] m (as between its ends), got 1.5 "
                                 "at 0.2 m after 1.3 at 0.1 m"));
}

TEST_F(LoaderErrors, NonIncreasingDistances) {
  const std::string text = replace("  - [0.20, 0.7]\n", "  - [0.08, 0.7]\n");
  const std::string path = write("order.yaml", text);
  const std::string what = config_error_of([&] { load_response_model(path); });
  EXPECT_TRUE(Contains(what, at(path, line_of(text, "[0.08, 0.7]")) +
                                 "points[2]: distances must increase strictly, got 0.08 m after "
                                 "0.1 m"));
}

TEST_F(LoaderErrors, NegativeRange) {
  const std::string text = replace("valid_range: [0.04, 0.30]", "valid_range: [-0.04, 0.30]");
  const std::string path = write("negative.yaml", text);
  const std::string what = config_error_of([&] { load_response_model(path); });
  EXPECT_TRUE(Contains(what, at(path, line_of(text, "valid_range")) +
                                 "valid_range: min must be > 0 m, got [-0.04, 0.3]"));
}

TEST_F(LoaderErrors, InvertedRangeAndWrongLength) {
  {
    const std::string text = replace("valid_range: [0.04, 0.30]", "valid_range: [0.30, 0.04]");
    const std::string path = write("inverted.yaml", text);
    const std::string what = config_error_of([&] { load_response_model(path); });
    EXPECT_TRUE(Contains(what, at(path, line_of(text, "valid_range")) +
                                   "valid_range: max must be greater than min, got [0.3, 0.04]"));
  }
  {
    const std::string text = replace("valid_range: [0.04, 0.30]", "valid_range: [0.04]");
    const std::string path = write("short.yaml", text);
    const std::string what = config_error_of([&] { load_response_model(path); });
    EXPECT_TRUE(Contains(what, at(path, line_of(text, "valid_range")) +
                                   "valid_range: expected [min_m, max_m], got a list of 1"));
  }
}

TEST_F(LoaderErrors, UnknownKeys) {
  const std::string text = replace("noise: {sd: 0.01, relative: 0.0}\n",
                                   "noise: {sd: 0.01, relativ: 0.0}\ncolour: red\n");
  const std::string path = write("unknown.yaml", text);
  const std::string what = config_error_of([&] { load_response_model(path); });
  EXPECT_TRUE(
      Contains(what, at(path, line_of(text, "colour")) +
                         "response model: unknown key 'colour' (expected one of: sensor, "));
  EXPECT_TRUE(Contains(what, at(path, line_of(text, "relativ:")) +
                                 "noise: unknown key 'relativ' (expected one of: sd, relative)"));
}

TEST_F(LoaderErrors, MissingKeys) {
  const std::string text = replace("noise: {sd: 0.01, relative: 0.0}\n", "");
  const std::string path = write("missing.yaml", text);
  const std::string what = config_error_of([&] { load_response_model(path); });
  // Reported at the top-level map, which starts at the first key.
  EXPECT_TRUE(Contains(
      what, at(path, line_of(text, "sensor:")) + "response model: missing required key 'noise'"));
  {
    const std::string t2 =
        replace("signal: {kind: analog_voltage, unit: V}", "signal: {kind: analog_voltage}");
    const std::string p2 = write("missing_unit.yaml", t2);
    const std::string w2 = config_error_of([&] { load_response_model(p2); });
    EXPECT_TRUE(
        Contains(w2, at(p2, line_of(t2, "signal:")) + "signal: missing required key 'unit'"));
  }
}

TEST_F(LoaderErrors, BadValues) {
  std::string text = replace("kind: analog_voltage", "kind: voltage");
  text.replace(text.find("far: 0.3"), 8, "far: none");
  text.replace(text.find("  - [0.10, 1.3]"), 15, "  - [0.10, 1.3, a, b]");
  text.replace(text.find("signal: V}\nproduced"), 9, "signal: mV");
  const std::string path = write("values.yaml", text);
  const std::string what = config_error_of([&] { load_response_model(path); });
  EXPECT_TRUE(Contains(what, "(4 errors)"));
  EXPECT_TRUE(Contains(what, at(path, line_of(text, "kind:")) +
                                 "signal: kind must be one of analog_voltage, photocurrent, "
                                 "counts, depth_proximity; got 'voltage'"));
  EXPECT_TRUE(Contains(what, at(path, line_of(text, "far: none")) +
                                 "saturation: far must be 'clamp' or a finite number, got 'none'"));
  EXPECT_TRUE(Contains(what, at(path, line_of(text, "[0.10, 1.3, a, b]")) +
                                 "points[1]: expected [distance_m, signal] or [distance_m, signal, "
                                 "note], got a list of 4"));
  EXPECT_TRUE(Contains(what, at(path, line_of(text, "units:")) +
                                 "units: signal must match signal.unit 'V', got 'mV'"));
}

TEST_F(LoaderErrors, NonNumericPoint) {
  const std::string text = replace("  - [0.20, 0.7]", "  - [0.20, high]");
  const std::string path = write("nan_point.yaml", text);
  const std::string what = config_error_of([&] { load_response_model(path); });
  EXPECT_TRUE(Contains(
      what, at(path, line_of(text, "high")) + "points[2]: signal must be a number, got 'high'"));
}

TEST_F(LoaderErrors, EveryProblemInOnePass) {
  std::string text = replace("valid_range: [0.04, 0.30]", "valid_range: [0.04, 0.20]");
  text.replace(text.find("sd: 0.01"), 8, "sd: -0.01");
  text += "extra: 1\n";
  text.replace(text.find("  - [0.20, 0.7]"), 15, "  - [0.20, 1.4]");
  const std::string path = write("many.yaml", text);
  const std::string what = config_error_of([&] { load_response_model(path); });
  EXPECT_TRUE(Contains(what, "(3 errors)"));
  EXPECT_TRUE(Contains(what, at(path, line_of(text, "extra")) + "response model: unknown key"));
  EXPECT_TRUE(Contains(what, at(path, line_of(text, "[0.20, 1.4]")) + "points[2]: signal must be"));
  EXPECT_TRUE(Contains(what, at(path, line_of(text, "noise:")) +
                                 "noise: sd must be a finite number >= 0, got -0.01"));
}

TEST_F(LoaderErrors, ResponseModelForTypeIsCaseInsensitive) {
  for (const char* t : {"GP2D120", "gp2d120", "Gp2D120"}) {
    EXPECT_EQ(response_model_for_type(t, kSensorsDir).type(), "GP2D120");
  }
  EXPECT_EQ(response_model_for_type("si1143", kSensorsDir).type(), "Si1143");
  EXPECT_EQ(response_model_for_type("TCND5000", kSensorsDir).type(), "TCND5000");
}

TEST_F(LoaderErrors, ResponseModelForUnknownTypeListsKnownFiles) {
  const std::string what =
      config_error_of([&] { response_model_for_type("VL53L0X", kSensorsDir); });
  EXPECT_TRUE(Contains(what, "no response model for sensor type 'VL53L0X': expected file '" +
                                 kSensorsDir + "/vl53l0x.yaml'"));
  EXPECT_TRUE(Contains(what, "gp2d120.yaml, si1143.yaml, tcnd5000.yaml"));
  const std::string bad =
      config_error_of([&] { response_model_for_type("../gp2d120", kSensorsDir); });
  EXPECT_TRUE(Contains(bad, "sensor type must be a plain name"));
}

TEST_F(LoaderErrors, ResponseModelForTypeChecksTheSensorName) {
  const std::string path = write("otherir.yaml", kGoodYaml);
  const std::string what =
      config_error_of([&] { response_model_for_type("OTHERIR", dir_.string()); });
  EXPECT_TRUE(Contains(what, at(path, line_of(kGoodYaml, "sensor:")) +
                                 "sensor must be 'OTHERIR' to match the file name, got 'TESTIR'"));
}

}  // namespace

TEST(DepthResponse, ShippedDepthInputModelIsLinearFromContactTo30cm) {
  const ResponseModel m = response_model_for_type("depth", kSensorsDir);
  EXPECT_EQ(m.signal_kind(), SignalKind::kDepthProximity);
  EXPECT_STREQ(to_string(m.signal_kind()), "depth_proximity");
  SignalKind k = SignalKind::kCounts;
  EXPECT_TRUE(parse_signal_kind("depth_proximity", k));
  EXPECT_EQ(k, SignalKind::kDepthProximity);
  EXPECT_DOUBLE_EQ(m.signal(0.0), 1.0);  // contact: full input
  EXPECT_NEAR(m.signal(0.15), 0.5, 1e-3);
  EXPECT_NEAR(m.signal(0.24), 0.2, 1e-3);
  EXPECT_DOUBLE_EQ(m.signal(std::numeric_limits<double>::infinity()), 0.0);  // nothing seen
  EXPECT_DOUBLE_EQ(m.signal(0.5), 0.0);
  EXPECT_TRUE(m.increases_when_closer());
}
