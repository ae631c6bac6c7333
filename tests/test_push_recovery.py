"""A steady push on a light payload: the cable level's saturated correction keeps the quadrotors
upright (controller.cable.max_correction, docs/reproduction.md)."""

from __future__ import annotations

import numpy as np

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
