"""Cable tensions from each quadrotor's specific force and its commanded thrust, for the adaptation
gate (docs/reference/sensing-and-estimation.md, "Cable tension").

Quadrotor i is pulled along q_i (toward its attachment point) by its cable, so its specific force
s_i = a_i + g e3 (world frame) obeys

    m_i s_i = F_i R_i e3 + T_i q_i,      hence      T_i = q_i . (m_i s_i - F_i R_i e3),

with F_i the thrust acting over the step: the command of the step before (held by the actuators; a
motor lag or a command delay makes it differ, which the error budget of the docs counts). q_i and
R_i are the filter's estimates; s_i is R_i times the accelerometer's reading with an IMU
(sensing.model mocap_imu), else the filter's own acceleration estimate plus g e3 (mocap_gyro with
the constant-acceleration model; with constant velocity, g e3 alone: a quasi-static reading). The
raw value carries the sensor's noise times m_i, so it is smoothed by a first-order low-pass of time
constant `tau_s`.
"""

from __future__ import annotations

import math

import numpy as np

from sandbox.core.jit import jit


@jit
def tension_from_specific_force(R, q, force, body_frame, thrust, mass):
    """(n,) raw tensions T_i = q_i . (m_i s_i - F_i R_i e3) for (n, 3, 3) R, (n, 3) q and the (n, 3)
    specific forces: s_i = R_i force_i with body_frame (accelerometer readings), else force_i."""
    n = q.shape[0]
    out = np.empty(n)
    for i in range(n):
        s = 0.0
        for c in range(3):
            f = force[i, c]
            if body_frame:
                f = R[i, c, 0] * force[i, 0] + R[i, c, 1] * force[i, 1] + R[i, c, 2] * force[i, 2]
            s += q[i, c] * (mass[i] * f - thrust[i] * R[i, c, 2])
        out[i] = s
    return out


class TensionObserver:
    """Holds the last commanded thrust and the smoothed tension estimate (n,)."""

    def __init__(self, quad_mass: np.ndarray, initial_tension: np.ndarray, initial_thrust: np.ndarray,
                 control_dt: float, tau_s: float):
        self.mass = np.asarray(quad_mass, dtype=float)
        self.tension = np.asarray(initial_tension, dtype=float).copy()
        self.thrust = np.asarray(initial_thrust, dtype=float).copy()
        self.alpha = 1.0 if tau_s <= 0.0 else 1.0 - math.exp(-control_dt / tau_s)

    def observe_command(self, thrust: np.ndarray) -> None:
        """The thrust just commanded: it acts over the next reading's period."""
        self.thrust[:] = thrust

    def update(self, R: np.ndarray, q: np.ndarray, force: np.ndarray, body_frame: bool) -> np.ndarray:
        """One control step: R (n, 3, 3), q (n, 3) estimates, force (n, 3) the quadrotors' specific
        forces, in their body frames (accelerometer readings) or in the world frame."""
        raw = tension_from_specific_force(R, q, force, body_frame, self.thrust, self.mass)
        self.tension += self.alpha * (raw - self.tension)
        return self.tension
