"""Where each body's quantities sit in the flat state row (sandbox.core.state.state_layout), payload
first: the index arrays the sensors' kernels gather the truth with, so that one `take` reads every
body at once."""

from __future__ import annotations

import numpy as np

from sandbox.core.layout import Layout


def field_indices(layout: Layout, name: str) -> np.ndarray:
    """The row indices of field `name`, in the field's shape."""
    sl, shape = layout.slices[name]
    return np.arange(sl.start, sl.stop).reshape(shape)


def body_indices(layout: Layout, payload_field: str, quadrotor_field: str) -> np.ndarray:
    """(n + 1, ...) indices: the payload's field (e.g. x0) as row 0, then each quadrotor's (x)."""
    return np.concatenate([field_indices(layout, payload_field)[None], field_indices(layout, quadrotor_field)])
