"""External disturbances as pure functions of time: the paper's Delta terms of Eq. 1.

Channels and their frames:

- ``payload_force``  Delta_x0: force on the payload, world frame (ENU), N.
- ``payload_moment`` Delta_R0: moment on the payload, payload body frame, N m.
- ``quad_force``     Delta_xi: force on each quadrotor, world frame, N.
- ``quad_moment``    Delta_Ri: moment on each quadrotor, that quadrotor's body frame, N m.

`DisturbanceSource.sample` is vectorised over an array of times; the runner samples a block of
control-step times at once and holds each value constant until the next control step (zero-order
hold at the control rate), so the plant's substeps see a piecewise-constant disturbance.

Every value, noise included, is a pure function of (seed, configuration, t): sampling the same t
twice, or the same times in other block splits, gives bit-identical values, so runs are reproducible
and can be resumed or chunked freely.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

from sandbox.config.disturbance import (
    ConstantTerm,
    DisturbanceConfig,
    ExpressionTerm,
    NoiseTerm,
    SineTerm,
    TimeFunction,
)
from sandbox.disturbances.expression import compile_expression
from sandbox.core.errors import ConfigError
from sandbox.core.jit import jit
from sandbox.core.tunables import Tunable, TunableSet

NOISE_SINUSOIDS = 32  # K; enough for a noise-like signal, cheap enough for 1000-step blocks

# (name in Disturbance, name in DisturbanceConfig, one value per quadrotor?)
_CHANNELS = (
    ("payload_force", "payload_force", False),
    ("payload_moment", "payload_moment", False),
    ("quad_force", "quadrotor_force", True),
    ("quad_moment", "quadrotor_moment", True),
)

# t (T,) -> array broadcastable to (T, copies); copies is 1 for payload channels, n for quadrotors.
Signal = Callable[[np.ndarray], np.ndarray]
Term = Callable[[np.ndarray], np.ndarray | float]  # one term of a sum: a constant term gives a float


@dataclass
class Disturbance:
    """Disturbances at T times; frames as in the module docstring."""

    payload_force: np.ndarray  # (T, 3) world, N
    payload_moment: np.ndarray  # (T, 3) payload body, N m
    quad_force: np.ndarray  # (T, n, 3) world, N
    quad_moment: np.ndarray  # (T, n, 3) quadrotor body, N m


@dataclass(frozen=True)
class ActiveChannels:
    """False for a channel that is identically zero, so the runner can skip applying it."""

    payload_force: bool
    payload_moment: bool
    quad_force: bool
    quad_moment: bool


CHANNELS = tuple(name for name, _, _ in _CHANNELS)


class DisturbanceSource:
    """Samples the configured disturbances; build it with `build_disturbances`.

    `scales` (payload force, payload moment, quadrotor force, quadrotor moment) multiply the sampled
    values where they act (sandbox/plant/inputs.py): the scenario's `disturbances.scale` times a
    live factor per channel, which a front end sets through `set_scale` (never by writing `scales`)."""

    def __init__(self, n_quads: int, channels: dict[str, list[Signal] | None], scale: float = 1.0):
        self.n_quads = n_quads
        self._channels = channels  # channel -> three axis signals, or None when identically zero
        self.active = ActiveChannels(**{name: axes is not None for name, axes in channels.items()})
        self.base_scale = float(scale)
        self.factors = {name: 1.0 for name in CHANNELS}
        self.scales = np.full(len(CHANNELS), self.base_scale)
        self.tunables = TunableSet([self._factor_tunable(name) for name in CHANNELS])

    def _factor_tunable(self, name: str) -> Tunable:
        """The live factor on one channel (a method, so each closure holds its own channel name)."""
        label = name.replace("_", " ")
        return Tunable(name, label + " x", f"a live factor on the {label} disturbance, on top of disturbances.scale",
                       0.0, np.inf, slider=(0.0, 3.0), getter=lambda: self.factors[name],
                       setter=lambda v: self.set_scale(name, v))

    def set_scale(self, channel: str, factor: float) -> None:
        """A live factor (>= 0) on one channel, on top of the scenario's `disturbances.scale`."""
        if channel not in self.factors:
            raise ValueError(f"unknown disturbance channel '{channel}'; allowed: {', '.join(CHANNELS)}")
        factor = float(factor)
        if not (factor >= 0.0 and np.isfinite(factor)):
            raise ValueError(f"disturbance factor for {channel}: must be a finite number >= 0; got {factor}")
        self.factors[channel] = factor
        self.scales[CHANNELS.index(channel)] = self.base_scale * factor

    def sample_rows(self, t: np.ndarray) -> np.ndarray:
        """(T, 6 + 6 n) unscaled rows (Delta_x0, Delta_R0, Delta_x1..n, Delta_R1..n) at the times t."""
        d = self.sample(t)
        T = d.payload_force.shape[0]
        return np.concatenate([d.payload_force, d.payload_moment, d.quad_force.reshape(T, -1),
                               d.quad_moment.reshape(T, -1)], axis=1)

    def sample(self, t: np.ndarray) -> Disturbance:
        """Disturbances at the times t (T,), in s."""
        t = np.ascontiguousarray(np.atleast_1d(t), dtype=float)
        if t.ndim != 1:
            raise ValueError(f"t must be a 1-D array of times, got shape {t.shape}")
        return Disturbance(
            payload_force=self._vectors("payload_force", t, 1)[:, 0],
            payload_moment=self._vectors("payload_moment", t, 1)[:, 0],
            quad_force=self._vectors("quad_force", t, self.n_quads),
            quad_moment=self._vectors("quad_moment", t, self.n_quads),
        )

    def _vectors(self, channel: str, t: np.ndarray, copies: int) -> np.ndarray:
        axes = self._channels[channel]
        if axes is None:
            return np.zeros((t.size, copies, 3))
        return np.stack([np.broadcast_to(axis(t), (t.size, copies)) for axis in axes], axis=-1)


