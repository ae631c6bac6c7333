"""Lee 2018's equations of motion of n quadrotors carrying a rigid payload on massless inextensible
cables (the paper's Eq. 1 without phi), as one pure function of the state: the analytic plant's
right-hand side.

Derivation (ENU, e3 up). Cable i pulls quadrotor i with T_i q_i and the payload with -T_i q_i:

    m_i x_i''        = u_i - m_i g e3 + T_i q_i,      u_i = R_i (f_i e3 + R_i^T Delta_xi)
    M x0''           = -M g e3 - sum T_i q_i + Delta_x0
    J Omega0' + Omega0 x J Omega0 = -sum T_i s_i + M0,   s_i = rho_i x R0^T q_i

With x_i'' = x0'' + R0 (Omega0'^ + Omega0^2) rho_i - l_i q_i'' and q_i . q_i'' = -|omega_i|^2, the
component along q_i gives the tension as an affine function of the payload accelerations,

    T_i = m_i q_i . x0'' + m_i s_i . Omega0' + k_i,
    k_i = m_i q_i . (g e3 + R0 Omega0^2 rho_i) + m_i l_i |omega_i|^2 - q_i . u_i,

so the payload's accelerations solve one symmetric positive-definite 6x6 system
(diag(M I, J) + sum m_i G_i G_i^T) [x0''; Omega0'] = [-M g e3 + Delta_x0; M0 - Omega0 x J Omega0] - sum k_i G_i
with G_i = [q_i, s_i]. The component normal to q_i gives the cable's angular acceleration
omega_i' = q_i x (a_i - u_i / m_i) / l_i with a_i = x0'' + g e3 + R0 (Omega0'^ + Omega0^2) rho_i
(the paper's Eq. 1 and a_i in Eq. 2). The attitudes follow R' = R [Omega]x (Eq. 1) and each
quadrotor's J_i Omega_i' = M_i - Omega_i x J_i Omega_i (Eq. 1, diagonal J_i).

The arithmetic is on Python floats: for n = 3 it costs about half of the same equations in numpy
over (n, 3) arrays, whose ~85 calls of ~1 us each dominate (docs/reference/analytic-plant.md).

State layout (a flat list): x_c, v_c (3 each), q_i, omega_i (3n each), the n + 1 rotations R0,
R_1..R_n (9 each, row-major), the n + 1 body rates Omega0, Omega_1..Omega_n (3 each).
"""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class Model:
    """Constant parameters, as floats and lists (the payload is the composite body of analytic.py)."""

    n: int
    g: float
    mass: list  # m_i, quadrotor (with its half rod)
    length: list  # l_i
    rho: list  # rho_i from the composite centre of mass, payload frame
    quad_inertia: list  # diagonals of J_i
    bodies: list  # 6x6 rows of diag(M I, J)
    J: list  # 3x3 rows of the composite payload inertia
    gravity: tuple  # -M g e3


@dataclass(frozen=True)
class Inputs:
    """Held inputs, each in its body frame."""

    quad_force: list  # n 3-vectors: thrust along e3 plus R_i^T Delta_xi
    quad_moment: list  # n 3-vectors
    payload_force: tuple  # at the payload's own centre of mass
    payload_moment: tuple  # about the composite centre of mass


