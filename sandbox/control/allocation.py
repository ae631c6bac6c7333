"""Tension allocation: from the payload wrench {F_d, M_d} to the desired cable forces mu_id.

mu_id is the force cable i must exert ON THE PAYLOAD (world frame).
- Eq. 3 of the paper is the minimum-norm solution. For symmetric attachment points it gives
  vertical cables at hover, which puts the quadrotors straight above the attachment points; to let
  cables hang at an angle an internal force is added in the null space of the allocation matrix,
  so F_d and M_d are reproduced exactly whatever its size (Lee 2018 Sec. IV;
  docs/reference/equations.md#a2-eq-3-with-cables-at-an-angle). This is the "nominal" allocation.
- The nominal allocation knows no limits: a wrench that asks a cable to push, or to pull more
  than its quadrotor can lift, gets it, and the cable level then flips q_d = -mu_d / |mu_d|
  (docs/results/reproduction.md). With `allocation.bounded` the nominal answer is kept whenever it is
  inside the bounds (checked at the cost of a few comparisons), and otherwise replaced by the
  closest feasible wrench, a small QP (sandbox/control/qp.py):

      minimise  |W^1/2 (A mu - w)|^2 + eps |mu - mu_nominal|^2
      subject to, per cable (world frame): t_min <= mu_z <= t_max_z  and
                 a_k . (mu_x, mu_y) <= tan(theta) cos(pi / m) mu_z, k = 1..m (a regular m-gon),

  with A the allocation matrix in world coordinates, w = (F_d, M_d), W = diag(1, 1, w_z, 1/r^2, ...)
  weighing moments as forces at the attachment radius r, and the vertical force w_z times more:
  carrying the payload comes before steering it. The m-gon lies inside the cone of
  half-angle theta about the vertical, so q_d stays within theta of the vertical; t_max_z is the
  vertical pull of t_max at the hover angle (design.allocation_bounds). eps only picks one answer among the
  cable-force sets that give the same wrench (the one nearest the nominal), trading at most a
  relative eps of wrench error. Why eps = 1e-3 and not smaller: when every vertical pull sits at
  t_min (a gust lifting the payload), the horizontal forces that sum to zero are free, and with
  eps = 1e-6 the active-set iterations stopped anywhere among them (round-off of the KKT solve):
  q_d went to the cone's edge on a 0.02 N horizontal demand (docs/results/reproduction.md, the gust).
"""

from __future__ import annotations

import math

import numpy as np

from sandbox.core.jit import jit
from sandbox.control.linalg import mat_t_vec, mat_vec, matvec_flat
from sandbox.control.qp import solve_qp
from sandbox.control.slots import Slots
from sandbox.core.conventions import hat

POLYGON_SIDES = 8  # m: the cone's inner polygon; 8 sides keep >= 92 % of the cone's width
REGULARISATION = 1e-3  # eps, relative to the wrench weights (dimensionless; module docstring)
# ---- scalar parameters of the bounded allocation, bounds[...]
_params = Slots()
BOUNDED = _params.next()  # 1: allocation.bounded
T_MIN = _params.next()  # N, t_min on each mu_z
T_MAX_Z = _params.next()  # N, t_max_z on each mu_z (inf: none)
CONE_SLOPE = _params.next()  # tan(theta) cos(pi / m), the m-gon's slope
MOMENT_WEIGHT = _params.next()  # 1 / r^2, the moments' weight in W
VERTICAL_WEIGHT = _params.next()  # w_z, the vertical force's weight in W
N_BOUNDS = _params.count


def allocation_matrix(rho: np.ndarray) -> np.ndarray:
    """P = [I ... I; [rho_1]x ... [rho_n]x], shape (6, 3n), mapping body-frame cable forces to the
    body-frame wrench [R0^T F; M] (Eq. 3)."""
    n = rho.shape[0]
    return np.vstack([np.tile(np.eye(3), n), np.hstack(list(hat(rho)))])


