"""The estimator (sandbox.estimation) on synthetic truth (tests/support/synthetic_motion.py): exactness with
noiseless sensors, latency, dropouts, gyro bias, determinism, compiled against uncompiled, and the
estimation-error metrics. Noise against the Kalman theory: tests/unit/test_estimation_noise.py.
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest

from sandbox.config.estimation import ConstantAccelerationModel, ConstantVelocityModel, EstimationConfig
from sandbox.config.sensing import GyroConfig, MocapConfig, SensingConfig
from sandbox.core.conventions import expm_so3, rotation_angle, vee
from sandbox.estimation import IdealEstimator, build_estimator
from sandbox.estimation.metrics import estimation_errors
from sandbox.sensing import build_sensors
from sandbox.core.state import state_layout
from tests.support import kalman_theory as kt
from tests.support import synthetic_motion as sm
from tests.support.paths import REPO

HZ, DT = 500, 1.0 / 500
LAYOUT = state_layout(sm.N)
FILTER = EstimationConfig(model="filter")
QUIET_GYRO = GyroConfig(noise_rad_s=0.0, bias_walk_rad_s_sqrt_s=0.0, initial_bias_std_rad_s=0.0)


def noiseless(rate_hz: int = HZ, latency_s: float = 0.0) -> SensingConfig:
    return SensingConfig(model="mocap_gyro", gyro=QUIET_GYRO, mocap=MocapConfig(
        rate_hz=rate_hz, latency_s=latency_s, position_noise_m=0.0, angle_noise_deg=0.0))


def max_errors(truth_rows, est_rows) -> dict[str, float]:
    """Largest error of every estimated field: vector norms, rotation angles (rad)."""
    a, b = LAYOUT.unpack(truth_rows), LAYOUT.unpack(est_rows)
    out = {f: float(np.linalg.norm(a[f] - b[f], axis=-1).max()) for f in ("x0", "v0", "Omega0", "x", "v", "Omega",
                                                                         "q", "omega")}
    out["R0"] = float(rotation_angle(a["R0"], b["R0"]).max())
    out["R"] = float(rotation_angle(a["R"], b["R"]).max())
    return out


# ------------------------------------------------------------------ noiseless sensing
@pytest.mark.parametrize("translation, order", [(ConstantVelocityModel(), 2), (ConstantAccelerationModel(), 3)])
def test_noiseless_sensing_returns_the_truth_on_motion_the_filter_models(translation, order):
    """Motion capture at the control rate with no noise and no latency, a perfect gyro: every field
    of the estimate equals the truth to 1e-9 (m, m/s, rad, rad/s). The motion is one the filter's
    models describe exactly (positions of degree order - 1, the payload at a constant body rate):
    the filter then has nothing left to be wrong about once its one unknown, the initial
    acceleration of the constant-acceleration model, has converged (0.5 s skipped)."""
    t = np.arange(0, 3, DT)
    rows = sm.polynomial(t, order)
    est, _, _ = sm.run(rows, noiseless(), EstimationConfig(model="filter", translation=translation))
    errors = max_errors(rows[250:], est[250:])
    assert max(errors.values()) < 1e-9, errors


def test_noiseless_circle_returns_measured_quantities_exactly():
    """On the circle (outside the filter's model class) the measured quantities (positions, attitudes,
    the quadrotors' body rates) and the cable directions, which depend on them only, are the truth to
    1e-9 from the first step; the velocities cannot be (they are inferred, and lag a non-polynomial
    motion: tests/unit/test_estimation_noise.py bounds that lag)."""
    t = np.arange(0, 3, DT)
    rows = sm.circle(t)
    est, _, _ = sm.run(rows, noiseless(), FILTER)
    errors = max_errors(rows, est)
    for field in ("x0", "R0", "x", "R", "Omega", "q"):
        assert errors[field] < 1e-9, (field, errors)
    assert errors["v0"] > 1e-6  # so this test would notice a velocity that were read from the truth


def test_latency_compensation_is_exact_for_modelled_motion():
    """Noiseless motion capture at 100 Hz with 10 and 20 ms latency: the lagged estimate carried
    forward over the latency is exact for the modelled motion (translation and payload attitude to
    1e-9). The quadrotors' attitudes are integrated from the gyro with the trapezoidal rule, whose
    error per step is dt^3 / 12 |Omega_ddot| plus the Magnus term dt^3 / 12 |Omega x Omega_dot|; an
    output is at most lag + every - 1 steps past the last sample (every = 5 control steps per sample),
    so its error is below (lag + every - 1) dt^3 / 12 (max |Omega_ddot| + max |Omega x Omega_dot|)."""
    t = np.arange(0, 3, DT)
    rows = sm.polynomial(t, 3)
    w = LAYOUT.unpack(rows)["Omega"]
    w_dot = np.gradient(w, DT, axis=0)
    w_ddot = np.gradient(w_dot, DT, axis=0)
    magnus = np.linalg.norm(w_ddot, axis=-1).max() + np.linalg.norm(np.cross(w, w_dot), axis=-1).max()
    for latency_s in (0.01, 0.02):
        lag = round(latency_s * HZ)
        est, _, _ = sm.run(rows, noiseless(100, latency_s), FILTER)
        errors = max_errors(rows[250:], est[250:])
        for field in ("x0", "v0", "R0", "Omega0", "x", "v", "Omega", "q", "omega"):
            assert errors[field] < 1e-9, (latency_s, field, errors)
        bound = (lag + HZ // 100 - 1) * DT**3 / 12 * magnus
        assert errors["R"] < bound, (errors["R"], bound)
        assert errors["R"] > 0.05 * bound  # the bound is the error's size, not a blanket


# ------------------------------------------------------------------ latency
@pytest.mark.parametrize("model", ["mocap_gyro", "mocap_imu"])
@pytest.mark.parametrize("latency_s", [0.0, 0.01, 0.02])
def test_a_step_in_position_reaches_the_estimate_exactly_one_latency_later(latency_s, model):
    """The payload's measured position jumps 5 cm at capture step ks. With the same seed (same
    noise), the estimates with and without the jump are identical bit for bit before ks + lag and
    differ from ks + lag on, where the first sample taken after the jump arrives. With an IMU too:
    the jump is in the position only, so the accelerometers read the same, and the replay of the
    late sample must not leak it into any earlier output."""
    lag, ks = round(latency_s * HZ), 1000  # ks: a capture step of the 100 Hz motion capture
    t = np.arange(0, 2.5, DT)
    rows = sm.circle(t)
    jumped = rows.copy()
    jumped[ks:, LAYOUT.slices["x0"][0].start] += 0.05
    cfg = SensingConfig(model=model, mocap=MocapConfig(latency_s=latency_s))
    a, _, _ = sm.run(rows, cfg, FILTER, seed=4)
    b, _, _ = sm.run(jumped, cfg, FILTER, seed=4)
    differs = np.flatnonzero((a != b).any(axis=1))
    assert differs[0] == ks + lag
    x0 = LAYOUT.slices["x0"][0].start
    assert b[ks + lag, x0] - a[ks + lag, x0] > 0.005  # the jump shows (the filter's gain on it)


# ------------------------------------------------------------------ dropouts
def test_dropouts_leave_no_nan_and_errors_follow_the_covariance_of_the_realised_pattern():
    """Each body misses half of the samples at random, and quadrotor 0 none for 0.4 s (a blackout).
    A Kalman filter's error covariance given which samples arrived is exact for linear models: the
    per-axis RMS position error of each body over 3-12 s (but the blackout) must be within 10 % of the theory's
    (tests/support/kalman_theory.py with the realised pattern); during the blackout, quadrotor 0's error
    must stay within 5 sigma of its growing predicted deviation, and it must grow (the filter
    coasts on its velocity and acceleration: the predicted deviation rises ~20x over the blackout,
    the error to more than 3 times its RMS before)."""
    p, blackout = 0.5, range(2500, 2700)  # control steps at which arriving samples lose quadrotor 0
    t = np.arange(0, 12, DT)
    rows = sm.polynomial(t, 3)
    cfg = SensingConfig(model="mocap_gyro", mocap=MocapConfig(dropout_probability=p))
    lag = round(cfg.mocap.latency_s * HZ)
    fused = np.zeros((len(t), sm.N + 1), dtype=bool)

    def edit(k, m):
        if m.mocap.fresh:
            if k in blackout:
                m.mocap.valid[1] = False
            fused[k - lag] = m.mocap.valid

    est, _, _ = sm.run(rows, cfg, FILTER, edit=edit)
    assert np.isfinite(est).all()
    assert not fused[np.array(blackout) - lag, 1].any() and 0.4 < fused[::5, 1].mean() < 0.6
    a, b = LAYOUT.unpack(rows), LAYOUT.unpack(est)
    err = np.concatenate([(a["x0"] - b["x0"])[:, None], a["x"] - b["x"]], axis=1)  # (K, n + 1, 3)
    p0 = np.diag([FILTER.initial_position_std_m**2, FILTER.initial_velocity_std_mps**2,
                  FILTER.initial_acceleration_std_mps2**2])
    tr = FILTER.translation
    # the RMS comparison leaves out the blackout and 1 s after it: there the error is one draw of a
    # coasting trajectory, not an average over many independent samples
    window = np.r_[1500:blackout.start, blackout.stop + 500:len(t)]
    for body in range(sm.N + 1):
        q = tr.payload_jerk_psd_m2_s5 if body == 0 else tr.quadrotor_jerk_psd_m2_s5
        var = kt.kinematic_error_variance(3, q, cfg.mocap.position_noise_m**2, DT, fused[:, body], lag, p0)[:, 0]
        ratio = np.sqrt(np.mean(err[window, body] ** 2)) / np.sqrt(var[window].mean())
        assert 0.9 < ratio < 1.1, (body, ratio)
        if body == 1:
            during = slice(blackout.start, blackout.stop + lag)
            z = np.abs(err[during, body]) / np.sqrt(var[during])[:, None]
            before = np.sqrt(np.mean(err[blackout.start - 500:blackout.start, body] ** 2))
            end = np.sqrt(np.mean(err[blackout.stop - 50:blackout.stop + lag, body] ** 2))
            assert z.max() < 5, z.max()
            assert var[blackout.stop] > 20 * var[blackout.start] and end > 3 * before  # it did coast


# ------------------------------------------------------------------ gyro bias
def test_gyro_bias_estimate_converges_to_the_kalman_bound():
    """The realistic gyros (turn-on bias 0.0087 rad/s per axis, walk 3.9e-5 rad/s/sqrt(s)) on
    quadrotors that turn (the circle). The bias is observable from the drift between gyro-propagated
    and motion-capture attitudes; the theory's bias variance after T = 30 s (kalman_theory,
    gyro_attitude_error_variance, a linear filter whose truth has the modelled noise, so E = P)
    bounds each of the 9 bias errors: all within 4 sigma, their RMS within 2 sigma, and sigma is at
    least 20 times below the initial spread (the bias is learnt, not merely kept)."""
    t = np.arange(0, 30, DT)
    rows = sm.circle(t)
    cfg = SensingConfig(model="mocap_gyro")
    _, sensors, estimator = sm.run(rows, cfg, FILTER, seed=5)
    g, m = cfg.gyro, cfg.mocap
    lag = round(m.latency_s * HZ)
    p0 = np.diag([math.radians(FILTER.initial_attitude_std_deg) ** 2, g.initial_bias_std_rad_s**2])
    _, bias_var = kt.gyro_attitude_error_variance((g.noise_rad_s * DT) ** 2, g.bias_walk_rad_s_sqrt_s**2,
                                                  math.radians(m.angle_noise_deg) ** 2, DT,
                                                  kt.sampled(len(t), HZ // m.rate_hz), lag, p0)
    sigma = math.sqrt(bias_var[-1])
    err = estimator.gyro_bias - sensors.gyro.bias
    assert np.abs(err).max() < 4 * sigma, (err, sigma)
    assert np.sqrt(np.mean(err**2)) < 2 * sigma
    assert g.initial_bias_std_rad_s > 20 * sigma


# ------------------------------------------------------------------ determinism, compilation
def test_same_seed_same_bits_other_seed_other_bits():
    t = np.arange(0, 2, DT)
    rows = sm.circle(t)
    cfg = SensingConfig(model="mocap_gyro", mocap=MocapConfig(dropout_probability=0.2))
    a, b, c = (sm.run(rows, cfg, FILTER, seed=s)[0] for s in (11, 11, 12))
    assert a.tobytes() == b.tobytes()
    assert a.tobytes() != c.tobytes()


RANDOM_RUN = r"""
import json, sys
import numpy as np
from tests.support import synthetic_motion as sm
from sandbox.config.estimation import EstimationConfig, ConstantVelocityModel
from sandbox.config.sensing import MocapConfig, SensingConfig

