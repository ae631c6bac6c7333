# True payload mass against the controller, over three seeds: 3 x 2 x 3 = 18 runs.
#   sandbox sweep sweeps/mass_vs_controller.yaml --out runs/mass_vs_controller
name: mass_vs_controller
description: Both controllers on the hover scenario with a heavier true payload than the model's 1 kg.
base: scenarios/hover.yaml      # relative to this file, else to the repository
duration_s: 5
axes:
  - {field: payload.mass_kg, values: [1.0, 2.0, 3.0]}
  - {field: controller.name, values: [baseline, adaptive_neuro]}
  - {field: seed, range: [0, 3]}   # like Python's range: 0, 1, 2
