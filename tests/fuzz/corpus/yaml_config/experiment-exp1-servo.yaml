# Experiment 1 with the optional `servo` condition (issue 7), kept small: 3 operators, tasks 1, 3
# and 5, no familiarization, one training and one measured session of 2 repetitions per task.
# Conditions: none (benchmark), learned (the paper's aid) and servo (the learned aid with the
# hand camera's AprilTag visual servo blended into the delayed operator command on the robot
# side, the operator keeping authority; vision/experiment_assist.hpp). The hand camera is
# rendered at 320x240 (decimate 2 of the 640x480 hand-rgb camera) at 10 Hz to keep it cheap.
# Otherwise as exp1.yaml (300 ms mean delay, experiment-1 skin and aid).
# Units: s, m, Hz, rad. Format: README "The tele-assistance experiment". Produced by hand, 2026-12-17.
name: exp1-servo
description: "Experiment 1 (300 ms delay) with the visual-servo shared-control condition"
seed: 1
scene: ../../scenes/fridge/scene.yaml
robot: ../robots/asibot5.yaml
layout: ../skins/asibot5-exp1.yaml
aid: ../aid/paper-exp1.yaml
sensors: ../sensors
population: ../operators/population.yaml
operators: 3
conditions: [none, learned, servo]
reference: none
tasks: [1, 3, 5]
training_tasks: [1, 3, 5]
familiarization: {sessions: 0, repetitions: 0}
training: {sessions: 1, repetitions: 2}
measured: {sessions: 1, repetitions: 2}
delay: {mean: 0.300, sd: 0.030, cutoff: 0.1, command_share: 1.0}
trial: {timeout: 90, control_rate: 125, sensor_rate: 50, log_rate: 50, sensor_noise: true,
       rest_q: [0, -0.84, 2.5, -0.09, 0]}
distance: {threshold: 0.02, source: geometry}
# The hand camera and servo of the servo condition (defaults shown; camera: the shipped
# hand-rgb.xml when omitted).
servo: {camera: ../cameras/hand-rgb.xml, camera_name: hand_rgb, rate: 10, decimate: 2,
        tag_size: 0.03, lambda: 0.6, max_v: 0.08, max_w: 0.4, authority_v: 0.05,
        authority_w: 0.3, engage: 0.07}
logs: {operator: 1}
paper:
  source: "section 4.4, Fig. 10 and 11a (learned vs none; the paper has no servo condition)"
  overall_relative_change: -0.126
  overall_z: 2.666
  overall_p: 0.004
  tasks: {3: {z: 2.547, p: 0.008}, 5: {z: 2.666, p: 0.004}}
