"""The environment's own options (keyword arguments of CableTransportEnv), validated like a
scenario section: a bad value is a ConfigError naming the option and the allowed values.
docs/guides/envs.md documents each one."""

from __future__ import annotations

from typing import Annotated, Literal

import msgspec

from sandbox.config.load import convert
from sandbox.config.types import NonNegativeFloat, PositiveFloat, Strict

Finite = Annotated[float, msgspec.Meta(ge=-1e9, le=1e9)]  # refuses .inf and NaN with the option's name


class RewardWeights(Strict, frozen=True):
    """Per control step: alive - (position |e_x|^2 + attitude theta^2 + effort mean(a^2) + tension c_T),
    at least `floor`; the step that ends the run by divergence or a stop gets `termination` instead."""

    alive: Finite = 1.0  # per control step the run goes on
    position: NonNegativeFloat = 10.0  # per m^2 of |x0 - x0_ref|^2 (0.32 m of error costs the whole alive bonus)
    attitude: NonNegativeFloat = 3.0  # per rad^2 of the payload's attitude error angle (33 deg costs it all)
    effort: NonNegativeFloat = 0.05  # per unit of the mean square of the normalised action
    tension: NonNegativeFloat = 0.5  # per unit of the mean squared relative shortfall below the floor
    tension_floor_fraction: Annotated[float, msgspec.Meta(gt=0, le=1)] = 0.2  # of each cable's rest tension
    floor: Finite | None = 0.0  # the lowest step reward; null: unbounded below
    termination: Finite = 0.0


class EnvOptions(Strict, frozen=True):
    action: Literal["residual", "wrench", "rotors"] = "residual"
    observation: Literal["flat", "dict"] = "flat"
    tensions: bool = False  # add the true cable tensions (n,) to the observation
    action_repeat: Annotated[int, msgspec.Meta(ge=1, le=10000)] = 1  # control steps per env step
    # residual action scales; null: a quarter of the controller's reference payload weight, and
    # that force at the attachment radius (docs/guides/envs.md)
    residual_force_N: PositiveFloat | None = None
    residual_moment_Nm: PositiveFloat | None = None
    record: bool = False  # keep the run's log, for save(); off by default (memory in long training)
    reward: RewardWeights = RewardWeights()


def parse_options(options: dict) -> EnvOptions:
    return convert(options, EnvOptions)
