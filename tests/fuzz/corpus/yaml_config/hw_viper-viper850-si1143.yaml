# Si1143 proximity sensors of the Viper 850 skin (calib/skins/viper850.yaml: 36 Si1143 on the
# upper arm, forearm and flange) wired DIRECTLY to the robot computer's I2C adapter through two
# TCA9548A switches, for the robot station's skin sources `si1143` (a real /dev/i2c-N) and
# `si1143-emulated` (the register-level emulator, same drivers). Format: src/net/si1143_skin.hpp;
# README "Networked tele-assistance", "Si1143 sensors on I2C".
#
# hardware_skin.channels: one per proximity signal of the layout (taxels are not on the I2C bus
#   and read 0): `device` = the Si1143 number in si1143.devices, `sensor` = its PS channel
#   0..2 (PS1..PS3, each firing its own LED: one chip drives three IR emitters, i.e. three of
#   the layout's sensors; here chip k carries the link's sensors 3k..3k+2). scale 1: the aid
#   reads Si1143 counts through calib/sensors/si1143.yaml.
# si1143.muxes: the TCA9548A control addresses (A2..A0 straps) on the adapter.
# si1143.devices: which mux channel each chip is on; every chip answers at its power-on address
#   0x5A, so one chip per mux channel (16 channels for 12 chips here).
# si1143.defaults: driver settings (include/skinaid/hw/si1143.hpp, Si1143Config): autonomous
#   measurements every meas_period [s], LED drive code 10 (180 mA, the response model's), PS ADC
#   gain 0, stuck detection after 20 identical samples, PART_ID 0x43 required.
# Units: stale_after [s], meas_period [s]. Produced by hand (generated from the layout's signal
# list), 2026-12-17.
produced_by: "hand-written (issue 9, robot station Si1143 on I2C)"
date: 2026-12-17
hardware_skin:
  stale_after: 0.1        # [s]: 5 autonomous periods of 20 ms
  recovery_samples: 3     # [1]: good samples per channel after reinitialisation
  stuck_samples: 0        # [1]: the driver checks stuck channels itself (defaults.stuck_samples)
  channels:
    - {signal: link2_p0, device: 0, sensor: 0}
    - {signal: link2_p1, device: 0, sensor: 1}
    - {signal: link2_p2, device: 0, sensor: 2}
    - {signal: link2_p3, device: 1, sensor: 0}
    - {signal: link2_p4, device: 1, sensor: 1}
    - {signal: link2_p5, device: 1, sensor: 2}
    - {signal: link2_p6, device: 2, sensor: 0}
    - {signal: link2_p7, device: 2, sensor: 1}
    - {signal: link2_p8, device: 2, sensor: 2}
    - {signal: link2_p9, device: 3, sensor: 0}
    - {signal: link2_p10, device: 3, sensor: 1}
    - {signal: link2_p11, device: 3, sensor: 2}
    - {signal: link4_p0, device: 4, sensor: 0}
    - {signal: link4_p1, device: 4, sensor: 1}
    - {signal: link4_p2, device: 4, sensor: 2}
    - {signal: link4_p3, device: 5, sensor: 0}
    - {signal: link4_p4, device: 5, sensor: 1}
    - {signal: link4_p5, device: 5, sensor: 2}
    - {signal: link4_p6, device: 6, sensor: 0}
    - {signal: link4_p7, device: 6, sensor: 1}
    - {signal: link4_p8, device: 6, sensor: 2}
    - {signal: link4_p9, device: 7, sensor: 0}
    - {signal: link4_p10, device: 7, sensor: 1}
    - {signal: link4_p11, device: 7, sensor: 2}
    - {signal: link6_p0, device: 8, sensor: 0}
    - {signal: link6_p1, device: 8, sensor: 1}
    - {signal: link6_p2, device: 8, sensor: 2}
    - {signal: link6_p3, device: 9, sensor: 0}
    - {signal: link6_p4, device: 9, sensor: 1}
    - {signal: link6_p5, device: 9, sensor: 2}
    - {signal: link6_p6, device: 10, sensor: 0}
    - {signal: link6_p7, device: 10, sensor: 1}
    - {signal: link6_p8, device: 10, sensor: 2}
    - {signal: link6_p9, device: 11, sensor: 0}
    - {signal: link6_p10, device: 11, sensor: 1}
    - {signal: link6_p11, device: 11, sensor: 2}
si1143:
  muxes: [0x70, 0x71]
  defaults: {meas_period: 0.02, led_current: 10, ps_adc_gain: 0, stuck_samples: 20, part_id: 0x43}
  devices:
    - {device: 0, mux: 0x70, channel: 0}
    - {device: 1, mux: 0x70, channel: 1}
    - {device: 2, mux: 0x70, channel: 2}
    - {device: 3, mux: 0x70, channel: 3}
    - {device: 4, mux: 0x70, channel: 4}
    - {device: 5, mux: 0x70, channel: 5}
    - {device: 6, mux: 0x70, channel: 6}
    - {device: 7, mux: 0x70, channel: 7}
    - {device: 8, mux: 0x71, channel: 0}
    - {device: 9, mux: 0x71, channel: 1}
    - {device: 10, mux: 0x71, channel: 2}
    - {device: 11, mux: 0x71, channel: 3}
