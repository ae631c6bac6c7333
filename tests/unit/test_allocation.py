"""Eq. 3 allocation (plus the internal null-space force) reproduces the commanded wrench."""

import numpy as np
import pytest
from scipy.optimize import nnls

from sandbox.control.allocation import allocate_nominal, nominal_matrices
from sandbox.core.conventions import expm_so3


class Nominal:
    """Eq. 3 plus the internal force, as the controller calls it."""

    def __init__(self, rho, angle_rad):
        self.p_pinv, self.internal = nominal_matrices(np.asarray(rho, dtype=float), angle_rad)

    def allocate(self, R0, F, M):
        return allocate_nominal(np.asarray(R0, dtype=float), np.asarray(F, dtype=float), np.asarray(M, dtype=float),
                                self.p_pinv, self.internal)


def wrench_of(mu_world, rho, R0):
    """Net force (world) and moment (payload body) that cable forces mu_i at rho_i exert."""
    mu_body = mu_world @ R0  # rows R0^T mu_i
    return mu_world.sum(axis=0), np.cross(rho, mu_body).sum(axis=0)


@pytest.mark.parametrize("angle_deg", [0.0, 30.0, 60.0])
@pytest.mark.parametrize("n", [3, 4, 6])
def test_random_wrenches_are_reproduced(n, angle_deg):
    rng = np.random.default_rng(n * 100 + int(angle_deg))
    rho = rng.normal(scale=0.5, size=(n, 3))
    alloc = Nominal(rho, np.deg2rad(angle_deg))
    for _ in range(50):
        R0 = expm_so3(rng.normal(size=3))
        F = rng.normal(scale=20.0, size=3) + np.array([0, 0, 30.0])
        M = rng.normal(scale=5.0, size=3)
        mu = np.array(alloc.allocate(R0.tolist(), F, M))
        F_out, M_out = wrench_of(mu, rho, R0)
        # 1e-9 N on forces of tens of newtons: only round-off may differ.
        np.testing.assert_allclose(F_out, F, atol=1e-9)
        np.testing.assert_allclose(M_out, M, atol=1e-9)


def test_internal_force_sets_the_hover_cable_angle():
    n, r = 3, 0.5
    angles = 2 * np.pi * np.arange(n) / n
    rho = np.column_stack([r * np.cos(angles), r * np.sin(angles), np.full(n, 0.1)])
    for angle in (0.0, 20.0, 45.0):
        alloc = Nominal(rho, np.deg2rad(angle))
        mu = np.array(alloc.allocate(np.eye(3).tolist(), np.array([0, 0, 5 * 9.81]), np.zeros(3)))
        q = -mu / np.linalg.norm(mu, axis=1, keepdims=True)
        tilt = np.rad2deg(np.arccos(-q[:, 2]))
        np.testing.assert_allclose(tilt, angle, atol=1e-9)
        # Outward: the quadrotor end (-q) leans away from the payload centre, along rho's radial.
        outward = -q[:, :2] * rho[:, :2]
        assert np.all(outward.sum(axis=1) >= -1e-12)


def test_minimum_norm_without_internal_force_is_vertical_at_hover():
    rho = np.array([[0.5, 0, 0.1], [-0.25, 0.43, 0.1], [-0.25, -0.43, 0.1]])
    mu = np.array(Nominal(rho, 0.0).allocate(np.eye(3).tolist(), np.array([0, 0, 9.81]), np.zeros(3)))
    np.testing.assert_allclose(mu[:, :2], 0.0, atol=1e-12)


# ----------------------------------------------------------------------------- bounded allocation
from sandbox.control import allocation  # noqa: E402


