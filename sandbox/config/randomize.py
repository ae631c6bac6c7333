"""`randomize:` section of a scenario: what a learning environment's episodes draw from their seed.

Each field is null (not randomised) or a range [low, high]; every episode of sandbox/envs draws a
value uniformly from it, from its episode seed (sandbox/envs/randomize.py), and runs the scenario
with the drawn values as overrides, which `info["randomized"]` reports so that `sandbox run --set`
replays the episode. `sandbox run` itself ignores this section: it runs the values as written.

Only the plant's truth moves: the controller keeps its own model (`controller.reference`), except
for the cable lengths, which the scenario declares to both (as for every run).
"""

from __future__ import annotations

from typing import Annotated

import msgspec

from sandbox.config.types import Strict

_Positive = Annotated[float, msgspec.Meta(gt=0, le=1e6)]  # the upper bound refuses .inf with the field's name
_NonNegative = Annotated[float, msgspec.Meta(ge=0, le=1e6)]
PositiveRange = tuple[_Positive, _Positive]
NonNegativeRange = tuple[_NonNegative, _NonNegative]


class RandomizeConfig(Strict, frozen=True):
    payload_mass_kg: PositiveRange | None = None  # the plant's payload.mass_kg
    # Multiplies payload.inertia_kgm2 (all three axes by one factor, so the inertia stays physical).
    payload_inertia_scale: PositiveRange | None = None
    # true: the inertia also scales with drawn mass / payload.mass_kg (the same shape, heavier).
    inertia_follows_mass: bool = False
    # Multiplies each cable's length, one draw per cable.
    cable_length_scale: PositiveRange | None = None
    disturbance_scale: NonNegativeRange | None = None  # replaces disturbances.scale
    # Multiplies both actuation.rotors time constants (needs actuation.model: rotors).
    motor_time_constant_scale: PositiveRange | None = None

    def __post_init__(self):
        for name in ("payload_mass_kg", "payload_inertia_scale", "cable_length_scale", "disturbance_scale",
                     "motor_time_constant_scale"):
            value = getattr(self, name)
            if value is not None and not value[0] <= value[1]:
                raise ValueError(f"{name} must be [low, high] with low <= high; got {list(value)}")

    @property
    def active(self) -> bool:
        return any(getattr(self, name) is not None for name in self.__struct_fields__ if name != "inertia_follows_mass")
