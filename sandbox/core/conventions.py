"""The one home of the project's conventions.

- SI units everywhere (m, s, kg, N, N m, rad). Degrees appear only in scenario files and reports,
  and are converted at the config boundary.
- World frame ENU with e3 pointing up; gravity acts along -e3 (the paper's Eq. 1 convention).
- R maps body coordinates to world coordinates; angular velocities Omega are in the body frame
  (R_dot = R [Omega]_x, Eq. 1).
- q_i is the unit vector from quadrotor i to its attachment point C_i (Table I), so
  x_i = x0 + R0 rho_i - l_i q_i.
- Quaternions: PyBullet uses (x, y, z, w); Viser uses (w, x, y, z). Convert only with the
  functions below, and only at those two boundaries.

All helpers accept stacked inputs with shape (..., 3) or (..., 3, 3), so one code path serves one
body or n of them (state is held as (n, 3) arrays).
"""

from __future__ import annotations

import numpy as np

E3 = np.array([0.0, 0.0, 1.0])
STANDARD_GRAVITY = 9.81  # m/s^2, the value Lee 2018 and the paper use


_NEXT = np.array([1, 2, 0])
_PREV = np.array([2, 0, 1])


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a x b over the last axis. On tiny arrays np.cross costs about nine times as much as four
    `take`s (~37 us against ~4 us): per-call overhead, not size, dominates at (n, 3)."""
    return a.take(_NEXT, -1) * b.take(_PREV, -1) - a.take(_PREV, -1) * b.take(_NEXT, -1)


def hat(v: np.ndarray) -> np.ndarray:
    """Skew-symmetric map [v]_x with [v]_x w = v x w (Table I)."""
    v = np.asarray(v, dtype=float)
    out = np.zeros(v.shape[:-1] + (3, 3))
    out[..., 0, 1] = -v[..., 2]
    out[..., 0, 2] = v[..., 1]
    out[..., 1, 0] = v[..., 2]
    out[..., 1, 2] = -v[..., 0]
    out[..., 2, 0] = -v[..., 1]
    out[..., 2, 1] = v[..., 0]
    return out


_VEE_PLUS = np.array([7, 2, 3])  # flat indices of m21, m02, m10
_VEE_MINUS = np.array([5, 6, 1])  # m12, m20, m01


def vee(m: np.ndarray) -> np.ndarray:
    """Inverse of `hat` (Table I). It takes the antisymmetric part, so vee(A) = vee((A - A^T) / 2)
    for any A, and round-off in a near-skew matrix does not matter."""
    flat = m.reshape(m.shape[:-2] + (9,))
    return 0.5 * (flat.take(_VEE_PLUS, -1) - flat.take(_VEE_MINUS, -1))


def expm_so3(w: np.ndarray) -> np.ndarray:
    """Rotation exp([w]_x) (Rodrigues), for stacked rotation vectors w (..., 3)."""
    w = np.asarray(w, dtype=float)
    theta = np.linalg.norm(w, axis=-1)[..., None, None]
    k = hat(w)
    small = theta < 1e-8
    safe = np.where(small, 1.0, theta)
    a = np.where(small, 1.0 - theta**2 / 6.0, np.sin(safe) / safe)
    b = np.where(small, 0.5 - theta**2 / 24.0, (1.0 - np.cos(safe)) / safe**2)
    return np.eye(3) + a * k + b * (k @ k)


def rot_x(angle):
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]], dtype=float)


def rot_y(angle):
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]], dtype=float)


def rot_z(angle):
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]], dtype=float)


def rotation_from_rpy(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """R = Rz(yaw) Ry(pitch) Rx(roll), the usual aerospace Z-Y-X order."""
    return rot_z(yaw) @ rot_y(pitch) @ rot_x(roll)


def rpy_from_matrix(r: np.ndarray) -> np.ndarray:
    """(roll, pitch, yaw) of R = Rz(yaw) Ry(pitch) Rx(roll), for stacked rotations (..., 3, 3)."""
    roll = np.arctan2(r[..., 2, 1], r[..., 2, 2])
    pitch = -np.arcsin(np.clip(r[..., 2, 0], -1.0, 1.0))
    yaw = np.arctan2(r[..., 1, 0], r[..., 0, 0])
    return np.stack([roll, pitch, yaw], axis=-1)


def rotation_angle(r_a: np.ndarray, r_b: np.ndarray) -> np.ndarray:
    """Angle (rad) of the relative rotation r_a^T r_b, stable near 0 and pi."""
    rel = np.swapaxes(r_a, -1, -2) @ r_b
    cos = np.clip((np.trace(rel, axis1=-2, axis2=-1) - 1.0) / 2.0, -1.0, 1.0)
    sin = np.linalg.norm(vee(rel - np.swapaxes(rel, -1, -2)), axis=-1) / 2.0
    return np.arctan2(sin, cos)


def quat_xyzw_from_matrix(r: np.ndarray) -> np.ndarray:
    """PyBullet (x, y, z, w) quaternion of one rotation matrix (Shepperd's method, w >= 0)."""
    r = np.asarray(r, dtype=float)
    tr = np.trace(r)
    if tr > 0:
        s = 2.0 * np.sqrt(tr + 1.0)
        q = [(r[2, 1] - r[1, 2]) / s, (r[0, 2] - r[2, 0]) / s, (r[1, 0] - r[0, 1]) / s, 0.25 * s]
    elif r[0, 0] > r[1, 1] and r[0, 0] > r[2, 2]:
        s = 2.0 * np.sqrt(1.0 + r[0, 0] - r[1, 1] - r[2, 2])
        q = [0.25 * s, (r[0, 1] + r[1, 0]) / s, (r[0, 2] + r[2, 0]) / s, (r[2, 1] - r[1, 2]) / s]
    elif r[1, 1] > r[2, 2]:
        s = 2.0 * np.sqrt(1.0 + r[1, 1] - r[0, 0] - r[2, 2])
        q = [(r[0, 1] + r[1, 0]) / s, 0.25 * s, (r[1, 2] + r[2, 1]) / s, (r[0, 2] - r[2, 0]) / s]
    else:
        s = 2.0 * np.sqrt(1.0 + r[2, 2] - r[0, 0] - r[1, 1])
        q = [(r[0, 2] + r[2, 0]) / s, (r[1, 2] + r[2, 1]) / s, 0.25 * s, (r[1, 0] - r[0, 1]) / s]
    quat = np.array(q)
    quat /= np.linalg.norm(quat)
    return quat if quat[3] >= 0 else -quat


def quat_wxyz_from_xyzw(q: np.ndarray) -> np.ndarray:
    """Viser's (w, x, y, z) order from PyBullet's (x, y, z, w)."""
    q = np.asarray(q, dtype=float)
    return np.concatenate([q[..., 3:4], q[..., 0:3]], axis=-1)


def quat_wxyz_from_matrix(r: np.ndarray) -> np.ndarray:
    return quat_wxyz_from_xyzw(quat_xyzw_from_matrix(r))
