"""What the user can change live (the knobs), their ranges, and the check of a typed value. Pure
data and arithmetic: no Viser, no PyBullet.

Each knob is one `Runner.apply_event` kind (and name): payload mass, a controller tunable, the
sensor-noise scale, the mean wind, the turbulence's W20, the motor time constant. Its range is
the range the GUI offers; a value outside it, or text that is not a number, is refused with one
line that names the knob and the allowed values, and nothing reaches the run: no value is clamped.
A tunable's range is the controller's own (`sandbox/core/tunables.py`). The disturbance
channels are set through `DisturbanceState` (an amplitude and three switches -> four factors).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from pathlib import Path

from sandbox.control.registry import allowed_text, is_known

SPEEDS = {"x0.25": 0.25, "x0.5": 0.5, "x1": 1.0, "x2": 2.0, "x4": 4.0, "max": None}  # None: as fast as possible
DISTURBANCE_MAX = 3.0
MASS_MIN_KG = 0.1
LOG_DECADES_BELOW_OFF = 4  # a log slider whose range starts at 0 ("off") spans this many decades below its top
# Turbulence marks: MIL-F-8785C's W20 of the named intensities (sandbox/aero/dryden.py), m/s.
W20_MARKS = ((0.0, "0"), (7.72, "light"), (15.43, "mod."), (23.15, "severe"))


def _g(v: float) -> str:
    return f"{v:.6g}"


@dataclass(frozen=True)
class Knob:
    """One live control. `kind`/`name` are its `Runner.apply_event` arguments ("tunable" knobs
    carry the tunable's name); values are in `unit`; `log` asks for a log10 slider; with
    `zero_allowed`, 0 is allowed too (the slider's lowest position) and switches the term off."""

    key: str
    label: str
    kind: str
    name: str
    low: float
    high: float
    unit: str = ""
    log: bool = False
    zero_allowed: bool = False
    step: float = 0.01
    hint: str = ""
    enabled: bool = True  # False: no run shown uses it (a tunable this controller has no use for)
    marks: tuple = ()

    def allowed(self) -> str:
        unit = f" {self.unit}" if self.unit else ""
        return f"[{_g(self.low)}, {_g(self.high)}]{unit}" + (" or 0 (off)" if self.zero_allowed and self.low > 0 else "")

    def check(self, value) -> float:
        """The value as a float when allowed; else ValueError, one line naming the knob and the range."""
        try:
            v = float(value.strip() if isinstance(value, str) else value)
        except (TypeError, ValueError):
            raise ValueError(f"{self.label}: not a number: {str(value).strip()!r}; allowed: {self.allowed()}") from None
        if not math.isfinite(v):
            raise ValueError(f"{self.label}: not a finite number: {value!r}; allowed: {self.allowed()}")
        if v == 0.0 and self.zero_allowed:
            return 0.0
        if not self.low <= v <= self.high:
            raise ValueError(f"{self.label}: {_g(v)} is out of range; allowed: {self.allowed()}")
        return v

    # The slider: positions are log10 of the value for a log knob, with the lowest position meaning
    # 0 when the range starts at 0 (or allows it).
    def slider_range(self) -> tuple[float, float]:
        if not self.log:
            return self.low, self.high
        hi = math.log10(self.high)
        lo = math.log10(self.low) if self.low > 0 else hi - LOG_DECADES_BELOW_OFF
        return lo, hi

    def to_slider(self, value: float) -> float:
        if not self.log:
            return min(max(value, self.low), self.high)
        lo, hi = self.slider_range()
        return lo if value <= 0.0 else min(max(math.log10(value), lo), hi)

    def from_slider(self, position: float) -> float:
        """The value of a slider position; always allowed (the rounding of 10**k kept inside)."""
        if not self.log:
            return min(max(float(position), self.low), self.high)
        lo, _ = self.slider_range()
        if position <= lo and (self.zero_allowed or self.low <= 0.0):
            return 0.0
        return min(max(10.0 ** float(position), self.low), self.high)

    def slider_marks(self) -> tuple:
        if self.marks:
            return self.marks
        if not self.log:
            return ()
        lo, hi = self.slider_range()
        off = self.zero_allowed or self.low <= 0.0
        return tuple((float(k), "off" if off and k == math.ceil(lo) and k == lo else f"1e{k}")
                     for k in range(math.ceil(lo), math.floor(hi) + 1))


def mass_range(scenario_mass: float) -> tuple[float, float]:
    return MASS_MIN_KG, max(10.0, 2.0 * float(scenario_mass))


def check_controller(name: str) -> str:
    if not is_known(name):
        raise ValueError(f"unknown controller '{name}'; allowed: {allowed_text(quoted=False)}")
    return name


def knobs_for(runners) -> dict[str, Knob]:
    """The knobs of the runs shown (one runner, or two side by side on one scenario): the plant's
    payload mass, each controller tunable (enabled when it applies to one of the controllers), and
    the realistic stages the scenario has (sensor noise, mean wind, turbulence, motor time constant)."""
    a = runners[0].a
    s = a.scenario
    lo, hi = mass_range(s.payload.mass_kg)
    ad = s.controller.adaptation
    bound = f"; the adaptive estimate m_bar is held in [{_g(ad.m_min)}, {_g(ad.m_max)}] kg (controller.adaptation)"
    knobs = {"payload_mass": Knob("payload_mass", "payload mass", "payload_mass", "", lo, hi, "kg", step=0.05,
                                  hint="the plant's true payload mass (the controller is not told)" + bound)}
    seen: dict[str, list] = {}
    for r in runners:
        for t in r.controller.tunables:
            seen.setdefault(t.name, []).append(t)
    for name, ts in seen.items():
        t = ts[0]
        knobs[f"tunable:{name}"] = Knob(f"tunable:{name}", t.label, "tunable", name, t.low, t.high, t.unit, log=t.log,
                                        zero_allowed=t.zero_allowed, hint=t.description,
                                        enabled=any(x.applies for x in ts))
    if a.sensors is not None:
        knobs["noise_scale"] = Knob("noise_scale", "sensor noise", "noise_scale", "all", 0.0, 10.0, "x", step=0.05,
                                    hint="multiplies every sensor noise standard deviation (motion capture, gyros)")
    if a.aerodynamics is not None:
        knobs["wind_speed"] = Knob("wind_speed", "mean wind", "wind_speed", "mean", 0.0, 15.0, "m/s", step=0.1,
                                   hint="the mean wind's speed along its direction in the scenario (+x if none)")
        if a.aerodynamics.wind_field.w20_built > 0:
            knobs["turbulence"] = Knob("turbulence", "turbulence W20", "turbulence", "w20", 0.0, 30.0, "m/s", step=0.1,
                                       marks=W20_MARKS, hint="Dryden (MIL-F-8785C): the wind at 20 ft that sets "
                                       "sigma_w = 0.1 W20; light 7.7, moderate 15.4, severe 23.2 m/s")
    if a.actuator is not None and a.actuator.model == "rotors":
        knobs["motor_tau"] = Knob("motor_tau", "motor tau", "motor_tau", "both", 1e-3, 0.5, "s", log=True,
                                  hint="the motors' first-order time constant, spin-up and spin-down alike")
    return knobs


def knob_value(runner, knob: Knob) -> float | None:
    """The value in force in this run, read through the stages' public attributes (None: not used)."""
    a = runner.a
    if knob.kind == "payload_mass":
        return float(a.plant.payload_mass)
    if knob.kind == "tunable":
        t = a.controller.tunables
        return t.get(knob.name) if knob.name in t and t[knob.name].applies else None
    if knob.kind == "noise_scale":
        return float(a.sensors.noise_scale)
    if knob.kind == "wind_speed":
        return a.aerodynamics.wind_field.mean_speed
    if knob.kind == "turbulence":
        return a.aerodynamics.wind_field.w20
    if knob.kind == "motor_tau":
        return float(a.actuator.time_constant_up)
    raise KeyError(knob.kind)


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


AMPLITUDE = Knob("disturbance", "disturbance x", "disturbance", "", 0.0, DISTURBANCE_MAX, "", step=0.05,
                 marks=((0.0, "0"), (1.0, "1"), (2.0, "2"), (3.0, "3")),
                 hint="multiplies the scenario's disturbances on the channels switched on below")


def scenario_files(folder: Path) -> dict[str, Path]:
    """scenarios/*.yaml by stem, sorted."""
    return {p.stem: p for p in sorted(Path(folder).glob("*.yaml"))}
