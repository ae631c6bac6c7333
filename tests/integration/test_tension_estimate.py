"""The cable tension estimate under sensing.model mocap_imu (sandbox/estimation/tension.py): each
quadrotor's accelerometer and its commanded thrust give its cable's pull, so the adaptation gate
can trust it (docs/reference/sensing-and-estimation.md, "Cable tension")."""

import numpy as np

from sandbox.api import simulate

GATE_THRESHOLD_N = 0.3 * 1.0 * 9.81 / 3  # the gate's default: 0.3 of m0' g / n for hover's 1 kg model


def test_the_estimated_tension_follows_the_plant_within_half_the_gate_threshold():
    """realistic_hover (rotors with 30 ms lag, drag in a 2 m/s breeze, noisy IMUs): RMS error below
    half the gate's threshold, and a taut cable never reads below the threshold, so the gate stays
    open while the payload is carried as modelled."""
    result, runner = simulate("scenarios/realistic_hover.yaml", controller="adaptive_neuro", duration=4.0)
    assert result.status.value == "completed", result.reason
    ch = runner.log.channels()
    after = ch["t"] >= 1.0  # the filter has converged from its initial uncertainty
    true, est = ch["tension"][after], ch["est_tension"][after]
    assert true.min() > 3.0 * GATE_THRESHOLD_N  # the cables are carrying the payload throughout
    assert np.sqrt(np.mean((est - true) ** 2)) < 0.5 * GATE_THRESHOLD_N
    assert est.min() > GATE_THRESHOLD_N
    assert result.metrics["adaptation_gated_s"] == 0.0
