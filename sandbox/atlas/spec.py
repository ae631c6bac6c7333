"""The atlas file: msgspec-validated, expanded into a sweep of cell x controller x seed runs.

    name: hover_thrust_limit
    base: scenarios/hover.yaml            # relative to the atlas file, else to the repository
    duration_s: 3                         # optional override of the scenario's duration
    set: {divergence.max_position_error_m: 1.0}   # optional: fixed overrides of every run
    axes:                                 # exactly two: the map's horizontal, then its vertical axis
      - {field: payload.mass_kg, linspace: [2, 12, 4], label: true payload mass}
      - {field: controller.allocation.cable_angle_deg, values: [10, 30, 50]}
    controllers: [baseline, adaptive_neuro]
    seeds: 3                              # a count (seeds 0, 1, 2) or a list of seeds

The runs are a `sandbox.sweep.Sweep` over (axis 0, axis 1, controller.name, seed), the last varying
fastest, so the sweep machinery runs them, resumes them and sends them to a dask cluster.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any, Literal

import msgspec
import numpy as np

from sandbox.control.registry import BUILTIN
from sandbox.config.load import convert, read_yaml_mapping
from sandbox.core.errors import ConfigError
from sandbox.sweep.spec import Sweep, load_sweep, resolve_base

if TYPE_CHECKING:  # a Literal built at run time is no type to a checker: to it, a name is a str
    ControllerName = str
else:  # msgspec validates against the registry's built-in names
    ControllerName = Literal[tuple(BUILTIN)]
Count = Annotated[int, msgspec.Meta(ge=1, le=10000)]
Seed = Annotated[int, msgspec.Meta(ge=0)]
OWN_FIELDS = {"seed": "seeds", "controller.name": "controllers"}  # swept by the atlas itself

# Unit of a scenario field from its name's suffix (docs/reference/scenarios.md: SI units, the unit in the name).
UNITS = [("_kgm2", "kg m²"), ("_mps2", "m/s²"), ("_mps", "m/s"), ("_kg", "kg"), ("_deg", "deg"),
         ("_rad", "rad"), ("_Nm", "N m"), ("_N", "N"), ("_hz", "Hz"), ("_ms", "ms"), ("_mm", "mm"), ("_m", "m"),
         ("_s", "s")]


class AtlasAxis(msgspec.Struct, forbid_unknown_fields=True, kw_only=True, frozen=True):
    field: str
    linspace: tuple[float, float, Count] | None = None  # [first, last, count], evenly spaced
    logspace: tuple[float, float, Count] | None = None  # [first, last, count], evenly spaced in log
    values: Annotated[list[Any], msgspec.Meta(min_length=1)] | None = None
    label: str | None = None  # words for the plot; the field name and unit are always shown
    unit: str | None = None  # default: from the field name's suffix (payload.mass_kg -> kg)
    also: list[str] = []  # more fields that take the axis's value (sweep files' `also`)


class AtlasFile(msgspec.Struct, forbid_unknown_fields=True, kw_only=True, frozen=True):
    base: str
    axes: Annotated[list[AtlasAxis], msgspec.Meta(min_length=2, max_length=2)]
    controllers: Annotated[list[ControllerName], msgspec.Meta(min_length=1)]
    seeds: Count | Annotated[list[Seed], msgspec.Meta(min_length=1)]
    duration_s: Annotated[float, msgspec.Meta(gt=0, le=3600)] | None = None
    set: dict[str, Any] = {}
    name: str = "atlas"
    description: str = ""


@dataclass(frozen=True)
class AxisInfo:
    field: str
    values: list
    scale: str  # "linear", "log" or "category" (values that are not increasing numbers)
    label: str  # field, unit and words, for the plot
    also: tuple = ()  # more fields that take the axis's value

    def as_dict(self) -> dict:
        tied = {"also": list(self.also)} if self.also else {}
        return {"field": self.field, "values": self.values, "scale": self.scale, "label": self.label, **tied}


@dataclass(frozen=True)
class Atlas:
    name: str
    description: str
    axes: tuple[AxisInfo, AxisInfo]
    controllers: list[str]
    seeds: list[int]
    sweep: Sweep

    def as_dict(self) -> dict:
        """DIR/atlas.json: what the maps need, so they can be redrawn from DIR alone."""
        return {"name": self.name, "description": self.description, "base": str(self.sweep.base),
                "duration_s": self.sweep.duration_s, "set": self.sweep.fixed,
                "axes": [a.as_dict() for a in self.axes], "controllers": self.controllers, "seeds": self.seeds}


def unit_of(field: str) -> str:
    last = field.rsplit(".", 1)[-1]
    return next((unit for suffix, unit in UNITS if last.endswith(suffix)), "")


def _axis(axis: AtlasAxis, where: str) -> AxisInfo:
    given = [k for k in ("linspace", "logspace", "values") if getattr(axis, k) is not None]
    if len(given) != 1:
        raise ConfigError(where, f"give exactly one of linspace, logspace, values; got {', '.join(given) or 'none'}")
    if axis.field in OWN_FIELDS:
        raise ConfigError(f"{where}.field", f"'{axis.field}' is an atlas dimension of its own: "
                          f"give it as {OWN_FIELDS[axis.field]}")
    if not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*)*", axis.field):
        raise ConfigError(f"{where}.field", f"expected a dotted scenario field such as payload.mass_kg; "
                          f"got {axis.field!r}")
    if axis.linspace is not None:
        first, last, count = axis.linspace
        values = np.linspace(first, last, count).tolist()
    elif axis.logspace is not None:
        first, last, count = axis.logspace
        if not (first > 0 and last > 0):
            raise ConfigError(f"{where}.logspace", f"first and last must be > 0; got [{first}, {last}]")
        values = np.geomspace(first, last, count).tolist()
    else:
        assert axis.values is not None  # the one given
        values = list(axis.values)
    if len({repr(v) for v in values}) != len(values):
        raise ConfigError(f"{where}.{given[0]}", f"the values must differ from each other; got {values}")
    numbers = all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values)
    increasing = numbers and all(a < b for a, b in zip(values, values[1:]))
    scale = "log" if axis.logspace is not None and len(values) > 1 else (
        "linear" if increasing and len(values) > 1 else "category")
    unit = axis.unit if axis.unit is not None else unit_of(axis.field)
    unit = f" [{unit}]" if unit else ""
    label = f"{axis.label}{unit}\n{axis.field}" if axis.label else f"{axis.field}{unit}"
    return AxisInfo(axis.field, values, scale, label, tuple(axis.also))


def load_atlas(source: str | Path | dict) -> Atlas:
    """An atlas file path or mapping -> Atlas; every generated scenario is validated before returning."""
    atlas_dir = None if isinstance(source, dict) else Path(source).resolve().parent
    spec = convert(read_yaml_mapping(source, "atlas"), AtlasFile)
    axes = (_axis(spec.axes[0], "axes[0]"), _axis(spec.axes[1], "axes[1]"))  # two: the schema says so
    if axes[0].field == axes[1].field:
        raise ConfigError("axes[1].field", f"'{axes[1].field}' is already axes[0]")
    for i, axis in enumerate(axes):
        if axis.field in spec.set:
            raise ConfigError(f"axes[{i}].field", f"'{axis.field}' is both an axis and fixed by set")
    for key in spec.set:
        if key in OWN_FIELDS:
            raise ConfigError(f"set.{key}", f"is an atlas dimension of its own: give it as {OWN_FIELDS[key]}")
    if len(set(spec.controllers)) != len(spec.controllers):
        raise ConfigError("controllers", f"each controller once; got {spec.controllers}")
    seeds = list(range(spec.seeds)) if isinstance(spec.seeds, int) else list(spec.seeds)
    if len(set(seeds)) != len(seeds):
        raise ConfigError("seeds", f"each seed once; got {seeds}")
    base = resolve_base(spec.base, atlas_dir, "atlas")
    sweep = load_sweep({
        "name": spec.name, "base": str(base), "duration_s": spec.duration_s, "set": dict(spec.set),
        "axes": [{"field": axes[0].field, "values": axes[0].values, "also": list(spec.axes[0].also)},
                 {"field": axes[1].field, "values": axes[1].values, "also": list(spec.axes[1].also)},
                 {"field": "controller.name", "values": list(spec.controllers)}, {"field": "seed", "values": seeds}],
    }, what="atlas")
    return Atlas(spec.name, spec.description, axes, list(spec.controllers), seeds, sweep)
