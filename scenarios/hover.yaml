# Hover at a set-point with a matched model: the controller's reference payload equals the plant's.
name: hover
description: Three quadrotors hold a 1 kg payload still at 1 m; the model is matched.
seed: 0
duration_s: 10
rates: {physics_hz: 1000, control_hz: 500}
payload: {mass_kg: 1.0, inertia_kgm2: [0.125, 0.125, 0.1666667]}
quadrotors: {count: 3}
cables: {length_m: 1.0, attachment_radius_m: 0.5, attachment_height_m: 0.1}
controller:
  name: baseline
  reference: {payload_mass_kg: 1.0, payload_inertia_kgm2: [0.125, 0.125, 0.1666667]}
  allocation: {cable_angle_deg: 30}
trajectory:
  type: hover
  position_m: [0, 0, 1]
