# Operator station: input device -> hybrid mapping -> commands (rt/skinaid/cmd) at a rate, with
# sequence numbers, send time, time-to-live and enable; aid feedback -> haptic force and the
# status line. Two machines: edit cyclone-two-machines.xml (interface, peers).
# Run: skinaid operator --config calib/stations/operator-two-machines.yaml
# Units: rate [Hz], ttl [s], gains [1/s], speeds [m/s, rad/s]. Paths relative to this file.
# Produced by hand, 2026-12-17.
station: operator
dds:
  domain: 0
  config: cyclone-two-machines.xml
  partition: ""
# DDS Security is on: the stations talk over a real network (cyclone-two-machines.xml), so
# commands and feedback are authenticated, access-controlled and encrypted. Create the keystore
# once and copy it to both machines (calib/stations/keystore next to this file):
#   skinaid security init calib/stations/keystore --domain 0
# (the robot station refuses this network with security off unless `insecure: true` is set.)
security:
  enabled: true
  dir: keystore
input:
  device: scripted            # scripted | keyboard | evdev | spacemouse
  script: operator-script.csv # scripted: hw::load_input_csv format
  evdev: /dev/input/event0    # evdev: the gamepad's event device
  end_hold: 0.0               # [s]
  wait_for_robot: true        # start the script once the robot station is seen
  robot_timeout: 30.0         # [s]
aid: ../aid/paper-exp1.yaml   # feedback gains for the haptic force
hybrid:
  gain: [4.0, 0.0, 4.0]       # [1/s] velocity per handle displacement
  max_speed: 0.3              # [m/s]
  pitch: rate
  require_enable: true
  timeout: 0.2                # [s]
command:
  rate: 50                    # [Hz]
  ttl: 0.25                   # [s], <= the robot's command_validity.max_ttl
  frame_id: ee
status_line: true
duration: 0                   # [s]; 0: until the input ends or SIGINT
log: ""
