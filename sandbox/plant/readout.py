"""From what PyBullet reports to the state row, compiled.

PyBullet hands back tuples: per body its position, orientation quaternion (x, y, z, w), linear and
angular velocity (world frame), and per cable the constraint force. The plant copies them into one
flat `raw` array (the only per-step conversion), and `fill_state` computes the rest: rotation
matrices (Bullet's own formula, so they equal getMatrixFromQuaternion to the bit), body-frame
angular velocities, cable directions q_i, their rates omega_i, tensions and stretches.
"""

from __future__ import annotations

import math

import numpy as np

from sandbox.core.jit import jit

BODY_FIELDS = 13  # position 3, quaternion 4, linear velocity 3, angular velocity 3


@jit
def matrix_from_quaternion(x, y, z, w, out):
    """R (row-major, body -> world) of the unit quaternion (x, y, z, w), written in the order of
    Bullet's btMatrix3x3::setRotation so that the numbers are PyBullet's getMatrixFromQuaternion."""
    d = x * x + y * y + z * z + w * w
    s = 2.0 / d
    xs, ys, zs = x * s, y * s, z * s
    wx, wy, wz = w * xs, w * ys, w * zs
    xx, xy, xz = x * xs, x * ys, x * zs
    yy, yz, zz = y * ys, y * zs, z * zs
    out[0, 0], out[0, 1], out[0, 2] = 1.0 - (yy + zz), xy - wz, xz + wy
    out[1, 0], out[1, 1], out[1, 2] = xy + wz, 1.0 - (xx + zz), yz - wx
    out[2, 0], out[2, 1], out[2, 2] = xz - wy, yz + wx, 1.0 - (xx + yy)


@jit
def fill_state(raw, rho, length, broken, row):
    """The state row (sandbox.core.state.state_layout) from the raw PyBullet read-out.

    raw: (n + 1) bodies of BODY_FIELDS (payload first), then n constraint forces (3 each) of the
    cables' payload-end joints. getConstraintState gives the force in world coordinates with the
    sign of the force on the cable at C_i; a taut cable pulls the cable toward the payload, along
    +q_i, so tension = F . q_i (checked against a static hang); a rod in compression reads negative.
    A broken cable (its constraints removed) carries nothing."""
    n = rho.shape[0]
    R0 = np.empty((3, 3))
    matrix_from_quaternion(raw[3], raw[4], raw[5], raw[6], R0)
    x0, v0, w0 = raw[0:3], raw[7:10], raw[10:13]
    row[0:3] = x0
    row[3:6] = v0
    row[6:15] = R0.ravel()
    for c in range(3):  # Omega0 = R0^T omega_world (R_dot = R [Omega]x)
        row[15 + c] = R0[0, c] * w0[0] + R0[1, c] * w0[1] + R0[2, c] * w0[2]
    xs, vs, Rs, Oms = 18, 18 + 3 * n, 18 + 6 * n, 18 + 15 * n
    qs, oms, ts, ss = 18 + 18 * n, 18 + 21 * n, 18 + 24 * n, 18 + 25 * n
    R = np.empty((3, 3))
    for i in range(n):
        b = BODY_FIELDS * (i + 1)
        pos, lin, ang = raw[b:b + 3], raw[b + 7:b + 10], raw[b + 10:b + 13]
        matrix_from_quaternion(raw[b + 3], raw[b + 4], raw[b + 5], raw[b + 6], R)
        row[xs + 3 * i: xs + 3 * i + 3] = pos
        row[vs + 3 * i: vs + 3 * i + 3] = lin
        row[Rs + 9 * i: Rs + 9 * i + 9] = R.ravel()
        for c in range(3):
            row[Oms + 3 * i + c] = R[0, c] * ang[0] + R[1, c] * ang[1] + R[2, c] * ang[2]
        # rho_w = R0 rho_i; d = x0 + rho_w - x_i, the quadrotor-to-attachment vector
        rw0 = R0[0, 0] * rho[i, 0] + R0[0, 1] * rho[i, 1] + R0[0, 2] * rho[i, 2]
        rw1 = R0[1, 0] * rho[i, 0] + R0[1, 1] * rho[i, 1] + R0[1, 2] * rho[i, 2]
        rw2 = R0[2, 0] * rho[i, 0] + R0[2, 1] * rho[i, 1] + R0[2, 2] * rho[i, 2]
        dx = (x0[0] + rw0) - pos[0]
        dy = (x0[1] + rw1) - pos[1]
        dz = (x0[2] + rw2) - pos[2]
        dist = math.sqrt(dx * dx + dy * dy + dz * dz)
        inv = 1.0 / dist
        qx, qy, qz = inv * dx, inv * dy, inv * dz
        # relative velocity of the attachment point: v0 + w0 x rho_w - v_i
        ux = (v0[0] + (w0[1] * rw2 - w0[2] * rw1)) - lin[0]
        uy = (v0[1] + (w0[2] * rw0 - w0[0] * rw2)) - lin[1]
        uz = (v0[2] + (w0[0] * rw1 - w0[1] * rw0)) - lin[2]
        # q_dot = (rel_vel - (q . rel_vel) q) / dist; omega = q x q_dot
        s = qx * ux + qy * uy + qz * uz
        qdx, qdy, qdz = inv * (ux - s * qx), inv * (uy - s * qy), inv * (uz - s * qz)
        row[qs + 3 * i], row[qs + 3 * i + 1], row[qs + 3 * i + 2] = qx, qy, qz
        row[oms + 3 * i] = qy * qdz - qz * qdy
        row[oms + 3 * i + 1] = qz * qdx - qx * qdz
        row[oms + 3 * i + 2] = qx * qdy - qy * qdx
        if broken[i] != 0.0:
            row[ts + i] = 0.0
        else:
            f = BODY_FIELDS * (n + 1) + 3 * i
            row[ts + i] = raw[f] * qx + raw[f + 1] * qy + raw[f + 2] * qz
        row[ss + i] = dist - length[i]
