"""Aerodynamic wrenches of one control step, compiled with numba (equations: docs/reference/actuation-and-wind.md).

Computed once per control step from the state at its start and held over its physics steps.
All wrenches are [force(3), moment(3)] in each body's own frame at its centre of mass.

- Body drag, quadratic on the air-relative velocity v_a = R^T (v - w) (body frame), per body axis:
      F = -|v_a| c * v_a,   c_k = 1/2 rho C_D,k A_k           (RotorPy's parasitic drag)
- Rotor drag at hub j (position r_j), linear in the hub's air-relative velocity:
      v_j = v_a + Omega x r_j,   H_j = -w_j diag(k_d, k_d, k_z) v_j,   M += r_j x H_j   (RotorPy)
- Downwash: quadrotor i's wake is a round turbulent jet along a_i = -R_i e3. Momentum theory
  gives the fully contracted wake of a rotor disk area A carrying thrust T: area A/2, speed
  U_0 = sqrt(2 T / (rho A)) (so T = rho (A/2) U_0^2), diameter d_0 = sqrt(2 A / pi). At axial
  distance s > 0 and radius rr from the axis (Pope, Turbulent Flows, 2000, Sec. 5.1):
      U_c(s) = U_0 min(1, B d_0 / s),   r_half(s) = max(sqrt(ln 2 / 2) d_0, S s),
      u(s, rr) = U_c(s) exp(-ln 2 (rr / r_half)^2),
  added along a_i to the air velocity of every other body. Near the rotor the Gaussian's width
  makes its momentum flux rho U_0^2 pi r_half^2 / (2 ln 2) equal T; far from it, with Pope's
  B = 5.8 and S = 0.094, the flux is 86 % of T. The jet is sampled at the body's centre.
"""

from __future__ import annotations

import math

import numpy as np

from sandbox.core.jit import jit
from sandbox.aero.wind import wind_at


@jit
def add_downwash(x, R, thrust, targets, rho, disk_area, decay, spread, air, skip_self):
    """air[b] += the wakes of every quadrotor i at targets[b] (targets[b] is quadrotor b itself for
    b < skip_self, whose own wake is left out). x, R, thrust: the n quadrotors' positions,
    attitudes and collective thrusts."""
    d0 = math.sqrt(2.0 * disk_area / math.pi)
    core = decay * d0  # end of the potential core
    ln2 = math.log(2.0)
    near_half = math.sqrt(0.5 * ln2) * d0  # the Gaussian that carries the thrust's momentum
    for i in range(x.shape[0]):
        if not thrust[i] > 0.0:
            continue
        u0 = math.sqrt(2.0 * thrust[i] / (rho * disk_area))
        ax, ay, az = -R[i, 0, 2], -R[i, 1, 2], -R[i, 2, 2]  # a_i = -R_i e3
        for b in range(targets.shape[0]):
            if b == i and b < skip_self:
                continue
            rx = targets[b, 0] - x[i, 0]
            ry = targets[b, 1] - x[i, 1]
            rz = targets[b, 2] - x[i, 2]
            s = rx * ax + ry * ay + rz * az  # distance down the jet axis
            if s <= 0.0:
                continue
            px, py, pz = rx - s * ax, ry - s * ay, rz - s * az
            radius_sq = px * px + py * py + pz * pz
            centre = u0 if s <= core else u0 * core / s
            half = max(near_half, spread * s)
            u = centre * math.exp(-ln2 * radius_sq / (half * half))
            air[b, 0] += u * ax
            air[b, 1] += u * ay
            air[b, 2] += u * az


