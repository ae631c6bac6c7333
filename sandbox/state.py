"""What the plant reports and the controller reads: the measured state of the whole system.

The state is one flat row of floats (`state_layout`), so it is built with one numpy call and logged
with one assignment. `SystemState` gives numpy views of it, stacked over the n quadrotors as (n, 3)
vectors and (n, 3, 3) rotations; `StateLists` gives the same numbers as Python floats for the
controller's per-element arithmetic. Conventions are those of `sandbox.conventions` (ENU, R
body->world, Omega in the body frame, q_i from quadrotor i to its attachment point).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sandbox.layout import Layout


def state_layout(n: int) -> Layout:
    return Layout([
        ("x0", (3,)),  # payload centre of mass, world
        ("v0", (3,)),  # payload velocity, world
        ("R0", (3, 3)),  # payload attitude
        ("Omega0", (3,)),  # payload angular velocity, payload body frame
        ("x", (n, 3)),  # quadrotor positions, world
        ("v", (n, 3)),  # quadrotor velocities, world
        ("R", (n, 3, 3)),  # quadrotor attitudes
        ("Omega", (n, 3)),  # quadrotor angular velocities, their body frames
        ("q", (n, 3)),  # unit cable directions, quadrotor -> attachment point, world
        ("omega", (n, 3)),  # cable angular velocities q x q_dot, world
        ("tension", (n,)),  # signed cable tension, N; negative = the rod is in compression
        ("stretch", (n,)),  # |quadrotor-to-attachment distance| - l_i, m (constraint error)
    ])


@dataclass
class SystemState:
    t: float
    flat: np.ndarray  # the whole row; one isfinite() or one log assignment covers everything
    layout: Layout

    def __getattr__(self, name: str) -> np.ndarray:
        layout = self.__dict__["layout"]
        if name in layout.slices:
            return layout.view(self.__dict__["flat"], name)
        raise AttributeError(name)

    @property
    def n(self) -> int:
        return self.layout.slices["tension"][1][0]

    def lists(self) -> "StateLists":
        return StateLists(self.flat.tolist(), self.n)


class StateLists:
    """The state as Python floats: vectors are 3-lists, rotations are 3 row lists."""

    def __init__(self, row: list[float], n: int):
        self.x0, self.v0 = row[0:3], row[3:6]
        self.R0 = (row[6:9], row[9:12], row[12:15])
        self.Omega0 = row[15:18]
        o = 18
        self.x = [row[o + 3 * i: o + 3 * i + 3] for i in range(n)]
        o += 3 * n
        self.v = [row[o + 3 * i: o + 3 * i + 3] for i in range(n)]
        o += 3 * n
        self.R = [(row[o + 9 * i: o + 9 * i + 3], row[o + 9 * i + 3: o + 9 * i + 6], row[o + 9 * i + 6: o + 9 * i + 9])
                  for i in range(n)]
        o += 9 * n
        self.Omega = [row[o + 3 * i: o + 3 * i + 3] for i in range(n)]
        o += 3 * n
        self.q = [row[o + 3 * i: o + 3 * i + 3] for i in range(n)]
        o += 3 * n
        self.omega = [row[o + 3 * i: o + 3 * i + 3] for i in range(n)]


@dataclass
class QuadCommand:
    """Held by the plant between control steps and applied before every physics step."""

    thrust: list[float]  # (n,) N, along each quadrotor's body z axis
    moment: list[tuple[float, float, float]]  # (n, 3) N m, quadrotor body frame
