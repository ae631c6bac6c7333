"""The adaptive-neuro controller on a fixed three-cable model, and one call of its first-level kernel,
for the tests of the kernels on their own (no plant)."""

import msgspec
import numpy as np

from sandbox.config.controller import ControllerConfig
from sandbox.control import first_level
from sandbox.control.geometric import ControllerModel
from sandbox.control.params import CABLE_AT, FIRST_LEVEL_AT
from sandbox.control.registry import controller_class

RHO = [(0.5, 0.0, 0.1), (-0.25, 0.433, 0.1), (-0.25, -0.433, 0.1)]
EYE = np.eye(3)
ALL_AXES = np.ones(3, dtype=np.bool_)  # outside the dead zone on every axis: the laws act as printed
ZERO = np.zeros(3)


def paper(**sections) -> ControllerConfig:
    """The adaptive-neuro control with the paper's numbers (the defaults deviate: docs/results/reproduction.md):
    grid centres, eta 0.01, no dead zone, the bound as printed, no leakage, per-axis estimates, no
    gate; `sections` merged on top."""
    base = {"networks": {"layout": "grid", "sigma_x": [0.0] * 3, "sigma_R": [0.0] * 3},
            "adaptation": {"eta_m": 0.01, "eta_J": 0.01, "dead_zone": False, "bound": "soft", "sigma_J": 0.0,
                           "mass_estimate": "per_axis", "gate": False}}
    for key, value in sections.items():
        base[key] = {**base.get(key, {}), **value}
    return msgspec.convert({"name": "adaptive_neuro", **base}, ControllerConfig)


def make(cfg: ControllerConfig):
    model = ControllerModel(rho=np.array(RHO), cable_length=np.ones(3), quad_mass=np.full(3, 0.755),
                            quad_inertia=np.tile([0.082, 0.0845, 0.1377], (3, 1)), gravity=9.81)
    return controller_class(cfg.name)(cfg, model, 0.002)


TAUT = np.full(3, 10.0)  # N: every cable well above the adaptation gate's threshold


def first_level_step(c, e_x=(0.0, 0.0, 0.0), e_v=(0.0, 0.0, 0.0), Omega0=(0.0, 0.0, 0.0), q=None, dt=0.002,
                     tension=TAUT):
    """One call of the first-level kernel with the payload at e_x, e_v (reference at rest at 0, level)."""
    q = np.array(q if q is not None else [(0.0, 0.0, -1.0)] * 3, dtype=float)
    return first_level.first_level(np.array(e_x, float), np.array(e_v, float), EYE, np.array(Omega0, float), q,
                          np.asarray(tension, float), ZERO, ZERO,
                          ZERO, EYE, ZERO, ZERO, c.params[FIRST_LEVEL_AT:CABLE_AT], c.p3, c.centers, c.inv_two_b2, c.rho, c.mem3,
                          c.W, c.delta_xi, dt)

