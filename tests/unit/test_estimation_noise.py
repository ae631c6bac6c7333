"""Estimation errors under sensor noise against the Kalman filter's own theory, at the realistic
settings (the defaults: motion capture at 100 Hz, 1.5 mm and 0.5 deg, 10 ms latency;
ADIS16448-class gyros; the default constant-acceleration filter).

Derivation of the expected errors (tests/support/kalman_theory.py, numpy, one axis at a time): every axis of
every body is a linear filter with known gains, so its error variance follows exactly from the
covariance recursion of the actual error, E <- F E F^T + Q_true, E <- (I - K H) E (I - K H)^T + r K K^T,
carried forward over the latency by F(lag dt). On motions inside the filter's model class (quadratic
positions, constant payload body rate) Q_true = 0; the quadrotors' attitude errors come from the gyro
noise and bias walk the truth does have (Q_true = Q). The measured RMS over 25 s at 500 Hz, all axes
and bodies of a kind, has a statistical spread of about 2 % (errors decorrelate within ~25 steps,
so some 1500 independent samples); the payload attitude filter neglects the rotation of its error
frame (about Omega0 / filter bandwidth, 3 %). Hence +-10 %.
"""

from __future__ import annotations

import math

import numpy as np

from sandbox.config.estimation import EstimationConfig
from sandbox.config.sensing import SensingConfig
from sandbox.core.conventions import vee
from sandbox.estimation.metrics import estimation_errors
from sandbox.core.state import state_layout
from tests.support import kalman_theory as kt
from tests.support import synthetic_motion as sm

HZ, DT = 500, 1.0 / 500
LAYOUT = state_layout(sm.N)
SENSING = SensingConfig(model="mocap_gyro")  # the realistic defaults
FILTER = EstimationConfig(model="filter")
M, G, TR = SENSING.mocap, SENSING.gyro, FILTER.translation
EVERY, LAG = HZ // M.rate_hz, round(M.latency_s * HZ)
R_POS, R_ATT = M.position_noise_m**2, math.radians(M.angle_noise_deg) ** 2
SKIP = int(5 * HZ)  # the first 5 s: the filters settle from their initial uncertainty


def world_angle_error(r_true, r_est):
    """Per-axis rotation vector of R_true R_est^T (world frame), the filters' error state."""
    rel = r_true @ np.swapaxes(r_est, -1, -2)
    return vee(rel - np.swapaxes(rel, -1, -2)) / 2  # sin(theta) n: theta to 1e-5 relative here


