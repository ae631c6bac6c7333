"""Actuation stage on its own: motor lag, the mixer and its saturation, hover speeds, the wrench
model against the plant's `hold`, and compiled against uncompiled kernels."""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest

from sandbox.actuation import RotorActuator, WrenchActuator, build_actuator, read_rotor_layout
from sandbox.actuation.kernels import rotor_step, wrench_step
from sandbox.actuation.mixer import mix
from sandbox.config.actuation import ActuationConfig
from sandbox.core.errors import ConfigError
from tests.support.paths import REPO
from tests.support.rotors import URDF, random_rotor_inputs, rotors, run_rotor_kernel

K_F, K_M = 5.57e-6, 1.36e-7  # the Hummingbird defaults (RotorPy)
ARM = 0.169  # urdf/quadrotor.urdf
T_MAX = 10.0  # N per rotor: the URDF's 40 N over four rotors


def achieved(act: RotorActuator, f, M) -> np.ndarray:
    """[f, M] that the mixer's speed commands give in steady state, from A w^2."""
    f = np.asarray(f, dtype=float)
    act.reset(np.atleast_1d(f), np.atleast_2d(np.asarray(M, dtype=float)))
    got = (act.commanded_speeds ** 2) @ act.A.T
    return got if f.ndim else got[0]


# ----------------------------------------------------------------------------------- the URDF
def test_rotor_layout_is_read_by_name_from_the_urdf():
    layout = read_rotor_layout(URDF)
    assert layout.names == ("front", "left", "back", "right")
    np.testing.assert_array_equal(layout.positions, [[ARM, 0, 0], [0, ARM, 0], [-ARM, 0, 0], [0, -ARM, 0]])
    np.testing.assert_array_equal(layout.spin, [-1, 1, -1, 1])  # front/back clockwise


def test_urdf_without_rotors_is_refused_naming_the_count(tmp_path):
    path = tmp_path / "three.urdf"
    text = URDF.read_text()
    path.write_text(text.replace('<sandbox_rotor name="right" xyz="0 -0.169 0" spin="ccw"/>', ""))
    with pytest.raises(ConfigError, match="needs 4 <sandbox_rotor> elements.*found 3"):
        read_rotor_layout(path)
    path.write_text(text.replace('spin="ccw"/>', 'spin="left"/>', 1))
    with pytest.raises(ConfigError, match="sandbox_rotor 'left'.*spin must be one of 'cw', 'ccw'"):
        read_rotor_layout(path)


def test_moment_signs_follow_r_cross_f_and_the_spin_reaction():
    """Which rotor speeds up, from physics and not from the mixer's own matrix: M = sum r_j x T_j b3
    for roll and pitch; for yaw, a rotor's drag torque on the body opposes its spin, so +M_z needs
    the clockwise rotors (front, back) faster."""
    act = rotors()
    front, left, back, right = range(4)
    for M, fast, slow in (([0.2, 0, 0], left, right), ([0, 0.2, 0], back, front), ([0, 0, 0.05], front, left)):
        act.reset(np.array([20.0]), np.array([M]))
        w = act.commanded_speeds[0]
        assert w[fast] > w[slow] + 10.0, (M, w)
    # and the drag torque of a single rotor: the counter-clockwise "left" rotor alone yaws the body -z
    A = act.A
    assert A[3, left] < 0 < A[3, front]


def test_physical_limits_follow_from_the_urdf_and_the_rotor_constants():
    act = rotors()
    # 40 N from 4 k_f w_max^2, so w_max = sqrt(10 N / k_f) (inside the Hummingbird's 1500 rad/s).
    assert act.speed_max == pytest.approx(math.sqrt(T_MAX / K_F), rel=1e-15)
    assert act.speed_max < 1500.0
    # Plus layout: one rotor at 10 N, the opposite at 0, on a 0.169 m arm.
    assert act.tilt_moment_max == pytest.approx(T_MAX * ARM, rel=1e-12)


