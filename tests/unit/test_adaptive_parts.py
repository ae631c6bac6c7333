"""Unit tests of the adaptive-neuro parts: Eqs. 5-6 (RBF), 9-10 (adaptive laws), 11-12 (weight
laws), P_j (Lyapunov equation), and the projection in the integral compensation Eq. 16, on the
compiled kernels of sandbox/control/first_level.py and rbf.py."""

import math

import msgspec
import numpy as np
import pytest

from sandbox.config.controller import ControllerConfig
from sandbox.control import first_level
from sandbox.control.design import HORIZONTAL_ETA_M
from sandbox.control.lyapunov import solve_lyapunov, translational_lambda
from sandbox.control.params import CABLE_AT, FIRST_LEVEL_AT
from sandbox.control.rbf import default_centers, default_widths, gain_at_zero, hidden_layer, network_output
from tests.support.adaptive_neuro import ALL_AXES, EYE, RHO, TAUT, ZERO, first_level_step, make, paper


def adapt(c, s_x, e_Om, U_x, U_R, dt):
    l = c.W.shape[2]
    first_level.adapt(np.array(s_x, float), np.array(e_Om, float), np.array(U_x, float), np.array(U_R, float),
                      np.zeros((3, l)), np.zeros((3, l)), c.params[FIRST_LEVEL_AT:CABLE_AT], c.p3, c.mem3, c.W, dt,
                      ALL_AXES, ALL_AXES)


def test_rbf_matches_hand_computed_values():
    h = hidden_layer(0.5, 0.5, np.array([(0.0, 0.0), (1.0, -1.0)]), 1.0 / (2.0 * np.array([1.0, 2.0]) ** 2))
    # |x - c1|^2 = 0.5, b1 = 1: exp(-0.25); |x - c2|^2 = 0.25 + 2.25 = 2.5, b2 = 2: exp(-2.5 / 8)
    assert h == pytest.approx([math.exp(-0.25), math.exp(-0.3125)], rel=1e-15)
    assert network_output(np.array([2.0, -1.0]), h) == pytest.approx(2 * math.exp(-0.25) - math.exp(-0.3125))
    assert default_centers(5) == [(-2, -2), (-1, -1), (0, 0), (1, 1), (2, 2)]
    assert default_widths(5) == [1.0, 1.25, 1.5, 1.75, 2.0]


def test_lyapunov_solution_satisfies_the_equation_for_the_papers_gains():
    for kp, kd, q in ((20.0, 10.0, 0.05), (1000.0, 200.0, 1.0)):
        lam = translational_lambda(kp, kd)
        Q = np.diag([q, q])
        P = solve_lyapunov(lam, Q)
        np.testing.assert_allclose(lam.T @ P + P @ lam, -Q, atol=1e-12 * max(1.0, abs(P).max()))
        assert np.all(np.linalg.eigvalsh(P) > 0) and np.allclose(P, P.T)


class TestAdaptiveLawBranches:
    eta, s, m_max = 0.01, 0.01, 6.0

    def rate(self, m, signal, U):
        return first_level.adaptive_rate(m, signal, U, self.eta, self.s, self.m_max)

    def test_branch_1_positive_drive_lowers_the_estimate(self):
        # drive E^T P B U = 0.5 * 2 = 1 > 0: m_dot = -m^2 / eta * 1
        assert self.rate(2.0, 0.5, 2.0) == pytest.approx(-4.0 / 0.01)
        assert self.rate(7.0, 0.5, 2.0) == pytest.approx(-49.0 / 0.01)  # applies above the maximum too

    def test_branch_2_negative_drive_below_the_maximum_raises_it(self):
        assert self.rate(2.0, -0.5, 2.0) == pytest.approx(4.0 / 0.01)

    def test_branch_3_at_the_maximum_decays_at_the_scaled_rate(self):
        for m in (6.0, 6.5):
            assert self.rate(m, -0.5, 2.0) == pytest.approx(-0.01 * m * m / 0.01)

    def test_hard_bound_clips_and_soft_bound_does_not(self):
        no_nets = {"translational": False, "rotational": False}  # isolate the adaptive law
        cfg_soft = paper(networks=no_nets)
        cfg_hard = paper(networks=no_nets, adaptation={"bound": "hard"})
        for cfg, expect_clipped in ((cfg_soft, False), (cfg_hard, True)):
            c = make(cfg)
            c.mem3[first_level.M_BAR] = 5.99
            # Negative drive below the maximum: branch 2 pushes m up by (m^2/eta) |drive| dt = 35.9 in one step.
            adapt(c, [-1.0] * 3, [0.0] * 3, [1.0] * 3, [0.0] * 3, 0.01)
            if expect_clipped:
                assert c.mem3[first_level.M_BAR].tolist() == [6.0, 6.0, 6.0]
            else:
                assert all(m > 6.0 for m in c.mem3[first_level.M_BAR])