def theory(steps: int) -> dict[str, float]:
    """Expected per-axis RMS over steps SKIP.. of each estimated quantity (module docstring)."""
    fused = kt.sampled(steps, EVERY)
    p0 = np.diag([FILTER.initial_position_std_m**2, FILTER.initial_velocity_std_mps**2,
                  FILTER.initial_acceleration_std_mps2**2])
    out = {}
    for body, q in (("payload", TR.payload_jerk_psd_m2_s5), ("quad", TR.quadrotor_jerk_psd_m2_s5)):
        var = kt.kinematic_error_variance(3, q, R_POS, DT, fused, LAG, p0)[SKIP:]
        out[f"{body}_pos"], out[f"{body}_vel"] = np.sqrt(var[:, 0].mean()), np.sqrt(var[:, 1].mean())
    p0a = np.diag([math.radians(FILTER.initial_attitude_std_deg) ** 2, FILTER.initial_angular_velocity_std_rad_s**2])
    var = kt.kinematic_error_variance(2, FILTER.payload_angular_acceleration_psd_rad2_s3, R_ATT, DT, fused, LAG,
                                      p0a)[SKIP:]
    out["payload_att"], out["payload_Omega"] = np.sqrt(var[:, 0].mean()), np.sqrt(var[:, 1].mean())
    qa = (G.noise_rad_s * DT) ** 2 * (HZ // G.rate_hz)
    p0g = np.diag([math.radians(FILTER.initial_attitude_std_deg) ** 2, G.initial_bias_std_rad_s**2])
    att, _ = kt.gyro_attitude_error_variance(qa, G.bias_walk_rad_s_sqrt_s**2, R_ATT, DT, fused, LAG, p0g)
    out["quad_att"] = np.sqrt(att[SKIP:].mean())
    return out


def measured(truth_rows, est_rows) -> dict[str, float]:
    a, b = LAYOUT.unpack(truth_rows[SKIP:]), LAYOUT.unpack(est_rows[SKIP:])
    rms = lambda e: float(np.sqrt(np.mean(e**2)))  # noqa: E731  per axis: over every component
    return {"payload_pos": rms(a["x0"] - b["x0"]), "payload_vel": rms(a["v0"] - b["v0"]),
            "quad_pos": rms(a["x"] - b["x"]), "quad_vel": rms(a["v"] - b["v"]),
            "payload_att": rms(world_angle_error(a["R0"], b["R0"])), "payload_Omega": rms(a["Omega0"] - b["Omega0"]),
            "quad_att": rms(world_angle_error(a["R"], b["R"]))}


def test_errors_on_modelled_motion_match_the_kalman_covariance():
    """Two-sided: 0.9 < measured / expected < 1.1 for every quantity (module docstring)."""
    t = np.arange(0, 30, DT)
    rows = sm.polynomial(t, 3)
    est, _, _ = sm.run(rows, SENSING, FILTER)
    got, want = measured(rows, est), theory(len(t))
    ratios = {k: got[k] / want[k] for k in want}
    assert all(0.9 < v < 1.1 for v in ratios.values()), ratios
    # and the filter beats the raw sensor: a position better than one motion-capture sample
    assert got["payload_pos"] < M.position_noise_m and got["quad_att"] < math.sqrt(R_ATT)


def cable_bound(sig: dict[str, float], rho: np.ndarray, length: float) -> tuple[float, float]:
    """First-order bounds on the RMS cable direction error (rad) and rate error (rad/s) from the
    per-axis errors sig of the poses: with d_i = x0 + R0 rho_i - x_i,
        dq = (I - q q^T) dd / l,   dd = dx0 - dx_i + dphi0 x (R0 rho_i),
        domega ~ q x (dv0 - dv_i + R0 (dOmega0 x rho_i)) / l
    (dropping terms of the size of the error times the slow cable motion, <1 % here). The three
    errors are independent (separate filters, separate noise); |q x u| <= |u|, E|u|^2 = 3 sig^2 for an
    isotropic error and E|a x rho|^2 = 2 sig^2 |rho|^2, so
        E|dq|^2 <= (3 sig_x0^2 + 3 sig_xi^2 + 2 |rho|^2 sig_phi0^2) / l^2, likewise for omega."""
    r2 = float(np.max(np.sum(rho**2, axis=1)))
    dq = math.sqrt(3 * sig["payload_pos"] ** 2 + 3 * sig["quad_pos"] ** 2 + 2 * r2 * sig["payload_att"] ** 2) / length
    dw = math.sqrt(3 * sig["payload_vel"] ** 2 + 3 * sig["quad_vel"] ** 2 + 2 * r2 * sig["payload_Omega"] ** 2) / length
    return dq, dw


def test_realistic_circle_errors_stay_below_noise_plus_model_lag():
    """The circle with a yaw oscillation is outside the model class, so its error is the noise part
    (the theory above) plus a deterministic lag, measured by the same filter with the sensors' noise
    scaled to 0 (the filter's gains unchanged). Noise and lag are independent, so the expected
    squared error is their sum: measured^2 <= 1.1^2 (noise^2 + lag^2) per quantity. The cable
    direction and rate errors must stay below cable_bound's first-order sum, with the same lag
    added. Prints the figures (docs/reference/sensing-and-estimation.md quotes them)."""
    t = np.arange(0, 30, DT)
    rows = sm.circle(t)
    est, _, _ = sm.run(rows, SENSING, FILTER)
    lagged, _, _ = sm.run(rows, SENSING, FILTER, noise_scale=0.0)
    noise, got, lag = theory(len(t)), measured(rows, est), measured(rows, lagged)
    for key in noise:
        bound = 1.1 * math.hypot(noise[key], lag[key])
        assert got[key] <= bound, (key, got[key], noise[key], lag[key])
    errors = estimation_errors(LAYOUT.unpack(rows[SKIP:]), LAYOUT.unpack(est[SKIP:]))
    lag_errors = estimation_errors(LAYOUT.unpack(rows[SKIP:]), LAYOUT.unpack(lagged[SKIP:]))
    dq, dw = cable_bound(noise, sm.RHO, sm.LENGTH)
    dq_lag = math.radians(lag_errors["est_cable_dir_rms_deg"])
    assert math.radians(errors["est_cable_dir_rms_deg"]) <= 1.1 * math.hypot(dq, dq_lag)
    assert errors["est_cable_rate_rms_rad_s"] <= 1.1 * math.hypot(dw, lag_errors["est_cable_rate_rms_rad_s"])
    print("\nrealistic circle, 5-30 s:", {k: f"{v:.3g}" for k, v in errors.items()})
    print("noiseless lag of the same filter:", {k: f"{v:.3g}" for k, v in lag_errors.items()})
