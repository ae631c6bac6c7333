"""The geometric controllers of the paper's Section V as one compiled pipeline of four levels:
{F_d, M_d} -> {mu_id} -> {u_i} -> {f_i, M_i}   (first_level, allocation, cable, attitude).

`GeometricController` is the existing geometric control (Lee 2018 as the paper compares against
it); `AdaptiveNeuroController` is the paper's adaptive-neuro control: the same pipeline with the
estimate laws and the networks of the first level switched on. Both see only the estimated state,
the reference, and their own model (`ControllerModel`): the reference payload mass and inertia of
the scenario's controller section, and the quadrotor and cable data the URDF and the scenario
declare. The plant's true payload is never passed in.

Per control step, Python makes one call: `control_step`, a compiled kernel that runs the four
levels on (n, 3) arrays and writes the telemetry row (whose `thrust_cmd` and `moment_cmd` are the
command). Parameters and memory are arrays the kernel reads and updates; live tuning goes through
`set_tunable`, which writes the parameter arrays and nothing else.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sandbox.control import allocation as al
from sandbox.control import attitude as at
from sandbox.control import cable as cb
from sandbox.control import first_level as fl
from sandbox.core.jit import jit
from sandbox.control.linalg import cross, mat_t_vec
from sandbox.control.lyapunov import solve_lyapunov, translational_lambda
from sandbox.control.rbf import default_centers, default_widths, ring_centers, ring_for_gain
from sandbox.core.tunables import Tunable, TunableSet
from sandbox.core.layout import Layout
from sandbox.core.state import Command, state_views, tension_view


@dataclass(frozen=True)
class ControllerModel:
    """What the controller knows of the system: its own model, never the plant's truth."""

    rho: np.ndarray  # (n, 3) attachment points, payload body frame
    cable_length: np.ndarray  # (n,)
    quad_mass: np.ndarray  # (n,)
    quad_inertia: np.ndarray  # (n, 3) diagonal
    gravity: float
    thrust_min: float = 0.0  # N, per quadrotor: the actuator the controller plans for
    thrust_max: float = math.inf
    moment_max: tuple = (math.inf, math.inf, math.inf)  # N m, body axes


def telemetry_layout(n: int) -> Layout:
    """What the controller logs every control step (docs/reference/log-format.md)."""
    return Layout([
        ("F_d", (3,)), ("M_d", (3,)),  # payload wrench, world / payload body frame (Eqs. 13-14)
        ("e_x0", (3,)), ("e_v0", (3,)), ("e_R0", (3,)), ("e_Omega0", (3,)),  # Notation 1
        ("mu_d", (n, 3)),  # desired cable forces on the payload, world (Eq. 3)
        ("u", (n, 3)),  # quadrotor thrust vectors u_i, world
        ("e_q", (n, 3)), ("e_Ri", (n, 3)),  # cable direction and quadrotor attitude errors
        ("thrust_cmd", (n,)), ("moment_cmd", (n, 3)),  # the command (after the controller's own saturation)
        ("m_bar", (3,)), ("J_bar", (3,)),  # estimates (Eqs. 7-10; fixed for the baseline)
        ("phi_x", (3,)), ("phi_R", (3,)),  # network outputs (Eq. 6; zero for the baseline)
        ("delta_x0_bar", (3,)), ("delta_R0_bar", (3,)), ("delta_xi_bar", (n, 3)),  # Eqs. 15-16
        ("allocation_bounded", ()),  # 1 when a tension or cone bound was active (bounded allocation)
        ("command_saturated", (n,)),  # 1 when the controller scaled that quadrotor's command into its limits
        ("q_d", (n, 3)),  # commanded cable directions (after the cable level's rate limit), world
        ("adaptation_gated", ()),  # 1 when the gate stopped the estimate and weight laws this step
        ("hedge_e_x0", (3,)), ("hedge_e_R0", (3,)),  # the hedge's position and attitude error states
    ])


