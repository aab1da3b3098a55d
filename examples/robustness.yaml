# Robustness campaign (auv-campaign): the paper's scenario under ±20 % error on every true
# coefficient and twice the paper's disturbance loads, with random ripple, initial state and
# path. SMC, FSMC and the robust law run on the same draws. Trial k is reproducible from
# (this file, seed, k):
#   auv-campaign examples/robustness.yaml                       # all trials, report under runs/
#   auv-campaign examples/robustness.yaml --trials 100          # a quick look
#   auv-campaign examples/robustness.yaml --trial 17 --law fsmc # one draw, scalar loop
name: robustness
base: paper               # src/auv_bringup/config/paper_scenario.yaml (docs/paper_notes.md)
seed: 20240601
trials: 1000
law: all                  # smc, fsmc and robust on the same draws
parameters:
  # True plant: each coefficient independently base × U(0.8, 1.2). The controller keeps
  # the paper's nominal model, so its model error is this on top of the paper's own
  # (m̄11 = 0.8 m11, d̄33 = 0.69 d33, ...). Zero coefficients (du2, du3, dq2, dq3) stay zero.
  "plant.*": {dist: uniform, rel: 0.2}
  # Disturbance (31): twice the paper's loads, f(t) = 1 + a sin(ω t + φ) with random ripple.
  disturbance.tau_Ex: {dist: fixed, factor: 2.0}
  disturbance.tau_Ez: {dist: fixed, factor: 2.0}
  disturbance.tau_Eq: {dist: fixed, factor: 2.0}
  disturbance.amplitude: {dist: uniform, low: 0.0, high: 0.2}
  disturbance.omega: {dist: uniform, low: 0.5, high: 4.0}
  disturbance.phase: {dist: uniform, low: -3.141592653589793, high: 3.141592653589793}
  # Initial state: small perturbations around (x, z, θ, u, w, q) = (2, 11, 0, 1.5, 0, 0).
  initial.x: {dist: uniform, offset: [-0.5, 0.5]}
  initial.z: {dist: normal, std: 0.3, clip: [10.0, 12.0]}
  initial.theta: {dist: uniform, offset: [-0.05, 0.05]}
  initial.u: {dist: uniform, low: 1.2, high: 1.8}
  initial.w: {dist: uniform, offset: [-0.05, 0.05]}
  initial.q: {dist: uniform, offset: [-0.02, 0.02]}
  # Path (30): where and how steeply the depth step happens.
  path.tanh.s_c: {dist: uniform, offset: [-5.0, 5.0]}
  path.tanh.width: {dist: uniform, factor: [0.8, 1.2]}
