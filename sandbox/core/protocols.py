"""The stages of one control step, as typed protocols: what the runner calls on each, and nothing more.

    truth (Plant) -> Sensors -> Estimator -> Controller -> CommandDelay -> Actuators -> Plant
                     with Aerodynamics, Disturbances and References as functions of time and position

Each protocol is written from sandbox/run/runner.py's calls (and the assembly's, for `reset` and
`limits`); tests/unit/test_protocols.py checks every shipped implementation against them, and the
type checker checks the runner's use. Every stage has an ideal implementation, and an ideal
sensing, estimation, delay or aerodynamics stage is None in the assembly: the runner skips it.
Stages meet only through these protocols and the arrays of sandbox/core/state.py.

Arrays are float64 numpy arrays in SI units and the frames of sandbox/core/conventions.py. A state
row is `sandbox.core.state.state_layout(n)`; a reference row is `sandbox.references.REFERENCE_LAYOUT`.
Every stage lists its live-tunable parameters as `tunables` (sandbox/core/tunables.py; may be empty).
"""

from __future__ import annotations

from typing import Any, Protocol, runtime_checkable

import numpy as np

from sandbox.core.layout import Layout
from sandbox.core.measurements import Measurements
from sandbox.core.state import Command
from sandbox.core.tunables import TunableSet


@runtime_checkable
class Plant(Protocol):
    """The truth: bodies, cables and physics. Advances only when the runner calls `step`."""

    n: int  # quadrotors
    dt: float  # physics step, s
    t: float  # simulated time, s
    drives: str  # "quadrotors" (wrench rows: payload, then quadrotors) or "payload" (payload-only)
    truth: np.ndarray  # the plant's own state row, refreshed by `read`
    taut: np.ndarray  # (n,) 1.0 while a cable holds its length
    broken: np.ndarray  # (n,) 1.0 once a cable broke
    events: list  # one dict per cable break: t_s, cable, tension_N, max_tension_N
    payload_mass: float  # the true payload mass, kg
    rest_thrust: np.ndarray  # (n,) the thrust that holds the rest state, N
    tunables: TunableSet  # payload_mass

    def read(self, out: np.ndarray | None = None) -> np.ndarray:
        """The true state row (into `out`, default the plant's own `truth`, which it returns)."""
        ...

    def apply(self, wrench: np.ndarray, cable_forces: np.ndarray | None = None) -> None:
        """Hold body-frame wrenches [force, moment] per body, payload first, until the next call:
        (n + 1, 6), or (substeps, n + 1, 6) for one per physics step. `cable_forces` (n, 3): the
        payload-only plant's cable pulls (the other plants take none)."""
        ...

    def step(self, count: int) -> None:
        """Advance `count` physics steps with the held wrench."""
        ...

    def set_payload_mass(self, mass: float, inertia_diag: np.ndarray | None = None) -> None:
        """Change the true payload (inertia scales with mass unless given)."""
        ...

    def close(self) -> None: ...


@runtime_checkable
class Sensors(Protocol):
    """What the vehicles measure of the truth at the control rate (motion capture, gyroscopes, IMU)."""

    tunables: TunableSet  # noise_scale

    def measure(self, k: int, truth: np.ndarray) -> Measurements:
        """What arrived by control step k (a motion-capture sample may be missing or late)."""
        ...


@runtime_checkable
class Estimator(Protocol):
    """From measurements to the state the controller reads (sandbox/estimation)."""

    tunables: TunableSet

    def estimate(self, truth: np.ndarray, measurements: Measurements) -> np.ndarray:
        """The estimated state row (state_layout) of this control step. `truth` is the true state
        row, which only the ideal estimator passes through."""
        ...

    def observe_command(self, thrust: np.ndarray) -> None:
        """The thrusts (n,) the controller just commanded: the input the tension estimate uses."""
        ...


@runtime_checkable
class Controller(Protocol):
    """A controller of the whole team (the template: docs/guides/your-controller.md).

    Inputs each control step: t (s), the estimated state row (state_layout: payload pose and
    velocities, each quadrotor's pose and body rates, cable directions q_i and rates omega_i) and
    the reference row (REFERENCE_LAYOUT: payload position to jerk, attitude to angular acceleration,
    rates in the payload body frame). Output: a Command of views into `telemetry` whose thrust (n,)
    N acts along each quadrotor's body z axis and whose moment (n, 3) N m is in each body frame.
    Everything the controller knows of the system is its own model; it never sees the plant."""

    name: str
    telemetry_layout: Layout  # what it logs every step; must include thrust_cmd (n,) and moment_cmd (n, 3)
    telemetry: np.ndarray  # the row it writes, telemetry_layout.size floats
    tunables: TunableSet  # documented live-tunable parameters (may be empty)

    def reset(self) -> None:
        """Memory (estimates, integrators) back to the start."""
        ...

    def update(self, t: float, state: np.ndarray, ref: np.ndarray) -> Command: ...


