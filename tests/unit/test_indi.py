"""The indi law's filters (sandbox/control/indi.py): a Butterworth low-pass, and the rate and
moment paths in step, so that on a body the model describes exactly the moment it leaves out is
zero to round-off."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sandbox.control import indi
from sandbox.control.design import butterworth_biquad

DT = 0.002  # the shipped scenarios' 500 Hz control step
J = np.array([0.0820, 0.0845, 0.1377])  # urdf/quadrotor.urdf


def response(c: np.ndarray, f_hz: float, dt: float) -> complex:
    z = np.exp(-1j * 2 * math.pi * f_hz * dt)  # z^-1 on the unit circle
    return (c[indi.B0] + c[indi.B1] * z + c[indi.B2] * z * z) / (1 + c[indi.A1] * z + c[indi.A2] * z * z)


@pytest.mark.parametrize("cutoff", [5.0, 20.0, 60.0])
def test_the_filter_is_a_unit_gain_butterworth_low_pass(cutoff):
    c = butterworth_biquad(cutoff, DT)
    assert abs(response(c, 0.0, DT) - 1.0) < 1e-12  # unit gain at zero frequency
    assert abs(abs(response(c, cutoff, DT)) - 1 / math.sqrt(2)) < 1e-9  # -3 dB at the cut-off (prewarped)
    assert abs(response(c, 0.5 / DT, DT)) < 1e-9  # a zero at Nyquist (bilinear transform)
    poles = np.roots([1.0, c[indi.A1], c[indi.A2]])
    assert np.all(np.abs(poles) < 1.0)  # stable


def test_a_cut_off_at_or_past_nyquist_is_refused():
    with pytest.raises(ValueError, match="below half the control rate"):
        butterworth_biquad(250.0, DT)


def fly_a_manoeuvre(moment_delay_steps: int = 1, moment_cutoff: float = 20.0) -> np.ndarray:
    """A body that obeys J Omega_dot = M exactly at the control step (one axis at a time, so no
    gyroscopic term), driven by a manoeuvre of several tones; returns |J alpha_f - M_f| per step,
    with the moment paired `moment_delay_steps` steps back (1: the moment applied over the step)."""
    steps = 1500
    t = np.arange(steps) * DT
    M = np.zeros((steps, 3))
    M[:, 0] = 0.8 * np.sin(2 * math.pi * 1.3 * t) + 0.3 * np.sin(2 * math.pi * 7.0 * t)
    M[:, 1] = 0.5 * np.sin(2 * math.pi * 3.1 * t + 0.4)
    M[:, 2] = 0.1 * np.cos(2 * math.pi * 0.7 * t) - 0.1
    c_rate, c_moment = butterworth_biquad(20.0, DT), butterworth_biquad(moment_cutoff, DT)
    mem_rate, mem_moment = np.zeros((indi.N_ROWS, 3)), np.zeros((indi.N_ROWS, 3))
    Omega = np.zeros(3)
    out = np.zeros(steps)
    for k in range(steps):
        applied = M[k - moment_delay_steps] if k >= moment_delay_steps else np.zeros(3)
        alpha_f, _ = indi.filtered_feedback(Omega, applied, mem_rate, c_rate, J, DT)
        _, M_f = indi.filtered_feedback(Omega, applied, mem_moment, c_moment, J, DT)
        out[k] = np.max(np.abs(J * alpha_f - M_f))
        Omega = Omega + DT * M[k] / J  # the moment of step k acts over [k, k + 1]
    return out


def test_filters_in_step_leave_no_increment_on_an_exact_model():
    """The disturbance estimate J alpha_f - M_f of a moment-driven manoeuvre is zero to round-off,
    against moments of up to 1.1 N m (and it is not, by far, when the pairing or the filters differ:
    the test can fail)."""
    assert np.max(fly_a_manoeuvre()) < 1e-12
    assert np.max(fly_a_manoeuvre(moment_delay_steps=0)) > 1e-2  # the moment one step early: 0.04 N m
    assert np.max(fly_a_manoeuvre(moment_cutoff=30.0)) > 1e-2  # the filters not the same: 0.08 N m


def test_the_rotor_wrench_is_the_squared_speeds_through_the_map():
    A = np.arange(16.0).reshape(4, 4) * 1e-6
    w = np.array([500.0, 600.0, 700.0, 800.0])
    assert np.allclose(indi.rotor_wrench(A, w), A @ w ** 2, rtol=1e-15)


def observe_a_pulled_quadrotor(d: np.ndarray, steps: int = 600) -> tuple[np.ndarray, np.ndarray]:
    """A point mass m v_dot = push - m g e3 + T q + d at the control step (exact Euler), with a
    varying push and a varying tension along a fixed cable direction q; returns (the observer's
    estimate per step, q)."""
    m, g = 0.755, 9.81
    q = np.array([0.3, -0.2, -0.93])
    q /= np.linalg.norm(q)
    c = butterworth_biquad(20.0, DT)
    mem = np.zeros((indi.N_ROWS, 3))
    v = np.zeros(3)
    t = np.arange(steps) * DT
    tension = 8.0 + 2.0 * np.sin(2 * math.pi * 1.7 * t)
    push = np.outer(np.ones(steps), [0.0, 0.0, m * g]) - tension[:, None] * q[None]
    push[:, 0] += 0.5 * np.sin(2 * math.pi * 0.9 * t)  # a manoeuvre: the push turns
    out = np.zeros((steps, 3))
    for k in range(steps):
        previous = push[k - 1] if k else push[0]
        out[k] = indi.cross_cable_force(v, previous, q, m, g, mem, c, DT)
        v = v + DT / m * (push[k] - m * g * np.array([0.0, 0.0, 1.0]) + tension[k] * q + d)
    return out, q


def test_the_force_observer_sees_no_force_across_the_cable_when_there_is_none():
    """Tension and thrust vary, the model is exact: the estimate is zero to round-off (1e-12 N
    against a push of 12 N), so the correction adds nothing to a model that needs none."""
    estimate, _ = observe_a_pulled_quadrotor(np.zeros(3))
    assert np.max(np.abs(estimate)) < 1e-12


def test_the_force_observer_finds_a_constant_push_across_the_cable():
    """A constant 0.8 N drag: its part across the cable is found within 1 % after 0.2 s (ten filter
    time constants), and the part along the cable, which the tension hides, is not reported."""
    d = np.array([0.8, 0.0, 0.0])
    estimate, q = observe_a_pulled_quadrotor(d)
    across = d - (q @ d) * q
    assert np.max(np.abs(estimate[-1] - across)) < 0.01 * np.linalg.norm(across)
    assert abs(estimate[-1] @ q) < 1e-12


@pytest.mark.parametrize("kR, kOmega, tau", [(225.0, 30.0, 0.03), (100.0, 20.0, 0.08), (2500.0, 100.0, 0.005)])
def test_the_loop_margins_match_a_sweep_of_the_loop(kR, kOmega, tau):
    """attitude_loop_margins against L(jw) evaluated on a dense grid: the crossover within 0.5 %,
    the phase margin within 0.5 deg, the gain margin within 0.2 dB."""
    from sandbox.control.design import attitude_loop_margins

    delay = 0.003
    w = np.geomspace(0.1, 1e4, 400001)
    s = 1j * w
    L = (kR + kOmega * s) * np.exp(-s * delay) / (s * s * (1 + tau * s))
    phase = np.unwrap(np.angle(L))
    phase -= 2 * math.pi * round(phase[0] / (2 * math.pi))  # near 0 the loop's phase is about -180 deg
    cross = int(np.argmax(np.abs(L) < 1.0))
    crossover, margin, gain_margin = attitude_loop_margins(kR, kOmega, tau, delay)
    assert abs(crossover / w[cross] - 1) < 5e-3
    assert abs(margin - (180.0 + math.degrees(phase[cross]))) < 0.5
    past = np.nonzero((phase <= -math.pi) & (w > w[int(np.argmax(phase))]))[0][0]
    assert abs(gain_margin - (-20 * math.log10(abs(L[past])))) < 0.2
