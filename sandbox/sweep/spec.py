"""The sweep file: msgspec-validated, expanded into the cartesian product of its axes.

    base: scenarios/hover.yaml          # relative to the sweep file, else to the repository
    duration_s: 2                       # optional override of the scenario's duration
    axes:
      - {field: payload.mass_kg, values: [1, 3, 5]}          # grid
      - {field: seed, range: [0, 4]}                         # like Python's range: 0, 1, 2, 3
      - {field: cables.length_m, uniform: [0.8, 1.2], samples: 3, seed: 7}   # random
    set: {controller.allocation.cable_angle_deg: 20}   # optional: fixed overrides of every run
"""

from __future__ import annotations

import dataclasses
import itertools
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any, Literal

import msgspec
import numpy as np

from sandbox.config.load import convert, load_scenario, read_yaml_mapping
from sandbox.core.errors import ConfigError

REPO = Path(__file__).resolve().parents[2]


class Axis(msgspec.Struct, forbid_unknown_fields=True, kw_only=True, frozen=True):
    field: str
    values: Annotated[list[Any], msgspec.Meta(min_length=1)] | None = None
    range: Annotated[list[int], msgspec.Meta(min_length=2, max_length=3)] | None = None
    uniform: tuple[float, float] | None = None
    samples: Annotated[int, msgspec.Meta(ge=1)] | None = None
    seed: Annotated[int, msgspec.Meta(ge=0)] = 0
    # More fields that take this axis's value in every run (e.g. a rotor's spin-up and spin-down
    # time constants moved as one); they are not columns of their own.
    also: list[str] = []


class SweepFile(msgspec.Struct, forbid_unknown_fields=True, kw_only=True, frozen=True):
    base: str
    axes: Annotated[list[Axis], msgspec.Meta(min_length=1)]
    duration_s: Annotated[float, msgspec.Meta(gt=0, le=3600)] | None = None
    # Dotted field -> value for every run (not swept, so not a column of results.csv).
    set: dict[str, Any] = {}
    name: str = "sweep"
    description: str = ""
    # What each run's log.npz keeps: `decimated` (the default) about SWEEP_LOG_RATE_HZ rows per
    # second, so a 1,000-run study stays small; `full` every control step. metrics.json sees every
    # step either way. A `set` or an axis of log.rate_hz overrides it.
    log: Literal["decimated", "full"] = "decimated"


@dataclass(frozen=True)
class Run:
    index: int
    run_id: str
    values: dict  # dotted field -> value, in axis order


@dataclass(frozen=True)
class Sweep:
    name: str
    base: Path
    duration_s: float | None
    fields: list[str]
    runs: list[Run]
    fixed: dict = dataclasses.field(default_factory=dict)  # the sweep file's `set`
    tied: dict = dataclasses.field(default_factory=dict)  # field -> the axis field whose value it takes

    def overrides(self, run: Run) -> dict:
        merged = {"duration_s": self.duration_s} if self.duration_s is not None else {}
        merged.update(self.fixed)
        merged.update(run.values)
        merged.update({other: run.values[axis] for other, axis in self.tied.items()})
        return merged

    def manifest(self) -> dict:
        # `set` and `tied` only when given, so that a folder written before they existed still resumes.
        fixed = {"set": self.fixed} if self.fixed else {}
        if self.tied:
            fixed["tied"] = self.tied
        return {"name": self.name, "base": str(self.base), "duration_s": self.duration_s, **fixed,
                "fields": self.fields, "runs": [{"run_id": r.run_id, "values": r.values} for r in self.runs]}


