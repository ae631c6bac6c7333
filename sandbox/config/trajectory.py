"""Scenario schema of the payload reference: where the payload goes (`type`) and how it turns.

Validated from YAML dicts with ``msgspec.convert(data, TrajectoryConfig)``; a bad value raises
``msgspec.ValidationError`` naming its path (e.g. ``$.attitude.period_s``). Degrees appear only here
and are converted to radians by `sandbox.references`.
"""

from __future__ import annotations

import math
from typing import Annotated, Union

import msgspec

# YAML accepts .nan and .inf; bounds reject both (NaN fails every comparison) so a typo cannot
# slip through as a silent NaN reference.
Finite = Annotated[float, msgspec.Meta(ge=-1e6, le=1e6)]
Vec3 = tuple[Finite, Finite, Finite]
PositiveSeconds = Annotated[float, msgspec.Meta(gt=0, le=1e6)]
NonNegativeSeconds = Annotated[float, msgspec.Meta(ge=0, le=1e6)]
PositiveMeters = Annotated[float, msgspec.Meta(gt=0, le=1e6)]


class _Schema(msgspec.Struct, frozen=True, kw_only=True, forbid_unknown_fields=True):
    """frozen and forbid_unknown_fields are inherited; kw_only is not, so each subclass repeats it.

    Subclasses repeat frozen=True too: msgspec inherits it, but a type checker (mypy's
    dataclass_transform) does not and would take the subclass for a mutable one.
    """


class AttitudeProfile(_Schema, kw_only=True, frozen=True):
    """R0d(t) = R_base expm(theta(t) n), theta = amplitude s(t) sin(2 pi (t - start) / period).

    A single fixed body axis n makes Omega0d = theta_dot n and Omega0d_dot = theta_ddot n exact,
    which is what the attitude controller's feed-forward needs.
    """

    base_rpy_deg: Vec3 = (0.0, 0.0, 0.0)
    axis: Vec3 = (0.0, 0.0, 1.0)  # body axis; normalised on load
    amplitude_deg: Finite = 0.0
    period_s: PositiveSeconds = 10.0
    start_time_s: NonNegativeSeconds = 0.0
    ramp_s: NonNegativeSeconds = 2.0

    def __post_init__(self):
        norm = math.sqrt(sum(c * c for c in self.axis))
        if norm < 1e-9:
            raise ValueError("`axis` must be a non-zero vector")
        msgspec.structs.force_setattr(self, "axis", tuple(c / norm for c in self.axis))


class _Trajectory(_Schema, tag_field="type", kw_only=True, frozen=True):
    attitude: AttitudeProfile = msgspec.field(default_factory=AttitudeProfile)


class HoverConfig(_Trajectory, tag="hover", kw_only=True, frozen=True):
    position_m: Vec3 = (0.0, 0.0, 1.0)


class MinJerkConfig(_Trajectory, tag="min_jerk", kw_only=True, frozen=True):
    """Point to point in `duration_s`; holds `start_m` before and `goal_m` after."""

    start_m: Vec3
    goal_m: Vec3
    start_time_s: NonNegativeSeconds = 0.0
    duration_s: PositiveSeconds


class CircleConfig(_Trajectory, tag="circle", kw_only=True, frozen=True):
    """Horizontal circle, counter-clockwise about e3, starting at center + [radius, 0, 0]."""

    center_m: Vec3
    radius_m: PositiveMeters
    period_s: PositiveSeconds
    start_time_s: NonNegativeSeconds = 0.0
    ramp_s: NonNegativeSeconds = 2.0  # angular rate rises smoothly from 0, see references


class LissajousConfig(_Trajectory, tag="lissajous", kw_only=True, frozen=True):
    """x_k = center_k + amplitude_k sin(frequency_ratio_k phase); [1, 2, 0] is a figure-eight."""

    center_m: Vec3
    amplitude_m: Vec3
    period_s: PositiveSeconds
    frequency_ratio: Vec3 = (1.0, 2.0, 0.0)
    start_time_s: NonNegativeSeconds = 0.0
    ramp_s: NonNegativeSeconds = 2.0


TrajectoryConfig = Union[HoverConfig, MinJerkConfig, CircleConfig, LissajousConfig]

__all__ = [
    "AttitudeProfile",
    "CircleConfig",
    "HoverConfig",
    "LissajousConfig",
    "MinJerkConfig",
    "TrajectoryConfig",
]