# ----------------------------------------------------------------------------------- motors
def step_trace(act: RotorActuator, f0: float, f1: float, seconds: float):
    """Rotor 0's speed at the end of each control step after the command jumps from f0 to f1."""
    zero = np.zeros((1, 3))
    act.reset(np.array([f0]), zero)
    start = act.rotor_speeds[0, 0]
    speeds, forces = [start], []
    for _ in range(int(round(seconds / (act.table.shape[0] * 1e-3)))):
        table = act.step(np.array([f1]), zero)
        speeds.append(act.rotor_speeds[0, 0])
        forces.extend(table[:, 0, 2])
    return np.array(speeds), act.commanded_speeds[0, 0], np.array(forces)


def measured_time_constant(speeds: np.ndarray, target: float, dt: float) -> float:
    """Time at which the speed has covered 1 - 1/e of the step, by linear interpolation."""
    progress = (speeds - speeds[0]) / (target - speeds[0])
    k = int(np.argmax(progress >= 1.0 - math.exp(-1.0)))
    frac = (1.0 - math.exp(-1.0) - progress[k - 1]) / (progress[k] - progress[k - 1])
    return (k - 1 + frac) * dt


@pytest.mark.parametrize("direction", ["up", "down"])
def test_motor_step_response_has_the_configured_time_constant(direction):
    tau_up, tau_down = 0.04, 0.08  # apart, so a swapped pair fails both cases
    act = rotors(time_constant_up_s=tau_up, time_constant_down_s=tau_down)
    f0, f1 = (10.0, 30.0) if direction == "up" else (30.0, 10.0)
    speeds, target, _ = step_trace(act, f0, f1, 0.4)
    tau = measured_time_constant(speeds, target, 2e-3)
    expected = tau_up if direction == "up" else tau_down
    assert abs(tau - expected) / expected < 0.02, (tau, expected)


def test_each_physics_step_gets_the_exact_impulse_of_k_f_w_squared():
    """The plant's force in a physics step must be the step's mean of 4 k_f w(t)^2, with w(t) the
    exact exponential: integrate it here on a fine grid and compare."""
    tau = 0.03
    act = rotors(substeps=4, dt=5e-4, time_constant_up_s=tau, time_constant_down_s=tau)
    speeds, target, forces = step_trace(act, 8.0, 32.0, 0.02)
    w0 = speeds[0]
    for k, force in enumerate(forces):
        t = np.linspace(k * 5e-4, (k + 1) * 5e-4, 20001)
        w = target + (w0 - target) * np.exp(-t / tau)
        mean = np.trapezoid(4 * K_F * w ** 2, t) / 5e-4
        assert abs(force - mean) / mean < 1e-9, (k, force, mean)


# ----------------------------------------------------------------------------------- mixer
def test_mixer_round_trip_inside_the_limits():
    rng = np.random.default_rng(7)
    act = rotors(n=200)
    f = rng.uniform(5.0, 35.0, 200)
    M = rng.uniform(-1, 1, (200, 3)) * [0.8, 0.8, 0.2]
    u = np.column_stack([f, M]) @ act.B.T
    inside = ((u > act.u_lo) & (u < act.u_hi)).all(axis=1)
    assert inside.sum() > 100  # most of the sample fits, so the check covers the working range
    got = achieved(act, f, M)
    np.testing.assert_allclose(got[inside], np.column_stack([f, M])[inside], rtol=0, atol=1e-9)
    assert not act.reduced[inside].any()


def test_yaw_gives_way_to_thrust_and_tilt():
    act = rotors()
    # At 20 N with this tilt there is room for about 0.34 N m of yaw: ask for 0.6.
    request = np.array([20.0, 0.5, -0.3, 0.6])
    got = achieved(act, request[0], request[1:])
    np.testing.assert_allclose(got[:3], request[:3], atol=1e-9)  # thrust and tilt exact
    assert 0.0 < got[3] < 0.6
    np.testing.assert_array_equal(act.reduced[0], [False, False, True])
    assert (act.rotor_limit[0] != 0).any()  # yaw took all the room there was
    # ...and that was all the room: 1 % more yaw does not fit.
    u = np.array([*got[:3], got[3] * 1.01]) @ act.B.T
    assert (u > act.u_hi).any() or (u < act.u_lo).any()


