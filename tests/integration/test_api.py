"""sandbox.api from a folder that is not the repository, as the README's ten lines of Python use it."""

import json

import pytest

from sandbox.api import simulate
from sandbox.core.errors import ConfigError


@pytest.mark.parametrize("name", ["circle.yaml", "scenarios/circle.yaml"])
def test_simulate_finds_the_shipped_scenarios_from_any_folder(name, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    result, runner = simulate(name, controller="baseline", duration=0.1, out="runs/circle")
    assert result.status.value == "completed"
    assert runner.a.scenario.name == "circle" and runner.a.scenario.controller.name == "baseline"
    assert result.t_end == pytest.approx(0.1) and result.steps == 50  # the duration override, at 500 Hz
    metrics = json.loads((tmp_path / "runs" / "circle" / "metrics.json").read_text())  # relative to the cwd
    assert metrics["status"] == "completed" and metrics["scenario"] == "circle"


def test_a_file_in_the_current_folder_wins_over_a_shipped_one(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "circle.yaml").write_text("name: my_circle\nduration_s: 0.02\n")
    result, runner = simulate("circle.yaml")
    assert runner.a.scenario.name == "my_circle" and result.status.value == "completed"


def test_a_name_found_nowhere_says_where_it_looked(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(ConfigError) as info:
        simulate("no_such_scenario.yaml")
    assert info.value.field == "scenario"
    assert "file not found: no_such_scenario.yaml (looked in the current folder, " in info.value.message
    assert "scenarios" in info.value.message
