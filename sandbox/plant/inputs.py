"""The plant's inputs for one control step: what the actuators deliver plus the external
disturbances and the aerodynamic drag, as body-frame wrenches (compiled).

Frames (sandbox/disturbances/sources.py): Delta_x0 and Delta_xi are world forces, Delta_R0 and
Delta_Ri body moments. World forces are rotated into each body with its attitude at the start of
the control step (zero-order hold), so the plant can apply everything in body frames at the centres
of mass and the wrench does not depend on where a body moves within the step.

The disturbance row is (Delta_x0, Delta_R0, Delta_x1..n, Delta_R1..n), unscaled as the sources
sample it; `scales` holds the sources' live channel factors (payload force, payload moment,
quadrotor force, quadrotor moment), applied here so the logged row is what acted.
"""

from __future__ import annotations

import numpy as np

from sandbox.core.jit import jit


@jit
def scaled_disturbances(raw, scales, out):
    """out = raw with each channel multiplied by its live scale (the row that acts and is logged)."""
    n = (raw.shape[0] - 6) // 6
    for c in range(3):
        out[c] = raw[c] * scales[0]
        out[3 + c] = raw[3 + c] * scales[1]
    for k in range(3 * n):
        out[6 + k] = raw[6 + k] * scales[2]
        out[6 + 3 * n + k] = raw[6 + 3 * n + k] * scales[3]


@jit
def plant_wrenches(table, R0, R, dist, quad_aero, payload_aero, applied, out, thrust, moment):
    """out (S, n + 1, 6), S = 1 or the physics steps of the control step: row 0 the payload
    [R0^T Delta_x0 + drag, Delta_R0 + drag]; row 1 + i quadrotor i: the actuator's body wrench
    table[k, i] (thrust along z and the moment) plus R_i^T Delta_xi, Delta_Ri and its drag, all
    body frame. With S = 1 only the actuator's first row is used (its rows are equal: `wrench`).
    thrust (n,), moment (n, 3) get what the actuator applied in its last physics step (the log)."""
    n = thrust.shape[0]
    for c in range(3):
        world = R0[0, c] * dist[0] + R0[1, c] * dist[1] + R0[2, c] * dist[2]
        for k in range(out.shape[0]):
            out[k, 0, c] = world + payload_aero[c]
            out[k, 0, 3 + c] = dist[3 + c] + payload_aero[3 + c]
    for i in range(n):
        f = 6 + 3 * i
        m = 6 + 3 * n + 3 * i
        thrust[i] = applied[i, 0]
        for c in range(3):
            moment[i, c] = applied[i, 1 + c]
            push = R[i, 0, c] * dist[f] + R[i, 1, c] * dist[f + 1] + R[i, 2, c] * dist[f + 2]
            for k in range(out.shape[0]):
                out[k, 1 + i, c] = table[k, i, c] + push + quad_aero[i, c]
                out[k, 1 + i, 3 + c] = table[k, i, 3 + c] + dist[m + c] + quad_aero[i, 3 + c]


@jit
def payload_wrench(F_d, M_d, R0, q, rho, dist, out):
    """out (n + 1, 6) for a plant without quadrotors (payload-only): row 0 the payload, driven by the
    first level's wrench plus the disturbances Eq. 1 puts on it: Delta_x0, Delta_R0 and each
    quadrotor's disturbance component along its cable Delta_xi^par = (q_i q_i^T) Delta_xi, with its
    moment [rho_i]x R0^T Delta_xi^par. Rows 1..n are zero (there are no quadrotor bodies)."""
    n = q.shape[0]
    force = F_d + dist[0:3]
    torque = M_d + dist[3:6]
    for i in range(n):
        d = dist[6 + 3 * i: 9 + 3 * i]
        par = (q[i, 0] * d[0] + q[i, 1] * d[1] + q[i, 2] * d[2]) * q[i]
        force = force + par
        b = np.empty(3)
        for c in range(3):
            b[c] = R0[0, c] * par[0] + R0[1, c] * par[1] + R0[2, c] * par[2]
        torque[0] += rho[i, 1] * b[2] - rho[i, 2] * b[1]
        torque[1] += rho[i, 2] * b[0] - rho[i, 0] * b[2]
        torque[2] += rho[i, 0] * b[1] - rho[i, 1] * b[0]
    out[:, :] = 0.0
    for c in range(3):
        out[0, c] = R0[0, c] * force[0] + R0[1, c] * force[1] + R0[2, c] * force[2]
        out[0, 3 + c] = torque[c]
