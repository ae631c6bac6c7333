"""A controller of your own (docs/guides/your-controller.md): the example flies hover, a scenario names it
by entry-point name or import path, its settings are validated, and nothing a scenario names is
imported unless a package or the running script declared it."""

from __future__ import annotations

import functools
import subprocess
import sys

import numpy as np
import pytest

from sandbox.api import make_runner, simulate
from sandbox.config.load import load_scenario
from sandbox.control.registry import controller_names, register_controller
from sandbox.core.errors import ConfigError
from sandbox.examples.team_pd import TeamPDController
from tests.support.paths import REPO

HOVER = "scenarios/hover.yaml"
PATH = "sandbox.examples.team_pd:TeamPDController"
G = 9.81


@functools.cache  # kp 16 is flown by two tests: the same 10 s run, deterministic, flown once
def _sag(kp: float, name: str = "team_pd") -> tuple[float, object]:
    result, runner = simulate(HOVER, controller=name, duration=10.0, overrides={"controller.settings": {"kp": kp}})
    assert result.status.value == "completed", result.reason
    ch = runner.log.channels()
    return float(np.mean((ch["x0"] - ch["x0_ref"])[-500:, 2])), result  # the last second's vertical error


def test_the_example_holds_hover_with_the_pd_sag_of_the_unmodelled_rod_weight():
    """A PD law's steady error is the unmodelled force over its stiffness. The example's model
    leaves out each rod's 0.01 kg, so each quadrotor sags by m_rod g / (kp (m_i + m0/n))."""
    sag8, result = _sag(8.0)
    sag16, _ = _sag(16.0)
    m_i, m0, n, m_rod = 0.755, 1.0, 3, 0.01
    expected = -m_rod * G / (8.0 * (m_i + m0 / n))
    assert sag8 == pytest.approx(expected, rel=0.2)  # -11.3 mm expected, -12.4 mm measured
    assert sag16 / sag8 == pytest.approx(0.5, abs=0.05)  # twice the stiffness, half the sag
    assert result.metrics["tilt_max_deg"] < 15.0
    assert result.metrics["tension_min_N"] > 0.5 * m0 * G / n / np.cos(np.deg2rad(30))  # cables stay taut


def test_the_import_path_and_the_entry_point_name_run_the_same_bits():
    by_name = simulate(HOVER, controller="team_pd", duration=1.0)[1].log.channels()
    by_path = simulate(HOVER, controller=PATH, duration=1.0)[1].log.channels()
    assert by_name.keys() == by_path.keys()
    for channel in by_name:
        np.testing.assert_array_equal(by_name[channel], by_path[channel], err_msg=channel)


def test_the_web_app_lists_it_with_its_tunables():
    from web.settings import check_controller, knobs_for

    assert "team_pd" in controller_names() and check_controller("team_pd") == "team_pd"
    runner = make_runner(HOVER, controller="team_pd")
    try:
        knobs = knobs_for([runner])
        assert {"tunable:kp", "tunable:kd"} <= set(knobs)
        assert runner.apply_event("tunable", "kp", 12.0) == 12.0 and runner.a.controller.tunables.get("kp") == 12.0
        with pytest.raises(ValueError, match="kp: 100 is out of range; allowed: \\[0.5, 50\\]"):
            runner.apply_event("tunable", "kp", 100.0)
    finally:
        runner.a.plant.close()


@pytest.mark.parametrize("settings, field, text", [
    ({"kp": -1}, "controller.settings.kp", "> 0"),
    ({"kq": 1}, "controller.settings.kq", "allowed: payload_mass_kg, kp, kd, kR, kOmega"),
])
def test_its_settings_are_validated_naming_the_field(settings, field, text):
    with pytest.raises(ConfigError) as exc:
        load_scenario(REPO / HOVER, {"controller.name": "team_pd", "controller.settings": settings})
    assert exc.value.field == field and text in exc.value.message


def test_a_builtin_refuses_settings_meant_for_your_own():
    with pytest.raises(ConfigError, match="controller.settings: 'baseline' takes its settings"):
        load_scenario(REPO / HOVER, {"controller.settings": {"kp": 3}})


def test_a_scenario_cannot_import_a_module_nobody_declared(tmp_path):
    """The module would write a file when imported; the run is refused (exit 2) and the file is absent."""
    (tmp_path / "evil_controller.py").write_text(f"open({str(tmp_path / 'ran')!r}, 'w').write('x')\nclass C: pass\n")
    scenario = tmp_path / "s.yaml"
    scenario.write_text("controller: {name: 'evil_controller:C'}\n")
    env = {"PYTHONPATH": str(tmp_path), "PATH": "/usr/bin:/bin"}
    proc = subprocess.run([sys.executable, "-m", "sandbox.cli", "run", str(scenario), "--duration", "0.1",
                           "--out", str(tmp_path / "out")], cwd=tmp_path, env=env, capture_output=True, text=True)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: controller.name: unknown controller 'evil_controller:C'")
    assert "'team_pd'" in lines[0]
    assert not (tmp_path / "ran").exists()


