"""What the run is asked to follow and what pushes it: references and disturbances, sampled by time.

Both are pure functions of time (sandbox/references, sandbox/disturbances), so they are sampled as
numpy arrays a block of control steps at a time and a step takes its rows by index. Any block
split gives the same values; the runner, the bench's layers and the learning environment read them
through this one object, so they see the same samples.
"""

from __future__ import annotations

import numpy as np

from sandbox.references import reference_rows

BLOCK_STEPS = 1000  # control steps sampled at once: numpy's per-call cost spread over a block


class Schedule:
    """`at(k)` -> (reference row, unscaled disturbance row) of control step k, as views of the
    current block (valid until the next block is sampled). `disturbances` may be None (references only)."""

    def __init__(self, trajectory, disturbances, control_dt: float, block: int = BLOCK_STEPS):
        self.trajectory, self.disturbances = trajectory, disturbances
        self.control_dt, self.block = float(control_dt), int(block)
        self.start = -1
        self.references = np.zeros((0, 0))
        self.pushes = np.zeros((0, 0))

    def times(self, k: int) -> np.ndarray:
        """The times (s) of the block of steps that starts at step k."""
        return (k + np.arange(self.block)) * self.control_dt

    def at(self, k: int) -> tuple[np.ndarray, np.ndarray]:
        i = k - self.start
        if self.start < 0 or not 0 <= i < self.block:
            self._sample(k)
            i = 0
        return self.references[i], self.pushes[i]

    def reference(self, k: int) -> np.ndarray:
        return self.at(k)[0]

    def _sample(self, k: int) -> None:
        self.start = k
        times = self.times(k)
        self.references = reference_rows(self.trajectory, times)
        if self.disturbances is not None:
            self.pushes = np.ascontiguousarray(self.disturbances.sample_rows(times))
        else:
            self.pushes = np.zeros((self.block, 0))
