# A second scene for generalisation (ours, not in the paper): the wheelchair user at a dining
# table, the ASIBOT-like arm docked on the user's left, bottles, cups and a mug on the table as
# targets, a plate, a book and a fruit bowl (a point cloud, fruit_bowl.ply) as obstacles. Mixed
# infrared materials: a transparent bottle and glass, a black cup, a shiny mug.
#
# Frames: world w (z up, floor at z = 0; the user faces +x). Units: m, rad. Poses {xyz, rpy} as in
# URDF, R = Rz Ry Rx. Robot: calib/robots/asibot5.yaml (tip tcp: x = approach, fingers along +-y);
# its base link (docking station) at robot_base, the shoulder 0.22 m above it.
# Pre-grasp poses put the tcp on the object's axis around its thickest part. The approach is
# horizontal for the tall bottles and pitched down (rpy pitch > 0) by 20-25 degrees for the cups,
# so that the wrist (radius 0.05 m) clears the table top; the yaw is atan2 of the target's offset
# from the base axis, the only yaw this 5-DOF arm reaches at that position.
# Produced by hand, 2026-12-14; tests/sim/test_scene.cpp checks reachability and clearance.
name: table
description: "Dining table with bottles, cups and a mug (5 targets), wheelchair user, arm docked on the left"

robot_base: {xyz: [0.18, 0.40, 0.72]}

cameras:
  behind_user: {xyz: [-0.55, -0.05, 1.45], rpy: [-2.0033, 0, -1.4641]}

materials:
  matte_white: {reflectivity: 0.90, noise: matte, description: "plate, white plastic"}
  black: {reflectivity: 0.05, noise: black, description: "black ceramic cup, wheelchair frame"}
  shiny: {reflectivity: 0.95, noise: shiny, description: "stainless steel mug"}
  transparent: {reflectivity: 0.08, noise: transparent, description: "glass bottle and glass"}
  wood: {reflectivity: 0.55, noise: matte}
  paper: {reflectivity: 0.80, noise: matte}
  fruit: {reflectivity: 0.50, noise: matte}
  clothing: {reflectivity: 0.50, noise: matte}
  skin: {reflectivity: 0.60, noise: matte}
  floor_tiles: {reflectivity: 0.60, noise: matte}

default_material: wood

