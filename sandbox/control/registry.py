"""Controllers by the name a scenario or `--controller` gives (docs/guides/your-controller.md).

A name is one of:
- a built-in controller: `baseline`, `adaptive_neuro` (their settings are the controller sections
  of the scenario: docs/reference/scenarios.md);
- a controller an installed package declares under the entry-point group `cable_sandbox.controllers`
  (name = "module.path:ClassName"), named by the entry point's name or by its import path;
- a class registered from Python with `register_controller` (a script, a notebook, a test).

A scenario never imports anything by itself: an import path is honoured only when an installed
package or the running script has declared it, so a scenario file from elsewhere cannot run code
(the design rule "nothing a user writes in a scenario may execute code"). This package declares
its example, `team_pd` (sandbox/examples/team_pd.py), in pyproject.toml.

A controller class takes (settings, model, control_dt): the validated `controller.settings` as its
`Settings` msgspec struct, the ControllerModel (sandbox/control/geometric.py), the control period.
"""

from __future__ import annotations

import importlib
from importlib.metadata import entry_points
from typing import Any

from sandbox.config.decode import convert
from sandbox.core.errors import ConfigError

ENTRY_POINT_GROUP = "cable_sandbox.controllers"
BUILTIN = {"baseline": "sandbox.control.geometric:GeometricController",
           "adaptive_neuro": "sandbox.control.geometric:AdaptiveNeuroController"}
_registered: dict[str, type] = {}  # import path -> class, from register_controller


def register_controller(cls: type, name: str | None = None) -> str:
    """Make `cls` nameable in scenarios, by `name` and by its import path; returns the path."""
    path = f"{cls.__module__}:{cls.__qualname__}"
    _registered[path] = cls
    if name:
        _registered[name] = cls
    return path


def _declared() -> dict[str, str]:
    """{entry-point name: import path} of the installed packages' controllers."""
    return {ep.name: ep.value for ep in entry_points(group=ENTRY_POINT_GROUP)}


def controller_names() -> list[str]:
    """Every name a scenario may give: built-ins, declared ones (by name), registered ones."""
    names = list(BUILTIN) + [n for n in _declared() if n not in BUILTIN]
    return names + [n for n in _registered if n not in names and ":" not in n]


def is_builtin(name: str) -> bool:
    return name in BUILTIN


def _path_of(name: str) -> str | None:
    if name in BUILTIN:
        return BUILTIN[name]
    declared = _declared()
    if name in declared:
        return declared[name]
    if name in declared.values():
        return name
    return None


def is_known(name: str) -> bool:
    return name in _registered or _path_of(name) is not None


def allowed_text(quoted: bool = True) -> str:
    return (", ".join(f"'{n}'" if quoted else n for n in controller_names())
            + " (or the import path of a declared or registered controller: docs/guides/your-controller.md)")


def controller_class(name: str) -> type[Any]:
    """The class a known name stands for (KeyError with the allowed names otherwise). Importing a
    declared path runs code an installed package or the calling script chose, never a scenario."""
    if name in _registered:
        return _registered[name]
    path = _path_of(name)
    if path is None:
        raise KeyError(f"unknown controller '{name}'; allowed: {allowed_text()}")
    module, _, attr = path.partition(":")
    obj: Any = importlib.import_module(module)  # then whatever the path's attributes name
    for part in attr.split("."):
        obj = getattr(obj, part)
    return obj


def build_controller(cfg, model, control_dt: float):
    """The controller of `cfg` (ControllerConfig). Built-ins take the whole config; a controller
    of your own takes `cfg.settings` as its Settings struct (validated when the scenario loaded)."""
    cls = controller_class(cfg.name)
    if is_builtin(cfg.name):
        return cls(cfg, model, control_dt)
    return cls(settings_of(cls, cfg.settings), model, control_dt)


def settings_of(cls: type[Any], settings: dict):
    """`controller.settings` as the class's Settings struct; ConfigError naming the field."""
    try:  # every controller class declares its Settings struct (the template, docs/guides/your-controller.md)
        return convert(settings, cls.Settings)
    except ConfigError as exc:
        raise ConfigError(f"controller.settings.{exc.field}" if exc.field else "controller.settings",
                          exc.message) from None


def check_controller(cfg) -> None:
    """The name must be a built-in, declared or registered controller; a controller of your own
    gets its settings validated now, so a sweep fails before any run starts."""
    name = cfg.name
    if not is_known(name):
        raise ConfigError("controller.name", f"unknown controller '{name}'; allowed: {allowed_text()}")
    if is_builtin(name):
        if cfg.settings:
            raise ConfigError("controller.settings", f"'{name}' takes its settings from the controller sections "
                              "(docs/reference/scenarios.md); controller.settings is for a controller of your own (allowed "
                              "here: {})")
        return
    settings_of(controller_class(name), cfg.settings)
