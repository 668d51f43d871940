
# Simulated operators for the tele-assistance experiments (include/skinaid/sim/operator.hpp).
# Each parameter of OperatorParams is drawn per operator from the distribution given here,
# clipped to [min, max]; parameters not listed keep their defaults. The model was NOT tuned to
# reproduce the paper's results; every number below is set from the cited literature or, where
# marked "ours", chosen once from the robot's and the task's scale and left alone.
# Units: m, s, rad, N. Produced by hand, 2026-12-14.
description: "Population of able-bodied remote operators (undergraduates, as in the paper)"
parameters:
  speed:      {dist: lognormal, median: 0.12, sigma: 0.30, min: 0.05, max: 0.30,
               source: "ours: preferred peak tip speed of a 1.3 m assistive arm driven through a velocity mode (ASIBOT's own speed limits are of this order); spread 30 % between people"}
  rate:       {dist: lognormal, median: 0.8, sigma: 0.25, min: 0.3, max: 1.5,
               source: "ours: peak end-effector rotation rate, same reasoning"}
  fitts_a:    {dist: normal, mean: 0.25, sd: 0.05, min: 0.10, max: 0.45,
               source: "Fitts intercept, range of MacKenzie 1992 (aimed movements with input devices)"}
  fitts_b:    {dist: normal, mean: 0.17, sd: 0.03, min: 0.08, max: 0.30,
               source: "Fitts slope [s/bit], MacKenzie 1992 (about 0.1-0.25 s/bit for 3D devices)"}
  reaction:   {dist: normal, mean: 0.25, sd: 0.04, min: 0.15, max: 0.40,
               source: "visuomotor reaction time, Welford 1980 / Schmidt & Lee, Motor Control and Learning"}
  noise:      {dist: normal, mean: 0.08, sd: 0.02, min: 0.02, max: 0.16,
               source: "signal-dependent noise (Harris & Wolpert 1998): relative endpoint error about 5-10 % of the amplitude at moderate speed (Schmidt et al. 1979, impulse variability)"}
  undershoot: {dist: normal, mean: 0.92, sd: 0.03, min: 0.80, max: 1.0,
               source: "primary sub-movements undershoot by a few percent (Elliott, Helsen & Chua 2001)"}
  stiffness:  {dist: normal, mean: 300, sd: 80, min: 120, max: 600,
               source: "hand/arm endpoint stiffness while holding a stylus, a few hundred N/m (Mussa-Ivaldi, Hogan & Bizzi 1985)"}
  backoff:    {dist: normal, mean: 0.04, sd: 0.01, min: 0.02, max: 0.07, source: "ours"}
  caution:    {dist: normal, mean: 0.8, sd: 0.05, min: 0.6, max: 0.95, source: "ours"}
  adapt_up:   {dist: constant, value: 0.05, source: "ours"}
  adapt_down: {dist: constant, value: 0.15, source: "ours"}
  explore:    {dist: constant, value: 1.25,
               source: "paper 5.4: while the aid learned, participants 'moved the robot arm at a velocity that was slightly above what they could normally control'; 'slightly above' read as +25 % (ours)"}
  comfort:    {dist: constant, value: 0.5,
               source: "paper 4.3.5 / 5.3.5: participants ended the training once the aid was comfortable; read as a clean trial in which the aid slowed the arm for at least 0.5 s (ours)"}
