"""The house's YAML reader: PyYAML's safe loader with YAML 1.2's numbers and a bound on nesting.

`safe_load` builds only plain data (mappings, lists, strings, numbers, booleans, null): no tag
constructs an object, so nothing a user writes can execute code. Numbers follow YAML 1.2's core
schema (sandbox/core/numbers.py), so `1e-3` is a float as researchers write it. Booleans keep
PyYAML's reading (`true`, `false`, and YAML 1.1's `yes`, `no`, `on`, `off`). A document nested
deeper than MAX_DEPTH collections is refused with one line naming the limit, before any recursion
could run out of stack.
"""

from __future__ import annotations

import re

import yaml

from sandbox.core.numbers import FLOAT, INFINITY, INT, NOT_A_NUMBER, parse_float, parse_int

# No scenario, sweep or atlas file needs more than a handful of levels; 64 leaves room for any
# structure a user writes by hand and stays far below Python's recursion limit.
MAX_DEPTH = 64


class NestingError(yaml.YAMLError):
    """A document nested deeper than MAX_DEPTH."""

    def __init__(self, mark):
        super().__init__()
        self.problem = f"nested deeper than {MAX_DEPTH} levels (the limit)"
        self.problem_mark = mark

    def __str__(self) -> str:
        return self.problem


class Loader(yaml.SafeLoader):
    """SafeLoader with YAML 1.2's int and float resolution and a nesting bound."""

    depth = 0

    def compose_node(self, parent, index):
        self.depth += 1
        try:
            if self.depth > MAX_DEPTH:
                raise NestingError(self.peek_event().start_mark)
            return super().compose_node(parent, index)
        finally:
            self.depth -= 1

    def construct_yaml_int(self, node):
        return parse_int(self.construct_scalar(node))

    def construct_yaml_float(self, node):
        return parse_float(self.construct_scalar(node))


# Replace YAML 1.1's int and float resolvers by YAML 1.2's; every other resolver stays.
Loader.yaml_implicit_resolvers = {
    first: [(tag, regexp) for tag, regexp in resolvers
            if tag not in ("tag:yaml.org,2002:int", "tag:yaml.org,2002:float")]
    for first, resolvers in yaml.SafeLoader.yaml_implicit_resolvers.items()
}
# PyYAML matches a resolver's pattern at the start of the scalar only: anchor it at both ends.
Loader.add_implicit_resolver("tag:yaml.org,2002:int", re.compile(f"^(?:{INT.pattern})$"), list("-+0123456789"))
_ANY_FLOAT = "|".join(f"(?:{p.pattern})" for p in (FLOAT, INFINITY, NOT_A_NUMBER))
Loader.add_implicit_resolver("tag:yaml.org,2002:float", re.compile(f"^(?:{_ANY_FLOAT})$"), list("-+.0123456789"))
Loader.add_constructor("tag:yaml.org,2002:int", Loader.construct_yaml_int)
Loader.add_constructor("tag:yaml.org,2002:float", Loader.construct_yaml_float)


def safe_load(text: str):
    """The plain data a YAML document writes (see the module's docstring)."""
    return yaml.load(text, Loader=Loader)  # noqa: S506 - Loader is a SafeLoader