@jit
def body_drag(v, R, air, c, force):
    """force (3,) = -|v_a| c * v_a in the body frame, v_a = R^T (v - air)."""
    dx, dy, dz = v[0] - air[0], v[1] - air[1], v[2] - air[2]
    va0 = R[0, 0] * dx + R[1, 0] * dy + R[2, 0] * dz
    va1 = R[0, 1] * dx + R[1, 1] * dy + R[2, 1] * dz
    va2 = R[0, 2] * dx + R[1, 2] * dy + R[2, 2] * dz
    speed = math.sqrt(va0 * va0 + va1 * va1 + va2 * va2)
    force[0] = -speed * c[0] * va0
    force[1] = -speed * c[1] * va1
    force[2] = -speed * c[2] * va2
    return va0, va1, va2


# Layout of `coefficients` (one array, so one argument to dispatch): drag c = 1/2 rho C_D A per body
# axis of a quadrotor, then of the payload; rotor drag k_d, k_z; downwash on (1) or off (0), rho,
# rotor disk area, Pope's B and S.
C_QUAD, C_PAYLOAD, K_D, K_Z, DOWNWASH, RHO, DISK_AREA, DECAY, SPREAD = 0, 3, 6, 7, 8, 9, 10, 11, 12
COEFFICIENTS = 13


@jit
def aero_step(t, x, v, R, Omega, x0, v0, R0, thrust, rotor_speeds, frame, speed, gusts, lines, coefficients, hubs,
              wrench, air):
    """One control step for n quadrotors and the payload, from the state at its start.

    Inputs: quadrotors x, v, Omega (n, 3), R (n, 3, 3); payload x0, v0 (3,), R0 (3, 3); thrust (n,)
    N; rotor_speeds (n, 4) rad/s; the wind field (wind.py: frame, speed, gusts, lines);
    coefficients (layout above); hubs (4, 3) body frame. Outputs, in place: wrench (n + 1, 6),
    body frames, the quadrotors then the payload; air (2, n + 1, 3), world frame: [0] the wind at
    each body, [1] the air velocity there (wind plus downwash)."""
    n = x.shape[0]
    c = coefficients
    for b in range(n + 1):
        p = x[b] if b < n else x0
        air[0, b, 0], air[0, b, 1], air[0, b, 2] = wind_at(t, p[0], p[1], p[2], frame, speed, gusts, lines)
    air[1] = air[0]
    if c[DOWNWASH] > 0.0:
        targets = np.empty((n + 1, 3))
        targets[:n] = x
        targets[n] = x0
        add_downwash(x, R, thrust, targets, c[RHO], c[DISK_AREA], c[DECAY], c[SPREAD], air[1], n)
    force = np.empty(3)
    for i in range(n):
        va0, va1, va2 = body_drag(v[i], R[i], air[1, i], c[C_QUAD:C_QUAD + 3], force)
        mx, my, mz = 0.0, 0.0, 0.0
        wx, wy, wz = Omega[i, 0], Omega[i, 1], Omega[i, 2]
        for j in range(hubs.shape[0]):
            rx, ry, rz = hubs[j, 0], hubs[j, 1], hubs[j, 2]
            # hub velocity relative to the air: v_a + Omega x r_j
            vx = va0 + wy * rz - wz * ry
            vy = va1 + wz * rx - wx * rz
            vz = va2 + wx * ry - wy * rx
            w = rotor_speeds[i, j]
            hx, hy, hz = -w * c[K_D] * vx, -w * c[K_D] * vy, -w * c[K_Z] * vz
            force[0] += hx
            force[1] += hy
            force[2] += hz
            mx += ry * hz - rz * hy  # r_j x H_j
            my += rz * hx - rx * hz
            mz += rx * hy - ry * hx
        wrench[i, 0], wrench[i, 1], wrench[i, 2] = force[0], force[1], force[2]
        wrench[i, 3], wrench[i, 4], wrench[i, 5] = mx, my, mz
    body_drag(v0, R0, air[1, n], c[C_PAYLOAD:C_PAYLOAD + 3], force)
    wrench[n, 0], wrench[n, 1], wrench[n, 2] = force[0], force[1], force[2]
    wrench[n, 3], wrench[n, 4], wrench[n, 5] = 0.0, 0.0, 0.0
