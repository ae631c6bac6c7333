"""The PyBullet plant against the analytic plant (Lee 2018's equations), through `sandbox crosscheck`.

The bounds: open loop from equilibrium for 1 s, payload position within 5 mm and
attitude within 0.5 deg; closed loop on group A for 20 s, RMS position within 1 cm and attitude
within 1 deg. The open-loop excitation must move the payload by centimetres and degrees, or
agreeing to millimetres would say nothing.
"""

import json

import pytest

from sandbox.cli import main
from sandbox.report.crosscheck import open_loop
from tests.support.paths import REPO

GROUP_A = str(REPO / "scenarios" / "paper_group_a.yaml")


def test_crosscheck_group_a_meets_the_bounds(tmp_path, capsys):
    figures_path = tmp_path / "crosscheck.json"
    code = main(["crosscheck", GROUP_A, "--json", str(figures_path), "--out", str(tmp_path)])
    assert code == 0
    figures = json.loads(figures_path.read_text())
    o, c = figures["open_loop"], figures["closed_loop"]
    assert o["duration_s"] == 1.0
    assert o["payload_travel_max_m"] > 0.01 and o["payload_turn_max_deg"] > 2.0
    assert o["pos_diff_max_m"] <= 5e-3
    assert o["att_diff_max_deg"] <= 0.5
    assert c["duration_s"] == pytest.approx(20.0, abs=0.01)
    assert all(run["status"] == "completed" for run in c["runs"].values())
    assert c["pos_diff_rms_m"] <= 0.01
    assert c["att_diff_rms_deg"] <= 1.0
    assert (tmp_path / "crosscheck.png").stat().st_size > 10_000
    printed = capsys.readouterr().out
    assert "open loop" in printed and "closed loop" in printed


def test_plants_that_differ_are_caught(monkeypatch):
    """The check can fail: a 10 % heavier payload on the analytic side only (the PyBullet plant
    keeps the scenario's) separates the plants by more than the open-loop bound."""
    figures, _ = open_loop(GROUP_A, 1.0)
    assert figures["pos_diff_max_m"] < 1e-3
    import sandbox.report.crosscheck as cc

    original = cc.assemble

    def heavier_analytic(s):
        a = original(s)
        if s.plant.type == "analytic":
            a.plant.set_payload_mass(1.1 * s.payload.mass_kg)
        return a

    monkeypatch.setattr(cc, "assemble", heavier_analytic)
    figures, _ = open_loop(GROUP_A, 1.0)
    assert figures["pos_diff_max_m"] > 5e-3


@pytest.mark.parametrize("flag", ["--open-loop", "--duration"])
def test_non_positive_durations_are_refused_with_one_line(flag, tmp_path, capsys):
    assert main(["crosscheck", GROUP_A, flag, "0", "--out", str(tmp_path / "cc")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f"error: {flag}: must be > 0 s; got 0.0"]
    assert not (tmp_path / "cc").exists()