# Offsets of the levels' parameters inside the one scalar array the kernel receives.
FL_AT, CB_AT = 0, fl.N_SCALARS
AT_AT = CB_AT + cb.N_CABLE_PARAMS
AL_AT = AT_AT + at.N_ATTITUDE_PARAMS
N_PARAMS = AL_AT + al.N_BOUNDS


@jit
def control_step(state, ref, dt, params, p3, centers, inv_two_b2, rho, p_pinv, internal_gain, normals, quad,
                 mem3, W, delta_xi, R_c_prev, q_d_prev, wrench_offset, out):
    """One control step of the four levels; writes the telemetry row `out` (telemetry_layout).
    wrench_offset (6,) is added to {F_d, M_d} before the allocation: a residual from outside
    (a learning agent), zero otherwise."""
    n = rho.shape[0]
    x0, v0, R0, Omega0, x, v, R, Omega, q, omega = state_views(state, n)
    tension = tension_view(state, n)
    x_d, v_d, a_d = ref[0:3], ref[3:6], ref[6:9]
    R_d, Omega_d, Omega_dot_d = ref[9:18].reshape(3, 3), ref[18:21], ref[21:24]
    p, cp, ap, bounds = (params[FL_AT:CB_AT], params[CB_AT:AT_AT], params[AT_AT:AL_AT], params[AL_AT:N_PARAMS])

    F_d, M_d, e_x, e_v, e_R, e_Om, Om_dot_ref = fl.first_level(
        x0, v0, R0, Omega0, q, tension, x_d, v_d, a_d, R_d, Omega_d, Omega_dot_d, p, p3, centers, inv_two_b2, rho,
        mem3, W, delta_xi, dt)  # Eqs. 7-16
    F_d = F_d + wrench_offset[:3]
    M_d = M_d + wrench_offset[3:]
    mu_d, bound_active = al.allocate(R0, F_d, M_d, rho, p_pinv, internal_gain, bounds, normals)  # Eq. 3
    wrench_deficit(R0, F_d, M_d, mu_d, rho, bound_active, mem3)  # read by the next step's hedge and gate
    a = cb.attachment_acceleration(R0, Omega0, a_d, Om_dot_ref, rho, cp[cb.G_CABLE])  # Eq. 2
    u, e_q, q_d = cb.thrust_vectors(mu_d, q, omega, a, quad[:, at.MASS], quad[:, at.ML], cp, q_d_prev)  # Lee 2018
    thrust, moment, e_Ri, saturated = at.attitude_control(u, R, Omega, quad, ap, R_c_prev)  # Lee 2010 / B&D 2018

    k = 0
    for part in (F_d, M_d, e_x, e_v, e_R, e_Om):
        out[k:k + 3] = part
        k += 3
    for part in (mu_d, u, e_q, e_Ri):
        out[k:k + 3 * n] = part.ravel()
        k += 3 * n
    out[k:k + n] = thrust
    k += n
    out[k:k + 3 * n] = moment.ravel()
    k += 3 * n
    for row in (fl.M_BAR, fl.J_BAR, fl.PHI_X, fl.PHI_R, fl.DELTA_X0, fl.DELTA_R0):
        out[k:k + 3] = mem3[row]
        k += 3
    out[k:k + 3 * n] = delta_xi.ravel()
    k += 3 * n
    lower = bound_active
    for i in range(n):
        lower = max(lower, saturated[i])
    mem3[fl.LOWER_SATURATED, 0] = lower  # read by the next step's adaptation (adaptation.freeze_when_saturated)
    out[k] = bound_active
    out[k + 1:k + 1 + n] = saturated
    out[k + 1 + n:k + 1 + 4 * n] = q_d.ravel()
    k += 1 + 4 * n
    out[k] = mem3[fl.GATE, fl.GATE_GATED]
    out[k + 1:k + 4] = mem3[fl.HEDGE_X]
    out[k + 4:k + 7] = mem3[fl.HEDGE_R]


