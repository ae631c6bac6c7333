"""The analytic plant: Lee 2018's equations of motion, integrated by a fixed-step Runge-Kutta method.

n quadrotors carry a rigid payload on massless, inextensible cables: the paper's Eq. 1 without
the phi terms. The state is the payload (x0, v0, R0, Omega0), each cable direction and angular
velocity (q_i, omega_i with omega_i . q_i = 0) and each quadrotor's attitude (R_i, Omega_i); the
quadrotor positions follow from the constraint x_i = x0 + R0 rho_i - l_i q_i, so the cables can
neither stretch nor go slack. It has the PyBullet plant's interface (hold, step, read_state,
set_payload_mass; sandbox/core/protocols.py), so every scenario, controller and the web app run on it unchanged, and
`sandbox crosscheck` can compare the two plants on the same wrenches.

The equations of motion, and their derivation from Newton's laws, are in `lee_dynamics`.

The PyBullet cables are rods of mass m_r, so that the two plants can be compared, half of each
rod is lumped into its quadrotor and half into the payload as a point mass at rho_i (exact for
the translation of the rod's ends; the rod's own m_r l^2 / 12 about its middle is neglected). The
payload is then a composite body whose centre of mass sits c from the payload's; x0 is reported
at the payload's own centre of mass, as the PyBullet plant does.
"""

from __future__ import annotations

import numpy as np

from sandbox.core.conventions import E3, cross
from sandbox.plant.integrators import INTEGRATORS
from sandbox.plant.lee_dynamics import Inputs, Model, dynamics
from sandbox.plant.common import PlantBasics, scaled_inertia, start_plant
from sandbox.plant.spec import InitialState, PlantSpec
from sandbox.core.state import StateView, state_layout, state_size


