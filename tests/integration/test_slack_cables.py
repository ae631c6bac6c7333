"""Slack and breaking cables on the PyBullet plant (cables.model, cables.max_tension_N, cables.on_break)."""

import json

import numpy as np
import pybullet as pb
import pytest

from sandbox.api import make_runner
from sandbox.run.assembly import assemble
from sandbox.config.load import load_scenario
from sandbox.run.log import read_log
from sandbox.run.metrics import slack_metrics
from tests.support.plant import hold_rest_wrench
from tests.support.paths import SCENARIOS

G = 9.81


def slack_plant():
    """Three slack cables hanging straight down (cable angle 0), at rest."""
    s = load_scenario({"cables": {"model": "slack"}, "controller": {"allocation": {"cable_angle_deg": 0.0}}})
    return s, assemble(s).plant


def test_thrown_payload_flies_on_slack_cables_and_snaps_taut_without_stretching():
    """Vertical cables; the quadrotors hold their own weight (and their halves of the cables) while
    the payload is thrown up at 1 m/s. The cables go slack at once; the payload flies for
    2 v / g = 0.204 s and comes back at 1 m/s, when the cables snap taut."""
    s, plant = slack_plant()
    n, c = plant.n, plant.client
    state = plant.read_state()
    hover = (plant.spec.quad.mass + 0.5 * plant.spec.rod_mass) * G
    plant.hold(np.full(n, hover), np.zeros((n, 3)))
    v_up = 1.0
    # A consistent throw: the payload and its halves of the cables go up, the quadrotor halves stay
    # (joint rate -v_up shortens each cable at v_up).
    for body in (plant.payload, *plant.rods):
        pb.resetBaseVelocity(body, [0.0, 0.0, v_up], [0.0, 0.0, 0.0], physicsClientId=c)
    for body in plant.rods:
        pb.resetJointState(body, 0, 0.0, -v_up, physicsClientId=c)
    flight = 2.0 * v_up / G
    substeps = plant.spec.physics_hz // s.rates.control_hz
    t, taut = [0.0], [list(plant.taut)]  # the log's first row: taut, before the throw acts
    slack_tension, stretch, snapped = 0.0, -np.inf, None
    # Every physics step is read, so the largest stretch is seen, not only those at control steps.
    for k in range(int((flight + 0.05) / plant.dt)):
        plant.step(1)
        state = plant.read_state()
        stretch = max(stretch, float(state.stretch.max()))
        if np.all(state.stretch < -1e-3):  # well slack: more than 1 mm short
            slack_tension = max(slack_tension, float(np.abs(state.tension).max()))
        if snapped is None and state.stretch.min() > -1e-5:
            snapped = plant.t
        if (k + 1) % substeps == 0:
            t.append(plant.t)
            taut.append(list(plant.taut))
    plant.close()
    # Snapped taut when the flight says, and not longer than its length by more than 0.1 mm (a
    # rigid-limit overshoot would be v dt = 1 mm at 1 kHz).
    assert snapped == pytest.approx(flight, abs=2e-3)
    assert stretch <= 1e-4, f"max stretch {stretch * 1e3:.4f} mm"
    # While slack, the payload-end force only carries and moves the 5 g payload half of the cable:
    # at most m/2 (g + |a|) with |a| <= g in free flight, 0.1 N (1 % of the payload's weight).
    assert slack_tension < 0.1, f"slack tension {slack_tension:.4f} N"
    assert np.all(np.array(taut[-1]) == 1.0)
    # The flags make one slack event per cable and the flight time of slack time per cable.
    channels = {"t": np.array(t), "taut": np.array(taut), "broken": np.zeros((len(t), n))}
    m = slack_metrics(channels)
    assert m["slack_events"] == n
    np.testing.assert_allclose(m["slack_time_s_per_cable"], flight, atol=2.0 / s.rates.control_hz)