def bounded_setup(n, rng, angle_deg=30.0, t_min=1.0, t_max=25.0, cone_deg=60.0):
    angles = 2 * np.pi * np.arange(n) / n + rng.uniform(-0.3, 0.3, n)
    rho = np.column_stack([0.5 * np.cos(angles), 0.5 * np.sin(angles), np.full(n, 0.1)])
    p_pinv, internal = nominal_matrices(rho, np.deg2rad(angle_deg))
    bounds = np.zeros(allocation.N_BOUNDS)
    theta = np.deg2rad(cone_deg)
    bounds[allocation.BOUNDED], bounds[allocation.T_MIN], bounds[allocation.T_MAX_Z] = 1.0, t_min, t_max * np.cos(theta)
    bounds[allocation.CONE_SLOPE] = np.tan(theta) * np.cos(np.pi / allocation.POLYGON_SIDES)
    bounds[allocation.MOMENT_WEIGHT] = 1.0 / 0.5**2
    bounds[allocation.VERTICAL_WEIGHT] = 1.0
    return rho, p_pinv, internal, bounds, allocation.polygon_normals()


def objective(mu, R0, F, M, rho, bounds):
    """The QP's wrench error |W^1/2 (A mu - w)|^2 (allocation.py docstring), without the tiny eps term."""
    F_out, M_out = wrench_of(mu, rho, R0)
    return float(np.sum((F_out - F) ** 2) + bounds[allocation.MOMENT_WEIGHT] * np.sum((M_out - M) ** 2))


def constraint_rows(mu, bounds, normals):
    """G mu - h for every bound row (<= 0 when feasible), in bound_constraints' order."""
    n = mu.shape[0]
    G, h = allocation.bound_constraints(n, bounds, normals)
    return G @ mu.reshape(-1) - h


@pytest.mark.parametrize("n", [3, 4, 6])
def test_bounded_allocation_is_eq_3_inside_the_bounds(n):
    """Whenever the nominal forces (Eq. 3 plus the internal force) are inside the bounds, they are
    the answer, to 1e-9 N, and no bound is reported active."""
    rng = np.random.default_rng(7 + n)
    rho, p_pinv, internal, bounds, normals = bounded_setup(n, rng)
    checked = 0
    for _ in range(600):
        R0 = expm_so3(rng.normal(scale=0.2, size=3))
        F = np.array([0.0, 0.0, rng.uniform(20.0, 60.0)]) + rng.normal(scale=3.0, size=3)
        M = rng.normal(scale=0.5, size=3)
        nominal = allocate_nominal(R0, F, M, p_pinv, internal)
        if not np.all(constraint_rows(nominal, bounds, normals) <= 0.0):
            continue
        mu, active = allocation.allocate(R0, F, M, rho, p_pinv, internal, bounds, normals)
        assert active == 0.0
        np.testing.assert_allclose(mu, nominal, atol=1e-9)
        checked += 1
    assert checked > 100  # the case was exercised


@pytest.mark.parametrize("n", [3, 4, 6, 12])
def test_bounded_allocation_respects_the_bounds_and_is_a_kkt_point(n):
    """Random wrenches, many of them infeasible (a cable would have to push, or pull beyond t_max):
    every answer lies in the bounds (to 1e-9 N), and it is optimal: the active rows' multipliers of
    the QP are >= 0 (a KKT point of a strictly convex QP is its unique minimiser)."""
    rng = np.random.default_rng(100 + n)
    rho, p_pinv, internal, bounds, normals = bounded_setup(n, rng)
    active_cases = 0
    for _ in range(200):
        R0 = expm_so3(rng.normal(scale=0.3, size=3))
        F = rng.normal(scale=40.0, size=3) + np.array([0.0, 0.0, 20.0])
        M = rng.normal(scale=15.0, size=3)
        mu, active = allocation.allocate(R0, F, M, rho, p_pinv, internal, bounds, normals)
        rows = constraint_rows(mu, bounds, normals)
        assert np.all(rows <= 1e-9)
        if not active:
            continue
        active_cases += 1
        # stationarity with non-negative multipliers on the rows active at the answer
        A = allocation.world_allocation_matrix(R0, rho)
        w = np.diag([1, 1, 1] + [bounds[allocation.MOMENT_WEIGHT]] * 3)
        x = mu.reshape(-1)
        nominal = allocate_nominal(R0, F, M, p_pinv, internal).reshape(-1)
        H = A.T @ w @ A + allocation.REGULARISATION * np.eye(3 * n)
        g = H @ x - (A.T @ w @ np.concatenate([F, M]) + allocation.REGULARISATION * nominal)
        G, h = allocation.bound_constraints(n, bounds, normals)
        on = np.flatnonzero(rows > -1e-7)
        # Non-negative multipliers that make the gradient vanish exist (non-negative least squares;
        # active rows may be dependent, so the multipliers need not be unique). They are in newtons
        # (the gradient of the force error): stationary to a millionth of the wrench asked for.
        lam, residual = nnls(G[on].T, -g)
        assert residual <= 1e-6 * np.linalg.norm(np.concatenate([F, M]))
    assert active_cases > 50