def nominal_matrices(rho: np.ndarray, cable_angle_rad: float) -> tuple[np.ndarray, np.ndarray]:
    """(P^dagger (3n, 6), internal-force gain (3n, n)) of the nominal allocation.

    The internal force pushes each cable outward (the horizontal direction of its attachment
    point) in proportion to its vertical share z_i, so the hover angle is the configured one for
    any payload mass: N (tan(angle) z_i radial_i), projected on the null space N of P, linear in z."""
    rho = np.asarray(rho, dtype=float)
    n = rho.shape[0]
    p = allocation_matrix(rho)
    # Rank 5 for two cables (or collinear points): the pseudoinverse then gives the least-squares
    # wrench, and the moment about the line through the attachment points is not produced.
    p_pinv = np.linalg.pinv(p)
    null_projector = np.eye(3 * n) - p_pinv @ p
    radial = rho * np.array([1.0, 1.0, 0.0])
    norm = np.linalg.norm(radial, axis=1, keepdims=True)
    radial = np.divide(radial, norm, out=np.zeros_like(radial), where=norm > 1e-9)
    embed = np.zeros((3 * n, n))
    for i in range(n):
        embed[3 * i: 3 * i + 3, i] = radial[i]
    return p_pinv, math.tan(cable_angle_rad) * null_projector @ embed


def polygon_normals(sides: int = POLYGON_SIDES) -> np.ndarray:
    """(m, 2) outward unit normals a_k of the regular m-gon that bounds (mu_x, mu_y)."""
    angles = 2.0 * np.pi * np.arange(sides) / sides
    return np.column_stack([np.cos(angles), np.sin(angles)])


@jit
def allocate_nominal(R0, F_d, M_d, p_pinv, internal_gain):
    """mu_id (n, 3), world frame: Eq. 3 (minimum norm) plus the internal force."""
    n = internal_gain.shape[1]
    wrench_body = np.empty(6)
    wrench_body[:3] = mat_t_vec(R0, F_d)
    wrench_body[3:] = M_d
    mu_body = matvec_flat(p_pinv, wrench_body)  # Eq. 3, stacked (3n,)
    if internal_gain.shape[0] > 0:
        vertical = np.empty(n)
        for i in range(n):
            vertical[i] = max(mu_body[3 * i + 2], 0.0)
        mu_body = mu_body + matvec_flat(internal_gain, vertical)
    mu = np.empty((n, 3))
    for i in range(n):
        mu[i] = mat_vec(R0, mu_body[3 * i: 3 * i + 3])
    return mu


@jit
def inside_bounds(mu, bounds, normals):
    """True when every cable force lies in its bounds (module docstring), with a margin of round-off."""
    scale = 1.0
    for i in range(mu.shape[0]):
        scale = max(scale, abs(mu[i, 2]))
    tol = 1e-9 * scale  # round-off of forces of this size
    for i in range(mu.shape[0]):
        z = mu[i, 2]
        if z < bounds[T_MIN] - tol or z > bounds[T_MAX_Z] + tol:
            return False
        for k in range(normals.shape[0]):
            if normals[k, 0] * mu[i, 0] + normals[k, 1] * mu[i, 1] > bounds[CONE_SLOPE] * z + tol:
                return False
    return True


@jit
def world_allocation_matrix(R0, rho):
    """A (6, 3n) with A mu = (sum mu_i, sum [rho_i]x R0^T mu_i) for world-frame mu_i."""
    n = rho.shape[0]
    A = np.zeros((6, 3 * n))
    for i in range(n):
        for c in range(3):
            A[c, 3 * i + c] = 1.0
            e = np.zeros(3)
            e[c] = 1.0
            b = mat_t_vec(R0, e)  # R0^T e_c
            A[3, 3 * i + c] = rho[i, 1] * b[2] - rho[i, 2] * b[1]  # [rho_i]x R0^T e_c
            A[4, 3 * i + c] = rho[i, 2] * b[0] - rho[i, 0] * b[2]
            A[5, 3 * i + c] = rho[i, 0] * b[1] - rho[i, 1] * b[0]
    return A


