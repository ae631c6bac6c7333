"""msgspec's decoding of plain data into the config structs, with its errors made one line naming the field.

The one decoder of the package: the scenario loader and the controller registry (a controller's own
Settings) both convert through `convert`.
"""

from __future__ import annotations

import re
import typing
from typing import Any

import msgspec

from sandbox.core.errors import ConfigError

_PATH = re.compile(r"\s*-\s*at\s*`\$(?P<path>[^`]*)`\s*$")


def convert(data: Any, typ: type) -> Any:
    try:
        return msgspec.convert(data, typ)
    except msgspec.ValidationError as exc:
        raise _explain(str(exc), data, typ) from None


# --------------------------------------------------------------------------- error messages
def _explain(message: str, data: Any, root: type) -> ConfigError:
    """Turn msgspec's "Expected `float`, got `str` - at `$.a[0].x`" into "a[0].x: expected float,
    got str", adding what msgspec leaves out: the allowed field names, enum values or `type` tags,
    and the offending value of an out-of-range number. Always one line."""
    match = _PATH.search(message)
    raw_path = match.group("path") if match else ""
    text = " ".join((message[: match.start()] if match else message).split())
    tokens = re.findall(r"\.([A-Za-z_][A-Za-z0-9_]*)|\[(\d+)\]", raw_path)
    path = [name if name else int(index) for name, index in tokens]
    typ, value = _resolve(root, data, path)
    parent, _ = _resolve(root, data, path[:-1]) if path else (None, None)

    unknown = re.match(r"Object contains unknown field `(.+)`", text)
    if unknown:
        names = _field_names(typ, with_tag=True) or _common_field_names(typ)
        allowed = f"; allowed: {', '.join(names)}" if names else ""
        return ConfigError(_dotted([*path, unknown.group(1)]), f"unknown field{allowed}")
    missing = re.match(r"Object missing required field `(.+)`", text)
    if missing:
        key = missing.group(1)
        tags = _tags(typ) if key == _tag_field(typ) else []
        allowed = f"; allowed: {', '.join(tags)}" if tags else ""
        return ConfigError(_dotted([*path, key]), f"required field is missing{allowed}")
    tags = _tags(parent) if path and path[-1] == _tag_field(parent) else []
    if tags:  # a bad `type:` of a tagged union (a trajectory or a disturbance term)
        tag = re.match(r"Invalid value '(.+)'", text)
        what = f"unknown type '{tag.group(1)}'" if tag else _sentence(text)
        return ConfigError(_dotted(path), f"{what}; allowed: {', '.join(tags)}")

    text = _sentence(text)
    # A ValueError from a __post_init__ names the field first ("`axis` must be ..."): move it into the path.
    first = re.match(r"`?([A-Za-z_][A-Za-z0-9_]*)`?\s+(.*)", text)
    if first and first.group(1) in _field_names(typ):
        return ConfigError(_dotted([*path, first.group(1)]), first.group(2))
    choices = _literal_choices(typ)
    if choices:
        return ConfigError(_dotted(path), f"{text}; allowed: {', '.join(map(repr, choices))}")
    if text.startswith("expected") and ", got" not in text and _is_scalar(value):
        text = f"{text}, got {value!r}"  # a bound msgspec states without the value, e.g. "expected float > 0.0"
    return ConfigError(_dotted(path) or "scenario", text)


def _dotted(path: list) -> str:
    return "".join(f".{p}" if isinstance(p, str) else f"[{p}]" for p in path).lstrip(".")


def _sentence(text: str) -> str:
    text = text.replace("`", "")
    return text[:1].lower() + text[1:]


def _is_scalar(value: Any) -> bool:
    return isinstance(value, (bool, int, float, str))


def _strip(typ: Any) -> Any:
    while typing.get_origin(typ) is typing.Annotated:
        typ = typing.get_args(typ)[0]
    return typ


def _union_members(typ: Any) -> list:
    typ = _strip(typ)
    if typing.get_origin(typ) in (typing.Union, getattr(__import__("types"), "UnionType", None)):
        return [_strip(a) for a in typing.get_args(typ)]
    return [typ]


def _is_struct(typ: Any) -> bool:
    return isinstance(typ, type) and issubclass(typ, msgspec.Struct)


def _resolve(root: type, data: Any, path: list) -> tuple[Any, Any]:
    """Walk the type and the data together along the error path; the type is None where it is lost."""
    typ: Any = root  # a type, an Annotated or a Union on the way, or None once lost
    value = data
    for step in path:
        typ = _pick_member(typ, value)
        if isinstance(step, str):
            hints = typing.get_type_hints(typ, include_extras=True) if _is_struct(typ) else {}
            typ = hints.get(step)
            value = value.get(step) if isinstance(value, dict) else None
        else:
            base = _strip(typ)
            args = typing.get_args(base)
            if typing.get_origin(base) is tuple and args and args[-1] is not ...:
                typ = args[step] if step < len(args) else None
            else:
                typ = args[0] if typing.get_origin(base) in (list, tuple) and args else None
            value = value[step] if isinstance(value, list) and step < len(value) else None
    return _pick_member(typ, value), value


def _fits(member: Any, value: Any) -> bool:
    """Could `value`, as YAML gives it, be meant for this union member?"""
    origin = typing.get_origin(member) or member
    if isinstance(value, dict):
        return _is_struct(member) or origin is dict
    if isinstance(value, list):
        return origin in (list, tuple)
    if isinstance(value, bool):
        return member is bool
    if isinstance(value, (int, float)):
        return member in (int, float)
    if isinstance(value, str):
        return member is str or origin is typing.Literal
    return value is None and member is type(None)


def _pick_member(typ: Any, value: Any) -> Any:
    """The union member `value` was meant for (by its kind, then by its `type` tag), else the union."""
    members = _union_members(typ)
    if len(members) == 1:
        return members[0]
    fitting = [m for m in members if _fits(m, value)]
    structs = [m for m in fitting if _is_struct(m)]
    if isinstance(value, dict) and len(structs) > 1:
        tag = value.get(_tag_field(typ))
        return next((m for m in structs if m.__struct_config__.tag == tag), typing.Union[tuple(structs)])
    return fitting[0] if len(fitting) == 1 else typ


def _field_names(typ: Any, with_tag: bool = False) -> list[str]:
    """A struct's YAML keys; with_tag adds the `type` tag key of a tagged union member."""
    if not _is_struct(typ):
        return []
    config = typ.__struct_config__
    tag = [config.tag_field] if with_tag and config.tag is not None else []
    return tag + list(typ.__struct_fields__)


def _common_field_names(typ: Any) -> list[str]:
    """Field names shared by every struct of a union (e.g. `type` and `attitude` of a trajectory)."""
    structs = [m for m in _union_members(typ) if _is_struct(m)]
    if not structs:
        return []
    first = _field_names(structs[0], with_tag=True)
    return [f for f in first if all(f in _field_names(m, with_tag=True) for m in structs)]


def _tag_field(typ: Any) -> str | None:
    fields = {m.__struct_config__.tag_field for m in _union_members(typ) if _is_struct(m)}
    return fields.pop() if len(fields) == 1 else None


def _literal_choices(typ: Any) -> list:
    for member in _union_members(typ):
        if typing.get_origin(member) is typing.Literal:
            return list(typing.get_args(member))
    return []


def _tags(typ: Any) -> list[str]:
    return [str(m.__struct_config__.tag) for m in _union_members(typ)
            if _is_struct(m) and m.__struct_config__.tag is not None]
