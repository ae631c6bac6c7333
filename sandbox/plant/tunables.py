"""The plant's live door: the true payload mass (the controller is not told)."""

from __future__ import annotations

from sandbox.core.tunables import Tunable, TunableSet

MASS_MIN_KG = 0.1


def payload_tunables(plant) -> TunableSet:
    """`payload_mass` (kg) of any plant with `payload_mass` and `set_payload_mass`; its inertia
    scales with it. Allowed: 0.1 kg to twice the scenario's mass, or 10 kg if that is more."""
    built = float(plant.spec.payload_mass)
    return TunableSet([Tunable(
        "payload_mass", "payload mass", "the plant's true payload mass (the controller is not told); the "
        "inertia scales with it", MASS_MIN_KG, max(10.0, 2.0 * built), unit="kg",
        getter=lambda: float(plant.payload_mass), setter=plant.set_payload_mass)])
