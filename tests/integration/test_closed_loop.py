"""Closed-loop behaviour of the existing geometric control on the full PyBullet plant."""

import hashlib

import numpy as np
import pytest

from sandbox.api import simulate
from sandbox.run.metrics import attitude_error_deg, position_error_m
from tests.support.paths import SCENARIOS


def test_hover_matched_model_stays_on_the_set_point():
    result, runner = simulate(SCENARIOS / "hover.yaml", duration=10.0)
    ch = runner.log.channels()
    assert result.status.value == "completed" and result.t_end == pytest.approx(10.0)
    assert position_error_m(ch).max() < 0.01  # 1 cm
    assert attitude_error_deg(ch).max() < 1.0  # 1 degree
    assert np.abs(ch["stretch"]).max() * 1e3 <= 0.05  # mm


def test_circle_tracking_and_taut_cables():
    result, runner = simulate(SCENARIOS / "circle.yaml", duration=20.0)
    ch = runner.log.channels()
    assert result.status.value == "completed"
    # Bound: 3 cm RMS is 3 % of the 1 m radius. The payload accelerates at r w^2 = 0.39 m/s^2 and the
    # cable and attitude loops below the first level add lag; a controller that tracks the circle
    # at all (rather than cutting it or lagging by a quarter period, ~1.4 m) is far inside this.
    assert result.metrics["pos_rms_m"] < 0.03
    assert ch["tension"].min() > 0.0  # a rod in compression is not a cable


def _sha(path):
    return hashlib.sha256(path.read_bytes()).hexdigest()


def test_same_scenario_and_seed_give_identical_logs(tmp_path):
    for name in ("a", "b"):
        simulate(SCENARIOS / "circle.yaml", duration=2.0, out=tmp_path / name)
    simulate(SCENARIOS / "circle.yaml", duration=2.0, seed=99, out=tmp_path / "other_seed")
    assert _sha(tmp_path / "a" / "log.npz") == _sha(tmp_path / "b" / "log.npz")
    # The noise gusts depend on the seed, so a different seed must change the log (the hash test can fail).
    assert _sha(tmp_path / "a" / "log.npz") != _sha(tmp_path / "other_seed" / "log.npz")


@pytest.mark.parametrize("overrides", [{"plant.type": "analytic"}, {"cables.model": "slack"},
                                       {"cables.max_tension_N": 4.0}], ids=["analytic", "slack", "breaking"])
def test_other_plants_and_cables_are_deterministic_too(tmp_path, overrides):
    """The analytic plant, slack cables (the length bound is switched per physics step) and cables
    that break (circle at 4 N breaks all three at 1.40-1.41 s) also give bit-identical logs."""
    for name in ("a", "b"):
        simulate(SCENARIOS / "circle.yaml", duration=1.6, out=tmp_path / name, overrides=overrides)
    assert _sha(tmp_path / "a" / "log.npz") == _sha(tmp_path / "b" / "log.npz")


def test_unstable_scenario_diverges_with_a_reason_and_keeps_its_log(tmp_path):
    # Lee 2010's attitude gains (kR 8.81 N m, kOmega 2.54 N m s on this vehicle, i.e. 8.81 / J and
    # 2.54 / J per axis) are too slow for the cable loop above them, and the loop diverges within
    # the 10 s. The run must stop as diverged, say why, and keep what it logged.
    # The cable level's saturated correction (controller.cable.max_correction, default 5 rad/s^2)
    # rescues this loop, so it is switched off here to keep the unstable case.
    J = np.array([0.0820, 0.0845, 0.1377])
    result, runner = simulate(SCENARIOS / "circle.yaml", duration=10.0, out=tmp_path,
                              overrides={"controller.attitude.kR": (8.81 / J).tolist(),
                                         "controller.attitude.kOmega": (2.54 / J).tolist(),
                                         "controller.cable.max_correction": 0.0})
    assert result.status.value == "diverged"
    assert result.reason and result.t_end < 10.0
    import json

    from sandbox.run.log import read_log

    metrics = json.loads((tmp_path / "metrics.json").read_text())
    assert metrics["status"] == "diverged" and metrics["reason"] == result.reason
    channels, meta = read_log(tmp_path / "log.npz")
    assert meta["status"] == "diverged"
    assert len(channels["t"]) == result.steps + 1  # every step up to and including the diverged one


def test_two_quadrotors_hold_a_hover():
    """n = 2 is allowed: the least-squares allocation still holds position; the rotation about the
    line through the two attachment points is left to the payload's pendulum stability."""
    result, runner = simulate(SCENARIOS / "hover.yaml", duration=5.0, overrides={"quadrotors.count": 2})
    ch = runner.log.channels()
    assert result.status.value == "completed"
    assert position_error_m(ch).max() < 0.01
    assert ch["tension"].min() > 0.0


def test_log_window_keeps_the_newest_rows_with_bounded_memory():
    """An open-ended run (the web app) keeps only a window of the log; the window is the newest rows."""
    from sandbox.api import make_runner

    full = make_runner(SCENARIOS / "hover.yaml", duration=3.0)
    windowed = make_runner(SCENARIOS / "hover.yaml", duration=3.0, log_keep_s=0.5)
    for runner in (full, windowed):
        runner.run()
        runner.a.plant.close()
    keep = 250  # 0.5 s at 500 Hz
    size = windowed.log.size
    assert keep <= size <= 2 * keep
    assert windowed.log.dropped + size == full.log.size == 1500
    assert windowed.log.capacity <= 2 * keep + windowed.log.chunk  # memory is bounded
    np.testing.assert_array_equal(windowed.log.channel("t"), full.log.channel("t")[-size:])
    np.testing.assert_array_equal(windowed.log.channel("x0"), full.log.channel("x0")[-size:])


def test_payload_turned_over_counts_as_diverged():
    """Group C's 10 N m moment rolls the baseline's payload over on the payload-only plant (its
    restoring moment is at most J0' kR0 = 2.5 N m): that run must not report "completed"."""
    result, _ = simulate(SCENARIOS / "paper_group_c.yaml", controller="baseline", overrides={"plant.type": "payload_only"})
    assert result.status.value == "diverged"
    assert "attitude error" in result.reason and result.t_end > 5.0  # the moment starts at t = 5 s