def random_run(seed):
    '''A random configuration and random inputs: attachment points, a start away from the truth,
    noisy sensors with latency and dropouts, both translation models.'''
    rng = np.random.default_rng(seed)
    t = np.arange(0, 0.4, 0.002)
    rho = sm.RHO + rng.normal(0, 0.05, sm.RHO.shape)
    rows = sm.circle(t, rho=rho)
    initial = rows[0] + rng.normal(0, 0.01, rows.shape[1])
    sensing = SensingConfig(model="mocap_gyro", mocap=MocapConfig(
        rate_hz=int(rng.choice([100, 250, 500])), latency_s=0.002 * int(rng.integers(0, 8)),
        dropout_probability=float(rng.uniform(0, 0.5))))
    est = EstimationConfig(model="filter") if seed % 2 else EstimationConfig(
        model="filter", translation=ConstantVelocityModel())
    return sm.run(rows, sensing, est, seed=seed, rho=rho, initial=initial)[0]

np.save(sys.argv[1], np.stack([random_run(s) for s in range(4)]))
"""


def test_compiled_and_uncompiled_give_the_same_numbers(tmp_path):
    """The same source with NUMBA_DISABLE_JIT=1 (plain Python) and compiled, on random inputs
    (random_run): equal to 1e-12 relative (1e-12 of each field's scale where it passes through 0)."""
    script = tmp_path / "random_run.py"
    script.write_text(RANDOM_RUN)
    outputs = {}
    for jit in ("0", "1"):
        env = dict(os.environ, NUMBA_DISABLE_JIT="1" if jit == "0" else "0", PYTHONPATH=str(REPO))
        path = tmp_path / f"jit{jit}.npy"
        done = subprocess.run([sys.executable, str(script), str(path)], cwd=REPO, env=env, capture_output=True,
                              text=True, timeout=600)
        assert done.returncode == 0, done.stderr
        outputs[jit] = np.load(path)
    plain, compiled = outputs["0"], outputs["1"]
    assert np.isfinite(plain).all()
    scale = np.abs(plain).max(axis=(0, 1))
    bad = np.abs(compiled - plain) > 1e-12 * np.maximum(np.abs(plain), scale)
    assert not bad.any(), json.dumps({"steps": int(bad.any(axis=(0, 2)).sum()),
                                      "max": float(np.abs(compiled - plain).max())})


# ------------------------------------------------------------------ the stage around the filter
def test_the_filter_never_reads_the_truth_and_ideal_passes_it_through():
    t = np.arange(0, 1, DT)
    rows = sm.circle(t)
    cfg = SensingConfig(model="mocap_gyro")
    reference, _, _ = sm.run(rows, cfg, FILTER, seed=2)
    sensors = build_sensors(cfg, LAYOUT, HZ, 2)
    estimator = build_estimator(FILTER, cfg, LAYOUT, HZ, sm.RHO, rows[0])
    blind = np.full(LAYOUT.size, np.nan)
    out = np.array([estimator.estimate(blind, sensors.measure(k, truth)) for k, truth in enumerate(rows)])
    assert out.tobytes() == reference.tobytes()
    ideal = build_estimator(EstimationConfig(), cfg, LAYOUT, HZ, sm.RHO, rows[0])
    assert isinstance(ideal, IdealEstimator)
    truth = rows[3]
    assert ideal.estimate(truth, sensors.measure(0, truth)) is truth
    assert build_estimator(EstimationConfig(), SensingConfig(), LAYOUT, HZ, sm.RHO, rows[0]) is None
    # tension and stretch are not estimated
    ch = LAYOUT.unpack(out)
    assert not ch["tension"].any() and not ch["stretch"].any()


def test_estimation_error_metrics_on_known_errors():
    """Errors put in by hand: a payload offset a sin(w t) over whole periods (RMS a / sqrt(2), max
    a), the attitude turned by 1 deg, the velocity off by a constant (0.02, 0, 0), every cable
    direction turned by 2 deg, every cable rate off by (0, 0.1, 0)."""
    t = np.arange(0, 2, DT)
    truth = sm.circle(t)
    est = truth.copy()
    view = lambda name: est[:, LAYOUT.slices[name][0]].reshape((len(t),) + LAYOUT.slices[name][1])  # noqa: E731
    a = 0.003
    x0 = view("x0") + np.column_stack([a * np.sin(2 * np.pi * t), 0 * t, 0 * t])
    R0 = view("R0") @ expm_so3(np.array([0.0, math.radians(1.0), 0.0]))
    v0 = view("v0") + [0.02, 0.0, 0.0]
    q = view("q")
    axis = np.cross(q, [0.0, 0.0, 1.0])
    axis /= np.linalg.norm(axis, axis=-1, keepdims=True)
    q_turned = np.einsum("kiab,kib->kia", expm_so3(math.radians(2.0) * axis), q)
    omega = view("omega") + [0.0, 0.1, 0.0]
    for name, value in (("x0", x0), ("R0", R0), ("v0", v0), ("q", q_turned), ("omega", omega)):
        est[:, LAYOUT.slices[name][0]] = value.reshape(len(t), -1)
    m = estimation_errors(LAYOUT.unpack(truth), LAYOUT.unpack(est))
    assert m["est_pos_rms_m"] == pytest.approx(a / math.sqrt(2), rel=1e-9)
    assert m["est_pos_max_m"] == pytest.approx(a, rel=1e-6)
    assert m["est_att_rms_deg"] == pytest.approx(1.0, rel=1e-9) and m["est_att_max_deg"] == pytest.approx(1.0)
    assert m["est_vel_rms_mps"] == pytest.approx(0.02, rel=1e-9)
    assert m["est_cable_dir_rms_deg"] == pytest.approx(2.0, rel=1e-9)
    assert m["est_cable_rate_max_rad_s"] == pytest.approx(0.1, rel=1e-9)
    assert m["est_quad_att_max_deg"] == 0.0 and m["est_Omega0_max_rad_s"] == 0.0


def test_the_synthetic_truth_is_self_consistent():
    """The tests above trust tests/support/synthetic_motion.py's closed-form derivatives: central differences
    of x and R must match v and Omega with the second-order error of the difference, i.e. shrink 4x
    when the step halves (and be small: below 1e-4 at 2 ms)."""
    for make in (sm.circle, lambda t: sm.polynomial(t, 3)):
        errs = []
        for dt in (0.002, 0.001):
            t = np.arange(0, 6, dt)
            errs.append(sm.check_rows(make(t), t))
        assert errs[0] < 1e-4 and 3.5 < errs[0] / errs[1] < 4.5, errs


def test_filter_kernels_match_the_dense_matrix_formulas():
    """The compiled kernels write Phi P Phi^T + Q and the Kalman update out entry by entry; on random
    covariances and rotations they must equal the dense numpy products (to 1e-13 of P's scale; the
    covariance update against the Joseph form, which it equals for the optimal gain).
    The end-to-end tests cannot see every term: a wrong sign of Q's cross block changes the gains by
    well under their 10 % tolerance."""
    from sandbox.estimation import attitude, translation

    rng = np.random.default_rng(0)
    for _ in range(20):
        a = rng.standard_normal((6, 6))
        p = a @ a.T
        r_mat = expm_so3(rng.standard_normal(3))
        tau, qa, qb, r = rng.uniform(1e-3, 0.1), rng.uniform(0, 1), rng.uniform(0, 1), rng.uniform(0.01, 1)
        for s in (1.0, -1.0):
            phi = np.block([[np.eye(3), s * tau * r_mat], [np.zeros((3, 3)), np.eye(3)]])
            q = np.block([[(qa + qb * tau**3 / 3) * np.eye(3), s * qb * tau**2 / 2 * r_mat],
                          [s * qb * tau**2 / 2 * r_mat.T, qb * tau * np.eye(3)]])
            got = p.copy()
            attitude.propagate_covariance(got, r_mat, s, tau, qa, qb)
            np.testing.assert_allclose(got, phi @ p @ phi.T + q, rtol=0, atol=1e-14 * np.abs(p).max())
        # attitude update: z = log(R_meas R^T), K = P H^T (H P H^T + r I)^-1, Joseph form
        beta = rng.standard_normal(3)
        r_meas = expm_so3(0.05 * rng.standard_normal(3)) @ r_mat
        h = np.hstack([np.eye(3), np.zeros((3, 3))])
        k = p @ h.T @ np.linalg.inv(h @ p @ h.T + r * np.eye(3))
        rel = r_meas @ r_mat.T
        z = vee(rel - rel.T) / 2
        z *= np.arcsin(np.linalg.norm(z)) / np.linalg.norm(z)
        dx = k @ z
        joseph = (np.eye(6) - k @ h) @ p @ (np.eye(6) - k @ h).T + r * k @ k.T
        got_r, got_b, got_p = r_mat.copy(), beta.copy(), p.copy()
        attitude.update(got_r, got_b, got_p, r_meas, r)
        np.testing.assert_allclose(got_p, joseph, rtol=0, atol=1e-13 * np.abs(p).max())
        np.testing.assert_allclose(got_b, beta + dx[3:], rtol=0, atol=1e-12)
        np.testing.assert_allclose(got_r, expm_so3(dx[:3]) @ r_mat, rtol=0, atol=1e-12)
        # translation, constant acceleration: predict and a scalar position update, per body
        d = 3
        f, qt = translation.transition(d, tau), translation.process_noise(d, tau, qb)
        x = rng.standard_normal((2, 3, d))
        pt = np.stack([p[:3, :3], p[3:, 3:]])
        z3 = rng.standard_normal((2, 3))
        got_x, got_pt = x.copy(), pt.copy()
        translation.predict(got_x, got_pt, f, np.stack([qt, qt]))
        want_p = [f @ m @ f.T + qt for m in pt]
        np.testing.assert_allclose(got_pt, want_p, rtol=0, atol=1e-13 * np.abs(p).max())
        np.testing.assert_allclose(got_x, x @ f.T, rtol=0, atol=1e-13)
        pt, x = got_pt.copy(), got_x.copy()
        translation.update(got_x, got_pt, z3, np.array([True, False]), r)
        hk = np.eye(d)[0]
        kk = pt[0] @ hk / (hk @ pt[0] @ hk + r)
        a1 = np.eye(d) - np.outer(kk, hk)
        np.testing.assert_allclose(got_pt[0], a1 @ pt[0] @ a1.T + r * np.outer(kk, kk), rtol=0,
                                   atol=1e-13 * np.abs(p).max())
        np.testing.assert_allclose(got_x[0], x[0] + np.outer(z3[0] - x[0, :, 0], kk), rtol=0, atol=1e-12)
        assert np.array_equal(got_x[1], x[1]) and np.array_equal(got_pt[1], pt[1])  # not valid: untouched
