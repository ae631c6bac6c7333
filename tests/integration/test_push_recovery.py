"""A steady push on a light payload, and a gust that lifts it off its slack cables: the cable
level's saturated correction keeps the quadrotors upright (controller.cable.max_correction,
docs/results/reproduction.md)."""

from __future__ import annotations

import numpy as np
import pytest

from sandbox.api import simulate

PUSH_N = 2.0  # on hover's 1 kg payload, along x from t = 0.5 s on
KP_X = 20.0  # the first level's horizontal stiffness, N/m (the paper's kp on the 1 kg model)


def _push(max_correction: float | None):
    over = {"disturbances.payload_force": [[{"type": "expression", "expr": str(PUSH_N), "window": [0.5, 100]}], 0, 0]}
    if max_correction is not None:
        over["controller.cable.max_correction"] = max_correction
    result, runner = simulate("scenarios/hover.yaml", controller="baseline", duration=10.0, overrides=over)
    ch = runner.log.channels()
    return result, np.linalg.norm(ch["x0"] - ch["x0_ref"], axis=1)


def test_a_2N_push_on_hover_is_held_at_the_pd_offset_with_the_default_cable_level():
    result, error = _push(None)
    assert result.status.value == "completed", result.reason
    assert result.metrics["tilt_max_deg"] < 30.0
    # The PD law settles a steady push at F / kp = 0.1 m (the slow integral takes it back later);
    # allow 50 % for the overshoot of the step.
    assert error.max() < 1.5 * PUSH_N / KP_X
    assert error[-500:].max() < 1.05 * PUSH_N / KP_X


def test_without_the_saturated_correction_the_same_push_turns_a_quadrotor_over():
    result, _ = _push(0.0)
    assert result.status.value == "diverged" and result.t_end < 5.0, (result.status, result.t_end)


GUST = {"cables.model": "slack",  # a lifting gust: 1.2x the payload's weight upward for 0.3 s, from t = 2 s
        "disturbances.payload_force": [0, 0, [{"type": "expression", "expr": str(1.2 * 1.0 * 9.81), "window": [2.0, 2.3]}]]}


@pytest.mark.parametrize("controller", ["baseline", "adaptive_neuro"])
def test_a_gust_that_lifts_the_payload_slackens_the_cables_and_both_recover_within_5cm_in_5s(controller):
    result, runner = simulate("scenarios/hover.yaml", controller=controller, duration=10.0, overrides=GUST)
    assert result.status.value == "completed", result.reason
    assert result.metrics["slack_events"] >= 3  # the gust really lifted the payload off its cables
    assert result.metrics["tilt_max_deg"] < 60.0
    ch = runner.log.channels()
    error = np.linalg.norm(ch["x0"] - ch["x0_ref"], axis=1)
    assert error[ch["t"] >= 2.3 + 5.0].max() < 0.05
    # the gate kept the mass estimate near the truth through the slack (1 kg, the model too)
    assert ch["m_bar"].max() < 1.5  # against above 3 kg without the gate (the next test)


def test_without_the_gate_the_shared_mass_estimate_runs_away_in_the_gust():
    """With the cables slack the PD's damping outweighs g, U_z turns negative and Eq. 9's drive
    flips sign: the estimate climbs toward its bound (the payload is 1 kg). With the hedge alone the
    run survives it; with neither it is lost (docs/results/reproduction.md, the ablation)."""
    no_gate = {**GUST, "controller.adaptation.gate": False}
    result, runner = simulate("scenarios/hover.yaml", controller="adaptive_neuro", duration=10.0, overrides=no_gate)
    assert runner.log.channels()["m_bar"].max() > 3.0
    neither, _ = simulate("scenarios/hover.yaml", controller="adaptive_neuro", duration=10.0,
                          overrides={**no_gate, "controller.adaptation.hedging": False})
    assert neither.status.value == "diverged", neither.status


def test_without_the_saturated_correction_the_gust_turns_a_quadrotor_over():
    result, _ = simulate("scenarios/hover.yaml", controller="baseline", duration=10.0,
                         overrides={**GUST, "controller.cable.max_correction": 0.0})
    assert result.status.value == "diverged" and result.t_end < 4.0, (result.status, result.t_end)
