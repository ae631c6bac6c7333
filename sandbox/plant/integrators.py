"""Fixed-step explicit Runge-Kutta integrators for the analytic plant.

Fixed steps, because the plant must advance in lockstep with the PyBullet plant and the control
rate, and because the paper's Simulink model used one (ode3). Each takes the derivative function
f(y) -> y_dot of a flat state vector, the state y and the step h, and returns the new state; the
caller projects the result back onto its manifold (unit q_i, orthonormal R), since no explicit
Runge-Kutta method keeps a rotation matrix orthonormal by itself.
"""

from __future__ import annotations

from typing import Callable

import numpy as np

Derivative = Callable[[np.ndarray], np.ndarray]


def rk4_step(f: Derivative, y: np.ndarray, h: float) -> np.ndarray:
    """Classical fourth-order Runge-Kutta: local error O(h^5)."""
    k1 = f(y)
    k2 = f(y + (0.5 * h) * k1)
    k3 = f(y + (0.5 * h) * k2)
    k4 = f(y + h * k3)
    return y + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)


def ode3_step(f: Derivative, y: np.ndarray, h: float) -> np.ndarray:
    """Bogacki-Shampine, third order, three stages: what Simulink's fixed-step `ode3` computes.
    (Its embedded second-order estimate only matters for variable steps, so it is not formed.)"""
    k1 = f(y)
    k2 = f(y + (0.5 * h) * k1)
    k3 = f(y + (0.75 * h) * k2)
    return y + h * ((2.0 / 9.0) * k1 + (1.0 / 3.0) * k2 + (4.0 / 9.0) * k3)


INTEGRATORS = {"rk4": rk4_step, "ode3": ode3_step}
