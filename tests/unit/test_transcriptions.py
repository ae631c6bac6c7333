"""The compiled control kernels against a plain numpy transcription of the paper's equations, on
random states, to 1e-12: Eq. 2 (a_i), Eqs. 4-8 (networks and U_x, U_R), Eqs. 13-14
(F_d, M_d) and Eqs. 15-16 (the integral compensations). Each transcription is written once here,
from the LaTeX source, in matrix form; the kernels are written per axis and per cable, so the
two share no code. Readings the code documents (docs/reference/equations.md) are used where the paper is
ambiguous, and named where they are."""

import numpy as np
import pytest

from sandbox.control import cable
from sandbox.control import first_level
from sandbox.control.params import CABLE_AT, FIRST_LEVEL_AT
from sandbox.core.conventions import expm_so3, hat, vee
from tests.support.adaptive_neuro import RHO, make, paper

G = 9.81
E3 = np.array([0.0, 0.0, 1.0])
CASES = 25


def close(a, b):
    """Equal to round-off: 1e-12 relative to the size of the quantity (forces of tens of newtons)."""
    a, b = np.asarray(a), np.asarray(b)
    np.testing.assert_allclose(a, b, rtol=0, atol=1e-12 * max(1.0, float(np.max(np.abs(b)))))


def test_eq_2_attachment_acceleration():
    """a_i = x0_ddot + g e3 + R0 [Omega0]x^2 rho_i - R0 [rho_i]x Omega0_dot."""
    rng = np.random.default_rng(2)
    for _ in range(CASES):
        n = int(rng.integers(2, 7))
        R0, Omega0, Omega_dot = expm_so3(rng.normal(size=3)), rng.normal(size=3), rng.normal(size=3)
        acc, rho = rng.normal(scale=3.0, size=3), rng.normal(scale=0.5, size=(n, 3))
        expected = [acc + G * E3 + R0 @ hat(Omega0) @ hat(Omega0) @ r - R0 @ hat(r) @ Omega_dot for r in rho]
        close(cable.attachment_acceleration(R0, Omega0, acc, Omega_dot, rho, G), expected)


def random_controller(rng):
    """The adaptive-neuro controller (networks on) with random estimates, weights and integral
    terms, so that every term of Eqs. 7-8 and 13-14 is non-zero."""
    c = make(paper())
    c.mem3[first_level.M_BAR] = rng.uniform(0.5, 6.0, 3)
    c.mem3[first_level.J_BAR] = rng.uniform(0.05, 0.75, 3)
    c.mem3[first_level.DELTA_X0] = rng.normal(size=3)
    c.mem3[first_level.DELTA_R0] = rng.normal(scale=0.3, size=3)
    c.W[:] = rng.normal(scale=0.5, size=c.W.shape)
    c.delta_xi[:] = rng.normal(size=c.delta_xi.shape)
    return c


def hbar(x, centers, widths):
    """Eq. 5: hbar_k(x) = exp(-|x - c_k|^2 / (2 b_k^2))."""
    return np.exp(-np.sum((x - centers) ** 2, axis=1) / (2.0 * widths ** 2))


