"""The adaptation gate and the hedge of the adaptive-neuro first level (docs/reference/equations.md,
"Gate" and "Hedging"; sandbox/control/first_level.py): no estimate or weight law moves while a
cable is below its share or the allocation's bounds were active, nor for the hold after; the
networks and laws learn only from the error the achievable wrench leaves."""

import msgspec
import numpy as np
import pytest

from sandbox.config.controller import ControllerConfig
from sandbox.control import first_level
from tests.support.adaptive_neuro import TAUT, first_level_step, make

ERROR = dict(e_x=(0.3, -0.2, 0.05), e_v=(0.1, 0.2, -0.1), Omega0=(0.4, -0.3, 0.2))  # every law has a drive


def adaptive(**adaptation):
    return make(msgspec.convert({"name": "adaptive_neuro", "adaptation": {"dead_zone": False, **adaptation}},
                                ControllerConfig))


def memory(c):
    return c.mem3[[first_level.M_BAR, first_level.J_BAR]].copy(), c.W.copy()


def moved(c, before):
    m, W = memory(c)
    return not (np.array_equal(m, before[0]) and np.array_equal(W, before[1]))


def test_the_threshold_is_the_fraction_of_the_static_share():
    c = adaptive(gate_tension_fraction=0.3, gate_hold_s=0.5)
    p = c.params
    assert p[first_level.GATE_TENSION] == pytest.approx(0.3 * 1.0 * 9.81 / 3, rel=1e-15)  # m0' = 1 kg, n = 3
    assert p[first_level.GATE_HOLD] == 250  # 0.5 s at 500 Hz


@pytest.mark.parametrize("cause", ["slack", "bound"])
def test_no_law_moves_while_violated_and_for_the_hold_after(cause):
    c = adaptive(gate_hold_s=0.1)  # 50 control steps
    threshold = c.params[first_level.GATE_TENSION]
    low = np.array([10.0, 0.99 * threshold, 10.0])
    for _ in range(3):  # a violation lasting three steps
        if cause == "bound":
            c.mem3[first_level.GATE, first_level.GATE_BOUND] = 1.0
        before = memory(c)
        first_level_step(c, **ERROR, tension=low if cause == "slack" else TAUT)
        assert not moved(c, before) and c.mem3[first_level.GATE, first_level.GATE_GATED] == 1.0
    c.mem3[first_level.GATE, first_level.GATE_BOUND] = 0.0
    for k in range(50):  # the model holds again: still gated for the 50 steps of the hold
        before = memory(c)
        first_level_step(c, **ERROR)
        assert not moved(c, before), k
    before = memory(c)
    first_level_step(c, **ERROR)  # the first step after the hold learns
    assert moved(c, before) and c.mem3[first_level.GATE, first_level.GATE_GATED] == 0.0


def test_a_tension_just_above_the_threshold_does_not_gate():
    c = adaptive()
    before = memory(c)
    first_level_step(c, **ERROR, tension=np.full(3, 1.01 * c.params[first_level.GATE_TENSION]))
    assert moved(c, before)


def test_with_the_gate_off_the_laws_move_on_a_slack_cable():
    c = adaptive(gate=False)
    before = memory(c)
    first_level_step(c, **ERROR, tension=np.zeros(3))
    assert moved(c, before)


def test_the_networks_learn_only_the_achievable_part_of_an_error():
    """A wrench the allocation could not deliver leaves a shortfall nu = Delta M / J_bar. A hedge
    state that has followed the shortfall (the error dynamics the PD law gives it) is taken off the
    error the laws learn from: an error that equals it drives nothing, while the same error with
    hedging off drives the laws. The PD terms still see the whole error."""
    on, off = adaptive(hedging=True), adaptive(hedging=False)
    e_R, e_Om = np.array([0.05, -0.04, 0.02]), np.array([0.3, -0.2, 0.1])
    for c in (on, off):  # both have seen the same shortfall; only `on` keeps it as hedge states
        c.mem3[first_level.HEDGE_R] = e_R if c is on else 0.0
        c.mem3[first_level.HEDGE_W] = e_Om if c is on else 0.0
        c.mem3[first_level.HEDGE_X] = 0.0
        c.mem3[first_level.HEDGE_V] = 0.0
    # the payload's rotation error equals the hedge states; its translation error is zero
    R0 = _rotation_with_error(e_R)
    results = {}
    for name, c in (("on", on), ("off", off)):
        W0 = c.W.copy()
        J0 = c.mem3[first_level.J_BAR].copy()
        F_d, M_d, *_ = first_level.first_level(
            np.zeros(3), np.zeros(3), R0, e_Om, np.array([(0.0, 0.0, -1.0)] * 3), TAUT,
            np.zeros(3), np.zeros(3), np.zeros(3), np.eye(3), np.zeros(3), np.zeros(3),
            c.params[:first_level.N_SCALARS], c.p3, c.centers, c.inv_two_b2, c.rho, c.mem3, c.W,
            c.delta_xi, 1e-9)  # dt ~ 0: the hedge states stay where they were set
        results[name] = (np.abs(c.W[first_level.NET_R] - W0[first_level.NET_R]).max(),
                         np.abs(c.mem3[first_level.J_BAR] - J0).max(), M_d)
    assert results["on"][0] < 1e-6 * results["off"][0]  # weights: nothing to learn once hedged
    assert results["off"][1] > 0.0 and results["on"][1] < 1e-6 * results["off"][1]  # the inertia law too
    np.testing.assert_allclose(results["on"][2], results["off"][2], rtol=0, atol=1e-6)  # same PD moment


