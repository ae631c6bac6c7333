"""Compile the per-step kernels once, so that the first real run does not pay for it.

    python -m sandbox.warm             every kernel the shipped scenarios use (make test)
    python -m sandbox.warm SCENARIO    only what SCENARIO's runs use (make run, before serving)

numba compiles each kernel on its first call and caches it (sandbox/core/jit.py); later calls load
the cache in about a second. Without this the compile lands in the first web session or in
whichever test runs first. The whole set is compiled in two processes at once: one flies the
geometric controller (its kernel and the levels it calls are most of the work), the other flies the
realistic stages (rotors, drag, wind, sensing and both filters) under the team PD controller, which
is plain numpy, so the two share almost nothing to compile.
"""

from __future__ import annotations

import sys
import time
from concurrent.futures import ProcessPoolExecutor
from multiprocessing import get_context
from pathlib import Path

import numpy as np

SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"
# The realistic stages (rotors, drag, wind, sensing and its estimator) have kernels of their own.
REALISTIC = {"actuation.model": "rotors", "sensing.model": "mocap_gyro", "estimation.model": "filter",
             "aerodynamics.enabled": True, "wind.mean_mps": [2.0, 0.0, 0.0], "wind.turbulence.intensity": "light",
             "delay.steps": 1}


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


def fly_the_controller() -> None:
    """The geometric controller's kernels (both controllers share them) and the bounded allocation."""
    from sandbox.api import simulate

    for controller in ("baseline", "adaptive_neuro"):
        simulate(SCENARIOS / "hover.yaml", controller=controller, duration=0.01)
    _solve_one_bounded_allocation()


def fly_the_stages() -> None:
    """The realistic stages' kernels, under a controller with none of its own (team_pd is numpy)."""
    from sandbox.api import simulate

    simulate(SCENARIOS / "hover.yaml", controller="team_pd", duration=0.01, overrides=REALISTIC)
    simulate(SCENARIOS / "realistic_hover.yaml", controller="team_pd", duration=0.01)  # the IMU filter


def fly_scenario(path: str) -> None:
    """What one scenario's runs compile: its stages and its controller."""
    from sandbox.api import simulate

    simulate(path, duration=0.01)


def warm(scenario: str | None = None) -> float:
    """Fly every kernel once (or only SCENARIO's); returns the seconds it took."""
    start = time.perf_counter()
    if scenario is not None:
        fly_scenario(scenario)
        return time.perf_counter() - start
    with ProcessPoolExecutor(2, mp_context=get_context("spawn")) as pool:
        jobs = [pool.submit(fly_the_controller), pool.submit(fly_the_stages)]
        for job in jobs:
            job.result()
    return time.perf_counter() - start


if __name__ == "__main__":
    target = sys.argv[1] if len(sys.argv) > 1 else None
    print(f"compiling the kernels{' ' + target + ' uses' if target else ''} (cached after the first time)...",
          flush=True)
    print(f"done in {warm(target):.1f} s")
