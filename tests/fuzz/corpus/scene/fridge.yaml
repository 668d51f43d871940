# The refrigerator scene of the paper's experiments (Stoelen et al. 2016, sections 4.3.2 and 5.3.3,
# Fig. 9, 16, 17): the ASIBOT-like arm on its docking station beside a wheelchair user, in front
# of an open refrigerator with four levels (the crisper top and three shelves), side walls, back
# wall, top and an open door; ten cans, tasks 1-5 used for training and testing, 6-10 for testing
# only (unseen during adaptation).
#
# Frames: world w (z up, floor at z = 0; the user faces +x); `fridge` at the front-bottom centre of
# the cabinet, x into the fridge. Units: m, rad. Poses {xyz, rpy} as in URDF, R = Rz Ry Rx.
# Robot: calib/robots/asibot5.yaml (tip tcp: x = approach direction, fingers along +-y). Its base is
# the docking station (the URDF base_link) at robot_base; the shoulder (joint2) is 0.22 m above it.
# Every pre-grasp pose puts the tcp on the can's axis at mid-height with a horizontal approach
# pointing away from the base axis (the only approach this 5-DOF arm can reach: yaw = atan2 of
# the can's offset from the base), fingers on either side of the can.
# Dimensions are ours (a 0.60 x 0.60 x 1.70 m fridge, 0.033 x 0.12 m cans); the paper gives none.
# Produced by hand, 2026-12-14; tests/sim/test_scene.cpp checks it loads, that the arm reaches
# every pre-grasp pose and that the arm is clear of the scene there (fingers excepted, see README).
name: fridge
description: "Open refrigerator, 10 cans on 4 levels (tasks 1-5 training, 6-10 unseen), wheelchair user, ASIBOT-like arm"

robot_base: {xyz: [0.20, -0.38, 0.70], rpy: [0, 0, 0]}

frames:
  fridge: {xyz: [0.70, -0.38, 0.0]}

cameras:
  # Paper 4.3.2: "one camera mounted behind the wheelchair-user" (the other is on the end effector).
  behind_user: {xyz: [-0.55, 0.05, 1.45], rpy: [-1.8809, 0, -1.8500]}
  overview: {xyz: [0.30, 0.60, 1.90], rpy: [-2.2755, 0, -2.5559]}

materials:
  matte_white: {reflectivity: 0.90, noise: matte, description: "fridge interior, shelves, door"}
  black: {reflectivity: 0.05, noise: black, description: "black paint, wheelchair frame"}
  shiny: {reflectivity: 0.95, noise: shiny, description: "bare aluminium, stainless steel"}
  transparent: {reflectivity: 0.08, noise: transparent, description: "glass, clear plastic"}
  can_paint: {reflectivity: 0.70, noise: matte, description: "printed can (red or blue in the paper)"}
  clothing: {reflectivity: 0.50, noise: matte}
  skin: {reflectivity: 0.60, noise: matte}
  floor_tiles: {reflectivity: 0.60, noise: matte}
  wood: {reflectivity: 0.55, noise: matte}
  vegetable: {reflectivity: 0.45, noise: matte}

default_material: matte_white

