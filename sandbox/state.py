"""What the plant reports and the controller reads: the measured state of the whole system.

The state is one flat row of floats (`state_layout`). A plant hands it over as a Python list (`row`)
or as a numpy array (`flat`); the other form is made only when something asks for it, since the
closed loop itself (controller, divergence check, log) needs no numpy array of the state
(docs/performance.md). `SystemState` gives numpy views of it, stacked over the n quadrotors as
(n, 3) vectors and (n, 3, 3) rotations; `StateLists` gives the same numbers as Python floats for the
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
class StateLists:
    """The state as Python floats: vectors are 3-sequences, rotations are 3 row sequences; per
    quadrotor quantities are lists over i."""

    x0: tuple
    v0: tuple
    R0: tuple
    Omega0: tuple
    x: list
    v: list
    R: list
    Omega: list
    q: list
    omega: list


class SystemState:
    """Numpy views of the flat state row (by `state_layout` name), plus the same numbers as floats.

    Give `flat` (a numpy row) or `row` (a list of floats in the same order): `state.flat` builds the
    numpy row from the list on first use, `state.row` the list from the numpy row."""

    def __init__(self, t: float, flat: np.ndarray | None, layout: Layout, lists: StateLists, row: list | None = None):
        if flat is None and row is None:
            raise ValueError("SystemState needs the state as a numpy row (flat) or as a list (row)")
        self.t = t
        self._flat = flat
        self._row = row
        self.layout = layout
        self._lists = lists

    @property
    def flat(self) -> np.ndarray:
        """The whole row as a numpy array; one isfinite() covers everything."""
        flat = self._flat
        if flat is None:
            flat = self._flat = np.array(self._row, dtype=float)
        return flat

    @property
    def row(self) -> list:
        """The whole row as Python floats (what the runner checks and logs)."""
        row = self._row
        if row is None:
            row = self._row = self._flat.tolist()
        return row

    def __getattr__(self, name: str) -> np.ndarray:
        layout = self.__dict__["layout"]
        if name in layout.slices:
            return layout.view(self.flat, name)
        raise AttributeError(name)

    @property
    def n(self) -> int:
        return self.layout.slices["tension"][1][0]

    def lists(self) -> StateLists:
        return self._lists


@dataclass
class QuadCommand:
    """Held by the plant between control steps and applied before every physics step."""

    thrust: list[float]  # (n,) N, along each quadrotor's body z axis
    moment: list[tuple[float, float, float]]  # (n, 3) N m, quadrotor body frame