class AnalyticPlant(PlantBasics):
    drives = "quadrotors"  # its wrench rows: row 0 the payload, rows 1..n the quadrotors

    def __init__(self, spec: PlantSpec, initial: InitialState, integrator: str = "rk4"):
        start_plant(self, spec)
        n = self.n
        # Taut, unbreakable cables (the scenario loader refuses slack or breaking cables here).
        self.taut, self.broken = np.ones(n), np.zeros(n)
        self.events: list[dict] = []
        self._step = INTEGRATORS[integrator]
        self.g = spec.gravity
        self.length = np.asarray(spec.cable_length, dtype=float)
        self._point_mass = 0.5 * spec.rod_mass  # the payload-side half of each rod
        self.quad_mass = np.full(n, spec.quad.mass + 0.5 * spec.rod_mass)  # each quadrotor carries half its rod
        self.quad_inertia = np.tile(np.asarray(spec.quad.inertia_diag, dtype=float), (n, 1))
        self._f_lo, self._f_hi = spec.quad.thrust_min, spec.quad.thrust_max
        self._m_hi = np.asarray(spec.quad.moment_max, dtype=float)
        # Flat state y in lee_dynamics' layout: the n + 1 attitudes (payload first) and body rates
        # are stacked, so that the projection after each step is one numpy call for all bodies.
        sizes = [("xc", 3), ("vc", 3), ("q", 3 * n), ("omega", 3 * n), ("R", 9 * (n + 1)), ("Omega", 3 * (n + 1))]
        self._slices, start = {}, 0
        for name, size in sizes:
            self._slices[name] = slice(start, start + size)
            start += size
        self._set_composite(spec.payload_mass, np.asarray(spec.payload_inertia, dtype=float))
        y = np.zeros(start)
        R0 = np.asarray(initial.R0, dtype=float)
        y[self._slices["xc"]] = initial.x0 + R0 @ self._c
        y[self._slices["q"]] = np.asarray(initial.q, dtype=float).ravel()
        y[self._slices["R"]] = np.concatenate([R0[None], np.asarray(initial.R, dtype=float)]).ravel()
        self.y = y
        # Held inputs, in body frames: quadrotor force (thrust + disturbance) and moment, payload
        # force (at its own centre of mass) and moment about the composite centre of mass.
        self._quad_force_b = np.zeros((n, 3))
        self._quad_force_b[:, 2] = self._rest_thrust(initial)
        self._quad_moment_b = np.zeros((n, 3))
        self._payload_force_b = np.zeros(3)
        self._payload_moment_in = np.zeros(3)
        self._hold_payload_moment()  # and the Inputs the dynamics read
        self._table: np.ndarray | None = None
        self.rest_thrust = self._quad_force_b[:, 2].copy()

    # ----------------------------------------------------------------- the payload as a composite body
    def _set_composite(self, mass: float, inertia_diag: np.ndarray) -> None:
        """Payload plus the payload-side half of every rod, as point masses at rho_i."""
        rho = np.asarray(self.spec.rho, dtype=float)
        point = self._point_mass
        total = mass + point * self.n
        c = point * rho.sum(axis=0) / total  # composite centre of mass, payload frame
        r = rho - c
        eye = np.eye(3)
        J = np.diag(inertia_diag) + mass * (c @ c * eye - np.outer(c, c))  # parallel axis theorem
        J = J + point * ((r * r).sum() * eye - r.T @ r)
        self.payload_mass, self.payload_inertia = float(mass), np.asarray(inertia_diag, dtype=float)
        self._M, self._J, self._c, self._rho_c = total, J, c, r
        bodies = np.zeros((6, 6))  # diag(M I, J): the bodies' part of the 6x6 system
        bodies[:3, :3] = total * eye
        bodies[3:, 3:] = J
        self._model = Model(n=self.n, g=self.g, mass=self.quad_mass.tolist(), length=self.length.tolist(),
                            rho=r.tolist(), quad_inertia=self.quad_inertia.tolist(), bodies=bodies.tolist(),
                            J=J.tolist(), gravity=tuple((-total * self.g * E3).tolist()))

    def set_payload_mass(self, mass: float, inertia_diag: np.ndarray | None = None) -> None:
        """Change the true payload (the web slider); inertia scales with mass unless given. The
        payload body keeps its pose and velocity; only the composite centre of mass moves."""
        inertia = scaled_inertia(self, mass, inertia_diag)
        x0, v0 = self._payload_point_state()
        self._set_composite(mass, inertia)
        R0, Omega0 = self._R()[0], self._Omega()[0]
        self.y[self._slices["xc"]] = x0 + R0 @ self._c
        self.y[self._slices["vc"]] = v0 + R0 @ cross(Omega0, self._c)
        self._hold_payload_moment()

    def _R(self, y=None) -> np.ndarray:
        return (self.y if y is None else y)[self._slices["R"]].reshape(self.n + 1, 3, 3)

    def _Omega(self, y=None) -> np.ndarray:
        return (self.y if y is None else y)[self._slices["Omega"]].reshape(self.n + 1, 3)

    def _payload_point_state(self):
        R0, Omega0 = self._R()[0], self._Omega()[0]
        return (self.y[self._slices["xc"]] - R0 @ self._c,
                self.y[self._slices["vc"]] - R0 @ cross(Omega0, self._c))

    def _rest_thrust(self, init: InitialState) -> np.ndarray:
        """The thrust that holds the rest state (as the PyBullet plant's priming step uses)."""
        weight = self.quad_mass[:, None] * self.g * E3
        return np.linalg.norm(weight - init.tension[:, None] * np.asarray(init.q), axis=1)

    # ----------------------------------------------------------------- dynamics
    def _derivative(self, y: np.ndarray) -> np.ndarray:
        return np.array(dynamics(y.tolist(), self._model, self._inputs)[0])

    def _project(self, y: np.ndarray) -> None:
        """Back onto the manifold after a step: unit q_i, omega_i normal to q_i, orthonormal R. One
        Newton-Schulz step R (3 I - R^T R) / 2 suffices: the drift per step is at round-off level."""
        n, sl = self.n, self._slices
        q = y[sl["q"]].reshape(n, 3)
        q /= np.sqrt((q * q).sum(1))[:, None]
        omega = y[sl["omega"]].reshape(n, 3)
        omega -= (omega * q).sum(1)[:, None] * q
        R = self._R(y)
        R[:] = R @ (1.5 * np.eye(3) - 0.5 * (R.transpose(0, 2, 1) @ R))

    # ----------------------------------------------------------------- the plant interface
    def apply(self, wrench: np.ndarray, cable_forces: np.ndarray | None = None) -> None:
        """Hold body-frame wrenches (n + 1, 6) = [force, moment] per body, the payload first, as the
        PyBullet plant does: the payload force acts at its own centre of mass. A (S, n + 1, 6) table
        gives one wrench per physics step of the next `step` call (the last row is held after).
        `cable_forces` is the payload-only plant's input; here the cables are simulated (ignored)."""
        if wrench.ndim == 3:
            self._table = np.array(wrench)
            wrench = self._table[0]
        else:
            self._table = None
        self._set_inputs(wrench)

    def _set_inputs(self, wrench: np.ndarray) -> None:
        self._quad_force_b = np.array(wrench[1:, :3])
        self._quad_moment_b = np.array(wrench[1:, 3:])
        self._payload_force_b = np.array(wrench[0, :3])
        self._payload_moment_in = np.array(wrench[0, 3:])
        self._hold_payload_moment()

    def hold(self, thrust, moment) -> None:
        """Open loop: a thrust (n,) along each body z and a body moment (n, 3), nothing on the payload."""
        wrench = np.zeros((self.n + 1, 6))
        wrench[1:, 2] = thrust
        wrench[1:, 3:] = moment
        self.apply(wrench)

    def _hold_payload_moment(self) -> None:
        """The payload force acts at the payload's own centre of mass, -c from the composite's."""
        self._payload_moment_b = self._payload_moment_in + cross(-self._c, self._payload_force_b)
        self._inputs = Inputs(quad_force=self._quad_force_b.tolist(), quad_moment=np.asarray(self._quad_moment_b).tolist(),
                              payload_force=tuple(self._payload_force_b.tolist()),
                              payload_moment=tuple(self._payload_moment_b.tolist()))

    def step(self, count: int) -> None:
        table = self._table
        for k in range(count):
            if table is not None and 0 < k < len(table):  # row 0 was applied by `apply`
                self._set_inputs(table[k])
            self.y = self._step(self._derivative, self.y, self.dt)
            self._project(self.y)
        self.t += count * self.dt

    def read(self, out: np.ndarray | None = None) -> np.ndarray:
        y, n, sl = self.y, self.n, self._slices
        q, omega = y[sl["q"]].reshape(n, 3), y[sl["omega"]].reshape(n, 3)
        R_all, Omega_all = self._R(), self._Omega()
        R0, Omega0 = R_all[0], Omega_all[0]
        x0, v0 = self._payload_point_state()
        rho_w = self._rho_c @ R0.T
        x = y[sl["xc"]] + rho_w - self.length[:, None] * q  # x_i = x0 + R0 rho_i - l_i q_i
        v = y[sl["vc"]] + cross(R0 @ Omega0, rho_w) - self.length[:, None] * cross(omega, q)
        _, tension, a = dynamics(y.tolist(), self._model, self._inputs)  # with the held inputs, as PyBullet's last solve
        # Report the pull where the cable meets the payload, as the PyBullet plant measures it: the
        # lumped half rod at C_i takes m_p (q_i . a_i) of T_i.
        tension = np.array(tension) + self._point_mass * (q * np.array(a)).sum(1)
        out = self.truth if out is None else out
        out[:] = np.concatenate([x0, v0, R0.ravel(), Omega0, x.ravel(), v.ravel(), R_all[1:].ravel(),
                                 Omega_all[1:].ravel(), q.ravel(), omega.ravel(), tension, np.zeros(n)])
        return out

    def read_state(self) -> StateView:
        return StateView(self.read().copy(), self.n)

    def close(self) -> None:
        pass