def _rotation_with_error(e_R):
    """R0 with (R_d^T R0 - R0^T R_d)^vee / 2 = e_R for R_d = I: R0 = exp([theta]x) with
    sin|theta| theta/|theta| = e_R."""
    from sandbox.core.conventions import expm_so3

    s = np.linalg.norm(e_R)
    theta = np.arcsin(s) * e_R / s
    return expm_so3(theta)


def test_the_hedge_follows_a_shortfall_and_decays_when_it_ends():
    """e_h'' = -kR0 e_h - kOmega0 e_h' - Delta M / J_bar: a held shortfall settles the hedge state
    at -nu / kR0; once the wrench is delivered it decays to zero. (The estimate laws are off, so
    J_bar, which scales nu, stays put.)"""
    c = adaptive(enabled=False, hedging=True)
    kR, J = c.params[first_level.KR0], c.mem3[first_level.J_BAR, 0]
    c.mem3[first_level.DEFICIT_M] = [2.0, 0.0, 0.0]  # N m short on the payload's x axis, every step
    for _ in range(5000):  # 10 s: many time constants of the PD's error dynamics
        first_level_step(c)
        c.mem3[first_level.DEFICIT_M] = [2.0, 0.0, 0.0]
    assert c.mem3[first_level.HEDGE_R, 0] == pytest.approx(-2.0 / J / kR, rel=1e-3)
    c.mem3[first_level.DEFICIT_M] = 0.0
    for _ in range(5000):
        first_level_step(c)
    assert abs(c.mem3[first_level.HEDGE_R, 0]) < 1e-3 * 2.0 / J / kR


def test_a_wrench_outside_the_feasible_set_leaves_its_shortfall_to_the_hedge():
    """Hover's payload 0.5 m above its reference: the PD asks the cables to push it down
    (F_z = m_bar (g - kp_z e_z) < 0), which no cable can. The bounded allocation returns the closest
    feasible forces; their shortfall F_d - sum mu_i is what the hedge is fed, and at the next step the
    hedge's velocity state moves by dt times -(shortfall / m_bar), so the laws learn from the error
    the achievable wrench leaves (first_level.hedged_errors)."""
    from sandbox.api import make_runner
    from sandbox.references import reference_rows

    runner = make_runner("scenarios/hover.yaml", "adaptive_neuro", 1.0)
    try:
        c = runner.a.controller
        state = runner.a.plant.read().copy()
        ref = reference_rows(runner.a.trajectory, np.zeros(1))[0]
        layout = c.telemetry_layout
        state[2] += 0.5  # x0_z: 0.5 m above the reference
        c.update(0.0, state, ref)
        tel = {name: layout.view(c.telemetry, name) for name in ("F_d", "mu_d", "allocation_bounded")}
        assert tel["allocation_bounded"] == 1.0 and tel["F_d"][2] < 0.0
        shortfall = tel["F_d"] - tel["mu_d"].sum(axis=0)
        np.testing.assert_allclose(c.mem3[first_level.DEFICIT_F], shortfall, rtol=0, atol=1e-9 * abs(tel["F_d"][2]))
        assert shortfall[2] < -1.0  # the push the cables cannot give
        v_before = c.mem3[first_level.HEDGE_V, 2]
        c.update(c.dt, state, ref)
        nu = shortfall[2] / c.mem3[first_level.M_BAR, 2]
        assert c.mem3[first_level.HEDGE_V, 2] - v_before == pytest.approx(-c.dt * nu, rel=1e-9)
    finally:
        runner.a.plant.close()
