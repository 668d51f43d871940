// hw::HardwareSkin: the fault gate between the sensor drivers and the aid. Every fault the
// drivers report (or the gate detects: stale, stuck, non-finite) stops the read of the same
// tick, stays latched through good samples, and clears only after reinitialize() plus K good
// samples per channel. The channel file loader reports bad entries with file and line.
#define SKINAID_DEFINE_ALLOC_COUNTER
#include "skinaid/hw/hardware_skin.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "skinaid/skin/layout_io.hpp"
#include "support/aid_fixtures.hpp"
#include "support/alloc_counter.hpp"

using namespace skinaid;
using skinaid::hw::ChannelSpec;
using skinaid::hw::HardwareSkin;
using skinaid::hw::HardwareSkinParams;

namespace {

ChannelSpec spec(const std::string& signal, std::uint16_t device, std::uint16_t sensor,
                 double scale = 1.0, double offset = 0.0) {
  ChannelSpec c;
  c.signal = signal;
  c.device = device;
  c.sensor = sensor;
  c.scale = scale;
  c.offset = offset;
  return c;
}

// Two taxels on board 1, three proximity sensors on boards 1 and 2.
struct Rig {
  HardwareSkinParams params;
  Eigen::VectorXd taxels = Eigen::VectorXd::Constant(2, -1.0);
  Eigen::VectorXd prox = Eigen::VectorXd::Constant(3, -1.0);
  std::unique_ptr<HardwareSkin> skin;
  double t = 0.0;

  explicit Rig(int k = 3, int stuck = 0) {
    params.stale_after = 0.05;
    params.recovery_samples = k;
    params.stuck_samples = stuck;
    skin = std::make_unique<HardwareSkin>(
        std::vector<std::string>{"t0", "t1"}, std::vector<std::string>{"p0", "p1", "p2"},
        std::vector<ChannelSpec>{spec("p0", 1, 0), spec("p1", 1, 1), spec("p2", 2, 0),
                                 spec("t0", 1, 16, 0.01, -0.5), spec("t1", 1, 17, 0.01, -0.5)},
        params);
  }
  // One good sample on every channel at t (values vary with n so none looks stuck).
  void all_good(int n) {
    const double v = 300.0 + n;
    skin->submit(1, 0, v, Status::kOk, t);
    skin->submit(1, 1, v + 1, Status::kOk, t);
    skin->submit(2, 0, v + 2, Status::kOk, t);
    skin->submit(1, 16, 100.0 + n, Status::kOk, t);
    skin->submit(1, 17, 150.0 + n, Status::kOk, t);
  }
  Status tick() {
    t += 0.01;
    return skin->read(t, taxels, prox);
  }
};

}  // namespace

TEST(HardwareSkin, StartsNotReadyUntilKGoodSamplesPerChannel) {
  Rig r(3);
  EXPECT_EQ(r.tick(), Status::kNotReady);
  EXPECT_EQ(r.taxels, Eigen::VectorXd::Zero(2));  // zeroed while not running
  for (int n = 0; n < 2; ++n) {
    r.all_good(n);
    EXPECT_EQ(r.tick(), Status::kNotReady) << n;
  }
  // Third sample on all but one channel: still not ready.
  r.skin->submit(1, 0, 400, Status::kOk, r.t);
  r.skin->submit(1, 1, 401, Status::kOk, r.t);
  r.skin->submit(1, 16, 200, Status::kOk, r.t);
  r.skin->submit(1, 17, 250, Status::kOk, r.t);
  EXPECT_EQ(r.tick(), Status::kNotReady);
  r.skin->submit(2, 0, 402, Status::kOk, r.t);
  ASSERT_EQ(r.tick(), Status::kOk);
  EXPECT_EQ(r.skin->state(), HardwareSkin::State::kRunning);
  // Values in aid order, with each channel's scale and offset.
  EXPECT_DOUBLE_EQ(r.prox[0], 400.0);
  EXPECT_DOUBLE_EQ(r.prox[1], 401.0);
  EXPECT_DOUBLE_EQ(r.prox[2], 402.0);
  EXPECT_DOUBLE_EQ(r.taxels[0], 0.01 * 200 - 0.5);
  EXPECT_DOUBLE_EQ(r.taxels[1], 0.01 * 250 - 0.5);
}