@jit
def wrench_deficit(R0, F_d, M_d, mu_d, rho, bound_active, mem3):
    """The commanded wrench less the one the allocated cable forces give (zero when no bound was
    active: the nominal allocation reproduces {F_d, M_d} exactly), and the bound flag, into mem3."""
    mem3[fl.GATE, fl.GATE_BOUND] = bound_active
    if bound_active == 0.0:
        mem3[fl.DEFICIT_F] = 0.0
        mem3[fl.DEFICIT_M] = 0.0
        return
    F = np.zeros(3)
    M = np.zeros(3)
    for i in range(rho.shape[0]):
        F = F + mu_d[i]
        M = M + cross(rho[i], mat_t_vec(R0, mu_d[i]))
    mem3[fl.DEFICIT_F] = F_d - F
    mem3[fl.DEFICIT_M] = M_d - M


class GeometricController:
    """The existing geometric control: the estimates stay at the reference model, no networks."""

    name = "baseline"
    adaptive = False

    def __init__(self, cfg, model: ControllerModel, control_dt: float):
        self.cfg = cfg
        self.model = model
        self.n = n = model.rho.shape[0]
        self.dt = float(control_dt)
        self.telemetry_layout = telemetry_layout(n)
        self.telemetry = np.zeros(self.telemetry_layout.size)
        self.command = Command.from_telemetry(self.telemetry, self.telemetry_layout)
        self._build_parameters()
        self.reset()
        self._tunables = self._declare_tunables()

    # ------------------------------------------------------------------ parameters from the scenario
    def _build_parameters(self) -> None:
        cfg, model, n = self.cfg, self.model, self.n
        pay, integ, ad, net = cfg.payload, cfg.integral, cfg.adaptation, cfg.networks
        params = np.zeros(N_PARAMS)
        p = params[FL_AT:CB_AT]
        p[fl.KR0], p[fl.KOMEGA0] = pay.kR, pay.kOmega
        p[fl.M_REF], p[fl.G] = cfg.reference.payload_mass_kg, model.gravity
        p[fl.H_X0], p[fl.H_R0], p[fl.H_XI] = integ.h_x0, integ.h_R0, integ.h_xi
        p[fl.ETA_J], p[fl.S_M], p[fl.S_J] = ad.eta_J, ad.s_m, ad.s_J
        p[fl.DEAD_ZONE_ON] = float(ad.dead_zone)
        p[fl.SHARED_MASS] = float(ad.mass_estimate == "shared")
        p[fl.FREEZE_SATURATED] = float(ad.freeze_when_saturated)
        p[fl.GATE_ON] = float(self.adaptive and ad.gate)  # the baseline has no law to gate or hedge
        p[fl.GATE_TENSION] = ad.gate_tension_fraction * cfg.reference.payload_mass_kg * model.gravity / n
        p[fl.GATE_HOLD] = round(ad.gate_hold_s / self.dt)
        p[fl.HEDGE_ON] = float(self.adaptive and ad.hedging)
        p[fl.GATE_HOLDS_OUTPUT] = float(ad.gate_holds_output)
        p[fl.M_MAX], p[fl.M_MIN], p[fl.SIGMA_M], p[fl.SIGMA_J] = ad.m_max, ad.m_min, ad.sigma_m, ad.sigma_J
        adaptive = self.adaptive
        p[fl.ADAPT_ON] = float(adaptive and ad.enabled)
        p[fl.NETS_X_ON] = float(adaptive and net.translational)
        p[fl.NETS_R_ON] = float(adaptive and net.rotational)
        p[fl.INTEGRAL_ON] = float(integ.enabled)
        p[fl.HARD_BOUND] = float(ad.bound == "hard")
        p[fl.GYROSCOPIC] = float(pay.gyroscopic_compensation)
        p3 = np.zeros((fl.N_VECTORS, 3))
        p3[fl.KP], p3[fl.KD] = pay.kp, pay.kd
        p3[fl.J_REF] = cfg.reference.payload_inertia_kgm2
        for j in range(3):  # P_j from Lambda_j^T P_j + P_j Lambda_j = -Q_j (Sec. IV-B)
            P = solve_lyapunov(translational_lambda(pay.kp[j], pay.kd[j]), np.diag(pay.Q[j]))
            p3[fl.PB_E, j], p3[fl.PB_V, j], p3[fl.P11, j] = P[0, 1], P[1, 1], P[0, 0]
            # dead zone: the Lyapunov level of the errors an unmodelled acceleration a0 leaves
            # through the PD law (e = a0 / kp, e_dot = a0 / kd)
            e0, v0 = ad.dead_zone_acceleration_mps2 / pay.kp[j], ad.dead_zone_acceleration_mps2 / pay.kd[j]
            p3[fl.DZ_X, j] = P[0, 0] * e0 * e0 + P[1, 1] * v0 * v0
            r0, w0 = ad.dead_zone_angular_acceleration_radps2 / pay.kR, ad.dead_zone_angular_acceleration_radps2 / pay.kOmega
            p3[fl.DZ_R, j] = pay.kR * r0 * r0 + w0 * w0
        p3[fl.ETA_M] = mass_rates(cfg, model.gravity)
        p3[fl.GAMMA_X], p3[fl.GAMMA_R] = net.gamma_x, net.gamma_R
        p3[fl.SIGMA_X], p3[fl.SIGMA_R] = net.sigma_x, net.sigma_R
        p3[fl.J_MAX], p3[fl.J_MIN] = ad.J_max, ad.J_min
        self.gamma_x0, self.gamma_R0 = np.array(net.gamma_x, dtype=float), np.array(net.gamma_R, dtype=float)

        rule_x, rule_R = network_rings(cfg)
        if net.layout == "grid":
            rule_x = rule_R = (default_centers(net.neurons), default_widths(net.neurons))
        centers = net.centers if net.centers is not None else rule_x[0]
        widths = net.widths if net.widths is not None else rule_x[1]
        if net.rotational_centers is not None:
            centers_R = net.rotational_centers
        else:  # explicit shared centres stay shared (the paper gives one list); else the rule's own ring
            centers_R = centers if net.centers is not None else rule_R[0]
        if net.rotational_widths is not None:
            widths_R = net.rotational_widths
        else:
            widths_R = widths if net.widths is not None else rule_R[1]
        self.centers = np.array([centers, centers_R], dtype=float)  # (2, l, 2): [NET_X, NET_R]
        self.inv_two_b2 = 1.0 / (2.0 * np.array([widths, widths_R], dtype=float) ** 2)

        cp = params[CB_AT:AT_AT]
        cp[cb.KQ], cp[cb.KW], cp[cb.G_CABLE] = cfg.cable.kq, cfg.cable.kw, model.gravity
        cp[cb.MAX_CORRECTION] = cfg.cable.max_correction
        cp[cb.MAX_DIRECTION_RATE] = cfg.cable.max_direction_rate
        cp[cb.OMEGA_FF] = {"none": 0.0, "difference": 1.0}[cfg.cable.omega_feedforward]
        cp[cb.DT_CABLE] = self.dt

        att = cfg.attitude
        ap = params[AT_AT:AL_AT]
        yaw = math.radians(att.yaw_deg)
        ap[at.YAW_COS], ap[at.YAW_SIN] = math.cos(yaw), math.sin(yaw)
        ap[at.LAW_TILT] = float(att.law == "tilt_prioritized")
        ap[at.SATURATE_ON] = float(att.saturation != "none")
        ap[at.SATURATE_VECTOR] = float(att.saturation == "vector")
        ap[at.RATE_FF], ap[at.DT_ATT] = float(att.rate_feedforward), self.dt
        ap[at.BRAKE_FRACTION] = att.brake_fraction
        ap[at.MAX_AXIS_RATE] = att.max_axis_rate

        quad = np.zeros((n, at.N_QUAD_PARAMS))
        quad[:, at.J_X:at.J_Z + 1] = model.quad_inertia
        quad[:, at.KR_X:at.KR_Z + 1] = att.kR
        quad[:, at.KOM_X:at.KOM_Z + 1] = att.kOmega
        quad[:, at.F_MIN], quad[:, at.F_MAX] = model.thrust_min, model.thrust_max
        quad[:, at.M_MAX_X:at.M_MAX_Z + 1] = model.moment_max
        quad[:, at.MASS] = model.quad_mass
        quad[:, at.ML] = model.quad_mass * model.cable_length

        alloc = cfg.allocation
        self.p_pinv, self.internal_gain = al.nominal_matrices(model.rho, math.radians(alloc.cable_angle_deg))
        if alloc.cable_angle_deg == 0.0:
            self.internal_gain = np.zeros((0, n))
        self.normals = al.polygon_normals()
        bounds = params[AL_AT:N_PARAMS]
        bounds[:] = allocation_bounds(alloc, model, cfg.reference.payload_mass_kg)

        self.params, self.p3, self.quad, self.rho = params, p3, quad, np.ascontiguousarray(model.rho, dtype=float)

    def reset(self) -> None:
        """Memory back to the start: estimates at the reference model, weights and integrals at zero."""
        n, l = self.n, self.centers.shape[1]
        self.mem3 = np.zeros((fl.N_MEMORY, 3))
        self.mem3[fl.M_BAR] = self.cfg.reference.payload_mass_kg
        self.mem3[fl.J_BAR] = self.cfg.reference.payload_inertia_kgm2
        self.W = np.zeros((2, 3, l))
        self.delta_xi = np.zeros((n, 3))
        self.R_c_prev = np.zeros((n, 3, 3))
        self.q_d_prev = np.zeros((n, 3))
        # A residual payload wrench [F (world, N), M (payload body, N m)] added to the first level's
        # output each step; set it in place (a residual policy does); zero is the controller itself.
        self.wrench_offset = np.zeros(6)

    # ------------------------------------------------------------------ the per-step call
    def update(self, t: float, state: np.ndarray, ref: np.ndarray) -> Command:
        """state: the estimated state row (sandbox.core.state.state_layout); ref: the reference row
        (sandbox.references.REFERENCE_LAYOUT). Writes `telemetry` and returns the command views."""
        control_step(state, ref, self.dt, self.params, self.p3, self.centers, self.inv_two_b2, self.rho, self.p_pinv,
                     self.internal_gain, self.normals, self.quad, self.mem3, self.W, self.delta_xi, self.R_c_prev,
                     self.q_d_prev, self.wrench_offset, self.telemetry)
        return self.command

    def kernel_arguments(self) -> tuple:
        """The arrays `update` passes to `control_step` after (state, ref), in its order, for a caller
        that runs the kernel inside its own compiled code (the bench's compiled loop). Read-only
        use: the kernel updates the memory arrays in place; `reset` replaces them, so ask again
        after a reset."""
        return (self.dt, self.params, self.p3, self.centers, self.inv_two_b2, self.rho, self.p_pinv,
                self.internal_gain, self.normals, self.quad, self.mem3, self.W, self.delta_xi, self.R_c_prev,
                self.q_d_prev, self.wrench_offset, self.telemetry)

    # ------------------------------------------------------------------ live tuning
    def _declare_tunables(self) -> TunableSet:
        p = self.params
        a = self.adaptive
        items = [
            Tunable("h_x0", "h_x0", "Eq. 15 rate of the payload force compensation", 0.0, 10.0, log=True,
                    zero_allowed=True, getter=lambda: p[FL_AT + fl.H_X0],
                    setter=lambda v: p.__setitem__(FL_AT + fl.H_X0, v)),
            Tunable("h_R0", "h_R0", "Eq. 15 rate of the payload moment compensation", 0.0, 10.0, log=True,
                    zero_allowed=True, getter=lambda: p[FL_AT + fl.H_R0],
                    setter=lambda v: p.__setitem__(FL_AT + fl.H_R0, v)),
            Tunable("h_xi", "h_xi", "Eq. 16 rate of the quadrotor force compensations", 0.0, 10.0, log=True,
                    zero_allowed=True, getter=lambda: p[FL_AT + fl.H_XI],
                    setter=lambda v: p.__setitem__(FL_AT + fl.H_XI, v)),
            Tunable("gamma_x_scale", "gamma_x scale", "multiplies the scenario's gamma_x (Eq. 11); axis ratios kept",
                    1e-3, 10.0, log=True, applies=a, getter=lambda: self._gamma_scale(fl.GAMMA_X, self.gamma_x0),
                    setter=lambda v: self.p3.__setitem__(fl.GAMMA_X, v * self.gamma_x0)),
            Tunable("gamma_R_scale", "gamma_R scale", "multiplies the scenario's gamma_R (Eq. 12); axis ratios kept",
                    1e-3, 10.0, log=True, applies=a, getter=lambda: self._gamma_scale(fl.GAMMA_R, self.gamma_R0),
                    setter=lambda v: self.p3.__setitem__(fl.GAMMA_R, v * self.gamma_R0)),
            Tunable("eta_m", "eta_m", "Eq. 9: the mass estimate's inverse rate, horizontal axes", 1e-5, 10.0,
                    log=True, applies=a, getter=lambda: self.p3[fl.ETA_M, 0],
                    setter=lambda v: self.p3[fl.ETA_M].__setitem__(slice(0, 2), v)),
            Tunable("eta_m_z", "eta_m (z)", "Eq. 9: the mass estimate's inverse rate, vertical axis", 1e-6, 10.0,
                    log=True, applies=a, getter=lambda: self.p3[fl.ETA_M, 2],
                    setter=lambda v: self.p3[fl.ETA_M].__setitem__(2, v)),
            Tunable("eta_J", "eta_J", "Eq. 10: the inertia estimate's inverse rate", 1e-4, 10.0, log=True, applies=a,
                    getter=lambda: p[FL_AT + fl.ETA_J], setter=lambda v: p.__setitem__(FL_AT + fl.ETA_J, v)),
        ]
        return TunableSet(items)

    def _gamma_scale(self, row: int, base: np.ndarray) -> float:
        nonzero = base != 0.0
        return float(self.p3[row][nonzero][0] / base[nonzero][0]) if nonzero.any() else 1.0

    @property
    def tunables(self) -> TunableSet:
        return self._tunables


