# Experiment 2 of the paper (section 5) in simulation: 8 operators, tasks 1-10 where 6-10 are never
# seen in training, 4 measured repetitions per task and condition, round-trip delay 600 ms
# (sd 120 ms), the Si1143 skin with the connectivity limits (0.25 m / 70 degrees). Protocol
# (5.3.5): a familiarization day ("the first day was used for training only"; 3 sessions of 20
# attempts a day: here 3 sessions of 4 repetitions of tasks 1-5), then per condition one
# training session of 20 attempts on tasks 1-5 (learning on for the aided conditions), then two
# measured sessions of 20 attempts (2 repetitions of tasks 1-10). The operator model is the
# deciding one (docs/operator-model.md); `operator: {model: fixed-speed}` selects the earlier one.
# Units: s, m, Hz, rad. Produced by hand, 2026-12-14.
name: exp2
description: "Paper experiment 2: 600 ms mean variable delay, Si1143 skin, tasks 1-10 (6-10 unseen)"
seed: 2
scene: ../../scenes/fridge/scene.yaml
robot: ../robots/asibot5.yaml
layout: ../skins/asibot5-exp2.yaml
aid: ../aid/paper-exp2.yaml
sensors: ../sensors
population: ../operators/population.yaml
operators: 8
conditions: [none, learned, distance, pretrained]
reference: none
tasks: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]
training_tasks: [1, 2, 3, 4, 5]
familiarization: {sessions: 3, repetitions: 4}
training: {sessions: 1, repetitions: 4}
measured: {sessions: 2, repetitions: 2}
pretrain_trials: 30
delay: {mean: 0.600, sd: 0.120, cutoff: 0.1, command_share: 1.0}
trial: {timeout: 120, control_rate: 125, sensor_rate: 50, log_rate: 50, sensor_noise: true,
       rest_q: [0, -0.84, 2.5, -0.09, 0]}
distance: {threshold: 0.02}
operator: {model: decision, scene_camera: behind_user}
logs: {operator: 1}
paper:
  source: "section 5.4, Fig. 18 and 19a"
  overall_relative_change: -0.165
  overall_z: 2.381
  overall_p: 0.016
  tasks: {5: {z: 2.521, p: 0.008}, 10: {z: 2.381, p: 0.016}}
