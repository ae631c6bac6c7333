"""Cable level of Lee 2018 (Sec. IV-C): from desired cable forces mu_id to each quadrotor's thrust
vector u_i, compiled and vectorised over the cables.

With q_i the unit vector from quadrotor i to its attachment point and a_i the acceleration of that
point plus g e3 (Eq. 2), the quadrotor must supply
    u_i_par  = mu_i + m_i l_i |omega_i|^2 q_i + m_i (q_i q_i^T) a_i          (Eq. 2, ENU sign)
    u_i_perp = m_i l_i [q_i]x (-kq e_qi - kw e_wi - (q_i . w_id) q_i_dot - [q_i]x^2 w_id_dot)
               - m_i [q_i]x^2 a_i                                             (Lee 2018, Sec. IV-C)
with mu_i = (q_i q_i^T) mu_id, e_qi = q_id x q_i, e_wi = omega_i + [q_i]x^2 omega_id and
q_id = -mu_id / |mu_id| (the + sign of Eq. 2: docs/reference/equations.md#a1-the-sign-of-eq-2).
Because -[q]x^2 = I - q q^T, the sum simplifies to
    u_i = mu_i + m_i a_i + m_i l_i (|omega_i|^2 q_i + q_i x c_i),
    c_i = -kq e_qi - kw e_wi - (q_i . omega_id) q_i_dot - [q_i]x^2 omega_id_dot.

Choices, each documented in docs/results/reproduction.md with its evidence:
- `cable.max_direction_rate` (rad/s, 0 = off) limits how fast the commanded direction q_id may
  turn: it moves toward -mu_id / |mu_id| along the great circle by at most that rate times dt per
  step, and pulls with |mu_id| along it. A wrench that swings q_id faster than a quadrotor can
  follow (a tension falling toward zero under a lifting gust) then asks for a reachable motion.
- omega_id (`cable.omega_feedforward`): `none` (zero) or `difference`, the rotation that moved q_id
  in the last step, q_id,prev x q_id / dt (of the raw direction it makes the group A baseline
  diverge in 0.23 s: it differentiates the wrench's noise). omega_id_dot is zero. There is no
  analytic omega_id: one from the first level's closed-loop wrench rate diverges every group in
  0.2-0.7 s (docs/results/reproduction.md).
- a_i uses the reference payload accelerations (x0d_ddot, and the body-frame reference angular
  acceleration), not measured ones, which would need differentiated velocities
  (docs/reference/equations.md#a6-the-derivatives-the-cable-and-attitude-levels-take).
- `cable.max_correction` (rad/s^2, 0 = off) saturates |c_i| as a vector: a commanded tension near
  zero makes q_id swing fast, and an unsaturated correction then asks the quadrotor for an
  acceleration no vehicle has (docs/results/reproduction.md, the allocation's failure chain).
"""

from __future__ import annotations

import math

import numpy as np

from sandbox.core.jit import jit
from sandbox.control.linalg import cross
from sandbox.control.slots import Slots

# ---- scalar parameters of the cable level, cp[...]
_params = Slots()
KQ = _params.next()  # kq, the direction gain
KW = _params.next()  # kw, the angular-velocity gain
MAX_CORRECTION = _params.next()  # rad/s^2, the bound on |c_i| (0 = off)
G_CABLE = _params.next()  # g, in a_i (Eq. 2)
MAX_DIRECTION_RATE = _params.next()  # rad/s, how fast q_id may turn (0 = off)
OMEGA_FF = _params.next()  # 1: omega_id from the last step's turn of q_id; 0: omega_id = 0
DT_CABLE = _params.next()  # s, the control step
N_CABLE_PARAMS = _params.count


@jit
def attachment_acceleration(R0, Omega0, a0_ref, Omega_dot_body, rho, g):
    """a_i = x0_ddot + g e3 + R0 [Omega0]x^2 rho_i - R0 [rho_i]x Omega0_dot   (Eq. 2), (n, 3)."""
    n = rho.shape[0]
    a = np.empty((n, 3))
    base = a0_ref.copy()
    base[2] += g
    for i in range(n):
        body = cross(Omega0, cross(Omega0, rho[i])) + cross(Omega_dot_body, rho[i])
        for r in range(3):
            a[i, r] = base[r] + (R0[r, 0] * body[0] + R0[r, 1] * body[1] + R0[r, 2] * body[2])
    return a


