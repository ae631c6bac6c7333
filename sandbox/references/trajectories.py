"""Payload references x0d(t), R0d(t) with analytic derivatives, vectorised over sample times.

Frames follow `sandbox.core.conventions` (ENU, R body->world, Omega in the body frame with
R_dot = R [Omega]_x, the paper's Eq. 1), so Omega0d and its derivative feed the geometric payload
attitude controller (Lee 2018) without any conversion. Translation carries jerk as well, because the
cascade's inner loops (cable directions, thrust) need one derivative more than the payload loop.

Why these shapes:
- min_jerk is the quintic rest-to-rest minimum-jerk profile (Flash & Hogan 1985): position,
  velocity and acceleration are continuous, so the feed-forward force never steps.
- circle and lissajous advance a phase whose rate rises from 0 with the same quintic smoothstep;
  the rate is C2, so velocity, acceleration and jerk all start at zero and are continuous at the
  ramp end. A sudden start would demand an acceleration step the cables cannot transmit.
- attitude rotates about one fixed body axis n, R0d = R_base expm(theta n), for which
  Omega0d = theta_dot n and Omega0d_dot = theta_ddot n hold exactly (no numerical differentiation).

Everything is an elementwise function of t, so sampling the same times in any blocking gives
bit-identical values (the runner samples blocks of times at once).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from sandbox.config.trajectory import (
    AttitudeProfile,
    CircleConfig,
    HoverConfig,
    LissajousConfig,
    MinJerkConfig,
    TrajectoryConfig,
)
from sandbox.core.conventions import expm_so3, rotation_from_rpy

Arrays = tuple[np.ndarray, ...]


@dataclass
class Reference:
    """Desired payload state at T sample times; rates are body-frame like everywhere else."""

    t: np.ndarray  # (T,) s
    x: np.ndarray  # (T, 3) m
    v: np.ndarray  # (T, 3) m/s
    a: np.ndarray  # (T, 3) m/s^2
    j: np.ndarray  # (T, 3) m/s^3
    R: np.ndarray  # (T, 3, 3) body -> world
    Omega: np.ndarray  # (T, 3) rad/s, body
    Omega_dot: np.ndarray  # (T, 3) rad/s^2, body


@dataclass(frozen=True)
class Trajectory:
    translation: Callable[[np.ndarray], Arrays]  # t -> x, v, a, j
    attitude: Callable[[np.ndarray], Arrays]  # t -> R, Omega, Omega_dot

    def sample(self, t: np.ndarray) -> Reference:
        t = np.atleast_1d(np.asarray(t, dtype=float))
        if t.ndim != 1:
            raise ValueError(f"sample times must be a 1-D array, got shape {t.shape}")
        return Reference(t, *self.translation(t), *self.attitude(t))

    def initial_position(self) -> np.ndarray:
        return self.sample(np.zeros(1)).x[0]


def build_trajectory(cfg: TrajectoryConfig) -> Trajectory:
    translation = _TRANSLATIONS[type(cfg)](cfg)
    return Trajectory(translation, _attitude(cfg.attitude))


# --- time laws -----------------------------------------------------------------------------------


def _smoothstep(u: np.ndarray) -> Arrays:
    """Quintic s(u) = 10u^3 - 15u^4 + 6u^5 and its u-derivatives, for u already clipped to [0, 1].

    s', s'' vanish at both ends; s''' does not, so it is zeroed outside the open interval (the
    profile is constant there).
    """
    s = u**3 * (10.0 + u * (-15.0 + 6.0 * u))
    ds = 30.0 * u**2 * (1.0 - u) ** 2
    dds = 60.0 * u * (1.0 - u) * (1.0 - 2.0 * u)
    ddds = np.where((u > 0.0) & (u < 1.0), 60.0 * (1.0 + u * (-6.0 + 6.0 * u)), 0.0)
    return s, ds, dds, ddds


def _ramp_weight(t: np.ndarray, start: float, ramp: float) -> Arrays:
    """Weight rising 0 -> 1 over [start, start + ramp], with its first two time derivatives."""
    if ramp == 0.0:
        step = (t >= start).astype(float)
        return step, np.zeros_like(t), np.zeros_like(t)
    s, ds, dds, _ = _smoothstep(np.clip((t - start) / ramp, 0.0, 1.0))
    return s, ds / ramp, dds / ramp**2


def _ramped_phase(t: np.ndarray, start: float, ramp: float, rate: float) -> Arrays:
    """Phase whose rate is rate * ramp weight; returns the phase and its first three derivatives."""
    s, s_dot, s_ddot = _ramp_weight(t, start, ramp)
    elapsed = np.maximum(t - start, 0.0)
    if ramp == 0.0:
        angle = elapsed
    else:
        u = np.minimum(elapsed / ramp, 1.0)
        # integral of s over the ramp (u^6 - 3u^5 + 2.5u^4, = 1/2 at its end), then full rate
        angle = ramp * u**4 * (2.5 + u * (-3.0 + u)) + np.maximum(elapsed - ramp, 0.0)
    return rate * angle, rate * s, rate * s_dot, rate * s_ddot


def _along_phase(shape: Arrays, phase: Arrays) -> Arrays:
    """x(t) = f(phi(t)) and its first three time derivatives by the chain rule (Faa di Bruno).

    `shape` holds f, f', f'', f''' at phi, each (T, 3); `phase` holds phi and its derivatives.
    """
    f0, f1, f2, f3 = shape
    p1, p2, p3 = (p[:, None] for p in phase[1:])
    return f0, f1 * p1, f2 * p1**2 + f1 * p2, f3 * p1**3 + 3.0 * f2 * p1 * p2 + f1 * p3


# --- translation -----------------------------------------------------------------------------------


def _hover(cfg: HoverConfig):
    position = np.array(cfg.position_m)

    def translation(t):
        zeros = np.zeros((t.size, 3))
        return zeros + position, zeros.copy(), zeros.copy(), zeros.copy()

    return translation


def _min_jerk(cfg: MinJerkConfig):
    start, distance = np.array(cfg.start_m), np.subtract(cfg.goal_m, cfg.start_m)
    duration = cfg.duration_s

    def translation(t):
        s, ds, dds, ddds = _smoothstep(np.clip((t - cfg.start_time_s) / duration, 0.0, 1.0))
        return (
            start + s[:, None] * distance,
            (ds / duration)[:, None] * distance,
            (dds / duration**2)[:, None] * distance,
            (ddds / duration**3)[:, None] * distance,
        )

    return translation


def _circle(cfg: CircleConfig):
    center, radius, rate = np.array(cfg.center_m), cfg.radius_m, 2.0 * np.pi / cfg.period_s

    def translation(t):
        phase = _ramped_phase(t, cfg.start_time_s, cfg.ramp_s, rate)
        c, s, z = np.cos(phase[0]), np.sin(phase[0]), np.zeros_like(t)
        shape = tuple(radius * np.stack(f, axis=-1) for f in ((c, s, z), (-s, c, z), (-c, -s, z), (s, -c, z)))
        x, v, a, j = _along_phase(shape, phase)
        return center + x, v, a, j

    return translation


def _lissajous(cfg: LissajousConfig):
    center, amplitude = np.array(cfg.center_m), np.array(cfg.amplitude_m)
    ratio, rate = np.array(cfg.frequency_ratio), 2.0 * np.pi / cfg.period_s

    def translation(t):
        phase = _ramped_phase(t, cfg.start_time_s, cfg.ramp_s, rate)
        angle = phase[0][:, None] * ratio
        sin, cos = amplitude * np.sin(angle), amplitude * np.cos(angle)
        x, v, a, j = _along_phase((sin, ratio * cos, -(ratio**2) * sin, -(ratio**3) * cos), phase)
        return center + x, v, a, j

    return translation


# Each builder takes its own config type (the key): Any here, since a dict cannot pair them.
_TRANSLATIONS: dict[type, Callable[[Any], Callable[[np.ndarray], Arrays]]] = {HoverConfig: _hover, MinJerkConfig: _min_jerk, CircleConfig: _circle, LissajousConfig: _lissajous}


# --- attitude --------------------------------------------------------------------------------------


def _attitude(profile: AttitudeProfile):
    base = rotation_from_rpy(*np.deg2rad(profile.base_rpy_deg))
    axis = np.array(profile.axis)
    amplitude, rate = np.deg2rad(profile.amplitude_deg), 2.0 * np.pi / profile.period_s

    def attitude(t):
        s, s_dot, s_ddot = _ramp_weight(t, profile.start_time_s, profile.ramp_s)
        wave = rate * np.maximum(t - profile.start_time_s, 0.0)
        sin, cos = np.sin(wave), np.cos(wave)
        # theta = amplitude * s * sin(wave), differentiated by the product rule
        theta = amplitude * s * sin
        theta_dot = amplitude * (s_dot * sin + s * rate * cos)
        theta_ddot = amplitude * (s_ddot * sin + 2.0 * s_dot * rate * cos - s * rate**2 * sin)
        return base @ expm_so3(theta[:, None] * axis), theta_dot[:, None] * axis, theta_ddot[:, None] * axis

    return attitude
