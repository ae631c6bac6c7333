"""First level of the geometric control: the payload wrench {F_d, M_d}, compiled.

One kernel serves both controllers of the paper's Section V:
- the existing geometric control (Lee 2018 as the paper compares against it): Eqs. 7-8 with the
  estimates held at the reference model m0', J0' and no networks, plus the integral compensations
  of Eqs. 13-16 (docs/reference/equations.md#a9-the-existing-geometric-control);
- the adaptive-neuro control: the same equations with the estimates m0_bar, J0_bar moving by
  Eqs. 9-10 and the RBF networks phi_bar_x, phi_bar_R of Eqs. 5-6 learning by Eqs. 11-12.
Each part is switched by a flag in the scalar parameters, so each can be turned off in turn
(the ablation of docs/results/reproduction.md).

Eq. numbers are those the paper's LaTeX source compiles to (docs/reference/equations.md). The paper defines
the first level element by element ("the j-th element", Notation 1), and so does this code: j runs
over the three axes (world axes e_j for translation, payload body axes b_0j for rotation).

All laws are integrated by explicit Euler at the control rate, after the step's wrench is computed
from the current estimates, so the wrench of step k depends only on measurements up to step k.

Parameters live in two arrays whose rows and entries are named by the constants below: `p`
(scalars) and `p3` (3-vectors, one per axis j). Memory (estimates, integral terms, network
weights) lives in arrays the kernel updates in place.
"""

from __future__ import annotations

import numpy as np

from sandbox.core.jit import jit
from sandbox.control.linalg import cross, mat_t_mat, mat_t_vec, mat_vec, vee_antisym
from sandbox.control.rbf import hidden_layer, network_output
from sandbox.control.slots import Slots

