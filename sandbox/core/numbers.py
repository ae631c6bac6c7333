"""Numbers as YAML 1.2's core schema writes them, the one reading of a typed number in the house.

A scenario file, a `--set FIELD=VALUE` and a number box of the web app all read `1e-3`, `1E+2`,
`.5`, `-3` and `0x1F` alike. PyYAML follows YAML 1.1, where a float needs a dot (`1e-3` is a
string there, `1.0e-3` a float) and `012` is octal; Python's `float` also takes `1_000` and
`infinity`, which YAML 1.2 does not.
"""

from __future__ import annotations

import re

# YAML 1.2.2, section 10.3.2 (the core schema's tag resolution).
INT = re.compile(r"[-+]?[0-9]+|0o[0-7]+|0x[0-9a-fA-F]+")
FLOAT = re.compile(r"[-+]?(\.[0-9]+|[0-9]+(\.[0-9]*)?)([eE][-+]?[0-9]+)?")
INFINITY = re.compile(r"[-+]?\.(inf|Inf|INF)")
NOT_A_NUMBER = re.compile(r"\.(nan|NaN|NAN)")


def parse_int(text: str) -> int | None:
    """The int `text` writes in YAML 1.2, or None."""
    if not INT.fullmatch(text):
        return None
    if text.startswith("0o"):
        return int(text[2:], 8)
    if text.startswith("0x"):
        return int(text[2:], 16)
    return int(text, 10)


def parse_float(text: str) -> float | None:
    """The number `text` writes in YAML 1.2 (an int or a float form), as a float, or None."""
    integer = parse_int(text)
    if integer is not None:
        return float(integer)
    if FLOAT.fullmatch(text):
        return float(text)
    if INFINITY.fullmatch(text):
        return float("-inf") if text.startswith("-") else float("inf")
    if NOT_A_NUMBER.fullmatch(text):
        return float("nan")
    return None