def brute_force(R0, F, M, rho, p_pinv, internal, bounds, normals, max_active=4):
    """The QP's minimiser by enumeration: for every set of at most `max_active` rows taken as
    equalities, solve the equality-constrained problem; keep the best feasible point."""
    from itertools import combinations

    n = rho.shape[0]
    A = allocation.world_allocation_matrix(R0, rho)
    w = np.diag([1, 1, 1] + [bounds[allocation.MOMENT_WEIGHT]] * 3)
    nominal = allocate_nominal(R0, F, M, p_pinv, internal).reshape(-1)
    H = A.T @ w @ A + allocation.REGULARISATION * np.eye(3 * n)
    c = -(A.T @ w @ np.concatenate([F, M]) + allocation.REGULARISATION * nominal)
    G, h = allocation.bound_constraints(n, bounds, normals)
    best, best_value = None, np.inf
    for k in range(max_active + 1):
        for rows in combinations(range(G.shape[0]), k):
            K = np.block([[H, G[list(rows)].T], [G[list(rows)], np.zeros((k, k))]]) if k else H
            rhs = np.concatenate([-c, h[list(rows)]]) if k else -c
            try:
                x = np.linalg.solve(K, rhs)[: 3 * n]
            except np.linalg.LinAlgError:
                continue
            if np.all(G @ x - h <= 1e-9):
                value = 0.5 * x @ H @ x + c @ x
                if value < best_value:
                    best, best_value = x, value
    return best.reshape(n, 3)


def test_bounded_allocation_matches_brute_force_on_small_cases():
    """Two and three cables, wrenches just outside the bounds: the QP's answer has the objective of
    the best feasible point found by enumerating every set of as many active rows as the answer has
    (so the enumeration contains the optimum's own active set), to 1e-9 relative."""
    rng = np.random.default_rng(3)
    compared = 0
    for n in (2, 3):
        rho, p_pinv, internal, bounds, normals = bounded_setup(n, rng, t_max=18.0)
        for _ in range(60):
            R0 = expm_so3(rng.normal(scale=0.2, size=3))
            F = np.array([0.0, 0.0, rng.uniform(5.0, 50.0)]) + rng.normal(scale=6.0, size=3)
            M = rng.normal(scale=2.0, size=3)
            mu, active = allocation.allocate(R0, F, M, rho, p_pinv, internal, bounds, normals)
            active_rows = int(np.sum(constraint_rows(mu, bounds, normals) > -1e-9))
            if not active or active_rows > 3:
                continue
            reference = brute_force(R0, F, M, rho, p_pinv, internal, bounds, normals, max_active=active_rows)
            got, want = objective(mu, R0, F, M, rho, bounds), objective(reference, R0, F, M, rho, bounds)
            assert got <= want * (1 + 1e-9) + 1e-9
            compared += 1
    assert compared >= 20


