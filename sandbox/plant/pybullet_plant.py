"""The PyBullet plant: n quadrotors carrying a rigid payload on rod cables.

Each cable is a light rigid rod joined by a point-to-point constraint at each end: one to the
payload's attachment point rho_i, one to the quadrotor's centre of mass (the design card's shape; a
rod is what Lee 2018's massless inextensible cable is in tension, and it reads negative tension when
pushed). The constraint solver is chosen by the scenario; Dantzig is the default because it keeps
the rods at their length to micrometres and is faster than PGS here (docs/plant.md has the numbers).

Time advances only through `step`. The quadrotor wrench and the disturbances set by `hold` are
applied again before every physics step, because PyBullet clears external forces after each one.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sandbox.plant.quiet import quiet_native_stdout

with quiet_native_stdout():  # importing pybullet prints its build time from C
    import pybullet as pb

from sandbox.conventions import E3, quat_xyzw_from_matrix
from sandbox.plant.urdf_params import QuadrotorParams
from sandbox.control import vec3 as v3
from sandbox.state import QuadCommand, StateLists, SystemState, state_layout

SOLVERS = {"dantzig": pb.CONSTRAINT_SOLVER_LCP_DANTZIG, "pgs": pb.CONSTRAINT_SOLVER_LCP_PGS}
ORIGIN = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class PlantSpec:
    payload_urdf: str
    payload_mass: float
    payload_inertia: np.ndarray  # (3,)
    quad_urdf: str
    quad: QuadrotorParams
    rho: np.ndarray  # (n, 3)
    cable_length: np.ndarray  # (n,)
    rod_mass: float
    physics_hz: int
    solver: str
    solver_iterations: int
    gravity: float


@dataclass(frozen=True)
class InitialState:
    x0: np.ndarray
    R0: np.ndarray
    q: np.ndarray  # (n, 3) cable directions
    R: np.ndarray  # (n, 3, 3) quadrotor attitudes
    tension: np.ndarray  # (n,) rest tensions that hold this state still


class PyBulletPlant:
    def __init__(self, spec: PlantSpec, initial: InitialState):
        self.spec = spec
        self.n = spec.rho.shape[0]
        self.dt = 1.0 / spec.physics_hz
        with quiet_native_stdout():
            self.client = pb.connect(pb.DIRECT)
            self.t = 0.0
            self._build(initial)

    # ----------------------------------------------------------------- construction
    def _build(self, init: InitialState) -> None:
        s, c = self.spec, self.client
        pb.resetSimulation(physicsClientId=c)  # also resets gravity and solver settings: set them after
        pb.setGravity(0, 0, -s.gravity, physicsClientId=c)
        pb.setPhysicsEngineParameter(fixedTimeStep=self.dt, numSubSteps=0, numSolverIterations=s.solver_iterations,
                                     constraintSolverType=SOLVERS[s.solver], deterministicOverlappingPairs=1,
                                     physicsClientId=c)
        flags = pb.URDF_USE_INERTIA_FROM_FILE
        self.payload = pb.loadURDF(s.payload_urdf, list(init.x0), list(quat_xyzw_from_matrix(init.R0)), flags=flags,
                                   physicsClientId=c)
        self.set_payload_mass(s.payload_mass, s.payload_inertia)
        attach = init.x0 + self.spec.rho @ init.R0.T  # C_i in the world
        quad_pos = attach - self.spec.cable_length[:, None] * init.q  # x_i = x0 + R0 rho_i - l_i q_i
        self.quads = [
            pb.loadURDF(s.quad_urdf, list(quad_pos[i]), list(quat_xyzw_from_matrix(init.R[i])), flags=flags,
                        physicsClientId=c)
            for i in range(self.n)
        ]
        self.rods, self.payload_joints, self.quad_joints = [], [], []
        for i in range(self.n):
            self._add_cable(i, attach[i], quad_pos[i], init.q[i])
        bodies = [self.payload, *self.quads, *self.rods]
        for b in bodies:
            # PyBullet damps every body by default (0.04): the paper's model has no damping.
            pb.changeDynamics(b, -1, linearDamping=0.0, angularDamping=0.0, physicsClientId=c)
            # No collisions inside the system (cables pass through each other and the box).
            pb.setCollisionFilterGroupMask(b, -1, 0, 0, physicsClientId=c)
        self.bodies = [self.payload, *self.quads]
        self.layout = state_layout(self.n)
        self._moment_max = self.spec.quad.moment_max.tolist()
        self._rho = self.spec.rho.tolist()
        self._length = self.spec.cable_length.tolist()
        self._hold_payload = (ORIGIN, ORIGIN)
        self._payload_disturbed = False
        self._prime_constraint_forces(init)

    def _prime_constraint_forces(self, init: InitialState) -> None:
        """PyBullet reports zero constraint force until its solver has run once, so the first logged
        tension would read 0. Take one physics step holding the rest-state wrench (gravity plus each
        cable's pull, which the rest state balances to machine precision), then put every body back
        exactly where it was with zero velocity. The cached constraint forces are those of rest."""
        g = self.spec.gravity
        poses = [pb.getBasePositionAndOrientation(b, physicsClientId=self.client) for b in (self.payload, *self.quads,
                                                                                            *self.rods)]
        weight = (self.spec.quad.mass + 0.5 * self.spec.rod_mass) * g  # the quad carries half its rod
        thrust = np.zeros(self.n)
        for i in range(self.n):
            # f b3 = m g e3 - T q: the b3 component of the weight minus the cable pull balances
            thrust[i] = float(np.linalg.norm(weight * E3 - init.tension[i] * init.q[i]))
        self.hold(QuadCommand(thrust=thrust.tolist(), moment=[ORIGIN] * self.n), init.R.tolist(), init.R0.tolist())
        self.step(1)
        for body, (pos, orn) in zip((self.payload, *self.quads, *self.rods), poses):
            pb.resetBasePositionAndOrientation(body, pos, orn, physicsClientId=self.client)
            pb.resetBaseVelocity(body, ORIGIN, ORIGIN, physicsClientId=self.client)
        self.t = 0.0

    def _add_cable(self, i: int, attach: np.ndarray, quad_pos: np.ndarray, q: np.ndarray) -> None:
        s, c = self.spec, self.client
        length = float(s.cable_length[i])
        # Rod frame: z from the quadrotor end (-l/2) to the payload end (+l/2), i.e. along q_i.
        z = q / np.linalg.norm(q)
        helper = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
        xa = np.cross(helper, z)
        xa /= np.linalg.norm(xa)
        rod_rot = np.column_stack([xa, np.cross(z, xa), z])
        rod = pb.createMultiBody(baseMass=s.rod_mass, basePosition=list(0.5 * (attach + quad_pos)),
                                 baseOrientation=list(quat_xyzw_from_matrix(rod_rot)), physicsClientId=c)
        # Without a collision shape the rod would get zero inertia; a uniform thin rod has m l^2 / 12
        # about transverse axes. The axial value is set equal: nothing applies torque about the axis,
        # and a tiny axial inertia only makes the solver stiff.
        i_rod = s.rod_mass * length**2 / 12.0
        pb.changeDynamics(rod, -1, mass=s.rod_mass, localInertiaDiagonal=[i_rod] * 3, physicsClientId=c)
        half = 0.5 * length
        j_payload = pb.createConstraint(self.payload, -1, rod, -1, pb.JOINT_POINT2POINT, ORIGIN,
                                        list(s.rho[i]), [0.0, 0.0, half], physicsClientId=c)
        j_quad = pb.createConstraint(rod, -1, self.quads[i], -1, pb.JOINT_POINT2POINT, ORIGIN,
                                     [0.0, 0.0, -half], ORIGIN, physicsClientId=c)
        for j in (j_payload, j_quad):
            # PyBullet caps a user constraint at 500 N by default; a cable has no such limit.
            pb.changeConstraint(j, maxForce=1e7, physicsClientId=c)
        self.rods.append(rod)
        self.payload_joints.append(j_payload)
        self.quad_joints.append(j_quad)

    def set_payload_mass(self, mass: float, inertia_diag: np.ndarray | None = None) -> None:
        """Change the plant's true payload (the web slider uses this). Inertia scales with mass unless given."""
        if inertia_diag is None:
            inertia_diag = np.asarray(self.payload_inertia) * (mass / self.payload_mass)
        self.payload_mass = float(mass)
        self.payload_inertia = np.asarray(inertia_diag, dtype=float)
        # Mass and inertia must be given together: inertia alone zeroes the mass (shared notes).
        pb.changeDynamics(self.payload, -1, mass=self.payload_mass, localInertiaDiagonal=list(self.payload_inertia),
                          physicsClientId=self.client)

    # ----------------------------------------------------------------- actuation
    def hold(self, command: QuadCommand, R, R0, payload_force=None, payload_moment=None, quad_force=None,
             quad_moment=None, wrench=None, cable_forces=None) -> None:
        """Set the wrench held until the next call. Thrust and moment are clipped to the actuator limits.

        R (n rotations) and R0 are row lists. Everything is applied in each body's own frame at its
        centre of mass, so the wrench does not depend on where the body moves within the control
        step; world-frame disturbance forces are rotated into the body with the attitude at the start
        of the step (zero-order hold). `wrench` and `cable_forces` are for plants without quadrotors."""
        quad = self.spec.quad
        f_lo, f_hi = quad.thrust_min, quad.thrust_max
        m_hi = self._moment_max
        self.thrust = [min(max(f, f_lo), f_hi) for f in command.thrust]
        self.moment = [tuple(min(max(m[k], -m_hi[k]), m_hi[k]) for k in range(3)) for m in command.moment]
        held = []
        for i, body in enumerate(self.quads):
            force = (0.0, 0.0, self.thrust[i])  # thrust along body z
            if quad_force is not None:
                force = v3.add(force, v3.mat_t_vec(R[i], quad_force[i]))  # + R_i^T Delta_xi
            moment = self.moment[i] if quad_moment is None else v3.add(self.moment[i], quad_moment[i])
            held.append((body, force, moment))
        self._hold_quads = held
        self._payload_disturbed = payload_force is not None or payload_moment is not None
        if self._payload_disturbed:
            f0 = v3.mat_t_vec(R0, payload_force) if payload_force is not None else ORIGIN
            self._hold_payload = (f0, payload_moment if payload_moment is not None else ORIGIN)

    def step(self, count: int) -> None:
        c = self.client
        apply_force, apply_torque, link = pb.applyExternalForce, pb.applyExternalTorque, pb.LINK_FRAME
        held = self._hold_quads
        for _ in range(count):
            for body, force, torque in held:
                apply_force(body, -1, force, ORIGIN, link, physicsClientId=c)
                apply_torque(body, -1, torque, link, physicsClientId=c)
            if self._payload_disturbed:
                apply_force(self.payload, -1, self._hold_payload[0], ORIGIN, link, physicsClientId=c)
                apply_torque(self.payload, -1, self._hold_payload[1], link, physicsClientId=c)
            pb.stepSimulation(physicsClientId=c)
        self.t += count * self.dt

    # ----------------------------------------------------------------- read-out
    def read_state(self) -> SystemState:
        """Every number PyBullet reports, plus the cable quantities derived from them, as one row in
        `state_layout` order. The arithmetic is on Python floats: each numpy call on a small array
        costs about a microsecond here, several times the cost of the whole float computation."""
        c, n = self.client, self.n
        poses, twists, rots = [], [], []
        for body in self.bodies:
            pos, orn = pb.getBasePositionAndOrientation(body, physicsClientId=c)
            lin, ang = pb.getBaseVelocity(body, physicsClientId=c)
            r = pb.getMatrixFromQuaternion(orn)  # row-major R, body -> world
            poses.append(pos)
            twists.append((lin, ang))
            rots.append((r[0:3], r[3:6], r[6:9]))
        forces = [pb.getConstraintState(j, physicsClientId=c) for j in self.payload_joints]
        # Body-frame angular velocity Omega = R^T omega_world (R_dot = R [Omega]x).
        Omegas = [v3.mat_t_vec(rot, tw[1]) for rot, tw in zip(rots, twists)]
        x0, R0 = poses[0], rots[0]
        v0, w0 = twists[0]
        row = [*x0, *v0, *R0[0], *R0[1], *R0[2], *Omegas[0]]
        for i in range(1, n + 1):
            row += poses[i]
        for i in range(1, n + 1):
            row += twists[i][0]
        for i in range(1, n + 1):
            row += (*rots[i][0], *rots[i][1], *rots[i][2])
        for i in range(1, n + 1):
            row += Omegas[i]
        qs, omegas, tensions, stretches, q_list, omega_list = [], [], [], [], [], []
        for i in range(n):
            rho_w = v3.mat_vec(R0, self._rho[i])
            d = v3.sub(v3.add(x0, rho_w), poses[i + 1])
            dist = v3.norm(d)
            q = v3.scale(1.0 / dist, d)
            rel_vel = v3.sub(v3.add(v0, v3.cross(w0, rho_w)), twists[i + 1][0])
            q_dot = v3.scale(1.0 / dist, v3.sub(rel_vel, v3.scale(v3.dot(q, rel_vel), q)))
            omega = v3.cross(q, q_dot)
            qs += q
            omegas += omega
            q_list.append(q)
            omega_list.append(omega)
            # getConstraintState gives the constraint force in world coordinates with the sign of the
            # force on the rod at C_i; a taut cable pulls the rod toward the payload, along +q_i, so
            # tension = F . q_i (checked against a static hang); a rod in compression reads negative.
            tensions.append(v3.dot(forces[i], q))
            stretches.append(dist - self._length[i])
        row += qs
        row += omegas
        row += tensions
        row += stretches
        lists = StateLists(x0=x0, v0=v0, R0=R0, Omega0=Omegas[0], x=poses[1:], v=[tw[0] for tw in twists[1:]],
                           R=rots[1:], Omega=Omegas[1:], q=q_list, omega=omega_list)
        return SystemState(t=self.t, flat=np.array(row), layout=self.layout, lists=lists)

    def close(self) -> None:
        if self.client is not None and pb.isConnected(self.client):
            pb.disconnect(self.client)
        self.client = None