class AdaptiveNeuroController(GeometricController):
    """The paper's adaptive-neuro geometric control (Sec. III): estimates and networks move."""

    name = "adaptive_neuro"
    adaptive = True


def mass_rates(cfg, gravity: float) -> np.ndarray:
    """eta_m per axis: the scenario's (one value for all three axes, or three), or the rule.

    The rule keeps the horizontal axes at HORIZONTAL_ETA_M and derives the vertical one: near hover
    U_z = m_bar g, so Eq. 9 integrates E_z^T P B with the gain k = (m0' g)^2 / eta_z, which adds k P_22
    of stiffness to kp_z (like a network, networks_rings); eta_z is the smallest value that keeps
    k P_22 <= adaptation.vertical_stiffness_fraction kp_z. Horizontally U_x carries no weight to learn
    from; a faster law there ratchets the estimate up on any error (docs/results/reproduction.md)."""
    ad, pay = cfg.adaptation, cfg.payload
    if ad.eta_m is not None:
        return np.broadcast_to(np.asarray(ad.eta_m, dtype=float), (3,)).copy()
    P = solve_lyapunov(translational_lambda(pay.kp[2], pay.kd[2]), np.diag(pay.Q[2]))
    weight = cfg.reference.payload_mass_kg * gravity  # m0' g, with the controller model's g
    eta_z = weight ** 2 * P[1, 1] / (ad.vertical_stiffness_fraction * pay.kp[2])
    return np.array([HORIZONTAL_ETA_M, HORIZONTAL_ETA_M, eta_z])