def test_weight_laws_move_the_output_against_the_error():
    c = make(paper())
    # Payload 0.2 m too high and rolling positively: the learned phi must grow positive so that
    # U_x = m (... - phi) and U_R = J (... - phi) push back (Eqs. 11-12 with gamma > 0).
    for _ in range(50):
        first_level_step(c, e_x=(0.0, 0.0, 0.2), Omega0=(0.3, 0.0, 0.0))
    assert c.mem3[first_level.PHI_X, 2] > 0.0 and c.mem3[first_level.PHI_R, 0] > 0.0
    assert c.mem3[first_level.PHI_X, 0] == 0.0 and c.mem3[first_level.PHI_R, 1] == 0.0  # no error, no learning on those axes


def test_integral_compensation_of_the_quadrotors_is_along_the_cables():
    """Eq. 16: Delta_bar_xi_dot = h_xi (q q^T){...} lies along q_i, whatever the error."""
    c = make(ControllerConfig())
    q = [tuple(v / np.linalg.norm(v)) for v in np.array([[0.3, 0.1, -1.0], [-0.2, 0.4, -1.0], [0.0, -0.5, -1.0]])]
    for _ in range(20):
        first_level_step(c, e_x=(0.1, -0.2, 0.05), e_v=(0.3, 0.0, -0.1), Omega0=(0.2, -0.1, 0.4), q=q)
    for delta, qi in zip(c.delta_xi, q):
        assert np.linalg.norm(delta) > 1e-6  # it did integrate
        np.testing.assert_allclose(np.cross(delta, qi), 0.0, atol=1e-12 * np.linalg.norm(delta) + 1e-15)


def _no_nets_cfg(**adaptation):
    return paper(networks={"translational": False, "rotational": False}, adaptation=adaptation)


def test_rotational_networks_can_have_their_own_centres_and_widths():
    ring = [(3.0, 0.0), (0.0, 3.0), (-3.0, 0.0), (0.0, -3.0), (2.0, 2.0)]
    cfg = paper(networks={"rotational_centers": ring, "rotational_widths": [1.0] * 5})
    c = make(cfg)
    assert c.centers[first_level.NET_R].tolist() == [list(p) for p in ring]
    assert c.inv_two_b2[first_level.NET_R].tolist() == [0.5] * 5
    assert c.centers[first_level.NET_X].tolist() == [list(p) for p in default_centers(5)]  # translational keep `centers`
    # hbar at the origin from the rotational centres: exp(-9/2) four times and exp(-8/2) once
    h = hidden_layer(0.0, 0.0, c.centers[first_level.NET_R], c.inv_two_b2[first_level.NET_R])
    assert h == pytest.approx([math.exp(-4.5)] * 4 + [math.exp(-4.0)], rel=1e-15)
    # unset: the rotational networks share `centers` / `widths`
    c0 = make(paper())
    assert (c0.centers[first_level.NET_R].tolist() == c0.centers[first_level.NET_X].tolist()
            == [list(p) for p in default_centers(5)])
    assert c0.inv_two_b2[first_level.NET_R].tolist() == c0.inv_two_b2[first_level.NET_X].tolist()
    with pytest.raises(Exception):
        msgspec.convert({"networks": {"rotational_centers": ring[:3]}}, ControllerConfig)


