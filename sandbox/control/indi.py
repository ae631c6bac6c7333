"""Incremental nonlinear dynamic inversion of each quadrotor's rotation (`attitude.law: indi`),
compiled; docs/reference/indi.md has the derivation, the bandwidth and the margin.

The rotation obeys J Omega_dot = M + D, with D everything the model leaves out (Omega x J Omega,
a moment disturbance, a mis-modelled inertia). Rather than cancel D from a model, INDI measures it:

    M_c = M_f + J (alpha_d - alpha_f)                       (Smeur, Chu & de Croon 2016, Eq. 11)

alpha_d the angular acceleration the attitude law asks for, alpha_f the measured angular
acceleration and M_f the moment the rotors gave, both through the same low-pass filter H so that
they describe the same instant: J alpha_f - M_f = H D, and the loop sees Omega_dot = A alpha_d +
(1 - A H) D / J with A the motors' lag. M_f comes from the rotor speeds (Tal & Karaman 2021: ESC
telemetry, through the URDF's rotor layout, M = G w^2) or, without rotors, from the command of the
last step, which the ideal actuator delivered exactly.

A filter of the same kind serves an observer of the force across each cable (`attitude.indi.force`): with
m v_dot = f R e3 - m g e3 + T q + d, the part of d perpendicular to q is H (I - q q^T) (m (a + g e3) -
f R e3), and the cable level's thrust vector u_i is corrected by it, so that drag on a
quadrotor (or a push) no longer turns its cable (Tal & Karaman's incremental outer loop, restricted
to the plane where the tension cannot hide it). There each step's residual is projected across
the cable before it is filtered (`cross_cable_force`).

H is a second-order Butterworth low-pass, discretised by the bilinear transform (design.py,
`butterworth_biquad`) and run in transposed direct form II on each body axis. alpha_f is the
backward difference of the filtered rates, (H Omega)[k] - (H Omega)[k - 1] over dt: the filter is
linear and time-invariant, so that is H applied to the rate's own difference, and it pairs with
M_f of the moment applied over that same step (the command of step k - 1; the rotor speeds at
step k).
"""

from __future__ import annotations

import math

import numpy as np

from sandbox.control.slots import Slots
from sandbox.core.jit import jit

# ---- the filter's coefficients, a block of the attitude level's parameters
_coefficients = Slots()
B0 = _coefficients.next()  # y = B0 x + s1;  s1 <- B1 x - A1 y + s2;  s2 <- B2 x - A2 y
B1 = _coefficients.next()
B2 = _coefficients.next()
A1 = _coefficients.next()
A2 = _coefficients.next()
N_COEFFICIENTS = _coefficients.count
# ---- rows of each quadrotor's memory, indi[i, row, axis]
_rows = Slots()
STARTED = _rows.next()  # [law, force observer, -]: 1 once its filters hold a first input (started in steady state)
RATE_S1 = _rows.next()  # the rate filter's two states
RATE_S2 = _rows.next()
RATE_Y = _rows.next()  # its last output (H Omega)[k - 1]
MOMENT_S1 = _rows.next()  # the moment filter's two states
MOMENT_S2 = _rows.next()
LAST_MOMENT = _rows.next()  # the moment commanded at the last step (after saturation)
DISTURBANCE = _rows.next()  # J alpha_f - M_f: the filtered moment the model leaves out (H D)
VELOCITY_Y = _rows.next()  # the force observer: the velocity of the last step
LAST_Q = _rows.next()  # and its cable direction
FORCE_S1 = _rows.next()  # the filter's two states on the residual across the cable
FORCE_S2 = _rows.next()
LAST_PUSH = _rows.next()  # the thrust vector commanded at the last step, world (f R e3)
LAST_AXIS = _rows.next()  # the thrust axis R e3 at the last step
FORCE = _rows.next()  # the force observer's estimate of the force across the cable, world
N_ROWS = _rows.count


@jit
def steady(x, s1, s2, c):
    """The filter's states for a constant input x held for ever (its output is then x)."""
    s2[:] = (c[B2] - c[A2]) * x
    s1[:] = (c[B1] - c[A1]) * x + s2


@jit
def biquad(x, s1, s2, c):
    """One step of the filter on the vector x (3,); the states s1, s2 (3,) are updated in place."""
    y = c[B0] * x + s1
    s1[:] = c[B1] * x - c[A1] * y + s2
    s2[:] = c[B2] * x - c[A2] * y
    return y


@jit
def filtered_feedback(Omega, M_applied, mem, c, J, dt):
    """(alpha_f, M_f) of one quadrotor from its body rates Omega (3,) now and the moment M_applied
    (3,) of the last step; mem (N_ROWS, 3) holds the filters and gets H D in DISTURBANCE. The
    first call starts both filters in the steady state of their first inputs."""
    if mem[STARTED, 0] == 0.0:
        steady(Omega, mem[RATE_S1], mem[RATE_S2], c)
        mem[RATE_Y] = Omega
        steady(M_applied, mem[MOMENT_S1], mem[MOMENT_S2], c)
        mem[STARTED, 0] = 1.0
    rate = biquad(Omega, mem[RATE_S1], mem[RATE_S2], c)
    alpha_f = (1.0 / dt) * (rate - mem[RATE_Y])
    mem[RATE_Y] = rate
    M_f = biquad(M_applied, mem[MOMENT_S1], mem[MOMENT_S2], c)
    mem[DISTURBANCE] = J * alpha_f - M_f
    return alpha_f, M_f


@jit
def cross_cable_force(v, push, q, m, g, mem, c, dt):
    """The force observer of one quadrotor (docs/reference/indi.md, "The force observer"): with
    m v_dot = f R e3 - m g e3 + T q + d, the part of d across the cable,

        d_perp = H (I - q q^T) (m (v[k] - v[k-1]) / dt + m g e3 - push),

    from its velocity v (3,) and the thrust vector `push` (3,) applied over the last step. Each
    step's residual is projected across the cable direction of that step (the mean of the last
    and the present q) before the filter: projected after it, the filter's lag would turn the
    swinging cable's tension into a force across it. Along q, d cannot be told from the tension.
    Returns d_perp, also kept in FORCE."""
    if mem[STARTED, 1] == 0.0:
        mem[VELOCITY_Y] = v
        mem[LAST_Q] = q
        mem[STARTED, 1] = 1.0
    r = (m / dt) * (v - mem[VELOCITY_Y]) - push
    r[2] += m * g
    mem[VELOCITY_Y] = v
    axis = mem[LAST_Q] + q
    axis = (1.0 / max(math.sqrt(axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]), 1e-9)) * axis
    mem[LAST_Q] = q
    along = axis[0] * r[0] + axis[1] * r[1] + axis[2] * r[2]
    d = biquad(r - along * axis, mem[FORCE_S1], mem[FORCE_S2], c)
    mem[FORCE] = d
    return d


@jit
def rotor_wrench(A, speeds):
    """[f, M_x, M_y, M_z] (4,) of four rotor speeds (4,) rad/s: the allocation matrix A (4, 4)
    times their squares (sandbox/actuation/mixer.py)."""
    out = np.zeros(4)
    for r in range(4):
        for j in range(4):
            out[r] += A[r, j] * speeds[j] * speeds[j]
    return out