# ---- scalar parameters p[...]
_scalars = Slots()
KR0 = _scalars.next()  # kR0, attitude gain of Eq. 8
KOMEGA0 = _scalars.next()  # kOmega0, rate gain of Eq. 8
M_REF = _scalars.next()  # m0', the reference payload mass
G = _scalars.next()  # g, the controller model's gravity
H_X0 = _scalars.next()  # h_x0, rate of Delta_bar_x0 (Eq. 15)
H_R0 = _scalars.next()  # h_R0, rate of Delta_bar_R0 (Eq. 15)
H_XI = _scalars.next()  # h_xi, rate of Delta_bar_xi (Eq. 16)
ETA_J = _scalars.next()  # eta_J, inverse rate of the inertia estimate (Eq. 10)
S_M = _scalars.next()  # s_m, decay scale of Eq. 9's third branch
S_J = _scalars.next()  # s_J, decay scale of Eq. 10's third branch
M_MAX = _scalars.next()  # the mass estimate's maximum (Eq. 9) and hard bound
M_MIN = _scalars.next()  # the mass estimate's hard lower bound
SIGMA_M = _scalars.next()  # sigma-modification leakage of the mass estimate
SIGMA_J = _scalars.next()  # sigma-modification leakage of the inertia estimate
ADAPT_ON = _scalars.next()  # 1: the estimate laws Eqs. 9-10 run
NETS_X_ON = _scalars.next()  # 1: the translational networks (Eqs. 6, 11) run
NETS_R_ON = _scalars.next()  # 1: the rotational networks (Eqs. 6, 12) run
INTEGRAL_ON = _scalars.next()  # 1: the integral compensations Eqs. 15-16 run
HARD_BOUND = _scalars.next()  # 1: the estimates are clipped to [minimum, maximum]
GYROSCOPIC = _scalars.next()  # 1: Omega0 x J0 Omega0 is added to U_R (Lee 2018)
DEAD_ZONE_ON = _scalars.next()  # 1: the laws stop inside the dead zone (outside_dead_zone)
SHARED_MASS = _scalars.next()  # 1: one mass estimate, the vertical law's, for all three axes
FREEZE_SATURATED = _scalars.next()  # 1: the laws stop after a step whose lower levels hit a limit
GATE_ON = _scalars.next()  # 1: the gate may stop the laws (gate_closed)
GATE_TENSION = _scalars.next()  # N: a cable pulling less than this opens the gate
GATE_HOLD = _scalars.next()  # control steps the gate stays closed after the model fails
HEDGE_ON = _scalars.next()  # 1: the laws learn from the hedged errors (hedged_errors)
GATE_HOLDS_OUTPUT = _scalars.next()  # 1: while gated, the networks keep their last output
N_SCALARS = _scalars.count
# ---- per-axis parameters p3[row, j]
_vectors = Slots()
KP = _vectors.next()  # kp, position gain of Eq. 7
KD = _vectors.next()  # kd, velocity gain of Eq. 7
J_REF = _vectors.next()  # J0', the reference payload inertia (diagonal)
PB_E = _vectors.next()  # P_j[0, 1]: E_xj^T P_j B = PB_E e + PB_V e_dot, with B = (0, 1)^T
PB_V = _vectors.next()  # P_j[1, 1]
GAMMA_X = _vectors.next()  # gamma_xj, rate of the translational weights (Eq. 11)
GAMMA_R = _vectors.next()  # gamma_Rj, rate of the rotational weights (Eq. 12)
SIGMA_X = _vectors.next()  # leakage of the translational weights
SIGMA_R = _vectors.next()  # leakage of the rotational weights
J_MAX = _vectors.next()  # the inertia estimate's maximum (Eq. 10) and hard bound
J_MIN = _vectors.next()  # the inertia estimate's hard lower bound
ETA_M = _vectors.next()  # eta_m, inverse rate of the mass estimate (Eq. 9)
P11 = _vectors.next()  # P_j[0, 0], for the dead zone's Lyapunov level
DZ_X = _vectors.next()  # the translational dead zone's level of E_xj^T P_j E_xj
DZ_R = _vectors.next()  # the rotational dead zone's level of kR0 e_R^2 + e_Omega^2
N_VECTORS = _vectors.count
# ---- per-axis memory mem3[row, j]
_memory = Slots()
M_BAR = _memory.next()  # m0_bar, the mass estimate (Eq. 9)
J_BAR = _memory.next()  # J0_bar, the inertia estimate (Eq. 10)
DELTA_X0 = _memory.next()  # Delta_bar_x0 (Eq. 15)
DELTA_R0 = _memory.next()  # Delta_bar_R0 (Eq. 15)
PHI_X = _memory.next()  # phi_bar_x, the translational networks' output (Eq. 6)
PHI_R = _memory.next()  # phi_bar_R, the rotational networks' output (Eq. 6)
LOWER_SATURATED = _memory.next()  # [0]: 1 when the last step's allocation or attitude level hit a limit
GATE = _memory.next()  # the gate's state, entries below
HEDGE_X = _memory.next()  # the hedge's error states (hedged_errors): position,
HEDGE_V = _memory.next()  # velocity,
HEDGE_R = _memory.next()  # attitude,
HEDGE_W = _memory.next()  # and rate: the part of the tracking error the undelivered wrench explains
DEFICIT_F = _memory.next()  # the last step's commanded force less the allocated one (world, N)
DEFICIT_M = _memory.next()  # the last step's commanded moment less the allocated one (payload body, N m)
N_MEMORY = _memory.count
# ---- entries of the gate's row mem3[GATE, ...]
_gate = Slots()
GATE_LEFT = _gate.next()  # hold steps left
GATE_GATED = _gate.next()  # 1 when this step's laws were gated
GATE_BOUND = _gate.next()  # 1 when the last step's allocation bounds were active
assert _gate.count <= 3, "the gate's entries share one 3-vector row of mem3"
# ---- network index in the weight array W[net, j, k] and in the centre/width arrays
NET_X, NET_R = 0, 1


