# Issue #16, atlas 3: realistic_figure8.yaml over the mean wind and the Dryden turbulence.
# 6 x 6 cells x 2 controllers x 2 seeds = 144 runs of 20 s (docs/results/robustness.md has the cost). The
# lowest mean wind is 0.5 m/s, not 0: the frozen turbulence field is carried past at the mean wind.
#   sandbox atlas atlases/realistic_figure8_wind.yaml --out runs/atlas_realistic_wind
# Turbulence is given by MIL-F-8785C's W20 (the wind at 20 ft that sets sigma_w = 0.1 W20):
# 0 is none; 7.7, 15.4 and 23.1 m/s are the standard's light, moderate and severe.
name: realistic_figure8_wind
description: "realistic_figure8: mean wind 0.5-10 m/s (along x) against Dryden turbulence, none to severe."
base: ../scenarios/realistic_figure8.yaml
duration_s: 20
axes:
  - {field: wind.mean_mps, values: [[0.5, 0, 0], [2.0, 0, 0], [4.0, 0, 0], [6.0, 0, 0], [8.0, 0, 0], [10.0, 0, 0]],
     label: mean wind}
  - {field: wind.turbulence.wind_speed_20ft_mps, values: [0.0, 1.0, 2.0, 7.7, 15.4, 23.1],
     label: turbulence W20}
controllers: [baseline, adaptive_neuro]
seeds: 2
