# Adaptive aid parameters for the paper's experiment 2 skin (calib/skins/asibot5-exp2.yaml):
# as experiment 1 (see paper-exp1.yaml for units and the reasoning behind the values), with
# collisions signalled by fixed-length low-frequency pulses (paper 5.2). The layout's
# connectivity rule (0.25 m / 70 deg) lowers m_conn, so the stability margin is larger.
# gamma and w_max as paper-exp1.yaml (2026-12-17, fourth session). taxel_scale by the same
# measured criterion (d) as paper-exp1.yaml, on exp2 (seed 1, full protocol): the median training
# collision episode raised the gripper's largest weight by 0.04 at 3000 per N, 0.07 at 6000,
# 0.27 at 8000 and 0.86 at 20000; 8000 is the closest to w* = 0.147 (in ratio). The Si1143's
# 30 deg cones see more than the experiment-1 sensors, so the same scale teaches more.
# Produced by hand, 2026-12-14.
description: "Paper experiment 2: Si1143 inputs normalised, connectivity-limited networks"
scenario: fridge
learning: {enabled: true, gamma: 0.008, eta: 0.01, epsilon: 0.3, reference_dt: 0.02, w_max: 1.0}
inputs: {taxel_scale: 8000.0, collision_threshold: 0.5, proximity: normalized, proximity_max: 1.0}
ratio: {alpha: 0.0, beta: 100.0, epsilon_k: 0.01}
limiter: {mode: global}
feedback: {k_spring: 100.0, k_prox: [2.0, 2.0, 2.0], r_sat: 4.0, min_displacement: 0.0001}
ttc: {enabled: false, tau_ref: 0.5}
# Speed and separation envelope (docs/ssm.md): off, so the experiments are the paper's.
ssm: {enabled: false}
audio: {sample_rate: 16000, tone_hz: 1000, alternation_per_ratio: 2.0, max_alternation_hz: 20, r_on: 1.0, collision_hz: 200, collision_pulse_s: 0.15, amplitude: 0.5}
