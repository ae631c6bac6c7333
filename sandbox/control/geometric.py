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
command). Parameters and memory are arrays the kernel reads and updates: params.py packs the
parameters from the scenario, with the gain-design rules of design.py for the values a scenario
leaves open; live tuning goes through `tunables`, whose setters write the parameter arrays and
nothing else.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sandbox.control.allocation import allocate
from sandbox.control.attitude import INDI_FORCE, LAW_INDI, MASS, ML, attitude_control, corrected_thrust_vectors
from sandbox.control.indi import DISTURBANCE, FORCE, N_ROWS as N_INDI_ROWS
from sandbox.control.cable import G_CABLE, attachment_acceleration, thrust_vectors
from sandbox.control.design import (HORIZONTAL_ETA_M, RULE_WIDTH, allocation_bounds, mass_rates,  # noqa: F401
                                    network_rings)  # re-exported: modules read the rules from here
from sandbox.control.first_level import (DEFICIT_F, DEFICIT_M, DELTA_R0, DELTA_X0, ETA_J, ETA_M, GAMMA_R, GAMMA_X,
                                         GATE, GATE_BOUND, GATE_GATED, H_R0, H_X0, H_XI, HEDGE_R, HEDGE_X, J_BAR,
                                         LOWER_SATURATED, M_BAR, N_MEMORY, PHI_R, PHI_X, first_level)
from sandbox.control.linalg import cross, mat_t_vec
from sandbox.control.params import ALLOCATION_AT, ATTITUDE_AT, CABLE_AT, FIRST_LEVEL_AT, N_PARAMS, pack
from sandbox.core.tunables import Tunable, TunableSet, slot_getter, slot_setter
from sandbox.core.jit import jit
from sandbox.core.layout import Layout
from sandbox.core.state import Command, field_start, field_starts, state_views, tension_view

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
    # (4, 4): [f, M] of the squared rotor speeds (the URDF's rotor layout and the rotors' k_f, k_m);
    # None without rotors. The indi law reads it (indi.py).
    rotor_map: np.ndarray | None = None


def telemetry_layout(n: int, incremental: bool = False) -> Layout:
    """What the controller logs every control step (docs/reference/log-format.md); `incremental`:
    with the indi law's moment estimate (last, so the other fields keep their places)."""
    fields = [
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
    ]
    if incremental:
        fields.append(("indi_disturbance", (n, 3)))  # J alpha_f - M_f per quadrotor, body frame (indi.py)
        fields.append(("indi_force", (n, 3)))  # the force observer's d_perp per quadrotor, world (indi.py)
    return Layout(fields)


# Where each telemetry field starts, (a, b) for a + b n (state.field_starts): control_step writes
# every field at its layout's offset, as module-level constants numba compiles in.
_TELEMETRY_STARTS = field_starts(lambda n: telemetry_layout(n, incremental=True))
OUT_F_D = _TELEMETRY_STARTS["F_d"]
OUT_M_D = _TELEMETRY_STARTS["M_d"]
OUT_E_X0 = _TELEMETRY_STARTS["e_x0"]
OUT_E_V0 = _TELEMETRY_STARTS["e_v0"]
OUT_E_R0 = _TELEMETRY_STARTS["e_R0"]
OUT_E_OMEGA0 = _TELEMETRY_STARTS["e_Omega0"]
OUT_MU_D = _TELEMETRY_STARTS["mu_d"]
OUT_U = _TELEMETRY_STARTS["u"]
OUT_E_Q = _TELEMETRY_STARTS["e_q"]
OUT_E_RI = _TELEMETRY_STARTS["e_Ri"]
OUT_THRUST = _TELEMETRY_STARTS["thrust_cmd"]
OUT_MOMENT = _TELEMETRY_STARTS["moment_cmd"]
OUT_M_BAR = _TELEMETRY_STARTS["m_bar"]
OUT_J_BAR = _TELEMETRY_STARTS["J_bar"]
OUT_PHI_X = _TELEMETRY_STARTS["phi_x"]
OUT_PHI_R = _TELEMETRY_STARTS["phi_R"]
OUT_DELTA_X0 = _TELEMETRY_STARTS["delta_x0_bar"]
OUT_DELTA_R0 = _TELEMETRY_STARTS["delta_R0_bar"]
OUT_DELTA_XI = _TELEMETRY_STARTS["delta_xi_bar"]
OUT_BOUNDED = _TELEMETRY_STARTS["allocation_bounded"]
OUT_SATURATED = _TELEMETRY_STARTS["command_saturated"]
OUT_Q_D = _TELEMETRY_STARTS["q_d"]
OUT_GATED = _TELEMETRY_STARTS["adaptation_gated"]
OUT_HEDGE_X = _TELEMETRY_STARTS["hedge_e_x0"]
OUT_HEDGE_R = _TELEMETRY_STARTS["hedge_e_R0"]
OUT_INDI = _TELEMETRY_STARTS["indi_disturbance"]  # written only under the indi law
OUT_INDI_FORCE = _TELEMETRY_STARTS["indi_force"]
assert len(_TELEMETRY_STARTS) == 27, "every telemetry field needs its constant and its write in control_step"


