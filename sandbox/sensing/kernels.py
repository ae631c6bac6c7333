"""The sensors' per-sample arithmetic, compiled: one call per sample instead of a handful of numpy
calls on (n + 1, 3) arrays (each costs ~1 us, more than its arithmetic). Same source with
NUMBA_DISABLE_JIT=1. The noise itself is drawn by numpy Generators, a block at a time (mocap.py,
gyro.py)."""

from __future__ import annotations

import numpy as np

from sandbox.core.jit import jit


@jit
def mocap_sample(truth, pos_idx, rot_idx, d_pos, d_rot, u, row, dropout, position, rotation, valid):
    """For every body b, with the noise of sample `row` of the blocks: position = p_b + d_pos[row, b],
    rotation = R_b d_rot[row, b] (the noise rotation on the right, i.e. about body axes),
    valid = u[row, b] >= dropout. p_b and R_b are read from the flat truth row at pos_idx[b] (3,)
    and rot_idx[b] (3, 3)."""
    for b in range(pos_idx.shape[0]):
        for i in range(3):
            position[b, i] = truth[pos_idx[b, i]] + d_pos[row, b, i]
            for j in range(3):
                acc = 0.0
                for m in range(3):
                    acc += truth[rot_idx[b, i, m]] * d_rot[row, b, m, j]
                rotation[b, i, j] = acc
        valid[b] = u[row, b] >= dropout


@jit
def gyro_reading(truth, omega_idx, bias, draws, row, sigma, sigma_walk, walk_first, rate):
    """Per quadrotor i and axis j, with (noise, walk) = draws[row]: first (if walk_first)
    bias += sigma_walk walk, then rate = Omega_ij + bias + sigma noise, Omega read from the truth
    row at omega_idx[i, j]."""
    for i in range(omega_idx.shape[0]):
        for j in range(3):
            if walk_first:
                bias[i, j] += sigma_walk * draws[row, 1, i, j]
            rate[i, j] = truth[omega_idx[i, j]] + bias[i, j] + sigma * draws[row, 0, i, j]


@jit
def accel_reading(truth, vel_idx, rot_idx, v_prev, period, g, bias, draws, row, sigma, sigma_walk, walk_first,
                  force):
    """Per body b and axis j, with (noise, walk) = draws[row]: first (if walk_first)
    bias += sigma_walk walk; then force = R_b^T (a_b + g e3) + bias + sigma noise, where
    a_b = (v_b - v_prev[b]) / period is the mean acceleration since the last reading; v_prev <- v_b.
    v_b and R_b are read from the flat truth row at vel_idx[b] (3,) and rot_idx[b] (3, 3)."""
    a = np.empty(3)
    for b in range(vel_idx.shape[0]):
        for j in range(3):
            v = truth[vel_idx[b, j]]
            a[j] = (v - v_prev[b, j]) / period
            v_prev[b, j] = v
        a[2] += g
        for j in range(3):
            if walk_first:
                bias[b, j] += sigma_walk * draws[row, 1, b, j]
            acc = 0.0
            for m in range(3):
                acc += truth[rot_idx[b, m, j]] * a[m]  # (R^T a)_j
            force[b, j] = acc + bias[b, j] + sigma * draws[row, 0, b, j]
