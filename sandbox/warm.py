"""Compile the per-step kernels once, so that the first real run does not pay for it.

`make run` and `make test` call `python -m sandbox.warm` after installing. numba compiles each
kernel on its first call and caches it beside the source (sandbox/core/jit.py); on two cores that takes
about a minute, which otherwise lands in the first web session or in whichever test runs first
(a 0.02 s run then timed out at 60 s while two test workers compiled at once). Later calls load the
cache in about a second. The warm-up flies hover briefly with each controller, ideal and with the
realistic stages, and solves one bounded allocation (its QP runs only when a bound is active).
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"
# The realistic stages (rotors, drag, wind, sensing and its estimator) have kernels of their own.
REALISTIC = {"actuation.model": "rotors", "sensing.model": "mocap_gyro"}


def _solve_one_bounded_allocation() -> None:
    from sandbox.control import allocation

    angles = 2 * np.pi * np.arange(3) / 3
    rho = np.column_stack([0.5 * np.cos(angles), 0.5 * np.sin(angles), np.full(3, 0.1)])
    p_pinv, internal = allocation.nominal_matrices(rho, np.deg2rad(30.0))
    bounds = np.zeros(allocation.N_BOUNDS)
    bounds[allocation.BOUNDED], bounds[allocation.T_MIN], bounds[allocation.T_MAX_Z] = 1.0, 0.3, np.inf
    bounds[allocation.CONE_SLOPE], bounds[allocation.MOMENT_WEIGHT], bounds[allocation.VERTICAL_WEIGHT] = 1.0, 4.0, 1.0
    # a downward force: no cable can push, so a bound is active and the QP runs
    allocation.allocate(np.eye(3), np.array([0.0, 0.0, -10.0]), np.zeros(3), rho, p_pinv, internal, bounds,
                        allocation.polygon_normals())


def warm() -> float:
    """Fly every kernel once; returns the seconds it took."""
    from sandbox.api import simulate

    start = time.perf_counter()
    for controller in ("baseline", "adaptive_neuro"):
        simulate(SCENARIOS / "hover.yaml", controller=controller, duration=0.01)
    simulate(SCENARIOS / "hover.yaml", controller="adaptive_neuro", duration=0.01, overrides=REALISTIC)
    simulate(SCENARIOS / "realistic_hover.yaml", controller="baseline", duration=0.01)  # the IMU filter
    _solve_one_bounded_allocation()
    return time.perf_counter() - start


if __name__ == "__main__":
    print("compiling the control kernels (cached after the first time)...", flush=True)
    print(f"done in {warm():.1f} s")