@jit
def tracking_errors(x0, v0, R0, Omega0, x_d, v_d, R_d, Omega_d, Omega_dot_d):
    """Notation 1 (unnumbered in the paper): e_x0 = x0 - x0d, e_x0_dot = v0 - v0d, e_R0 = (R0d^T R0 - R0^T R0d)^vee / 2,
    e_Omega0 = Omega0 - R0^T R0d Omega0d; also R0^T R0d Omega0d and R0^T R0d Omega0d_dot, which
    Eq. 8 and the cable level use."""
    RtRd = mat_t_mat(R0, R_d)
    e_R = vee_antisym(mat_t_mat(R_d, R0))
    Omega_ref = mat_vec(RtRd, Omega_d)
    Omega_dot_ref = mat_vec(RtRd, Omega_dot_d)
    return x0 - x_d, v0 - v_d, e_R, Omega0 - Omega_ref, Omega_ref, Omega_dot_ref


@jit
def adaptive_rate(estimate, signal, U, eta, s, maximum):
    """Eqs. 9-10: the three branches of the adaptive law, for m0_bar^[j] (signal = E_xj^T P_j B,
    U = U_x^[j]) or J0_bar^[j] (signal = e_Omega0^[j], U = U_R^[j]). Branches 1 and 2 have the same
    right-hand side; branch 3 (at or above the maximum with drive <= 0) decays at the scaled rate."""
    drive = signal * U
    if drive > 0.0 or estimate < maximum:
        return -(estimate * estimate) / eta * drive
    return s * -(estimate * estimate) / eta


