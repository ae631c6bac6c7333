"""Geometric attitude control of each quadrotor on SO(3) (Lee, Leok & McClamroch 2010), vectorised.

The thrust vector u_i from the cable level fixes the desired body z axis b3c = u_i / |u_i|; a yaw
direction b1d completes R_ci. Thrust is the projection f_i = u_i . R_i e3, so a tilted vehicle
does not over-push while it turns. The commanded angular velocity and acceleration of R_ci are
taken as zero by default: the attitude loop (about 50 rad/s) is much faster than the cable loop
above it. `attitude.rate_feedforward: true` adds Omega_c from a first difference of R_c (group A
baseline: 2.87 deg RMS instead of 2.92).
Moments are J_i (-kR e_R - kOmega e_Omega) + Omega x J Omega, with per-axis gains in 1/s^2, 1/s.
"""

from __future__ import annotations

import math

import numpy as np

from sandbox.control import vec3 as v3


class AttitudeControl:
    def __init__(self, inertia_diag, kR, kOmega, yaw_rad: float, rate_feedforward: bool = False, dt: float = 0.0):
        self.J = np.asarray(inertia_diag, dtype=float).tolist()  # n diagonals
        self.kR = [float(v) for v in kR]
        self.kOmega = [float(v) for v in kOmega]
        self.b1d = (math.cos(yaw_rad), math.sin(yaw_rad), 0.0)
        self.rate_feedforward = bool(rate_feedforward)
        self.dt = float(dt)
        self._R_c_prev: list = [None] * len(self.J)

    def desired_axes(self, u) -> tuple:
        """b1c, b2c, b3c: the columns of R_c, with b3c along u and b1c toward the yaw direction.
        On floats, in the order of the vec3 calls it replaces (n calls per control step)."""
        u0, u1, u2 = u
        k = 1.0 / max(math.sqrt(u0 * u0 + u1 * u1 + u2 * u2), 1e-9)
        z0, z1, z2 = k * u0, k * u1, k * u2  # b3 = u / |u|
        x0, x1, x2 = self.b1d
        y0, y1, y2 = z1 * x2 - z2 * x1, z2 * x0 - z0 * x2, z0 * x1 - z1 * x0  # b3 x b1d
        k = 1.0 / max(math.sqrt(y0 * y0 + y1 * y1 + y2 * y2), 1e-9)
        y0, y1, y2 = k * y0, k * y1, k * y2  # b2, normalised
        return (y1 * z2 - y2 * z1, y2 * z0 - y0 * z2, y0 * z1 - y1 * z0), (y0, y1, y2), (z0, z1, z2)  # b1 = b2 x b3

    def desired_rotation(self, u) -> tuple:
        """R_c as 3 row tuples."""
        return tuple(zip(*self.desired_axes(u)))

    @staticmethod
    def rotation_error(R, R_c) -> tuple:
        """e_R = (R_c^T R - R^T R_c)^vee / 2."""
        return v3.vee_antisym(v3.mat_t_mat(R_c, R))

    def control(self, i: int, u, R, Omega) -> tuple[float, tuple, tuple]:
        """Thrust f_i = u_i . R_i e3, moment M_i and attitude error e_Ri of quadrotor i."""
        b1, b2, b3 = self.desired_axes(u)
        (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = R
        # (R_c^T R)_ij = b_i . c_j with c_j the columns of R, so (rotation_error)
        # e_R = (b3.c2 - b2.c3, b1.c3 - b3.c1, b2.c1 - b1.c2) / 2, the dot products written out
        (p0, p1, p2), (s0, s1, s2), (t0, t1, t2) = b1, b2, b3
        e_R = (0.5 * ((t0 * r01 + t1 * r11 + t2 * r21) - (s0 * r02 + s1 * r12 + s2 * r22)),
               0.5 * ((p0 * r02 + p1 * r12 + p2 * r22) - (t0 * r00 + t1 * r10 + t2 * r20)),
               0.5 * ((s0 * r00 + s1 * r10 + s2 * r20) - (p0 * r01 + p1 * r11 + p2 * r21)))
        J = self.J[i]
        w0, w1, w2 = Omega
        j0, j1, j2 = J[0] * w0, J[1] * w1, J[2] * w2
        gyro = (w1 * j2 - w2 * j1, w2 * j0 - w0 * j2, w0 * j1 - w1 * j0)  # Omega x J Omega
        e_Om = Omega  # Omega_c = 0 ...
        if self.rate_feedforward:
            # ... unless asked: R_c_dot = R_c [Omega_c]x, so Omega_c ~ vee(R_c_prev^T R_c) / dt, and
            # e_Omega = Omega - R^T R_c Omega_c (Lee 2010); its derivative term is left out (noisy).
            R_c = tuple(zip(b1, b2, b3))
            prev, self._R_c_prev[i] = self._R_c_prev[i], R_c
            if prev is not None:
                Om_c = v3.scale(1.0 / self.dt, v3.vee_antisym(v3.mat_t_mat(prev, R_c)))
                e_Om = v3.sub(Omega, v3.mat_t_vec(R, v3.mat_vec(R_c, Om_c)))
        kR, kW = self.kR, self.kOmega
        moment = (J[0] * (-kR[0] * e_R[0] - kW[0] * e_Om[0]) + gyro[0],
                  J[1] * (-kR[1] * e_R[1] - kW[1] * e_Om[1]) + gyro[1],
                  J[2] * (-kR[2] * e_R[2] - kW[2] * e_Om[2]) + gyro[2])
        thrust = u[0] * r02 + u[1] * r12 + u[2] * r22  # u . R e3 (third column)
        return thrust, moment, e_R
