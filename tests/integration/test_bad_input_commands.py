"""Bad scenario files through every command that takes one: run, compare, serve, sweep, crosscheck.

Two holes, each closed in `load_scenario` so that every command inherits the fix:
- an override (--duration, --seed, --set, --controller, --plant, a sweep's duration_s or axis, the
  plant.type crosscheck sets itself) must not hide a malformed field of the file: the file is
  validated as written first;
- an empty file, or one holding only comments, is refused (`{}` is the way to run the defaults).

Each case runs `python -m sandbox.cli ...` in a subprocess from a temporary folder, as a user would,
and expects exit code 2, one line on stderr naming the field, no traceback, and no output folder.
A `serve` that wrongly accepts its file would serve until the timeout: that is a failure too.
"""

from __future__ import annotations

import os
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest
from tests.support.paths import REPO

TIMEOUT_S = 60
SERVE_TIMEOUT_S = 20  # a refused `serve` exits in ~2 s; an accepted one serves until killed


@dataclass(frozen=True)
class Case:
    id: str
    command: str  # run | compare | serve | crosscheck | sweep
    yaml: str  # the scenario file as written
    args: tuple[str, ...]  # the override that would hide the malformed field
    field: str  # the line must start with "error: <field>: "
    contains: tuple[str, ...] = ()


NOT_A_NUMBER = "duration_s: not-a-number\n"
HIDDEN = [
    Case("run --duration", "run", NOT_A_NUMBER, ("--duration", "0.1"), "duration_s", ("expected float, got str",)),
    Case("run --seed", "run", "seed: minus-one\n", ("--seed", "1"), "seed", ("expected int, got str",)),
    Case("run --set", "run", "payload: {mass_kg: heavy}\n", ("--set", "payload.mass_kg=2"), "payload.mass_kg",
         ("expected float, got str",)),
    Case("run --controller", "run", "controller: {name: foo}\n", ("--controller", "baseline"), "controller.name",
         ("'foo'", "allowed:", "'baseline'", "'adaptive_neuro'")),
    Case("compare --plant", "compare", "plant: {type: rocket}\n", ("--plant", "payload_only"), "plant.type",
         ("'rocket'", "allowed:", "'pybullet'", "'payload_only'", "'analytic'")),
    Case("compare --set", "compare", NOT_A_NUMBER, ("--set", "duration_s=0.1"), "duration_s",
         ("expected float, got str",)),
    Case("compare --controllers", "compare", "controller: {name: foo}\n", ("--controllers", "baseline"),
         "controller.name", ("'foo'", "allowed:")),
    Case("serve --duration", "serve", NOT_A_NUMBER, ("--duration", "1"), "duration_s", ("expected float, got str",)),
    Case("serve --controller", "serve", "controller: {name: foo}\n", ("--controller", "baseline"), "controller.name",
         ("'foo'", "allowed:")),
    Case("serve --plant", "serve", "plant: {type: rocket}\n", ("--plant", "analytic"), "plant.type",
         ("'rocket'", "allowed:")),
    Case("serve --set", "serve", "payload: {mass_kg: heavy}\n", ("--set", "payload.mass_kg=2"), "payload.mass_kg",
         ("expected float, got str",)),
    # crosscheck sets plant.type itself (pybullet, then analytic): that must not hide the file's.
    Case("crosscheck own plant.type", "crosscheck", "plant: {type: rocket}\n", (), "plant.type", ("'rocket'",)),
    Case("crosscheck --set", "crosscheck", NOT_A_NUMBER, ("--set", "duration_s=0.1"), "duration_s",
         ("expected float, got str",)),
    # sweep: the sweep file's duration_s, and an axis over the malformed field itself.
    Case("sweep duration_s", "sweep", NOT_A_NUMBER, ("duration_s: 0.1",), "duration_s", ("expected float, got str",)),
    Case("sweep axis", "sweep", "payload: {mass_kg: heavy}\n", ("axes: [{field: payload.mass_kg, values: [1, 2]}]",),
         "payload.mass_kg", ("expected float, got str",)),
]
EMPTY = {"empty": "", "only-comments": "# a scenario\n\n   # nothing else yet\n", "document-marker": "---\n"}
COMMANDS = ["run", "compare", "serve", "crosscheck", "sweep"]


