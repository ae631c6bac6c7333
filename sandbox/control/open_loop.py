"""A scheduled command instead of a controller: the open-loop excitation of `sandbox crosscheck`
(and of tests that hold a plant at a known wrench), run by the same Runner as every controller."""

from __future__ import annotations

import numpy as np

from sandbox.core.tunables import TunableSet
from sandbox.core.layout import Layout
from sandbox.core.state import Command


class ScheduledCommand:
    """Step k commands thrust[k] (n,) and moment[k] (n, 3), whatever the state; the last row is held."""

    name = "open_loop"

    def __init__(self, thrust: np.ndarray, moment: np.ndarray, control_dt: float):
        self.thrust_schedule = np.asarray(thrust, dtype=float)
        self.moment_schedule = np.asarray(moment, dtype=float)
        n = self.thrust_schedule.shape[1]
        self.dt = float(control_dt)
        self.telemetry_layout = Layout([("thrust_cmd", (n,)), ("moment_cmd", (n, 3))])
        self.telemetry = np.zeros(self.telemetry_layout.size)
        self.command = Command.from_telemetry(self.telemetry, self.telemetry_layout)
        self.tunables = TunableSet([])  # nothing to tune: the schedule is fixed

    def reset(self) -> None:
        pass

    def update(self, t: float, state: np.ndarray, ref: np.ndarray) -> Command:
        k = min(int(round(t / self.dt)), self.thrust_schedule.shape[0] - 1)
        self.command.thrust[:] = self.thrust_schedule[k]
        self.command.moment[:] = self.moment_schedule[k]
        return self.command
