# Figure-eight (Lissajous 1:2) with a slow yaw oscillation of the payload.
name: figure8
description: A 1 kg payload flies a 1.2 m x 0.6 m figure-eight in 16 s while yawing +-20 deg.
seed: 2
duration_s: 20
payload: {mass_kg: 1.0, inertia_kgm2: [0.125, 0.125, 0.1666667]}
quadrotors: {count: 3}
cables: {length_m: 1.0}
trajectory:
  type: lissajous
  center_m: [0, 0, 1.5]
  amplitude_m: [1.2, 0.6, 0.0]
  period_s: 16
  frequency_ratio: [1, 2, 0]
  ramp_s: 3
  attitude: {axis: [0, 0, 1], amplitude_deg: 20, period_s: 12, start_time_s: 2, ramp_s: 3}
