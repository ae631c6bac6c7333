"""The PyBullet plant: n quadrotors carrying a rigid payload on cables.

By default each cable is a light rigid rod joined by a point-to-point constraint at each end: one to
the payload's attachment point rho_i, one to the quadrotor's centre of mass (the design card's shape;
a rod is what Lee 2018's massless inextensible cable is in tension, and it reads negative tension
when pushed). `cable_model="slack"` gives cables that can go slack, and `max_tension` cables that
break (sandbox/plant/cables.py). The constraint solver is chosen by the scenario; Dantzig is the
default because it keeps the rods at their length to micrometres and is faster than PGS here
(docs/plant.md has the numbers).

Time advances only through `step`. The quadrotor wrench and the disturbances set by `hold` are
applied again before every physics step, because PyBullet clears external forces after each one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sandbox.plant.quiet import quiet_native_stdout

with quiet_native_stdout():  # importing pybullet prints its build time from C
    import pybullet as pb

from sandbox.conventions import E3, quat_xyzw_from_matrix
from sandbox.plant.cables import CableStatus, add_rod, add_slack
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
    cable_model: str = "rod"  # "rod" | "slack" (cables.model)
    # Breaking tension per cable, N: n floats (one value is used for all), or None: unbreakable.
    max_tension: tuple[float, ...] | float | None = None
    # cables.on_break, for the record: the runner acts on it (it reads the scenario's value).
    on_break: str = "continue"


@dataclass(frozen=True)
class InitialState:
    x0: np.ndarray
    R0: np.ndarray
    q: np.ndarray  # (n, 3) cable directions
    R: np.ndarray  # (n, 3, 3) quadrotor attitudes
    tension: np.ndarray  # (n,) rest tensions that hold this state still


def set_payload_mass(plant, mass: float, inertia_diag: np.ndarray | None = None) -> None:
    """Change a plant's true payload (the web slider uses this). Inertia scales with mass unless given.
    Used as a method by both plants; they keep `payload`, `client`, `payload_mass`, `payload_inertia`."""
    if inertia_diag is None:
        inertia_diag = np.asarray(plant.payload_inertia) * (mass / plant.payload_mass)
    plant.payload_mass = float(mass)
    plant.payload_inertia = np.asarray(inertia_diag, dtype=float)
    # Mass and inertia must be given together: inertia alone zeroes the mass (shared notes).
    pb.changeDynamics(plant.payload, -1, mass=plant.payload_mass, localInertiaDiagonal=list(plant.payload_inertia),
                      physicsClientId=plant.client)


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
        add_cable = add_slack if s.cable_model == "slack" else add_rod
        cables = [add_cable(c, s, i, self.payload, self.quads[i], attach[i], quad_pos[i], init.q[i])
                  for i in range(self.n)]
        self.rods = [body for body, _, _ in cables]  # the cable bodies (for the slack model: 2 links each)
        self.payload_joints = [j for _, j, _ in cables]
        bodies = [self.payload, *self.quads, *self.rods]
        for b in bodies:
            # PyBullet damps every body by default (0.04): the paper's model has no damping.
            pb.changeDynamics(b, -1, linearDamping=0.0, angularDamping=0.0, physicsClientId=c)
            # No collisions inside the system (cables pass through each other and the box).
            pb.setCollisionFilterGroupMask(b, -1, 0, 0, physicsClientId=c)
        self.bodies = [self.payload, *self.quads]
        # Live per-cable status (lists updated in place) and the break events; rods stay taut.
        self._status = CableStatus(c, s, self.rods, self.payload_joints, [j for _, _, j in cables], self.dt)
        self.cable_taut, self.cable_broken, self.events = self._status.taut, self._status.broken, self._status.events
        self._cables_active = False  # no bound switching or break checks in the priming step
        self.layout = state_layout(self.n)
        self._moment_max = self.spec.quad.moment_max.tolist()
        self._moment_min = [-m for m in self._moment_max]
        self._rho = self.spec.rho.tolist()
        self._length = self.spec.cable_length.tolist()
        # What read_state walks per quadrotor: its body, its cable's payload-side joint, rho_i, l_i.
        self._cables = list(zip(self.quads, self.payload_joints, self._rho, self._length))
        self._hold_payload = (ORIGIN, ORIGIN)
        self._payload_disturbed = False
        self._held = []
        self._prime_constraint_forces(init)
        self._cables_active = self._status.active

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
        self._status.reset_joints()
        self.t = 0.0

    set_payload_mass = set_payload_mass  # shared with the payload-only plant

    # ----------------------------------------------------------------- actuation
    def hold(self, command: QuadCommand, R, R0, payload_force=None, payload_moment=None, quad_force=None,
             quad_moment=None, wrench=None, cable_forces=None) -> None:
        """Set the wrench held until the next call. Thrust and moment are clipped to the actuator limits.

        R (n rotations) and R0 are row lists. Everything is applied in each body's own frame at its
        centre of mass, so the wrench does not depend on where the body moves within the control
        step; world-frame disturbance forces are rotated into the body with the attitude at the start
        of the step (zero-order hold). `wrench` and `cable_forces` are for plants without quadrotors.

        The arithmetic is written out (no generator expressions, no min/max or vec3 calls per
        element) in the same order of operations as the code it replaces, so the numbers are those of
        v3.add(force, v3.mat_t_vec(R_i, Delta_xi)) bit for bit."""
        quad = self.spec.quad
        f_lo, f_hi = quad.thrust_min, quad.thrust_max
        hx, hy, hz = self._moment_max
        lx, ly, lz = self._moment_min
        # Clipping as `min(max(x, lo), hi)`, written as the two comparisons those builtins make
        # (same result for every input, NaN included; each builtin call costs ~0.1-0.2 us here).
        thrusts = []
        for f in command.thrust:
            if f_lo > f:
                f = f_lo
            if f_hi < f:
                f = f_hi
            thrusts.append(f)
        moments = []
        for mx, my, mz in command.moment:
            if lx > mx:
                mx = lx
            if hx < mx:
                mx = hx
            if ly > my:
                my = ly
            if hy < my:
                my = hy
            if lz > mz:
                mz = lz
            if hz < mz:
                mz = hz
            moments.append((mx, my, mz))
        self.thrust, self.moment = thrusts, moments
        held = []
        for i, body in enumerate(self.quads):
            if quad_force is None:
                force = (0.0, 0.0, thrusts[i])  # thrust along body z
            else:  # + R_i^T Delta_xi
                (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = R[i]
                dx, dy, dz = quad_force[i]
                force = (0.0 + (r00 * dx + r10 * dy + r20 * dz), 0.0 + (r01 * dx + r11 * dy + r21 * dz),
                         thrusts[i] + (r02 * dx + r12 * dy + r22 * dz))
            moment = moments[i]
            if quad_moment is not None:
                mx, my, mz = moment
                ex, ey, ez = quad_moment[i]
                moment = (mx + ex, my + ey, mz + ez)
            held.append((body, force, moment))
        self._payload_disturbed = payload_force is not None or payload_moment is not None
        if self._payload_disturbed:
            f0 = v3.mat_t_vec(R0, payload_force) if payload_force is not None else ORIGIN
            self._hold_payload = (f0, payload_moment if payload_moment is not None else ORIGIN)
            held.append((self.payload, *self._hold_payload))  # after the quadrotors, as before
        self._held = held

    def step(self, count: int) -> None:
        """`count` physics steps. PyBullet clears external forces after each one, so the held wrench
        is applied again before every step: two calls per body, with positional arguments (passing
        physicsClientId by keyword costs ~0.2 us more per call here, docs/performance.md)."""
        if self._cables_active:
            return self._step_with_cables(count)
        c = self.client
        apply_force, apply_torque, simulate = pb.applyExternalForce, pb.applyExternalTorque, pb.stepSimulation
        link = pb.LINK_FRAME
        held = self._held
        for _ in range(count):
            for body, force, torque in held:
                apply_force(body, -1, force, ORIGIN, link, c)
                apply_torque(body, -1, torque, link, c)
            simulate(c)
        self.t += count * self.dt

    def _step_with_cables(self, count: int) -> None:
        """`step` for slack or breakable cables: the slack cables' length bounds are switched before
        each physics step, and the tensions checked against their limits after it (cables.py). A
        copy of `step`'s loop rather than hooks in it, so the default rod path pays no per-step test."""
        c, status, dt = self.client, self._status, self.dt
        apply_force, apply_torque, simulate = pb.applyExternalForce, pb.applyExternalTorque, pb.stepSimulation
        link = pb.LINK_FRAME
        held = self._held
        slack = status.slack_model
        for k in range(count):
            for body, force, torque in held:
                apply_force(body, -1, force, ORIGIN, link, c)
                apply_torque(body, -1, torque, link, c)
            if slack:
                status.before_step()
            simulate(c)
            status.after_step(self.t + (k + 1) * dt)
        self.t += count * self.dt

    # ----------------------------------------------------------------- read-out
    def read_state(self) -> SystemState:
        """Every number PyBullet reports, plus the cable quantities derived from them, as one row in
        `state_layout` order (a list: `SystemState` makes the numpy row only if asked).

        The arithmetic is on Python floats: each numpy call on a small array costs about a
        microsecond here, several times the cost of the whole float computation. It is written out
        in the same order of operations as the vec3 helpers it replaces (a Python call costs more
        than the arithmetic inside it), so the numbers are unchanged bit for bit."""
        c = self.client
        base_pose, base_velocity = pb.getBasePositionAndOrientation, pb.getBaseVelocity
        matrix, constraint_state = pb.getMatrixFromQuaternion, pb.getConstraintState
        x0, orn = base_pose(self.payload, c)
        v0, w0 = base_velocity(self.payload, c)
        r = matrix(orn)  # row-major R, body -> world
        a00, a01, a02, a10, a11, a12, a20, a21, a22 = r
        R0 = (r[0:3], r[3:6], r[6:9])
        wx, wy, wz = w0
        # Body-frame angular velocity Omega = R^T omega_world (R_dot = R [Omega]x).
        Omega0 = (a00 * wx + a10 * wy + a20 * wz, a01 * wx + a11 * wy + a21 * wz, a02 * wx + a12 * wy + a22 * wz)
        x0x, x0y, x0z = x0
        v0x, v0y, v0z = v0
        xs, vs, Rs, mats, Omegas, qs, omegas, tensions, stretches = [], [], [], [], [], [], [], [], []
        broken = self.cable_broken
        for i, (body, joint, (p0, p1, p2), length) in enumerate(self._cables):
            pos, orn = base_pose(body, c)
            lin, ang = base_velocity(body, c)
            m = matrix(orn)
            m00, m01, m02, m10, m11, m12, m20, m21, m22 = m
            ox, oy, oz = ang
            xs.append(pos)
            vs.append(lin)
            mats.append(m)
            Rs.append((m[0:3], m[3:6], m[6:9]))
            Omegas.append((m00 * ox + m10 * oy + m20 * oz, m01 * ox + m11 * oy + m21 * oz,
                           m02 * ox + m12 * oy + m22 * oz))
            # rho_w = R0 rho_i; d = x0 + rho_w - x_i, the quadrotor-to-attachment vector
            rwx = a00 * p0 + a01 * p1 + a02 * p2
            rwy = a10 * p0 + a11 * p1 + a12 * p2
            rwz = a20 * p0 + a21 * p1 + a22 * p2
            px, py, pz = pos
            dx = (x0x + rwx) - px
            dy = (x0y + rwy) - py
            dz = (x0z + rwz) - pz
            dist = math.sqrt(dx * dx + dy * dy + dz * dz)
            inv = 1.0 / dist
            qx, qy, qz = inv * dx, inv * dy, inv * dz
            # relative velocity of the attachment point: v0 + w0 x rho_w - v_i
            vx, vy, vz = lin
            ux = (v0x + (wy * rwz - wz * rwy)) - vx
            uy = (v0y + (wz * rwx - wx * rwz)) - vy
            uz = (v0z + (wx * rwy - wy * rwx)) - vz
            # q_dot = (rel_vel - (q . rel_vel) q) / dist; omega = q x q_dot
            s = qx * ux + qy * uy + qz * uz
            qdx, qdy, qdz = inv * (ux - s * qx), inv * (uy - s * qy), inv * (uz - s * qz)
            qs.append((qx, qy, qz))
            omegas.append((qy * qdz - qz * qdy, qz * qdx - qx * qdz, qx * qdy - qy * qdx))
            # getConstraintState gives the constraint force in world coordinates with the sign of the
            # force on the rod at C_i; a taut cable pulls the rod toward the payload, along +q_i, so
            # tension = F . q_i (checked against a static hang); a rod in compression reads negative.
            if broken[i]:  # its constraints are gone: it carries nothing
                tensions.append(0.0)
            else:
                f = constraint_state(joint, c)
                tensions.append(f[0] * qx + f[1] * qy + f[2] * qz)
            stretches.append(dist - length)
        row = [*x0, *v0, *r, *Omega0]
        for part in (xs, vs, mats, Omegas, qs, omegas):
            for values in part:
                row += values
        row += tensions
        row += stretches
        if self._status.slack_model:
            self._status.update_taut(stretches)
        lists = StateLists(x0=x0, v0=v0, R0=R0, Omega0=Omega0, x=xs, v=vs, R=Rs, Omega=Omegas, q=qs, omega=omegas)
        return SystemState(self.t, None, self.layout, lists, row=row)

    def close(self) -> None:
        if self.client is not None and pb.isConnected(self.client):
            pb.disconnect(self.client)
        self.client = None