@jit
def put(out, at, n, values):
    """Writes the vector `values` into the telemetry field at `at` (field_starts) of `out`."""
    start = field_start(at, n)
    out[start:start + values.shape[0]] = values


@jit
def put_rows(out, at, n, values):
    """Writes the (n, 3) array `values`, row after row, into the telemetry field at `at` of `out`
    (a separate kernel from `put`: the ravel a vector does not need costs a call per field)."""
    start = field_start(at, n)
    out[start:start + values.size] = values.ravel()


@jit
def control_step(state, ref, dt, params, p3, centers, inv_two_b2, rho, p_pinv, internal_gain, normals, quad,
                 mem3, W, delta_xi, R_c_prev, q_d_prev, indi_mem, rotor_speeds, wrench_offset, out):
    """One control step of the four levels; writes the telemetry row `out` (telemetry_layout).
    wrench_offset (6,) is added to {F_d, M_d} before the allocation: a residual from outside
    (a learning agent), zero otherwise. indi_mem and rotor_speeds: the indi law's (attitude.py)."""
    n = rho.shape[0]
    x0, v0, R0, Omega0, x, v, R, Omega, q, omega = state_views(state, n)
    tension = tension_view(state, n)
    x_d, v_d, a_d = ref[0:3], ref[3:6], ref[6:9]
    R_d, Omega_d, Omega_dot_d = ref[9:18].reshape(3, 3), ref[18:21], ref[21:24]
    # the levels' blocks of the one parameter array (params.py)
    p, cp = params[FIRST_LEVEL_AT:CABLE_AT], params[CABLE_AT:ATTITUDE_AT]
    ap, bounds = params[ATTITUDE_AT:ALLOCATION_AT], params[ALLOCATION_AT:N_PARAMS]

    F_d, M_d, e_x, e_v, e_R, e_Om, Om_dot_ref = first_level(
        x0, v0, R0, Omega0, q, tension, x_d, v_d, a_d, R_d, Omega_d, Omega_dot_d, p, p3, centers, inv_two_b2, rho,
        mem3, W, delta_xi, dt)  # Eqs. 7-16
    F_d = F_d + wrench_offset[:3]
    M_d = M_d + wrench_offset[3:]
    mu_d, bound_active = allocate(R0, F_d, M_d, rho, p_pinv, internal_gain, bounds, normals)  # Eq. 3
    wrench_deficit(R0, F_d, M_d, mu_d, rho, bound_active, mem3)  # read by the next step's hedge and gate
    a = attachment_acceleration(R0, Omega0, a_d, Om_dot_ref, rho, cp[G_CABLE])  # Eq. 2
    u, e_q, q_d = thrust_vectors(mu_d, q, omega, a, quad[:, MASS], quad[:, ML], cp, q_d_prev)  # Lee 2018
    if ap[INDI_FORCE] != 0.0:  # less the force across each cable the observer finds (indi.py)
        corrected_thrust_vectors(u, v, q, tension, quad, ap, cp[G_CABLE], indi_mem, rotor_speeds)
    thrust, moment, e_Ri, saturated = attitude_control(u, R, Omega, quad, ap, R_c_prev, indi_mem,
                                                       rotor_speeds)  # Lee 2010 / B&D 2018 / INDI

    lower = bound_active
    for i in range(n):
        lower = max(lower, saturated[i])
    mem3[LOWER_SATURATED, 0] = lower  # read by the next step's adaptation (adaptation.freeze_when_saturated)

    put(out, OUT_F_D, n, F_d)
    put(out, OUT_M_D, n, M_d)
    put(out, OUT_E_X0, n, e_x)
    put(out, OUT_E_V0, n, e_v)
    put(out, OUT_E_R0, n, e_R)
    put(out, OUT_E_OMEGA0, n, e_Om)
    put_rows(out, OUT_MU_D, n, mu_d)
    put_rows(out, OUT_U, n, u)
    put_rows(out, OUT_E_Q, n, e_q)
    put_rows(out, OUT_E_RI, n, e_Ri)
    put(out, OUT_THRUST, n, thrust)
    put_rows(out, OUT_MOMENT, n, moment)
    put(out, OUT_M_BAR, n, mem3[M_BAR])
    put(out, OUT_J_BAR, n, mem3[J_BAR])
    put(out, OUT_PHI_X, n, mem3[PHI_X])
    put(out, OUT_PHI_R, n, mem3[PHI_R])
    put(out, OUT_DELTA_X0, n, mem3[DELTA_X0])
    put(out, OUT_DELTA_R0, n, mem3[DELTA_R0])
    put_rows(out, OUT_DELTA_XI, n, delta_xi)
    out[field_start(OUT_BOUNDED, n)] = bound_active
    put(out, OUT_SATURATED, n, saturated)
    put_rows(out, OUT_Q_D, n, q_d)
    out[field_start(OUT_GATED, n)] = mem3[GATE, GATE_GATED]
    put(out, OUT_HEDGE_X, n, mem3[HEDGE_X])
    put(out, OUT_HEDGE_R, n, mem3[HEDGE_R])
    if ap[LAW_INDI] != 0.0:
        put_rows(out, OUT_INDI, n, indi_mem[:, DISTURBANCE])
        put_rows(out, OUT_INDI_FORCE, n, indi_mem[:, FORCE])