def test_a_script_registers_its_own_class_by_import_path():
    class Stiffer(TeamPDController):
        """The example with twice the position gain by default."""

        def __init__(self, settings, model, control_dt):
            super().__init__(settings, model, control_dt)
            self.gains["kp"] *= 2.0

    path = register_controller(Stiffer)
    assert path.endswith(":test_a_script_registers_its_own_class_by_import_path.<locals>.Stiffer")
    sag, _ = _sag(8.0, name=path)
    assert sag == pytest.approx(_sag(16.0)[0], rel=1e-6)  # kp 8 doubled is kp 16


# --------------------------------------------------------------------------- --controller-file
HOLD = '''
from sandbox.examples.team_pd import TeamPDController


class HoldPID(TeamPDController):
    """The example under another name, from a file that no package declares."""


class NotAController:
    pass
'''


def _sandbox(*args: str, cwd=REPO) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "sandbox.cli", *args], cwd=cwd, capture_output=True, text=True,
                          timeout=300)


def test_a_controller_file_runs_without_packaging_and_flies_as_its_class_does(tmp_path):
    """`--controller-file hold.py:HoldPID` runs the class of a file nothing declared; it flies the same
    log as the packaged example it derives from (same settings, same seed), bit for bit."""
    (tmp_path / "hold.py").write_text(HOLD)
    mine = _sandbox("run", HOVER, "--controller-file", f"{tmp_path / 'hold.py'}:HoldPID", "--duration", "0.5",
                    "--out", str(tmp_path / "mine"))
    assert mine.returncode == 0, mine.stderr
    packaged = _sandbox("run", HOVER, "--controller", "team_pd", "--duration", "0.5", "--out", str(tmp_path / "pkg"))
    assert packaged.returncode == 0, packaged.stderr
    with np.load(tmp_path / "mine" / "log.npz") as a, np.load(tmp_path / "pkg" / "log.npz") as b:
        assert np.array_equal(a["x0"], b["x0"]) and np.array_equal(a["thrust_cmd"], b["thrust_cmd"])
    assert '"controller": "HoldPID"' in (tmp_path / "mine" / "metrics.json").read_text()


@pytest.mark.parametrize("spec,words", [
    ("hold.py", "expected PATH.py:ClassName, got 'hold.py'"),
    ("nothere.py:HoldPID", "file not found: nothere.py"),
    ("hold.txt:HoldPID", "expected a Python file (.py)"),
    ("hold.py:Missing", "no class 'Missing' in hold.py; classes defined there: HoldPID, NotAController"),
    ("hold.py:NotAController", "NotAController needs a `Settings` msgspec.Struct class attribute"),
    ("broken.py:X", "importing broken.py failed: ZeroDivisionError: division by zero"),
    ("hold.py:baseline", "'baseline' is a built-in controller's name"),
])
def test_a_bad_controller_file_gives_one_line(tmp_path, spec, words):
    (tmp_path / "hold.py").write_text(HOLD)
    (tmp_path / "hold.txt").write_text(HOLD)
    (tmp_path / "broken.py").write_text("x = 1 / 0\n")
    result = _sandbox("run", str(REPO / HOVER), "--controller-file", spec, "--duration", "0.1",
                      "--out", str(tmp_path / "out"), cwd=tmp_path)
    assert result.returncode == 2 and "Traceback" not in result.stderr, result.stderr
    assert result.stderr.startswith("error: --controller-file: ") and words in result.stderr, result.stderr
    assert len(result.stderr.splitlines()) == 1 and not (tmp_path / "out").exists()


def test_a_scenario_cannot_name_a_file_controller_by_itself(tmp_path):
    """Without the flag the class name is unknown: only the command line imports a file."""
    (tmp_path / "hold.py").write_text(HOLD)
    result = _sandbox("run", HOVER, "--controller", "HoldPID", "--duration", "0.1", "--out", str(tmp_path / "o"))
    assert result.returncode == 2 and "unknown controller 'HoldPID'" in result.stderr, result.stderr


def test_compare_and_serve_list_a_controller_file(tmp_path):
    from sandbox.control.user_file import load_controller_file

    (tmp_path / "hold_web.py").write_text(HOLD)
    name = load_controller_file(f"{tmp_path / 'hold_web.py'}:HoldPID")
    assert name == "HoldPID" and "HoldPID" in controller_names()  # what the web's Controller menu lists
    result = _sandbox("compare", HOVER, "--controller-file", f"{tmp_path / 'hold_web.py'}:HoldPID",
                      "--set", "duration_s=0.2", "--out", str(tmp_path / "cmp"))
    assert result.returncode == 0, result.stderr
    assert sorted(p.name for p in (tmp_path / "cmp").iterdir() if p.is_dir()) == ["HoldPID", "adaptive_neuro", "baseline"]