@jit
def first_level(x0, v0, R0, Omega0, q, tension, x_d, v_d, a_d, R_d, Omega_d, Omega_dot_d, p, p3, centers,
                inv_two_b2, rho, mem3, W, delta_xi, dt):
    """The payload wrench {F_d (world), M_d (payload body)} of Eqs. 7-8 and 13-14, then one Euler step
    of Eqs. 9-12 and 15-16. Returns (F_d, M_d, e_x, e_v, e_R, e_Omega, Omega_dot_ref); the estimates
    m0_bar, J0_bar, the network outputs, the integral terms and the weights are updated in place.

    The networks and the estimate laws see the learning errors (hedged_errors): the tracking errors
    less the part the undelivered wrench explains; the PD terms and Eqs. 15-16 see the tracking
    errors themselves. The laws stop while the gate is closed (gate_closed)."""
    n = q.shape[0]
    e_x, e_v, e_R, e_Om, Om_ref, Om_dot_ref = tracking_errors(x0, v0, R0, Omega0, x_d, v_d, R_d, Omega_d,
                                                              Omega_dot_d)
    l_x, l_v, l_R, l_Om = hedged_errors(e_x, e_v, e_R, e_Om, p, p3, mem3, dt)
    gated = gate_closed(tension, p, mem3)
    hold_output = gated and p[GATE_HOLDS_OUTPUT] != 0.0  # the networks keep the output they had
    coupling = cross(Omega0, Om_ref)  # [Omega0]x R0^T R0d Omega0d, in Eq. 8
    nets_x, nets_R = p[NETS_X_ON] != 0.0, p[NETS_R_ON] != 0.0
    l = centers.shape[1]
    h_x = np.zeros((3, l))
    h_R = np.zeros((3, l))
    s_x = np.empty(3)
    U_x = np.empty(3)
    U_R = np.empty(3)
    s_l = np.empty(3)
    for j in range(3):
        s_x[j] = p3[PB_E, j] * e_x[j] + p3[PB_V, j] * e_v[j]  # E_xj^T P_j B, with B = (0, 1)^T
        s_l[j] = p3[PB_E, j] * l_x[j] + p3[PB_V, j] * l_v[j]  # the same of the learning errors
        if nets_x and not hold_output:  # input x_xj = E_xj = (e_x0^[j], e_x0_dot^[j])
            h_x[j] = hidden_layer(l_x[j], l_v[j], centers[NET_X], inv_two_b2[NET_X])
            mem3[PHI_X, j] = network_output(W[NET_X, j], h_x[j])  # Eq. 6
        if nets_R and not hold_output:  # input x_Rj = (e_R0^[j], e_Omega0^[j])
            h_R[j] = hidden_layer(l_R[j], l_Om[j], centers[NET_R], inv_two_b2[NET_R])
            mem3[PHI_R, j] = network_output(W[NET_R, j], h_R[j])  # Eq. 6
        gravity = p[G] if j == 2 else 0.0  # g delta_j3
        U_x[j] = mem3[M_BAR, j] * (-p3[KP, j] * e_x[j] - p3[KD, j] * e_v[j] + a_d[j] + gravity
                                   - mem3[PHI_X, j])  # Eq. 7
        U_R[j] = mem3[J_BAR, j] * (-p[KR0] * e_R[j] - p[KOMEGA0] * e_Om[j] - coupling[j] + Om_dot_ref[j]
                                   - mem3[PHI_R, j])  # Eq. 8
    if p[GYROSCOPIC] != 0.0:  # Lee 2018's Omega0 x J0 Omega0, optional (not in Eq. 8 as printed)
        U_R = U_R + cross(Omega0, mem3[J_BAR] * Omega0)

    F_d = U_x - mem3[DELTA_X0]  # Eq. 13, first two terms
    M_d = U_R - mem3[DELTA_R0]  # Eq. 14, first two terms
    for i in range(n):
        par = (q[i, 0] * delta_xi[i, 0] + q[i, 1] * delta_xi[i, 1] + q[i, 2] * delta_xi[i, 2]) * q[i]
        F_d = F_d - par  # Eq. 13: - sum_i Delta_bar_xi^par, Delta_bar_xi^par = (q_i q_i^T) Delta_bar_xi
        M_d = M_d - cross(rho[i], mat_t_vec(R0, par))  # Eq. 14: - sum_i [rho_i]x R0^T Delta_bar_xi^par

    if p[INTEGRAL_ON] != 0.0:
        integrate_compensations(s_x, e_Om, R0, q, rho, p, p3, mem3, delta_xi, dt)
    active_x, active_R = outside_dead_zone(l_x, l_v, l_R, l_Om, p, p3, mem3)
    if gated:
        active_x[:] = False
        active_R[:] = False
    adapt(s_l, l_Om, U_x, U_R, h_x, h_R, p, p3, mem3, W, dt, active_x, active_R)
    return F_d, M_d, e_x, e_v, e_R, e_Om, Om_dot_ref


@jit
def hedged_errors(e_x, e_v, e_R, e_Om, p, p3, mem3, dt):
    """The learning errors (e - e_h): pseudo-control hedging (Johnson & Calise) in error form
    (docs/reference/equations.md, "Hedging"). When the allocation cannot deliver the commanded wrench, the
    payload accelerates less than Eqs. 7-8 ask by nu = (Delta F / m_bar, Delta M / J_bar) per axis.
    The hedge states follow the error dynamics the PD law gives that shortfall,

        e_h'' = -kp e_h - kd e_h' - nu_x,      e_hR'' = -kR0 e_hR - kOmega0 e_hR' - nu_R,

    so e - e_h is the error the achievable command leaves, which the networks and estimate laws
    learn from. One semi-implicit Euler step with the last step's shortfall; the states decay to 0
    once the wrench is delivered again. Off (adaptation.hedging: false): e_h = 0."""
    if p[HEDGE_ON] == 0.0:
        return e_x, e_v, e_R, e_Om
    for j in range(3):
        nu_x = mem3[DEFICIT_F, j] / mem3[M_BAR, j]
        nu_R = mem3[DEFICIT_M, j] / mem3[J_BAR, j]
        mem3[HEDGE_V, j] += dt * (-p3[KP, j] * mem3[HEDGE_X, j] - p3[KD, j] * mem3[HEDGE_V, j] - nu_x)
        mem3[HEDGE_X, j] += dt * mem3[HEDGE_V, j]
        mem3[HEDGE_W, j] += dt * (-p[KR0] * mem3[HEDGE_R, j] - p[KOMEGA0] * mem3[HEDGE_W, j] - nu_R)
        mem3[HEDGE_R, j] += dt * mem3[HEDGE_W, j]
    return e_x - mem3[HEDGE_X], e_v - mem3[HEDGE_V], e_R - mem3[HEDGE_R], e_Om - mem3[HEDGE_W]