@jit
def wrench_deficit(R0, F_d, M_d, mu_d, rho, bound_active, mem3):
    """The commanded wrench less the one the allocated cable forces give (zero when no bound was
    active: the nominal allocation reproduces {F_d, M_d} exactly), and the bound flag, into mem3."""
    mem3[GATE, GATE_BOUND] = bound_active
    if bound_active == 0.0:
        mem3[DEFICIT_F] = 0.0
        mem3[DEFICIT_M] = 0.0
        return
    F = np.zeros(3)
    M = np.zeros(3)
    for i in range(rho.shape[0]):
        F = F + mu_d[i]
        M = M + cross(rho[i], mat_t_vec(R0, mu_d[i]))
    mem3[DEFICIT_F] = F_d - F
    mem3[DEFICIT_M] = M_d - M


class GeometricController:
    """The existing geometric control: the estimates stay at the reference model, no networks."""

    name = "baseline"
    adaptive = False

    def __init__(self, cfg, model: ControllerModel, control_dt: float):
        self.cfg = cfg
        self.model = model
        self.n = n = model.rho.shape[0]
        self.dt = float(control_dt)
        self.incremental = cfg.attitude.law == "indi"
        # The indi law reads the rotor speeds when the model knows the rotors (observe_rotor_speeds).
        self.needs_rotor_speeds = self.incremental and model.rotor_map is not None
        self.rotor_speeds = np.zeros((n, 4))
        self.telemetry_layout = telemetry_layout(n, self.incremental)
        self.telemetry = np.zeros(self.telemetry_layout.size)
        self.command = Command.from_telemetry(self.telemetry, self.telemetry_layout)
        self._build_parameters()
        self.reset()
        self._tunables = self._declare_tunables()

    # ------------------------------------------------------------------ parameters from the scenario
    def _build_parameters(self) -> None:
        """The kernel's parameter arrays from the scenario (params.pack)."""
        k = pack(self.cfg, self.model, self.dt, self.adaptive)
        self.params, self.p3, self.quad, self.rho = k.params, k.p3, k.quad, k.rho
        self.centers, self.inv_two_b2 = k.centers, k.inv_two_b2
        self.p_pinv, self.internal_gain, self.normals = k.p_pinv, k.internal_gain, k.normals
        net = self.cfg.networks  # the scenario's rates, which the gamma scales multiply
        self.gamma_x0, self.gamma_R0 = np.array(net.gamma_x, dtype=float), np.array(net.gamma_R, dtype=float)

    def reset(self) -> None:
        """Memory back to the start: estimates at the reference model, weights and integrals at zero."""
        n, l = self.n, self.centers.shape[1]
        self.mem3 = np.zeros((N_MEMORY, 3))
        self.mem3[M_BAR] = self.cfg.reference.payload_mass_kg
        self.mem3[J_BAR] = self.cfg.reference.payload_inertia_kgm2
        self.W = np.zeros((2, 3, l))
        self.delta_xi = np.zeros((n, 3))
        self.R_c_prev = np.zeros((n, 3, 3))
        self.q_d_prev = np.zeros((n, 3))
        self.indi_mem = np.zeros((n, N_INDI_ROWS, 3))
        # A residual payload wrench [F (world, N), M (payload body, N m)] added to the first level's
        # output each step; set it in place (a residual policy does); zero is the controller itself.
        self.wrench_offset = np.zeros(6)

    # ------------------------------------------------------------------ the per-step call
    def update(self, t: float, state: np.ndarray, ref: np.ndarray) -> Command:
        """state: the estimated state row (sandbox.core.state.state_layout); ref: the reference row
        (sandbox.references.REFERENCE_LAYOUT). Writes `telemetry` and returns the command views."""
        control_step(state, ref, self.dt, self.params, self.p3, self.centers, self.inv_two_b2, self.rho, self.p_pinv,
                     self.internal_gain, self.normals, self.quad, self.mem3, self.W, self.delta_xi, self.R_c_prev,
                     self.q_d_prev, self.indi_mem, self.rotor_speeds, self.wrench_offset, self.telemetry)
        return self.command

    def observe_rotor_speeds(self, speeds: np.ndarray) -> None:
        """The rotor speeds (n, 4) rad/s the indi law reads at the next `update` (the telemetry of
        this step); copied."""
        self.rotor_speeds[:] = speeds

    def kernel_arguments(self) -> tuple:
        """The arrays `update` passes to `control_step` after (state, ref), in its order, for a caller
        that runs the kernel inside its own compiled code (the bench's compiled loop). Read-only
        use: the kernel updates the memory arrays in place; `reset` replaces them, so ask again
        after a reset."""
        return (self.dt, self.params, self.p3, self.centers, self.inv_two_b2, self.rho, self.p_pinv,
                self.internal_gain, self.normals, self.quad, self.mem3, self.W, self.delta_xi, self.R_c_prev,
                self.q_d_prev, self.indi_mem, self.rotor_speeds, self.wrench_offset, self.telemetry)

    # ------------------------------------------------------------------ live tuning
    def _declare_tunables(self) -> TunableSet:
        p, p3 = self.params[FIRST_LEVEL_AT:CABLE_AT], self.p3  # views: a setter writes the kernel's arrays
        a = self.adaptive
        items = [
            Tunable("h_x0", "h_x0", "Eq. 15 rate of the payload force compensation", 0.0, 10.0, log=True,
                    zero_allowed=True, getter=slot_getter(p, H_X0), setter=slot_setter(p, H_X0)),
            Tunable("h_R0", "h_R0", "Eq. 15 rate of the payload moment compensation", 0.0, 10.0, log=True,
                    zero_allowed=True, getter=slot_getter(p, H_R0), setter=slot_setter(p, H_R0)),
            Tunable("h_xi", "h_xi", "Eq. 16 rate of the quadrotor force compensations", 0.0, 10.0, log=True,
                    zero_allowed=True, getter=slot_getter(p, H_XI), setter=slot_setter(p, H_XI)),
            Tunable("gamma_x_scale", "gamma_x scale", "multiplies the scenario's gamma_x (Eq. 11); axis ratios kept",
                    1e-3, 10.0, log=True, applies=a, getter=lambda: self._gamma_scale(GAMMA_X, self.gamma_x0),
                    setter=slot_setter(p3, GAMMA_X, scale=self.gamma_x0)),
            Tunable("gamma_R_scale", "gamma_R scale", "multiplies the scenario's gamma_R (Eq. 12); axis ratios kept",
                    1e-3, 10.0, log=True, applies=a, getter=lambda: self._gamma_scale(GAMMA_R, self.gamma_R0),
                    setter=slot_setter(p3, GAMMA_R, scale=self.gamma_R0)),
            Tunable("eta_m", "eta_m", "Eq. 9: the mass estimate's inverse rate, horizontal axes", 1e-5, 10.0,
                    log=True, applies=a, getter=slot_getter(p3, (ETA_M, 0)), setter=slot_setter(p3, (ETA_M, slice(0, 2)))),
            Tunable("eta_m_z", "eta_m (z)", "Eq. 9: the mass estimate's inverse rate, vertical axis", 1e-6, 10.0,
                    log=True, applies=a, getter=slot_getter(p3, (ETA_M, 2)), setter=slot_setter(p3, (ETA_M, 2))),
            Tunable("eta_J", "eta_J", "Eq. 10: the inertia estimate's inverse rate", 1e-4, 10.0, log=True, applies=a,
                    getter=slot_getter(p, ETA_J), setter=slot_setter(p, ETA_J)),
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
