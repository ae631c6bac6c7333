"""A small dense quadratic program, compiled: the bounded tension allocation's solver.

    minimise 1/2 x^T H x + c^T x   subject to   G x <= h,    H symmetric positive definite,

by the primal active-set method (Nocedal & Wright, Numerical Optimization, 2nd ed., Alg. 16.3)
from a feasible start. Why this and not a library: the problem has at most 36 variables and 120
rows (12 cables), it is solved only on control steps where a bound is active, and it must run
inside the compiled control step; a general solver called from Python would cost more per call
than this whole method, and none of the well-kept ones (quadprog, OSQP, cvxopt) is in the
project's dependencies. The method ends at an exact KKT point (up to round-off): every active
multiplier non-negative, every row satisfied.

Each iteration solves the equality-constrained subproblem on the working set W through its KKT
system [[H, G_W^T], [G_W, 0]] [p; lambda] = [-(H x + c); 0] by Gaussian elimination with partial
pivoting (the system is at most 72 x 72).
"""

from __future__ import annotations

import math

import numpy as np

from sandbox.core.jit import jit

MAX_ITERATIONS = 200


@jit
def lu_solve(K, rhs):
    """K x = rhs by Gaussian elimination with partial pivoting; K and rhs are overwritten.
    Returns (x, ok): ok is False when a pivot is negligible (a dependent working set)."""
    m = K.shape[0]
    scale = 0.0
    for r in range(m):
        for c in range(m):
            scale = max(scale, abs(K[r, c]))
    tiny = 1e-13 * max(scale, 1e-300)
    for col in range(m):
        piv = col
        best = abs(K[col, col])
        for r in range(col + 1, m):
            if abs(K[r, col]) > best:
                best, piv = abs(K[r, col]), r
        if best <= tiny:
            return rhs, False
        if piv != col:
            for c in range(m):
                K[col, c], K[piv, c] = K[piv, c], K[col, c]
            rhs[col], rhs[piv] = rhs[piv], rhs[col]
        for r in range(col + 1, m):
            f = K[r, col] / K[col, col]
            if f != 0.0:
                for c in range(col, m):
                    K[r, c] -= f * K[col, c]
                rhs[r] -= f * rhs[col]
    x = np.empty(m)
    for r in range(m - 1, -1, -1):
        s = rhs[r]
        for c in range(r + 1, m):
            s -= K[r, c] * x[c]
        x[r] = s / K[r, r]
    return x, True


@jit
def equality_step(H, g, G, working, count):
    """(p, lambda, ok) of min 1/2 p^T H p + g^T p subject to G_W p = 0, W = working[:count]."""
    nv = H.shape[0]
    m = nv + count
    K = np.zeros((m, m))
    rhs = np.zeros(m)
    for r in range(nv):
        for c in range(nv):
            K[r, c] = H[r, c]
        rhs[r] = -g[r]
    for a in range(count):
        row = working[a]
        for c in range(nv):
            K[nv + a, c] = G[row, c]
            K[c, nv + a] = G[row, c]
    sol, ok = lu_solve(K, rhs)
    return sol[:nv], sol[nv:], ok


@jit
def independent_of(G, row, working, count):
    """Whether G[row] is linearly independent of the working rows (Gram-Schmidt residual)."""
    nv = G.shape[1]
    basis = np.zeros((count + 1, nv))
    filled = 0
    for a in range(count + 1):
        v = G[working[a]].copy() if a < count else G[row].copy()
        size = math.sqrt(np.sum(v * v))
        for b in range(filled):
            v -= np.sum(basis[b] * v) * basis[b]
        residual = math.sqrt(np.sum(v * v))
        if a == count:
            return residual > 1e-9 * max(size, 1e-300)
        if residual > 1e-9 * max(size, 1e-300):
            basis[filled] = v / residual
            filled += 1
    return True


@jit
def solve_qp(H, c, G, h, x0):
    """The minimiser of 1/2 x^T H x + c^T x subject to G x <= h, from the feasible point x0.

    If MAX_ITERATIONS is reached (degenerate cycling, never seen in the tests) the current iterate
    is returned: it is feasible, only not optimal."""
    nv, nc = x0.shape[0], G.shape[0]
    x = x0.copy()
    scale = 1.0
    for i in range(nc):
        scale = max(scale, abs(h[i]))
    tol = 1e-10 * scale
    working = np.empty(nc, dtype=np.int64)
    count = 0
    for i in range(nc):  # start with the rows active at x0 that are independent of each other
        if abs(np.sum(G[i] * x) - h[i]) <= tol and count < nv and independent_of(G, i, working, count):
            working[count] = i
            count += 1
    at_minimum = False  # the last step reached the minimiser on W (in exact arithmetic p is now 0)
    for _ in range(MAX_ITERATIONS):
        g = np.empty(nv)
        for r in range(nv):
            s = c[r]
            for k in range(nv):
                s += H[r, k] * x[k]
            g[r] = s
        p, lam, ok = equality_step(H, g, G, working, count)
        if not ok:  # cannot happen with an independent working set; keep the feasible iterate
            return x
        step_size = math.sqrt(np.sum(p * p))
        # On the minimiser of W the next step is round-off of the KKT solve, not progress: go to the
        # multipliers (taking that round-off as steps never ends when H is ill-conditioned).
        if at_minimum or step_size <= 1e-12 * (1.0 + math.sqrt(np.sum(x * x))):
            at_minimum = False
            drop, most_negative = -1, -1e-12 * (1.0 + math.sqrt(np.sum(g * g)))
            for a in range(count):
                if lam[a] < most_negative:
                    drop, most_negative = a, lam[a]
            if drop < 0:
                return x  # KKT point: stationary on W and every multiplier >= 0
            for a in range(drop, count - 1):
                working[a] = working[a + 1]
            count -= 1
            continue
        alpha, block = 1.0, -1
        for i in range(nc):
            in_working = False
            for a in range(count):
                if working[a] == i:
                    in_working = True
            if in_working:
                continue
            gp = np.sum(G[i] * p)
            if gp > 1e-14 * step_size:
                room = (h[i] - np.sum(G[i] * x)) / gp
                if room < alpha:
                    alpha, block = max(room, 0.0), i
        x = x + alpha * p
        if block >= 0:
            working[count] = block
            count += 1
        at_minimum = block < 0
    return x
