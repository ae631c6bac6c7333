# figure8.yaml with every realistic stage on, as realistic_hover.yaml.
name: realistic_figure8
description: "figure8 with realistic stages: rotors (tau 30 ms), drag, a 2 m/s breeze with Dryden turbulence, 100 Hz motion capture 10 ms late, IMUs and the filter; lower levels retuned for the motor lag, on the incremental law with rotor telemetry."
seed: 2
duration_s: 20
payload: {mass_kg: 1.0, inertia_kgm2: [0.125, 0.125, 0.1666667]}
quadrotors: {count: 3}
cables: {length_m: 1.0}
controller:
  name: baseline
  # The lower levels retuned for the motor lag, as in realistic_hover.yaml.
  # Q's position weight 1.0 (0.05 in the defaults) and h_x0 300 make Eq. 15's integral hold the
  # breeze's steady drag within about 3 s (docs/results/reproduction.md, "The realistic stages").
  payload: {kp: [16, 16, 36], kd: [8, 8, 12], kR: 16, kOmega: 8, Q: [[1.0, 0.05], [1.0, 0.05], [1, 1]]}
  integral: {h_x0: 300}
  cable: {kq: 16, kw: 8}
  # The incremental law (docs/reference/indi.md) on the rotors' telemetry.
  attitude: {law: indi, kR: [225, 225, 225], kOmega: [30, 30, 30]}
trajectory:
  type: lissajous
  center_m: [0, 0, 1.5]
  amplitude_m: [1.2, 0.6, 0.0]
  period_s: 16
  frequency_ratio: [1, 2, 0]
  ramp_s: 3
  attitude: {axis: [0, 0, 1], amplitude_deg: 20, period_s: 12, start_time_s: 2, ramp_s: 3}
actuation:
  model: rotors
  rotors: {time_constant_up_s: 0.03, time_constant_down_s: 0.03}
aerodynamics: {enabled: true}
wind:
  mean_mps: [2.0, 0.0, 0.0]
  # MIL-F-8785C low-altitude Dryden turbulence for a 2 m/s wind (sigma_w = 0.2 m/s). The standard's
  # `light` preset assumes a 7.7 m/s wind; with it neither controller completes (docs/results/reproduction.md).
  turbulence: {wind_speed_20ft_mps: 2.0}
sensing: {model: mocap_imu, rotor_speeds: {enabled: true}}
estimation: {model: filter}
