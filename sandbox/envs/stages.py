"""The stages an environment puts into an assembly before the Runner is built (sandbox/core/protocols.py
protocols), so that the agent's action is what the runner applies and the observation is what the
controller will read, while the Runner itself stays the one loop of every run.

- `ActionCommand`: the controller of the `wrench` and `rotors` modes: it commands what the env
  wrote into it, whatever the state (as sandbox/control/open_loop.py's schedule does).
- `SpeedDrivenRotors`: the actuator of the `rotors` mode: the runner's `step(thrust, moment)`
  becomes `RotorActuator.step_speeds` of the agent's speeds (the mixer is skipped).

The observation is the runner's own `observe()` phase (read once per step), so the env measures
nothing twice and the run is bit for bit what `sandbox run` gives.
"""

from __future__ import annotations

import numpy as np

from sandbox.core.tunables import TunableSet
from sandbox.core.layout import Layout
from sandbox.core.state import Command


class ActionCommand:
    """thrust (n,) N and moment (n, 3) N m set by the env before each runner step; with `speeds`,
    also the commanded rotor speeds (n, 4) rad/s, logged as `speed_cmd`."""

    def __init__(self, n: int, speeds: bool = False):
        self.name = "env_rotors" if speeds else "env_wrench"
        fields = [("thrust_cmd", (n,)), ("moment_cmd", (n, 3))] + ([("speed_cmd", (n, 4))] if speeds else [])
        self.telemetry_layout = Layout(fields)
        self.telemetry = np.zeros(self.telemetry_layout.size)
        self.command = Command.from_telemetry(self.telemetry, self.telemetry_layout)
        self.speeds = self.telemetry_layout.view(self.telemetry, "speed_cmd") if speeds else None
        self.tunables = TunableSet([])  # the agent is the controller: nothing to tune live

    def reset(self) -> None:
        self.telemetry[:] = 0.0

    def update(self, t: float, state: np.ndarray, ref: np.ndarray) -> Command:
        return self.command


class SpeedDrivenRotors:
    """The actuator of the `rotors` mode: a RotorActuator whose control step runs the agent's
    speeds (n, 4) rad/s (`RotorActuator.step_speeds`), ignoring the (f, M) the runner passes."""

    model = "rotors"

    def __init__(self, rotors, speeds: np.ndarray):
        self.rotors = rotors
        self.speeds = speeds  # a view the env writes (ActionCommand.speeds)
        self.applied, self.reduced = rotors.applied, rotors.reduced
        self.rotor_speeds, self.rotor_limit = rotors.rotor_speeds, rotors.rotor_limit
        self.tunables = rotors.tunables
        self.limits, self.reset = rotors.limits, rotors.reset
        self.speed_min, self.speed_max, self.A = rotors.speed_min, rotors.speed_max, rotors.A
        self.commanded_speeds, self.layout = rotors.commanded_speeds, rotors.layout

    def step(self, thrust, moment) -> np.ndarray:
        return self.rotors.step_speeds(self.speeds)
