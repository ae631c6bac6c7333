"""Eq. 3 allocation (plus the internal null-space force) reproduces the commanded wrench."""

import numpy as np
import pytest

from sandbox.control.allocation import TensionAllocator
from sandbox.conventions import expm_so3


def wrench_of(mu_world, rho, R0):
    """Net force (world) and moment (payload body) that cable forces mu_i at rho_i exert."""
    mu_body = mu_world @ R0  # rows R0^T mu_i
    return mu_world.sum(axis=0), np.cross(rho, mu_body).sum(axis=0)


@pytest.mark.parametrize("angle_deg", [0.0, 30.0, 60.0])
@pytest.mark.parametrize("n", [3, 4, 6])
def test_random_wrenches_are_reproduced(n, angle_deg):
    rng = np.random.default_rng(n * 100 + int(angle_deg))
    rho = rng.normal(scale=0.5, size=(n, 3))
    alloc = TensionAllocator(rho, np.deg2rad(angle_deg))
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
        alloc = TensionAllocator(rho, np.deg2rad(angle))
        mu = np.array(alloc.allocate(np.eye(3).tolist(), np.array([0, 0, 5 * 9.81]), np.zeros(3)))
        q = -mu / np.linalg.norm(mu, axis=1, keepdims=True)
        tilt = np.rad2deg(np.arccos(-q[:, 2]))
        np.testing.assert_allclose(tilt, angle, atol=1e-9)
        # Outward: the quadrotor end (-q) leans away from the payload centre, along rho's radial.
        outward = -q[:, :2] * rho[:, :2]
        assert np.all(outward.sum(axis=1) >= -1e-12)


def test_minimum_norm_without_internal_force_is_vertical_at_hover():
    rho = np.array([[0.5, 0, 0.1], [-0.25, 0.43, 0.1], [-0.25, -0.43, 0.1]])
    mu = np.array(TensionAllocator(rho, 0.0).allocate(np.eye(3).tolist(), np.array([0, 0, 9.81]), np.zeros(3)))
    np.testing.assert_allclose(mu[:, :2], 0.0, atol=1e-12)
