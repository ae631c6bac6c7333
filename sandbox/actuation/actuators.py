"""The two actuators behind `actuation.model`. Both have the same surface:

- `reset(thrust, moment)`: the state of a vehicle that has held this command for a long time (the
  rest state: rotors at their steady speeds);
- `step(thrust, moment) -> table`: once per control step; `table` (substeps, n, 6) holds the body
  wrench [force, moment] for each physics step of the control step. The array is the actuator's
  own buffer, overwritten by the next call;
- `applied` (n, 4): [f, M_x, M_y, M_z] in the last physics step; `reduced` (n, 3) bool: the
  thrust / tilt / yaw part of the last command was given up (clipped or desaturated);
- `rotor_speeds`, `rotor_limit`: (n, 4) for `rotors`, None for `wrench`.

`RotorActuator.step_speeds(speeds) -> table` commands the four rotor speeds of each quadrotor
directly, skipping the mixer (the `rotors` action of sandbox/envs); the motors and the plant's
wrench are those of `step`.

Inputs are float64 arrays: thrust (n,) N along each body z, moment (n, 3) N m in each body frame.
"""

from __future__ import annotations

import math

import numpy as np

from sandbox.actuation.kernels import rotor_step, speed_step, wrench_step
from sandbox.actuation.layout import ROTOR_COUNT, RotorLayout
from sandbox.actuation.mixer import allocation_matrix, mix, mixer_matrix
from sandbox.config.actuation import RotorConfig
from sandbox.core.errors import ConfigError
from sandbox.core.tunables import Tunable, TunableSet


class WrenchActuator:
    """The ideal actuator: the command, clipped to the URDF's limits, for every physics step."""

    model = "wrench"
    rotor_speeds: np.ndarray | None = None  # always None; typed as the protocol's attribute
    rotor_limit: np.ndarray | None = None

    def __init__(self, thrust_min: float, thrust_max: float, moment_max, n: int, substeps: int):
        self.thrust_min, self.thrust_max = float(thrust_min), float(thrust_max)
        self.moment_max = np.array(moment_max, dtype=float)
        self.table = np.zeros((substeps, n, 6))
        self.applied = np.zeros((n, 4))
        self.reduced = np.zeros((n, 3), dtype=np.bool_)
        self._args = (self.thrust_min, self.thrust_max, self.moment_max, self.table, self.applied, self.reduced)
        self.tunables = motor_tunables(None)

    def reset(self, thrust, moment) -> None:
        self.step(thrust, moment)

    def limits(self) -> tuple[float, float, tuple[float, float, float]]:
        """(thrust_min, thrust_max, moment_max per body axis): what the controller may plan for."""
        mx, my, mz = (float(m) for m in self.moment_max)  # (3,): read_quadrotor checks it
        return self.thrust_min, self.thrust_max, (mx, my, mz)

    def step(self, thrust, moment) -> np.ndarray:
        wrench_step(np.asarray(thrust, dtype=float), np.asarray(moment, dtype=float), *self._args)
        return self.table