@pytest.mark.parametrize("desaturation", ["tilt_first", "thrust_first"])
def test_thrust_and_tilt_are_kept_whenever_they_fit_without_yaw(desaturation):
    """Over random requests that saturate: wherever (f, M_x, M_y, 0) fits, thrust and tilt are
    delivered exactly and only yaw shrinks, never past zero or beyond its request."""
    rng = np.random.default_rng(5)
    act = rotors(n=400, desaturation=desaturation)
    f = rng.uniform(2.0, 38.0, 400)
    M = rng.uniform(-1, 1, (400, 3)) * [1.2, 1.2, 0.8]
    u_no_yaw = np.column_stack([f, M[:, :2], np.zeros(400)]) @ act.B.T
    fits_without_yaw = ((u_no_yaw >= act.u_lo) & (u_no_yaw <= act.u_hi)).all(axis=1)
    u_full = np.column_stack([f, M]) @ act.B.T
    saturates = ~((u_full >= act.u_lo) & (u_full <= act.u_hi)).all(axis=1)
    cases = fits_without_yaw & saturates
    assert cases.sum() > 40
    got = achieved(act, f, M)
    np.testing.assert_allclose(got[cases, :3], np.column_stack([f, M[:, :2]])[cases], atol=1e-9)
    ratio = got[cases, 3] / M[cases, 2]
    assert (ratio >= -1e-12).all() and (ratio < 1.0).all()
    assert act.reduced[cases, 2].all() and not act.reduced[cases, :2].any()
    assert ((act.commanded_speeds >= act.speed_min - 1e-9) & (act.commanded_speeds <= act.speed_max + 1e-9)).all()


def test_tilt_first_lowers_thrust_to_keep_the_tilt():
    act = rotors(desaturation="tilt_first")
    got = achieved(act, 38.0, [1.0, 0.0, 0.0])
    # Rotor "left" at 10 N and "right" 1/ARM N below it: f/4 + 0.5/ARM = 10 N.
    np.testing.assert_allclose(got, [4 * (T_MAX - 1.0 / (2 * ARM)), 1.0, 0.0, 0.0], atol=1e-9)
    np.testing.assert_array_equal(act.reduced[0], [True, False, False])


def test_thrust_first_keeps_thrust_and_the_tilt_axis():
    act = rotors(desaturation="thrust_first")
    got = achieved(act, 38.0, [1.0, 0.5, 0.0])
    assert got[0] == pytest.approx(38.0, abs=1e-9)
    assert got[2] / got[1] == pytest.approx(0.5, rel=1e-9)  # same tilt axis, shorter
    # Left rotor at the top: f/4 + M_x / (2 ARM) = 10 N.
    assert got[1] == pytest.approx(2 * ARM * (T_MAX - 38.0 / 4), rel=1e-9)
    np.testing.assert_array_equal(act.reduced[0], [False, True, False])


@pytest.mark.parametrize("f", [40.0, 41.0, 55.0, 0.0, -3.0])
def test_thrust_first_at_a_thrust_limit_gives_up_the_moment_not_a_number(f):
    """Asked for all four rotors' top (or bottom) thrust and a moment, thrust_first keeps the
    thrust it can and drops the moment: no room is left for it. (Found in closed loop: at f = 40 N
    round-off emptied the polygon of what fits and the speeds became NaN.)"""
    act = rotors(desaturation="thrust_first")
    got = achieved(act, f, [1.2, -0.7, 0.3])
    assert np.isfinite(got).all() and np.isfinite(act.reduced).all()
    np.testing.assert_allclose(got, [min(max(f, 0.0), 40.0), 0.0, 0.0, 0.0], atol=1e-6)


def test_tilt_beyond_the_rotors_keeps_the_thrust_it_can():
    act = rotors(desaturation="tilt_first")
    got = achieved(act, 20.0, [3.0, 0.0, 0.0])  # 3 N m > the 1.69 N m the rotors can make
    np.testing.assert_allclose(got, [20.0, T_MAX * ARM, 0.0, 0.0], atol=1e-9)
    np.testing.assert_array_equal(act.reduced[0], [False, True, False])
    np.testing.assert_array_equal(act.rotor_limit[0], [0, 1, 0, -1])


def test_thrust_above_the_top_is_clipped():
    act = rotors()
    got = achieved(act, 55.0, [0.0, 0.0, 0.0])
    np.testing.assert_allclose(got, [40.0, 0, 0, 0], atol=1e-9)
    np.testing.assert_array_equal(act.reduced[0], [True, False, False])
    np.testing.assert_array_equal(act.rotor_limit[0], [1, 1, 1, 1])


