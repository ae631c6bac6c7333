"""The compiled views of a state row against its named layout: `state_views` and `tension_view`
find their fields through field_starts (sandbox/core/state.py), the affine offsets read from the
layout; each view must be exactly its layout field."""

import numpy as np
import pytest

from sandbox.core.state import state_layout, state_size, state_views, tension_view

NAMES = ("x0", "v0", "R0", "Omega0", "x", "v", "R", "Omega", "q", "omega")


@pytest.mark.parametrize("n", [1, 2, 3, 4, 7])
def test_the_compiled_views_are_the_layouts_fields(n):
    layout = state_layout(n)
    assert state_size(n) == layout.size
    row = np.arange(layout.size, dtype=float)  # every entry names its own index
    for name, view in zip(NAMES, state_views(row, n)):
        np.testing.assert_array_equal(view, layout.view(row, name), err_msg=name)
    np.testing.assert_array_equal(tension_view(row, n), layout.view(row, "tension"))
