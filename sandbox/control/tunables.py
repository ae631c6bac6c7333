"""Live-tunable parameters: the one documented door through which a front end changes a controller.

A controller lists its tunables (name, meaning, range, scale); a web app or a script reads them to
draw its controls and calls `TunableSet.set`, which validates the value and writes it through the
controller's own setter, so derived values stay consistent (a gain scale multiplies the scenario's
vector; a leakage computed from a gain is computed from its current value). Nothing else writes a
controller's internals.

A value out of range or not a number is refused with a ValueError that names the tunable and the
allowed values; it is never clamped silently.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable


@dataclass(frozen=True)
class Tunable:
    name: str  # the key for `set` and in logs, e.g. "gamma_x_scale"
    label: str  # short label for a GUI
    description: str  # what it changes, with the equation it belongs to
    low: float  # allowed range [low, high] (plus 0 when zero_allowed)
    high: float
    log: bool = False  # a GUI should offer a logarithmic slider
    zero_allowed: bool = False  # 0 switches the term off
    applies: bool = True  # False when this controller does not use it (a GUI disables the control)
    unit: str = ""
    getter: Callable[[], float] = field(default=lambda: 0.0, repr=False, compare=False)
    setter: Callable[[float], None] = field(default=lambda v: None, repr=False, compare=False)

    def check(self, value) -> float:
        """The value as a float if allowed, else ValueError naming the tunable and its range."""
        allowed = f"[{self.low:g}, {self.high:g}]" + (" or 0" if self.zero_allowed else "")
        try:
            v = float(value)
        except (TypeError, ValueError):
            raise ValueError(f"{self.name}: not a number: {value!r}; allowed: {allowed}") from None
        if not math.isfinite(v):
            raise ValueError(f"{self.name}: not a finite number: {value!r}; allowed: {allowed}")
        if v == 0.0 and self.zero_allowed:
            return 0.0
        if not self.low <= v <= self.high:
            raise ValueError(f"{self.name}: {v:g} is out of range; allowed: {allowed}")
        return v


def slot_getter(array, index) -> Callable[[], float]:
    """A getter that reads array[index] (index: an int, or a tuple for a row's entry)."""
    def get() -> float:
        return array[index]

    return get


def slot_setter(array, index, scale=None) -> Callable[[float], None]:
    """A setter that writes the value into array[index], or value * scale when a scale is given (a
    gain scale times the scenario's vector). `array` must be the very array the kernel reads (or a
    view of it), never a copy."""
    if scale is None:
        def set_slot(value: float) -> None:
            array[index] = value
    else:
        def set_slot(value: float) -> None:
            array[index] = value * scale

    return set_slot


class TunableSet:
    def __init__(self, items: list[Tunable]):
        self._items = {t.name: t for t in items}

    def __iter__(self):
        return iter(self._items.values())

    def __contains__(self, name: str) -> bool:
        return name in self._items

    def __getitem__(self, name: str) -> Tunable:
        if name not in self._items:
            raise KeyError(f"unknown tunable '{name}'; allowed: {', '.join(self._items)}")
        return self._items[name]

    def names(self) -> list[str]:
        return list(self._items)

    def get(self, name: str) -> float:
        return float(self[name].getter())

    def values(self) -> dict[str, float]:
        return {name: self.get(name) for name in self._items}

    def set(self, name: str, value) -> float:
        """Validate and apply; returns the value applied. Raises KeyError / ValueError (one line)."""
        tunable = self[name]
        if not tunable.applies:
            raise ValueError(f"{name}: not used by this controller")
        v = tunable.check(value)
        tunable.setter(v)
        return v
