"""The stages of one control step, as typed protocols: one home for what each stage takes and gives.

    truth (Plant) -> Sensors -> Estimator -> Controller -> CommandDelay -> Actuators -> Plant

References, disturbances and wind are pure functions of time (and position) sampled by the runner
(sandbox/references, sandbox/disturbances, sandbox/aero). Every stage has an ideal implementation;
the runner (sandbox/run/runner.py) is the only loop that advances time, and it skips an ideal stage
entirely rather than calling a pass-through. Stages meet only through these protocols and the
arrays of sandbox/core/state.py: no stage imports another stage's package.

Arrays are float64 numpy arrays in SI units and the frames of sandbox/core/conventions.py. A state row
is `sandbox.core.state.state_layout(n)`; a reference row is `sandbox.references.REFERENCE_LAYOUT`.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np

from sandbox.control.tunables import TunableSet
from sandbox.core.layout import Layout
from sandbox.core.state import Command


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

    def read(self, out: np.ndarray | None = None) -> np.ndarray:
        """The true state row (into `out`, default the plant's own `truth`)."""

    def apply(self, wrench: np.ndarray) -> None:
        """Hold body-frame wrenches (n + 1, 6) = [force, moment] per body, payload first, until the next call."""

    def step(self, count: int) -> None:
        """Advance `count` physics steps with the held wrench."""

    def set_payload_mass(self, mass: float, inertia_diag: np.ndarray | None = None) -> None:
        """Change the true payload (inertia scales with mass unless given)."""

    def close(self) -> None: ...


@runtime_checkable
class Sensors(Protocol):
    """What the vehicles measure of the truth at the control rate (motion capture, gyroscopes)."""

    def measure(self, t: float, truth: np.ndarray) -> object:
        """A measurement for the estimator: what arrived at time t (possibly nothing new)."""


@runtime_checkable
class Estimator(Protocol):
    """From measurements to the state the controller reads (sandbox/estimation)."""

    def estimate(self, truth: np.ndarray, measurements: object) -> np.ndarray:
        """The estimated state row (state_layout) of this control step; stretch is not estimated (0).
        `truth` is the true state row, which only the ideal estimator passes through."""

    def observe_command(self, thrust: np.ndarray) -> None:
        """The thrusts (n,) the controller just commanded: the input the tension estimate uses."""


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

    def update(self, t: float, state: np.ndarray, ref: np.ndarray) -> Command: ...


@runtime_checkable
class CommandDelay(Protocol):
    """Commands reach the actuators a fixed number of control steps late."""

    def push(self, command: Command) -> Command:
        """Store this step's command; return the one to apply now."""


@runtime_checkable
class Actuators(Protocol):
    """From the command to what the vehicles deliver: body wrenches per physics step."""

    def actuate(self, command: Command, truth: np.ndarray) -> np.ndarray:
        """(substeps, n, 6) or (1, n, 6) body-frame [force, moment] per quadrotor per physics step."""
