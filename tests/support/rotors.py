"""Rotor actuators on the shipped quadrotor's URDF, and random inputs to their compiled kernel; a
subprocess with NUMBA_DISABLE_JIT=1 imports this module to run the same kernel uncompiled."""

import numpy as np

from sandbox.actuation import RotorActuator, read_rotor_layout
from sandbox.config.actuation import RotorConfig
from tests.support.paths import REPO

URDF = REPO / "urdf" / "quadrotor.urdf"


def rotors(n=1, substeps=2, dt=1e-3, **config) -> RotorActuator:
    return RotorActuator(RotorConfig(**config), read_rotor_layout(URDF), 0.0, 40.0, n, substeps, dt)


def random_rotor_inputs(seed: int, n: int = 5):
    rng = np.random.default_rng(seed)
    act = rotors(n=n, substeps=3, time_constant_up_s=0.02, time_constant_down_s=0.06)
    act.reset(rng.uniform(0, 45, n), rng.uniform(-2, 2, (n, 3)))
    f, M = rng.uniform(-5, 50, n), rng.uniform(-2.5, 2.5, (n, 3)) * [1, 1, 0.4]
    return act, f, M


def run_rotor_kernel(kernel, act, f, M, steps=5):
    w = act.rotor_speeds.copy()
    outs = [np.zeros_like(act.table), np.zeros_like(act.commanded_speeds), np.zeros_like(act.reduced),
            np.zeros_like(act.rotor_limit), np.zeros_like(act.applied)]
    tables = []
    for k in range(steps):
        kernel(f * (1 + 0.1 * k), M, w, act.A, act.B, act.u_lo, act.u_hi, k % 2 == 0, act.motor, *outs)
        tables.append(outs[0].copy())
    return np.array(tables), w, outs