class RotorActuator:
    """Four rotors per quadrotor: mixer, first-order motors, k_f w^2 thrust and k_m w^2 torque."""

    model = "rotors"

    def __init__(self, config: RotorConfig, layout: RotorLayout, thrust_min: float, thrust_max: float,
                 n: int, substeps: int, physics_dt: float):
        self.layout = layout
        self.k_f, self.k_m = config.k_f_Ns2, config.k_m_Nms2
        self.A = allocation_matrix(layout, self.k_f, self.k_m)
        self.B = mixer_matrix(self.A, layout.names)
        # Speed limits: given, or those that keep the URDF's thrust range (config/actuation.py).
        w_min = config.speed_min_radps
        w_max = config.speed_max_radps
        if w_min is None:
            w_min = math.sqrt(max(thrust_min, 0.0) / (ROTOR_COUNT * self.k_f))
        if w_max is None:
            w_max = math.sqrt(thrust_max / (ROTOR_COUNT * self.k_f))
        if not w_min < w_max:
            raise ConfigError("actuation.rotors.speed_min_radps", f"must be less than the top speed {w_max:.6g} "
                              f"rad/s; got {w_min:.6g}")
        self.speed_min, self.speed_max = w_min, w_max
        self.u_lo, self.u_hi = w_min * w_min, w_max * w_max
        self.tilt_first = config.desaturation == "tilt_first"
        self.time_constant_up = config.time_constant_up_s
        self.time_constant_down = config.time_constant_down_s
        self.physics_dt = physics_dt
        self.motor = np.array([*_exact_step(self.time_constant_up, physics_dt),
                               *_exact_step(self.time_constant_down, physics_dt)])
        self.table = np.zeros((substeps, n, 6))
        self.applied = np.zeros((n, 4))
        self.reduced = np.zeros((n, 3), dtype=np.bool_)
        self.rotor_speeds = np.zeros((n, ROTOR_COUNT))
        self.commanded_speeds = np.zeros((n, ROTOR_COUNT))
        self.rotor_limit = np.zeros((n, ROTOR_COUNT), dtype=np.int8)
        # Everything after (f, M), bound once: attribute look-ups cost more than the kernel's work.
        self._args = (self.rotor_speeds, self.A, self.B, self.u_lo, self.u_hi, self.tilt_first, self.motor,
                      self.table, self.commanded_speeds, self.reduced, self.rotor_limit, self.applied)
        self.tunables = motor_tunables(self)

    def reset(self, thrust, moment) -> None:
        """Rotors at the steady speeds of this command; `applied` is what they then give."""
        mix(np.asarray(thrust, dtype=float), np.asarray(moment, dtype=float), self.B, self.u_lo, self.u_hi,
            self.tilt_first, self.commanded_speeds, self.reduced, self.rotor_limit)
        self.rotor_speeds[:] = self.commanded_speeds
        self.applied[:] = (self.rotor_speeds ** 2) @ self.A.T

    def set_time_constants(self, up: float | None = None, down: float | None = None) -> tuple[float, float]:
        """The motors' spin-up and spin-down time constants, s (None keeps one), from the next
        physics step on; the rotors keep their present speeds. Raises ValueError outside (0, 10] s,
        the config's range. Returns (up, down) as applied."""
        taus = []
        for which, given, now in (("up", up, self.time_constant_up), ("down", down, self.time_constant_down)):
            value = now if given is None else _number(given)
            if not (math.isfinite(value) and 0.0 < value <= 10.0):
                raise ValueError(f"motor_tau {which}: must be a number in (0, 10] s; got {given!r}")
            taus.append(value)
        self.time_constant_up, self.time_constant_down = taus
        # In place: the compiled step holds this array.
        self.motor[:] = [*_exact_step(taus[0], self.physics_dt), *_exact_step(taus[1], self.physics_dt)]
        return taus[0], taus[1]

    def step(self, thrust, moment) -> np.ndarray:
        rotor_step(np.asarray(thrust, dtype=float), np.asarray(moment, dtype=float), *self._args)
        return self.table

    def step_speeds(self, speeds) -> np.ndarray:
        """One control step with the rotor speeds (n, 4) rad/s commanded directly, in the URDF's
        rotor order (`layout.names`), instead of (f, M) through the mixer. Each is clipped to
        [speed_min, speed_max] (`rotor_limit` says which were); the motors follow as in `step`."""
        speed_step(np.asarray(speeds, dtype=float), self.speed_min, self.speed_max, self.rotor_speeds, self.A,
                   self.motor, self.table, self.commanded_speeds, self.reduced, self.rotor_limit, self.applied)
        return self.table

    def limits(self) -> tuple[float, float, tuple[float, float, float]]:
        """(thrust_min, thrust_max, moment_max per body axis) the rotors can give one at a time: the
        thrust range of four rotors, the roll/pitch moment of one side at top speed and the other
        at the bottom, the yaw moment of the two spin pairs at the opposite ends."""
        k = ROTOR_COUNT * self.k_f
        yaw = float(np.sum(np.abs(self.A[3])) / 2.0 * (self.u_hi - self.u_lo))
        return k * self.u_lo, k * self.u_hi, (self.tilt_moment_max, self.tilt_moment_max, yaw)

    @property
    def tilt_moment_max(self) -> float:
        """Largest roll moment at zero yaw: one side's rotor at top speed, the opposite one at the
        bottom (k_f (u_hi - u_lo) times the hub's distance from the roll axis, for the plus layout)."""
        return float(np.max(np.abs(self.A[1])) * (self.u_hi - self.u_lo))


MOTOR_TAU_RANGE_S = (0.0, 10.0)  # open below: the config's range of actuation.rotors.time_constant_*_s


def motor_tunables(rotors: RotorActuator | None) -> TunableSet:
    """The motors' time constants (s): spin-up, spin-down, and both at once (`motor_tau`). For the
    `wrench` actuator (rotors None) they are listed as not applying, with the reason."""
    def tau(name: str, label: str, what: str, get, up: bool, down: bool) -> Tunable:
        def write(v: float) -> None:
            assert rotors is not None
            rotors.set_time_constants(v if up else None, v if down else None)
        return Tunable(name, label, f"the motors' first-order time constant, {what}", *MOTOR_TAU_RANGE_S, log=True,
                       unit="s", low_open=True, slider=(1e-3, 0.5), applies=rotors is not None,
                       absent="this scenario has no motors (actuation.model: wrench)",
                       getter=get if rotors is not None else (lambda: math.nan), setter=write)
    up = (lambda: rotors.time_constant_up) if rotors is not None else None
    down = (lambda: rotors.time_constant_down) if rotors is not None else None
    return TunableSet([tau("motor_tau", "motor tau", "spin-up and spin-down alike", up, True, True),
                       tau("motor_tau_up", "motor tau up", "spin-up", up, True, False),
                       tau("motor_tau_down", "motor tau down", "spin-down", down, False, True)])


def _number(value) -> float:
    """float(value), or NaN for what is not a number (refused by the caller's range check)."""
    try:
        return float(value)
    except (TypeError, ValueError):
        return math.nan


def _exact_step(tau: float, h: float) -> tuple[float, float, float]:
    """a, c1, c2 of `rotor_step` for one physics step h (kernels.py)."""
    a = math.exp(-h / tau)
    return a, tau / h * (1.0 - a), tau / (2.0 * h) * (1.0 - a * a)
