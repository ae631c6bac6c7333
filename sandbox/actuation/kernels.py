"""The per-control-step kernels of both actuation models, compiled with numba.

Each takes the controller's commands for n quadrotors, f (n,) N and M (n, 3) N m (body frame), and
fills `table` (substeps, n, 6): row k is the body-frame wrench [force(3), moment(3)] the plant
holds over physics step k of the control step. The same source runs with NUMBA_DISABLE_JIT=1
(tests/unit/test_actuation.py compares the two).
"""

from __future__ import annotations

import numpy as np

from sandbox.core.jit import jit
from sandbox.actuation.mixer import mix


@jit
def body_wrench(applied, i, row):
    """Quadrotor i's body wrench [0, 0, f, M_x, M_y, M_z] from its applied [f, M] (thrust along body z)."""
    row[0] = 0.0
    row[1] = 0.0
    row[2] = applied[i, 0]
    row[3] = applied[i, 1]
    row[4] = applied[i, 2]
    row[5] = applied[i, 3]


@jit
def wrench_step(f, M, f_lo, f_hi, m_max, table, applied, reduced):
    """`wrench`: thrust and moment appear exactly, clipped to [f_lo, f_hi] and +-m_max per axis.

    The clip is written as the plant's `hold` writes it (`lo > x` then `hi < x`), so the numbers are
    the same for every input, NaN included. applied (n, 4) gets [f, M] as applied; reduced (n, 3)
    flags a clipped thrust, roll or pitch moment (tilt), and yaw moment."""
    n = f.shape[0]
    for i in range(n):
        thrust = f[i]
        clipped = False
        if f_lo > thrust:
            thrust = f_lo
            clipped = True
        if f_hi < thrust:
            thrust = f_hi
            clipped = True
        reduced[i, 0] = clipped
        applied[i, 0] = thrust
        tilt = False
        for axis in range(3):
            m = M[i, axis]
            hi = m_max[axis]
            lo = -hi
            clipped = False
            if lo > m:
                m = lo
                clipped = True
            if hi < m:
                m = hi
                clipped = True
            if axis < 2:
                tilt = tilt or clipped
            else:
                reduced[i, 2] = clipped
            applied[i, 1 + axis] = m
        reduced[i, 1] = tilt
    for k in range(table.shape[0]):
        for i in range(n):
            body_wrench(applied, i, table[k, i])


@jit
def rotor_step(f, M, w, A, B, u_lo, u_hi, tilt_first, motor, table, w_cmd, reduced, limit, applied):
    """`rotors`: mix (f, M) into speed commands w_cmd, then run the motors over the control step.

    w (n, 4) holds the rotor speeds at the start of the control step and is advanced in place to
    its end. The command is held over the control step, so each motor follows, exactly,

        w(t) = w_c + (w_0 - w_c) exp(-t / tau),   tau = tau_up if w_c > w_0 else tau_down

    (it never crosses w_c, so tau does not switch within a step). Over a physics step of length h
    the plant gets the step's mean of w^2, so the impulse of k_f w^2 is exact:

        mean(w^2) = w_c^2 + 2 w_c (w_0 - w_c) c1 + (w_0 - w_c)^2 c2,
        c1 = (tau / h)(1 - exp(-h/tau)),   c2 = (tau / 2h)(1 - exp(-2h/tau)),

    and [f, M] = A mean(w^2) (mixer.py). motor = [a_up, c1_up, c2_up, a_down, c1_down, c2_down]
    with a = exp(-h/tau). applied (n, 4) gets [f, M] of the last physics step; reduced, limit:
    see `mix`."""
    mix(f, M, B, u_lo, u_hi, tilt_first, w_cmd, reduced, limit)
    run_motors(w, w_cmd, A, motor, table, applied)


@jit
def speed_step(w_req, w_lo, w_hi, w, A, motor, table, w_cmd, reduced, limit, applied):
    """Rotor speeds commanded directly (a learning agent's `rotors` action), with no mixer: each
    w_req (n, 4) rad/s is clipped to [w_lo, w_hi] into w_cmd, then the motors run as in
    `rotor_step`. limit gets +1 / -1 for a request at or past the top / bottom speed; reduced is
    all False: there is no (f, M) request whose part could be given up."""
    n = w_req.shape[0]
    for i in range(n):
        for j in range(4):
            value = w_req[i, j]
            flag = 0
            if w_lo >= value:  # NaN passes both tests and reaches the plant, which the runner reports
                value = w_lo
                flag = -1
            if w_hi <= value:
                value = w_hi
                flag = 1
            w_cmd[i, j] = value
            limit[i, j] = flag
        for part in range(3):
            reduced[i, part] = False
    run_motors(w, w_cmd, A, motor, table, applied)


@jit
def run_motors(w, w_cmd, A, motor, table, applied):
    """The motors over one control step towards the held speed commands w_cmd (`rotor_step`)."""
    n = w_cmd.shape[0]
    mean_sq = np.empty(4)
    for k in range(table.shape[0]):
        for i in range(n):
            for j in range(4):
                target = w_cmd[i, j]
                gap = w[i, j] - target  # w_0 - w_c
                if gap < 0.0:  # speeding up
                    a, c1, c2 = motor[0], motor[1], motor[2]
                else:
                    a, c1, c2 = motor[3], motor[4], motor[5]
                mean_sq[j] = target * target + 2.0 * target * gap * c1 + gap * gap * c2
                w[i, j] = target + gap * a
            for r in range(4):
                applied[i, r] = (A[r, 0] * mean_sq[0] + A[r, 1] * mean_sq[1]
                                 + A[r, 2] * mean_sq[2] + A[r, 3] * mean_sq[3])
            body_wrench(applied, i, table[k, i])
