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


def field_starts(layout_of) -> dict[str, tuple[int, int]]:
    """Each field of a row layout as (a, b): in the row for n quadrotors it starts at a + b n.

    A row is a fixed part and per-quadrotor parts, so its offsets are affine in n; (a, b) are read
    from the layouts for n = 0 and n = 1 and checked for a few n beyond. This is how compiled code,
    where n is known only at run time, finds a field from the layout instead of a hand-kept offset."""
    zero, one = layout_of(0), layout_of(1)
    starts = {name: (sl.start, one.slices[name][0].start - sl.start) for name, (sl, _) in zero.slices.items()}
    for n in (2, 3, 7):
        for name, (sl, _) in layout_of(n).slices.items():
            a, b = starts[name]
            assert sl.start == a + b * n, f"{name}: a row layout whose offsets are not affine in n"
    return starts


# Where each field of the state row starts, (a, b) for a + b n: module-level constants numba compiles in.
_STATE_STARTS = field_starts(state_layout)
X0_AT = _STATE_STARTS["x0"]
V0_AT = _STATE_STARTS["v0"]
R0_AT = _STATE_STARTS["R0"]
OMEGA0_AT = _STATE_STARTS["Omega0"]
X_AT = _STATE_STARTS["x"]
V_AT = _STATE_STARTS["v"]
R_AT = _STATE_STARTS["R"]
OMEGA_AT = _STATE_STARTS["Omega"]
Q_AT = _STATE_STARTS["q"]
OMEGA_Q_AT = _STATE_STARTS["omega"]
TENSION_AT = _STATE_STARTS["tension"]
STRETCH_AT = _STATE_STARTS["stretch"]


def state_size(n: int) -> int:
    return state_layout(n).size


@jit
def field_start(at, n):
    """The index where a field at (a, b) (field_starts) starts in the row for n quadrotors."""
    return at[0] + at[1] * n


@jit
def state_views(row, n):
    """(x0, v0, R0, Omega0, x, v, R, Omega, q, omega) as views of a state row, in `state_layout`
    order, at the layout's offsets (field_starts)."""
    x0 = row[field_start(X0_AT, n):field_start(V0_AT, n)]
    v0 = row[field_start(V0_AT, n):field_start(R0_AT, n)]
    R0 = row[field_start(R0_AT, n):field_start(OMEGA0_AT, n)].reshape(3, 3)
    Omega0 = row[field_start(OMEGA0_AT, n):field_start(X_AT, n)]
    x = row[field_start(X_AT, n):field_start(V_AT, n)].reshape(n, 3)
    v = row[field_start(V_AT, n):field_start(R_AT, n)].reshape(n, 3)
    R = row[field_start(R_AT, n):field_start(OMEGA_AT, n)].reshape(n, 3, 3)
    Omega = row[field_start(OMEGA_AT, n):field_start(Q_AT, n)].reshape(n, 3)
    q = row[field_start(Q_AT, n):field_start(OMEGA_Q_AT, n)].reshape(n, 3)
    omega = row[field_start(OMEGA_Q_AT, n):field_start(TENSION_AT, n)].reshape(n, 3)
    return x0, v0, R0, Omega0, x, v, R, Omega, q, omega


@jit
def tension_view(row, n):
    """The cable tensions (n,) of a state row (state_layout's `tension`)."""
    return row[field_start(TENSION_AT, n):field_start(STRETCH_AT, n)]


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
