"""The paper's adaptive-neuro geometric control: the first level of `GeometricFirstLevel` with moving
estimates m0_bar, J0_bar (Eqs. 10-11) and RBF networks phi_bar_x, phi_bar_R (Eqs. 5-7, 12-13).
Allocation, cable and attitude levels are shared with the existing control, as in the paper.

All laws are integrated by explicit Euler at the control rate, after the step's control is
computed from the current estimates. Readings where the paper is ambiguous are listed in
docs/equations.md; the scenario options that switch between readings are in AdaptationConfig and
NetworkConfig.
"""

from __future__ import annotations

from sandbox.control.first_level import AXES, GeometricFirstLevel
from sandbox.control.geometric import GeometricController
from sandbox.control.rbf import RBFNetwork, default_centers, default_widths


def mass_rate(m_bar: float, signal: float, U: float, eta: float, s: float, m_max: float) -> float:
    """Eq. 10 (and Eq. 11 with J, e_Omega): the three branches of the adaptive law.

    signal is E_xj^T P_j B (Eq. 10) or e_Omega^[j] (Eq. 11); U is U_x^[j] or U_R^[j]."""
    drive = signal * U
    if drive > 0.0 or m_bar < m_max:  # branches 1 and 2 (identical right-hand sides)
        return -(m_bar * m_bar) / eta * drive
    return s * -(m_bar * m_bar) / eta  # branch 3: at or above the maximum and drive <= 0, decay


class AdaptiveNeuroFirstLevel(GeometricFirstLevel):
    def __init__(self, cfg, rho, gravity: float):
        super().__init__(cfg, rho, gravity)
        net, ad = cfg.networks, cfg.adaptation
        centers = net.centers if net.centers is not None else default_centers(net.neurons)
        widths = net.widths if net.widths is not None else default_widths(net.neurons)
        self.net_x = [RBFNetwork(centers, widths) for _ in AXES] if net.translational else None
        # The rotational networks may have their own centres and widths (default: the same ones).
        centers_R = net.rotational_centers if net.rotational_centers is not None else centers
        widths_R = net.rotational_widths if net.rotational_widths is not None else widths
        self.net_R = [RBFNetwork(centers_R, widths_R) for _ in AXES] if net.rotational else None
        self.gamma_x = [float(v) for v in net.gamma_x]
        self.gamma_R = [float(v) for v in net.gamma_R]
        # sigma-modification leakage of Eqs. 12-13 (a deviation; 0 = the paper): leak = gamma * sigma.
        self.leak_x = [g * float(sg) for g, sg in zip(self.gamma_x, net.sigma_x)]
        self.leak_R = [g * float(sg) for g, sg in zip(self.gamma_R, net.sigma_R)]
        self.adaptation = ad
        self._hidden_x: list = [None] * 3
        self._hidden_R: list = [None] * 3
        self._phi_x = [0.0] * 3
        self._phi_R = [0.0] * 3

    def phi_x(self, j: int, e_x: float, e_v: float) -> float:
        if self.net_x is None:
            return 0.0
        h = self.net_x[j].hidden(e_x, e_v)  # input x_xj = E_xj = (e_x0^[j], e_x0_dot^[j])
        self._hidden_x[j] = h
        self._phi_x[j] = RBFNetwork.output(self.net_x[j].weights, h)  # Eq. 7
        return self._phi_x[j]

    def phi_R(self, j: int, e_R: float, e_Omega: float) -> float:
        if self.net_R is None:
            return 0.0
        h = self.net_R[j].hidden(e_R, e_Omega)  # input x_Rj = (e_R0^[j], e_Omega0^[j])
        self._hidden_R[j] = h
        self._phi_R[j] = RBFNetwork.output(self.net_R[j].weights, h)  # Eq. 7
        return self._phi_R[j]

    def phi_x_values(self) -> list:
        return list(self._phi_x)

    def phi_R_values(self) -> list:
        return list(self._phi_R)

    def adapt(self, s_x: list, e_Om, U_x: list, U_R: list, dt: float) -> None:
        ad = self.adaptation
        if ad.enabled:
            m_next, J_next = [], []
            for j in AXES:
                m = self.m_bar[j] + dt * mass_rate(self.m_bar[j], s_x[j], U_x[j], ad.eta_m, ad.s_m, ad.m_max)  # Eq. 10
                J = self.J_bar[j] + dt * mass_rate(self.J_bar[j], e_Om[j], U_R[j], ad.eta_J, ad.s_J,
                                                   ad.J_max[j])  # Eq. 11
                if ad.sigma_m > 0.0:  # Eq. 10 plus the leakage -sigma_m (m_bar - m0') (a deviation)
                    m -= dt * ad.sigma_m * (self.m_bar[j] - self.m_ref)
                if ad.sigma_J > 0.0:  # Eq. 11 plus the leakage -sigma_J (J_bar - J0') (a deviation)
                    J -= dt * ad.sigma_J * (self.J_bar[j] - self.J_ref[j])
                if ad.bound == "hard":
                    m = min(max(m, ad.m_min), ad.m_max)
                    J = min(max(J, ad.J_min[j]), ad.J_max[j])
                m_next.append(m)
                J_next.append(J)
            self.m_bar, self.J_bar = m_next, J_next
        for j in AXES:
            if self.net_x is not None:
                self.net_x[j].step_weights(self.gamma_x[j] * s_x[j], self._hidden_x[j], dt,
                                           self.leak_x[j])  # Eq. 12 (leak: sigma-modification, 0 = paper)
            if self.net_R is not None:
                self.net_R[j].step_weights(self.gamma_R[j] * e_Om[j], self._hidden_R[j], dt,
                                           self.leak_R[j])  # Eq. 13 (leak: sigma-modification, 0 = paper)


class AdaptiveNeuroController(GeometricController):
    first_level_class = AdaptiveNeuroFirstLevel
    name = "adaptive_neuro"
