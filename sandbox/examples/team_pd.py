"""An example controller of your own (docs/guides/your-controller.md walks through it).

Each quadrotor flies to where its cable holds the payload at the reference: the point
x_i* = x0_ref + R0_ref rho_i - l_i q_i0 (q_i0: its cable direction at the first step), with a PD
law on its own position, the static share of the payload's weight along its cable as feed-forward,
and Lee's geometric attitude control (2010) for its thrust direction. No allocation, no cable
level: it is a decentralised baseline in 80 lines, good for hover and slow set-points, and the
shape every controller here has (settings, model, telemetry, tunables, update).
"""

from __future__ import annotations

from typing import Annotated

import msgspec
import numpy as np

from sandbox.core.conventions import E3, vee
from sandbox.core.layout import Layout
from sandbox.core.state import Command, state_views
from sandbox.core.tunables import Tunable, TunableSet, slot_getter, slot_setter


class TeamPDSettings(msgspec.Struct, forbid_unknown_fields=True, kw_only=True, frozen=True):
    """The scenario's `controller.settings` for this controller (validated with msgspec)."""

    payload_mass_kg: Annotated[float, msgspec.Meta(gt=0)] = 1.0  # the controller's own model
    kp: Annotated[float, msgspec.Meta(gt=0)] = 8.0  # position gain, 1/s^2 (times the carried mass)
    kd: Annotated[float, msgspec.Meta(gt=0)] = 5.0  # velocity gain, 1/s
    kR: Annotated[float, msgspec.Meta(gt=0)] = 8.0  # attitude gain, N m / rad (Lee 2010)
    kOmega: Annotated[float, msgspec.Meta(gt=0)] = 1.0  # body-rate gain, N m s / rad


class TeamPDController:
    """Settings: TeamPDSettings. Model: the ControllerModel the sandbox builds (rho, cable lengths,
    quadrotor masses and inertias, gravity, thrust and moment limits). Never sees the plant."""

    Settings = TeamPDSettings  # the registry validates `controller.settings` against this

    def __init__(self, settings: TeamPDSettings, model, control_dt: float):
        self.name = "team_pd"
        self.model, self.n = model, len(model.quad_mass)
        self.gains = {k: float(getattr(settings, k)) for k in ("kp", "kd", "kR", "kOmega")}
        self.payload_mass = settings.payload_mass_kg
        n = self.n
        self.telemetry_layout = Layout([("thrust_cmd", (n,)), ("moment_cmd", (n, 3)), ("e_x", (n, 3))])
        self.telemetry = np.zeros(self.telemetry_layout.size)
        self.command = Command.from_telemetry(self.telemetry, self.telemetry_layout)
        self.e_x = self.telemetry_layout.view(self.telemetry, "e_x")
        self.tunables = TunableSet([
            Tunable("kp", "kp", "position gain of every quadrotor (1/s^2)", 0.5, 50.0, unit="1/s^2",
                    getter=slot_getter(self.gains, "kp"), setter=slot_setter(self.gains, "kp")),
            Tunable("kd", "kd", "velocity gain of every quadrotor (1/s)", 0.5, 30.0, unit="1/s",
                    getter=slot_getter(self.gains, "kd"), setter=slot_setter(self.gains, "kd"))])
        self.reset()

    def reset(self) -> None:
        self.q0: np.ndarray | None = None  # the cable directions to hold, read at the first step

    def update(self, t: float, state: np.ndarray, ref: np.ndarray) -> Command:
        m, g, k = self.model.quad_mass[:, None], self.model.gravity, self.gains
        x0, v0, R0, Omega0, x, v, R, Omega, q, omega = state_views(state, self.n)
        x0_ref, v0_ref, a0_ref, R0_ref = ref[0:3], ref[3:6], ref[6:9], ref[9:18].reshape(3, 3)
        if self.q0 is None:
            self.q0 = q.copy()
        # Where each quadrotor holds its cable at the reference, and its PD error.
        target = x0_ref + (R0_ref @ self.model.rho.T).T - self.model.cable_length[:, None] * self.q0
        self.e_x[:] = x - target
        share = self.payload_mass * g / self.n / np.maximum(-self.q0[:, 2], 0.2)  # static tension, N
        carried = m + self.payload_mass / self.n
        u = m * (g * E3 + a0_ref) - share[:, None] * self.q0 - carried * (k["kp"] * self.e_x + k["kd"] * (v - v0_ref))
        # Lee 2010 per quadrotor: b3 along u, b1 toward e1, thrust the projection of u on b3.
        b3 = u / np.linalg.norm(u, axis=1, keepdims=True)
        b2 = np.cross(b3, [1.0, 0.0, 0.0])
        b2 /= np.linalg.norm(b2, axis=1, keepdims=True)
        Rd = np.stack([np.cross(b2, b3), b2, b3], axis=-1)
        RdT_R = np.swapaxes(Rd, 1, 2) @ R
        e_R = 0.5 * vee(RdT_R - np.swapaxes(RdT_R, 1, 2))
        J = self.model.quad_inertia
        moment = -k["kR"] * e_R - k["kOmega"] * Omega + np.cross(Omega, J * Omega)
        thrust = np.einsum("ij,ij->i", u, R[:, :, 2])
        self.command.thrust[:] = np.clip(thrust, self.model.thrust_min, self.model.thrust_max)
        limit = np.asarray(self.model.moment_max)
        scale = np.minimum(1.0, np.min(limit / np.maximum(np.abs(moment), 1e-12), axis=1))
        self.command.moment[:] = moment * scale[:, None]  # scaled as a vector: its direction kept
        return self.command