def test_weight_leakage_decays_the_weights_and_zero_is_the_papers_law():
    """W_dot = gamma (s hbar - sigma W): with zero drive it only decays, at rate gamma sigma; sigma 0
    is the paper's Euler step bit for bit."""
    cfg = paper(networks={"sigma_x": [0.1, 0.0, 0.0], "sigma_R": [0.0, 0.2, 0.0]})
    c = make(cfg)
    c.W[:] = 1.0
    first_level_step(c, dt=0.001)  # zero error: only the leakage acts
    assert c.W[first_level.NET_X, 0] == pytest.approx([0.5] * 5)  # 1 - 0.001 * 5000 * 0.1
    assert c.W[first_level.NET_R, 1] == pytest.approx([0.7] * 5)  # 1 - 0.001 * 1500 * 0.2
    assert c.W[first_level.NET_X, 1].tolist() == [1.0] * 5  # sigma 0: no decay
    assert c.W[first_level.NET_R, 0].tolist() == [1.0] * 5
    printed = make(paper())
    s_x = np.array([0.0, 0.0, 7.0 / 1000.0])  # gamma_x,z s = 7
    h = np.zeros((3, 5))
    h[2] = 0.9
    printed.W[:] = 0.3
    first_level.adapt(s_x, ZERO, ZERO, ZERO, h, np.zeros((3, 5)), printed.params[FIRST_LEVEL_AT:CABLE_AT], printed.p3,
                      printed.mem3, printed.W, 0.002, ALL_AXES, ALL_AXES)
    assert printed.W[first_level.NET_X, 2].tolist() == [0.3 + 0.002 * 7.0 * 0.9] * 5  # the paper's Euler step, bit for bit


def test_weight_leakage_follows_a_live_change_of_gamma():
    """The leakage is gamma sigma with the current gamma: a tunable change keeps the relation."""
    cfg = paper(networks={"sigma_x": [0.1, 0.0, 0.0]})
    c = make(cfg)
    c.tunables.set("gamma_x_scale", 0.5)  # gamma_x,x 5000 -> 2500
    c.W[:] = 1.0
    first_level_step(c, dt=0.001)
    assert c.W[first_level.NET_X, 0] == pytest.approx([1.0 - 0.001 * 2500 * 0.1] * 5)


def test_estimate_leakage_pulls_toward_the_reference_model():
    for sigma, expect_m, expect_J in ((0.0, 3.0, 0.5), (2.0, 3.0 - 0.01 * 2.0 * 2.0, 0.5 - 0.01 * 2.0 * (0.5 - 0.125))):
        c = make(_no_nets_cfg(sigma_m=sigma, sigma_J=sigma))
        c.mem3[first_level.M_BAR], c.mem3[first_level.J_BAR] = 3.0, 0.5
        adapt(c, [0.0] * 3, [0.0] * 3, [1.0] * 3, [1.0] * 3, 0.01)  # zero drive: Eqs. 9-10 give 0 below the max
        assert c.mem3[first_level.M_BAR] == pytest.approx([expect_m] * 3, rel=1e-15)
        assert c.mem3[first_level.J_BAR, 0] == pytest.approx(expect_J, rel=1e-15)
    # below the reference the leakage raises the estimate
    c = make(_no_nets_cfg(sigma_m=1.0))
    c.mem3[first_level.M_BAR] = 0.5
    adapt(c, [0.0] * 3, [0.0] * 3, [1.0] * 3, [1.0] * 3, 0.01)
    assert c.mem3[first_level.M_BAR] == pytest.approx([0.5 + 0.01 * 0.5] * 3)


