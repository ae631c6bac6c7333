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

H is a second-order Butterworth low-pass, discretised by the bilinear transform (design.py,
`butterworth_biquad`) and run in transposed direct form II on each body axis. alpha_f is the
backward difference of the filtered rates, (H Omega)[k] - (H Omega)[k - 1] over dt: the filter is
linear and time-invariant, so that is H applied to the rate's own difference, and it pairs with
M_f of the moment applied over that same step (the command of step k - 1; the rotor speeds at
step k).
"""

from __future__ import annotations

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
RATE_S1 = _rows.next()  # the rate filter's two states
RATE_S2 = _rows.next()
RATE_Y = _rows.next()  # its last output (H Omega)[k - 1]
MOMENT_S1 = _rows.next()  # the moment filter's two states
MOMENT_S2 = _rows.next()
LAST_MOMENT = _rows.next()  # the moment commanded at the last step (after saturation)
DISTURBANCE = _rows.next()  # J alpha_f - M_f: the filtered moment the model leaves out (H D)
N_ROWS = _rows.count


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
    (3,) of the last step; mem (N_ROWS, 3) holds the filters and gets H D in DISTURBANCE."""
    rate = biquad(Omega, mem[RATE_S1], mem[RATE_S2], c)
    alpha_f = (1.0 / dt) * (rate - mem[RATE_Y])
    mem[RATE_Y] = rate
    M_f = biquad(M_applied, mem[MOMENT_S1], mem[MOMENT_S2], c)
    mem[DISTURBANCE] = J * alpha_f - M_f
    return alpha_f, M_f


@jit
def rotor_moment(G, speeds):
    """The body moment (3,) of four rotor speeds (4,) rad/s: G (3, 4) times their squares."""
    M = np.zeros(3)
    for r in range(3):
        for j in range(4):
            M[r] += G[r, j] * speeds[j] * speeds[j]
    return M