def build_disturbances(
    cfg: DisturbanceConfig, n_quads: int, seed: int, field_prefix: str = "disturbances"
) -> DisturbanceSource:
    """Compile every channel now, so a bad expression fails when the scenario loads, not mid-run.

    Errors are ConfigErrors naming the field, e.g. ``disturbances.payload_force[0][1].expr``.
    """
    channels: dict[str, list[Signal] | None] = {}
    for channel_index, (name, config_name, per_quad) in enumerate(_CHANNELS):
        spec = getattr(cfg, config_name)
        if spec is None or all(_is_zero(axis_spec) for axis_spec in spec):
            channels[name] = None
            continue
        copies = n_quads if per_quad else 1
        channels[name] = [
            _compile_time_function(
                axis_spec, f"{field_prefix}.{config_name}[{axis}]", copies, (seed, channel_index, axis)
            )
            for axis, axis_spec in enumerate(spec)
        ]
    return DisturbanceSource(n_quads, channels, cfg.scale)


def _is_zero(spec: TimeFunction) -> bool:
    """True only when zero is evident without evaluating anything (expressions count as non-zero)."""
    if isinstance(spec, str):
        return False
    if isinstance(spec, (int, float)):
        return spec == 0
    return all(
        isinstance(term, ConstantTerm) and term.value == 0
        or isinstance(term, SineTerm) and term.amplitude == 0 and term.offset == 0
        or isinstance(term, NoiseTerm) and term.std == 0
        for term in spec
    )


