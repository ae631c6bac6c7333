"""Sensor models (sandbox.sensing) against their definitions, driven by the synthetic truth of
tests/support/synthetic_motion.py. Statistical tolerances are stated from the sample sizes: the sample
standard deviation of N independent normals has a relative standard error 1/sqrt(2 N), a sample
mean sigma/sqrt(N), a Bernoulli(p) fraction sqrt(p (1 - p) / N); every bound is 4 of those (a
seeded test is deterministic; 4 standard errors keep it from resting on a lucky seed).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from sandbox.config.sensing import GyroConfig, MocapConfig, SensingConfig
from sandbox.core.conventions import vee
from sandbox.sensing import build_sensors
from sandbox.core.state import state_layout
from tests.support import synthetic_motion as sm

HZ = 500
DT = 1.0 / HZ
LAYOUT = state_layout(sm.N)
T = np.arange(0, 8, DT)
ROWS = sm.circle(T)


def sensing(mocap: dict | None = None, gyro: dict | None = None) -> SensingConfig:
    return SensingConfig(model="mocap_gyro", mocap=MocapConfig(**(mocap or {})), gyro=GyroConfig(**(gyro or {})))


def poses(rows):
    ch = LAYOUT.unpack(rows)
    return (np.concatenate([ch["x0"][:, None], ch["x"]], axis=1),
            np.concatenate([ch["R0"][:, None], ch["R"]], axis=1))


def collect(cfg: SensingConfig, rows=ROWS, seed: int = 0, scale: float = 1.0):
    """Run the sensors over the rows; return per-step lists of (fresh, stamp, position, rotation,
    valid) copies and the gyro rates and true biases."""
    s = build_sensors(cfg, LAYOUT, HZ, seed)
    s.noise_scale = scale
    mocap, gyro, bias = [], [], []
    for k, truth in enumerate(rows):
        m = s.measure(k, truth)
        mc = m.mocap
        mocap.append((mc.fresh, mc.stamp, mc.position.copy(), mc.rotation.copy(), mc.valid.copy()))
        gyro.append((m.gyro.stamp, m.gyro.rate.copy()))
        bias.append(s.gyro.bias.copy())
    return mocap, gyro, np.array(bias)


@pytest.mark.parametrize("rate_hz, latency_s", [(100, 0.01), (100, 0.004), (500, 0.0), (250, 0.02)])
def test_mocap_delivers_each_sample_latency_steps_after_capture_with_its_capture_time(rate_hz, latency_s):
    """Noiseless, so a delivered sample must be the truth of its capture step exactly."""
    every, lag = HZ // rate_hz, round(latency_s * HZ)
    mocap, _, _ = collect(sensing({"rate_hz": rate_hz, "latency_s": latency_s, "position_noise_m": 0,
                                   "angle_noise_deg": 0}))
    pos, rot = poses(ROWS)
    for k, (fresh, stamp, p, r, valid) in enumerate(mocap):
        c = k - lag
        assert fresh == (c >= 0 and c % every == 0), k
        if fresh:
            assert stamp == c * DT
            assert np.array_equal(p, pos[c]) and np.array_equal(r, rot[c]) and valid.all()


def test_mocap_noise_has_the_configured_standard_deviations():
    """Position error per axis ~ N(0, sigma_p^2); the rotation error R^T R_meas = exp([sigma_th n]_x)
    has a rotation vector with per-axis standard deviation sigma_th (checked on its small-angle vee)."""
    sigma_p, sigma_deg = 0.002, 0.5
    mocap, _, _ = collect(sensing({"rate_hz": 500, "latency_s": 0, "position_noise_m": sigma_p,
                                   "angle_noise_deg": sigma_deg}))
    pos, rot = poses(ROWS)
    dp = np.array([m[2] for m in mocap]) - pos
    rel = np.swapaxes(rot, -1, -2) @ np.array([m[3] for m in mocap])
    dth = vee(rel)  # sin(theta) n: the rotation vector to a relative theta^2 / 6 < 1e-4
    n = dp.size
    for err, sigma in ((dp, sigma_p), (dth, math.radians(sigma_deg))):
        assert abs(err.std() / sigma - 1) < 4 / math.sqrt(2 * n)
        assert abs(err.mean()) < 4 * sigma / math.sqrt(n)
        # independent bodies and axes: correlation between body 0 x and body 1 x
        corr = np.corrcoef(err[:, 0, 0], err[:, 1, 0])[0, 1]
        assert abs(corr) < 4 / math.sqrt(len(err))


def test_dropouts_are_independent_per_body_with_the_configured_probability():
    p = 0.3
    mocap, _, _ = collect(sensing({"rate_hz": 500, "latency_s": 0, "dropout_probability": p}))
    missing = ~np.array([m[4] for m in mocap])  # (K, n + 1)
    n = missing.size
    assert abs(missing.mean() - p) < 4 * math.sqrt(p * (1 - p) / n)
    both = (missing[:, 0] & missing[:, 1]).mean()
    assert abs(both - p * p) < 4 * math.sqrt(p * p * (1 - p * p) / len(missing))
    assert all(m[0] for m in mocap)  # a sample with bodies missing is still delivered


def test_gyro_reads_rate_plus_bias_plus_noise_and_the_bias_walks():
    """reading - Omega - b ~ N(0, sigma^2) with b the bias of that reading; bias increments between
    readings ~ N(0, sigma_b^2 T), T = 1 / rate_hz; readings held between samples."""
    sigma, walk, rate_hz = 0.01, 0.05, 100
    _, gyro, bias = collect(sensing(gyro={"rate_hz": rate_hz, "noise_rad_s": sigma, "bias_walk_rad_s_sqrt_s": walk}))
    every = HZ // rate_hz
    omega = LAYOUT.unpack(ROWS)["Omega"]
    stamps = np.array([g[0] for g in gyro])
    rates = np.array([g[1] for g in gyro])
    k = np.arange(len(gyro))
    assert np.array_equal(stamps, (k // every) * every * DT)  # the reading of the last sampling step
    assert np.array_equal(rates, rates[(k // every) * every])  # held
    taken = k[::every]
    noise = rates[taken] - omega[taken] - bias[taken]
    assert abs(noise.std() / sigma - 1) < 4 / math.sqrt(2 * noise.size)
    steps = np.diff(bias[taken], axis=0)
    assert abs(steps.std() / (walk * math.sqrt(every * DT)) - 1) < 4 / math.sqrt(2 * steps.size)


def test_turn_on_bias_spread_over_seeds():
    sigma_b0 = 0.0087
    cfg = sensing(gyro={"initial_bias_std_rad_s": sigma_b0})
    biases = np.array([build_sensors(cfg, LAYOUT, HZ, seed).gyro.bias for seed in range(300)])
    assert abs(biases.std() / sigma_b0 - 1) < 4 / math.sqrt(2 * biases.size)


def test_same_seed_same_bits_other_seed_other_bits():
    cfg = sensing({"dropout_probability": 0.2})
    runs = [collect(cfg, ROWS[:1500], seed) for seed in (7, 7, 8)]

    def blob(run):
        mocap, gyro, bias = run
        return b"".join(p.tobytes() + r.tobytes() + v.tobytes() for _, _, p, r, v in mocap) + \
            b"".join(g[1].tobytes() for g in gyro) + bias.tobytes()

    a, b, c = map(blob, runs)
    assert a == b
    assert a != c


def test_noise_scale_multiplies_the_same_draws():
    """Scale 0 gives the truth; scale 2 gives exactly twice the position error of scale 1 (the
    draws are the same, only multiplied)."""
    cfg = sensing({"rate_hz": 500, "latency_s": 0}, {"bias_walk_rad_s_sqrt_s": 0.0, "initial_bias_std_rad_s": 0.0})
    pos, _ = poses(ROWS[:500])
    omega = LAYOUT.unpack(ROWS[:500])["Omega"]
    errors = {}
    for scale in (0.0, 1.0, 2.0):
        mocap, gyro, _ = collect(cfg, ROWS[:500], 3, scale)
        errors[scale] = (np.array([m[2] for m in mocap]) - pos, np.array([g[1] for g in gyro]) - omega)
    assert not errors[0.0][0].any() and not errors[0.0][1].any()
    for e1, e2 in zip(errors[1.0], errors[2.0]):
        np.testing.assert_allclose(e2, 2 * e1, rtol=1e-9, atol=1e-15)
        assert np.abs(e1).max() > 0


def test_sensing_ideal_builds_no_sensors():
    assert build_sensors(SensingConfig(), LAYOUT, HZ, 0) is None