def cli(tmp_path: Path, command: str, scenario: Path, args: tuple[str, ...] = ()) -> subprocess.CompletedProcess:
    """The command as a user types it, from a folder that is not the repository."""
    out = tmp_path / "out"
    if command == "sweep":  # args are lines of the sweep file; the base is the scenario under test
        lines = [f"base: {scenario}", *args]
        if not any(line.startswith("axes:") for line in lines):
            lines.append("axes: [{field: seed, values: [0, 1]}]")
        if not any(line.startswith("duration_s:") for line in lines):
            lines.append("duration_s: 0.1")  # short runs, should the base wrongly be accepted
        sweep = tmp_path / "sweep.yaml"
        sweep.write_text("\n".join(lines) + "\n")
        argv = ["sweep", str(sweep), "--out", str(out), "--workers", "1"]
    else:
        argv = [command, str(scenario), *args]
        argv += ["--port", "0"] if command == "serve" else ["--out", str(out)]
        if command == "crosscheck":
            argv += ["--open-loop", "0.1", "--duration", "0.1"]
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    timeout = SERVE_TIMEOUT_S if command == "serve" else TIMEOUT_S
    try:
        return subprocess.run([sys.executable, "-m", "sandbox.cli", *argv], cwd=tmp_path, env=env,
                              capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        pytest.fail(f"sandbox {command} accepted the file and kept running for {timeout} s")


def single_error_line(result: subprocess.CompletedProcess) -> str:
    assert "Traceback" not in result.stderr, result.stderr
    assert result.returncode == 2, (result.returncode, result.stdout, result.stderr)
    lines = result.stderr.splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith("error: "), lines[0]
    return lines[0]


@pytest.mark.parametrize("case", HIDDEN, ids=[c.id for c in HIDDEN])
def test_an_override_does_not_hide_a_malformed_field(case: Case, tmp_path: Path):
    scenario = tmp_path / "bad.yaml"
    scenario.write_text(case.yaml)
    line = single_error_line(cli(tmp_path, case.command, scenario, case.args))
    assert line.startswith(f"error: {case.field}: "), line
    for text in case.contains:
        assert text in line, f"{text!r} missing from: {line}"
    assert not (tmp_path / "out").exists(), "a refused scenario must not write anything"


@pytest.mark.parametrize("text", EMPTY.values(), ids=EMPTY.keys())
@pytest.mark.parametrize("command", COMMANDS)
def test_an_empty_scenario_file_is_refused(command: str, text: str, tmp_path: Path):
    scenario = tmp_path / "empty.yaml"
    scenario.write_text(text)
    line = single_error_line(cli(tmp_path, command, scenario))
    assert line.startswith("error: scenario: "), line
    assert str(scenario) in line and "empty or holds only comments" in line, line
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("text", EMPTY.values(), ids=EMPTY.keys())
def test_an_empty_sweep_file_is_refused(text: str, tmp_path: Path):
    sweep = tmp_path / "sweep.yaml"
    sweep.write_text(text)
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    result = subprocess.run([sys.executable, "-m", "sandbox.cli", "sweep", str(sweep), "--out", str(tmp_path / "out")],
                            cwd=tmp_path, env=env, capture_output=True, text=True, timeout=TIMEOUT_S)
    line = single_error_line(result)
    assert line.startswith("error: sweep: ") and str(sweep) in line and "empty or holds only comments" in line, line
    assert not (tmp_path / "out").exists()


def test_compare_checks_every_controller_before_running_any(tmp_path: Path):
    """`--controllers baseline,foo` fails on foo before it flies baseline."""
    scenario = tmp_path / "ok.yaml"
    scenario.write_text("duration_s: 0.1\n")
    line = single_error_line(cli(tmp_path, "compare", scenario, ("--controllers", "baseline,foo")))
    assert line.startswith("error: --controllers: ") and "'foo'" in line and "baseline, adaptive_neuro" in line, line
    assert not (tmp_path / "out").exists(), "baseline must not have run"


def test_an_explicit_empty_mapping_still_runs_the_defaults(tmp_path: Path):
    """`{}` says "all defaults" on purpose; only a file with nothing in it is refused."""
    scenario = tmp_path / "defaults.yaml"
    scenario.write_text("{}\n")
    result = cli(tmp_path, "run", scenario, ("--duration", "0.02"))
    assert result.returncode == 0, result.stderr
    assert (tmp_path / "out" / "metrics.json").is_file()


# argparse's own errors (a bad choice, a missing or malformed argument): one line too, exit 2.
FLAG_ERRORS = {
    "bad --plant choice": (["compare", "s.yaml", "--out", "o", "--plant", "rocket"],
                           "argument --plant: invalid choice: 'rocket'"),
    "missing scenario": (["run"], "run: give a scenario file, or --replay-events SAVED_DIR"),
    "--duration not a number": (["run", "s.yaml", "--duration", "abc"], "argument --duration: invalid float value"),
    "no command": ([], "the following arguments are required: command"),
}


@pytest.mark.parametrize("argv, text", FLAG_ERRORS.values(), ids=FLAG_ERRORS.keys())
def test_a_malformed_command_line_gives_one_line(argv: list[str], text: str, tmp_path: Path):
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    result = subprocess.run([sys.executable, "-m", "sandbox.cli", *argv], cwd=tmp_path, env=env,
                            capture_output=True, text=True, timeout=TIMEOUT_S)
    line = single_error_line(result)
    assert text in line and "--help" in line, line


def _subcommands():
    from sandbox.cli import build_parser

    parser = build_parser()
    (sub,) = [a for a in parser._actions if a.dest == "command"]  # argparse keeps subparsers only there
    return parser, sub.choices


def test_every_positional_argument_has_help():
    _, commands = _subcommands()
    for name, parser in commands.items():
        for action in parser._actions:
            if not action.option_strings:
                assert action.help, f"sandbox {name}: positional '{action.dest}' has no help"


def test_the_controller_options_list_every_controller():
    from sandbox.control.registry import controller_names

    _, commands = _subcommands()
    options = [(name, a) for name, p in commands.items() for a in p._actions
               if {"--controller", "--controllers"} & set(a.option_strings)]
    assert {name for name, _ in options} == {"run", "compare", "serve"}
    for name, action in options:
        for controller in controller_names():
            assert controller in action.help, f"sandbox {name} {action.option_strings[0]}: {action.help}"
