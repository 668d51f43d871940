# Adaptive aid parameters for the paper's experiment 2 skin (calib/skins/asibot5-exp2.yaml):
# as experiment 1 (see paper-exp1.yaml for units and the reasoning behind the values), with
# collisions signalled by fixed-length low-frequency pulses (paper 5.2). The layout's
# connectivity rule (0.25 m / 70 deg) lowers m_conn, so the stability margin is larger.
# gamma and taxel_scale follow paper-exp1.yaml (2026-12-17, fourth session).
# Produced by hand, 2026-12-14.
description: "Paper experiment 2: Si1143 inputs normalised, connectivity-limited networks"
scenario: fridge
learning: {enabled: true, gamma: 0.008, eta: 0.01, epsilon: 0.3, reference_dt: 0.02, w_max: 1.0}
inputs: {taxel_scale: 20000.0, collision_threshold: 0.5, proximity: normalized, proximity_max: 1.0}
ratio: {alpha: 0.0, beta: 100.0, epsilon_k: 0.01}
limiter: {mode: global}
feedback: {k_spring: 100.0, k_prox: [2.0, 2.0, 2.0], r_sat: 4.0, min_displacement: 0.0001}
ttc: {enabled: false, tau_ref: 0.5}
audio: {sample_rate: 16000, tone_hz: 1000, alternation_per_ratio: 2.0, max_alternation_hz: 20, r_on: 1.0, collision_hz: 200, collision_pulse_s: 0.15, amplitude: 0.5}