def dynamics(v: list, md: Model, inp: Inputs) -> tuple[list, list, list]:
    """(the state derivative, the tensions T_i, the accelerations a_i) at state v."""
    n, g = md.n, md.g
    qo, wo, Ro = 6, 6 + 3 * n, 6 + 6 * n
    Oo = Ro + 9 * (n + 1)
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = v[Ro:Ro + 9]
    w0, w1, w2 = v[Oo:Oo + 3]
    ww = w0 * w0 + w1 * w1 + w2 * w2
    (J00, J01, J02), (J10, J11, J12), (J20, J21, J22) = md.J
    h0, h1, h2 = J00 * w0 + J01 * w1 + J02 * w2, J10 * w0 + J11 * w1 + J12 * w2, J20 * w0 + J21 * w1 + J22 * w2
    f0, f1, f2 = inp.payload_force
    m0, m1, m2 = inp.payload_moment
    # right-hand side [-M g e3 + R0 F0; M0 - Omega0 x J Omega0] - sum k_i G_i, and the matrix
    A = [row[:] for row in md.bodies]
    rhs = [r00 * f0 + r01 * f1 + r02 * f2 + md.gravity[0], r10 * f0 + r11 * f1 + r12 * f2 + md.gravity[1],
           r20 * f0 + r21 * f1 + r22 * f2 + md.gravity[2],
           m0 - (w1 * h2 - w2 * h1), m1 - (w2 * h0 - w0 * h2), m2 - (w0 * h1 - w1 * h0)]
    cables = []
    for i in range(n):
        q0, q1, q2 = v[qo + 3 * i: qo + 3 * i + 3]
        o0, o1, o2 = v[wo + 3 * i: wo + 3 * i + 3]
        a00, a01, a02, a10, a11, a12, a20, a21, a22 = v[Ro + 9 * (i + 1): Ro + 9 * (i + 2)]
        F0, F1, F2 = inp.quad_force[i]
        p0, p1, p2 = md.rho[i]
        m, l = md.mass[i], md.length[i]
        u = (a00 * F0 + a01 * F1 + a02 * F2, a10 * F0 + a11 * F1 + a12 * F2, a20 * F0 + a21 * F1 + a22 * F2)
        b0, b1, b2 = r00 * q0 + r10 * q1 + r20 * q2, r01 * q0 + r11 * q1 + r21 * q2, r02 * q0 + r12 * q1 + r22 * q2
        d = p0 * w0 + p1 * w1 + p2 * w2
        c = (w0 * d - p0 * ww, w1 * d - p1 * ww, w2 * d - p2 * ww)  # [Omega0]x^2 rho_i, payload frame
        k = (m * (g * q2 + (b0 * c[0] + b1 * c[1] + b2 * c[2]) + l * (o0 * o0 + o1 * o1 + o2 * o2))
             - (q0 * u[0] + q1 * u[1] + q2 * u[2]))
        G = (q0, q1, q2, p1 * b2 - p2 * b1, p2 * b0 - p0 * b2, p0 * b1 - p1 * b0)  # [q_i, rho_i x R0^T q_i]
        for a in range(6):  # upper triangle of sum m_i G_i G_i^T
            mG, row = m * G[a], A[a]
            rhs[a] -= G[a] * k
            for b in range(a, 6):
                row[b] += mG * G[b]
        cables.append((G, k, u, c))
    x0, x1, x2, e0, e1, e2 = _cholesky_solve(A, rhs)  # x_c'' and Omega0'
    q_dot: list[float] = []
    omega_dot: list[float] = []
    tension: list[float] = []
    accel: list[tuple[float, float, float]] = []
    for i, (G, k, u, c) in enumerate(cables):
        q0, q1, q2 = G[0], G[1], G[2]
        o0, o1, o2 = v[wo + 3 * i: wo + 3 * i + 3]
        p0, p1, p2 = md.rho[i]
        m, l = md.mass[i], md.length[i]
        tension.append(m * (q0 * x0 + q1 * x1 + q2 * x2 + G[3] * e0 + G[4] * e1 + G[5] * e2) + k)
        t0, t1, t2 = (e1 * p2 - e2 * p1) + c[0], (e2 * p0 - e0 * p2) + c[1], (e0 * p1 - e1 * p0) + c[2]
        a_i = (x0 + (r00 * t0 + r01 * t1 + r02 * t2), x1 + (r10 * t0 + r11 * t1 + r12 * t2),
               x2 + (r20 * t0 + r21 * t1 + r22 * t2) + g)  # a_i (Eq. 2)
        accel.append(a_i)
        z0, z1, z2 = a_i[0] - u[0] / m, a_i[1] - u[1] / m, a_i[2] - u[2] / m
        omega_dot += ((q1 * z2 - q2 * z1) / l, (q2 * z0 - q0 * z2) / l, (q0 * z1 - q1 * z0) / l)  # Eq. 1
        q_dot += (o1 * q2 - o2 * q1, o2 * q0 - o0 * q2, o0 * q1 - o1 * q0)  # q_i' = omega_i x q_i
    R_dot: list[float] = []
    for body in range(n + 1):  # R' = R [Omega]x: row k of it is r_k x Omega
        W0, W1, W2 = v[Oo + 3 * body: Oo + 3 * body + 3]
        for k in range(Ro + 9 * body, Ro + 9 * body + 9, 3):
            x, y, z = v[k], v[k + 1], v[k + 2]
            R_dot += (y * W2 - z * W1, z * W0 - x * W2, x * W1 - y * W0)
    Omega_dot = [e0, e1, e2]
    for i in range(n):  # J_i Omega_i' = M_i - Omega_i x J_i Omega_i (Eq. 1)
        W0, W1, W2 = v[Oo + 3 * (i + 1): Oo + 3 * (i + 2)]
        j0, j1, j2 = md.quad_inertia[i]
        M0, M1, M2 = inp.quad_moment[i]
        Omega_dot += ((M0 - (W1 * j2 * W2 - W2 * j1 * W1)) / j0, (M1 - (W2 * j0 * W0 - W0 * j2 * W2)) / j1,
                      (M2 - (W0 * j1 * W1 - W1 * j0 * W0)) / j2)
    return v[3:6] + [x0, x1, x2] + q_dot + omega_dot + R_dot + Omega_dot, tension, accel


def _cholesky_solve(A: list, b: list) -> list:
    """x with A x = b, A symmetric positive definite given by its upper triangle (A[i][j], i <= j)."""
    n = len(b)
    L = [[0.0] * n for _ in range(n)]
    for i in range(n):
        for j in range(i + 1):
            s = A[j][i]
            for k in range(j):
                s -= L[i][k] * L[j][k]
            L[i][j] = math.sqrt(s) if i == j else s / L[j][j]
    y = [0.0] * n
    for i in range(n):
        s = b[i]
        for k in range(i):
            s -= L[i][k] * y[k]
        y[i] = s / L[i][i]
    x = [0.0] * n
    for i in range(n - 1, -1, -1):
        s = y[i]
        for k in range(i + 1, n):
            s -= L[k][i] * x[k]
        x[i] = s / L[i][i]
    return x
