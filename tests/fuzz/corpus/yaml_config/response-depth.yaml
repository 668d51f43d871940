# Response model of a depth input: not a physical sensor but the proximity a depth camera's
# distance field gives along a skin sensor's axis (perception/depth_proximity.hpp). Each depth
# input sits at an IR or virtual sensor of the layout (skin::add_depth_inputs) and reads the
# nearest occupied voxel of the depth map inside its cone; this file turns that distance into
# the link-network input p_j in [0, 1]: 1 at contact, falling linearly to 0 at 0.30 m.
# Why linear and 0.30 m: the network input should grow as the obstacle comes closer (like every
# IR curve, paper Fig. 8) over about the range of the long-range GP2D120 (0.04-0.40 m); a map
# at 2 cm resolution does not resolve the last centimetres, so a steeper near-field shape would
# be false precision. No noise here: the camera model adds depth noise before the map.
# Units: distance m, signal 1. Format: skin/response.hpp load_response_model().
sensor: depth
description: >-
  Depth-camera proximity input (distance field of the occupancy map, nearest occupied voxel in a
  cone along the sensor axis), normalised to [0, 1].
signal: {kind: depth_proximity, unit: "1"}
source:
  document: "skinaid design choice (README: Depth perception, depth inputs); no data sheet"
  notes: >-
    Linear map from distance to input chosen for the reasons in the header comment; not
    calibrated against a device.
points:
  - [0.01, 0.9667, "linear: 1 - d / 0.30 m"]
  - [0.30, 0.0, "linear: no input beyond 0.30 m"]
valid_range: [0.01, 0.30]
saturation:
  near: 1.0    # closer than 1 cm (or inside an occupied voxel): full input
  far: 0.0     # beyond 0.30 m, nothing in the cone, or never observed: no input
noise: {sd: 0.0}
units: {distance: m, signal: "1"}
produced_by: "hand-written for the depth-input issue (issue 6)"
date: 2026-12-14