@pytest.mark.parametrize("n_quads, payload_kg", [(1, 0.0), (3, 5.0)])
def test_hover_rotor_speeds_match_the_weight_share(n_quads, payload_kg):
    """Each rotor carries a quarter of its vehicle's share of the weight; the drag torques cancel."""
    m, g = 0.755, 9.81
    weight_share = (m + payload_kg / n_quads) * g
    act = rotors(n=n_quads, time_constant_up_s=0.05, time_constant_down_s=0.05)
    f, M = np.full(n_quads, weight_share), np.zeros((n_quads, 3))
    act.reset(np.full(n_quads, 1.0), M)  # start far away, then hold the hover command
    for _ in range(500):  # 1 s = 20 time constants
        table = act.step(f, M)
    np.testing.assert_allclose(act.rotor_speeds, math.sqrt(weight_share / (4 * K_F)), rtol=1e-8)
    np.testing.assert_allclose(table[-1, :, 2], weight_share, rtol=1e-8)
    np.testing.assert_allclose(table[-1, :, 3:], 0.0, atol=1e-12)


# ----------------------------------------------------------------------------------- wrench model
def test_wrench_model_clips_to_the_urdf_limits():
    """`wrench` is the ideal actuator: thrust clipped to
    [thrust_min, thrust_max] and each moment axis to +-moment_max, NaN passed through to the
    divergence check. Checked bit for bit against that rule written with numpy."""
    from sandbox.plant.urdf_params import read_quadrotor

    quad = read_quadrotor(URDF)
    act = build_actuator(ActuationConfig(model="wrench"), n=4, substeps=2, physics_dt=1e-3,
                         thrust_min=quad.thrust_min, thrust_max=quad.thrust_max, moment_max=quad.moment_max,
                         urdf=URDF)
    assert isinstance(act, WrenchActuator)
    rng = np.random.default_rng(3)
    special = [np.nan, np.inf, -np.inf, 40.0, 0.0, 6.0, -6.0, 1.5, -1.5]

    def clip(x, lo, hi):  # `lo > x` then `hi < x`: NaN compares false and stays NaN
        x = np.where(lo > x, lo, x)
        return np.where(hi < x, hi, x)

    for trial in range(50):
        f = rng.uniform(-10, 60, 4)
        M = rng.uniform(-9, 9, (4, 3))
        if trial < len(special):
            f[trial % 4] = special[trial]
            M[trial % 4, trial % 3] = special[trial]
        table = act.step(f, M)
        m_max = np.asarray(quad.moment_max, dtype=float)
        expected = np.column_stack([clip(f, quad.thrust_min, quad.thrust_max), clip(M, -m_max, m_max)])
        for k in range(2):
            np.testing.assert_array_equal(table[k, :, 2:], expected)  # bit for bit, NaN in place
            np.testing.assert_array_equal(table[k, :, :2], 0.0)


# ----------------------------------------------------------------------------------- compiled
def test_compiled_kernels_match_the_python_source():
    for seed in range(5):
        act, f, M = random_rotor_inputs(seed)
        fast, fast_w, fast_outs = run_rotor_kernel(rotor_step, act, f, M)
        slow, slow_w, slow_outs = run_rotor_kernel(rotor_step.py_func, act, f, M)
        np.testing.assert_allclose(fast, slow, rtol=1e-12, atol=1e-12 * 40)
        np.testing.assert_allclose(fast_w, slow_w, rtol=1e-12)
        np.testing.assert_array_equal(fast_outs[2], slow_outs[2])
        np.testing.assert_array_equal(fast_outs[3], slow_outs[3])
    rng = np.random.default_rng(11)
    f, M = rng.uniform(-10, 60, 6), rng.uniform(-9, 9, (6, 3))
    outs = [(np.zeros((2, 6, 6)), np.zeros((6, 4)), np.zeros((6, 3), bool)) for _ in range(2)]
    wrench_step(f, M, 0.0, 40.0, np.array([6.0, 6.0, 1.5]), *outs[0])
    wrench_step.py_func(f, M, 0.0, 40.0, np.array([6.0, 6.0, 1.5]), *outs[1])
    for a, b in zip(*outs):
        np.testing.assert_array_equal(a, b)
    w_fast, w_slow = np.zeros((6, 4)), np.zeros((6, 4))
    for kernel, w in ((mix, w_fast), (mix.py_func, w_slow)):
        kernel(f, M * 0.2, act.B, act.u_lo, act.u_hi, True, w, np.zeros((6, 3), bool), np.zeros((6, 4), np.int8))
    np.testing.assert_allclose(w_fast, w_slow, rtol=1e-12)


