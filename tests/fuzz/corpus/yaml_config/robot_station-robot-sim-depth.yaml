# Robot station: simulated ASIBOT-like arm with the experiment-1 skin in the bundled fridge scene
# PLUS the simulated Kinect behind the user (the experiment's fused condition): the depth
# pipeline (perception::DepthMapper: cloud, self-filter, voxel grid, OctoMap, distance field)
# feeds one depth input per IR / virtual sensor pose into the aid (calib/aid/fused-exp1.yaml),
# and the station publishes the camera's frames as a down-sampled sensor_msgs/PointCloud2
# (rt/skinaid/points) and a JPEG sensor_msgs/CompressedImage (rt/skinaid/image/compressed) from
# its own thread. Cyclone DDS over loopback.
# Run: skinaid robot --config calib/stations/robot-sim-depth.yaml
# Units: rates [Hz], times [s], lengths [m], angles [deg], velocities [m/s, rad/s],
# decelerations [m/s^2, rad/s^2]. Paths are relative to this file. Produced by hand, 2026-12-17.
station: robot
dds:
  domain: 0
  config: cyclone-loopback.xml
  partition: ""
security:
  enabled: false
  dir: keystore
arm: simulated
skin: simulated
depth:
  source: simulated
  camera: ../cameras/kinect-v1.yaml
  scene_camera: behind_user  # the static Kinect behind the user (scenes/fridge/scene.yaml)
  fov_deg: 30                # [deg] field of view of the aid's depth inputs
  rate: 0                    # [Hz] map updates in the control loop; 0: one map at start
  decimate: 2                # 320x240 read-out
  resolution: 0.02           # [m] map voxel edge
  leaf: 0.01                 # [m] voxel-grid leaf
  padding: 0.02              # [m] self-filter padding
  noise: true
  publish_rate: 2            # [Hz] PointCloud2 + CompressedImage
  max_points: 5000           # points per published cloud
  jpeg_quality: 80
robot: ../robots/asibot5.yaml
layout: ../skins/asibot5-exp1.yaml
scene: ../../scenes/fridge/scene.yaml
aid: ../aid/fused-exp1.yaml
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