def axis_values(axis: Axis, where: str) -> list:
    given = [k for k in ("values", "range", "uniform") if getattr(axis, k) is not None]
    if len(given) != 1:
        raise ConfigError(where, f"give exactly one of values, range, uniform; got {', '.join(given) or 'none'}")
    if axis.samples is not None and axis.uniform is None:
        raise ConfigError(f"{where}.samples", "only with uniform")
    if axis.values is not None:
        return list(axis.values)
    if axis.range is not None:
        values = list(range(*axis.range))
        if not values:
            raise ConfigError(f"{where}.range", f"range({', '.join(map(str, axis.range))}) is empty")
        return values
    assert axis.uniform is not None  # the one given: not values, not range
    lo, hi = axis.uniform
    if not lo < hi:
        raise ConfigError(f"{where}.uniform", f"needs lo < hi; got [{lo}, {hi}]")
    if axis.samples is None:
        raise ConfigError(f"{where}.samples", "required field is missing (with uniform)")
    return [float(v) for v in np.random.default_rng(axis.seed).uniform(lo, hi, axis.samples)]


SWEEP_LOG_RATE_HZ = 10  # a 20 s run of three quadrotors then writes about 0.3 MB of log


def decimated_rate(control_hz: int) -> int:
    """The largest rate <= SWEEP_LOG_RATE_HZ that divides the control rate (log.rate_hz must)."""
    return max(d for d in range(1, SWEEP_LOG_RATE_HZ + 1) if control_hz % d == 0)


def resolve_base(base: str, sweep_dir: Path | None, what: str = "sweep") -> Path:
    candidates = [Path(base)] if Path(base).is_absolute() else [
        *([sweep_dir / base] if sweep_dir else []), REPO / base, Path.cwd() / base]
    for path in candidates:
        if path.is_file():
            return path.resolve()
    raise ConfigError("base", f"scenario file not found: {base} (looked next to the {what} file and in the repository)")


def load_sweep(source: str | Path | dict, what: str = "sweep") -> Sweep:
    """A sweep file path or mapping -> Sweep; every generated scenario is validated before returning.
    `what` names the kind of file in errors (`sandbox atlas` builds its runs as a sweep)."""
    sweep_dir = None if isinstance(source, dict) else Path(source).resolve().parent
    data = read_yaml_mapping(source, what)
    spec = convert(data, SweepFile)
    base = resolve_base(spec.base, sweep_dir, what)
    try:  # the base as written: an axis or duration_s over a malformed field must not hide it
        load_scenario(base)
    except ConfigError as exc:
        raise ConfigError(exc.field, f"{exc.message} (in the {what}'s base scenario)") from None
    fields, grids = [], []
    for i, axis in enumerate(spec.axes):
        if axis.field in fields or axis.field == "duration_s" and spec.duration_s is not None:
            raise ConfigError(f"axes[{i}].field", f"'{axis.field}' is swept twice")
        if axis.field in spec.set:
            raise ConfigError(f"axes[{i}].field", f"'{axis.field}' is both swept and fixed by set")
        fields.append(axis.field)
        grids.append(axis_values(axis, f"axes[{i}]"))
    tied = {}
    for i, axis in enumerate(spec.axes):
        for other in axis.also:
            if other in fields or other in tied or other in spec.set:
                raise ConfigError(f"axes[{i}].also", f"'{other}' is already swept, tied or fixed by set")
            tied[other] = axis.field
    combos = list(itertools.product(*grids))
    width = max(4, len(str(len(combos) - 1)))
    runs = [Run(k, f"r{k:0{width}d}", dict(zip(fields, combo))) for k, combo in enumerate(combos)]
    scenario = read_yaml_mapping(base, "scenario")  # parsed once: YAML parsing is most of a load's ~40 ms
    fixed = dict(spec.set)
    if what == "sweep" and spec.log == "decimated" and "log.rate_hz" not in fixed and "log.rate_hz" not in fields:
        fixed["log.rate_hz"] = decimated_rate(load_scenario(scenario).rates.control_hz)
    sweep = Sweep(spec.name, base, spec.duration_s, fields, runs, fixed, tied)  # parsed once: YAML parsing is most of a load's ~40 ms
    for run in runs:  # fail fast: every scenario is valid before any simulation starts
        try:
            load_scenario(scenario, sweep.overrides(run))
        except ConfigError as exc:
            raise ConfigError(exc.field, f"{exc.message} ({what} run {run.run_id}: "
                              f"{', '.join(f'{k}={v!r}' for k, v in run.values.items())})") from None
    return sweep
