# Robot configuration: AMOR-like 6-DOF wheelchair-mounted arm, full twist in the tcp frame.
# Produced by hand, 2026-12-14.
description: "AMOR-like 6-DOF arm, full twist in the tcp frame"
robot: amor6.urdf
tip_link: tcp
task:
  frame: tip
  rows: [vx, vy, vz, wx, wy, wz]
inverse: {damping: 0.001, refinement_steps: 4, horizon: 0.02, respect_limits: true}
