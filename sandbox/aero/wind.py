"""The wind: a pure function of (seed, configuration, t, position), in the world frame (ENU).

    w(t, x) = mean + sum_g s_g((t - start_g) / duration_g) v_g + sum_a g_a(x . e_u - U t) e_a

- mean: `wind.mean_mps`;
- gusts: each a shape s_g on [0, 1) times its velocity, zero outside, the same at every point;
- turbulence: Dryden (dryden.py), frozen and advected (Taylor's hypothesis): a field g(eta) over
  the along-wind coordinate eta, carried past at speed U along e_u, the mean wind's horizontal
  direction (or +x without one). Axes: e_u (longitudinal, u), e_v = e3 x e_u (lateral, v), e3
  (vertical, w). A body downwind by D sees what an upwind body saw D / U earlier, and bodies at
  the same along-wind coordinate see the same gust.

Why a pure function and not a seeded filter (RotorPy's choice): the value at a point does not
depend on how often or in which order anyone asked, so several bodies, a web slider that rebuilds
the field, and a resumed run all see one consistent field; and any time can be sampled directly
(the PSD test samples an hour without stepping). The price is a sum over about 60 sinusoids per
axis and point, compiled.

Limits (docs/reference/actuation-and-wind.md): the field varies only along the wind; across it, bodies see
fully correlated turbulence (the standard gives no lateral coherence). The Dryden model assumes a
vehicle moving fast through the air; for a hovering vehicle the mean wind plays that part.
"""

from __future__ import annotations

import math

import numpy as np

from sandbox.core.jit import jit
from sandbox.aero import dryden
from sandbox.config.aero import WindConfig

SHAPES = {"one_minus_cosine": 0, "rectangle": 1, "triangle": 2}
# Highest turbulence frequency a body at rest sees (when the sampling allows). Above 25 Hz lies
# under 1 % of the variance at U = 2 m/s (3 / (pi L_w Omega) of sigma_w^2 at 2 m altitude), far
# above the vehicles' attitude bandwidth (about 8 Hz here).
MAX_FREQUENCY_HZ = 25.0


@jit
def _gust_shape(shape, tau):
    if shape == 0:
        return 0.5 * (1.0 - math.cos(2.0 * math.pi * tau))
    if shape == 1:
        return 1.0
    return 1.0 - abs(2.0 * tau - 1.0)


@jit
def wind_at(t, px, py, pz, frame, speed, gusts, lines):
    """w(t, p) of the module docstring at one point. frame (4, 3): the mean wind, then the axes
    e_u, e_v, e3; speed: U; gusts (G, 6): start, duration, shape code, velocity; lines (3, 3, K):
    per axis u, v, w the sinusoids' spatial frequencies, amplitudes and phases."""
    wx, wy, wz = frame[0, 0], frame[0, 1], frame[0, 2]
    for g in range(gusts.shape[0]):
        tau = (t - gusts[g, 0]) / gusts[g, 1]
        if 0.0 <= tau < 1.0:
            s = _gust_shape(int(gusts[g, 2]), tau)
            wx += s * gusts[g, 3]
            wy += s * gusts[g, 4]
            wz += s * gusts[g, 5]
    if lines.shape[2] > 0:
        eta = px * frame[1, 0] + py * frame[1, 1] + pz * frame[1, 2] - speed * t  # frozen: x . e_u - U t
        for a in range(3):
            value = 0.0
            for k in range(lines.shape[2]):
                value += lines[a, 1, k] * math.cos(lines[a, 0, k] * eta + lines[a, 2, k])
            wx += value * frame[1 + a, 0]
            wy += value * frame[1 + a, 1]
            wz += value * frame[1 + a, 2]
    return wx, wy, wz


@jit
def _wind_kernel(times, positions, frame, speed, gusts, lines, out):
    """out[p] = w(times[p], positions[p]) for every point p."""
    for p in range(positions.shape[0]):
        out[p, 0], out[p, 1], out[p, 2] = wind_at(times[p], positions[p, 0], positions[p, 1], positions[p, 2],
                                                  frame, speed, gusts, lines)


