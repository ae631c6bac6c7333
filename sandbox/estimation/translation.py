"""Kalman filter of every body's position, per axis, on a constant-velocity or constant-acceleration
model (the `estimation.translation` section).

Per body b and axis j the state is s = (p, v) (d = 2) or (p, v, a) (d = 3), driven by white noise of
spectral density q in its last entry, and measured in position: z = p + nu, nu ~ N(0, r). Every
axis of a body has the same model, the same measurement times and the same r, so its three axes
share one d x d covariance P_b; the means X[b, j] are separate. Exact discretisation over tau:

    F(tau) = [[1, tau], [0, 1]]                    Q(tau) = q [[tau^3/3, tau^2/2], [tau^2/2, tau]]
    F(tau) = [[1, tau, tau^2/2], [0, 1, tau], [0, 0, 1]]
    Q(tau) = q [[tau^5/20, tau^4/8, tau^3/6], [tau^4/8, tau^3/3, tau^2/2], [tau^3/6, tau^2/2, tau]]

With an accelerometer on the body (sensing.model mocap_imu) the third state is not the body's
acceleration but the offset c between the measured and the true acceleration (the accelerometer's
bias turned into the world frame, and whatever drifts with it), and the measured acceleration
u = R f_meas - g e3 drives the chain: p_dot = v, v_dot = u + c + n_a, c_dot = w_c. Then

    X <- F(tau) X + G u,   G = (tau^2/2, tau, 0)
    Q(tau) = q_a Q_2(tau) (in the (p, v) block) + q_c Q_3(tau)

with Q_2, Q_3 the forms above, q_a the accelerometer's white-noise density and q_c the offset's.

`transition` and `process_noise` run once at start-up (numpy); `predict`, `update`, `extrapolate`,
`transition_means`, `add_input` and `advance_means` run per control step, compiled.
"""

from __future__ import annotations

import math

import numpy as np

from sandbox.core.jit import jit
from sandbox.estimation import so3


def transition(d: int, tau: float) -> np.ndarray:
    """F(tau): entry (i, k) = tau^(k - i) / (k - i)! for k >= i (Taylor series of the chain)."""
    f = np.zeros((d, d))
    for i in range(d):
        for k in range(i, d):
            f[i, k] = tau ** (k - i) / math.factorial(k - i)
    return f


def process_noise(d: int, tau: float, q: float) -> np.ndarray:
    """Q(tau) = q int_0^tau F(s) e_d e_d^T F(s)^T ds; entry (i, k) = q tau^m / (m (d-1-i)! (d-1-k)!),
    m = 2 d - 1 - i - k (the closed forms in the module docstring)."""
    qm = np.zeros((d, d))
    for i in range(d):
        for k in range(d):
            m = 2 * d - 1 - i - k
            qm[i, k] = q * tau**m / (m * math.factorial(d - 1 - i) * math.factorial(d - 1 - k))
    return qm


@jit
def transition_means(X, F):
    """X[b, j] <- F X[b, j] for every body b and axis j."""
    nb, _, d = X.shape
    tmp = np.empty(d)
    for b in range(nb):
        for j in range(3):
            for i in range(d):
                acc = 0.0
                for k in range(d):
                    acc += F[i, k] * X[b, j, k]
                tmp[i] = acc
            for i in range(d):
                X[b, j, i] = tmp[i]


@jit
def predict(X, P, F, Q):
    """One step for every body: X[b, j] <- F X[b, j], P[b] <- F P[b] F^T + Q[b]."""
    nb, _, d = X.shape
    fp = np.empty((d, d))
    transition_means(X, F)
    for b in range(nb):
        for i in range(d):
            for k in range(d):
                acc = 0.0
                for m in range(d):
                    acc += F[i, m] * P[b, m, k]
                fp[i, k] = acc
        for i in range(d):
            for k in range(d):
                acc = 0.0
                for m in range(d):
                    acc += fp[i, m] * F[k, m]
                P[b, i, k] = acc + Q[b, i, k]


@jit
def update(X, P, z, valid, r):
    """Fuse the position measurements z[b] (3,) of the bodies with valid[b], noise variance r.

    H = e_1^T, S = P_00 + r, K = P e_1 / S, X[b, j] += K (z_j - p_j), P <- P - K (P e_1)^T
    (the optimal-gain form; symmetrised, it stays symmetric and positive also for r = 0)."""
    nb, _, d = X.shape
    gain = np.empty(d)
    row = np.empty(d)
    for b in range(nb):
        if not valid[b]:
            continue
        s = P[b, 0, 0] + r
        for i in range(d):
            gain[i] = P[b, i, 0] / s
            row[i] = P[b, 0, i]
        for j in range(3):
            innovation = z[b, j] - X[b, j, 0]
            for i in range(d):
                X[b, j, i] += gain[i] * innovation
        for i in range(d):
            for k in range(d):
                P[b, i, k] -= gain[i] * row[k]
        so3.symmetrise(P[b])


@jit
def extrapolate(X, F, position, velocity):
    """The estimate tau ahead without new data: (p, v) of F(tau) X[b, j], into (nb, 3) arrays."""
    nb, _, d = X.shape
    for b in range(nb):
        for j in range(3):
            p = 0.0
            v = 0.0
            for k in range(d):
                p += F[0, k] * X[b, j, k]
                v += F[1, k] * X[b, j, k]
            position[b, j] = p
            velocity[b, j] = v


@jit
def add_input(X, tau, u):
    """The measured acceleration u[b] (3,) (world frame) over tau, into every body's means:
    p += tau^2 / 2 u, v += tau u (the input matrix G = (tau^2/2, tau, 0) of the IMU model)."""
    nb = X.shape[0]
    for b in range(nb):
        for j in range(3):
            X[b, j, 0] += 0.5 * tau * tau * u[b, j]
            X[b, j, 1] += tau * u[b, j]


@jit
def advance_means(X, F, tau, u):
    """X[b, j] <- F X[b, j] + G u[b, j]: the means one step on, without their covariance."""
    transition_means(X, F)
    add_input(X, tau, u)
