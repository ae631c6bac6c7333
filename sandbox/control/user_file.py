"""`--controller-file PATH.py:Class`: a controller of your own from a Python file, without packaging it.

Only the command line names such a file (`sandbox run`, `compare`, `serve`); a scenario never does,
so a scenario still cannot make anything import code. The file is imported as a module of its own,
the class is checked to keep the template's first promise (a `Settings` msgspec struct,
docs/guides/your-controller.md), and registered under the class's name, so `--controller Class`,
the web's Controller menu and `controller.name: Class` in the scenario being run all find it.
Settings are validated as for any controller of your own (`registry.check_controller`).
"""

from __future__ import annotations

import importlib.util
import inspect
import re
import sys
from pathlib import Path

import msgspec

from sandbox.control.registry import BUILTIN, register_controller
from sandbox.core.errors import ConfigError

FLAG = "--controller-file"


def load_controller_file(spec: str) -> str:
    """Import PATH.py, register its Class, return the name it is registered under (ConfigError,
    one line naming the flag, for a bad path, a failing import or a class that is not a controller)."""
    path_text, sep, class_name = spec.rpartition(":")
    if not sep or not path_text or not class_name:
        raise ConfigError(FLAG, f"expected PATH.py:ClassName, got '{spec}'")
    path = Path(path_text)
    if path.suffix != ".py":
        raise ConfigError(FLAG, f"expected a Python file (.py), got '{path_text}'")
    if not path.is_file():
        raise ConfigError(FLAG, f"file not found: {path}")
    if class_name in BUILTIN:
        raise ConfigError(FLAG, f"'{class_name}' is a built-in controller's name; name your class otherwise")
    module = _import(path)
    cls = getattr(module, class_name, None)
    if not inspect.isclass(cls):
        classes = sorted(n for n, v in vars(module).items() if inspect.isclass(v) and v.__module__ == module.__name__)
        raise ConfigError(FLAG, f"no class '{class_name}' in {path}; classes defined there: {', '.join(classes) or 'none'}")
    settings = getattr(cls, "Settings", None)
    if not (inspect.isclass(settings) and issubclass(settings, msgspec.Struct)):
        raise ConfigError(FLAG, f"{class_name} needs a `Settings` msgspec.Struct class attribute "
                                "(the template: docs/guides/your-controller.md)")
    register_controller(cls, class_name)
    return class_name


def _import(path: Path):
    """The file as a fresh module named after it (its folder first on sys.path, so its own imports
    of files beside it work); ConfigError with the exception's one-line text if it fails."""
    name = "user_controller_" + re.sub(r"\W", "_", path.stem)
    spec = importlib.util.spec_from_file_location(name, path)
    if spec is None or spec.loader is None:
        raise ConfigError(FLAG, f"cannot import {path}")
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    folder = str(path.resolve().parent)
    sys.path.insert(0, folder)
    try:
        spec.loader.exec_module(module)
    except Exception as exc:  # the user's code: any error it raises is reported, in one line
        sys.modules.pop(name, None)
        line = str(exc).strip().splitlines()[0] if str(exc).strip() else ""
        raise ConfigError(FLAG, f"importing {path} failed: {type(exc).__name__}: {line}") from None
    finally:
        sys.path.remove(folder)
    return module
