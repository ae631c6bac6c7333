"""Synthetic true-state trajectories for the sensing and estimation tests, analytic to the last bit
(no plant): every derivative is written in closed form, and q_i, omega_i come from the pose geometry
as the plants define them.

- `circle`: the payload on a horizontal circle with a yaw oscillation and a small roll, the
  quadrotors hanging from it at fixed cable directions in the payload frame (a rigid formation),
  each also tilting and yawing on its own.
- `polynomial`: every position a polynomial of degree <= order - 1 in t, the payload turning at a
  constant body rate: the motions that the constant-velocity (order 2) or constant-acceleration
  (order 3) filter models exactly. The quadrotors' attitudes still oscillate (the gyro follows
  them). Cable lengths are not held constant here (the estimator does not assume them).
"""

from __future__ import annotations

import numpy as np

from sandbox.core.conventions import expm_so3, rot_x, rot_z, vee
from sandbox.core.state import state_layout

N = 3
RHO = np.array([[0.5 * np.cos(a), 0.5 * np.sin(a), 0.1] for a in 2 * np.pi * np.arange(N) / N])
LENGTH = 1.0
CABLE_ANGLE = np.deg2rad(30.0)


def _stack(rx, ry, rz):
    return np.stack([rx, ry, rz], axis=-1)


