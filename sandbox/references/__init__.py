"""Payload reference trajectories (position to jerk, attitude to angular acceleration)."""

from typing import TYPE_CHECKING

import numpy as np

from sandbox.core.layout import Layout
from sandbox.references.trajectories import Reference, Trajectory, build_trajectory

if TYPE_CHECKING:  # the stage protocol (a name clash with the sample type Reference above)
    from sandbox.core import protocols

# The reference row a controller receives each step, and the log's reference group: in this order.
REFERENCE_LAYOUT = Layout([("x0_ref", (3,)), ("v0_ref", (3,)), ("a0_ref", (3,)), ("R0_ref", (3, 3)),
                           ("Omega0_ref", (3,)), ("Omega0_dot_ref", (3,)), ("j0_ref", (3,))])


def reference_rows(trajectory: "protocols.Reference", times: np.ndarray) -> np.ndarray:
    """(len(times), REFERENCE_LAYOUT.size): the reference row of each time, in the layout's order."""
    r = trajectory.sample(times)
    return np.ascontiguousarray(np.concatenate([r.x, r.v, r.a, r.R.reshape(-1, 9), r.Omega, r.Omega_dot, r.j], axis=1))


__all__ = ["REFERENCE_LAYOUT", "Reference", "Trajectory", "build_trajectory", "reference_rows"]
