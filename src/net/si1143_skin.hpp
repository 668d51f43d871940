#pragma once
// Private to the robot station: Si1143 proximity sensors directly on Linux I2C (skin.source
// si1143) or on the register-level emulated bench (si1143-emulated), built from the `si1143:`
// section of a hardware-skin file (calib/hw/viper850-si1143.yaml documents the format).
//
// The file's `hardware_skin:` section is the usual one (hw::load_hardware_skin): one channel per
// proximity signal, `device` = the Si1143 number below, `sensor` = its PS channel 0..2 (PS1..PS3,
// each firing its own LED: one chip drives up to three IR emitters, i.e. up to three of the
// aid's proximity sensors). Taxels are not on the I2C bus: with these sources the aid's taxel
// signals read 0 (no collision sensing) and the map lists proximity signals only.
//
//   si1143:
//     muxes: [0x70, 0x71]      # TCA9548A switches on the adapter (control addresses 0x70-0x77)
//     defaults:                # driver settings for every device (hw::Si1143Config)
//       meas_period: 0.02      # autonomous wake-up period [s] (0: forced mode, one
//                              # measurement per control tick)
//       led_current: 10        # LED drive code 1..15 (10 = 180 mA, the response model's)
//       ps_adc_gain: 0         # 0..5
//       stuck_samples: 20      # identical raw values -> kStuck [samples] (0 off)
//       part_id: 0x43          # PART_ID required (0: any Si114x)
//     devices:
//       - {device: 0, mux: 0x70, channel: 0}   # mux: none (or absent) -> on the adapter
//
// Bus topology: each device sits on one downstream channel of one mux (or on the adapter
// itself). Before a transfer to a device, every other mux is switched off (control byte 0) and
// the device's mux selects its channel; the muxes cache their control byte, so the switching
// costs a byte only when the device changes mux or channel. One Si1143 per bus segment (mux
// channel, or the adapter itself): every Si1143 answers at 0x5A after a reset, and moving parts
// to other addresses (the driver's assigned_address) needs per-sensor enable lines, which a bare
// bus does not have.
//
// Timing on real hardware: the feeder reads every device once per control tick (autonomous
// mode: one 12-byte block read, ~0.35 ms at 400 kHz with the mux byte), so the bus time per
// tick is about 0.35 ms x devices; keep it under the control period (12 devices: ~4 ms, below
// the 5 ms of 200 Hz) or lower the control rate.

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "skinaid/core/clock.hpp"
#include "skinaid/core/diagnostics.hpp"
#include "skinaid/hw/hardware_skin.hpp"
#include "skinaid/hw/i2c.hpp"
#include "skinaid/hw/si1143.hpp"
#include "skinaid/hw/si1143_emulator.hpp"
#include "skinaid/hw/si1143_feeder.hpp"
#include "skinaid/skin/response.hpp"

namespace skinaid::net {

//! One Si1143 of the map.
struct Si1143DeviceSpec {
  std::uint16_t device = 0;                  //!< the device number used by the channels
  int mux = -1;                              //!< TCA9548A address, -1: on the adapter itself
  int channel = 0;                           //!< mux channel 0..7
  std::array<bool, 3> ps{};                  //!< PS channels used by the map's channels
  std::array<int, 3> signal = {-1, -1, -1};  //!< proximity signal index per PS channel
  SourceLoc where;
};

struct Si1143MapSpec {
  std::vector<std::uint8_t> muxes;
  std::vector<Si1143DeviceSpec> devices;
  hw::Si1143Config defaults;  //!< address, ps_enabled and led_current set per device
  int led_code = 10;          //!< LED drive code of every used PS channel's LED
};

//! Parse the `si1143:` section of `path` against the hardware-skin channels (`config`,
//! proximity signals only) and their signal names. Throws ConfigError with file:line for every
//! problem (unknown keys, bad addresses, a device without channels, a channel naming a device
//! that is not listed or a PS channel > 2, taxel channels, two devices at one address on one
//! channel).
Si1143MapSpec load_si1143_map(const std::string& path, const hw::HardwareSkinConfig& config,
                              const std::vector<std::string>& proximity_names);

//! The register-level emulated bench of a map: an EmulatedI2cBus on a SimClock, a
//! Tca9548aEmulator per mux, a Si1143Emulator per device, with the emulated distance of each PS
//! channel set by the station (from the simulated scene).
class Si1143Bench {
 public:
  Si1143Bench(const Si1143MapSpec& spec, const skin::ResponseModel& model, std::uint64_t seed);
  hw::I2cBus& bus() noexcept { return bus_; }
  SimClock& clock() noexcept { return clock_; }
  //! Distances [m] per proximity signal (NaN / inf: nothing in view). Loop-safe.
  void set_distances(const Eigen::VectorXd& distance_by_signal) noexcept;
  std::size_t size() const noexcept { return emulators_.size(); }
  //! Every emulated sensor stops (true) or resumes (false) acknowledging its address, as a
  //! chip that browned out or lost its bus. Loop-safe.
  void inject_nack(bool on) noexcept;

 private:
  SimClock clock_;
  hw::EmulatedI2cBus bus_;
  std::vector<std::unique_ptr<hw::Tca9548aEmulator>> muxes_;
  std::vector<std::unique_ptr<hw::Si1143Emulator>> emulators_;
  std::vector<Si1143DeviceSpec> devices_;
};

//! The drivers of a map on a bus (real or emulated): the mux objects, one bus view per device
//! (switching the other muxes off first), one hw::Si1143 per device, all in one Si1143Feeder.
class Si1143Rig {
 public:
  //! `bus` and `clock` are not owned. init() every driver; throws ConfigError naming the
  //! device, its mux/channel/address and the driver's status when one fails.
  Si1143Rig(const Si1143MapSpec& spec, hw::I2cBus& bus, const Clock& clock,
            const skin::ResponseModel& model, const SourceLoc& where);
  ~Si1143Rig();
  hw::Si1143Feeder& feeder() noexcept { return feeder_; }

 private:
  class DeviceBus;
  std::vector<std::unique_ptr<hw::I2cMux>> muxes_;
  std::vector<std::unique_ptr<DeviceBus>> buses_;
  std::vector<std::unique_ptr<hw::Si1143>> drivers_;
  hw::Si1143Feeder feeder_;
};

}  // namespace skinaid::net
