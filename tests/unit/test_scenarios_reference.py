"""docs/reference/scenarios.md against the scenario structs (sandbox/config/, root `Scenario`).

Every field reachable from `Scenario` must have a row in the reference, and every row must name a
field that exists, so a field added without its documentation fails here, and so does a row left
behind when a field goes. The reference's convention, which this test reads:

- A heading whose first code span is a field path (`## \\`controller\\`: ...`,
  `### \\`trajectory.attitude\\``) sets the prefix of the tables below it; `## Top level` sets the
  empty prefix. Field tables under any other heading are an error.
- A field table is a table whose header's first cell is `field`. Each row's first cell holds one
  or more code spans; the first is a path relative to the prefix, each further one a sibling of
  the first (`\\`kR\\`, \\`kOmega\\``). A row whose first cell is a bold path ending in a dot
  (`**\\`reference.\\`**`) documents that struct and prefixes the rows after it in its table.
  `gusts[].start_s` is a field of each item of the list `gusts`. A row without a code span in
  its first cell (`(always on)`) is prose.
- A variant table is a table whose header's first cell is `` `type` ``: one row per variant of a
  tagged union under the prefix, its tag in the first cell and its fields as code spans in the
  second (code spans inside parentheses are defaults). A row whose first cell is `(every type)`
  lists the fields every variant has. The variants' fields must match the structs' exactly.
- A documented path documents its parents (`sensing.mocap.rate_hz` documents `sensing.mocap`).
"""

import re
from pathlib import Path

import msgspec.inspect as mi
import pytest

from sandbox.config.scenario import Scenario

REPO = Path(__file__).resolve().parents[2]
REFERENCE = REPO / "docs" / "reference" / "scenarios.md"

CODE = re.compile(r"`([^`]+)`")
PATH = re.compile(r"^[A-Za-z_]\w*(\[\])?(\.[A-Za-z_]\w*(\[\])?)*\.?$")
EVERY_TYPE = "(every type)"


# ---- the structs ------------------------------------------------------------------------------

def struct_fields(root=Scenario):
    """(paths, unions): every dotted field path under `root`, tags included, with list items as
    `[]` (lists of lists collapse to one `[]`); and every tagged union as {path: (tag field,
    {tag: fields})}."""
    paths: set[str] = set()
    unions: dict[str, tuple[str, dict[str, frozenset[str]]]] = {}

    def join(path, name):
        return f"{path}.{name}" if path else name

    def visit(info, path, seen):
        if isinstance(info, mi.StructType):
            if info.cls in seen:
                return
            seen = seen | {info.cls}
            if info.tag_field is not None:
                paths.add(join(path, info.tag_field))
                unions.setdefault(path, (info.tag_field, {}))[1][str(info.tag)] = frozenset(
                    f.encode_name for f in info.fields)
            for field in info.fields:
                paths.add(join(path, field.encode_name))
                visit(field.type, join(path, field.encode_name), seen)
        elif isinstance(info, mi.UnionType):
            for member in info.types:
                visit(member, path, seen)
        elif isinstance(info, (mi.ListType, mi.VarTupleType, mi.SetType, mi.FrozenSetType)):
            visit(info.item_type, path if path.endswith("[]") else path + "[]", seen)
        elif isinstance(info, mi.TupleType):
            for item in info.item_types:
                visit(item, path if path.endswith("[]") else path + "[]", seen)
        elif isinstance(info, mi.DictType):
            visit(info.value_type, path, seen)
        elif isinstance(info, mi.Metadata):
            visit(info.type, path, seen)

    visit(mi.type_info(root), "", frozenset())
    return paths, unions


# ---- the reference ----------------------------------------------------------------------------

def cells(line):
    return [cell.strip() for cell in line.strip().strip("|").split("|")]


def without_parentheses(text):
    out, depth = [], 0
    for char in text:
        depth += char == "("
        if depth == 0:
            out.append(char)
        depth -= char == ")" and depth > 0
    return "".join(out)


def documented(text):
    """(rows, variant_tables): every (line number, path) the field tables name, resolved against
    their heading's prefix; and every variant table as (line number, prefix, {tag: fields})."""
    rows: list[tuple[int, str]] = []
    variant_tables: list[tuple[int, str, dict[str, frozenset[str]]]] = []
    prefix, table, group, variants, common = None, None, "", None, frozenset()
    lines = text.splitlines()

    def finish_variants():
        if variants is not None:
            variant_tables.append((variants[0], prefix, {tag: fields | common for tag, fields in variants[1].items()}))

    in_code = False
    for number, line in enumerate(lines, 1):
        if line.startswith("```"):
            in_code = not in_code
            continue
        if in_code:
            continue
        if line.startswith("#"):
            finish_variants()
            table, variants, common = None, None, frozenset()
            spans = CODE.findall(line)
            if line.lstrip("#").strip() == "Top level":
                prefix = ""
            elif spans and PATH.match(spans[0]):
                prefix = spans[0]
            else:
                prefix = None
            continue
        if not line.startswith("|"):
            if table is not None:
                finish_variants()
                table, variants, common = None, None, frozenset()
            continue
        row = cells(line)
        if table is None:  # the header row
            table = {"field": "field", "`type`": "variant"}.get(row[0], "other")
            group = ""
            if table == "variant":
                variants = (number, {})
            if table != "other":
                assert prefix is not None, f"scenarios.md:{number}: a field table under a heading that names no field"
            continue
        if set(row[0]) <= set("-: "):  # the separator row
            continue
        if table == "field":
            bold = re.fullmatch(r"\*\*`([^`]+)\.`\*\*", row[0])
            if bold:
                group = bold[1] + "."
                rows.append((number, prefix + "." + bold[1] if prefix else bold[1]))
                continue
            names = CODE.findall(row[0])
            if not names:
                continue
            parent = names[0].rpartition(".")[0]
            for k, name in enumerate(names):
                relative = group + (name if k == 0 or not parent else f"{parent}.{name}")
                assert PATH.match(relative), f"scenarios.md:{number}: `{name}` is not a field path"
                rows.append((number, f"{prefix}.{relative}" if prefix else relative))
        elif table == "variant":
            fields = frozenset(CODE.findall(without_parentheses(row[1])))
            if row[0] == EVERY_TYPE:
                common = common | fields
            else:
                tags = CODE.findall(row[0])
                assert len(tags) == 1, f"scenarios.md:{number}: a variant row names one tag"
                variants[1][tags[0]] = fields
    finish_variants()
    return rows, variant_tables