_UNCOMPILED = """
import json, sys, numpy as np
sys.path.insert(0, {repo!r})
import tests.support.rotors as t
from sandbox.actuation.kernels import rotor_step
act, f, M = t.random_rotor_inputs(0)
tables, w, outs = t.run_rotor_kernel(rotor_step, act, f, M)
print(json.dumps({{"tables": tables.tolist(), "w": w.tolist(), "limit": outs[3].tolist()}}))
"""


def test_the_same_source_runs_with_numba_disabled():
    """NUMBA_DISABLE_JIT=1 in a fresh process: every kernel is then plain Python and numpy."""
    env = {**os.environ, "NUMBA_DISABLE_JIT": "1", "PYTHONPATH": str(REPO)}
    result = subprocess.run([sys.executable, "-c", _UNCOMPILED.format(repo=str(REPO))], env=env, cwd=REPO,
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    slow = json.loads(result.stdout)
    act, f, M = random_rotor_inputs(0)
    fast, fast_w, fast_outs = run_rotor_kernel(rotor_step, act, f, M)
    np.testing.assert_allclose(fast, slow["tables"], rtol=1e-12, atol=1e-12 * 40)
    np.testing.assert_allclose(fast_w, slow["w"], rtol=1e-12)
    np.testing.assert_array_equal(fast_outs[3], slow["limit"])


# ----------------------------------------------------------------------------------- speeds commanded directly
def test_commanded_speeds_drive_the_same_motors_as_the_mixer():
    """step_speeds(w) with the speeds the mixer would command for (f, M) must give the plant the
    same wrench table as step(f, M), bit for bit, from the same rotor state: only the mixer is skipped."""
    f, M = np.array([22.0, 9.0]), np.array([[0.3, -0.2, 0.05], [-0.1, 0.4, -0.02]])
    by_mixer, direct = rotors(n=2, substeps=4), rotors(n=2, substeps=4)
    for act in (by_mixer, direct):
        act.reset(np.array([15.0, 15.0]), np.zeros((2, 3)))
    by_mixer.step(f, M)
    table = direct.step_speeds(by_mixer.commanded_speeds.copy())
    np.testing.assert_array_equal(table, by_mixer.table)
    np.testing.assert_array_equal(direct.rotor_speeds, by_mixer.rotor_speeds)


def test_held_speeds_give_the_thrust_and_moments_of_the_rotor_physics():
    """After many time constants at w, the wrench is sum k_f w^2 and r_j x (k_f w_j^2 b3) plus the
    drag torques against each spin, computed here from the URDF's hub positions, not from A."""
    act = rotors()
    w = np.array([[900.0, 1100.0, 1000.0, 800.0]])
    for _ in range(100):  # 0.2 s = 40 time constants
        act.step_speeds(w)
    layout = read_rotor_layout(URDF)
    thrusts = K_F * w[0] ** 2
    expected = [thrusts.sum(), (layout.positions[:, 1] * thrusts).sum(), -(layout.positions[:, 0] * thrusts).sum(),
                -(layout.spin * K_M * w[0] ** 2).sum()]
    np.testing.assert_allclose(act.applied[0], expected, rtol=1e-12, atol=1e-12)
    assert not act.reduced.any() and not act.rotor_limit.any()


def test_commanded_speeds_are_clipped_to_the_rotor_limits_and_flagged():
    act = rotors()
    act.step_speeds(np.array([[-50.0, 5e4, act.speed_min, 1000.0]]))
    np.testing.assert_array_equal(act.commanded_speeds[0], [act.speed_min, act.speed_max, act.speed_min, 1000.0])
    np.testing.assert_array_equal(act.rotor_limit[0], [-1, 1, -1, 0])
