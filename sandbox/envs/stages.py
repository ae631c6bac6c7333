"""The stages an environment puts into an assembly before the Runner is built (sandbox/core/protocols.py
protocols), so that the agent's action is what the runner applies and the observation is what the
controller will read, while the Runner itself stays the one loop of every run.

- `ActionCommand`: the controller of the `wrench` and `rotors` modes: it commands what the env
  wrote into it, whatever the state (as sandbox/control/open_loop.py's schedule does).
- `SpeedDrivenRotors`: the actuator of the `rotors` mode: the runner's `step(thrust, moment)`
  becomes `RotorActuator.step_speeds` of the agent's speeds (the mixer is skipped).
- `Lookahead`: with sensors on, the estimate of step k is computed when the env needs it for the
  observation (after step k - 1) and handed to the runner at step k instead of computing it again:
  the same calls, in the same order, once each, so the run is bit for bit what it would be.
"""

from __future__ import annotations

import numpy as np

from sandbox.control.tunables import TunableSet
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
    """A RotorActuator whose control step runs the speeds in `speeds` (n, 4), ignoring (f, M)."""

    def __init__(self, rotors, speeds: np.ndarray):
        self.rotors = rotors
        self.speeds = speeds  # a view the env writes (ActionCommand.speeds)

    def step(self, thrust, moment) -> np.ndarray:
        return self.rotors.step_speeds(self.speeds)

    def __getattr__(self, name):  # applied, rotor_speeds, rotor_limit, reduced, limits, A, ...
        return getattr(self.__dict__["rotors"], name)


class _Ahead:
    """The measurement the runner asks for at the step whose estimate is already known."""


class Lookahead:
    """Wraps the sensors and the estimator (`sensors`, `estimator` go into the assembly)."""

    def __init__(self, sensors, estimator):
        self._sensors, self._estimator = sensors, estimator
        self._k = -1
        self._estimate = None
        self._token = _Ahead()
        self.sensors = _Sensors(self)
        self.estimator = _Estimator(self)

    def peek(self, k: int, truth: np.ndarray) -> np.ndarray:
        """What the controller reads at step k (its truth row given): measured and estimated now, once."""
        if k != self._k:
            measurement = self._sensors.measure(k, truth)
            self._estimate = np.array(self._estimator.estimate(truth, measurement))
            self._k = k
        return self._estimate


class _Sensors:
    def __init__(self, ahead: Lookahead):
        self._ahead = ahead

    def measure(self, k, truth):
        ahead = self._ahead
        return ahead._token if k == ahead._k else ahead._sensors.measure(k, truth)

    def __getattr__(self, name):  # noise_scale (the runner's live event)
        return getattr(self.__dict__["_ahead"]._sensors, name)

    def __setattr__(self, name, value):
        if name == "_ahead":
            object.__setattr__(self, name, value)
        else:
            setattr(self._ahead._sensors, name, value)


class _Estimator:
    def __init__(self, ahead: Lookahead):
        self._ahead = ahead

    def estimate(self, truth, measurement):
        ahead = self._ahead
        if measurement is ahead._token:
            return ahead._estimate
        return ahead._estimator.estimate(truth, measurement)

    def __getattr__(self, name):
        return getattr(self.__dict__["_ahead"]._estimator, name)


class SharedRead:
    """Wraps the plant so the env's read of the state a step ended in is the runner's read at the
    start of the next step: one PyBullet read-out per control step, into the plant's own row, as
    without the env. `peek()` reads; the runner's next `read()` gets that row without reading again."""

    def __init__(self, plant):
        self.plant = plant
        self._fresh = False

    def peek(self) -> np.ndarray:
        if not self._fresh:
            self.plant.read()
            self._fresh = True
        return self.plant.truth

    def read(self, out=None):
        if self._fresh and out is None:
            self._fresh = False
            return self.plant.truth
        self._fresh = False
        return self.plant.read(out)

    def step(self, count: int) -> None:
        self._fresh = False
        self.plant.step(count)

    def set_payload_mass(self, mass, inertia_diag=None) -> None:
        self._fresh = False  # the next read must see the new payload (the runner's live event)
        self.plant.set_payload_mass(mass, inertia_diag)

    def __getattr__(self, name):  # truth, taut, broken, events, apply, close, rest_thrust, ...
        return getattr(self.__dict__["plant"], name)
