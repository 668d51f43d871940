# Robot configuration: Adept Viper 850 (kinematics of ViSP's vpViper850), full 6-D twist in the
# end-effector (flange) frame. Produced by hand, 2026-12-14.
description: "Adept Viper 850, full twist in the flange frame"
robot: viper850.urdf
tip_link: flange
task:
  frame: tip
  rows: [vx, vy, vz, wx, wy, wz]
inverse: {damping: 0.001, refinement_steps: 4, horizon: 0.02, respect_limits: true}