HORIZONTAL_ETA_M = 0.1  # eta_m of the horizontal laws; its evidence: docs/results/reproduction.md, "The mass-rate rule"
RULE_WIDTH = 1.0  # the rule's ring widths: the lower end of the paper's b_k in [1, 2]


def network_rings(cfg) -> tuple[tuple[list, list], tuple[list, list]]:
    """((centres, widths) translational, (centres, widths) rotational) by the centre rule.

    Near zero error hbar(x) ~ hbar(0), so a network with rate gamma integrates its drive with the
    gain k = gamma sum_k hbar_k(0)^2. Translational (drive E_x^T P B = P_12 e + P_22 e_dot): k P_22
    adds stiffness to kp and k P_12 puts an integral pole near k P_12 / kp; the rule keeps
    k P_22 <= f kp and k P_12 / kp <= f p_slow (p_slow the PD's slower pole). Rotational (drive
    e_Omega, so phi ~ k e_R): k adds stiffness to kR0; the rule keeps k <= f kR0. f is
    networks.stiffness_fraction_x / _R; the most restrictive axis sets each family's ring."""
    net, pay = cfg.networks, cfg.payload
    l = net.neurons
    radius_x = 0.0
    for j in range(3):
        P = solve_lyapunov(translational_lambda(pay.kp[j], pay.kd[j]), np.diag(pay.Q[j]))
        p12, p22 = P[0, 1], P[1, 1]
        disc = max(pay.kd[j] ** 2 - 4.0 * pay.kp[j], 0.0)
        slow = (pay.kd[j] - math.sqrt(disc)) / 2.0
        f = net.stiffness_fraction_x
        limit = min(f * pay.kp[j] / p22, f * slow * pay.kp[j] / p12)
        if net.gamma_x[j] > 0.0:
            radius_x = max(radius_x, ring_for_gain(l, RULE_WIDTH, limit / net.gamma_x[j]))
    radius_R = 0.0
    for j in range(3):
        if net.gamma_R[j] > 0.0:
            radius_R = max(radius_R, ring_for_gain(l, RULE_WIDTH, net.stiffness_fraction_R * pay.kR / net.gamma_R[j]))
    widths = [RULE_WIDTH] * l
    return (ring_centers(l, radius_x), widths), (ring_centers(l, radius_R), widths)


