"""Aerodynamics stage: wind (wind.py, dryden.py) and the drag it causes on every body (drag.py).

`build_aerodynamics` returns None in still air with aerodynamics off (the ideal stage: nothing to
compute). Otherwise, once per control step, `Aerodynamics.step` turns the true state at the start
of the step into body-frame wrenches held over the step. It imports no other stage: the rotor hub
positions and k_f arrive as numbers.
"""

from __future__ import annotations

import math

import numpy as np

from sandbox.aero import drag
from sandbox.aero.wind import MAX_FREQUENCY_HZ, WindField
from sandbox.config.aero import AerodynamicsConfig, WindConfig
from sandbox.core.tunables import Tunable, TunableSet

__all__ = ["Aerodynamics", "WindField", "build_aerodynamics", "wind_is_still"]


def wind_is_still(wind: WindConfig) -> bool:
    return not any(wind.mean_mps) and not wind.gusts and not wind.turbulence.active


class Aerodynamics:
    """Per control step: `step(...) -> (quad_wrench (n, 6), payload_wrench (6,))`, body frames,
    [force, moment] at each centre of mass; both are views of this object's buffer, overwritten
    next step. After a step, `wind` and `air` (n + 1, 3) hold the wind and the air velocity (wind
    plus downwash) at each quadrotor, then at the payload, world frame."""

    def __init__(self, config: AerodynamicsConfig, wind: WindField, n: int, hubs: np.ndarray | None, k_f: float):
        """hubs (4, 3): rotor hub positions in the body frame, needed for rotor drag; k_f: the rotor
        thrust coefficient, for rotor speeds when the actuator has none (`wrench`)."""
        self.config, self.wind_field, self.n, self.k_f = config, wind, n, k_f
        rho = config.air_density_kgpm3
        rotor, downwash = config.rotor_drag, config.downwash
        self.rotor_drag = rotor.enabled and (rotor.k_d_kgprad > 0 or rotor.k_z_kgprad > 0)
        if self.rotor_drag and hubs is None:
            raise ValueError("rotor drag needs the rotor hub positions")
        self.hubs = np.ascontiguousarray(hubs, dtype=float) if self.rotor_drag else np.zeros((0, 3))
        c = np.zeros(drag.COEFFICIENTS)
        c[drag.C_QUAD:drag.C_QUAD + 3] = 0.5 * rho * np.multiply(config.quadrotor.drag_coefficient,
                                                                 config.quadrotor.area_m2)
        c[drag.C_PAYLOAD:drag.C_PAYLOAD + 3] = 0.5 * rho * np.multiply(config.payload.drag_coefficient,
                                                                       config.payload.area_m2)
        c[drag.K_D], c[drag.K_Z] = (rotor.k_d_kgprad, rotor.k_z_kgprad) if self.rotor_drag else (0.0, 0.0)
        c[drag.DOWNWASH] = 1.0 if downwash.enabled else 0.0
        c[drag.RHO] = rho
        c[drag.DISK_AREA] = 4 * math.pi * downwash.rotor_radius_m ** 2  # four rotors
        c[drag.DECAY], c[drag.SPREAD] = downwash.decay_constant, downwash.spreading_rate
        self.coefficients = c
        self._wrench = np.zeros((n + 1, 6))
        self._air = np.zeros((2, n + 1, 3))
        self.quad_wrench, self.payload_wrench = self._wrench[:n], self._wrench[n]
        self.wind, self.air = self._air[0], self._air[1]
        self._equal_split = np.zeros((n, 4))
        self.tunables = wind_tunables(wind)
        w = wind
        self._args = (w.frame, w.speed, w.gusts, w.lines, self.coefficients, self.hubs, self._wrench, self._air)

    def step(self, t: float, x0, v0, R0, x, v, R, Omega, thrust, rotor_speeds=None):
        """The state at the start of the control step (conventions.py): payload x0, v0 (3,), R0
        (3, 3); quadrotors x, v, Omega (n, 3), R (n, 3, 3); thrust (n,) N, each quadrotor's
        collective thrust now; rotor_speeds (n, 4) rad/s, or None for equal rotors that make
        `thrust` (the `wrench` actuator). All float64 arrays."""
        if rotor_speeds is None:
            # equal rotors: 4 k_f w^2 = thrust
            np.sqrt(np.maximum(thrust, 0.0) / (4.0 * self.k_f), out=self._equal_split[:, 0])
            self._equal_split[:, 1:] = self._equal_split[:, :1]
            rotor_speeds = self._equal_split
        drag.aero_step(t, x, v, R, Omega, x0, v0, R0, thrust, rotor_speeds, *self._args)
        return self.quad_wrench, self.payload_wrench


def wind_tunables(wind: WindField) -> TunableSet:
    """The wind's live doors: the mean's speed and the turbulence's W20 (sandbox/aero/wind.py)."""
    return TunableSet([
        Tunable("wind_speed", "mean wind", "the mean wind's speed along its direction in the scenario (+x if "
                "none)", 0.0, 1e3, unit="m/s", slider=(0.0, 15.0), getter=lambda: wind.mean_speed,
                setter=wind.set_mean_speed),
        Tunable("turbulence_w20", "turbulence W20", "Dryden (MIL-F-8785C): the wind at 20 ft that sets sigma_w = "
                "0.1 W20; light 7.7, moderate 15.4, severe 23.2 m/s", 0.0, 100.0, unit="m/s", slider=(0.0, 30.0),
                applies=wind.w20_built > 0.0, absent="this scenario has no turbulence (wind.turbulence.intensity: "
                "none)", getter=lambda: wind.w20, setter=wind.set_turbulence_w20),
    ])


def build_aerodynamics(aero: AerodynamicsConfig, wind: WindConfig, *, seed: int, n: int, control_hz: float,
                       hubs: np.ndarray | None, k_f: float) -> Aerodynamics | None:
    """None when nothing acts (aerodynamics off; `validate_consistency` refuses wind without it)."""
    if not aero.enabled:
        return None
    field = WindField(wind, seed, max_frequency_hz=min(MAX_FREQUENCY_HZ, 0.5 * control_hz))
    return Aerodynamics(aero, field, n, hubs, k_f)
