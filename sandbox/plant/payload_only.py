"""The payload alone, driven directly by the first level's wrench: F_d (world) and M_d (payload
body frame). It isolates the paper's first level from the cable and quadrotor loops (issue #3),
with the disturbances Eq. 1 puts on the payload: Delta_x0, Delta_R0, and each quadrotor's
disturbance component along its cable, Delta_xi^par = (q_i q_i^T) Delta_xi, with its moment
[rho_i]x R0^T Delta_xi^par.

So that every controller and the log work unchanged, the plant reports n virtual quadrotors that
ride rigidly with the payload at their rest configuration (cable directions fixed in the payload
frame, level attitude). The reported tension of cable i is -mu_id . q_i, the pull the allocation
asks for: there is no cable here, so it says what a cable would have to carry.
"""

from __future__ import annotations

import numpy as np

from sandbox.control import vec3 as v3
from sandbox.plant.pybullet_plant import ORIGIN, SOLVERS, InitialState, PlantSpec, set_payload_mass
from sandbox.plant.quiet import quiet_native_stdout
from sandbox.state import QuadCommand, StateLists, SystemState, state_layout

with quiet_native_stdout():
    import pybullet as pb

LEVEL = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))


class PayloadOnlyPlant:
    def __init__(self, spec: PlantSpec, initial: InitialState):
        self.spec = spec
        self.n = spec.rho.shape[0]
        self.dt = 1.0 / spec.physics_hz
        self.t = 0.0
        self.layout = state_layout(self.n)
        self._rho = spec.rho.tolist()
        self._length = spec.cable_length.tolist()
        self._q_body = (initial.q @ initial.R0).tolist()  # rows R0^T q_i: fixed in the payload frame
        with quiet_native_stdout():
            self.client = pb.connect(pb.DIRECT)
            pb.setGravity(0, 0, -spec.gravity, physicsClientId=self.client)
            pb.setPhysicsEngineParameter(fixedTimeStep=self.dt, numSubSteps=0,
                                         constraintSolverType=SOLVERS[spec.solver], physicsClientId=self.client)
            from sandbox.conventions import quat_xyzw_from_matrix

            self.payload = pb.loadURDF(spec.payload_urdf, list(initial.x0), list(quat_xyzw_from_matrix(initial.R0)),
                                       flags=pb.URDF_USE_INERTIA_FROM_FILE, physicsClientId=self.client)
        pb.changeDynamics(self.payload, -1, linearDamping=0.0, angularDamping=0.0, physicsClientId=self.client)
        self.set_payload_mass(spec.payload_mass, spec.payload_inertia)
        self.thrust = [0.0] * self.n
        self.moment = [ORIGIN] * self.n
        self._held = (ORIGIN, ORIGIN)
        self._tension = initial.tension.tolist()

    set_payload_mass = set_payload_mass

    def _cable_directions(self, R0) -> list:
        return [v3.mat_vec(R0, qb) for qb in self._q_body]

    def hold(self, command: QuadCommand, R, R0, payload_force=None, payload_moment=None, quad_force=None,
             quad_moment=None, wrench=None, cable_forces=None) -> None:
        """Apply F_d, M_d and the payload-side disturbances; the quadrotor command has no body to act on."""
        F_d, M_d = wrench
        force = v3.add(F_d, payload_force) if payload_force is not None else tuple(F_d)
        moment = v3.add(M_d, payload_moment) if payload_moment is not None else tuple(M_d)
        qs = self._cable_directions(R0)
        if quad_force is not None:
            for rho, q, dx in zip(self._rho, qs, quad_force):
                par = v3.scale(v3.dot(q, dx), q)  # Delta_xi^par (Eq. 1)
                force = v3.add(force, par)
                moment = v3.add(moment, v3.cross(rho, v3.mat_t_vec(R0, par)))
        self._held = (v3.mat_t_vec(R0, force), moment)  # both in the payload body frame
        self.thrust = list(command.thrust)
        self.moment = list(command.moment)
        if cable_forces is not None:
            self._tension = [-v3.dot(mu, q) for mu, q in zip(cable_forces, qs)]

    def step(self, count: int) -> None:
        c, force, torque = self.client, self._held[0], self._held[1]
        for _ in range(count):
            pb.applyExternalForce(self.payload, -1, force, ORIGIN, pb.LINK_FRAME, physicsClientId=c)
            pb.applyExternalTorque(self.payload, -1, torque, pb.LINK_FRAME, physicsClientId=c)
            pb.stepSimulation(physicsClientId=c)
        self.t += count * self.dt

    def read_state(self) -> SystemState:
        c, n = self.client, self.n
        x0, orn = pb.getBasePositionAndOrientation(self.payload, physicsClientId=c)
        v0, w0 = pb.getBaseVelocity(self.payload, physicsClientId=c)
        r = pb.getMatrixFromQuaternion(orn)
        R0 = (r[0:3], r[3:6], r[6:9])
        Omega0 = v3.mat_t_vec(R0, w0)
        qs = self._cable_directions(R0)
        xs, vs = [], []
        for rho, q, length in zip(self._rho, qs, self._length):
            rho_w = v3.mat_vec(R0, rho)
            xs.append(v3.sub(v3.add(x0, rho_w), v3.scale(length, q)))
            # rigid with the payload: v_i = v0 + w0 x (rho_w - l q)
            vs.append(v3.add(v0, v3.cross(w0, v3.sub(rho_w, v3.scale(length, q)))))
        row = [*x0, *v0, *r, *Omega0]
        for part in (xs, vs):
            for vec in part:
                row += vec
        for _ in range(n):
            row += (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0)
        for _ in range(n):
            row += Omega0  # rotating with the payload, expressed in a level frame: close enough for a stand-in
        for q in qs:
            row += q
        for _ in range(n):
            row += w0  # the virtual cables turn with the payload
        row += self._tension
        row += [0.0] * n
        lists = StateLists(x0=x0, v0=v0, R0=R0, Omega0=Omega0, x=xs, v=vs, R=[LEVEL] * n, Omega=[Omega0] * n,
                           q=qs, omega=[w0] * n)
        return SystemState(t=self.t, flat=np.array(row), layout=self.layout, lists=lists)

    def close(self) -> None:
        if self.client is not None and pb.isConnected(self.client):
            pb.disconnect(self.client)
        self.client = None