@jit
def gate_closed(tension, p, mem3):
    """Whether the estimate and weight laws stop this step (adaptation.gate): while the model they
    assume does not hold, and for adaptation.gate_hold_s after. The model fails when a cable pulls
    less than adaptation.gate_tension_fraction of its static share m0' g / n (slack, snatch: the
    payload is not carried as modelled) or when the last step's allocation bounds were active (the
    commanded wrench was not delivered). The hold, p[GATE_HOLD], is counted in control steps. Records
    the step's flag in mem3[GATE, GATE_GATED]."""
    g = mem3[GATE]
    if p[GATE_ON] == 0.0:
        g[GATE_GATED] = 0.0
        return False
    violated = g[GATE_BOUND] != 0.0
    for i in range(tension.shape[0]):
        if tension[i] < p[GATE_TENSION]:
            violated = True
    if violated:
        g[GATE_LEFT] = p[GATE_HOLD]
    elif g[GATE_LEFT] > 0.0:
        g[GATE_LEFT] -= 1.0
        violated = True
    g[GATE_GATED] = 1.0 if violated else 0.0
    return violated


@jit
def integrate_compensations(s_x, e_Om, R0, q, rho, p, p3, mem3, delta_xi, dt):
    """One Euler step of Eqs. 15-16 at the control rate.

    Eq. 16's second term is read as R0 [rho_i]x J0'^-1 e_Omega0, the order the Lyapunov proof needs
    (docs/reference/equations.md#a3-the-second-and-third-terms-of-eq-16). Its third term,
    [q_i]x (e_wi + c_q e_qi), is dropped: (q q^T)[q]x = 0 identically, so it contributes nothing
    after the projection (c_q has no effect)."""
    for j in range(3):
        mem3[DELTA_X0, j] += dt * p[H_X0] / p[M_REF] * s_x[j]  # Eq. 15, Delta_bar_x0
        mem3[DELTA_R0, j] += dt * p[H_R0] / p3[J_REF, j] * e_Om[j]  # Eq. 15, Delta_bar_R0
    J_inv_e = e_Om / p3[J_REF]  # J0'^-1 e_Omega0
    translational = (1.0 / p[M_REF]) * s_x  # sum_j u_j E_xj^T P_j B / m0'
    for i in range(q.shape[0]):
        inner = translational - mat_vec(R0, cross(rho[i], J_inv_e))
        rate = p[H_XI] * (q[i, 0] * inner[0] + q[i, 1] * inner[1] + q[i, 2] * inner[2])  # h_xi (q q^T) {...}
        for c in range(3):
            delta_xi[i, c] = delta_xi[i, c] + dt * (rate * q[i, c])  # Eq. 16


