"""Named slots of the flat parameter and memory arrays the compiled kernels read.

A level keeps its parameters in one float array and names each entry by a module-level int
(`p[KR0]`), which numba reads as a compile-time constant. `Slots` hands those ints out in the
order the names are written, one name per line, and counts them, so the array's size follows the
list: adding a name cannot leave an index and the count out of step.

    scalar = Slots()
    KR0 = scalar.next()  # kR0 of Eq. 8
    KOMEGA0 = scalar.next()
    N_SCALARS = scalar.count

`take(size)` hands out a block of `size` consecutive entries and returns its start (the levels'
blocks inside the controller's one parameter array).
"""

from __future__ import annotations


class Slots:
    """Consecutive indices of one flat array, handed out in the order they are asked for."""

    def __init__(self) -> None:
        self.count = 0  # the entries handed out so far: the array's size once all are named

    def next(self) -> int:
        """The index of the next single entry."""
        return self.take(1)

    def take(self, size: int) -> int:
        """The start of the next block of `size` entries."""
        start = self.count
        self.count += int(size)
        return start
