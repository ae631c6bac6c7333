"""Command delay: the actuators receive the command of `steps` control steps earlier (the `delay:`
section). A ring buffer of commands, filled at the start with the rest command (the thrust that
holds the rest state, zero moments): before the first command arrives the vehicles hold still."""

from __future__ import annotations

import numpy as np

from sandbox.core.state import Command
from sandbox.core.tunables import NO_TUNABLES


class CommandDelay:
    tunables = NO_TUNABLES  # the delay is a whole number of steps, fixed by the ring buffer's size

    def __init__(self, steps: int, rest_thrust: np.ndarray, rest_moment: np.ndarray):
        self.steps = int(steps)
        n = len(rest_thrust)
        self._thrust = np.tile(np.asarray(rest_thrust, dtype=float), (self.steps, 1))
        self._moment = np.tile(np.asarray(rest_moment, dtype=float), (self.steps, 1, 1)).reshape(self.steps, n, 3)
        self._k = 0
        self._out = Command(thrust=np.zeros(n), moment=np.zeros((n, 3)))

    def push(self, command: Command) -> Command:
        """Store this step's command; return the one pushed `steps` calls ago (a copy)."""
        slot = self._k % self.steps
        self._out.thrust[:] = self._thrust[slot]
        self._out.moment[:] = self._moment[slot]
        self._thrust[slot] = command.thrust
        self._moment[slot] = command.moment
        self._k += 1
        return self._out