@jit
def bound_constraints(n, bounds, normals):
    """(G, h) with G mu <= h: the per-cable bounds of the module docstring, for the stacked world mu
    (without the upper bound when it is infinite: no pull limit)."""
    m = normals.shape[0]
    upper = 1 if math.isfinite(bounds[T_MAX_Z]) else 0
    rows = n * (1 + upper + m)
    G = np.zeros((rows, 3 * n))
    h = np.zeros(rows)
    r = 0
    for i in range(n):
        G[r, 3 * i + 2] = -1.0  # -mu_z <= -t_min
        h[r] = -bounds[T_MIN]
        r += 1
        if upper:
            G[r, 3 * i + 2] = 1.0  # mu_z <= t_max_z
            h[r] = bounds[T_MAX_Z]
            r += 1
        for k in range(m):  # a_k . mu_xy - slope mu_z <= 0
            G[r, 3 * i] = normals[k, 0]
            G[r, 3 * i + 1] = normals[k, 1]
            G[r, 3 * i + 2] = -bounds[CONE_SLOPE]
            r += 1
    return G, h


@jit
def feasible_start(mu, bounds, normals):
    """The nominal forces moved into their bounds cable by cable: mu_z clipped to [t_min, t_max_z],
    then (mu_x, mu_y) scaled toward the vertical until the polygon holds. A feasible point near the
    nominal, from which the QP starts."""
    n = mu.shape[0]
    x = np.empty(3 * n)
    for i in range(n):
        z = min(max(mu[i, 2], bounds[T_MIN]), bounds[T_MAX_Z])
        reach = 0.0
        for k in range(normals.shape[0]):
            reach = max(reach, normals[k, 0] * mu[i, 0] + normals[k, 1] * mu[i, 1])
        limit = bounds[CONE_SLOPE] * z
        scale = 1.0 if reach <= limit else limit / reach
        x[3 * i] = scale * mu[i, 0]
        x[3 * i + 1] = scale * mu[i, 1]
        x[3 * i + 2] = z
    return x


@jit
def allocate(R0, F_d, M_d, rho, p_pinv, internal_gain, bounds, normals):
    """mu_id (n, 3) world frame, and whether a bound was active (0.0 / 1.0).

    The nominal allocation when it is inside the bounds or when the allocation is unbounded;
    otherwise the QP of the module docstring, warm-started from the nominal forces moved into
    their bounds."""
    mu = allocate_nominal(R0, F_d, M_d, p_pinv, internal_gain)
    if bounds[BOUNDED] == 0.0 or inside_bounds(mu, bounds, normals):
        return mu, 0.0
    n = rho.shape[0]
    A = world_allocation_matrix(R0, rho)
    weights = np.ones(6)
    weights[2] = bounds[VERTICAL_WEIGHT]
    weights[3:] = bounds[MOMENT_WEIGHT]
    target = np.empty(6)
    target[:3] = F_d
    target[3:] = M_d
    nominal = mu.reshape(3 * n)
    # H = A^T W A + eps I, c = -(A^T W w + eps mu_nominal): the objective of the module docstring
    H = np.zeros((3 * n, 3 * n))
    c = np.zeros(3 * n)
    for a in range(3 * n):
        for b in range(3 * n):
            s = 0.0
            for r in range(6):
                s += A[r, a] * weights[r] * A[r, b]
            H[a, b] = s
        H[a, a] += REGULARISATION
        s = 0.0
        for r in range(6):
            s += A[r, a] * weights[r] * target[r]
        c[a] = -(s + REGULARISATION * nominal[a])
    G, h = bound_constraints(n, bounds, normals)
    x = solve_qp(H, c, G, h, feasible_start(mu, bounds, normals))
    return x.reshape(n, 3), 1.0
