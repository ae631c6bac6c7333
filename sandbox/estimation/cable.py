"""Cable direction q_i and its rate omega_i from the estimated poses (no measurement of its own).

With d_i = x0 + R0 rho_i - x_i, the vector from quadrotor i to its attachment point,

    q_i = d_i / |d_i|
    d_i_dot = v0 + R0 (Omega0 x rho_i) - v_i
    q_i_dot = (I - q_i q_i^T) d_i_dot / |d_i|,   so   omega_i = q_i x q_i_dot = q_i x d_i_dot / |d_i|

the definitions the plants' read-out uses (sandbox/plant), so noiseless poses give the plant's q_i
and omega_i exactly, slack cable or not. The filtering is that of the poses they come from: the
Kalman filters of x0, v0, x_i, v_i and of R0, Omega0 (docs/reference/sensing-and-estimation.md says why no
separate filter on q_i is added).
"""

from __future__ import annotations

import math

from sandbox.core.jit import jit


@jit
def cable_state(x0, v0, R0, Omega0, x, v, rho, q, omega):
    """q (n, 3) and omega (n, 3) from the payload pose and twist and the quadrotor positions and
    velocities (world frame; Omega0 in the payload frame, rho (n, 3) in the payload frame)."""
    n = x.shape[0]
    for i in range(n):
        r0, r1, r2 = rho[i, 0], rho[i, 1], rho[i, 2]
        # Omega0 x rho in the payload frame; R0 takes both it and rho to the world frame
        c0 = Omega0[1] * r2 - Omega0[2] * r1
        c1 = Omega0[2] * r0 - Omega0[0] * r2
        c2 = Omega0[0] * r1 - Omega0[1] * r0
        d0 = x0[0] + R0[0, 0] * r0 + R0[0, 1] * r1 + R0[0, 2] * r2 - x[i, 0]
        d1 = x0[1] + R0[1, 0] * r0 + R0[1, 1] * r1 + R0[1, 2] * r2 - x[i, 1]
        d2 = x0[2] + R0[2, 0] * r0 + R0[2, 1] * r1 + R0[2, 2] * r2 - x[i, 2]
        u0 = v0[0] + R0[0, 0] * c0 + R0[0, 1] * c1 + R0[0, 2] * c2 - v[i, 0]  # d_dot
        u1 = v0[1] + R0[1, 0] * c0 + R0[1, 1] * c1 + R0[1, 2] * c2 - v[i, 1]
        u2 = v0[2] + R0[2, 0] * c0 + R0[2, 1] * c1 + R0[2, 2] * c2 - v[i, 2]
        inv = 1.0 / math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
        q0, q1, q2 = d0 * inv, d1 * inv, d2 * inv
        q[i, 0], q[i, 1], q[i, 2] = q0, q1, q2
        omega[i, 0] = (q1 * u2 - q2 * u1) * inv
        omega[i, 1] = (q2 * u0 - q0 * u2) * inv
        omega[i, 2] = (q0 * u1 - q1 * u0) * inv
