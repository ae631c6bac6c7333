"""What every plant shares: its basic attributes from the spec, and its live door, the true payload
mass (the controller is not told). No PyBullet here (the analytic plant does not import it)."""

from __future__ import annotations

import numpy as np

from sandbox.core.layout import Layout
from sandbox.core.state import state_layout, state_size
from sandbox.core.tunables import Tunable, TunableSet
from sandbox.plant.spec import PlantSpec
from sandbox.plant.urdf_params import QuadrotorParams

MASS_MIN_KG = 0.1


def payload_tunables(plant) -> TunableSet:
    """`payload_mass` (kg) of any plant with `payload_mass` and `set_payload_mass`; its inertia
    scales with it. Allowed: 0.1 kg to twice the scenario's mass, or 10 kg if that is more."""
    built = float(plant.spec.payload_mass)
    return TunableSet([Tunable(
        "payload_mass", "payload mass", "the plant's true payload mass (the controller is not told); the "
        "inertia scales with it", MASS_MIN_KG, max(10.0, 2.0 * built), unit="kg",
        getter=lambda: float(plant.payload_mass), setter=plant.set_payload_mass)])


class PlantBasics:
    """The attributes `start_plant` sets on every plant (declared here so the type checker sees them)."""
    spec: PlantSpec
    tunables: TunableSet
    n: int  # quadrotors
    dt: float  # physics step, s
    t: float  # plant time, s
    quad: QuadrotorParams
    layout: Layout  # of `truth`
    truth: np.ndarray  # the true state, in `layout`


def start_plant(plant: PlantBasics, spec: PlantSpec) -> None:
    """The attributes every plant has from its spec: spec, tunables, n, dt, t, quad, layout, truth."""
    plant.spec = spec
    plant.tunables = payload_tunables(plant)
    plant.n = n = spec.rho.shape[0]
    plant.dt = 1.0 / spec.physics_hz
    plant.t = 0.0
    plant.quad = spec.quad
    plant.layout = state_layout(n)
    plant.truth = np.zeros(state_size(n))


def scaled_inertia(plant, mass: float, inertia_diag) -> np.ndarray:
    """The payload's new inertia: as given, or the present one scaled with the mass."""
    if inertia_diag is None:
        return np.asarray(plant.payload_inertia) * (mass / plant.payload_mass)
    return np.asarray(inertia_diag, dtype=float)
