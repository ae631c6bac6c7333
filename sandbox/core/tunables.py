"""Live-tunable parameters: the one documented door through which a front end changes a stage.

Every stage of a run (plant, sensors, estimator, controller, delay, actuators, aerodynamics,
disturbances) lists its tunables (name, meaning, allowed range, unit) as a `TunableSet`; a web app
or a script reads them to draw its controls and calls `TunableSet.set`, which checks the value and
writes it through the stage's own setter, so derived values stay consistent (a gain scale
multiplies the scenario's vector; the motors' discrete step is recomputed from a time constant).
Nothing else writes a stage's internals; `Runner.apply_event` is a lookup of these sets.

A value out of range or not a number is refused with a ValueError that names the tunable and the
allowed values; it is never clamped silently. `slider` is only the range a GUI offers by default
(a typed value may go anywhere the allowed range goes).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable, Iterator

from sandbox.core.numbers import parse_float


def _g(v: float) -> str:
    return f"{v:.6g}"


@dataclass(frozen=True)
class Tunable:
    name: str  # the key for `set` and in logs, e.g. "gamma_x_scale"
    label: str  # short label for a GUI
    description: str  # what it changes, with the equation it belongs to
    low: float  # allowed range [low, high] ((low, high] with low_open; plus 0 when zero_allowed)
    high: float
    log: bool = False  # a GUI should offer a logarithmic slider
    zero_allowed: bool = False  # 0 switches the term off
    applies: bool = True  # False when this stage does not use it (a GUI disables the control)
    unit: str = ""
    low_open: bool = False  # low itself is refused (a mass, a time constant)
    slider: tuple[float, float] | None = None  # the range a GUI offers; None: [low, high]
    absent: str = "not used by this controller"  # why, when it does not apply
    getter: Callable[[], float] = field(default=lambda: 0.0, repr=False, compare=False)
    setter: Callable[[float], object] = field(  # what it returns is ignored
        default=lambda v: None, repr=False, compare=False)

    def allowed(self) -> str:
        unit = f" {self.unit}" if self.unit else ""
        zero = " or 0" if self.zero_allowed and (self.low > 0 or (self.low == 0 and self.low_open)) else ""
        if math.isinf(self.high):
            return f"{'>' if self.low_open else '>='} {_g(self.low)}{unit}{zero}"
        return f"{'(' if self.low_open else '['}{_g(self.low)}, {_g(self.high)}]{unit}{zero}"

    def check(self, value) -> float:
        """The value as a float if allowed, else ValueError naming the tunable and its range."""
        try:
            v = parse_float(value.strip()) if isinstance(value, str) else float(value)
        except (TypeError, ValueError):
            v = None
        if v is None:
            raise ValueError(f"{self.label}: not a number: {str(value).strip()!r}; allowed: {self.allowed()}")
        if not math.isfinite(v):
            raise ValueError(f"{self.label}: not a finite number: {value!r}; allowed: {self.allowed()}")
        if v == 0.0 and self.zero_allowed:
            return 0.0
        above = v > self.low if self.low_open else v >= self.low
        if not (above and v <= self.high):
            raise ValueError(f"{self.label}: {_g(v)} is out of range; allowed: {self.allowed()}")
        return v

    def slider_range(self) -> tuple[float, float]:
        return self.slider if self.slider is not None else (self.low, self.high)


def slot_getter(array, index) -> Callable[[], float]:
    """A getter that reads array[index] (index: an int, or a tuple for a row's entry)."""
    def get() -> float:
        return array[index]

    return get


def slot_setter(array, index, scale=None) -> Callable[[float], None]:
    """A setter that writes the value into array[index], or value * scale when a scale is given (a
    gain scale times the scenario's vector). `array` must be the very array the kernel reads (or a
    view of it), never a copy: compiled kernels hold it."""
    if scale is None:
        def set_slot(value: float) -> None:
            array[index] = value
    else:
        def set_slot(value: float) -> None:
            array[index] = value * scale

    return set_slot


class TunableSet:
    def __init__(self, items: list[Tunable] | tuple[Tunable, ...] = ()):
        self._items = {t.name: t for t in items}

    def __iter__(self) -> Iterator[Tunable]:
        return iter(self._items.values())

    def __len__(self) -> int:
        return len(self._items)

    def __contains__(self, name: str) -> bool:
        return name in self._items

    def __getitem__(self, name: str) -> Tunable:
        if name not in self._items:
            raise KeyError(f"unknown tunable '{name}'; allowed: {', '.join(self._items) or 'none'}")
        return self._items[name]

    def names(self) -> list[str]:
        return list(self._items)

    def get(self, name: str) -> float:
        return float(self[name].getter())

    def values(self) -> dict[str, float]:
        return {name: self.get(name) for name in self._items}

    def set(self, name: str, value) -> float:
        """Check and apply; returns the value applied. Raises KeyError / ValueError (one line)."""
        tunable = self[name]
        if not tunable.applies:
            raise ValueError(f"{name}: {tunable.absent}")
        v = tunable.check(value)
        tunable.setter(v)
        return v


NO_TUNABLES = TunableSet()
