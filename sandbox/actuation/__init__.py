"""Actuation stage: the controller's (f, M) to the body wrench the plant applies.

`build_actuator` makes the actuator of `actuation.model`; see `actuators.py` for its surface and
docs/reference/actuation-and-wind.md for the models. The package reads the quadrotor URDF's rotors itself
and takes the URDF's thrust and moment limits as numbers, so it imports no other stage.
"""

from __future__ import annotations

from pathlib import Path

from sandbox.actuation.actuators import RotorActuator, WrenchActuator
from sandbox.actuation.layout import RotorLayout, read_rotor_layout
from sandbox.config.actuation import ActuationConfig

__all__ = ["RotorActuator", "RotorLayout", "WrenchActuator", "build_actuator", "read_rotor_layout"]


def build_actuator(config: ActuationConfig, *, n: int, substeps: int, physics_dt: float, thrust_min: float,
                   thrust_max: float, moment_max, urdf: Path) -> WrenchActuator | RotorActuator:
    """n quadrotors; `substeps` physics steps of `physics_dt` s per control step; the limits are the
    URDF's `<sandbox_actuator>` values (`moment_max` is used by `wrench` only)."""
    if config.model == "wrench":
        return WrenchActuator(thrust_min, thrust_max, moment_max, n, substeps)
    return RotorActuator(config.rotors, read_rotor_layout(urdf), thrust_min, thrust_max, n, substeps, physics_dt)
