"""The per-control-step reward (options.RewardWeights), compiled: on 3-vectors the numpy version
cost about 110 us a step, half the Runner's own step (sandbox/core/jit.py says why)."""

from __future__ import annotations

import math

import numpy as np

from sandbox.core.jit import jit

POSITION, ATTITUDE, EFFORT, TENSION = 0, 1, 2, 3


@jit
def step_costs(truth, ref, action, tension_floor, n, out):
    """out[:] = [|x0 - x0_ref|^2 (m^2), theta^2 (rad^2) with theta the angle of R_d^T R0,
    mean(a^2) of the normalised action, mean over cables of (max(0, T_floor - T) / T_floor)^2]."""
    e = 0.0
    for j in range(3):
        d = truth[j] - ref[j]
        e += d * d
    trace = 0.0
    for j in range(9):  # tr(R_d^T R0) = sum of the entrywise product
        trace += truth[6 + j] * ref[9 + j]
    c = min(1.0, max(-1.0, 0.5 * (trace - 1.0)))
    theta = math.acos(c)
    effort = 0.0
    for j in range(action.size):
        effort += action.flat[j] * action.flat[j]
    short = 0.0
    base = 18 + 24 * n  # the tension field of state_layout(n)
    for i in range(n):
        floor = tension_floor[i]
        if floor > 0.0:
            s = max(0.0, floor - truth[base + i]) / floor
            short += s * s
    out[POSITION] = e
    out[ATTITUDE] = theta * theta
    out[EFFORT] = effort / action.size
    out[TENSION] = short / n


@jit
def clip_action(action, out):
    """out = action clipped to [-1, 1], in out's shape and float64 (np.clip costs 5 us a call here).
    NaN stays NaN: the plant then reports it as the runner's non-finite divergence."""
    flat = out.reshape(-1)
    for j in range(flat.size):
        x = action[j]
        if x < -1.0:
            x = -1.0
        elif x > 1.0:
            x = 1.0
        flat[j] = x