TEST(HardwareSkin, EveryDriverFaultStopsTheSameTickAndStaysLatched) {
  for (Status fault : {Status::kNack, Status::kNoDevice, Status::kOverflow, Status::kDeviceError,
                       Status::kTimeout, Status::kStuck, Status::kIoError}) {
    SCOPED_TRACE(to_string(fault));
    Rig r(2);
    for (int n = 0; n < 2; ++n) r.all_good(n);
    ASSERT_EQ(r.tick(), Status::kOk);
    r.skin->submit(2, 0, 0.0, fault, r.t);  // the driver reports the fault
    EXPECT_EQ(r.tick(), fault);             // this very tick stops
    EXPECT_EQ(r.skin->fault().status, fault);
    EXPECT_EQ(r.skin->channel_name(r.skin->fault().channel), "p2");
    EXPECT_EQ(r.prox, Eigen::VectorXd::Zero(3));
    // Good samples do not restart it.
    for (int n = 2; n < 10; ++n) {
      r.all_good(n);
      EXPECT_EQ(r.tick(), fault) << n;
    }
    // Re-initialisation plus K good samples does.
    r.skin->reinitialize();
    EXPECT_EQ(r.tick(), Status::kNotReady);
    r.all_good(20);
    EXPECT_EQ(r.tick(), Status::kNotReady);
    r.all_good(21);
    EXPECT_EQ(r.tick(), Status::kOk);
    EXPECT_EQ(r.skin->fault().status, Status::kOk);
  }
}

TEST(HardwareSkin, FirstFaultWinsLaterOnesAreCounted) {
  Rig r(1);
  r.all_good(0);
  ASSERT_EQ(r.tick(), Status::kOk);
  r.skin->submit(1, 0, 0, Status::kOverflow, r.t);
  r.skin->submit(1, 1, 0, Status::kNack, r.t);
  EXPECT_EQ(r.tick(), Status::kOverflow);
  EXPECT_EQ(r.skin->further_faults(), 1);
}

TEST(HardwareSkin, SilenceBeyondTheTimeoutIsStale) {
  Rig r(1);
  r.all_good(0);
  ASSERT_EQ(r.tick(), Status::kOk);  // t = 0.01, samples at 0
  // Keep everything but sensor (1, 1) alive; it last spoke at t = 0.
  int n = 1;
  Status s = Status::kOk;
  while (s == Status::kOk && n < 100) {
    r.skin->submit(1, 0, 300 + n, Status::kOk, r.t);
    r.skin->submit(2, 0, 300 + n, Status::kOk, r.t);
    r.skin->submit(1, 16, 100 + n, Status::kOk, r.t);
    r.skin->submit(1, 17, 100 + n, Status::kOk, r.t);
    s = r.tick();
    ++n;
  }
  EXPECT_EQ(s, Status::kStale);
  EXPECT_EQ(r.skin->channel_name(r.skin->fault().channel), "p1");
  // Stale exactly when now - last > stale_after: sample at 0, ticks every 0.01, limit 0.05.
  EXPECT_GT(r.skin->fault().t, 0.05);
  EXPECT_LE(r.skin->fault().t, 0.0601);
}

TEST(HardwareSkin, StuckProximityValueIsAFaultAConstantTaxelIsNot) {
  Rig r(1, 5);
  r.all_good(0);
  ASSERT_EQ(r.tick(), Status::kOk);
  for (int n = 1; n < 20; ++n) {  // taxels at rest read the same value: fine
    r.skin->submit(1, 0, 300 + n, Status::kOk, r.t);
    r.skin->submit(1, 1, 300 + n, Status::kOk, r.t);
    r.skin->submit(2, 0, 300 + n, Status::kOk, r.t);
    r.skin->submit(1, 16, 0, Status::kOk, r.t);
    r.skin->submit(1, 17, 0, Status::kOk, r.t);
    ASSERT_EQ(r.tick(), Status::kOk) << n;
  }
  Status s = Status::kOk;
  int repeats = 0;
  for (; repeats < 20 && s == Status::kOk; ++repeats) {
    r.skin->submit(1, 0, 300 + repeats, Status::kOk, r.t);
    r.skin->submit(1, 1, 777, Status::kOk, r.t);  // stuck
    r.skin->submit(2, 0, 300 + repeats, Status::kOk, r.t);
    r.skin->submit(1, 16, 0, Status::kOk, r.t);
    r.skin->submit(1, 17, 0, Status::kOk, r.t);
    s = r.tick();
  }
  EXPECT_EQ(s, Status::kStuck);
  EXPECT_EQ(repeats, 6);  // the first 777 plus 5 identical repeats
  EXPECT_EQ(r.skin->channel_name(r.skin->fault().channel), "p1");
}

