# A small atlas that crosses a limit the physics sets: hover over the true payload mass and the hover
# cable angle. Three quadrotors of 0.755 kg with thrust_max 40 N (urdf/quadrotor.urdf) carry at most
# 9.8 kg at 10 deg, 8.4 kg at 35 deg and 5.5 kg at 60 deg: the tilted cables spend thrust sideways.
# tests/integration/test_atlas.py runs this file and derives those limits. 4 x 3 cells x 2 controllers x 1 seed = 24 runs of 3 s.
#   sandbox atlas atlases/hover_thrust_limit.yaml --out runs/atlas_hover
name: hover_thrust_limit
description: Hover (model 1 kg) over the true payload mass and the hover cable angle, across the thrust limit.
base: ../scenarios/hover.yaml
duration_s: 3
axes:
  - {field: payload.mass_kg, values: [3.0, 7.0, 9.3, 12.0], label: true payload mass}
  - {field: controller.allocation.cable_angle_deg, values: [10.0, 35.0, 60.0], label: hover cable angle}
controllers: [baseline, adaptive_neuro]
seeds: 1