class WindField:
    """`velocity(t, positions)`; `sample(times, positions)` for one time per point."""

    def __init__(self, config: WindConfig, seed: int, max_frequency_hz: float = MAX_FREQUENCY_HZ):
        """`max_frequency_hz` bounds the turbulence a body at rest sees: the runner passes half the
        rate it samples the wind at (the control rate), capped at MAX_FREQUENCY_HZ, so nothing aliases."""
        self.config = config
        self.mean = np.array(config.mean_mps, dtype=float)
        self.gusts = np.array([[g.start_s, g.duration_s, SHAPES[g.shape], *g.velocity_mps] for g in config.gusts],
                              dtype=float).reshape(len(config.gusts), 6)
        horizontal = np.array([self.mean[0], self.mean[1], 0.0])
        norm = float(np.linalg.norm(horizontal))
        e_u = horizontal / norm if norm > 0 else np.array([1.0, 0.0, 0.0])
        self.axes = np.array([e_u, [-e_u[1], e_u[0], 0.0], [0.0, 0.0, 1.0]])  # e_u, e3 x e_u, e3
        self.frame = np.vstack([self.mean, self.axes])
        self.mean = self.frame[0]  # a view into what the kernels read (the axes do not follow it)
        turbulence = config.turbulence
        self.speed = float(turbulence.advection_speed_mps or norm)
        self.scales = self.intensities = np.zeros(3)
        self.lines = np.zeros((3, 3, 0))
        w20_built = 0.0  # without turbulence
        if turbulence.active:
            w20 = turbulence.wind_speed_20ft_mps
            if w20 is None:
                w20 = dryden.W20_MPS[turbulence.intensity]
            w20_built = float(w20)
            self.scales, self.intensities = dryden.scales_and_intensities(turbulence.altitude_m, w20)
            # A body at rest sees the spatial frequency Omega at the temporal one U Omega / 2 pi.
            omega_max = 2.0 * math.pi * max_frequency_hz / self.speed
            # SeedSequence mixes the integers itself (no salted hash); 13 names this stream.
            entropy = [_zigzag(k) for k in (seed, 13, turbulence.seed_offset)]
            omega, amplitude, phase = dryden.synthesize(self.scales, self.intensities, omega_max,
                                                        np.random.default_rng(entropy))
            self.lines = np.ascontiguousarray(np.stack([omega, amplitude, phase], axis=1))  # (3, 3, K)
        # The live doors below rescale from these: the field as built, and its W20 (0 without turbulence).
        self._direction = self.mean / np.linalg.norm(self.mean) if np.any(self.mean) else self.axes[0].copy()
        self._amplitudes = self.lines[:, 1, :].copy()
        self.w20_built = w20_built
        self.w20 = self.w20_built
        self._times = np.zeros(0)

    # ------------------------------------------------------------------ live doors (web sliders, events)
    @property
    def mean_speed(self) -> float:
        return float(np.linalg.norm(self.mean))

    def set_mean_speed(self, speed: float) -> float:
        """The mean wind's magnitude, m/s, along its configured direction (+x when the scenario's
        mean is zero), from the next sample on. The turbulence keeps the axes and the advection
        speed it was built with: moving U would jump the frozen field's coordinate x . e_u - U t
        by the change times t. Raises ValueError outside [0, 1000] m/s (the config's bound)."""
        value = _number(speed)
        if not (math.isfinite(value) and 0.0 <= value <= 1e3):
            raise ValueError(f"wind_speed: must be a number in [0, 1000] m/s; got {speed!r}")
        self.mean[:] = value * self._direction  # in place: the compiled kernels hold this array
        return value

    def set_turbulence_w20(self, w20_mps: float) -> float:
        """Dryden turbulence of another intensity: W20 (m/s, the wind at 20 ft that sets
        sigma_w = 0.1 W20; light 7.7, moderate 15.4, severe 23.2), from the next sample on. The
        scales L depend on the altitude only, so the field is the built one with every amplitude
        times W20 / W20_built: the same as a scenario with that W20, up to rounding. 0 switches the
        turbulence off. Only for a scenario built with turbulence (there are no lines otherwise)."""
        if self.w20_built <= 0.0:
            raise ValueError("turbulence: this scenario has no turbulence (wind.turbulence.intensity: none)")
        value = _number(w20_mps)
        if not (math.isfinite(value) and 0.0 <= value <= 100.0):
            raise ValueError(f"turbulence: W20 must be a number in [0, 100] m/s; got {w20_mps!r}")
        self.lines[:, 1, :] = self._amplitudes * (value / self.w20_built)
        self.w20 = value
        return value

    def velocity(self, t: float, positions: np.ndarray) -> np.ndarray:
        """(m, 3) wind at the points `positions` (m, 3), world frame, at time t."""
        m = positions.shape[0]
        if self._times.shape[0] != m:
            self._times = np.empty(m)
        self._times.fill(t)
        return self.sample(self._times, positions)

    def sample(self, times: np.ndarray, positions: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
        out = np.empty((positions.shape[0], 3)) if out is None else out
        _wind_kernel(np.asarray(times, dtype=float), np.asarray(positions, dtype=float), self.frame, self.speed,
                     self.gusts, self.lines, out)
        return out


def _number(value) -> float:
    """float(value), or NaN for what is not a number (refused by the caller's range check)."""
    try:
        return float(value)
    except (TypeError, ValueError):
        return math.nan


def _zigzag(k: int) -> int:
    """Any int to a distinct non-negative one (SeedSequence rejects negative entropy)."""
    return 2 * k if k >= 0 else -2 * k - 1