TEST(HardwareSkin, NonFiniteRawValueStops) {
  Rig r(1);
  r.all_good(0);
  ASSERT_EQ(r.tick(), Status::kOk);
  EXPECT_EQ(r.skin->submit(1, 17, std::numeric_limits<double>::quiet_NaN(), Status::kOk, r.t),
            Status::kNonFinite);
  EXPECT_EQ(r.tick(), Status::kNonFinite);
}

TEST(HardwareSkin, UnknownAddressIsRejectedWithoutStateChange) {
  Rig r(1);
  r.all_good(0);
  ASSERT_EQ(r.tick(), Status::kOk);
  EXPECT_EQ(r.skin->submit(9, 0, 1.0, Status::kNack, r.t), Status::kInvalidArgument);
  EXPECT_EQ(r.skin->submit(1, 5, 1.0, Status::kOk, r.t), Status::kInvalidArgument);
  EXPECT_EQ(r.skin->unknown_samples(), 2);
  EXPECT_EQ(r.tick(), Status::kOk);
}

TEST(HardwareSkin, WrongSizedOutputsAreRejectedUntouched) {
  Rig r(1);
  r.all_good(0);
  Eigen::VectorXd small = Eigen::VectorXd::Constant(1, 7.0);
  EXPECT_EQ(r.skin->read(r.t, small, r.prox), Status::kSizeMismatch);
  EXPECT_EQ(small[0], 7.0);
}

namespace {
class FailingFeeder : public hw::SampleFeeder {
 public:
  Status status = Status::kOk;
  int calls = 0;
  Status pump(HardwareSkin& skin, double now) noexcept override {
    ++calls;
    if (status == Status::kOk) {
      skin.submit(1, 0, 300 + calls, Status::kOk, now);
      skin.submit(1, 1, 300 + calls, Status::kOk, now);
      skin.submit(2, 0, 300 + calls, Status::kOk, now);
      skin.submit(1, 16, calls, Status::kOk, now);
      skin.submit(1, 17, calls, Status::kOk, now);
    }
    return status;
  }
};
}  // namespace

TEST(HardwareSkin, UpdatePumpsFeedersAndLatchesTheirFailure) {
  Rig r(2);
  FailingFeeder f;
  r.skin->add_feeder(f);
  EXPECT_EQ(r.skin->update(0.0, r.taxels, r.prox), Status::kNotReady);
  EXPECT_EQ(r.skin->update(0.01, r.taxels, r.prox), Status::kOk);
  EXPECT_EQ(f.calls, 2);
  f.status = Status::kIoError;  // the serial port went away
  EXPECT_EQ(r.skin->update(0.02, r.taxels, r.prox), Status::kIoError);
  EXPECT_EQ(r.skin->fault().channel, -1);
  f.status = Status::kOk;
  EXPECT_EQ(r.skin->update(0.03, r.taxels, r.prox), Status::kIoError);  // latched
}

TEST(HardwareSkin, UpdateAndReadDoNotAllocate) {
  Rig r(1, 100);
  FailingFeeder f;
  r.skin->add_feeder(f);
  ASSERT_EQ(r.skin->update(0.0, r.taxels, r.prox), Status::kOk);
  skinaid::testing::AllocCounter counter;
  for (int i = 1; i < 50; ++i) {
    r.skin->update(0.01 * i, r.taxels, r.prox);
  }
  r.skin->submit(2, 0, 0, Status::kNack, 1.0);
  r.skin->read(1.0, r.taxels, r.prox);
  r.skin->reinitialize();
  r.skin->update(1.01, r.taxels, r.prox);
  EXPECT_EQ(counter.count(), 0u);
}

