# Experiment 1 of the paper (Stoelen et al. 2016, section 4) in simulation: 9 operators, tasks 1-5,
# 6 measured repetitions per task and condition, round-trip delay 300 ms (sd 30 ms) low-pass
# filtered at 0.1 Hz and added to the operator's input, the experiment-1 skin (229 taxels,
# 50 GP2D120 + 18 TCND5000). Protocol (4.3.5): a familiarization day ("the first day was used for
# training only", 4 sessions a day, here 4 sessions of 3 repetitions of every task like the later
# days' sessions), then per condition two training sessions (learning on for the aided
# conditions) and two measured sessions (weights frozen) of 3 repetitions of every task each, in
# a balanced condition order. The operator model is the deciding one (section operator,
# docs/operator-model.md); `operator: {model: fixed-speed}` selects the earlier model.
# Units: s, m, Hz, rad. Format: README "The tele-assistance experiment". Produced by hand, 2026-12-14.
name: exp1
description: "Paper experiment 1: 300 ms mean variable delay, experiment-1 skin, tasks 1-5"
seed: 1
scene: ../../scenes/fridge/scene.yaml
robot: ../robots/asibot5.yaml
layout: ../skins/asibot5-exp1.yaml
aid: ../aid/paper-exp1.yaml
sensors: ../sensors
population: ../operators/population.yaml
operators: 9
conditions: [none, learned, distance, pretrained, fused]
reference: none
tasks: [1, 2, 3, 4, 5]
training_tasks: [1, 2, 3, 4, 5]
familiarization: {sessions: 4, repetitions: 3}
training: {sessions: 2, repetitions: 3}
measured: {sessions: 2, repetitions: 3}
pretrain_trials: 30
delay: {mean: 0.300, sd: 0.030, cutoff: 0.1, command_share: 1.0}
trial: {timeout: 90, control_rate: 125, sensor_rate: 50, log_rate: 50, sensor_noise: true,
       rest_q: [0, -0.84, 2.5, -0.09, 0]}
distance: {threshold: 0.02, source: geometry}
# The fused condition (paper section 6, issue 6): the learned aid with depth inputs from the
# static Kinect behind the user (scene camera behind_user), one map per trial from the rest pose
# (the scene is static; rate 0), read out at 320x240 (decimate 2) to keep the protocol fast.
depth: {camera: ../cameras/kinect-v1.yaml, scene_camera: behind_user, rate: 0, decimate: 2,
        resolution: 0.02, leaf: 0.01, padding: 0.02, fov_deg: 30, noise: true,
        aid: ../aid/fused-exp1.yaml}
# The operator (docs/operator-model.md): it watches the scene camera behind the user and the
# end-effector camera (paper 4.3.2).
operator: {model: decision, scene_camera: behind_user}
logs: {operator: 1}
paper:
  source: "section 4.4, Fig. 10 and 11a"
  overall_relative_change: -0.126
  overall_z: 2.666
  overall_p: 0.004
  tasks: {3: {z: 2.547, p: 0.008}, 5: {z: 2.666, p: 0.004}}
