# Paper group C (Gao, Tomita & Kamimura, ACC 2025, Sec. V): real plant m0 = 5 kg, J0 = diag(0.688, 0.594, 0.783), and the strong disturbance moment
# Delta_R0^C = [10 sin(t - 5), 0, 0] N m about b01 from t = 5 s (caption of Fig. 4) on top of the small ones.
# Reference model m0' = 1 kg, J0' = diag(1/8, 1/8, 1/6); the paper's first-level, integral and
# adaptive-neuro gains and rates; the controller defaults share its gains but not its network centres,
# rates or dead zone (docs/results/reproduction.md).
# Trajectory: a 1 m circle (period 10 s, 3 s ramp) at 1.5 m while the payload yaws +-15 deg
# (period 8 s): translation and rotation at once.
# "Full disturbances" on every body, chosen small: band-limited noise (2 Hz) of 0.3 N on the payload
# and 0.1 N on each quadrotor per axis, 0.05 N m on the payload and 0.005 N m on each quadrotor.
name: paper_group_c
description: "Group C: 5 kg payload (model 1 kg) and the paper's strong disturbance moment."
seed: 13
duration_s: 20
rates: {physics_hz: 1000, control_hz: 500}
payload: {mass_kg: 5.0, inertia_kgm2: [0.688, 0.594, 0.783]}
quadrotors: {count: 3}
cables: {length_m: 1.0, attachment_radius_m: 0.5, attachment_height_m: 0.1}
controller:
  name: baseline
  reference: {payload_mass_kg: 1.0, payload_inertia_kgm2: [0.125, 0.125, 0.1666667]}
  payload: {kp: [20, 20, 1000], kd: [10, 10, 200], kR: 20, kOmega: 10, Q: [[0.05, 0.05], [0.05, 0.05], [1, 1]]}
  integral: {h_x0: 1.0, h_R0: 0.1, h_xi: 0.1, c_q: 0.01}
  # layout: grid, dead_zone: false, no leakage, per-axis estimates and no gate keep the paper's
  # reading; the controller's defaults differ (docs/results/reproduction.md, 'Deviations from the paper').
  networks: {layout: grid, neurons: 5, gamma_x: [5000, 5000, 1000], gamma_R: [1500, 1500, 100], sigma_x: [0, 0, 0], sigma_R: [0, 0, 0]}
  # bound: hard reads Eqs. 9-10 as Fig. 3's caption describes them ("bounded to the preset maximum
  # values"); as printed the bound is soft, and the inertia estimate then runs away in group C.
  adaptation: {eta_m: 0.01, eta_J: 0.01, s_m: 0.01, s_J: 0.01, m_max: 6.0, J_max: [0.75, 0.75, 1.0], bound: hard, dead_zone: false,
               mass_estimate: per_axis, gate: false, hedging: false, sigma_m: 0, sigma_J: 0}
trajectory:
  type: circle
  center_m: [0, 0, 1.5]
  radius_m: 1.0
  period_s: 10
  ramp_s: 3
  attitude: {axis: [0, 0, 1], amplitude_deg: 15, period_s: 8, ramp_s: 2}
disturbances:
  payload_force: [[{type: noise, std: 0.3}], [{type: noise, std: 0.3}], [{type: noise, std: 0.3}]]
  payload_moment: 
    - [{type: noise, std: 0.05}, {type: expression, expr: "10 sin(t-5)", window: [5, .inf]}]
    - [{type: noise, std: 0.05}]
    - [{type: noise, std: 0.05}]
  quadrotor_force: [[{type: noise, std: 0.1}], [{type: noise, std: 0.1}], [{type: noise, std: 0.1}]]
  quadrotor_moment: [[{type: noise, std: 0.005}], [{type: noise, std: 0.005}], [{type: noise, std: 0.005}]]