TEST(HardwareSkin, ChannelTableErrorsAreAllListed) {
  try {
    HardwareSkin skin({"t0"}, {"p0", "p1"},
                      {spec("p0", 1, 0), spec("p0", 1, 1), spec("zz", 2, 0), spec("t0", 1, 0)},
                      HardwareSkinParams{});
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("'p0' is fed by two channels"), std::string::npos) << m;
    EXPECT_NE(m.find("unknown signal 'zz'"), std::string::npos) << m;
    EXPECT_NE(m.find("(device 1, sensor 0) is used twice"), std::string::npos) << m;
    EXPECT_NE(m.find("proximity signal 'p1' has no channel"), std::string::npos) << m;
  }
  HardwareSkinParams bad;
  bad.stale_after = 0.0;
  bad.recovery_samples = 0;
  EXPECT_EQ(bad.validate().size(), 2u);
}

namespace {
std::string write_file(const std::string& name, const std::string& text) {
  const std::string path = std::string(SKINAID_BINARY_DIR) + "/" + name;
  std::ofstream(path) << text;
  return path;
}
}  // namespace

TEST(HardwareSkinFile, AutoChannelsCoverTheShippedLayout) {
  const skin::SkinLayout layout =
      skin::load_layout(skinaid::testing::calib("skins/asibot5-exp2.yaml"));
  const hw::SignalTable signals = hw::signal_table(layout);
  const auto cfg =
      hw::load_hardware_skin(skinaid::testing::calib("hw/asibot5-exp2-boards.yaml"), signals);
  EXPECT_EQ(cfg.channels.size(), signals.taxel_names.size() + signals.proximity_names.size());
  // Board = layout link; proximity ids first on each board.
  const ChannelSpec& first_prox = cfg.channels.front();
  EXPECT_EQ(first_prox.signal, signals.proximity_names.front());
  EXPECT_EQ(first_prox.device, signals.proximity_links.front());
  EXPECT_EQ(first_prox.sensor, 0);
  HardwareSkin skin(signals.taxel_names, signals.proximity_names, cfg.channels, cfg.params);
  EXPECT_EQ(skin.channel_count(), cfg.channels.size());
}

TEST(HardwareSkinFile, BadEntriesNameFileAndLine) {
  const std::string path = write_file("bad_hw_skin.yaml",
                                      "hardware_skin:\n"
                                      "  stale_after: -1\n"
                                      "  channels:\n"
                                      "    - {signal: p0, device: 1, sensor: 0}\n"
                                      "    - {signal: p0, device: 1, sensor: 70000}\n"
                                      "    - {signal: t0, device: 1, sensr: 2}\n");
  hw::SignalTable signals;
  signals.taxel_names = {"t0"};
  signals.taxel_links = {0};
  signals.proximity_names = {"p0"};
  signals.proximity_links = {0};
  try {
    hw::load_hardware_skin(path, signals);
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("bad_hw_skin.yaml:2"), std::string::npos) << m;  // stale_after
    EXPECT_NE(m.find("bad_hw_skin.yaml:5"), std::string::npos) << m;  // sensor range
    EXPECT_NE(m.find("bad_hw_skin.yaml:6"), std::string::npos) << m;  // unknown key / missing
    EXPECT_NE(m.find("sensr"), std::string::npos) << m;
  }
  EXPECT_THROW(hw::load_hardware_skin(write_file("no_hw_skin.yaml", "other: 1\n"), signals),
               ConfigError);
}

// A file whose root is not a map (a scalar, a list) is a ConfigError, not a YAML::BadSubscript
// escaping the loader. Found by tests/fuzz/fuzz_yaml_config.
TEST(HardwareSkin, NonMapRootIsAConfigError) {
  hw::SignalTable signals;
  signals.proximity_names = {"p0"};
  signals.proximity_links = {0};
  const std::string dir = std::filesystem::temp_directory_path().string();
  for (const char* text : {"\x06\n", "just a scalar\n", "- 1\n- 2\n"}) {
    const std::string path = dir + "/non_map_hw_skin.yaml";
    std::ofstream(path) << text;
    EXPECT_THROW(hw::load_hardware_skin(path, signals), ConfigError) << text;
  }
}
