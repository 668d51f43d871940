# Placement spec for a Si1143 skin on the Viper850 (our design; not from the paper).
# Regenerate with: skinaid skin generate --spec calib/skins/viper850.spec.yaml
layout: viper850
description: "Viper850 skin: taxels at 50 mm spacing, 36 Si1143 (30 deg FOV) on the upper arm, forearm and flange"
date: "2026-12-14"
robot: ../robots/viper850.urdf
tip_link: flange
connectivity: {rule: either, max_distance: 0.25, max_angle_deg: 70}
taxels: {spacing: 0.05}
virtual: proximity
links:
  link2:
    proximity:
      - {type: Si1143, fov_deg: 30, ring: {geometry: capsule_upper_arm, at: 0.3, count: 6, phase_deg: 0}}
      - {type: Si1143, fov_deg: 30, ring: {geometry: capsule_upper_arm, at: 0.8, count: 6, phase_deg: 30}}
  link4:
    proximity:
      - {type: Si1143, fov_deg: 30, ring: {geometry: capsule_forearm, at: 0.3, count: 6, phase_deg: 0}}
      - {type: Si1143, fov_deg: 30, ring: {geometry: capsule_forearm, at: 0.8, count: 6, phase_deg: 30}}
  link6:
    proximity:
      - {type: Si1143, fov_deg: 30, ring: {geometry: flange_body, at: 0.3, count: 6, phase_deg: 0}}
      - {type: Si1143, fov_deg: 30, ring: {geometry: flange_body, at: 0.8, count: 6, phase_deg: 30}}
