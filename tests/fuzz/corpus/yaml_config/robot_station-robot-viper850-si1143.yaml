# Robot station: ViSP's Viper 850 simulator behind arm::AidedRobot with REAL Si1143 sensors on a
# Linux I2C adapter (/dev/i2c-1, kernel module i2c-dev) behind two TCA9548A switches, as mapped
# in ../hw/viper850-si1143.yaml. Check the bus first: i2cdetect -y 1 (0x70, 0x71 answer) and
# skinaid hw i2c probe. The station refuses to start when the adapter is missing or a chip does
# not initialise. For the real arm as well, see "arm:" in README "Networked tele-assistance".
# Run: skinaid robot --config calib/stations/robot-viper850-si1143.yaml
# Units: rates [Hz], times [s], velocities [m/s, rad/s], decelerations [m/s^2, rad/s^2].
# Paths are relative to this file. Produced by hand, 2026-12-17.
station: robot
dds:
  domain: 0
  config: cyclone-loopback.xml
  partition: ""
security:
  enabled: false
  dir: keystore
arm: viper850-sim
skin:
  source: si1143
  i2c: /dev/i2c-1                      # the adapter (i2cdetect -l lists them)
  map: ../hw/viper850-si1143.yaml
  reinit: enable_toggle
depth: none
robot: ../robots/viper850.yaml
layout: ../skins/viper850.yaml
scene: ../../scenes/fridge/scene.yaml
aid: ../aid/paper-exp2.yaml
control:
  rate: 200          # control ticks [Hz]
  sensor_rate: 50    # proximity sensors [Hz]
  feedback_rate: 50  # joint states + aid feedback [Hz]
  skin_rate: 10      # skin readings (rt/skinaid/skin) [Hz], <= feedback_rate
  log_rate: 50       # run-log rows [Hz]
  sync_rate: 4       # clock-sync requests [Hz]
  duration: 0        # 0: until SIGINT / SIGTERM
  seed: 1
  noise: true
log: ""              # run-log path ("" = none; --log overrides)
command_validity:
  space: twist
  max_ttl: 0.5               # [s]
  future_tolerance: 0.05     # [s]
  require_clock_sync: true
  max_linear_travel: 0.05    # [m] per command (|v| ttl)
  max_angular_travel: 0.25   # [rad] per command
  travel_policy: clamp
  clock_sync: {window: 8, min_samples: 1, max_round_trip: 2.0}
  # vx vy vz [m/s^2] wx wy wz [rad/s^2]; rest within max(v_max / a) = 0.5 s after the ramp starts
  stop_ramp:
    deceleration: [1.0, 1.0, 1.0, 2.0, 2.0, 2.0]
    max_velocity: [0.3, 0.3, 0.3, 1.0, 1.0, 1.0]
