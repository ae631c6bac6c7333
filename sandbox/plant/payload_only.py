"""The payload alone, driven directly by the first level's wrench: F_d (world) and M_d (payload
body frame). It isolates the paper's first level from the cable and quadrotor loops,
with the disturbances Eq. 1 puts on the payload (sandbox/plant/inputs.py, `payload_wrench`).

So that every controller and the log work unchanged, the plant reports n virtual quadrotors that
ride rigidly with the payload at their rest configuration (cable directions fixed in the payload
frame, level attitude). The reported tension of cable i is -mu_id . q_i, the pull the allocation
asks for: there is no cable here, so it says what a cable would have to carry.
"""

from __future__ import annotations

import numpy as np

from sandbox.plant.quiet import quiet_native_stdout
from sandbox.plant.common import PlantBasics, start_plant
from sandbox.plant.spec import InitialState, PlantSpec
from sandbox.core.state import StateView, state_layout, state_size

with quiet_native_stdout():
    import pybullet as pb

from sandbox.core.conventions import cross, quat_xyzw_from_matrix
from sandbox.plant.pybullet_plant import ORIGIN, SOLVERS, disconnect, set_payload_dynamics


class PayloadOnlyPlant(PlantBasics):
    drives = "payload"  # its wrench row 0 is the payload; there are no quadrotor bodies

    def __init__(self, spec: PlantSpec, initial: InitialState):
        start_plant(self, spec)
        n = self.n
        self._q_body = initial.q @ initial.R0  # rows R0^T q_i: fixed in the payload frame
        self.taut, self.broken = np.ones(n), np.zeros(n)
        self.events: list[dict] = []  # cables never break here
        self.rest_thrust = np.zeros(n)
        with quiet_native_stdout():
            self.client = pb.connect(pb.DIRECT)
            pb.setGravity(0, 0, -spec.gravity, physicsClientId=self.client)
            pb.setPhysicsEngineParameter(fixedTimeStep=self.dt, numSubSteps=0,
                                         constraintSolverType=SOLVERS[spec.solver], physicsClientId=self.client)
            self.payload = pb.loadURDF(spec.payload_urdf, list(initial.x0), list(quat_xyzw_from_matrix(initial.R0)),
                                       flags=pb.URDF_USE_INERTIA_FROM_FILE, physicsClientId=self.client)
        pb.changeDynamics(self.payload, -1, linearDamping=0.0, angularDamping=0.0, physicsClientId=self.client)
        self.payload_mass: float  # both set here, from the spec (given the inertia, it reads neither)
        self.payload_inertia: np.ndarray
        self.set_payload_mass(spec.payload_mass, spec.payload_inertia)
        self._held = (ORIGIN, ORIGIN)
        self._tension = np.asarray(initial.tension, dtype=float).copy()

    def set_payload_mass(self, mass: float, inertia_diag: np.ndarray | None = None) -> None:
        set_payload_dynamics(self, mass, inertia_diag)

    def apply(self, wrench: np.ndarray, cable_forces: np.ndarray | None = None) -> None:
        """Hold the payload's body-frame wrench (row 0 of `wrench`); `cable_forces` (mu_d, world)
        set the reported tensions."""
        row = wrench[0].tolist()
        self._held = (row[0:3], row[3:6])
        if cable_forces is not None:
            R0 = self.truth[6:15].reshape(3, 3)
            q = self._q_body @ R0.T
            self._tension = -np.sum(cable_forces * q, axis=1)

    def step(self, count: int) -> None:
        c, (force, torque) = self.client, self._held
        for _ in range(count):
            pb.applyExternalForce(self.payload, -1, force, ORIGIN, pb.LINK_FRAME, physicsClientId=c)
            pb.applyExternalTorque(self.payload, -1, torque, pb.LINK_FRAME, physicsClientId=c)
            pb.stepSimulation(physicsClientId=c)
        self.t += count * self.dt

    def read(self, out: np.ndarray | None = None) -> np.ndarray:
        c, n = self.client, self.n
        x0, orn = pb.getBasePositionAndOrientation(self.payload, physicsClientId=c)
        v0, w0 = pb.getBaseVelocity(self.payload, physicsClientId=c)
        R0 = np.array(pb.getMatrixFromQuaternion(orn)).reshape(3, 3)
        x0, v0, w0 = np.array(x0), np.array(v0), np.array(w0)
        q = self._q_body @ R0.T
        rho_w = self.spec.rho @ R0.T
        arm = rho_w - self.spec.cable_length[:, None] * q
        out = self.truth if out is None else out
        view = self.layout.view
        view(out, "x0")[:] = x0
        view(out, "v0")[:] = v0
        view(out, "R0")[:] = R0
        view(out, "Omega0")[:] = R0.T @ w0
        view(out, "x")[:] = x0 + arm
        view(out, "v")[:] = v0 + cross(np.broadcast_to(w0, arm.shape), arm)  # rigid with the payload
        view(out, "R")[:] = np.eye(3)
        view(out, "Omega")[:] = R0.T @ w0  # rotating with the payload, in a level frame: a stand-in
        view(out, "q")[:] = q
        view(out, "omega")[:] = w0  # the virtual cables turn with the payload
        view(out, "tension")[:] = self._tension
        view(out, "stretch")[:] = 0.0
        return out

    def read_state(self) -> StateView:
        return StateView(self.read().copy(), self.n)

    def close(self) -> None:
        disconnect(self)