def parents(path):
    """The fields `path` lies in: `wind.gusts[].shape` lies in `wind` and `wind.gusts`."""
    parts = path.split(".")
    return {".".join(parts[:k]).removesuffix("[]") for k in range(1, len(parts))}


def resolve(text=None):
    """(struct paths, documented paths with their line numbers, variant mismatches) for the
    reference, or for `text` in its place."""
    paths, unions = struct_fields()
    rows, variant_tables = documented(REFERENCE.read_text() if text is None else text)
    doc: dict[str, int] = {}
    for number, path in rows:
        doc.setdefault(path, number)
    mismatches = []
    for number, prefix, table in variant_tables:
        matched = [path for path, (_, variants) in unions.items()
                   if set(variants) == set(table) and (path == prefix or path.startswith(prefix + "."))]
        if not matched:
            mismatches.append(f"scenarios.md:{number}: no tagged union under `{prefix}` has the variants {sorted(table)}")
        for path in matched:
            tag_field, variants = unions[path]
            doc.setdefault(f"{path}.{tag_field}", number)
            for tag, fields in table.items():
                if fields != variants[tag]:
                    mismatches.append(f"scenarios.md:{number}: `{tag}` documents {sorted(fields)}; "
                                      f"{path} has {sorted(variants[tag])}")
                for field in fields:
                    doc.setdefault(f"{path}.{field}", number)
    return paths, doc, mismatches


def test_the_walk_sees_nested_tagged_and_listed_fields():
    """The walk reaches through Optional, unions, tagged unions, lists and tuples."""
    paths, unions = struct_fields()
    for path in ("rates.physics_hz", "controller.adaptation.bound", "trajectory.type", "trajectory.radius_m",
                 "trajectory.attitude.amplitude_deg", "wind.gusts[].velocity_mps", "estimation.translation.type",
                 "disturbances.payload_force[].window", "disturbances.quadrotor_moment[].expr", "delay.steps"):
        assert path in paths, path
    assert set(unions["trajectory"][1]) == {"hover", "min_jerk", "circle", "lissajous"}
    assert set(unions["disturbances.payload_force[]"][1]) == {"constant", "sine", "noise", "expression"}


def test_every_field_is_documented():
    paths, doc, _ = resolve()
    documented_paths = set(doc) | {parent for path in doc for parent in parents(path)}
    missing = sorted(paths - documented_paths)
    assert not missing, f"fields without a row in {REFERENCE.relative_to(REPO)}: {missing}"


def test_every_documented_field_exists():
    paths, doc, _ = resolve()
    stale = sorted(f"scenarios.md:{number}: {path}" for path, number in doc.items()
                   if path not in paths or not parents(path) <= paths)
    assert not stale, f"rows that name no field of the structs: {stale}"


def test_variant_tables_match_the_tagged_unions():
    _, _, mismatches = resolve()
    assert not mismatches, mismatches


@pytest.mark.parametrize("mutation", ["drop a row", "add a row", "drop a variant field"])
def test_a_wrong_reference_fails(mutation):
    """The checks can fail: a reference with a row dropped, a stale row added, or a variant field
    dropped is caught."""
    text = REFERENCE.read_text()
    if mutation == "drop a row":
        mutated = re.sub(r"^\| `solver_iterations` \|.*\n", "", text, count=1, flags=re.M)
    elif mutation == "add a row":
        mutated = text.replace("| `solver` |", "| `no_such_field` | int | `0` | | |\n| `solver` |", 1)
    else:
        mutated = text.replace("`radius_m`* (> 0 m), ", "", 1)
    assert mutated != text
    paths, doc, mismatches = resolve(mutated)
    documented_paths = set(doc) | {parent for path in doc for parent in parents(path)}
    if mutation == "drop a row":
        assert "plant.solver_iterations" in paths - documented_paths
    elif mutation == "add a row":
        assert "plant.no_such_field" in set(doc) - paths
    else:
        assert [m for m in mismatches if "`circle` documents" in m and "radius_m" in m]