def allocation_bounds(alloc, model: ControllerModel, reference_mass: float) -> np.ndarray:
    """The bounded allocation's parameters (allocation.py docstring) from the controller's model.

    t_min: a fraction of the static share m0' g / n of the controller's reference payload; t_max:
    the scenario's value or none (the thrust limit is enforced at the attitude level: a bound
    derived from it, 32.6 N here, made group B diverge at 8 s when it shifted the pull of the
    overloaded cable onto the others; docs/results/reproduction.md). Both act on the vertical component
    mu_z; the upper one as t_max cos(hover angle), so a cable at its hover angle may pull t_max."""
    n = model.rho.shape[0]
    bounds = np.zeros(al.N_BOUNDS)
    bounds[al.BOUNDED] = float(alloc.bounded)
    bounds[al.T_MIN] = alloc.min_tension_fraction * reference_mass * model.gravity / n
    theta = math.radians(alloc.max_cable_angle_deg)
    t_max = math.inf if alloc.max_tension_N is None else alloc.max_tension_N
    bounds[al.T_MAX_Z] = max(t_max * math.cos(math.radians(alloc.cable_angle_deg)), bounds[al.T_MIN])
    bounds[al.CONE_SLOPE] = math.tan(theta) * math.cos(math.pi / al.POLYGON_SIDES)
    radius = float(np.max(np.linalg.norm(model.rho, axis=1)))
    bounds[al.MOMENT_WEIGHT] = 1.0 / max(radius, 1e-3) ** 2
    bounds[al.VERTICAL_WEIGHT] = alloc.vertical_weight
    return bounds
