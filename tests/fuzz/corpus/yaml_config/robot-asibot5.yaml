# Robot configuration: the ASIBOT-like 5-DOF arm as used in the paper's experiments.
# The operator commands x, z, pitch and yaw velocities in the end-effector frame (paper 4.3.3);
# they are resolved into joint velocities by the damped, refined inverse (paper Fig. 7).
# Units: damping [-], horizon [s]. Produced by hand, 2026-12-14.
description: "ASIBOT-like 5-DOF arm, paper task rows x, z, pitch, yaw in the end-effector frame"
robot: asibot5.urdf
base_link: base_link
tip_link: tcp
task:
  frame: tip
  rows: [vx, vz, wy, wz]
inverse:
  damping: 0.001
  refinement_steps: 4
  horizon: 0.02
  respect_limits: true
