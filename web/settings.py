"""What the user can tune, its ranges, and clamping. Pure data: no Viser, no PyBullet.

Every value the GUI or a test hands in is clamped here before it is queued, and again when the
simulation thread applies it, so an out-of-range value can never reach the plant or the controller.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from pathlib import Path

from sandbox.config.controller import CONTROLLER_NAMES

SPEEDS = {"x0.25": 0.25, "x0.5": 0.5, "x1": 1.0, "x2": 2.0, "x4": 4.0, "max": None}  # None: as fast as possible
DISTURBANCE_MAX = 3.0
MASS_MIN_KG = 0.1

# Gains on log10 sliders: name -> (log10 min, log10 max). gamma_* are multipliers of the scenario's
# vectors (ratios between axes kept); the others are absolute values. For the h gains the lowest
# slider position means 0 ("off"), since a scenario may switch an integral term off.
LOG_GAINS = {
    "gamma_x_scale": (-3.0, 1.0),
    "gamma_R_scale": (-3.0, 1.0),
    "eta_m": (-4.0, 0.0),
    "eta_J": (-4.0, 0.0),
    "h_x0": (-3.0, 1.0),
    "h_R0": (-3.0, 1.0),
    "h_xi": (-3.0, 1.0),
}
ZERO_AT_MIN = ("h_x0", "h_R0", "h_xi")
ADAPTIVE_ONLY = ("gamma_x_scale", "gamma_R_scale", "eta_m", "eta_J")


def clamp(value: float, lo: float, hi: float) -> float:
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f"not a finite number: {value}")
    return min(max(value, lo), hi)


def clamp_gain(name: str, value: float) -> float:
    if name not in LOG_GAINS:
        raise ValueError(f"unknown gain '{name}'; allowed: {', '.join(LOG_GAINS)}")
    lo, hi = LOG_GAINS[name]
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f"not a finite number: {value}")
    if value <= 0.0 or value < 10.0 ** lo:
        return 0.0 if name in ZERO_AT_MIN else 10.0 ** lo
    return min(value, 10.0 ** hi)


def mass_range(scenario_mass: float) -> tuple[float, float]:
    return MASS_MIN_KG, max(10.0, 2.0 * float(scenario_mass))


def check_controller(name: str) -> str:
    if name not in CONTROLLER_NAMES:
        raise ValueError(f"unknown controller '{name}'; allowed: {', '.join(CONTROLLER_NAMES)}")
    return name


@dataclass(frozen=True)
class Settings:
    """The live values; one immutable snapshot, replaced as a whole by the simulation thread."""

    payload_mass: float
    mass_max: float
    disturbance: float = 1.0
    payload_force: bool = True
    payload_moment: bool = True
    quads: bool = True
    gains: dict = field(default_factory=dict)

    @classmethod
    def from_runner(cls, runner) -> "Settings":
        s = runner.a.scenario
        c = s.controller
        gains = {"gamma_x_scale": 1.0, "gamma_R_scale": 1.0, "eta_m": c.adaptation.eta_m, "eta_J": c.adaptation.eta_J,
                 "h_x0": c.integral.h_x0, "h_R0": c.integral.h_R0, "h_xi": c.integral.h_xi}
        return cls(payload_mass=float(s.payload.mass_kg), mass_max=mass_range(s.payload.mass_kg)[1],
                   gains={k: clamp_gain(k, v) for k, v in gains.items()})

    def disturbance_scale(self) -> dict[str, float]:
        k = self.disturbance
        return {"payload_force": k if self.payload_force else 0.0, "payload_moment": k if self.payload_moment else 0.0,
                "quad_force": k if self.quads else 0.0, "quad_moment": k if self.quads else 0.0}

    def with_gain(self, name: str, value: float) -> "Settings":
        return replace(self, gains={**self.gains, name: clamp_gain(name, value)})


def scenario_files(folder: Path) -> dict[str, Path]:
    """scenarios/*.yaml by stem, sorted."""
    return {p.stem: p for p in sorted(Path(folder).glob("*.yaml"))}
