// Si1143 sensors on I2C for the robot station (si1143_skin.hpp).
#include "si1143_skin.hpp"

#include <cmath>
#include <cstdio>

#include "skinaid/core/yaml.hpp"

namespace skinaid::net {

namespace {

std::string hex(int v) {
  char b[8];
  std::snprintf(b, sizeof b, "0x%02X", v & 0xFF);
  return b;
}

std::string where_of(const Si1143DeviceSpec& d) {
  std::string s = "Si1143 device " + std::to_string(d.device) + " (";
  if (d.mux >= 0) return s + "mux " + hex(d.mux) + " channel " + std::to_string(d.channel) + ")";
  return s + "on the adapter)";
}

bool read_address(YamlReader& r, const YAML::Node& m, const char* key, const std::string& ctx,
                  int lo, int hi, int& out) {
  if (!r.read(m, key, ctx, out)) return false;
  if (out < lo || out > hi) {
    r.error(m[key], ctx,
            std::string(key) + " must be " + hex(lo) + ".." + hex(hi) + ", got " + hex(out));
    return false;
  }
  return true;
}

}  // namespace

Si1143MapSpec load_si1143_map(const std::string& path, const hw::HardwareSkinConfig& config,
                              const std::vector<std::string>& proximity_names) {
  const YAML::Node root = load_yaml_file(path);
  Diagnostics diag;
  YamlReader r(path, diag);
  Si1143MapSpec out;
  const YAML::Node s = root["si1143"];
  if (!s) {
    diag.add(r.loc(root),
             "a skin map for source si1143 needs a top-level 'si1143:' section (muxes, defaults, "
             "devices: which Si1143 is on which mux channel)");
    diag.throw_if_any("invalid Si1143 map " + path);
  }
  if (!r.expect_map(s, "si1143")) diag.throw_if_any("invalid Si1143 map " + path);
  r.reject_unknown_keys(s, "si1143", {"muxes", "defaults", "devices"});
  if (const YAML::Node m = s["muxes"]) {
    if (r.expect_sequence(m, "si1143.muxes")) {
      for (const YAML::Node& a : m) {
        int v = -1;
        try {
          v = a.as<int>();
        } catch (const YAML::Exception&) {
        }
        if (v < 0x70 || v > 0x77) {
          r.error(a, "si1143.muxes", "a TCA9548A address must be 0x70..0x77");
          continue;
        }
        for (std::uint8_t e : out.muxes)
          if (e == v) r.error(a, "si1143.muxes", "mux " + hex(v) + " listed twice");
        out.muxes.push_back(static_cast<std::uint8_t>(v));
      }
    }
  }
  hw::Si1143Config& d = out.defaults;
  if (const YAML::Node df = s["defaults"]) {
    if (r.expect_map(df, "si1143.defaults")) {
      r.reject_unknown_keys(df, "si1143.defaults",
                            {"meas_period", "led_current", "ps_adc_gain", "stuck_samples",
                             "part_id", "command_timeout", "sample_timeout"});
      r.read_optional(df, "meas_period", "si1143.defaults", d.meas_period);
      r.read_optional(df, "command_timeout", "si1143.defaults", d.command_timeout);
      r.read_optional(df, "sample_timeout", "si1143.defaults", d.sample_timeout);
      r.read_optional(df, "stuck_samples", "si1143.defaults", d.stuck_samples);
      if (r.read_optional(df, "led_current", "si1143.defaults", out.led_code) &&
          (out.led_code < 1 || out.led_code > 15))
        r.error(df["led_current"], "si1143.defaults",
                "led_current must be an LED drive code 1..15, got " + std::to_string(out.led_code));
      int gain = 0;
      if (r.read_optional(df, "ps_adc_gain", "si1143.defaults", gain)) {
        if (gain < 0 || gain > 5)
          r.error(df["ps_adc_gain"], "si1143.defaults",
                  "ps_adc_gain must be 0..5, got " + std::to_string(gain));
        else
          d.ps_adc_gain = static_cast<std::uint8_t>(gain);
        d.ps_adc_recovery = static_cast<std::uint8_t>(7 - std::min(std::max(gain, 0), 5));
      }
      int part = d.expected_part_id;
      if (r.read_optional(df, "part_id", "si1143.defaults", part)) {
        if (part != 0 && (part < 0x41 || part > 0x43))
          r.error(df["part_id"], "si1143.defaults",
                  "part_id must be 0x41..0x43 or 0 (any), got " + hex(part));
        else
          d.expected_part_id = static_cast<std::uint8_t>(part);
      }
    }
  }
  const YAML::Node dev = s["devices"];
  if (!dev) {
    r.error(s, "si1143", "'devices' is required (a list of {device, mux, channel})");
  } else if (r.expect_sequence(dev, "si1143.devices")) {
    for (const YAML::Node& n : dev) {
      const std::string ctx = "si1143 device";
      if (!r.expect_map(n, ctx)) continue;
      r.reject_unknown_keys(n, ctx, {"device", "mux", "channel"});
      Si1143DeviceSpec e;
      e.where = r.loc(n);
      int id = -1;
      if (r.read(n, "device", ctx, id) && (id < 0 || id > 65535))
        r.error(n["device"], ctx, "device must be 0..65535, got " + std::to_string(id));
      e.device = static_cast<std::uint16_t>(std::max(0, std::min(id, 65535)));
      if (n["mux"]) {
        if (n["mux"].IsScalar() && n["mux"].as<std::string>() == "none") {
          e.mux = -1;
        } else if (read_address(r, n, "mux", ctx, 0x70, 0x77, e.mux)) {
          bool listed = false;
          for (std::uint8_t m : out.muxes) listed = listed || m == e.mux;
          if (!listed) r.error(n["mux"], ctx, "mux " + hex(e.mux) + " is not in si1143.muxes");
        }
      }
      if (e.mux >= 0) {
        if (r.read(n, "channel", ctx, e.channel) && (e.channel < 0 || e.channel > 7))
          r.error(n["channel"], ctx, "channel must be 0..7, got " + std::to_string(e.channel));
      } else if (n["channel"]) {
        r.error(n["channel"], ctx, "channel needs a mux");
      }
      for (const Si1143DeviceSpec& o : out.devices) {
        if (o.device == e.device)
          r.error(n, ctx, "device " + std::to_string(e.device) + " listed twice");
        if (o.mux == e.mux && (e.mux < 0 || o.channel == e.channel))
          r.error(n, ctx,
                  "one Si1143 per bus segment: " + where_of(o) +
                      " is already there (every Si1143 answers at 0x5A after a reset)");
      }
      out.devices.push_back(e);
    }
  }
  // The channels: proximity signals only, each on a listed device's PS channel 0..2.
  for (const hw::ChannelSpec& c : config.channels) {
    int sig = -1;
    for (std::size_t i = 0; i < proximity_names.size(); ++i)
      if (proximity_names[i] == c.signal) sig = static_cast<int>(i);
    if (sig < 0) {
      diag.add(c.where, "channel " + c.signal +
                            ": Si1143 sensors feed proximity signals only (taxels are not on the "
                            "I2C bus)");
      continue;
    }
    if (c.sensor > 2) {
      diag.add(c.where, "channel " + c.signal + ": sensor must be a PS channel 0..2, got " +
                            std::to_string(c.sensor));
      continue;
    }
    Si1143DeviceSpec* e = nullptr;
    for (Si1143DeviceSpec& o : out.devices)
      if (o.device == c.device) e = &o;
    if (e == nullptr) {
      diag.add(c.where, "channel " + c.signal + ": device " + std::to_string(c.device) +
                            " is not in si1143.devices");
      continue;
    }
    e->ps[c.sensor] = true;
    e->signal[c.sensor] = sig;
  }
  for (const Si1143DeviceSpec& e : out.devices)
    if (!e.ps[0] && !e.ps[1] && !e.ps[2])
      diag.add(e.where, where_of(e) + " feeds no channel of hardware_skin.channels");
  if (diag.empty()) {
    hw::Si1143Config c = d;
    c.ps_enabled = {true, true, true};
    c.led_current = {static_cast<std::uint8_t>(out.led_code),
                     static_cast<std::uint8_t>(out.led_code),
                     static_cast<std::uint8_t>(out.led_code)};
    diag.append(c.validate(r.loc(s)));
  }
  diag.throw_if_any("invalid Si1143 map " + path);
  return out;
}

// ---- emulated bench --------------------------------------------------------------------------

Si1143Bench::Si1143Bench(const Si1143MapSpec& spec, const skin::ResponseModel& model,
                         std::uint64_t seed)
    : bus_(&clock_), devices_(spec.devices) {
  for (std::uint8_t a : spec.muxes) {
    muxes_.push_back(std::make_unique<hw::Tca9548aEmulator>(a));
    bus_.attach(*muxes_.back());
  }
  for (std::size_t i = 0; i < spec.devices.size(); ++i) {
    const Si1143DeviceSpec& d = spec.devices[i];
    hw::Si1143EmulatorConfig ec;
    ec.seed = seed + 7919 * i;
    ec.model_led_current_ma = spec.defaults.model_led_current_ma;
    emulators_.push_back(std::make_unique<hw::Si1143Emulator>(clock_, model, ec));
    hw::Si1143Emulator& emu = *emulators_.back();
    if (d.mux < 0) {
      bus_.attach(emu);
    } else {
      for (std::size_t m = 0; m < spec.muxes.size(); ++m)
        if (spec.muxes[m] == d.mux) muxes_[m]->channel(d.channel).attach(emu);
    }
  }
}

void Si1143Bench::set_distances(const Eigen::VectorXd& distance_by_signal) noexcept {
  for (std::size_t i = 0; i < devices_.size(); ++i)
    for (int c = 0; c < 3; ++c) {
      const int s = devices_[i].signal[static_cast<std::size_t>(c)];
      if (s >= 0 && s < distance_by_signal.size())
        (void)emulators_[i]->set_distance(c, distance_by_signal[s]);
    }
}

void Si1143Bench::inject_nack(bool on) noexcept {
  for (auto& e : emulators_) e->inject_nack(on);
}

// ---- drivers ---------------------------------------------------------------------------------

// One device's view of the bus: every other mux off, its own mux on its channel, then the
// transfer on the adapter (a device on the adapter itself: all muxes off).
class Si1143Rig::DeviceBus final : public hw::I2cBus {
 public:
  DeviceBus(hw::I2cBus& root, std::vector<hw::I2cMux*> muxes, hw::I2cMux* own, int channel)
      : root_(root),
        muxes_(std::move(muxes)),
        own_(own),
        mask_(static_cast<std::uint8_t>(own ? 1u << channel : 0u)) {}
  Status transfer(hw::I2cMessage* messages, std::size_t count) noexcept override {
    for (hw::I2cMux* m : muxes_) {
      if (m == own_) continue;
      const Status st = m->select(0);
      if (st != Status::kOk) return st;
    }
    if (own_ != nullptr) {
      const Status st = own_->select(mask_);
      if (st != Status::kOk) return st;
    }
    return root_.transfer(messages, count);
  }

