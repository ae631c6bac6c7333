"""First level of the geometric control: the payload wrench {F_d, M_d}.

Eq. numbers are those the paper's LaTeX source compiles to (docs/equations.md maps them to the
numbers used in the issues). This module implements the "existing geometric control" as the
comparison in the paper's Section V uses it: Eqs. 8-9 with the estimates m0_bar, J0_bar held at the
reference values m0', J0' and no networks (phi_bar = 0), plus the integral compensations of
Eqs. 14-17 (shared notes, ambiguity 6). The adaptive-neuro controller subclasses it and lets the
estimates and networks move.

The paper defines the first level element by element ("the j-th element", Notation 1), and so does
this code: per-axis quantities are Python lists of three floats indexed by j. That is also the fast
form here, since one numpy call on a 3-vector costs about a microsecond.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from sandbox.control.lyapunov import solve_lyapunov, translational_lambda
from sandbox.control import vec3 as v3

AXES = range(3)


@dataclass
class PayloadReference:
    """One sample of the payload reference as float lists (see sandbox.references.Reference)."""

    x: list
    v: list
    a: list
    R: tuple  # 3 row lists
    Omega: list  # body frame of the reference
    Omega_dot: list

    @classmethod
    def from_row(cls, r: list) -> "PayloadReference":
        """From a row in REFERENCE_FIELDS order: x, v, a, R (row-major), Omega, Omega_dot."""
        return cls(x=r[0:3], v=r[3:6], a=r[6:9], R=(r[9:12], r[12:15], r[15:18]), Omega=r[18:21],
                   Omega_dot=r[21:24])


@dataclass
class FirstLevelTerms:
    """Everything the first level computed this step, for the cable level and for the log."""

    F_d: tuple
    M_d: tuple
    e_x: tuple
    e_v: tuple
    e_R: tuple
    e_Omega: tuple
    Omega_dot_ref_body: tuple  # R0^T R0d Omega0d_dot


@dataclass
class IntegralState:
    delta_x0: list = field(default_factory=lambda: [0.0, 0.0, 0.0])  # world frame
    delta_R0: list = field(default_factory=lambda: [0.0, 0.0, 0.0])  # payload body frame
    delta_xi: list | None = None  # n 3-vectors, world frame, before the q q^T projection


class GeometricFirstLevel:
    def __init__(self, cfg, rho: np.ndarray, gravity: float):
        self.rho = np.asarray(rho, dtype=float).tolist()
        self.n = len(self.rho)
        self.g = float(gravity)
        self.m_ref = float(cfg.reference.payload_mass_kg)  # m0'
        self.J_ref = [float(v) for v in cfg.reference.payload_inertia_kgm2]  # diag J0'
        gains = cfg.payload
        self.kp = [float(v) for v in gains.kp]
        self.kd = [float(v) for v in gains.kd]
        self.kR = float(gains.kR)
        self.kOmega = float(gains.kOmega)
        self.gyroscopic = bool(gains.gyroscopic_compensation)
        # P_j from the Lyapunov equation Lambda_j^T P_j + P_j Lambda_j = -Q_j (Sec. IV-B).
        self.P = np.stack([
            solve_lyapunov(translational_lambda(self.kp[j], self.kd[j]), np.diag(gains.Q[j])) for j in AXES
        ])
        # Only P_j B = (P_j[0,1], P_j[1,1]) is ever used: B = (0, 1)^T.
        self.PB = [(float(self.P[j, 0, 1]), float(self.P[j, 1, 1])) for j in AXES]
        integ = cfg.integral
        self.integral_on = bool(integ.enabled)
        self.h_x0, self.h_R0, self.h_xi = float(integ.h_x0), float(integ.h_R0), float(integ.h_xi)
        self.m_bar = [self.m_ref] * 3  # estimates, fixed at m0' here (Eq. 8)
        self.J_bar = list(self.J_ref)  # fixed at J0' here (Eq. 9)
        self.integral = IntegralState(delta_xi=[(0.0, 0.0, 0.0)] * self.n)

    # Networks and adaptation belong to the adaptive-neuro controller; the existing control has none.
    def phi_x(self, j: int, e_x: float, e_v: float) -> float:
        return 0.0

    def phi_R(self, j: int, e_R: float, e_Omega: float) -> float:
        return 0.0

    def phi_x_values(self) -> list:
        """The network outputs phi_bar_x of the last step, for the log."""
        return [0.0, 0.0, 0.0]

    def phi_R_values(self) -> list:
        return [0.0, 0.0, 0.0]

    def adapt(self, s_x: list, e_Omega: list, U_x: list, U_R: list, dt: float) -> None:
        pass

    def compute(self, st, ref: PayloadReference, dt: float) -> FirstLevelTerms:
        """st: StateLists of the measured state; ref: the reference sample as float lists."""
        R0, Om = st.R0, st.Omega0
        RtRd = v3.mat_t_mat(R0, ref.R)
        e_R = v3.vee_antisym(v3.mat_t_mat(ref.R, R0))  # (R0d^T R0 - R0^T R0d)^vee / 2
        Om_ref = v3.mat_vec(RtRd, ref.Omega)  # R0^T R0d Omega0d
        Om_dot_ref = v3.mat_vec(RtRd, ref.Omega_dot)  # R0^T R0d Omega0d_dot
        e_x = v3.sub(st.x0, ref.x)  # Notation 1
        e_v = v3.sub(st.v0, ref.v)
        e_Om = v3.sub(Om, Om_ref)
        coupling = v3.cross(Om, Om_ref)  # [Omega0]x R0^T R0d Omega0d, in Eq. 9

        s_x, U_x, U_R = [0.0] * 3, [0.0] * 3, [0.0] * 3
        for j in AXES:
            s_x[j] = self.PB[j][0] * e_x[j] + self.PB[j][1] * e_v[j]  # E_xj^T P_j B
            gravity = self.g if j == 2 else 0.0  # g delta_j3
            U_x[j] = self.m_bar[j] * (-self.kp[j] * e_x[j] - self.kd[j] * e_v[j] + ref.a[j] + gravity
                                      - self.phi_x(j, e_x[j], e_v[j]))  # Eq. 8
            U_R[j] = self.J_bar[j] * (-self.kR * e_R[j] - self.kOmega * e_Om[j] - coupling[j] + Om_dot_ref[j]
                                      - self.phi_R(j, e_R[j], e_Om[j]))  # Eq. 9
        if self.gyroscopic:  # Lee 2018's Omega x J Omega, optional (not in Eq. 9 as printed)
            U_R = list(v3.add(U_R, v3.cross(Om, [self.J_bar[j] * Om[j] for j in AXES])))

        ig = self.integral
        F_d = v3.sub(U_x, ig.delta_x0)  # Eq. 14, first two terms
        M_d = v3.sub(U_R, ig.delta_R0)  # Eq. 15, first two terms
        # The sums over i of Eqs. 14-15, on floats in the order of operations of the vec3 calls
        # named in the comments (n times per step; the calls cost more than their arithmetic).
        (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = R0
        f0, f1, f2 = F_d
        m0, m1, m2 = M_d
        for (q0, q1, q2), (d0, d1, d2), (h0, h1, h2) in zip(st.q, ig.delta_xi, self.rho):
            k = q0 * d0 + q1 * d1 + q2 * d2
            p0, p1, p2 = k * q0, k * q1, k * q2  # Delta_bar_xi^par = (q q^T) Delta_bar_xi
            f0, f1, f2 = f0 - p0, f1 - p1, f2 - p2  # Eq. 14, sum over i
            b0 = r00 * p0 + r10 * p1 + r20 * p2  # R0^T Delta^par (mat_t_vec)
            b1 = r01 * p0 + r11 * p1 + r21 * p2
            b2 = r02 * p0 + r12 * p1 + r22 * p2
            # Eq. 15, - [rho_i]x R0^T Delta^par (cross)
            m0, m1, m2 = m0 - (h1 * b2 - h2 * b1), m1 - (h2 * b0 - h0 * b2), m2 - (h0 * b1 - h1 * b0)
        F_d, M_d = (f0, f1, f2), (m0, m1, m2)

        if self.integral_on:
            self._integrate(s_x, e_Om, R0, st.q, dt)
        self.adapt(s_x, e_Om, U_x, U_R, dt)
        return FirstLevelTerms(F_d, M_d, e_x, e_v, e_R, e_Om, Om_dot_ref)

    def _integrate(self, s_x: list, e_Om, R0, q, dt: float) -> None:
        """Explicit Euler on the integral compensations at the control rate."""
        ig = self.integral
        ig.delta_x0 = [ig.delta_x0[j] + dt * self.h_x0 / self.m_ref * s_x[j] for j in AXES]  # Eq. 16
        ig.delta_R0 = [ig.delta_R0[j] + dt * self.h_R0 / self.J_ref[j] * e_Om[j] for j in AXES]  # Eq. 16
        # Eq. 17. Its second term is read as R0 [rho_i]x J0'^-1 e_Omega, the order the Lyapunov proof
        # needs (shared notes, ambiguity 3). Its third term, [q_i]x (e_wi + c_q e_qi), is dropped:
        # (q q^T)[q]x = 0 identically, so it contributes nothing after the projection.
        j0, j1, j2 = [e_Om[j] / self.J_ref[j] for j in AXES]  # J0'^-1 e_Omega
        k = 1.0 / self.m_ref
        t0, t1, t2 = k * s_x[0], k * s_x[1], k * s_x[2]  # sum_j u_j E_xj^T P_j B / m0'
        (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = R0
        h_xi = self.h_xi
        # per cable, on floats in the order of the vec3 calls it replaces (as in `compute`):
        # inner = translational - R0 ([rho_i]x J0'^-1 e_Omega); rate = h_xi (q q^T) inner
        updated = []
        for (q0, q1, q2), (h0, h1, h2), (d0, d1, d2) in zip(q, self.rho, ig.delta_xi):
            c0, c1, c2 = h1 * j2 - h2 * j1, h2 * j0 - h0 * j2, h0 * j1 - h1 * j0
            i0 = t0 - (r00 * c0 + r01 * c1 + r02 * c2)
            i1 = t1 - (r10 * c0 + r11 * c1 + r12 * c2)
            i2 = t2 - (r20 * c0 + r21 * c1 + r22 * c2)
            g = h_xi * (q0 * i0 + q1 * i1 + q2 * i2)
            updated.append((d0 + dt * (g * q0), d1 + dt * (g * q1), d2 + dt * (g * q2)))
        ig.delta_xi = updated
