"""Read a scenario file into a validated `Scenario`, or fail with one line naming the field.

YAML is read with `yaml.safe_load`, which builds only plain data (no tags that construct objects),
so nothing a user writes in a scenario can execute code.
"""

from __future__ import annotations

import re
import typing
from pathlib import Path
from typing import Any

import msgspec
import yaml

from sandbox.config.scenario import Scenario, validate_consistency
from sandbox.errors import ConfigError

_PATH = re.compile(r"\s*-\s*at\s*`\$(?P<path>[^`]*)`\s*$")


def load_scenario(source: str | Path | dict, overrides: dict[str, Any] | None = None) -> Scenario:
    """`source` is a YAML file path or an already-parsed mapping; `overrides` maps dotted paths
    (e.g. "controller.name") to values applied before validation."""
    if isinstance(source, dict):
        data = source
    else:
        path = Path(source)
        if not path.is_file():
            raise ConfigError("scenario", f"file not found: {path}")
        try:
            data = yaml.safe_load(path.read_text()) or {}
        except yaml.YAMLError as exc:
            mark = getattr(exc, "problem_mark", None)
            where = f" (line {mark.line + 1}, column {mark.column + 1})" if mark else ""
            raise ConfigError(str(path), f"not valid YAML{where}: {getattr(exc, 'problem', exc)}") from None
    if not isinstance(data, dict):
        raise ConfigError("scenario", f"the top level must be a mapping of fields; got {type(data).__name__}")
    data = _deep_copy(data)
    for dotted, value in (overrides or {}).items():
        set_dotted(data, dotted, value)
    scenario = convert(data, Scenario)
    validate_consistency(scenario)
    return scenario


def convert(data: Any, typ: type) -> Any:
    try:
        return msgspec.convert(data, typ)
    except msgspec.ValidationError as exc:
        raise _explain(str(exc), data, typ) from None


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


# --------------------------------------------------------------------------- error messages
def _explain(message: str, data: Any, root: type) -> ConfigError:
    """Turn msgspec's "Expected `float`, got `str` - at `$.a[0].x`" into "a[0].x: expected float,
    got str", adding the allowed names or values that msgspec leaves out."""
    match = _PATH.search(message)
    raw_path = match.group("path") if match else ""
    text = message[: match.start()] if match else message
    tokens = re.findall(r"\.([A-Za-z_][A-Za-z0-9_]*)|\[(\d+)\]", raw_path)
    path = [name if name else int(index) for name, index in tokens]
    field = "".join(f".{p}" if isinstance(p, str) else f"[{p}]" for p in path).lstrip(".")
    typ, value = _resolve(root, data, path)
    unknown = re.match(r"Object contains unknown field `(.+)`", text)
    if unknown:
        key = unknown.group(1)
        field = f"{field}.{key}" if field else key
        names = _field_names(typ)
        allowed = f"; allowed: {', '.join(names)}" if names else ""
        return ConfigError(field, f"unknown field{allowed}")
    missing = re.match(r"Object missing required field `(.+)`", text)
    if missing:
        return ConfigError(f"{field}.{missing.group(1)}".lstrip("."), "required field is missing")
    if text.startswith("Invalid enum value"):
        choices = _literal_choices(typ)
        return ConfigError(field, f"{text[0].lower()}{text[1:]}; allowed: {', '.join(map(repr, choices))}")
    tag = re.match(r"Invalid value '(.+)'", text)
    if tag and field.endswith("type"):
        return ConfigError(field, f"unknown type '{tag.group(1)}'; allowed: {', '.join(_tags(typ))}")
    text = text.replace("`", "")
    return ConfigError(field or "scenario", text[0].lower() + text[1:])


def _strip(typ: Any) -> Any:
    while typing.get_origin(typ) is typing.Annotated:
        typ = typing.get_args(typ)[0]
    return typ


def _union_members(typ: Any) -> list:
    typ = _strip(typ)
    if typing.get_origin(typ) in (typing.Union, getattr(__import__("types"), "UnionType", None)):
        return [_strip(a) for a in typing.get_args(typ)]
    return [typ]


def _resolve(root: type, data: Any, path: list) -> tuple[Any, Any]:
    """Walk the type and the data together along the error path."""
    typ, value = root, data
    for step in path:
        typ = _pick_member(typ, value)
        if isinstance(step, str):
            hints = typing.get_type_hints(typ, include_extras=True) if isinstance(typ, type) else {}
            typ = hints.get(step)
            value = value.get(step) if isinstance(value, dict) else None
        else:
            args = typing.get_args(_strip(typ))
            typ = args[step] if typing.get_origin(_strip(typ)) is tuple and len(args) > step and args[-1] is not ... \
                else (args[0] if args else None)
            value = value[step] if isinstance(value, list) and step < len(value) else None
    return _pick_member(typ, value), value


def _pick_member(typ: Any, value: Any) -> Any:
    members = _union_members(typ)
    structs = [m for m in members if isinstance(m, type) and issubclass(m, msgspec.Struct)]
    if not structs:
        return members[0] if len(members) == 1 else typ
    if isinstance(value, dict) and "type" in value:
        for m in structs:
            if m.__struct_config__.tag == value["type"]:
                return m
    if len(members) == 1 or isinstance(value, dict):
        return structs[0] if len(structs) == 1 else typ
    return typ


def _field_names(typ: Any) -> list[str]:
    if isinstance(typ, type) and issubclass(typ, msgspec.Struct):
        return list(typ.__struct_fields__)
    return []


def _literal_choices(typ: Any) -> list:
    for member in _union_members(typ):
        if typing.get_origin(member) is typing.Literal:
            return list(typing.get_args(member))
    return []


def _tags(typ: Any) -> list[str]:
    return [str(m.__struct_config__.tag) for m in _union_members(typ)
            if isinstance(m, type) and issubclass(m, msgspec.Struct) and m.__struct_config__.tag]
