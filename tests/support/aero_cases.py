"""Aerodynamics models and random states for the aero tests; a subprocess with NUMBA_DISABLE_JIT=1
imports this module to run the same kernels uncompiled."""

import math

import numpy as np

from sandbox.aero import Aerodynamics, build_aerodynamics
from sandbox.config.aero import AerodynamicsConfig, WindConfig
from sandbox.config.load import convert

HUBS = np.array([[0.169, 0, 0], [0, 0.169, 0], [-0.169, 0, 0], [0, -0.169, 0]])
K_F = 5.57e-6


def aero(n=1, aero_cfg=None, wind_cfg=None, seed=0, hubs=HUBS) -> Aerodynamics:
    a = convert({"enabled": True, **(aero_cfg or {})}, AerodynamicsConfig)
    w = convert(wind_cfg or {}, WindConfig)
    return build_aerodynamics(a, w, seed=seed, n=n, control_hz=500, hubs=hubs, k_f=K_F)


def rot_x(angle):
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def random_aero_inputs(seed: int, n: int = 4):
    rng = np.random.default_rng(seed)
    x = rng.normal(0, 1, (n, 3)) + [0, 0, 2]
    R = np.array([rot_x(a) for a in rng.uniform(-0.6, 0.6, n)])
    return dict(t=float(rng.uniform(0, 20)), x0=rng.normal(0, 0.3, 3), v0=rng.normal(0, 1, 3), R0=rot_x(0.2), x=x,
                v=rng.normal(0, 1, (n, 3)), R=R, Omega=rng.normal(0, 1, (n, 3)), thrust=rng.uniform(5, 30, n),
                rotor_speeds=rng.uniform(500, 1300, (n, 4)))


def realistic_model(n=4):
    return aero(n=n, aero_cfg={"downwash": {"enabled": True}},
                wind_cfg={"mean_mps": [2.0, 1.0, 0.0], "turbulence": {"intensity": "moderate"},
                          "gusts": [{"start_s": 1.0, "duration_s": 30.0, "velocity_mps": [0.0, 1.0, 0.5]}]}, seed=5)


def run_aero(model: Aerodynamics, inputs) -> np.ndarray:
    qw, pw = model.step(**inputs)
    return np.concatenate([qw.ravel(), pw, model.air.ravel()])
