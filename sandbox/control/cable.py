"""Cable level of Lee 2018: from desired cable forces mu_id to each quadrotor's thrust vector u_i.

With q_i the unit vector from quadrotor i to its attachment point and a_i the acceleration of that
point plus g e3 (Eq. 2), the quadrotor must supply
    u_i_par  = mu_i + m_i l_i |omega_i|^2 q_i + m_i (q_i q_i^T) a_i        (Eq. 2; ENU sign, notes 1)
    u_i_perp = m_i l_i [q_i]x (-kq e_qi - kw e_wi) - m_i [q_i]x^2 a_i        (Lee 2018, omega_id = 0)
with mu_i = (q_i q_i^T) mu_id, e_qi = q_id x q_i, e_wi = omega_i + [q_i]x^2 omega_id and
q_id = -mu_id / |mu_id| (Sec. IV-A). Because -[q]x^2 = I - q q^T, the sum simplifies to
    u_i = mu_i + m_i a_i + m_i l_i (|omega_i|^2 q_i + q_i x (-kq e_qi - kw e_wi)).

Two simplifications, both documented choices:
- omega_id and its derivative are taken as zero: they need the derivative of mu_id, that is the jerk
  of the first level, which is noisy. Measured: a first difference of q_id at 500 Hz made the group A
  baseline diverge in 0.23 s, while without it the run completes.
- a_i uses the reference payload accelerations (x0d_ddot, and the body-frame reference angular
  acceleration), not measured ones, which would need differentiated velocities (notes, ambiguity 5).
"""

from __future__ import annotations

import math

import numpy as np



class CableDirectionControl:
    def __init__(self, quad_mass, cable_length, rho, kq: float, kw: float, gravity: float):
        self.m = [float(v) for v in quad_mass]
        self.ml = [float(m) * float(l) for m, l in zip(quad_mass, cable_length)]  # m_i l_i
        self.rho = np.asarray(rho, dtype=float).tolist()
        self.kq, self.kw, self.g = float(kq), float(kw), float(gravity)

    def attachment_acceleration(self, R0, Omega0, a0_ref, Omega_dot_body) -> list:
        """a_i = x0_ddot + g e3 + R0 [Omega0]x^2 rho_i - R0 [rho_i]x Omega0_dot   (Eq. 2)."""
        b0, b1, b2 = a0_ref[0], a0_ref[1], a0_ref[2] + self.g
        w0, w1, w2 = Omega0
        a0, a1, a2 = Omega_dot_body
        (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = R0
        out = []
        # per cable, on floats in the order of the vec3 calls it replaces:
        # body = Omega0 x (Omega0 x rho) + Omega_dot x rho; a_i = base + R0 body
        for p0, p1, p2 in self.rho:
            c0, c1, c2 = w1 * p2 - w2 * p1, w2 * p0 - w0 * p2, w0 * p1 - w1 * p0  # Omega0 x rho
            e0 = (w1 * c2 - w2 * c1) + (a1 * p2 - a2 * p1)
            e1 = (w2 * c0 - w0 * c2) + (a2 * p0 - a0 * p2)
            e2 = (w0 * c1 - w1 * c0) + (a0 * p1 - a1 * p0)
            out.append((b0 + (r00 * e0 + r01 * e1 + r02 * e2), b1 + (r10 * e0 + r11 * e1 + r12 * e2),
                        b2 + (r20 * e0 + r21 * e1 + r22 * e2)))
        return out

    def thrust_vector(self, i: int, mu_d, q, omega, a) -> tuple[tuple, tuple]:
        """u_i and e_qi for cable i.

        Written out on floats, in the order of operations of the vec3 calls in the comments (so the
        numbers are the same bit for bit): this runs n times per control step, and the ~13 helper
        calls it replaces cost more than their arithmetic (docs/performance.md)."""
        m0, m1, m2 = mu_d
        q0, q1, q2 = q
        w0, w1, w2 = omega
        # q_d = -mu_d / |mu_d|, the desired cable direction (Sec. IV-A)
        k = -1.0 / max(math.sqrt(m0 * m0 + m1 * m1 + m2 * m2), 1e-9)
        d0, d1, d2 = k * m0, k * m1, k * m2
        # mu_i = (q q^T) mu_id
        along = q0 * m0 + q1 * m1 + q2 * m2
        mu = (along * q0, along * q1, along * q2)
        e_q = (d1 * q2 - d2 * q1, d2 * q0 - d0 * q2, d0 * q1 - d1 * q0)  # e_q = q_d x q
        # -kq e_q - kw e_w with e_w = omega (omega_id = 0)
        kq, kw = -self.kq, -self.kw
        c0, c1, c2 = kq * e_q[0] + kw * w0, kq * e_q[1] + kw * w1, kq * e_q[2] + kw * w2
        # swing = |omega|^2 q + q x (-kq e_q - kw e_w)
        ww = w0 * w0 + w1 * w1 + w2 * w2
        s0, s1, s2 = ww * q0 + (q1 * c2 - q2 * c1), ww * q1 + (q2 * c0 - q0 * c2), ww * q2 + (q0 * c1 - q1 * c0)
        # u = mu + m a + m l swing
        m, ml = self.m[i], self.ml[i]
        u = ((mu[0] + m * a[0]) + ml * s0, (mu[1] + m * a[1]) + ml * s1, (mu[2] + m * a[2]) + ml * s2)
        return u, e_q
