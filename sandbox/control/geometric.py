"""The geometric controller of Lee 2018 as a pipeline of its four levels (paper, Sec. III):
{F_d, M_d} -> {mu_id} -> {u_i_par, u_i_perp} -> {f_i, M_i}.

It sees only the measured state, the reference, and its own model (`ControllerModel`): the
reference payload mass and inertia of the scenario's controller section, and the quadrotor and cable
data the URDF and the scenario declare. The plant's true payload is never passed in.
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import chain

import numpy as np

from sandbox.control.allocation import TensionAllocator
from sandbox.control.attitude import AttitudeControl
from sandbox.control.cable import CableDirectionControl
from sandbox.control.first_level import GeometricFirstLevel, PayloadReference
from sandbox.layout import Layout
from sandbox.state import QuadCommand, SystemState


@dataclass(frozen=True)
class ControllerModel:
    rho: np.ndarray  # (n, 3) attachment points, payload body frame
    cable_length: np.ndarray  # (n,)
    quad_mass: np.ndarray  # (n,)
    quad_inertia: np.ndarray  # (n, 3) diagonal
    gravity: float


def telemetry_layout(n: int) -> Layout:
    """What the controller logs every control step (docs/log-format.md)."""
    return Layout([
        ("F_d", (3,)), ("M_d", (3,)),  # payload wrench, world / payload body frame (Eqs. 14-15)
        ("e_x0", (3,)), ("e_v0", (3,)), ("e_R0", (3,)), ("e_Omega0", (3,)),  # Notation 1
        ("mu_d", (n, 3)),  # desired cable forces on the payload, world (Eq. 3)
        ("u", (n, 3)),  # quadrotor thrust vectors u_i, world
        ("e_q", (n, 3)), ("e_Ri", (n, 3)),  # cable direction and quadrotor attitude errors
        ("thrust_cmd", (n,)), ("moment_cmd", (n, 3)),  # before the plant's actuator limits
        ("m_bar", (3,)), ("J_bar", (3,)),  # estimates (Eqs. 8-11; fixed for the baseline)
        ("phi_x", (3,)), ("phi_R", (3,)),  # network outputs (Eq. 7; zero for the baseline)
        ("delta_x0_bar", (3,)), ("delta_R0_bar", (3,)), ("delta_xi_bar", (n, 3)),  # Eqs. 16-17
    ])


@dataclass
class ControlOutput:
    command: QuadCommand
    wrench: tuple  # (F_d world, M_d payload body): what a payload-only plant applies
    cable_forces: list  # mu_id, world
    telemetry: list[float]  # one row in telemetry_layout order


class GeometricController:
    first_level_class = GeometricFirstLevel
    name = "baseline"

    def __init__(self, cfg, model: ControllerModel, control_dt: float):
        self.cfg = cfg
        self.model = model
        self.n = model.rho.shape[0]
        self.dt = float(control_dt)
        self.telemetry_layout = telemetry_layout(self.n)
        self.first_level = self.first_level_class(cfg, model.rho, model.gravity)
        self.allocator = TensionAllocator(model.rho, np.deg2rad(cfg.allocation.cable_angle_deg))
        self.cable = CableDirectionControl(model.quad_mass, model.cable_length, model.rho, cfg.cable.kq,
                                           cfg.cable.kw, model.gravity)
        self.attitude = AttitudeControl(model.quad_inertia, cfg.attitude.kR, cfg.attitude.kOmega,
                                        np.deg2rad(cfg.attitude.yaw_deg), cfg.attitude.rate_feedforward, self.dt)

    def update(self, state: SystemState, ref: PayloadReference) -> ControlOutput:
        st = state.lists()
        fl = self.first_level.compute(st, ref, self.dt)  # Eqs. 8-9, 14-17
        mu_d = self.allocator.allocate(st.R0, fl.F_d, fl.M_d)  # Eq. 3 (+ internal force)
        a = self.cable.attachment_acceleration(st.R0, st.Omega0, ref.a, fl.Omega_dot_ref_body)  # Eq. 2
        us, e_qs, thrusts, moments, e_Rs = [], [], [], [], []
        for i in range(self.n):
            u, e_q = self.cable.thrust_vector(i, mu_d[i], st.q[i], st.omega[i], a[i])
            thrust, moment, e_R = self.attitude.control(i, u, st.R[i], st.Omega[i])
            us.append(u)
            e_qs.append(e_q)
            thrusts.append(thrust)
            moments.append(moment)
            e_Rs.append(e_R)
        fl1, ig = self.first_level, self.first_level.integral
        # One C-level chain instead of ~25 list extensions: this row is built every control step.
        row = list(chain(fl.F_d, fl.M_d, fl.e_x, fl.e_v, fl.e_R, fl.e_Omega, *mu_d, *us, *e_qs, *e_Rs, thrusts,
                         *moments, fl1.m_bar, fl1.J_bar, fl1.phi_x_values(), fl1.phi_R_values(), ig.delta_x0,
                         ig.delta_R0, *ig.delta_xi))
        return ControlOutput(QuadCommand(thrust=thrusts, moment=moments), (fl.F_d, fl.M_d), mu_d, row)
