# Robot station: simulated arm, experiment-2 skin read from EMULATED link boards through the
# real serial path (the station starts a hw::BoardEmulator on a pseudo-terminal and opens its
# slave with hw::BoardLink), the adaptive aid and the command gate, on Cyclone DDS over loopback.
# Useful for trying the hardware path without boards. A skin fault stops the arm; release and
# press enable at the operator to re-initialise (skin.reinit).
# Run: skinaid robot --config calib/stations/robot-emulated-boards.yaml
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
arm: simulated
skin:
  source: emulated-boards
  map: ../hw/asibot5-exp2-boards.yaml  # fault-gate limits and taxel scale; the emulated boards
                                       # are packed (<= 32 sensors a frame: 10 boards here)
  reinit: enable_toggle                # enable off -> on at the operator re-initialises
  emulator_rate: 100                   # [Hz] sample frames per emulated board
  emulator_seed: 1
depth: none
robot: ../robots/asibot5.yaml
layout: ../skins/asibot5-exp2.yaml
scene: ../../scenes/fridge/scene.yaml
aid: ../aid/paper-exp2.yaml
# The emulated boards report seeded random values, not distances: the speed-and-separation
# envelope (on by default in the robot station) would read them as obstacles. Off here.
ssm: {enabled: false}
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