 private:
  hw::I2cBus& root_;
  std::vector<hw::I2cMux*> muxes_;
  hw::I2cMux* own_;
  std::uint8_t mask_;
};

Si1143Rig::Si1143Rig(const Si1143MapSpec& spec, hw::I2cBus& bus, const Clock& clock,
                     const skin::ResponseModel& model, const SourceLoc& where) {
  std::vector<hw::I2cMux*> all;
  for (std::uint8_t a : spec.muxes) {
    muxes_.push_back(std::make_unique<hw::I2cMux>(bus, a));
    all.push_back(muxes_.back().get());
  }
  for (const Si1143DeviceSpec& d : spec.devices) {
    hw::I2cMux* own = nullptr;
    for (std::size_t m = 0; m < spec.muxes.size(); ++m)
      if (spec.muxes[m] == d.mux) own = muxes_[m].get();
    buses_.push_back(std::make_unique<DeviceBus>(bus, all, own, d.channel));
    hw::Si1143Config c = spec.defaults;
    c.address = hw::si1143::kDefaultAddress;
    c.assigned_address = 0;
    c.ps_enabled = d.ps;
    for (int k = 0; k < 3; ++k)
      c.led_current[static_cast<std::size_t>(k)] =
          d.ps[static_cast<std::size_t>(k)] ? static_cast<std::uint8_t>(spec.led_code) : 0;
    drivers_.push_back(std::make_unique<hw::Si1143>(*buses_.back(), clock, model, c));
    const Status st = drivers_.back()->init();
    if (st != Status::kOk)
      throw ConfigError(where, where_of(d) + ": init failed with status " + to_string(st) +
                                   " (check wiring, power, the mux address and the map)");
    feeder_.add(*drivers_.back(), d.device);
  }
}

Si1143Rig::~Si1143Rig() = default;

}  // namespace skinaid::net
