"""The plant's live door: the true payload mass (the controller is not told)."""

from __future__ import annotations

from sandbox.core.tunables import Tunable, TunableSet

MASS_SLIDER_MIN_KG = 0.1


def payload_tunables(plant) -> TunableSet:
    """`payload_mass` (kg) of any plant with `payload_mass` and `set_payload_mass`; its inertia
    scales with it. The slider spans 0.1 kg to twice the scenario's mass (at least 10 kg)."""
    built = float(plant.spec.payload_mass)
    return TunableSet([Tunable(
        "payload_mass", "payload mass", "the plant's true payload mass (the controller is not told); the "
        "inertia scales with it", 0.0, float("inf"), unit="kg", low_open=True,
        slider=(MASS_SLIDER_MIN_KG, max(10.0, 2.0 * built)),
        getter=lambda: float(plant.payload_mass), setter=plant.set_payload_mass)])
