"""Named views into one flat row of floats.

The plant's read-out, the controller's telemetry and the references are each one flat row per
control step, built as a Python list and logged with one `struct` pack per step for all groups
together (sandbox.run.log), since on small arrays the count of numpy calls, not their size, is the
cost. `Layout` gives every part of the row its name and shape, for the controller, the log and the
metrics alike.
"""

from __future__ import annotations

import math

import numpy as np


class Layout:
    def __init__(self, fields: list[tuple[str, tuple[int, ...]]]):
        self.fields = list(fields)
        self.slices: dict[str, tuple[slice, tuple[int, ...]]] = {}
        start = 0
        for name, shape in self.fields:
            size = math.prod(shape)
            self.slices[name] = (slice(start, start + size), shape)
            start += size
        self.size = start

    def view(self, row: np.ndarray, name: str) -> np.ndarray:
        """A view of one field of one row (no copy)."""
        sl, shape = self.slices[name]
        return row[sl].reshape(shape)

    def unpack(self, rows: np.ndarray) -> dict[str, np.ndarray]:
        """(K, size) rows -> {name: (K, *shape)} arrays."""
        k = rows.shape[0]
        return {name: rows[:, sl].reshape((k,) + shape) for name, (sl, shape) in self.slices.items()}