objects:
  - {id: floor, shape: plane, pose: {xyz: [0, 0, 0]}, material: floor_tiles}
  - {id: dock_post, shape: box, size: [0.06, 0.06, 0.70], pose: {xyz: [0.18, 0.40, 0.35]}, material: black,
     description: "docking-station post; its top is 2 cm below the robot's base link"}

  # ---- table: top surface at z 0.75 ------------------------------------------------------
  - {id: table_top, shape: box, size: [0.80, 1.05, 0.03], pose: {xyz: [0.80, 0.075, 0.735]}}
  - {id: table_leg_1, shape: box, size: [0.05, 0.05, 0.72], pose: {xyz: [0.45, -0.40, 0.36]}}
  - {id: table_leg_2, shape: box, size: [0.05, 0.05, 0.72], pose: {xyz: [0.45, 0.55, 0.36]}}
  - {id: table_leg_3, shape: box, size: [0.05, 0.05, 0.72], pose: {xyz: [1.15, -0.40, 0.36]}}
  - {id: table_leg_4, shape: box, size: [0.05, 0.05, 0.72], pose: {xyz: [1.15, 0.55, 0.36]}}

  # ---- obstacles on the table ------------------------------------------------------------
  - {id: plate, shape: cylinder, radius: 0.12, length: 0.015, pose: {xyz: [0.62, -0.28, 0.7575]}, material: matte_white}
  - {id: book, shape: box, size: [0.20, 0.14, 0.03], pose: {xyz: [1.08, 0.50, 0.765]}, material: paper}
  - {id: fruit_bowl, shape: cloud, file: fruit_bowl.ply, point_radius: 0.005, pose: {xyz: [1.05, -0.32, 0.75]},
     material: fruit}
  - {id: bottle_1_neck, shape: cylinder, radius: 0.013, length: 0.08, pose: {xyz: [0.721, 0.498, 1.01]}, material: transparent}
  - {id: bottle_4_neck, shape: cylinder, radius: 0.013, length: 0.08, pose: {xyz: [1.048, 0.348, 1.01]}, material: matte_white}
  - {id: mug_3_handle, shape: box, size: [0.02, 0.015, 0.06], pose: {xyz: [0.97425, -0.03439, 0.80], rpy: [0, 0, -0.500473]},
     material: shiny}

  # ---- targets ---------------------------------------------------------------------------
  - {id: bottle_1, role: target, target_id: 1, shape: cylinder, radius: 0.035, length: 0.22, material: transparent,
     pose: {xyz: [0.721, 0.498, 0.86]}, pregrasp: {xyz: [0.721, 0.498, 0.85], rpy: [0, 0, 0.179203]}}
  - {id: cup_2, role: target, target_id: 2, shape: cylinder, radius: 0.04, length: 0.10, material: black,
     pose: {xyz: [0.598, -0.030, 0.80]}, pregrasp: {xyz: [0.598, -0.030, 0.80], rpy: [0, 0.436332, -0.799548]}}
  - {id: mug_3, role: target, target_id: 3, shape: cylinder, radius: 0.04, length: 0.10, material: shiny,
     pose: {xyz: [0.926, -0.008, 0.80]}, pregrasp: {xyz: [0.926, -0.008, 0.80], rpy: [0, 0.436332, -0.500473]}}
  - {id: bottle_4, role: target, target_id: 4, shape: cylinder, radius: 0.035, length: 0.22, material: matte_white,
     pose: {xyz: [1.048, 0.348, 0.86]}, pregrasp: {xyz: [1.048, 0.348, 0.85], rpy: [0, 0, -0.059836]}}
  - {id: glass_5, role: target, target_id: 5, shape: cylinder, radius: 0.035, length: 0.12, material: transparent,
     pose: {xyz: [0.949, 0.179, 0.81]}, pregrasp: {xyz: [0.949, 0.179, 0.81], rpy: [0, 0.349066, -0.279845]}}

  # ---- wheelchair user (role user), seated at the origin facing +x, knees under the table --
  - {id: chair_seat, role: user, shape: box, size: [0.46, 0.46, 0.06], pose: {xyz: [0.0, 0, 0.48]}, material: black}
  - {id: chair_back, role: user, shape: box, size: [0.05, 0.46, 0.50], pose: {xyz: [-0.255, 0, 0.78]}, material: black}
  - {id: chair_wheel_right, role: user, shape: cylinder, radius: 0.30, length: 0.04,
     pose: {xyz: [-0.05, -0.27, 0.30], rpy: [1.5707963, 0, 0]}, material: black}
  - {id: chair_wheel_left, role: user, shape: cylinder, radius: 0.30, length: 0.04,
     pose: {xyz: [-0.05, 0.27, 0.30], rpy: [1.5707963, 0, 0]}, material: black}
  - {id: chair_armrest_right, role: user, shape: box, size: [0.40, 0.05, 0.03], pose: {xyz: [0.0, -0.25, 0.66]}, material: black}
  - {id: chair_armrest_left, role: user, shape: box, size: [0.40, 0.05, 0.03], pose: {xyz: [0.0, 0.25, 0.66]}, material: black}
  - {id: chair_footrest, role: user, shape: box, size: [0.20, 0.40, 0.02], pose: {xyz: [0.45, 0, 0.05]}, material: black}
  - {id: user_torso, role: user, shape: capsule, radius: 0.14, length: 0.30, pose: {xyz: [-0.08, 0, 0.80]}, material: clothing}
  - {id: user_head, role: user, shape: sphere, radius: 0.10, pose: {xyz: [-0.06, 0, 1.25]}, material: skin}
  - {id: user_upper_arm_right, role: user, shape: capsule, radius: 0.045, length: 0.20,
     pose: {xyz: [-0.06, -0.19, 0.92]}, material: clothing}
  - {id: user_upper_arm_left, role: user, shape: capsule, radius: 0.045, length: 0.20,
     pose: {xyz: [-0.06, 0.19, 0.92]}, material: clothing}
  - {id: user_forearm_right, role: user, shape: capsule, radius: 0.04, length: 0.24,
     pose: {xyz: [0.08, -0.22, 0.72], rpy: [0, 1.5707963, 0]}, material: skin}
  - {id: user_forearm_left, role: user, shape: capsule, radius: 0.04, length: 0.24,
     pose: {xyz: [0.08, 0.22, 0.72], rpy: [0, 1.5707963, 0]}, material: skin}
  - {id: user_thigh_right, role: user, shape: capsule, radius: 0.075, length: 0.32,
     pose: {xyz: [0.12, -0.11, 0.59], rpy: [0, 1.5707963, 0]}, material: clothing}
  - {id: user_thigh_left, role: user, shape: capsule, radius: 0.075, length: 0.32,
     pose: {xyz: [0.12, 0.11, 0.59], rpy: [0, 1.5707963, 0]}, material: clothing}
  - {id: user_shin_right, role: user, shape: capsule, radius: 0.055, length: 0.36, pose: {xyz: [0.40, -0.11, 0.33]},
     material: clothing}
  - {id: user_shin_left, role: user, shape: capsule, radius: 0.055, length: 0.36, pose: {xyz: [0.40, 0.11, 0.33]},
     material: clothing}
  - {id: user_foot_right, role: user, shape: box, size: [0.24, 0.09, 0.07], pose: {xyz: [0.46, -0.11, 0.095]}, material: black}
  - {id: user_foot_left, role: user, shape: box, size: [0.24, 0.09, 0.07], pose: {xyz: [0.46, 0.11, 0.095]}, material: black}