def _compile_time_function(spec: TimeFunction, field: str, copies: int, noise_key: tuple) -> Signal:
    if isinstance(spec, (int, float)):
        if not math.isfinite(spec):
            raise ConfigError(field, f"must be a finite number, got {spec}")
        value = float(spec)
        return lambda t: np.full((t.size, 1), value)
    if isinstance(spec, str):
        expression = compile_expression(spec, field)
        return lambda t: expression(t)[:, None]
    terms = [
        _windowed(_compile_term(term, f"{field}[{j}]", copies, (*noise_key, j)), term.window, copies)
        for j, term in enumerate(spec)
    ]

    def total(t: np.ndarray) -> np.ndarray:
        out = np.zeros((t.size, copies))
        for term in terms:  # fixed order, so the floating-point sum is reproducible
            out += term(t)
        return out

    return total


def _compile_term(term, field: str, copies: int, noise_key: tuple) -> Term:
    if isinstance(term, ConstantTerm):
        value = term.value
        return lambda t: value
    if isinstance(term, SineTerm):
        amplitude, omega, phase, offset = term.amplitude, 2 * np.pi * term.frequency_hz, term.phase_rad, term.offset
        return lambda t: (amplitude * np.sin(omega * t + phase) + offset)[:, None]
    if isinstance(term, ExpressionTerm):
        expression = compile_expression(term.expr, field + ".expr")
        return lambda t: expression(t)[:, None]
    if isinstance(term, NoiseTerm):
        return _band_limited_noise(term, copies, noise_key)
    raise TypeError(f"unknown disturbance term {type(term).__name__}")


def _windowed(signal: Term, window: tuple[float, float] | None, copies: int) -> Term:
    if window is None:
        return signal
    start, end = window

    def windowed(t: np.ndarray) -> np.ndarray:
        inside = (t >= start) & (t < end)
        out = np.zeros((t.size, copies))
        if inside.any():  # evaluate only inside, so e.g. log(t-5) from t = 5 s is never fed t < 5
            out[inside] = signal(t[inside])
        return out

    return windowed


def _band_limited_noise(term: NoiseTerm, copies: int, noise_key: tuple) -> Signal:
    """Sum of K sinusoids with random frequencies in (0, bandwidth] and random phases.

    A pure function of t (unlike a filtered random walk), so any block split gives the same values.
    Equal amplitudes std * sqrt(2 / K) make the time-averaged variance exactly std^2.
    """
    seed, channel, axis, term_index = noise_key
    frequencies = np.empty((NOISE_SINUSOIDS, copies))
    phases = np.empty((NOISE_SINUSOIDS, copies))
    for quad in range(copies):
        # SeedSequence mixes the integers itself: no Python hash(), which is salted per process.
        entropy = [_zigzag(k) for k in (seed, term.seed_offset, channel, axis, quad, term_index)]
        rng = np.random.default_rng(entropy)
        frequencies[:, quad] = term.bandwidth_hz * (1.0 - rng.random(NOISE_SINUSOIDS))  # (0, bandwidth]
        phases[:, quad] = rng.uniform(0.0, 2 * np.pi, NOISE_SINUSOIDS)
    omegas = 2 * np.pi * frequencies
    amplitude = term.std * math.sqrt(2.0 / NOISE_SINUSOIDS)

    def noise(t: np.ndarray) -> np.ndarray:
        out = np.empty((t.size, copies))
        sum_of_sines(np.ascontiguousarray(t, dtype=float), omegas, phases, amplitude, out)
        return out

    return noise


@jit
def sum_of_sines(t, omegas, phases, amplitude, out):
    """out[i, c] = amplitude * sum_k sin(omegas[k, c] t[i] + phases[k, c]), summed in k's order
    (a fixed order, so any block split gives the same bits)."""
    for i in range(t.shape[0]):
        for c in range(out.shape[1]):
            total = 0.0
            for k in range(omegas.shape[0]):
                total += np.sin(omegas[k, c] * t[i] + phases[k, c])
            out[i, c] = amplitude * total


def _zigzag(k: int) -> int:
    """Map any int to a distinct non-negative one (SeedSequence rejects negative entropy)."""
    return 2 * k if k >= 0 else -2 * k - 1
