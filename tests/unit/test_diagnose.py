"""Why a run ended, in words: the headline names the limit crossed, and the causes are what the
window of the log shows, each with its share."""

from __future__ import annotations

import numpy as np
import pytest

from sandbox.config.load import load_scenario
from sandbox.report.diagnose import explain, headline
from tests.support.paths import SCENARIOS

HOVER = load_scenario(SCENARIOS / "hover.yaml")
K = 100  # rows in the window


def rot_z(deg):
    a = np.radians(deg)
    return np.array([[np.cos(a), -np.sin(a), 0.0], [np.sin(a), np.cos(a), 0.0], [0.0, 0.0, 1.0]])


def window(**over):
    """A quiet window of K rows: no error, nothing saturated, every cable taut, the model's mass."""
    ch = {"t": np.linspace(8.0, 10.0, K), "e_x0": np.zeros((K, 3)), "R0": np.repeat(np.eye(3)[None], K, 0),
          "R0_ref": np.repeat(np.eye(3)[None], K, 0), "command_saturated": np.zeros((K, 3)),
          "taut": np.ones((K, 3)), "allocation_bounded": np.zeros(K), "payload_mass_true": np.ones(K)}
    ch.update(over)
    return ch.get


def test_a_quiet_window_names_nothing():
    why = explain(window(), 10.0, ("position", 2.0, -1), HOVER, [])
    assert why.causes == ()


def test_each_cause_with_its_share():
    sat = np.zeros((K, 3))
    sat[:60, 1] = 1.0  # quadrotor 1 at its limit in 60 % of the rows
    taut = np.ones((K, 3))
    taut[:10, 2] = 0.0  # cable 2 slack in 10 %
    taut[:3, 0] = 0.0  # cable 0 slack in 3 %: below the share worth a line
    rot = np.stack([rot_z(a) for a in np.linspace(2.0, 80.0, K)])
    e_x0 = np.linspace(0.0, 0.5, K)[:, None] * np.array([1.0, 0.0, 0.0])
    why = explain(window(command_saturated=sat, taut=taut, R0=rot, e_x0=e_x0, payload_mass_true=np.full(K, 3.0)),
                  10.0, ("attitude", 80.0, -1), HOVER,
                  [{"step": 4500, "t": 9.0, "kind": "payload_mass", "name": "", "value": 3.0},
                   {"step": 100, "t": 0.2, "kind": "tunable", "name": "h_x0", "value": 2.0}])
    assert why.causes == (
        "the payload's attitude error went from 2.0 to 80.0 deg over the last 2.0 s",
        "the payload's position error went from 0.000 to 0.500 m over the last 2.0 s",
        "quadrotor 1's thrust or moment command was at its limit in 60% of the last 2.0 s",
        "cable 2 went slack in 10% of the last 2.0 s",
        "the payload weighs 3.00 kg; the controller's model says 1.00 kg",
        "payload_mass was changed live to 3, 1.0 s before the end",  # the h_x0 change is 9.8 s old: not named
    )


def test_a_mass_estimate_that_moved_is_named_and_the_models_is_not():
    plant = np.full(K, 1.0)
    moved = explain(window(payload_mass_true=plant, m_bar=np.full((K, 3), 6.0)), 10.0, None, HOVER, [])
    assert moved.causes == ("the adaptive mass estimate was 6.00 kg at the end",)
    baseline = explain(window(payload_mass_true=np.full(K, 5.0), m_bar=np.full((K, 3), 1.0)), 10.0, None, HOVER, [])
    assert baseline.causes == ("the payload weighs 5.00 kg; the controller's model says 1.00 kg",)


@pytest.mark.parametrize("cause,words", [
    (("attitude", 90.4, -1), "The payload tipped over at t = 3.00 s: it turned 90 deg"),
    (("position", 2.01, -1), "The payload was carried away at t = 3.00 s: it was 2.01 m"),
    (("tilt", 91.0, 2), "Quadrotor 2 tipped over at t = 3.00 s: it tilted 91 deg"),
    (("non_finite", 0.0, -1), "The simulation blew up at t = 3.00 s"),
    (("cable", 41.5, 1), "Cable 1 broke at t = 3.00 s: it pulled 41.5 N, past its breaking tension of 40 N"),
])
def test_headline_names_what_crossed_which_limit(cause, words):
    text = headline(cause, 3.0, HOVER.divergence, [30.0, 40.0, 50.0])
    assert text.startswith(words), text


def test_a_diverging_run_records_its_end_cause():
    from sandbox.api import simulate
    from sandbox.report.diagnose import explain_run

    result, runner = simulate("hover.yaml", duration=2.0,
                              overrides={"payload.mass_kg": 14.0, "divergence.max_position_error_m": 0.3})
    assert result.status.value == "diverged"
    kind, value, index = runner.end_cause
    assert kind == "position" and 0.3 <= value < 0.31 and index == -1
    why = explain_run(runner)
    assert why.headline.startswith(f"The payload was carried away at t = {runner.t:.2f} s")
    assert any("at its limit" in c for c in why.causes)  # 14 kg asks the rotors for more than they give
