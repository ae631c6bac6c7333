# A 1 m circle with a 10 s period at 1.5 m; matched model, small noise gusts on every body.
name: circle
description: Three quadrotors fly a 1 kg payload around a 1 m circle (period 10 s) with light gusts.
seed: 1
duration_s: 20
rates: {physics_hz: 1000, control_hz: 500}
payload: {mass_kg: 1.0, inertia_kgm2: [0.125, 0.125, 0.1666667]}
quadrotors: {count: 3}
cables: {length_m: 1.0}
controller:
  name: baseline
  reference: {payload_mass_kg: 1.0, payload_inertia_kgm2: [0.125, 0.125, 0.1666667]}
trajectory:
  type: circle
  center_m: [0, 0, 1.5]
  radius_m: 1.0
  period_s: 10
  ramp_s: 3
disturbances:
  payload_force: [[{type: noise, std: 0.2, bandwidth_hz: 1}], [{type: noise, std: 0.2, bandwidth_hz: 1}], 0]
  quadrotor_force: [[{type: noise, std: 0.1, bandwidth_hz: 2}], [{type: noise, std: 0.1, bandwidth_hz: 2}], 0]
