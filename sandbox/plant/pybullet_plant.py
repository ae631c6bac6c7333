"""The PyBullet plant: n quadrotors carrying a rigid payload on cables.

By default each cable is a light rigid rod joined by a point-to-point constraint at each end: one to
the payload's attachment point rho_i, one to the quadrotor's centre of mass (the design card's shape;
a rod is what Lee 2018's massless inextensible cable is in tension, and it reads negative tension
when pushed). `cable_model="slack"` gives cables that can go slack, and `max_tension` cables that
break (sandbox/plant/cables.py). The constraint solver is chosen by the scenario; Dantzig is the
default because it keeps the rods at their length to micrometres and is faster than PGS here
(docs/reference/plant.md has the numbers).

The plant is the truth stage of the loop (sandbox/core/protocols.py): `read` fills the state row, `apply`
takes the body-frame wrenches to hold, `step` advances. Time advances only through `step`. The held
wrench is applied again before every physics step, because PyBullet clears external forces after
each one. The logged tension is the constraint force PyBullet reports after a step: the force of
the physics step just taken, so it describes the interval [t - dt, t] (the analytic plant reports
the instantaneous tension at t; docs/reference/analytic-plant.md compares the two).
"""

from __future__ import annotations

import numpy as np

from sandbox.plant.quiet import quiet_native_stdout

with quiet_native_stdout():  # importing pybullet prints its build time from C
    import pybullet as pb

from sandbox.core.conventions import E3, quat_xyzw_from_matrix
from sandbox.plant.cables import CableStatus, add_rod, add_slack
from sandbox.plant.readout import BODY_FIELDS, fill_state
from sandbox.plant.common import PlantBasics, scaled_inertia, start_plant
from sandbox.plant.spec import InitialState, PlantSpec
from sandbox.core.state import StateView, state_size

SOLVERS = {"dantzig": pb.CONSTRAINT_SOLVER_LCP_DANTZIG, "pgs": pb.CONSTRAINT_SOLVER_LCP_PGS}
ORIGIN = (0.0, 0.0, 0.0)


def set_payload_dynamics(plant, mass: float, inertia_diag) -> None:
    """The payload body's mass and inertia in PyBullet (the PyBullet and the payload-only plants).
    Mass and inertia go together: changeDynamics with localInertiaDiagonal and no mass sets the mass to 0."""
    inertia = scaled_inertia(plant, mass, inertia_diag)
    plant.payload_mass, plant.payload_inertia = float(mass), inertia
    pb.changeDynamics(plant.payload, -1, mass=plant.payload_mass, localInertiaDiagonal=list(inertia),
                      physicsClientId=plant.client)


def disconnect(plant) -> None:
    """End the plant's PyBullet client (once; later calls do nothing)."""
    if plant.client is not None and pb.isConnected(plant.client):
        pb.disconnect(plant.client)
    plant.client = None


