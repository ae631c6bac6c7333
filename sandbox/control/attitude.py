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

    def desired_rotation(self, u) -> tuple:
        """R_c = [b1c, b2c, b3c] as 3 row tuples, with b3c along u."""
        b3 = v3.scale(1.0 / max(v3.norm(u), 1e-9), u)
        b2 = v3.cross(b3, self.b1d)
        b2 = v3.scale(1.0 / max(v3.norm(b2), 1e-9), b2)
        b1 = v3.cross(b2, b3)
        return tuple(zip(b1, b2, b3))  # rows of the matrix whose columns are b1, b2, b3

    @staticmethod
    def rotation_error(R, R_c) -> tuple:
        """e_R = (R_c^T R - R^T R_c)^vee / 2."""
        return v3.vee_antisym(v3.mat_t_mat(R_c, R))

    def control(self, i: int, u, R, Omega) -> tuple[float, tuple, tuple]:
        """Thrust f_i = u_i . R_i e3, moment M_i and attitude error e_Ri of quadrotor i."""
        R_c = self.desired_rotation(u)
        e_R = self.rotation_error(R, R_c)
        J = self.J[i]
        J_Om = (J[0] * Omega[0], J[1] * Omega[1], J[2] * Omega[2])
        gyro = v3.cross(Omega, J_Om)
        e_Om = Omega  # Omega_c = 0 ...
        if self.rate_feedforward:
            # ... unless asked: R_c_dot = R_c [Omega_c]x, so Omega_c ~ vee(R_c_prev^T R_c) / dt, and
            # e_Omega = Omega - R^T R_c Omega_c (Lee 2010); its derivative term is left out (noisy).
            prev, self._R_c_prev[i] = self._R_c_prev[i], R_c
            if prev is not None:
                Om_c = v3.scale(1.0 / self.dt, v3.vee_antisym(v3.mat_t_mat(prev, R_c)))
                e_Om = v3.sub(Omega, v3.mat_t_vec(R, v3.mat_vec(R_c, Om_c)))
        moment = tuple(J[k] * (-self.kR[k] * e_R[k] - self.kOmega[k] * e_Om[k]) + gyro[k] for k in range(3))
        thrust = u[0] * R[0][2] + u[1] * R[1][2] + u[2] * R[2][2]  # u . R e3 (third column)
        return thrust, moment, e_R