@jit
def outside_dead_zone(e_x, e_v, e_R, e_Om, p, p3, mem3):
    """Per axis, whether the error is beyond the dead zone (adaptation.dead_zone; True everywhere when
    it is off). Translational: E_xj^T P_j E_xj > DZ_X^[j]; rotational: kR0 e_R^2 + e_Omega^2 > DZ_R^[j],
    both the Lyapunov function's own level (Sec. IV-B). Inside, the estimate and weight laws stop:
    errors that bounded disturbances and the unmodelled lower levels cause do not drive the
    estimates up (without the dead zone that drift turns group A over after 48 s: docs/results/reproduction.md)."""
    active_x = np.ones(3, dtype=np.bool_)
    active_R = np.ones(3, dtype=np.bool_)
    if p[FREEZE_SATURATED] != 0.0 and mem3[LOWER_SATURATED, 0] != 0.0:
        active_x[:] = False  # the wrench was not delivered: the error says nothing of the model
        active_R[:] = False
        return active_x, active_R
    if p[DEAD_ZONE_ON] == 0.0:
        return active_x, active_R
    for j in range(3):
        level_x = p3[P11, j] * e_x[j] * e_x[j] + 2.0 * p3[PB_E, j] * e_x[j] * e_v[j] + p3[PB_V, j] * e_v[j] * e_v[j]
        active_x[j] = level_x > p3[DZ_X, j]
        active_R[j] = p[KR0] * e_R[j] * e_R[j] + e_Om[j] * e_Om[j] > p3[DZ_R, j]
    return active_x, active_R


@jit
def adapt(s_x, e_Om, U_x, U_R, h_x, h_R, p, p3, mem3, W, dt, active_x, active_R):
    """One Euler step of the estimate laws (Eqs. 9-10) and the weight laws (Eqs. 11-12).

    Options that are not in the paper (docs/results/reproduction.md lists them, and which are on by default):
    the hard bound (clip to [minimum, maximum], Fig. 3's caption read literally), and
    sigma-modification leakage, toward the reference model for the estimates
    (- sigma (m_bar - m0')) and toward zero for the weights (- gamma sigma W_bar, with the current
    gamma, so a live change of gamma keeps the relation)."""
    if p[ADAPT_ON] != 0.0:
        for j in range(3):
            m_bar, J_bar = mem3[M_BAR, j], mem3[J_BAR, j]
            m, J = m_bar, J_bar
            if active_x[j]:
                m = m_bar + dt * adaptive_rate(m_bar, s_x[j], U_x[j], p3[ETA_M, j], p[S_M], p[M_MAX])  # Eq. 9
            if active_R[j]:
                J = J_bar + dt * adaptive_rate(J_bar, e_Om[j], U_R[j], p[ETA_J], p[S_J], p3[J_MAX, j])  # Eq. 10
            if p[SIGMA_M] > 0.0:
                m -= dt * p[SIGMA_M] * (m_bar - p[M_REF])
            if p[SIGMA_J] > 0.0:
                J -= dt * p[SIGMA_J] * (J_bar - p3[J_REF, j])
            if p[HARD_BOUND] != 0.0:
                m = min(max(m, p[M_MIN]), p[M_MAX])
                J = min(max(J, p3[J_MIN, j]), p3[J_MAX, j])
            mem3[M_BAR, j], mem3[J_BAR, j] = m, J
        if p[SHARED_MASS] != 0.0:  # one payload mass: the vertical law's estimate, learned from the weight
            mem3[M_BAR, 0] = mem3[M_BAR, 2]
            mem3[M_BAR, 1] = mem3[M_BAR, 2]
    l = W.shape[2]
    for j in range(3):
        if p[NETS_X_ON] != 0.0 and active_x[j]:
            drive = p3[GAMMA_X, j] * s_x[j]  # Eq. 11: gamma_xj E_xj^T P_j B hbar(x_xj)
            leak = p3[GAMMA_X, j] * p3[SIGMA_X, j]
            for k in range(l):
                w = W[NET_X, j, k]
                W[NET_X, j, k] = w + dt * drive * h_x[j, k] if leak == 0.0 else w + dt * (drive * h_x[j, k] - leak * w)
        if p[NETS_R_ON] != 0.0 and active_R[j]:
            drive = p3[GAMMA_R, j] * e_Om[j]  # Eq. 12: gamma_Rj e_Omega0^[j] hbar(x_Rj)
            leak = p3[GAMMA_R, j] * p3[SIGMA_R, j]
            for k in range(l):
                w = W[NET_R, j, k]
                W[NET_R, j, k] = w + dt * drive * h_R[j, k] if leak == 0.0 else w + dt * (drive * h_R[j, k] - leak * w)
