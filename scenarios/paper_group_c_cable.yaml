# Paper group C on the full PyBullet cable plant with the controller's default settings:
# paper_group_c.yaml's payload, trajectory and disturbances, and the paper's first-level and
# network gains, but the defaults' lower level, network centres, adaptation rates and dead zone
# (docs/results/reproduction.md, 'Deviations from the paper', lists each with its evidence).
# Deviation kept in this file only:
#   - kR0 = 80 and kOmega0 = 17.89 (= 2 sqrt(80)) for BOTH controllers, instead of 20 and 10: with
#     20 the baseline turns over even on the payload-only plant (6.09 s); its J0' is 5.5x below the
#     true J0, and at kR0 50-60 it still diverged, at 70 it completed with 45 deg RMS.
name: paper_group_c_cable
description: "Group C: 5 kg payload (model 1 kg) and the paper's strong disturbance moment; the default controller settings on the cable plant."
seed: 13
duration_s: 20
rates: {physics_hz: 1000, control_hz: 500}
payload: {mass_kg: 5.0, inertia_kgm2: [0.688, 0.594, 0.783]}
quadrotors: {count: 3}
cables: {length_m: 1.0, attachment_radius_m: 0.5, attachment_height_m: 0.1}
controller:
  name: baseline
  reference: {payload_mass_kg: 1.0, payload_inertia_kgm2: [0.125, 0.125, 0.1666667]}
  payload: {kp: [20, 20, 1000], kd: [10, 10, 200], kR: 80, kOmega: 17.89, Q: [[0.05, 0.05], [0.05, 0.05], [1, 1]]}
  integral: {h_x0: 1.0, h_R0: 0.1, h_xi: 0.1, c_q: 0.01}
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