@jit
def limited_direction(q_prev, q_raw, max_angle):
    """q_raw, or q_prev turned toward it along the great circle by max_angle (rad) if it is further."""
    c = q_prev[0] * q_raw[0] + q_prev[1] * q_raw[1] + q_prev[2] * q_raw[2]
    if c >= math.cos(max_angle):
        return q_raw
    axis = cross(q_prev, q_raw)
    size = math.sqrt(axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2])
    if size < 1e-12:  # opposite directions: any great circle; keep the last one (rare: a full flip)
        return q_prev.copy()
    axis = (1.0 / size) * axis
    return math.cos(max_angle) * q_prev + math.sin(max_angle) * cross(axis, q_prev)  # Rodrigues, axis ⟂ q_prev


@jit
def thrust_vectors(mu_d, q, omega, a, m, ml, cp, q_d_prev):
    """u_i (n, 3), e_qi (n, 3) and the commanded direction q_id (n, 3) for every cable (module
    docstring); m (n,) and ml (n,) are m_i and m_i l_i. q_d_prev (n, 3) holds the last commanded
    directions (updated in place; zeros: none yet, the raw direction is taken)."""
    n = q.shape[0]
    u = np.empty((n, 3))
    e_q = np.empty((n, 3))
    directions = np.empty((n, 3))
    rate_limited = cp[MAX_DIRECTION_RATE] > 0.0
    for i in range(n):
        mu = mu_d[i]
        qi = q[i]
        w = omega[i]
        pull = math.sqrt(mu[0] * mu[0] + mu[1] * mu[1] + mu[2] * mu[2])
        q_d = (-1.0 / max(pull, 1e-9)) * mu  # q_id = -mu_id / |mu_id|
        wd = np.zeros(3)
        started = q_d_prev[i, 0] != 0.0 or q_d_prev[i, 1] != 0.0 or q_d_prev[i, 2] != 0.0
        if rate_limited and started:
            q_d = limited_direction(q_d_prev[i], q_d, cp[MAX_DIRECTION_RATE] * cp[DT_CABLE])
            mu = -pull * q_d  # the same pull along the direction the quadrotor can follow
        if cp[OMEGA_FF] != 0.0 and started:
            wd = (1.0 / cp[DT_CABLE]) * cross(q_d_prev[i], q_d)  # omega_id: the turn of the last step
        q_d_prev[i] = q_d
        directions[i] = q_d
        along = qi[0] * mu[0] + qi[1] * mu[1] + qi[2] * mu[2]
        mu_par = along * qi  # mu_i = (q_i q_i^T) mu_id
        e_q[i] = cross(q_d, qi)  # e_qi = q_id x q_i
        e_w = w + cross(qi, cross(qi, wd))  # e_wi = omega_i + [q_i]x^2 omega_id
        c = -cp[KQ] * e_q[i] + -cp[KW] * e_w
        if wd[0] != 0.0 or wd[1] != 0.0 or wd[2] != 0.0:
            q_dot = cross(w, qi)
            c = c - (qi[0] * wd[0] + qi[1] * wd[1] + qi[2] * wd[2]) * q_dot  # - (q_i . omega_id) q_i_dot
        if cp[MAX_CORRECTION] > 0.0:
            size = math.sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2])
            if size > cp[MAX_CORRECTION]:
                c = (cp[MAX_CORRECTION] / size) * c  # saturated as a vector: its direction is kept
        ww = w[0] * w[0] + w[1] * w[1] + w[2] * w[2]
        swing = ww * qi + cross(qi, c)  # |omega_i|^2 q_i + q_i x c_i
        u[i] = (mu_par + m[i] * a[i]) + ml[i] * swing
    return u, e_q, directions
