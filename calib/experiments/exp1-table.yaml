# Experiment 1's protocol (calib/experiments/exp1.yaml: operators, conditions, sessions, delay,
# skin, aid) on the table scene (scenes/table/: the user at a dining table, the arm docked on the
# user's left, five targets among a plate, a book and a fruit bowl). No parameter was chosen on
# this scene: it tests whether exp1's results carry over. The paper has no figures for it.
# Units: s, m, Hz, rad. Produced by hand, 2026-12-21.
name: exp1-table
description: "Experiment 1's protocol on the table scene (generalisation: a scene the aid was not tuned on)"
seed: 1
scene: ../../scenes/table/scene.yaml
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
operator: {model: decision, scene_camera: behind_user}
logs: {operator: 1}