@runtime_checkable
class RotorTelemetry(Protocol):
    """Each quadrotor's rotor speeds as its ESCs report them (sandbox/sensing/rotor_speeds.py)."""

    tunables: TunableSet

    def measure(self, k: int, speeds: np.ndarray) -> np.ndarray:
        """The reading (n, 4) rad/s held at control step k, from the true speeds (n, 4)."""
        ...


@runtime_checkable
class CommandDelay(Protocol):
    """Commands reach the actuators a fixed number of control steps late."""

    tunables: TunableSet

    def push(self, command: Command) -> Command:
        """Store this step's command; return the one to apply now."""
        ...


@runtime_checkable
class Actuators(Protocol):
    """From the command to what the vehicles deliver: body wrenches per physics step."""

    model: str  # "wrench" (ideal) or "rotors"
    applied: np.ndarray  # (n, 4) [f, M_x, M_y, M_z] in the last physics step
    reduced: np.ndarray  # (n, 3) bool: the thrust / tilt / yaw part of the last command was given up
    rotor_speeds: np.ndarray | None  # (n, 4) rad/s, or None without rotors
    rotor_limit: np.ndarray | None  # (n, 4) int8: -1 / 0 / +1 at the bottom / inside / top speed
    tunables: TunableSet  # the motors' time constants (listed as not applying without rotors)

    def reset(self, thrust: np.ndarray, moment: np.ndarray) -> None:
        """The state of vehicles that have held this command for long (the rest state)."""
        ...

    def limits(self) -> tuple[float, float, tuple[float, float, float]]:
        """(thrust_min, thrust_max, moment_max per body axis): what the controller may plan for."""
        ...

    def step(self, thrust: np.ndarray, moment: np.ndarray) -> np.ndarray:
        """(substeps, n, 6) body-frame [force, moment] per quadrotor per physics step."""
        ...


@runtime_checkable
class Aerodynamics(Protocol):
    """Drag and wind on the bodies from the state at the start of the step, held over it."""

    wind: np.ndarray  # (n + 1, 3) the wind at each quadrotor, then at the payload, after a step
    tunables: TunableSet  # wind_speed, turbulence_w20

    def step(self, t: float, x0: np.ndarray, v0: np.ndarray, R0: np.ndarray, x: np.ndarray, v: np.ndarray,
             R: np.ndarray, Omega: np.ndarray, thrust: np.ndarray,
             rotor_speeds: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """(quad wrench (n, 6), payload wrench (6,)) in the body frames."""
        ...


@runtime_checkable
class Disturbances(Protocol):
    """The paper's Delta terms as pure functions of time, with a live factor per channel."""

    scales: np.ndarray  # (4,) payload force, payload moment, quadrotor force, quadrotor moment
    tunables: TunableSet  # one factor per channel

    def sample_rows(self, t: np.ndarray) -> np.ndarray:
        """(T, 6 + 6 n) unscaled rows at the times t (T,)."""
        ...


@runtime_checkable
class Reference(Protocol):
    """The payload's reference trajectory, a pure function of time."""

    def sample(self, t: np.ndarray) -> Any:
        """Positions to jerk and attitudes to angular accelerations at the times t (T,)."""
        ...


STAGES: dict[str, type] = {"plant": Plant, "sensors": Sensors, "estimator": Estimator, "controller": Controller,
                           "delay": CommandDelay, "actuator": Actuators, "aerodynamics": Aerodynamics,
                           "disturbances": Disturbances, "trajectory": Reference, "rotor_telemetry": RotorTelemetry}


def conformance(stage: object, protocol: type) -> list[str]:
    """What `stage` lacks to meet `protocol`, one line each (empty: it conforms): every attribute
    and method the protocol names, and for each method the protocol's parameters, by name and in
    order (an implementation may add parameters of its own after them, with defaults)."""
    import inspect

    problems = []
    members = [name for name in dir(protocol) if not name.startswith("_")]
    members += [name for name in getattr(protocol, "__annotations__", {}) if name not in members]
    for name in sorted(set(members)):
        if not hasattr(stage, name):
            problems.append(f"{type(stage).__name__} has no '{name}' ({protocol.__name__})")
            continue
        wanted = getattr(protocol, name, None)
        if not callable(wanted):
            continue
        given = getattr(stage, name)
        if not callable(given):
            problems.append(f"{type(stage).__name__}.{name} is not callable ({protocol.__name__})")
            continue
        expected = list(inspect.signature(wanted).parameters.values())[1:]  # without self
        try:
            actual = list(inspect.signature(given).parameters.values())
        except (TypeError, ValueError):
            continue  # a builtin without a signature: nothing to compare
        names = [p.name for p in actual[:len(expected)]]
        if names != [p.name for p in expected]:
            problems.append(f"{type(stage).__name__}.{name}{inspect.signature(given)} does not take "
                            f"({', '.join(p.name for p in expected)}) as {protocol.__name__} says")
            continue
        extra = [p for p in actual[len(expected):] if p.default is inspect.Parameter.empty
                 and p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD)]
        if extra:
            problems.append(f"{type(stage).__name__}.{name} needs {', '.join(p.name for p in extra)}, which "
                            f"{protocol.__name__} does not pass")
    return problems
