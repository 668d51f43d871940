#include "skinaid/hw/hardware_skin.hpp"

#include <cmath>
#include <map>
#include <set>
#include <sstream>
#include <utility>

namespace skinaid::hw {

SampleFeeder::~SampleFeeder() = default;

Diagnostics HardwareSkinParams::validate(const SourceLoc& where) const {
  Diagnostics d;
  if (!(std::isfinite(stale_after) && stale_after > 0.0)) {
    d.add(where, "stale_after must be a finite time > 0 s, got " + std::to_string(stale_after));
  }
  if (recovery_samples < 1) {
    d.add(where, "recovery_samples must be >= 1, got " + std::to_string(recovery_samples));
  }
  if (stuck_samples < 0) {
    d.add(where, "stuck_samples must be >= 0 (0: off), got " + std::to_string(stuck_samples));
  }
  return d;
}

namespace {
std::string address_text(const ChannelSpec& c) {
  return "(device " + std::to_string(c.device) + ", sensor " + std::to_string(c.sensor) + ")";
}
}  // namespace

HardwareSkin::HardwareSkin(std::vector<std::string> taxel_names,
                           std::vector<std::string> proximity_names,
                           std::vector<ChannelSpec> channels, const HardwareSkinParams& params)
    : params_(params), taxel_count_(taxel_names.size()), proximity_count_(proximity_names.size()) {
  Diagnostics d = params.validate();
  std::map<std::string, std::pair<SignalRole, int>> signals;
  for (std::size_t i = 0; i < taxel_names.size(); ++i) {
    if (!signals.emplace(taxel_names[i], std::make_pair(SignalRole::kTaxel, static_cast<int>(i)))
             .second) {
      d.add({}, "signal name '" + taxel_names[i] + "' appears twice");
    }
  }
  for (std::size_t i = 0; i < proximity_names.size(); ++i) {
    if (!signals
             .emplace(proximity_names[i],
                      std::make_pair(SignalRole::kProximity, static_cast<int>(i)))
             .second) {
      d.add({}, "signal name '" + proximity_names[i] + "' appears twice");
    }
  }
  std::map<std::string, const ChannelSpec*> fed;
  std::set<std::pair<int, int>> addresses;
  for (const ChannelSpec& c : channels) {
    const auto s = signals.find(c.signal);
    if (s == signals.end()) {
      d.add(c.where, "channel " + address_text(c) + ": unknown signal '" + c.signal +
                         "' (expected a taxel or proximity name of the aid)");
      continue;
    }
    if (!fed.emplace(c.signal, &c).second) {
      d.add(c.where, "signal '" + c.signal + "' is fed by two channels (also at " +
                         fed[c.signal]->where.to_string() + ")");
    }
    if (!addresses.emplace(c.device, c.sensor).second) {
      d.add(c.where, "channel " + address_text(c) + " is used twice");
    }
    if (!std::isfinite(c.scale) || c.scale == 0.0 || !std::isfinite(c.offset)) {
      d.add(c.where,
            "channel '" + c.signal + "': scale must be finite and non-zero, offset finite");
    }
    Channel ch{c, s->second.first, s->second.second};
    channels_.push_back(std::move(ch));
  }
  for (const auto& [name, role] : signals) {
    if (fed.find(name) == fed.end()) {
      d.add({}, std::string(role.first == SignalRole::kTaxel ? "taxel" : "proximity") +
                    " signal '" + name + "' has no channel");
    }
  }
  d.throw_if_any("hardware skin");
  for (std::size_t i = 0; i < channels_.size(); ++i) {
    const ChannelSpec& c = channels_[i].spec;
    if (lookup_.size() <= c.device) lookup_.resize(c.device + 1u);
    auto& table = lookup_[c.device];
    if (table.size() <= c.sensor) table.resize(c.sensor + 1u, -1);
    table[c.sensor] = static_cast<int>(i);
  }
}

void HardwareSkin::add_feeder(SampleFeeder& feeder) {
  feeders_.push_back(&feeder);
}

int HardwareSkin::find(std::uint16_t device, std::uint16_t sensor) const noexcept {
  if (device >= lookup_.size()) return -1;
  const auto& table = lookup_[device];
  return sensor < table.size() ? table[sensor] : -1;
}

void HardwareSkin::latch(Status status, int channel, double t) noexcept {
  if (state_ == State::kFaulted) {
    ++further_faults_;
    return;
  }
  state_ = State::kFaulted;
  fault_ = SkinFault{status, channel, t};
}

void HardwareSkin::report_fault(Status status, double t) noexcept {
  latch(status == Status::kOk ? Status::kIoError : status, -1, t);
}

Status HardwareSkin::submit(std::uint16_t device, std::uint16_t sensor, double raw,
                            Status sample_status, double t) noexcept {
  const int i = find(device, sensor);
  if (i < 0) {
    ++unknown_samples_;
    return Status::kInvalidArgument;
  }
  Channel& c = channels_[static_cast<std::size_t>(i)];
  if (sample_status == Status::kNotReady) return Status::kNotReady;  // no data: not a sample
  if (sample_status != Status::kOk) {
    latch(sample_status, i, t);
    c.good = 0;
    return sample_status;
  }
  if (!std::isfinite(raw) || !std::isfinite(t)) {
    latch(Status::kNonFinite, i, std::isfinite(t) ? t : c.t);
    c.good = 0;
    return Status::kNonFinite;
  }
  if (c.t >= 0.0 && raw == c.raw) {
    ++c.repeats;
  } else {
    c.repeats = 0;
  }
  c.raw = raw;
  c.t = t;
  if (params_.stuck_samples > 0 && c.role == SignalRole::kProximity &&
      c.repeats >= params_.stuck_samples) {
    latch(Status::kStuck, i, t);
    c.good = 0;
    return Status::kStuck;
  }
  if (c.good < params_.recovery_samples) ++c.good;
  return Status::kOk;
}

Status HardwareSkin::update(double now, Eigen::VectorXd& taxels,
                            Eigen::VectorXd& proximity) noexcept {
  for (SampleFeeder* f : feeders_) {
    const Status s = f->pump(*this, now);
    if (s != Status::kOk) latch(s, -1, now);
  }
  return read(now, taxels, proximity);
}

Status HardwareSkin::read(double now, Eigen::VectorXd& taxels,
                          Eigen::VectorXd& proximity) noexcept {
  if (static_cast<std::size_t>(taxels.size()) != taxel_count_ ||
      static_cast<std::size_t>(proximity.size()) != proximity_count_) {
    return Status::kSizeMismatch;
  }
  if (state_ == State::kRecovering) {
    bool ready = true;
    for (const Channel& c : channels_) {
      if (c.good < params_.recovery_samples) {
        ready = false;
        break;
      }
    }
    if (ready) state_ = State::kRunning;
  }
  if (state_ == State::kRunning) {
    for (std::size_t i = 0; i < channels_.size(); ++i) {
      if (!(now - channels_[i].t <= params_.stale_after)) {
        latch(Status::kStale, static_cast<int>(i), now);
        break;
      }
    }
  }
  if (state_ != State::kRunning) {
    taxels.setZero();
    proximity.setZero();
    return state_ == State::kFaulted ? fault_.status : Status::kNotReady;
  }
  for (const Channel& c : channels_) {
    const double v = c.spec.scale * c.raw + c.spec.offset;
    (c.role == SignalRole::kTaxel ? taxels : proximity)[c.index] = v;
  }
  return Status::kOk;
}

Status HardwareSkin::reinitialize() noexcept {
  for (SampleFeeder* f : feeders_) {
    const Status s = f->reinitialize();
    if (s != Status::kOk) {
      if (state_ != State::kFaulted) latch(s, -1, fault_.t);
      return s;
    }
  }
  state_ = State::kRecovering;
  fault_ = SkinFault{};
  for (Channel& c : channels_) {
    c.good = 0;
    c.repeats = 0;
    c.t = -1.0;
  }
  return Status::kOk;
}

const std::string& HardwareSkin::channel_name(int i) const noexcept {
  static const std::string empty;
  if (i < 0 || static_cast<std::size_t>(i) >= channels_.size()) return empty;
  return channels_[static_cast<std::size_t>(i)].spec.signal;
}

SignalTable signal_table(const skin::SkinLayout& layout) {
  SignalTable t;
  for (std::size_t li = 0; li < layout.links.size(); ++li) {
    for (const auto& x : layout.links[li].taxels) {
      t.taxel_names.push_back(x.id);
      t.taxel_links.push_back(static_cast<int>(li));
    }
  }
  for (std::size_t li = 0; li < layout.links.size(); ++li) {
    for (const auto& x : layout.links[li].proximity) {
      t.proximity_names.push_back(x.id);
      t.proximity_links.push_back(static_cast<int>(li));
    }
  }
  return t;
}

std::vector<ChannelSpec> board_channels(const SignalTable& signals, double taxel_scale) {
  const auto& taxel_names = signals.taxel_names;
  const auto& taxel_links = signals.taxel_links;
  const auto& proximity_names = signals.proximity_names;
  const auto& proximity_links = signals.proximity_links;
  if (taxel_names.size() != taxel_links.size() ||
      proximity_names.size() != proximity_links.size()) {
    throw ConfigError(SourceLoc{}, "board_channels: names and links differ in size");
  }
  std::map<int, std::uint16_t> next;  // per board: next sensor id
  std::vector<ChannelSpec> out;
  out.reserve(taxel_names.size() + proximity_names.size());
  const auto add = [&](const std::string& name, int link, double scale) {
    if (link < 0 || link > 0xFFFF) {
      throw ConfigError(SourceLoc{}, "board_channels: signal '" + name + "' has link " +
                                         std::to_string(link) + ", expected 0..65535");
    }
    ChannelSpec c;
    c.signal = name;
    c.device = static_cast<std::uint16_t>(link);
    c.sensor = next[link]++;
    c.scale = scale;
    out.push_back(std::move(c));
  };
  for (std::size_t i = 0; i < proximity_names.size(); ++i) {
    add(proximity_names[i], proximity_links[i], 1.0);
  }
  for (std::size_t i = 0; i < taxel_names.size(); ++i) {
    add(taxel_names[i], taxel_links[i], taxel_scale);
  }
  return out;
}

HardwareSkinConfig load_hardware_skin(const std::string& path, const SignalTable& signals) {
  const YAML::Node root = load_yaml_file(path);
  Diagnostics d;
  YamlReader r(path, d);
  HardwareSkinConfig out;
  // operator[] on a scalar or list root throws YAML::BadSubscript: check the root first.
  const YAML::Node hs = root.IsMap() ? root["hardware_skin"] : YAML::Node();
  if (!hs) {
    d.add(r.loc(root), "expected a top-level 'hardware_skin:' map");
    d.throw_if_any(path);
  }
  if (!r.expect_map(hs, "hardware_skin")) d.throw_if_any(path);
  r.reject_unknown_keys(
      hs, "hardware_skin",
      {"stale_after", "recovery_samples", "stuck_samples", "channels", "taxel_scale"});
  r.read_optional(hs, "stale_after", "hardware_skin", out.params.stale_after);
  r.read_optional(hs, "recovery_samples", "hardware_skin", out.params.recovery_samples);
  r.read_optional(hs, "stuck_samples", "hardware_skin", out.params.stuck_samples);
  d.append(out.params.validate(r.loc(hs)));
  double taxel_scale = 1.0;
  r.read_optional(hs, "taxel_scale", "hardware_skin", taxel_scale);
  const YAML::Node ch = hs["channels"];
  if (!ch) {
    d.add(r.loc(hs), "hardware_skin: 'channels' is required (a list, or 'auto')");
  } else if (ch.IsScalar()) {
    if (ch.as<std::string>() != "auto") {
      r.error(ch, "hardware_skin",
              "channels must be a list or 'auto', got '" + ch.as<std::string>() + "'");
    } else if (!std::isfinite(taxel_scale) || taxel_scale == 0.0) {
      r.error(hs["taxel_scale"], "hardware_skin", "taxel_scale must be finite and non-zero");
    } else {
      out.channels = board_channels(signals, taxel_scale);
      for (ChannelSpec& c : out.channels) c.where = r.loc(ch);
    }
  } else if (r.expect_sequence(ch, "hardware_skin: channels")) {
    for (const YAML::Node& n : ch) {
      const std::string ctx = "hardware_skin: channel";
      if (!r.expect_map(n, ctx)) continue;
      r.reject_unknown_keys(n, ctx, {"signal", "device", "sensor", "scale", "offset"});
      ChannelSpec c;
      c.where = r.loc(n);
      int device = -1, sensor = -1;
      bool ok = r.read(n, "signal", ctx, c.signal);
      ok = r.read(n, "device", ctx, device) && ok;
      ok = r.read(n, "sensor", ctx, sensor) && ok;
      ok = r.read_optional(n, "scale", ctx, c.scale) && ok;
      ok = r.read_optional(n, "offset", ctx, c.offset) && ok;
      if (ok && (device < 0 || device > 0xFFFF || sensor < 0 || sensor > 0xFFFF)) {
        r.error(n, ctx, "device and sensor must be in 0..65535");
        ok = false;
      }
      if (!ok) continue;
      c.device = static_cast<std::uint16_t>(device);
      c.sensor = static_cast<std::uint16_t>(sensor);
      out.channels.push_back(std::move(c));
    }
  }
  d.throw_if_any(path);
  // The channel table against the aid's signals (unknown, duplicate, missing): report with file.
  try {
    HardwareSkin check(signals.taxel_names, signals.proximity_names, out.channels, out.params);
  } catch (const ConfigError& e) {
    Diagnostics with_file;
    for (const Diagnostic& item : e.diagnostics().items()) {
      SourceLoc loc = item.loc;
      if (loc.file.empty()) loc.file = path;
      with_file.add(loc, item.message);
    }
    with_file.throw_if_any(path);
  }
  return out;
}

}  // namespace skinaid::hw
