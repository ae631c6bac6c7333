"""Small-array linear algebra for the compiled control levels.

Vectors are 3-arrays; stacked vectors are (n, 3) rows, one per cable or quadrotor; rotations are
(3, 3), stacked (n, 3, 3). Every helper is written as explicit loops over components, for two
reasons: numba's `np.dot` and `@` need SciPy's BLAS, which this project does not depend on, and a
loop sums in a fixed order, so a compiled run and an uncompiled run (NUMBA_DISABLE_JIT=1) give
the same numbers and the same seed gives the same bits.

"""

from __future__ import annotations

import numpy as np
from sandbox.core.jit import jit


@jit
def cross(a, b):
    out = np.empty(3)
    out[0] = a[1] * b[2] - a[2] * b[1]
    out[1] = a[2] * b[0] - a[0] * b[2]
    out[2] = a[0] * b[1] - a[1] * b[0]
    return out


@jit
def mat_vec(m, v):
    """m v"""
    out = np.empty(3)
    for r in range(3):
        out[r] = m[r, 0] * v[0] + m[r, 1] * v[1] + m[r, 2] * v[2]
    return out


@jit
def mat_t_vec(m, v):
    """m^T v"""
    out = np.empty(3)
    for c in range(3):
        out[c] = m[0, c] * v[0] + m[1, c] * v[1] + m[2, c] * v[2]
    return out


@jit
def mat_t_mat(a, b):
    """a^T b"""
    out = np.empty((3, 3))
    for r in range(3):
        for c in range(3):
            out[r, c] = a[0, r] * b[0, c] + a[1, r] * b[1, c] + a[2, r] * b[2, c]
    return out


@jit
def vee_antisym(m):
    """(m - m^T)^vee / 2: the rotation-error map of Lee 2010, applied to m = R_d^T R."""
    out = np.empty(3)
    out[0] = 0.5 * (m[2, 1] - m[1, 2])
    out[1] = 0.5 * (m[0, 2] - m[2, 0])
    out[2] = 0.5 * (m[1, 0] - m[0, 1])
    return out


# ----------------------------------------------------------------------------- stacked rows (n, 3)
@jit
def matvec_flat(m, v):
    """m v for a general (r, c) matrix m and a c-vector v (the allocation's pseudoinverse)."""
    rows, cols = m.shape
    out = np.empty(rows)
    for r in range(rows):
        s = 0.0
        for c in range(cols):
            s += m[r, c] * v[c]
        out[r] = s
    return out
