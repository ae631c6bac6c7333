"""The runner's own per-step arithmetic, compiled: the divergence check and the log row."""

from __future__ import annotations

import math

from sandbox.core.jit import jit
from sandbox.core.state import state_views

# divergence codes (Runner words the reason)
OK, NON_FINITE, POSITION, ATTITUDE, TILT = 0, 1, 2, 3, 4


@jit
def divergence(state, ref, thrust, moment, max_position_error, min_attitude_cos, min_tilt_cos):
    """(code, value, index): the first failed check, in this order: a NaN or Inf anywhere in the
    state or the command; the payload position error (value: m); the payload attitude error
    (value: the geodesic angle, deg); a quadrotor's tilt b3 . e3 (index: which; value: deg)."""
    for k in range(state.shape[0]):
        if not math.isfinite(state[k]):
            return NON_FINITE, 0.0, -1
    for i in range(thrust.shape[0]):
        if not math.isfinite(thrust[i]):
            return NON_FINITE, 0.0, i
        for c in range(3):
            if not math.isfinite(moment[i, c]):
                return NON_FINITE, 0.0, i
    dx, dy, dz = state[0] - ref[0], state[1] - ref[1], state[2] - ref[2]
    error = math.sqrt(dx * dx + dy * dy + dz * dz)
    if error > max_position_error:
        return POSITION, error, -1
    # tr(R0d^T R0) = sum of elementwise products; the geodesic angle passes the bound when
    # (tr - 1) / 2 < cos(bound): a payload turned over has not "completed" whatever its position.
    trace = 0.0
    for k in range(9):
        trace += state[6 + k] * ref[9 + k]
    cos = (trace - 1.0) / 2.0
    if cos < min_attitude_cos:
        return ATTITUDE, math.degrees(math.acos(max(-1.0, min(1.0, cos)))), -1
    n = thrust.shape[0]
    x0, v0, R0, Omega0, x, v, R, Omega, q, omega = state_views(state, n)
    for i in range(n):
        tilt_cos = R[i, 2, 2]  # b3 . e3
        if tilt_cos < min_tilt_cos:
            return TILT, math.degrees(math.acos(max(-1.0, min(1.0, tilt_cos)))), i
    return OK, 0.0, -1


@jit
def write_row(table, slot, t, parts):
    """table[slot] = (t, *parts concatenated): the log row, in the runner's group order."""
    table[slot, 0] = t
    k = 1
    for part in parts:
        m = part.shape[0]
        table[slot, k:k + m] = part
        k += m