class PyBulletPlant(PlantBasics):
    drives = "quadrotors"  # what its wrench rows act on: row 0 the payload, rows 1..n the quadrotors

    def __init__(self, spec: PlantSpec, initial: InitialState):
        start_plant(self, spec)
        with quiet_native_stdout():
            self.client = pb.connect(pb.DIRECT)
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
        self.payload_mass: float  # both set here, from the spec (given the inertia, it reads neither)
        self.payload_inertia: np.ndarray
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
        for b in (self.payload, *self.quads, *self.rods):
            # PyBullet damps every body by default (0.04): the paper's model has no damping.
            pb.changeDynamics(b, -1, linearDamping=0.0, angularDamping=0.0, physicsClientId=c)
            # No collisions inside the system (cables pass through each other and the box).
            pb.setCollisionFilterGroupMask(b, -1, 0, 0, physicsClientId=c)
        self.bodies = [self.payload, *self.quads]  # the wrench rows' order
        # Live per-cable status (arrays updated in place) and the break events; rods stay taut.
        self._status = CableStatus(c, s, self.rods, self.payload_joints, [j for _, _, j in cables], self.dt)
        self.taut, self.broken, self.events = self._status.taut, self._status.broken, self._status.events
        self._cables_active = False  # no bound switching or break checks in the priming step
        self._rho = np.ascontiguousarray(self.spec.rho, dtype=float)
        self._length = np.ascontiguousarray(self.spec.cable_length, dtype=float)
        self._raw = np.zeros(BODY_FIELDS * (self.n + 1) + 3 * self.n)
        self._held: list = []
        self._table: list[list] | None = None
        self.rest_thrust = self._rest_thrust(init)
        self._prime_constraint_forces(init)
        self._cables_active = self._status.active

    def _rest_thrust(self, init: InitialState) -> np.ndarray:
        """f_i with f b3 = m g e3 - T q: the thrust that holds the rest state (the quad carries half its rod)."""
        weight = (self.spec.quad.mass + 0.5 * self.spec.rod_mass) * self.spec.gravity
        return np.array([float(np.linalg.norm(weight * E3 - init.tension[i] * init.q[i])) for i in range(self.n)])

    def _prime_constraint_forces(self, init: InitialState) -> None:
        """PyBullet reports zero constraint force until its solver has run once, so the first logged
        tension would read 0. Take one physics step holding the rest-state wrench (gravity plus each
        cable's pull, which the rest state balances to machine precision), then put every body back
        exactly where it was with zero velocity. The cached constraint forces are those of rest."""
        poses = [pb.getBasePositionAndOrientation(b, physicsClientId=self.client) for b in (self.payload, *self.quads,
                                                                                            *self.rods)]
        self.hold(self.rest_thrust, np.zeros((self.n, 3)))
        self.step(1)
        for body, (pos, orn) in zip((self.payload, *self.quads, *self.rods), poses):
            pb.resetBasePositionAndOrientation(body, pos, orn, physicsClientId=self.client)
            pb.resetBaseVelocity(body, ORIGIN, ORIGIN, physicsClientId=self.client)
        self._status.reset_joints()
        self.t = 0.0

    def set_payload_mass(self, mass: float, inertia_diag: np.ndarray | None = None) -> None:
        """Change the true payload (a live control or a scenario event). Inertia scales with mass unless given."""
        set_payload_dynamics(self, mass, inertia_diag)

    # ----------------------------------------------------------------- actuation
    def apply(self, wrench: np.ndarray, cable_forces: np.ndarray | None = None) -> None:
        """Hold body-frame wrenches until the next call: `wrench` (n + 1, 6) = [force, moment] per body,
        the payload first, each applied at its centre of mass in its own frame (so the wrench does not
        depend on where the body moves within the control step). A (S, n + 1, 6) table gives one such
        wrench per physics step of the next `step` call (motor dynamics); the last row is held after.
        `cable_forces` is the payload-only plant's input; here the cables are simulated (ignored)."""
        if wrench.ndim == 3:
            self._table = [[(body, row[0:3], row[3:6]) for body, row in zip(self.bodies, rows)]
                           for rows in wrench.tolist()]
            self._held = self._table[-1]
            return
        self._table = None
        rows = wrench.tolist()
        self._held = [(body, row[0:3], row[3:6]) for body, row in zip(self.bodies, rows)]

    def hold(self, thrust, moment) -> None:
        """Open loop: hold a thrust (n,) along each body z and a body moment (n, 3), nothing on the
        payload (tests and the open-loop cross-check use this; the runner calls `apply`)."""
        wrench = np.zeros((self.n + 1, 6))
        wrench[1:, 2] = thrust
        wrench[1:, 3:] = moment
        self.apply(wrench)

    def step(self, count: int) -> None:
        """`count` physics steps. PyBullet clears external forces after each one, so the held wrench
        is applied again before every step: two calls per body, with positional arguments (passing
        physicsClientId by keyword costs ~0.2 us more per call here, docs/results/performance.md)."""
        if self._cables_active or self._table is not None:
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
        """`step` for slack or breakable cables, or a wrench that changes per physics step: the slack
        cables' length bounds are switched before each physics step, and the tensions checked against
        their limits after it (cables.py). A copy of `step`'s loop rather than hooks in it, so the
        default rod path with a held wrench pays no per-step test."""
        c, status, dt = self.client, self._status, self.dt
        apply_force, apply_torque, simulate = pb.applyExternalForce, pb.applyExternalTorque, pb.stepSimulation
        link = pb.LINK_FRAME
        table, held = self._table, self._held
        last = len(table) - 1 if table is not None else 0
        slack, active = status.slack_model, self._cables_active
        for k in range(count):
            for body, force, torque in (held if table is None else table[min(k, last)]):
                apply_force(body, -1, force, ORIGIN, link, c)
                apply_torque(body, -1, torque, link, c)
            if slack and active:
                status.before_step()
            simulate(c)
            if active:
                status.after_step(self.t + (k + 1) * dt)
        self.t += count * self.dt

    # ----------------------------------------------------------------- read-out
    def read(self, out: np.ndarray | None = None) -> np.ndarray:
        """The true state row (sandbox.core.state.state_layout) into `out` (default: the plant's own row).

        Only the PyBullet calls and one list-to-array copy run in Python; the arithmetic is compiled
        (sandbox/plant/readout.py)."""
        raw = self.read_raw()
        out = self.truth if out is None else out
        fill_state(raw, self._rho, self._length, self.broken, out)
        if self._status.slack_model:
            self._status.update_taut(out[18 + 25 * self.n:])
        return out

    def read_raw(self) -> np.ndarray:
        """What PyBullet reports, as one flat array (the plant's own buffer, refilled each call): per
        body, payload first, BODY_FIELDS numbers (position, quaternion x y z w, linear and angular
        velocity, world frame), then each cable's payload-end constraint force (readout.fill_state
        turns it into the state row)."""
        c = self.client
        base_pose, base_velocity, constraint_state = pb.getBasePositionAndOrientation, pb.getBaseVelocity, \
            pb.getConstraintState
        values: list = []
        for body in self.bodies:
            pos, orn = base_pose(body, c)
            lin, ang = base_velocity(body, c)
            values += pos
            values += orn
            values += lin
            values += ang
        broken = self.broken
        for i, joint in enumerate(self.payload_joints):
            values += constraint_state(joint, c) if broken[i] == 0.0 else ORIGIN  # a removed constraint has no state
        self._raw[:] = values
        return self._raw

    def read_state(self) -> StateView:
        """A copy of the true state with named views (x0, R, q, tension, ...), for scripts and tests."""
        return StateView(self.read().copy(), self.n)

    def close(self) -> None:
        disconnect(self)