@pytest.mark.parametrize("mass", [1.0, 5.0])
def test_slack_model_static_hang_carries_the_weight_like_the_rod(mass):
    s = load_scenario({"payload": {"mass_kg": mass}, "cables": {"model": "slack"},
                       "controller": {"allocation": {"cable_angle_deg": 0.0}}})
    plant = assemble(s).plant
    state = hold_rest_wrench(plant, 0.5)
    weight = mass * G
    # As for the rod (tests/unit/test_plant.py): the cables carry the payload and half of each 10 g cable.
    assert abs(state.tension.sum() - weight) / weight < 0.01
    assert np.all(np.array(plant.taut) == 1.0)
    assert np.max(np.abs(state.stretch)) < 1e-8  # 0.01 um: held at full length
    plant.close()


def test_slack_metrics_of_a_constructed_log():
    """Cable 0 goes slack twice (2 + 1 steps), cable 1 never, cable 2 breaks (not a slack event)
    and stays broken; at 500 Hz one step is 2 ms."""
    taut = np.array([[1, 1, 1], [0, 1, 1], [0, 1, 0], [1, 1, 0], [0, 1, 0], [1, 1, 0]], dtype=float)
    broken = np.array([[0, 0, 0], [0, 0, 0], [0, 0, 1], [0, 0, 1], [0, 0, 1], [0, 0, 1]], dtype=float)
    channels = {"t": np.arange(6) * 0.002, "taut": taut, "broken": broken, "tension": np.zeros((6, 3))}
    m = slack_metrics(channels)
    assert m["slack_events"] == 2 and m["slack_events_per_cable"] == [2, 0, 0]
    assert m["slack_time_s"] == pytest.approx(0.006)
    np.testing.assert_allclose(m["slack_time_s_per_cable"], [0.006, 0.0, 0.0])
    # A log written before these channels existed: taut and intact throughout.
    old = slack_metrics({"t": channels["t"], "tension": channels["tension"]})
    assert old["slack_events"] == 0 and old["slack_time_s"] == 0.0


@pytest.mark.parametrize("model", ["rod", "slack"])
def test_cable_below_its_hover_tension_breaks_and_the_run_goes_on(model):
    # Hover at 30 deg: each cable carries 3.8 N; cable 2 is rated 2 N, the others 100 N.
    s = load_scenario(SCENARIOS / "hover.yaml", {"duration_s": 1.0, "quadrotors.count": 4,
                                                 "cables.model": model, "cables.max_tension_N": [100, 100, 2.0, 100]})
    runner = make_runner(s)
    result = runner.run()
    plant = runner.a.plant
    (event,) = plant.events
    assert event["cable"] == 2 and event["tension_N"] > 2.0 and event["t_s"] <= 0.002
    assert result.metrics["cable_events"] == plant.events
    ch = runner.log.channels()
    after = ch["t"] > event["t_s"]
    assert np.all(ch["tension"][after, 2] == 0.0)  # it carries nothing from then on
    assert np.all(ch["broken"][after, 2] == 1.0) and np.all(ch["broken"][:, [0, 1, 3]] == 0.0)
    assert np.all(ch["tension"][after][:, [0, 1, 3]] > 0.0)  # the others carry on
    # The run goes on to its end: on_break "continue" neither stops it nor, over this second, does
    # losing one of four cables make it diverge.
    assert result.status.value == "completed" and result.t_end == pytest.approx(1.0), result.reason
    plant.close()


def test_on_break_stop_ends_the_run_and_keeps_the_log(tmp_path):
    s = load_scenario(SCENARIOS / "hover.yaml", {"duration_s": 2.0, "cables.max_tension_N": [100, 2.0, 100],
                                                 "cables.on_break": "stop"})
    runner = make_runner(s)
    runner.run()
    result = runner.save(tmp_path)
    runner.a.plant.close()
    assert result.status.value == "stopped"
    assert result.reason.startswith("t = 0.001 s: cable 1 broke at ")
    assert result.reason.endswith(" N > cables.max_tension_N = 2 N")
    metrics = json.loads((tmp_path / "metrics.json").read_text())
    assert metrics["status"] == "stopped" and metrics["cable_events"][0]["cable"] == 1
    channels, meta = read_log(tmp_path / "log.npz")
    assert meta["status"] == "stopped"
    # The last row is the state after the break: cable 1 broken and carrying nothing.
    assert channels["broken"][-1, 1] == 1.0 and channels["tension"][-1, 1] == 0.0
    assert len(channels["t"]) == result.steps + 1
