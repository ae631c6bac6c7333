"""Read a scenario file into a validated `Scenario`, or fail with one line naming the field.

YAML is read with `sandbox.config.yaml12.safe_load`: plain data only (no tag constructs an object,
so nothing a user writes in a scenario can execute code), YAML 1.2's numbers (`1e-3` is a float)
and a bound on nesting.
"""

from __future__ import annotations

import re
import typing
from pathlib import Path
from typing import Any

import msgspec
import yaml

from sandbox.config.decode import convert
from sandbox.config.yaml12 import safe_load
from sandbox.config.scenario import Scenario, validate_consistency
from sandbox.control.registry import check_controller
from sandbox.core.errors import ConfigError

REPO = Path(__file__).resolve().parents[2]
SHIPPED_SCENARIOS = REPO / "scenarios"


def load_scenario(source: str | Path | dict, overrides: dict[str, Any] | None = None) -> Scenario:
    """`source` is a YAML file path or an already-parsed mapping; `overrides` maps dotted paths
    (e.g. "controller.name") to values.

    The file is validated as written first, and only then with the overrides applied: an override
    (`--duration`, `--set`, a sweep axis, ...) that replaces a malformed field would otherwise hide
    it, and the same file would be refused or accepted depending on the command line. A relative
    path not found from the current folder is looked up in the repository, then in its scenarios/
    (`find_scenario`), so the shipped scenarios load from any folder."""
    data = read_yaml_mapping(find_scenario(source) if not isinstance(source, dict) else source, "scenario")
    scenario = convert(data, Scenario)
    validate_consistency(scenario)
    check_controller(scenario.controller)
    if not overrides:
        return scenario
    data = _deep_copy(data)
    for dotted, value in overrides.items():
        set_dotted(data, dotted, value)
    scenario = convert(data, Scenario)
    validate_consistency(scenario)
    check_controller(scenario.controller)
    return scenario


def scenario_of(scenario, controller: str | None = None, duration: float | None = None, seed: int | None = None,
                overrides: dict | None = None):
    """The validated Scenario of `sandbox.api.make_runner`'s arguments (a path, a mapping or a Scenario, with
    the overrides on top). Only the config package is imported: a refused file costs no compile."""
    merged = dict(overrides or {})
    if controller is not None:
        merged["controller.name"] = controller
    if seed is not None:
        merged["seed"] = seed
    if duration is not None:
        merged["duration_s"] = duration
    if hasattr(scenario, "controller") and not merged:
        return scenario
    return load_scenario(scenario if not hasattr(scenario, "controller") else msgspec.to_builtins(scenario), merged)


def find_scenario(source: str | Path) -> Path:
    """The file `source` names: as given if it exists (or is absolute), else relative to the
    repository ("scenarios/circle.yaml"), else in the shipped scenarios/ ("circle.yaml"). A name
    found nowhere comes back as given, for the caller's "file not found"."""
    path = Path(source)
    if path.is_file() or path.is_absolute():
        return path
    for candidate in (REPO / path, SHIPPED_SCENARIOS / path):
        if candidate.is_file():
            return candidate
    return path


def read_yaml_mapping(source: str | Path | dict, what: str) -> dict:
    """A YAML file (or an already-parsed mapping) whose top level is a mapping; `what` names the
    kind of file in errors ("scenario", "sweep"). A file with nothing in it (empty, only comments,
    only `---`) is refused: running the defaults in its place would pass a forgotten or truncated
    file off as a deliberate run. An explicit `{}` still means "all defaults"."""
    if isinstance(source, dict):
        return source
    path = Path(source)
    if not path.is_file():
        looked = "" if path.is_absolute() or what != "scenario" else \
            f" (looked in the current folder, {REPO} and {SHIPPED_SCENARIOS})"
        raise ConfigError(what, f"file not found: {path}{looked}")
    try:
        data = safe_load(path.read_text())
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" (line {mark.line + 1}, column {mark.column + 1})" if mark else ""
        raise ConfigError(str(path), f"not valid YAML{where}: {getattr(exc, 'problem', exc)}") from None
    if data is None:
        hint = "write the fields to set, or {} for all defaults" if what == "scenario" else "it needs base and axes"
        raise ConfigError(what, f"{path} is empty or holds only comments; {hint}")
    if not isinstance(data, dict):
        raise ConfigError(what, f"the top level must be a mapping of fields; got {type(data).__name__}")
    return data


def set_dotted(data: dict, dotted: str, value: Any) -> None:
    keys = dotted.split(".")
    node = data
    for key in keys[:-1]:
        node = node.setdefault(key, {})
        if not isinstance(node, dict):
            raise ConfigError(dotted, f"cannot set inside '{key}', which is not a mapping")
    node[keys[-1]] = value


def _deep_copy(value: Any) -> Any:
    if isinstance(value, dict):
        return {k: _deep_copy(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_deep_copy(v) for v in value]
    return value
