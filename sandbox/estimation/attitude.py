"""Multiplicative (error-state) Kalman filters of attitude, one per body, on SO(3).

Each body carries a rotation R and a body-frame 3-vector beta:
- payload:    beta = Omega0, a constant body rate driven by white angular acceleration (density q):
              R_dot = R [beta]_x;
- quadrotor:  beta = the gyro bias b, a random walk (density sigma_b^2), and R is propagated with the
              gyro reading: R_dot = R [omega_meas - b]_x.

The error state is e = (dphi, dbeta) with dphi in the WORLD frame, R_true = exp([dphi]_x) R. With a
world-frame error the body rate drops out of its dynamics (to first order):
    payload:    dphi_dot = R dbeta,                    dbeta_dot = w,   w ~ q
    quadrotor:  dphi_dot = -R dbeta - R n_gyro,        dbeta_dot = w_b, w_b ~ sigma_b^2
so, with R held over one step tau and s = +1 (payload) or -1 (quadrotor),
    Phi = [[I, s tau R], [0, I]]
    Q   = [[qa I + qb tau^3/3 I, s qb tau^2/2 R], [s qb tau^2/2 R^T, qb tau I]]
(qa = the gyro's angle variance per step, 0 for the payload; qb = q or sigma_b^2).

Motion capture measures R_meas = R_true exp([nu]_x), nu ~ N(0, r I) in the body frame, i.e.
exp([R nu]_x) R_true: the innovation z = log(R_meas R^T) = dphi + R nu has covariance r I whatever R.
This is the multiplicative EKF (Markley 2003) rather than a complementary filter: its gain follows
from the stated noise levels instead of hand-set crossover frequencies, it estimates the gyro bias
with the same update, and a missing sample simply lets the covariance grow.
"""

from __future__ import annotations

import numpy as np

from sandbox.core.jit import jit
from sandbox.estimation import so3


@jit
def propagate_covariance(P, R, s, tau, qa, qb):
    """P <- Phi P Phi^T + Q with Phi = [[I, M], [0, I]], M = s tau R (module docstring).

    With P = [[A, B], [B^T, C]] in 3x3 blocks: A <- A + M B^T + B M^T + M C M^T, B <- B + M C,
    C <- C. Each new entry of A reads only its own old entry, B and C, and each of B only its own
    and C, so both are updated in place (A first, while B is still the old one)."""
    st = s * tau
    for i in range(3):
        for j in range(i, 3):
            acc = P[i, j]
            for k in range(3):
                acc += st * (R[i, k] * P[j, 3 + k] + P[i, 3 + k] * R[j, k])  # M B^T + B M^T
                for m in range(3):
                    acc += st * st * R[i, k] * P[3 + k, 3 + m] * R[j, m]  # M C M^T
            P[i, j] = acc
            P[j, i] = acc
    for i in range(3):
        for j in range(3):
            acc = P[i, 3 + j]
            for k in range(3):
                acc += st * R[i, k] * P[3 + k, 3 + j]  # M C
            P[i, 3 + j] = acc
            P[3 + j, i] = acc
    # + Q
    for i in range(3):
        P[i, i] += qa + qb * tau**3 / 3.0
        P[3 + i, 3 + i] += qb * tau
        for j in range(3):
            c = s * qb * tau * tau / 2.0 * R[i, j]
            P[i, 3 + j] += c
            P[3 + j, i] += c


@jit
def update(R, beta, P, R_meas, r):
    """Fuse one attitude measurement R_meas (noise variance r per axis) into (R, beta, P).

    z = log(R_meas R^T), H = [I 0], S = A + r I, K = P H^T S^-1 = [A; B^T] S^-1,
    R <- exp([K_phi z]_x) R, beta <- beta + K_beta z,
    P <- P - K H P = P - K [A B] (the optimal-gain form, 108 products instead of the Joseph form's
    432), then symmetrised: that keeps it symmetric and positive also for r = 0 (tested)."""
    rrt = np.empty((3, 3))
    so3.matmul_bt(R_meas, R, rrt)
    z = np.empty(3)
    so3.log(rrt, z)
    s = np.empty((3, 3))
    for i in range(3):
        for j in range(3):
            s[i, j] = P[i, j] + (r if i == j else 0.0)
    s_inv = np.empty((3, 3))
    so3.inv3_sym(s, s_inv)
    k = np.empty((6, 3))
    for i in range(6):
        for j in range(3):
            k[i, j] = P[i, 0] * s_inv[0, j] + P[i, 1] * s_inv[1, j] + P[i, 2] * s_inv[2, j]
    so3.rotate_left(R, k[0, 0] * z[0] + k[0, 1] * z[1] + k[0, 2] * z[2],
                    k[1, 0] * z[0] + k[1, 1] * z[1] + k[1, 2] * z[2],
                    k[2, 0] * z[0] + k[2, 1] * z[1] + k[2, 2] * z[2], rrt)
    so3.orthonormalise(rrt)
    so3.copy3(rrt, R)
    for i in range(3):
        beta[i] += k[3 + i, 0] * z[0] + k[3 + i, 1] * z[1] + k[3 + i, 2] * z[2]
    # P - K (H P): H P is P's first three rows, read before any of them is overwritten
    hp = np.empty((3, 6))
    for i in range(3):
        for j in range(6):
            hp[i, j] = P[i, j]
    for i in range(6):
        for j in range(6):
            P[i, j] -= k[i, 0] * hp[0, j] + k[i, 1] * hp[1, j] + k[i, 2] * hp[2, j]
    so3.symmetrise(P)


@jit
def rotate_by_rate(R, rate, tau, out):
    """out = R exp([rate tau]_x): R carried over tau at a constant body rate."""
    so3.rotate_right(R, rate[0] * tau, rate[1] * tau, rate[2] * tau, out)
