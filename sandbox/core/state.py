"""The state of the whole system, as the plant reports it (truth) and the controller reads it
(estimate): one flat row of floats per control step, in `state_layout(n)` order.

Stages exchange this row as a numpy array; `state_views` (compiled) and `Layout.view` (Python) give
named views of it, stacked over the n quadrotors as (n, 3) vectors and (n, 3, 3) rotations.
Conventions are those of `sandbox.core.conventions` (ENU, R body->world, Omega in the body frame, q_i
from quadrotor i to its attachment point).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sandbox.core.jit import jit
from sandbox.core.layout import Layout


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


def state_size(n: int) -> int:
    return 18 + 26 * n


@jit
def state_views(row, n):
    """(x0, v0, R0, Omega0, x, v, R, Omega, q, omega) as views of a state row, in `state_layout`
    order (tests/test_state.py checks the offsets against the layout)."""
    a = 18 + 3 * n
    b = a + 3 * n
    c = b + 9 * n
    d = c + 3 * n
    e = d + 3 * n
    f = e + 3 * n
    return (row[0:3], row[3:6], row[6:15].reshape(3, 3), row[15:18], row[18:a].reshape(n, 3),
            row[a:b].reshape(n, 3), row[b:c].reshape(n, 3, 3), row[c:d].reshape(n, 3), row[d:e].reshape(n, 3),
            row[e:f].reshape(n, 3))


@jit
def tension_view(row, n):
    """The cable tensions (n,) of a state row (state_layout's `tension`)."""
    start = 18 + 24 * n
    return row[start:start + n]


class StateView:
    """Named numpy views of a state row (by `state_layout` name), for Python-side readers."""

    def __init__(self, row: np.ndarray, n: int):
        self.row = row
        self.n = n
        self.layout = state_layout(n)

    def __getattr__(self, name: str) -> np.ndarray:
        layout = self.__dict__["layout"]
        if name in layout.slices:
            return layout.view(self.__dict__["row"], name)
        raise AttributeError(name)


@dataclass
class Command:
    """What a controller hands the actuators each control step: views into its telemetry row.

    thrust (n,) N along each body z axis; moment (n, 3) N m in each body frame. A controller may
    also give the payload wrench (F_d world, M_d payload body) and the cable forces mu_d (world):
    a plant without quadrotors (payload-only) applies those instead."""

    thrust: np.ndarray
    moment: np.ndarray
    F_d: np.ndarray | None = None
    M_d: np.ndarray | None = None
    mu_d: np.ndarray | None = None

    @classmethod
    def from_telemetry(cls, row: np.ndarray, layout: Layout) -> "Command":
        def view(name):
            return layout.view(row, name) if name in layout.slices else None

        return cls(thrust=view("thrust_cmd"), moment=view("moment_cmd"), F_d=view("F_d"), M_d=view("M_d"),
                   mu_d=view("mu_d"))
