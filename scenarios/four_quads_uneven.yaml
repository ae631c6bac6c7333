# Four quadrotors on cables of different lengths, attachment points at the corners of the box,
# carrying a 2 kg payload from one set-point to another (minimum jerk).
name: four_quads_uneven
description: Four quadrotors, cables of 0.8-1.4 m, a 2 kg payload moved 1.5 m by a minimum-jerk profile.
seed: 3
duration_s: 12
payload: {mass_kg: 2.0, inertia_kgm2: [0.25, 0.25, 0.3333333]}
quadrotors: {count: 4}
cables:
  length_m: [0.8, 1.0, 1.2, 1.4]
  attachment_points_m: [[0.5, 0.5, 0.1], [-0.5, 0.5, 0.1], [-0.5, -0.5, 0.1], [0.5, -0.5, 0.1]]
controller:
  reference: {payload_mass_kg: 2.0, payload_inertia_kgm2: [0.25, 0.25, 0.3333333]}
  allocation: {cable_angle_deg: 25}
trajectory:
  type: min_jerk
  start_m: [0, 0, 1.5]
  goal_m: [1.5, 0.5, 2.0]
  start_time_s: 2
  duration_s: 5
