"""Expected error variances of the estimator's filters, computed independently of sandbox.estimation
(plain numpy matrices, one axis at a time) for the estimation tests.

A Kalman filter's gains K_j follow from its own covariance recursion (with its assumed process
noise Q and measurement noise r):
    predict  P <- F P F^T + Q;   update (sample j fused)  K = P H^T / (H P H^T + r),
    P <- (I - K H) P (I - K H)^T + r K K^T.
The ACTUAL error e = truth - estimate then evolves as e <- F e + w (w the truth's own process noise,
covariance Q_true), e <- (I - K H) e - K nu at an update, so its covariance E obeys the same
recursion with Q_true in place of Q and the filter's K. When the truth is a motion the model
describes with no driving noise (tests/support/synthetic_motion.polynomial), Q_true = 0 and E < P: the filter
is conservative. The estimate at step k is the lagged estimate (step k - lag) carried forward with
F(lag dt) (extrapolation, no update), so its error covariance is F_h E F_h^T plus the truth's noise
over those steps.
"""

from __future__ import annotations

import numpy as np


def _chain(d: int, tau: float) -> np.ndarray:
    f = np.eye(d)
    for i in range(d):
        for k in range(i + 1, d):
            f[i, k] = tau ** (k - i) / np.prod(np.arange(1, k - i + 1))
    return f


def _white_noise_q(d: int, tau: float, q: float) -> np.ndarray:
    """Q of white noise of density q on the last derivative, by numerical quadrature of
    int_0^tau F(s) e_d e_d^T F(s)^T ds (not the closed form the filter uses)."""
    s = (np.arange(2000) + 0.5) * tau / 2000
    g = np.array([_chain(d, si)[:, -1] for si in s])
    return q * (g[:, :, None] * g[:, None, :]).sum(axis=0) * tau / 2000


def kinematic_error_variance(d: int, q: float, r: float, dt: float, fused: np.ndarray, lag: int, p0: np.ndarray,
                             q_true: float = 0.0) -> np.ndarray:
    """(K, d) variance of every component of the output error at each control step, per axis, for a
    d-state chain (position first) measured in position. fused[j]: a sample captured at step j was
    fused (mocap sampling times and dropouts)."""
    F = _chain(d, dt)
    Q, Qt = _white_noise_q(d, dt, q), _white_noise_q(d, dt, q_true)
    Fh = _chain(d, lag * dt)
    Qh = _white_noise_q(d, lag * dt, q_true) if q_true else 0.0
    P, E = p0.copy(), p0.copy()
    out = np.empty((len(fused), d))
    for j, f in enumerate(fused):
        if j:
            P, E = F @ P @ F.T + Q, F @ E @ F.T + Qt
        if f:
            k = P[:, 0] / (P[0, 0] + r)
            a = np.eye(d) - np.outer(k, np.eye(d)[0])
            P = a @ P @ a.T + r * np.outer(k, k)
            E = a @ E @ a.T + r * np.outer(k, k)
        out[j] = np.diag(Fh @ E @ Fh.T + Qh)
    # output step k shows the lagged step k - lag (the first lag steps show step 0)
    return np.concatenate([np.repeat(out[:1], lag, axis=0), out])[: len(fused)]


def gyro_attitude_error_variance(qa: float, qb: float, r: float, dt: float, fused: np.ndarray, lag: int,
                                 p0: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per axis, the (attitude, bias) error variances of a gyro-propagated attitude corrected by an
    attitude measurement: e = (phi, b), phi_dot = -b - n_gyro, b_dot = w_b, so over dt
    F = [[1, -dt], [0, 1]], Q = [[qa + qb dt^3/3, -qb dt^2/2], [-qb dt^2/2, qb dt]] (qa the gyro's angle
    variance per step, qb the bias walk density); the truth has exactly this noise, so E = P. The
    output replays `lag` gyro steps: its attitude variance is [1, -lag dt] P [1, -lag dt]^T + lag qa."""
    F = np.array([[1.0, -dt], [0.0, 1.0]])
    Q = np.array([[qa + qb * dt**3 / 3, -qb * dt**2 / 2], [-qb * dt**2 / 2, qb * dt]])
    P = p0.copy()
    att, bias = np.empty(len(fused)), np.empty(len(fused))
    h = np.array([1.0, -lag * dt])
    for j, f in enumerate(fused):
        if j:
            P = F @ P @ F.T + Q
        if f:
            k = P[:, 0] / (P[0, 0] + r)
            a = np.eye(2) - np.outer(k, [1.0, 0.0])
            P = a @ P @ a.T + r * np.outer(k, k)
        att[j], bias[j] = h @ P @ h + lag * qa, P[1, 1]
    pad = lambda v: np.concatenate([np.repeat(v[:1], lag), v])[: len(fused)]  # noqa: E731
    return pad(att), pad(bias)


def sampled(steps: int, every: int) -> np.ndarray:
    """fused flags of a sensor sampled every `every` control steps, nothing missing."""
    return np.arange(steps) % every == 0
