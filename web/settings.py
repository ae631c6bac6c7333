"""What the user can change live (the knobs) and how a typed value is checked. Pure data and
arithmetic: no Viser, no PyBullet.

Each knob is one stage tunable (sandbox/core/tunables.py) behind one `Runner.apply_event` kind and
name (sandbox/run/doors.py): the plant's payload mass, each controller tunable, the sensor-noise
scale, the mean wind, the turbulence's W20, the motors' time constant. Its range, unit and check are
the tunable's own, so the web refuses exactly what the run would refuse, with one line that names
the knob and the allowed values; no value is clamped. The disturbance channels are set through
`DisturbanceState` (an amplitude and three switches -> four factors).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from pathlib import Path

from sandbox.control.registry import allowed_text, is_known
from sandbox.core.tunables import Tunable
from sandbox.plant.common import MASS_MIN_KG  # noqa: F401  (the mass knob's floor, for the tests and docs)

SPEEDS = {"x0.25": 0.25, "x0.5": 0.5, "x1": 1.0, "x2": 2.0, "x4": 4.0, "max": None}  # None: as fast as possible
DISTURBANCE_MAX = 3.0
LOG_DECADES_BELOW_OFF = 4  # a log slider whose range starts at 0 ("off") spans this many decades below its top
# Turbulence marks: MIL-F-8785C's W20 of the named intensities (sandbox/aero/dryden.py), m/s.
W20_MARKS = ((0.0, "0"), (7.72, "light"), (15.43, "mod."), (23.15, "severe"))

# The web's knobs: key -> (stage, tunable, event kind, event name), in the order the panel shows them.
STAGE_KNOBS = (("payload_mass", "plant", "payload_mass", "payload_mass", ""),
               ("noise_scale", "sensors", "noise_scale", "noise_scale", "all"),
               ("wind_speed", "aerodynamics", "wind_speed", "wind_speed", "mean"),
               ("turbulence", "aerodynamics", "turbulence_w20", "turbulence", "w20"),
               ("motor_tau", "actuator", "motor_tau", "motor_tau", "both"))
STEPS = {"payload_mass": 0.05, "noise_scale": 0.05, "wind_speed": 0.1, "turbulence": 0.1}
MARKS = {"turbulence": W20_MARKS}


@dataclass(frozen=True)
class Knob:
    """One live control: a stage's `tunable` behind the `Runner.apply_event` arguments `kind` and
    `name` ("tunable" knobs carry the controller tunable's name). The slider spans the tunable's
    slider range; `log` asks for a log10 slider; with `zero_allowed`, 0 is allowed too (the
    slider's lowest position) and switches the term off."""

    key: str
    kind: str
    name: str
    tunable: Tunable
    step: float = 0.01
    hint: str = ""
    enabled: bool = True  # False: no run shown uses it (a tunable this controller has no use for)
    marks: tuple = ()

    @property
    def label(self) -> str:
        return self.tunable.label

    @property
    def unit(self) -> str:
        return self.tunable.unit

    def allowed(self) -> str:
        return self.tunable.allowed()

    def check(self, value) -> float:
        """The value as a float when the stage allows it; else ValueError, one line naming the knob
        and the range (the tunable's own check)."""
        return self.tunable.check(value)

    # The slider: positions are log10 of the value for a log knob, with the lowest position meaning
    # 0 when the range starts at 0 (or allows it). The values it spans are the tunable's slider range.
    def slider_range(self) -> tuple[float, float]:
        low, high = self.tunable.slider_range()
        if not self.tunable.log:
            return low, high
        hi = math.log10(high)
        lo = math.log10(low) if low > 0 else hi - LOG_DECADES_BELOW_OFF
        return lo, hi

    def to_slider(self, value: float) -> float:
        low, high = self.tunable.slider_range()
        if not self.tunable.log:
            return min(max(value, low), high)
        lo, hi = self.slider_range()
        return lo if value <= 0.0 else min(max(math.log10(value), lo), hi)

    def from_slider(self, position: float) -> float:
        """The value of a slider position; always allowed (the rounding of 10**k kept inside)."""
        low, high = self.tunable.slider_range()
        if not self.tunable.log:
            return min(max(float(position), low), high)
        lo, _ = self.slider_range()
        if position <= lo and (self.tunable.zero_allowed or low <= 0.0):
            return 0.0
        return min(max(10.0 ** float(position), low), high)

    def slider_marks(self) -> tuple:
        if self.marks:
            return self.marks
        if not self.tunable.log:
            return ()
        lo, hi = self.slider_range()
        off = self.tunable.zero_allowed or self.tunable.slider_range()[0] <= 0.0
        return tuple((float(k), "off" if off and k == math.ceil(lo) and k == lo else f"1e{k}")
                     for k in range(math.ceil(lo), math.floor(hi) + 1))


def check_controller(name: str) -> str:
    if not is_known(name):
        raise ValueError(f"unknown controller '{name}'; allowed: {allowed_text(quoted=False)}")
    return name


def knobs_for(runners) -> dict[str, Knob]:
    """The knobs of the runs shown (one runner, or two side by side on one scenario): every
    tunable the stages offer that applies (payload mass; sensor noise, mean wind, turbulence and
    motor time constant where the scenario has those stages), then each controller tunable
    (enabled when it applies to one of the controllers)."""
    stages = runners[0].stages
    knobs: dict[str, Knob] = {}
    for key, stage_name, tunable_name, kind, name in STAGE_KNOBS:
        stage = stages.get(stage_name)
        if stage is None or tunable_name not in stage.tunables or not stage.tunables[tunable_name].applies:
            continue
        t = stage.tunables[tunable_name]
        hint = t.description
        if key == "payload_mass":
            ad = runners[0].scenario.controller.adaptation
            hint += f"; the adaptive estimate m_bar is held in [{ad.m_min:.6g}, {ad.m_max:.6g}] kg (controller.adaptation)"
        knobs[key] = Knob(key, kind, name, t, step=STEPS.get(key, 0.01), hint=hint, marks=MARKS.get(key, ()))
    seen: dict[str, list] = {}
    for r in runners:
        for t in r.controller.tunables:
            seen.setdefault(t.name, []).append(t)
    tunables = {}
    for name, ts in seen.items():
        tunables[f"tunable:{name}"] = Knob(f"tunable:{name}", "tunable", name, ts[0], hint=ts[0].description,
                                        enabled=any(x.applies for x in ts))
    first = {key: knob for key, knob in knobs.items() if key == "payload_mass"}
    return {**first, **tunables, **{key: knob for key, knob in knobs.items() if key != "payload_mass"}}


def knob_value(runner, knob: Knob) -> float | None:
    """The value in force in this run, read through the stage's tunables (None: not used here)."""
    if knob.kind == "tunable":
        t = runner.controller.tunables
        return t.get(knob.name) if knob.name in t and t[knob.name].applies else None
    for key, stage_name, tunable_name, _, _ in STAGE_KNOBS:
        if key == knob.key:
            stage = runner.stages.get(stage_name)
            return None if stage is None else stage.tunables.get(tunable_name)
    raise KeyError(knob.key)


@dataclass(frozen=True)
class DisturbanceState:
    """An amplitude times each channel switch: the four factors of `Runner.apply_event("disturbance", ...)`."""

    amplitude: float = 1.0
    payload_force: bool = True
    payload_moment: bool = True
    quads: bool = True

    def factors(self) -> dict[str, float]:
        k = self.amplitude
        return {"payload_force": k if self.payload_force else 0.0, "payload_moment": k if self.payload_moment else 0.0,
                "quad_force": k if self.quads else 0.0, "quad_moment": k if self.quads else 0.0}

    def with_change(self, change: dict) -> "DisturbanceState":
        return replace(self, **change)


AMPLITUDE = Knob("disturbance", "disturbance", "", Tunable(
    "disturbance", "disturbance x", "multiplies the scenario's disturbances on the channels switched on below",
    0.0, DISTURBANCE_MAX), step=0.05, marks=((0.0, "0"), (1.0, "1"), (2.0, "2"), (3.0, "3")),
    hint="multiplies the scenario's disturbances on the channels switched on below")


def scenario_files(folder: Path) -> dict[str, Path]:
    """scenarios/*.yaml by stem, sorted."""
    return {p.stem: p for p in sorted(Path(folder).glob("*.yaml"))}