@pytest.mark.parametrize("case", range(CASES))
def test_eqs_4_to_8_and_13_14_payload_wrench(case):
    rng = np.random.default_rng(100 + case)
    c = random_controller(rng)
    p, p3 = c.params[FIRST_LEVEL_AT:CABLE_AT], c.p3
    kp, kd, kR, kW = p3[first_level.KP], p3[first_level.KD], p[first_level.KR0], p[first_level.KOMEGA0]
    centers = c.centers[first_level.NET_X]
    widths = np.sqrt(1.0 / (2.0 * c.inv_two_b2[first_level.NET_X]))
    centers_R, widths_R = c.centers[first_level.NET_R], np.sqrt(1.0 / (2.0 * c.inv_two_b2[first_level.NET_R]))
    x0, v0, x_d, v_d, a_d = (rng.normal(scale=0.3, size=3) for _ in range(5))
    R0, R_d = expm_so3(rng.normal(scale=0.5, size=3)), expm_so3(rng.normal(scale=0.5, size=3))
    Omega0, Omega_d, Omega_dot_d = (rng.normal(scale=0.5, size=3) for _ in range(3))
    q = np.array([expm_so3(rng.normal(scale=0.3, size=3)) @ -E3 for _ in RHO])
    m_bar, J_bar = c.mem3[first_level.M_BAR].copy(), c.mem3[first_level.J_BAR].copy()
    d_x0, d_R0, d_xi = c.mem3[first_level.DELTA_X0].copy(), c.mem3[first_level.DELTA_R0].copy(), c.delta_xi.copy()
    W = c.W.copy()

    F_d, M_d, *_ = first_level.first_level(x0, v0, R0, Omega0, q, np.full(len(q), 10.0), x_d, v_d, a_d, R_d, Omega_d,
                                           Omega_dot_d, p, p3, c.centers, c.inv_two_b2, c.rho, c.mem3, c.W, c.delta_xi,
                                           0.002)

    # Notation 1
    e_x, e_v = x0 - x_d, v0 - v_d
    e_R = 0.5 * vee(R_d.T @ R0 - R0.T @ R_d)
    e_Om = Omega0 - R0.T @ R_d @ Omega_d
    # Eqs. 4-6: one network per axis, inputs (e_x^[j], e_x_dot^[j]) and (e_R^[j], e_Omega^[j])
    phi_x = np.array([W[first_level.NET_X, j] @ hbar(np.array([e_x[j], e_v[j]]), centers, widths) for j in range(3)])
    phi_R = np.array([W[first_level.NET_R, j] @ hbar(np.array([e_R[j], e_Om[j]]), centers_R, widths_R) for j in range(3)])
    # Eqs. 7-8
    U_x = m_bar * (-kp * e_x - kd * e_v + a_d + G * E3 - phi_x)
    U_R = J_bar * (-kR * e_R - kW * e_Om - hat(Omega0) @ R0.T @ R_d @ Omega_d + R0.T @ R_d @ Omega_dot_d - phi_R)
    # Eqs. 13-14, with Delta_bar_xi^par = (q_i q_i^T) Delta_bar_xi
    par = [np.outer(qi, qi) @ d for qi, d in zip(q, d_xi)]
    close(F_d, U_x - d_x0 - sum(par))
    close(M_d, U_R - d_R0 - sum(hat(r) @ R0.T @ dp for r, dp in zip(c.rho, par)))


@pytest.mark.parametrize("case", range(CASES))
def test_eqs_15_16_integral_compensations(case):
    """One Euler step of Eqs. 15-16. Eq. 16 is transcribed whole, with its third term
    h_xi / (m_i l_i) [q_i]x (e_wi + c_q e_qi): the kernel leaves that term out because the projection
    (q_i q_i^T) annihilates it, and this transcription checks that it does. Its second term is read
    as R0 [rho_i]x J0'^-1 e_Omega0 (docs/reference/equations.md#a3-the-second-and-third-terms-of-eq-16)."""
    rng = np.random.default_rng(200 + case)
    c = random_controller(rng)
    p, p3 = c.params[FIRST_LEVEL_AT:CABLE_AT], c.p3
    n, dt = len(RHO), 0.002
    s_x, e_Om = rng.normal(size=3), rng.normal(size=3)  # E_xj^T P_j B per axis, e_Omega0
    R0 = expm_so3(rng.normal(size=3))
    q = np.array([expm_so3(rng.normal(scale=0.4, size=3)) @ -E3 for _ in range(n)])
    e_w, e_q = rng.normal(size=(n, 3)), rng.normal(size=(n, 3))  # cable errors: any values
    h_x0, h_R0, h_xi, m_ref = p[first_level.H_X0], p[first_level.H_R0], p[first_level.H_XI], p[first_level.M_REF]
    J_ref, c_q, ml = p3[first_level.J_REF], 0.01, 0.755 * 1.0
    d_x0, d_R0, d_xi = c.mem3[first_level.DELTA_X0].copy(), c.mem3[first_level.DELTA_R0].copy(), c.delta_xi.copy()

    first_level.integrate_compensations(s_x, e_Om, R0, q, c.rho, p, p3, c.mem3, c.delta_xi, dt)

    close(c.mem3[first_level.DELTA_X0], d_x0 + dt * h_x0 / m_ref * s_x)  # Eq. 15
    close(c.mem3[first_level.DELTA_R0], d_R0 + dt * h_R0 / J_ref * e_Om)
    unit = np.eye(3)
    for i in range(n):
        inner = (sum(unit[j] * s_x[j] for j in range(3)) / m_ref
                 - R0 @ hat(c.rho[i]) @ np.diag(1.0 / J_ref) @ e_Om
                 + h_xi / ml * hat(q[i]) @ (e_w[i] + c_q * e_q[i]))
        close(c.delta_xi[i], d_xi[i] + dt * h_xi * np.outer(q[i], q[i]) @ inner)  # Eq. 16
