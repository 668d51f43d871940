# Placement spec for the paper's experiment 2 skin on the ASIBOT-like arm (paper 5.2, Fig. 15).
# Regenerate the layout with:
#   skinaid skin generate --spec calib/skins/asibot5-exp2.spec.yaml
# Paper facts: the same collision sensing as experiment 1; "all the proximity sensors" replaced
# by Silicon Labs Si1143 (about 50-400 mm) with a 30 deg field of view (6 x 6 rays); sensors
# "further away than 0.25 m and with a rotation that differed by more than 70 deg were not
# connected". We keep experiment 1's 68 positions (the paper gives no new count) and read the
# connectivity sentence as: a pair exceeding either limit is not connected (rule: either).
# Virtual sensors (paper 3.3, Fig. 5/6: each taxel has a unity weight to the closest virtual
# sensor, whose direction d_k is what Algorithm 1 slows motion along): one per sensorised surface
# cell (`virtual: surfaces`: every box face of the gripper, 8 azimuth sectors x 0.2 m segments of
# each cylinder), at its taxels' mean position and facing along their normal, so that a contact
# on a face teaches a virtual sensor that slows motion into that face. (Until 2026-12-17 they sat
# at the IR poses, `virtual: proximity`, which left the fingers' +-x faces wired to sensors
# facing +-y.)
layout: asibot5-exp2
description: "Experiment 2 skin (Stoelen et al. 2016, sec. 5.2): 229 taxels, 68 Si1143, 30 deg FOV, connectivity <= 0.25 m and <= 70 deg"
date: "2026-12-17"
robot: ../robots/asibot5.urdf
tip_link: tcp
connectivity: {rule: either, max_distance: 0.25, max_angle_deg: 70}
taxels: {total: 229}
virtual: surfaces
links:
  link1:
    proximity:
      - {type: Si1143, fov_deg: 30, ring: {geometry: shoulder, at: 0.5, count: 6, phase_deg: 0}}
  link2:
    proximity:
      - {type: Si1143, fov_deg: 30, ring: {geometry: upper_arm, at: 0.25, count: 8, phase_deg: 0}}
      - {type: Si1143, fov_deg: 30, ring: {geometry: upper_arm, at: 0.75, count: 8, phase_deg: 22.5}}
  link3:
    proximity:
      - {type: Si1143, fov_deg: 30, ring: {geometry: forearm, at: 0.25, count: 8, phase_deg: 0}}
      - {type: Si1143, fov_deg: 30, ring: {geometry: forearm, at: 0.75, count: 8, phase_deg: 22.5}}
  link4:
    proximity:
      - {type: Si1143, fov_deg: 30, ring: {geometry: wrist, at: 0.5, count: 8, phase_deg: 0}}
  link5:
    surfaces: [palm:+x, palm:-x, palm:+y, palm:-y, palm:+z,
               finger_left:+x, finger_left:-x, finger_left:+y, finger_left:-y, finger_left:+z,
               finger_right:+x, finger_right:-x, finger_right:+y, finger_right:-y, finger_right:+z]
    proximity:
      - {type: Si1143, fov_deg: 30, face: {geometry: palm, side: +x, grid: [1, 2]}}
      - {type: Si1143, fov_deg: 30, face: {geometry: palm, side: -x, grid: [1, 2]}}
      - {type: Si1143, fov_deg: 30, face: {geometry: finger_left, side: -y, grid: [3, 1]}}
      - {type: Si1143, fov_deg: 30, face: {geometry: finger_right, side: +y, grid: [3, 1]}}
      - {type: Si1143, fov_deg: 30, face: {geometry: finger_left, side: +y, grid: [2, 1]}}
      - {type: Si1143, fov_deg: 30, face: {geometry: finger_right, side: -y, grid: [2, 1]}}
      - {type: Si1143, fov_deg: 30, face: {geometry: finger_left, side: +z, grid: [1, 1]}}
      - {type: Si1143, fov_deg: 30, face: {geometry: finger_right, side: +z, grid: [1, 1]}}
      - {type: Si1143, fov_deg: 30, point: {position: [0.025, 0, 0.06], direction: [0, 0, 1]}}
      - {type: Si1143, fov_deg: 30, point: {position: [-0.025, 0, 0.06], direction: [0, 0, 1]}}
      - {type: Si1143, fov_deg: 30, face: {geometry: palm, side: +y, grid: [1, 2]}}
      - {type: Si1143, fov_deg: 30, face: {geometry: palm, side: -y, grid: [1, 2]}}