def test_default_network_centres_follow_the_centre_rule():
    """layout: rule (geometric.network_rings): each family's ring is the smallest that keeps
    gamma_x sum hbar(0)^2 P_22 <= f kp, its integral pole <= f times the PD's slow pole, and
    gamma_R sum hbar(0)^2 <= f kR0, with equality on the most restrictive axis."""
    cfg = ControllerConfig(name="adaptive_neuro")
    c = make(cfg)
    pay, net = cfg.payload, cfg.networks
    gain_x = gain_at_zero(c.centers[first_level.NET_X], 1.0 / np.sqrt(2.0 * c.inv_two_b2[first_level.NET_X]))
    gain_R = gain_at_zero(c.centers[first_level.NET_R], 1.0 / np.sqrt(2.0 * c.inv_two_b2[first_level.NET_R]))
    use = []
    for j in range(3):
        P = solve_lyapunov(translational_lambda(pay.kp[j], pay.kd[j]), np.diag(pay.Q[j]))
        k = net.gamma_x[j] * gain_x
        slow = (pay.kd[j] - math.sqrt(max(pay.kd[j] ** 2 - 4 * pay.kp[j], 0.0))) / 2
        use += [k * P[1, 1] / (net.stiffness_fraction_x * pay.kp[j]),
                k * P[0, 1] / pay.kp[j] / (net.stiffness_fraction_x * slow)]
    assert max(use) == pytest.approx(1.0, rel=1e-9)
    use_R = [net.gamma_R[j] * gain_R / (net.stiffness_fraction_R * pay.kR) for j in range(3)]
    assert max(use_R) == pytest.approx(1.0, rel=1e-9)
    # against the paper's grid, whose rotational gain near zero is about 2900 against kR0 = 20
    grid = make(paper())
    assert net.gamma_R[0] * gain_at_zero(grid.centers[first_level.NET_R], default_widths(5)) > 100 * pay.kR


def test_default_vertical_mass_rate_follows_the_stiffness_rule():
    """adaptation.eta_m: None: eta_z = (m0' g)^2 P_22 / (f kp_z), so that the vertical law near hover
    adds f kp_z of stiffness; the horizontal axes keep HORIZONTAL_ETA_M."""
    cfg = ControllerConfig(name="adaptive_neuro")
    eta = make(cfg).p3[first_level.ETA_M]
    P = solve_lyapunov(translational_lambda(cfg.payload.kp[2], cfg.payload.kd[2]), np.diag(cfg.payload.Q[2]))
    added = (cfg.reference.payload_mass_kg * 9.81) ** 2 / eta[2] * P[1, 1]
    assert added == pytest.approx(cfg.adaptation.vertical_stiffness_fraction * cfg.payload.kp[2], rel=1e-12)
    assert eta[:2].tolist() == [HORIZONTAL_ETA_M] * 2
    assert make(paper()).p3[first_level.ETA_M].tolist() == [0.01] * 3  # an explicit value wins on every axis


@pytest.mark.parametrize("scale, learns", [(0.9, False), (1.1, True)])
def test_dead_zone_stops_the_laws_only_inside_its_lyapunov_level(scale, learns):
    """adaptation.dead_zone: the laws stop while E^T P E <= the level a 1 m/s^2 unmodelled
    acceleration leaves through the PD law; just outside they act as printed. Per-axis estimates, so
    that the x estimate shows that no x error drove it."""
    c = make(msgspec.convert({"name": "adaptive_neuro", "adaptation": {"mass_estimate": "per_axis"}}, ControllerConfig))
    e_z = scale * math.sqrt(c.p3[first_level.DZ_X, 2] / c.p3[first_level.P11, 2])  # the level reached by e_z alone
    m0, W0 = c.mem3[first_level.M_BAR].copy(), c.W.copy()
    first_level_step(c, e_x=(0.0, 0.0, e_z))
    assert (c.mem3[first_level.M_BAR, 2] != m0[2]) == learns
    assert (not np.array_equal(c.W[first_level.NET_X, 2], W0[first_level.NET_X, 2])) == learns
    assert c.mem3[first_level.M_BAR, 0] == m0[0]  # no x, y error
    assert np.array_equal(c.W[first_level.NET_X, :2], W0[first_level.NET_X, :2])