def _quad_attitudes(t: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    """R_i(t) = Rz(psi_i) exp([theta_i n_i]_x), psi_i and theta_i sinusoids: a yaw of +-6 deg and a
    tilt of +-4.6 deg at 0.5-1.5 Hz."""
    R = np.empty((t.size, n, 3, 3))
    W = np.empty((t.size, n, 3))
    for i in range(n):
        axis = np.array([np.cos(1.3 * i + 0.4), np.sin(1.3 * i + 0.4), 0.0])
        f1, f2 = 0.5 + 0.3 * i, 1.0 + 0.25 * i
        psi = 0.3 * i + 0.1 * np.sin(2 * np.pi * f1 * t)
        psi_dot = 0.1 * 2 * np.pi * f1 * np.cos(2 * np.pi * f1 * t)
        th = 0.08 * np.sin(2 * np.pi * f2 * t + i)
        th_dot = 0.08 * 2 * np.pi * f2 * np.cos(2 * np.pi * f2 * t + i)
        b = expm_so3(th[:, None] * axis)
        R[:, i] = np.stack([rot_z(p) for p in psi]) @ b
        # R = A B: Omega = B^T omega_A + omega_B, omega_A = psi_dot e3, omega_B = theta_dot n
        W[:, i] = np.einsum("kji,kj->ki", b, psi_dot[:, None] * np.array([0.0, 0.0, 1.0])) + th_dot[:, None] * axis
    return R, W


def _cables(x0, v0, R0, W0, x, v, rho):
    """q_i, omega_i from the geometry (sandbox.estimation.cable, the plants' read-out)."""
    d = x0[:, None] + np.einsum("kab,ib->kia", R0, rho) - x
    dd = v0[:, None] + np.einsum("kab,kib->kia", R0, np.cross(W0[:, None], rho[None])) - v
    dist = np.linalg.norm(d, axis=-1, keepdims=True)
    q = d / dist
    return q, np.cross(q, dd) / dist


def _rows(t, x0, v0, R0, W0, x, v, R, W, rho) -> np.ndarray:
    n = x.shape[1]
    q, omega = _cables(x0, v0, R0, W0, x, v, rho)
    k = t.size
    parts = [x0, v0, R0.reshape(k, 9), W0, x.reshape(k, -1), v.reshape(k, -1), R.reshape(k, -1), W.reshape(k, -1),
             q.reshape(k, -1), omega.reshape(k, -1), np.zeros((k, n)), np.zeros((k, n))]
    rows = np.concatenate(parts, axis=1)
    assert rows.shape[1] == state_layout(n).size
    return rows


def circle(t: np.ndarray, n: int = N, rho: np.ndarray = RHO) -> np.ndarray:
    """(K, size) true state rows: radius 1 m, period 10 s, yaw +-10 deg at 1/6 Hz, roll +-3 deg at 0.4 Hz."""
    w = 2 * np.pi / 10.0
    x0 = _stack(np.cos(w * t), np.sin(w * t), 1.5 + 0 * t)
    v0 = _stack(-w * np.sin(w * t), w * np.cos(w * t), 0 * t)
    wy, wr = 2 * np.pi / 6.0, 2 * np.pi * 0.4
    psi, psi_dot = np.deg2rad(10) * np.sin(wy * t), np.deg2rad(10) * wy * np.cos(wy * t)
    phi, phi_dot = np.deg2rad(3) * np.sin(wr * t), np.deg2rad(3) * wr * np.cos(wr * t)
    rz = np.stack([rot_z(a) for a in psi])
    rx = np.stack([rot_x(a) for a in phi])
    R0 = rz @ rx
    # R0 = Rz(psi) Rx(phi): Omega0 = Rx^T psi_dot e3 + phi_dot e1
    W0 = np.einsum("kji,kj->ki", rx, psi_dot[:, None] * np.array([0.0, 0.0, 1.0])) + phi_dot[:, None] * np.array(
        [1.0, 0.0, 0.0])
    # cable i hangs at CABLE_ANGLE outward in the payload frame: x_i = x0 + R0 (rho_i - l q_b,i)
    out = rho[:, :2] / np.linalg.norm(rho[:, :2], axis=1, keepdims=True)
    qb = np.column_stack([-np.sin(CABLE_ANGLE) * out, -np.cos(CABLE_ANGLE) * np.ones(n)])
    arm = rho - LENGTH * qb  # (n, 3) payload frame
    x = x0[:, None] + np.einsum("kab,ib->kia", R0, arm)
    v = v0[:, None] + np.einsum("kab,kib->kia", R0, np.cross(W0[:, None], arm[None]))
    R, W = _quad_attitudes(t, n)
    return _rows(t, x0, v0, R0, W0, x, v, R, W, rho)


def polynomial(t: np.ndarray, order: int, n: int = N, rho: np.ndarray = RHO) -> np.ndarray:
    """Positions of degree order - 1 in t; the payload at the constant body rate (0.2, -0.1, 0.3) rad/s."""
    rng = np.random.default_rng(1234)
    # c[b, m] multiplies t^m: velocities up to 0.3 m/s, accelerations up to 0.2 m/s^2
    c = rng.uniform(-1.0, 1.0, (n + 1, order, 3)) * np.array([0.0, 0.3, 0.1])[:order, None]
    c[:, 0] += np.vstack([[0.0, 0.0, 1.5], 1.5 * rho * [1, 1, 0] + [0, 0, 2.4]])
    pos = sum(c[None, :, m] * t[:, None, None] ** m for m in range(order))
    vel = sum(m * c[None, :, m] * t[:, None, None] ** (m - 1) for m in range(1, order))
    W0c = np.array([0.2, -0.1, 0.3])
    R0 = rot_z(0.4) @ expm_so3(t[:, None] * W0c)
    W0 = np.tile(W0c, (t.size, 1))
    R, W = _quad_attitudes(t, n)
    return _rows(t, pos[:, 0], vel[:, 0], R0, W0, pos[:, 1:], vel[:, 1:], R, W, rho)


def check_rows(rows: np.ndarray, t: np.ndarray, n: int = N) -> float:
    """Largest violation of R_dot = R [Omega]_x and x_dot = v by central differences (the test of
    this file's own derivatives): returns max |error| over rotations and positions."""
    lay = state_layout(n)
    ch = lay.unpack(rows)
    dt = t[1] - t[0]
    err = 0.0
    for R, W in ((ch["R0"][:, None], ch["Omega0"][:, None]), (ch["R"], ch["Omega"])):
        rel = np.swapaxes(R[:-2], -1, -2) @ R[2:]
        w = vee(rel - np.swapaxes(rel, -1, -2)) / 2 / (2 * dt)
        err = max(err, float(np.abs(w - W[1:-1]).max()))
    for x, v in ((ch["x0"], ch["v0"]), (ch["x"], ch["v"])):
        err = max(err, float(np.abs((x[2:] - x[:-2]) / (2 * dt) - v[1:-1]).max()))
    return err


def run(rows: np.ndarray, sensing, estimation, control_hz: int = 500, seed: int = 0, n: int = N,
        rho: np.ndarray = RHO, initial: np.ndarray | None = None, noise_scale: float = 1.0, edit=None):
    """Drive sensors and estimator over the truth rows, as the runner will: per step k,
    measurements = sensors.measure(k, truth_k); estimate_k = estimator.estimate(truth_k, measurements).
    `edit(k, measurements)` may change the measurements first (a test's blackout).
    Returns (estimate rows, sensors, estimator)."""
    from sandbox.estimation import build_estimator
    from sandbox.sensing import build_sensors

    layout = state_layout(n)
    sensors = build_sensors(sensing, layout, control_hz, seed)
    estimator = build_estimator(estimation, sensing, layout, control_hz, rho, rows[0] if initial is None else initial)
    sensors.noise_scale = noise_scale
    out = np.empty_like(rows)
    for k, truth in enumerate(rows):
        m = sensors.measure(k, truth)
        if edit is not None:
            edit(k, m)
        out[k] = estimator.estimate(truth, m)
    return out, sensors, estimator
