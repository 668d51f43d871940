# Adaptive aid parameters for the experiment-1 skin WITH depth inputs (the experiment's 'fused'
# condition, skin::with_depth_inputs: one depth input per distinct IR / virtual sensor pose). With
# the face- and sector-aligned virtual sensors of asibot5-exp1.yaml (2026-12-17) the gripper has 22
# IR inputs + 33 depth inputs (22 IR poses + 15 face virtual sensors, 4 poses shared), so
# m_conn = 55 instead of 44. Identical to paper-exp1.yaml except eta, lowered from 0.01 to 0.005
# to keep the stability condition eta * m_conn * p_max^2 < epsilon (0.005 * 55 = 0.275 < 0.3;
# 0.006, the value before, would give 0.33). Everything else, and the reasoning for it, as in
# paper-exp1.yaml (gamma and taxel_scale follow it). Produced by hand, 2026-12-14; eta changed
# 2026-12-17; gamma and taxel_scale 2026-12-17 (fourth session), with paper-exp1.yaml.
description: "Experiment 1 with depth inputs (fused): normalised IR and depth inputs, global limiter, alpha_proj = 0"
scenario: fridge
learning: {enabled: true, gamma: 0.008, eta: 0.005, epsilon: 0.3, reference_dt: 0.02, w_max: 1.0}
inputs: {taxel_scale: 200.0, collision_threshold: 0.5, proximity: normalized, proximity_max: 1.0}
ratio: {alpha: 0.0, beta: 100.0, epsilon_k: 0.01}
limiter: {mode: global}
feedback: {k_spring: 100.0, k_prox: [2.0, 2.0, 2.0], r_sat: 4.0, min_displacement: 0.0001}
ttc: {enabled: false, tau_ref: 0.5}
audio: {sample_rate: 16000, tone_hz: 1000, alternation_per_ratio: 2.0, max_alternation_hz: 20, r_on: 1.0, collision_hz: 200, collision_pulse_s: 0.15, amplitude: 0.5}
