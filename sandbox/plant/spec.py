"""What every plant is built from: the physical specification and the rest state (no PyBullet here,
so the analytic plant does not import it)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from sandbox.plant.urdf_params import QuadrotorParams


@dataclass(frozen=True)
class PlantSpec:
    payload_urdf: str
    payload_mass: float
    payload_inertia: np.ndarray  # (3,)
    quad_urdf: str
    quad: QuadrotorParams
    rho: np.ndarray  # (n, 3)
    cable_length: np.ndarray  # (n,)
    rod_mass: float
    physics_hz: int
    solver: str
    solver_iterations: int
    gravity: float
    cable_model: str = "rod"  # "rod" | "slack" (cables.model)
    # Breaking tension per cable, N: n floats (one value is used for all), or None: unbreakable.
    max_tension: Sequence[float] | float | None = None
    # cables.on_break, for the record: the runner acts on it (it reads the scenario's value).
    on_break: str = "continue"


@dataclass(frozen=True)
class InitialState:
    x0: np.ndarray
    R0: np.ndarray
    q: np.ndarray  # (n, 3) cable directions
    R: np.ndarray  # (n, 3, 3) quadrotor attitudes
    tension: np.ndarray  # (n,) rest tensions that hold this state still