def test_an_infinite_upper_bound_leaves_the_other_bounds_in_force():
    """No pull limit (t_max infinite, the default): the tension and cone bounds still hold and the
    nominal answer is still returned inside them."""
    rng = np.random.default_rng(5)
    rho, p_pinv, internal, bounds, normals = bounded_setup(3, rng)
    bounds[allocation.T_MAX_Z] = np.inf
    mu, active = allocation.allocate(np.eye(3), np.array([0.0, 0.0, -30.0]), np.zeros(3), rho, p_pinv, internal, bounds,
                                     normals)
    assert active == 1.0 and np.all(mu[:, 2] >= bounds[allocation.T_MIN] - 1e-9)
    F = np.array([0.0, 0.0, 30.0])
    mu, active = allocation.allocate(np.eye(3), F, np.zeros(3), rho, p_pinv, internal, bounds, normals)
    assert active == 0.0
    np.testing.assert_allclose(mu, allocate_nominal(np.eye(3), F, np.zeros(3), p_pinv, internal), atol=1e-12)
    wide = np.array([60.0, 0.0, 5.0])  # 85 deg from the vertical: beyond the 60 deg cone
    mu, active = allocation.allocate(np.eye(3), wide, np.zeros(3), rho, p_pinv, internal, bounds, normals)
    assert active == 1.0 and np.all(constraint_rows(mu, bounds, normals) <= 1e-9)


def test_bounded_allocation_never_commands_a_push():
    """A wrench that asks the payload to be pulled down (F_z < 0) cannot be made by cables: every
    commanded vertical pull stays at t_min, and q_d stays in its cone (no flip)."""
    rng = np.random.default_rng(11)
    rho, p_pinv, internal, bounds, normals = bounded_setup(3, rng)
    mu, active = allocation.allocate(np.eye(3), np.array([0.0, 0.0, -30.0]), np.zeros(3), rho, p_pinv, internal, bounds,
                                     normals)
    assert active == 1.0
    np.testing.assert_allclose(mu[:, 2], bounds[allocation.T_MIN], atol=1e-9)
    q_d = -mu / np.linalg.norm(mu, axis=1, keepdims=True)
    assert np.all(np.rad2deg(np.arccos(-q_d[:, 2])) <= 60.0 + 1e-6)


def test_pulls_at_their_floor_leave_the_free_horizontal_forces_near_the_nominal():
    """Every vertical pull at t_min (a gust lifting the payload): the horizontal forces that sum to
    zero do not change the wrench, so only eps picks them. The case is a step recorded in the hover
    gust (scenarios/hover.yaml's geometry and bounds, R0 2.4e-5 rad from level, 0.02 N of
    horizontal demand); with eps = 1e-6 the solver stopped with 0.85 N horizontal on a 0.33 N pull,
    q_d 69 deg from the vertical. The bound: within 10 deg of the vertical, where the demand
    (0.02 N on 0.98 N) puts q_d within 1.3 deg."""
    angles = 2 * np.pi * np.arange(3) / 3
    rho = np.column_stack([0.5 * np.cos(angles), 0.5 * np.sin(angles), np.full(3, 0.1)])
    p_pinv, internal = nominal_matrices(rho, np.deg2rad(30.0))
    bounds = np.zeros(allocation.N_BOUNDS)
    bounds[allocation.BOUNDED], bounds[allocation.T_MIN], bounds[allocation.T_MAX_Z] = 1.0, 0.1 * 9.81 / 3, np.inf
    bounds[allocation.CONE_SLOPE] = np.tan(np.deg2rad(75.0)) * np.cos(np.pi / allocation.POLYGON_SIDES)
    bounds[allocation.MOMENT_WEIGHT] = 1.0 / np.sum(rho[0] ** 2)
    bounds[allocation.VERTICAL_WEIGHT] = 1.0
    R0 = expm_so3(np.array([-1.7982469821515744e-12, 2.3927952988455564e-05, -6.3534526942334065e-15]))
    F = np.array([2.2365896904635606e-02, 3.5100520468900364e-09, -3.6682366499477219e+01])
    M = np.array([2.656964202798478e-09, -1.690199227733378e-02, 7.049723152502823e-14])
    mu, active = allocation.allocate(R0, F, M, rho, p_pinv, internal, bounds, allocation.polygon_normals())
    assert active == 1.0
    tilt_deg = np.rad2deg(np.arctan2(np.linalg.norm(mu[:, :2], axis=1), mu[:, 2]))
    assert np.all(tilt_deg <= 10.0), tilt_deg
