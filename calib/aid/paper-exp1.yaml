# Adaptive aid parameters for the paper's experiment 1 skin (calib/skins/asibot5-exp1.yaml).
# Units: gamma, eta, epsilon [1]; reference_dt [s]; beta [s/m]; k_spring [N/m]; k_prox [N];
# audio rates [Hz], pulse length [s]. The paper gives the equations, not the values: these are
# ours, chosen by the criteria below (see `skinaid report` and the README, "The adaptive aid").
# (a) Ratio: free-space motion at 0.5 m/s is not slowed (r = beta v eps_k = 0.5); with learned
#     w p = 0.073 the aid starts slowing (r = 1) the operators' median preferred speed, 0.12 m/s
#     (calib/operators/population.yaml): w* = 0.147 at a reading p = 0.5.
# (b) Forgetting slow (paper Fig. 21: the weights "grow with collisions ... and decay slowly
#     otherwise"): eq. 4 is dw = (gamma eps / m) ((eta / eps) o p - w), so weights without
#     collisions fall with time constant m dt_ref / (gamma eps); gamma = 0.008 halves them over
#     one training session of exp1 (15 trials, about 125 s of motion on the 22-input gripper).
#     Until 2026-12-17 (fourth session) gamma was 0.08 (13-18 s): a collision was forgotten
#     within two or three trials, and most operators froze weights of ~0 (README, Results).
# (c) Stability: eta * m_conn * p_max^2 < epsilon and gamma * epsilon <= 1 (params.hpp); m_conn
#     = 22 on the gripper: 0.22 < 0.3. This caps the gain eta / eps, so only the collision input
#     scale is left to set how much one contact teaches.
# (d) Collision input scale, measured (README, "The adaptive aid", calibration): with the aid
#     on, a contact stops the arm at once, so the taxel forces stay small (median summed impulse
#     about 1 N s per collision episode, whatever the scale). taxel_scale is set so that the
#     median training collision episode raises the gripper's largest weight by w* (criterion a):
#     20000 per N gave a median of 0.16 per episode (seed 1, 9 operators, 21 episodes; 2000 per
#     N gave 0.0004). The collision input alone still gives r_max >> 1 on contact.
# Produced by hand, 2026-12-14; gamma and taxel_scale changed 2026-12-17 by (b) and (d).
description: "Paper experiment 1: normalised IR inputs, global limiter, alpha_proj = 0"
scenario: fridge
learning: {enabled: true, gamma: 0.008, eta: 0.01, epsilon: 0.3, reference_dt: 0.02, w_max: 1.0}
inputs: {taxel_scale: 20000.0, collision_threshold: 0.5, proximity: normalized, proximity_max: 1.0}
ratio: {alpha: 0.0, beta: 100.0, epsilon_k: 0.01}
limiter: {mode: global}
feedback: {k_spring: 100.0, k_prox: [2.0, 2.0, 2.0], r_sat: 4.0, min_displacement: 0.0001}
ttc: {enabled: false, tau_ref: 0.5}
# Speed and separation envelope (docs/ssm.md): off, so the experiments are the paper's.
ssm: {enabled: false}
audio: {sample_rate: 16000, tone_hz: 1000, alternation_per_ratio: 2.0, max_alternation_hz: 20, r_on: 1.0, collision_hz: 200, collision_pulse_s: 0.15, amplitude: 0.5}
