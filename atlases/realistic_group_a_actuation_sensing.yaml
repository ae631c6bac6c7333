# Group A (_cable) with every realistic stage of realistic_hover.yaml, over the
# rotors' time constant (spin-up and spin-down moved together) and the motion capture's latency.
# 6 x 5 cells x 2 controllers x 2 seeds = 120 runs of 20 s (docs/results/robustness.md has the cost).
#   sandbox atlas atlases/realistic_group_a_actuation_sensing.yaml --out runs/atlas_realistic_a
# The lower levels are realistic_hover.yaml's retune; the paper's payload gains of group A are
# replaced by it too (with them neither controller flies 30 ms rotors: docs/results/reproduction.md).
name: realistic_group_a_actuation_sensing
description: "Group A with realistic stages: motor time constant 5-100 ms against motion-capture latency 0-40 ms."
base: ../scenarios/paper_group_a_cable.yaml
duration_s: 20
set:
  controller.payload.kp: [16, 16, 36]
  controller.payload.kd: [8, 8, 12]
  controller.payload.kR: 16
  controller.payload.kOmega: 8
  controller.cable.kq: 16
  controller.cable.kw: 8
  controller.attitude.kR: [225, 225, 225]
  controller.attitude.kOmega: [30, 30, 30]
  # the incremental lower level of realistic_hover.yaml, without its integral retune (Q 1.0, h_x0
  # 300), under which group A's adaptive-neuro runs diverge (docs/results/robustness.md)
  controller.attitude.law: indi
  sensing.rotor_speeds.enabled: true
  actuation.model: rotors
  aerodynamics.enabled: true
  wind.mean_mps: [2.0, 0.0, 0.0]
  wind.turbulence.wind_speed_20ft_mps: 2.0
  sensing.model: mocap_imu
  estimation.model: filter
axes:
  - {field: actuation.rotors.time_constant_down_s, also: [actuation.rotors.time_constant_up_s],
     values: [0.005, 0.02, 0.04, 0.06, 0.08, 0.1], label: motor time constant (up and down)}
  - {field: sensing.mocap.latency_s, values: [0.0, 0.01, 0.02, 0.03, 0.04], label: motion-capture latency}
controllers: [baseline, adaptive_neuro]
seeds: 2
