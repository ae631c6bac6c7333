"""Small SO(3), 3-vector and matrix helpers for the compiled per-step path of the estimator.

`sandbox.core.conventions` has the numpy (stacked) versions; these are the same maps written as loops
on one 3-vector or 3x3 matrix, so numba compiles them to plain float arithmetic (a numpy call on a
3-vector costs more than the arithmetic it does). Results are written into `out` arrays so the
per-step path allocates nothing. With NUMBA_DISABLE_JIT=1 the same source runs as Python.
"""

from __future__ import annotations

import math

import numpy as np

from sandbox.core.jit import jit

# Below this angle (rad) exp and log use their Taylor series: the closed forms divide by theta.
SMALL_ANGLE = 1e-6


@jit
def rodrigues(x, y, z):
    """The nine entries (row by row) of exp([w]_x), w = (x, y, z), by Rodrigues' formula:
    I + a [w]_x + b [w]_x^2 with a = sin(th)/th, b = (1 - cos(th))/th^2 and [w]_x^2 = w w^T - th^2 I.
    Returned as a tuple, so the caller needs no array for it."""
    th2 = x * x + y * y + z * z
    th = math.sqrt(th2)
    if th < SMALL_ANGLE:
        a = 1.0 - th2 / 6.0
        b = 0.5 - th2 / 24.0
    else:
        a = math.sin(th) / th
        b = (1.0 - math.cos(th)) / th2
    return (1.0 + b * (x * x - th2), -a * z + b * x * y, a * y + b * x * z,
            a * z + b * x * y, 1.0 + b * (y * y - th2), -a * x + b * y * z,
            -a * y + b * x * z, a * x + b * y * z, 1.0 + b * (z * z - th2))


@jit
def rotate_right(r, x, y, z, out):
    """out = R exp([w]_x), w = (x, y, z) (out must not alias R)."""
    e = rodrigues(x, y, z)
    for i in range(3):
        for j in range(3):
            out[i, j] = r[i, 0] * e[j] + r[i, 1] * e[3 + j] + r[i, 2] * e[6 + j]


@jit
def rotate_left(r, x, y, z, out):
    """out = exp([w]_x) R, w = (x, y, z) (out must not alias R)."""
    e = rodrigues(x, y, z)
    for i in range(3):
        for j in range(3):
            out[i, j] = e[3 * i] * r[0, j] + e[3 * i + 1] * r[1, j] + e[3 * i + 2] * r[2, j]


@jit
def copy3(src, dst):
    """dst[:] = src for 3x3, as a loop (a slice assignment costs ~10x more in numba)."""
    for i in range(3):
        for j in range(3):
            dst[i, j] = src[i, j]


@jit
def log(r, out):
    """out = vee(log(R)), the rotation vector of R (angle in [0, pi]).

    theta = atan2(|vee(R - R^T)| / 2, (tr R - 1) / 2), stable near 0. Near pi, sin(theta) carries
    no accurate axis, so the axis is read from the symmetric part instead:
    (R + R^T) / 2 = cos(theta) I + (1 - cos(theta)) n n^T."""
    sx = 0.5 * (r[2, 1] - r[1, 2])
    sy = 0.5 * (r[0, 2] - r[2, 0])
    sz = 0.5 * (r[1, 0] - r[0, 1])
    s = math.sqrt(sx * sx + sy * sy + sz * sz)  # sin(theta)
    c = 0.5 * (r[0, 0] + r[1, 1] + r[2, 2] - 1.0)  # cos(theta)
    th = math.atan2(s, c)
    if th < SMALL_ANGLE:
        k = 1.0 + th * th / 6.0  # theta / sin(theta)
        out[0], out[1], out[2] = k * sx, k * sy, k * sz
    elif th < math.pi - 1e-3:
        k = th / s
        out[0], out[1], out[2] = k * sx, k * sy, k * sz
    else:
        # n n^T = ((R + R^T) / 2 - cos(theta) I) / (1 - cos(theta)); its column with the largest
        # diagonal is n_i n, the best conditioned; the sign comes from sin(theta) n = vee part.
        d = 1.0 - c
        i = 0
        if r[1, 1] > r[i, i]:
            i = 1
        if r[2, 2] > r[i, i]:
            i = 2
        col = np.empty(3)
        for j in range(3):
            col[j] = 0.5 * (r[j, i] + r[i, j]) / d
        col[i] = (r[i, i] - c) / d
        norm = math.sqrt(col[0] * col[0] + col[1] * col[1] + col[2] * col[2])
        sign = 1.0 if col[0] * sx + col[1] * sy + col[2] * sz >= 0.0 else -1.0
        for j in range(3):
            out[j] = sign * th * col[j] / norm


@jit
def matmul_bt(a, b, out):
    """out = a b^T for 3x3."""
    for i in range(3):
        for j in range(3):
            out[i, j] = a[i, 0] * b[j, 0] + a[i, 1] * b[j, 1] + a[i, 2] * b[j, 2]


@jit
def orthonormalise(r):
    """Pull R back onto SO(3) after many products: one Gram-Schmidt pass on its columns (a
    correction of round-off size, so the order of columns does not matter)."""
    n0 = math.sqrt(r[0, 0] ** 2 + r[1, 0] ** 2 + r[2, 0] ** 2)
    for i in range(3):
        r[i, 0] /= n0
    d = r[0, 0] * r[0, 1] + r[1, 0] * r[1, 1] + r[2, 0] * r[2, 1]
    for i in range(3):
        r[i, 1] -= d * r[i, 0]
    n1 = math.sqrt(r[0, 1] ** 2 + r[1, 1] ** 2 + r[2, 1] ** 2)
    for i in range(3):
        r[i, 1] /= n1
    # third column = first x second
    r[0, 2] = r[1, 0] * r[2, 1] - r[2, 0] * r[1, 1]
    r[1, 2] = r[2, 0] * r[0, 1] - r[0, 0] * r[2, 1]
    r[2, 2] = r[0, 0] * r[1, 1] - r[1, 0] * r[0, 1]


@jit
def inv3_sym(s, out):
    """out = S^-1 for a symmetric positive definite 3x3 S (adjugate / determinant). numba's
    np.linalg needs SciPy's LAPACK, which the project does not depend on."""
    a, b, c = s[0, 0], s[0, 1], s[0, 2]
    d, e, f = s[1, 1], s[1, 2], s[2, 2]
    c00 = d * f - e * e
    c01 = c * e - b * f
    c02 = b * e - c * d
    det = a * c00 + b * c01 + c * c02
    out[0, 0] = c00 / det
    out[0, 1] = out[1, 0] = c01 / det
    out[0, 2] = out[2, 0] = c02 / det
    out[1, 1] = (a * f - c * c) / det
    out[1, 2] = out[2, 1] = (b * c - a * e) / det
    out[2, 2] = (a * d - b * b) / det


@jit
def symmetrise(P):
    """P <- (P + P^T) / 2. Round-off leaves P a little asymmetric, and with a near-exact sensor
    (r -> 0) a Kalman update amplifies the antisymmetric part step after step (it grew 2.6x per step
    with r = 0); the symmetric part is what the filter means."""
    m = P.shape[0]
    for i in range(m):
        for j in range(i + 1, m):
            v = 0.5 * (P[i, j] + P[j, i])
            P[i, j] = v
            P[j, i] = v