objects:
  # ---- room -------------------------------------------------------------------------------
  - {id: floor, shape: plane, pose: {xyz: [0, 0, 0]}, material: floor_tiles}
  - {id: kitchen_wall, shape: box, size: [0.10, 3.00, 2.50], pose: {xyz: [1.40, -0.40, 1.25]}}
  - {id: counter, shape: box, size: [0.60, 0.72, 0.90], pose: {xyz: [1.00, 0.30, 0.45]}, material: wood}
  - {id: dock_post, shape: box, size: [0.06, 0.06, 0.68], pose: {xyz: [0.20, -0.38, 0.34]}, material: black,
     description: "docking-station post; its top is 2 cm below the robot's base link"}

  # ---- refrigerator (frame fridge: x into the fridge, 0.60 deep, 0.60 wide, 1.70 high) ---------
  - {id: fridge_wall_left, shape: box, size: [0.60, 0.03, 1.70], pose: {frame: fridge, xyz: [0.30, 0.285, 0.85]}}
  - {id: fridge_wall_right, shape: box, size: [0.60, 0.03, 1.70], pose: {frame: fridge, xyz: [0.30, -0.285, 0.85]}}
  - {id: fridge_back, shape: box, size: [0.03, 0.54, 1.70], pose: {frame: fridge, xyz: [0.585, 0, 0.85]}}
  - {id: fridge_top, shape: box, size: [0.57, 0.54, 0.03], pose: {frame: fridge, xyz: [0.285, 0, 1.685]}}
  - {id: fridge_crisper, shape: box, size: [0.57, 0.54, 0.40], pose: {frame: fridge, xyz: [0.285, 0, 0.20]},
     description: "crisper drawers and compressor; its top (z 0.40) is the lowest level"}
  - {id: shelf_1, shape: box, size: [0.55, 0.54, 0.02], pose: {frame: fridge, xyz: [0.295, 0, 0.67]}}
  - {id: shelf_2, shape: box, size: [0.55, 0.54, 0.02], pose: {frame: fridge, xyz: [0.295, 0, 0.95]}}
  - {id: shelf_3, shape: box, size: [0.55, 0.54, 0.02], pose: {frame: fridge, xyz: [0.295, 0, 1.23]}}
  # Door hinged at the front right edge (fridge (0, -0.30)), opened 110 degrees towards the user.
  - {id: fridge_door, shape: box, size: [0.06, 0.60, 1.70],
     pose: {frame: fridge, xyz: [-0.27165, -0.43080, 0.85], rpy: [0, 0, 1.91986]}}
  - {id: door_bin_low, shape: box, size: [0.10, 0.50, 0.10],
     pose: {frame: fridge, xyz: [-0.29901, -0.35562, 0.55], rpy: [0, 0, 1.91986]}}
  - {id: door_bin_high, shape: box, size: [0.10, 0.50, 0.10],
     pose: {frame: fridge, xyz: [-0.29901, -0.35562, 1.10], rpy: [0, 0, 1.91986]}}

  # ---- fridge contents that are not targets -----------------------------------------------
  - {id: cabbage, shape: cloud, file: cabbage.pcd, point_radius: 0.005,
     pose: {frame: fridge, xyz: [0.40, 0.10, 0.40]}, material: vegetable}
  - {id: jar, shape: cylinder, radius: 0.045, length: 0.10, pose: {frame: fridge, xyz: [0.44, 0.15, 0.73]},
     material: transparent}
  - {id: butter, shape: box, size: [0.12, 0.08, 0.06], pose: {frame: fridge, xyz: [0.45, 0.0, 0.99], rpy: [0, 0, 0.3]},
     material: can_paint}
  - {id: milk, shape: box, size: [0.07, 0.07, 0.20], pose: {frame: fridge, xyz: [0.42, -0.17, 1.34]}}

  # ---- target cans (r 0.033, h 0.12), centres at mid-height; levels z 0.46, 0.74, 1.02, 1.30 --
  # Tasks 1-5: training and testing (red in the paper's Fig. 17).
  - {id: can_1, role: target, target_id: 1, shape: cylinder, radius: 0.033, length: 0.12, material: can_paint,
     pose: {frame: fridge, xyz: [0.15, 0.00, 0.74]}, pregrasp: {frame: fridge, xyz: [0.15, 0.00, 0.74], rpy: [0, 0, 0.0]}}
  - {id: can_2, role: target, target_id: 2, shape: cylinder, radius: 0.033, length: 0.12, material: can_paint,
     pose: {frame: fridge, xyz: [0.13, -0.12, 0.46]}, pregrasp: {frame: fridge, xyz: [0.13, -0.12, 0.46], rpy: [0, 0, -0.188222]}}
  - {id: can_3, role: target, target_id: 3, shape: cylinder, radius: 0.033, length: 0.12, material: black,
     pose: {frame: fridge, xyz: [0.16, 0.12, 1.02]}, pregrasp: {frame: fridge, xyz: [0.16, 0.12, 1.02], rpy: [0, 0, 0.179853]}}
  - {id: can_4, role: target, target_id: 4, shape: cylinder, radius: 0.033, length: 0.12, material: can_paint,
     pose: {frame: fridge, xyz: [0.14, -0.05, 1.30]}, pregrasp: {frame: fridge, xyz: [0.14, -0.05, 1.30], rpy: [0, 0, -0.077967]}}
  - {id: can_5, role: target, target_id: 5, shape: cylinder, radius: 0.033, length: 0.12, material: shiny,
     pose: {frame: fridge, xyz: [0.12, -0.14, 1.02]}, pregrasp: {frame: fridge, xyz: [0.12, -0.14, 1.02], rpy: [0, 0, -0.222082]}}
  # Tasks 6-10: testing only (blue in Fig. 17).
  - {id: can_6, role: target, target_id: 6, shape: cylinder, radius: 0.033, length: 0.12, material: black,
     pose: {frame: fridge, xyz: [0.17, 0.13, 0.46]}, pregrasp: {frame: fridge, xyz: [0.17, 0.13, 0.46], rpy: [0, 0, 0.191648]}}
  - {id: can_7, role: target, target_id: 7, shape: cylinder, radius: 0.033, length: 0.12, material: can_paint,
     pose: {frame: fridge, xyz: [0.18, 0.16, 0.74]}, pregrasp: {frame: fridge, xyz: [0.18, 0.16, 0.74], rpy: [0, 0, 0.231091]}}
  - {id: can_8, role: target, target_id: 8, shape: cylinder, radius: 0.033, length: 0.12, material: shiny,
     pose: {frame: fridge, xyz: [0.12, -0.16, 0.74]}, pregrasp: {frame: fridge, xyz: [0.12, -0.16, 0.74], rpy: [0, 0, -0.252554]}}
  - {id: can_9, role: target, target_id: 9, shape: cylinder, radius: 0.033, length: 0.12, material: can_paint,
     pose: {frame: fridge, xyz: [0.17, 0.15, 1.30]}, pregrasp: {frame: fridge, xyz: [0.17, 0.15, 1.30], rpy: [0, 0, 0.220249]}}
  - {id: can_10, role: target, target_id: 10, shape: cylinder, radius: 0.033, length: 0.12, material: can_paint,
     pose: {frame: fridge, xyz: [0.20, -0.01, 1.02]}, pregrasp: {frame: fridge, xyz: [0.20, -0.01, 1.02], rpy: [0, 0, -0.014285]}}

  # ---- wheelchair user (role user), seated at the origin facing +x ------------------------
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
