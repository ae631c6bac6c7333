# Issue #16, atlas 1: where each controller flies group B, over the true payload mass and the
# disturbance scale. 12 x 10 cells x 2 controllers x 3 seeds = 720 runs of 20 s (docs/guides/atlas.md has the cost).
#   sandbox atlas atlases/group_b_mass_disturbance.yaml --out runs/atlas_group_b
# The controllers keep group B's model (1 kg, J0' of 1 kg); only the plant's payload mass moves, its
# inertia stays group B's (diag(0.688, 0.594, 0.783) kg m^2). disturbances.scale multiplies every
# disturbance channel of the scenario: 0 is none, 1 is group B's strong force Δx0^B and noise.
# Above about 8.8 kg the rotors cannot hold the payload at hover even without a disturbance
# (thrust_max 40 N, 30 deg cables: tests/integration/test_atlas.py derives it), so the map's right edge is physics.
name: group_b_mass_disturbance
description: "Group B (_cable): true payload mass 0.5-8 kg (model 1 kg) against the disturbance scale 0-1.5."
base: ../scenarios/paper_group_b_cable.yaml
duration_s: 20
axes:
  - {field: payload.mass_kg, linspace: [0.5, 8, 12], label: true payload mass}
  - {field: disturbances.scale, linspace: [0, 1.5, 10], label: disturbance scale, unit: "× group B"}
controllers: [baseline, adaptive_neuro]
seeds: 3
