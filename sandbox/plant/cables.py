"""The cables of the PyBullet plant: how each is built, and what the slack and breaking models do
between physics steps (docs/reference/plant.md, "Slack and breaking cables").

`rod`: one light rigid rod with a point-to-point constraint at each end (taut or in compression).
`slack`: two light links, half the rod mass each, on a prismatic joint along the cable. The joint
position s is the distance from rho_i to the quadrotor centre minus l_i: the cable may get shorter
(s < 0, slack) but not longer (s <= 0). At full length the pair is the rod: the same mass, centre of
mass and transverse inertia m l^2 / 12.

The one-sided bound s <= 0 is not a Bullet joint limit: in pybullet 3.2.7 a prismatic limit (set
with changeDynamics or from a URDF) held one cable, but with two or three cables on one payload the
joints ran past it by millimetres to centimetres, with either solver and any iteration count
(docs/reference/plant.md). The joint's velocity motor, which the solver meets exactly together with the
point-to-point constraints, is the bound instead: `CableStatus.before_step` switches it on (target
velocity -s/dt: full length at the end of the step) when the cable would pass full length within
the step, and off once holding the length would need a push, so a taut cable pulls and never pushes.

Frame of every cable body: z along q_i (from the quadrotor end to the payload end).
"""

from __future__ import annotations

import numpy as np

from sandbox.core.conventions import quat_xyzw_from_matrix
from sandbox.plant.quiet import quiet_native_stdout

with quiet_native_stdout():
    import pybullet as pb

ORIGIN = (0.0, 0.0, 0.0)
MAX_FORCE = 1e7  # PyBullet caps a user constraint at 500 N by default; a cable has no such limit
# A cable counts as slack once it is this much shorter than l_i, and as taut again once it is back
# within TAUT_WITHIN_M of l_i. A taut cable holds its length to about 1e-5 mm static and below
# 0.01 mm swinging (docs/reference/plant.md), so solver noise never reads as slack; the 10x band between the
# two thresholds keeps a cable that is just letting go from counting many times.
SLACK_BELOW_M = 1e-4
TAUT_WITHIN_M = 1e-5
# A held cable whose ends move together by more than this within one step is let go (1 nm: far
# above round-off in s, far below any length that matters).
RELEASE_BELOW_M = 1e-9


def per_cable(limit, n: int) -> tuple[float, ...] | None:
    """cables.max_tension_N as given (one value, n values or None) -> n floats or None."""
    if limit is None:
        return None
    values = [float(v) for v in limit] if isinstance(limit, (list, tuple, np.ndarray)) else [float(limit)] * n
    if len(values) != n:
        raise ValueError(f"max_tension needs 1 or {n} values; got {len(values)}")
    return tuple(values)


def _cable_rotation(q: np.ndarray) -> np.ndarray:
    z = q / np.linalg.norm(q)
    helper = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    xa = np.cross(helper, z)
    xa /= np.linalg.norm(xa)
    return np.column_stack([xa, np.cross(z, xa), z])


def add_rod(c: int, spec, i: int, payload: int, quad: int, attach, quad_pos, q) -> tuple[int, int, int]:
    """The rigid rod: (body, payload-end constraint, quadrotor-end constraint)."""
    length = float(spec.cable_length[i])
    # Rod frame: z from the quadrotor end (-l/2) to the payload end (+l/2), i.e. along q_i.
    rod = pb.createMultiBody(baseMass=spec.rod_mass, basePosition=list(0.5 * (attach + quad_pos)),
                             baseOrientation=list(quat_xyzw_from_matrix(_cable_rotation(q))), physicsClientId=c)
    # Without a collision shape the rod would get zero inertia; a uniform thin rod has m l^2 / 12
    # about transverse axes. The axial value is set equal: nothing applies torque about the axis,
    # and a tiny axial inertia only makes the solver stiff.
    i_rod = spec.rod_mass * length**2 / 12.0
    pb.changeDynamics(rod, -1, mass=spec.rod_mass, localInertiaDiagonal=[i_rod] * 3, physicsClientId=c)
    half = 0.5 * length
    j_payload = pb.createConstraint(payload, -1, rod, -1, pb.JOINT_POINT2POINT, ORIGIN,
                                    list(spec.rho[i]), [0.0, 0.0, half], physicsClientId=c)
    j_quad = pb.createConstraint(rod, -1, quad, -1, pb.JOINT_POINT2POINT, ORIGIN,
                                 [0.0, 0.0, -half], ORIGIN, physicsClientId=c)
    for j in (j_payload, j_quad):
        pb.changeConstraint(j, maxForce=MAX_FORCE, physicsClientId=c)
    return rod, j_payload, j_quad


def add_slack(c: int, spec, i: int, payload: int, quad: int, attach, quad_pos, q) -> tuple[int, int, int]:
    """The slack-capable cable, built at full length: (body, payload-end constraint, quadrotor-end
    constraint). Base = payload half, link 0 = quadrotor half; each half's centre of mass is the
    middle of its half (l/4 from its end), so at full length the pair has the rod's mass layout."""
    length = float(spec.cable_length[i])
    quarter = 0.25 * length
    rot = _cable_rotation(q)
    half_mass = 0.5 * spec.rod_mass
    # A thin rod of length l/2 about its middle; the axial value is set equal, as for the rod.
    i_half = half_mass * (0.5 * length) ** 2 / 12.0
    cable = pb.createMultiBody(
        baseMass=half_mass, basePosition=list(attach - quarter * rot[:, 2]),
        baseOrientation=list(quat_xyzw_from_matrix(rot)),
        linkMasses=[half_mass], linkCollisionShapeIndices=[-1], linkVisualShapeIndices=[-1],
        linkPositions=[[0.0, 0.0, -0.5 * length]], linkOrientations=[[0.0, 0.0, 0.0, 1.0]],
        linkInertialFramePositions=[ORIGIN], linkInertialFrameOrientations=[[0.0, 0.0, 0.0, 1.0]],
        linkParentIndices=[0], linkJointTypes=[pb.JOINT_PRISMATIC],
        # Along -z: a positive s moves the quadrotor half away from the payload half, so
        # distance = l + s and s = 0 is the full length.
        linkJointAxis=[[0.0, 0.0, -1.0]], physicsClientId=c)
    for link in (-1, 0):
        pb.changeDynamics(cable, link, mass=half_mass, localInertiaDiagonal=[i_half] * 3, linearDamping=0.0,
                          angularDamping=0.0, jointDamping=0.0, physicsClientId=c)
        pb.setCollisionFilterGroupMask(cable, link, 0, 0, physicsClientId=c)
    # Built taut, so the length bound is on (module docstring). Off, the motor has force 0: PyBullet's
    # default motor (velocity 0, finite force) would act as friction on a slack cable.
    hold_length(c, cable, 0.0)
    j_payload = pb.createConstraint(payload, -1, cable, -1, pb.JOINT_POINT2POINT, ORIGIN,
                                    list(spec.rho[i]), [0.0, 0.0, quarter], physicsClientId=c)
    j_quad = pb.createConstraint(cable, 0, quad, -1, pb.JOINT_POINT2POINT, ORIGIN,
                                 [0.0, 0.0, -quarter], ORIGIN, physicsClientId=c)
    for j in (j_payload, j_quad):
        pb.changeConstraint(j, maxForce=MAX_FORCE, physicsClientId=c)
    return cable, j_payload, j_quad


def hold_length(c: int, body: int, velocity: float) -> None:
    """Length bound on: the joint moves at exactly `velocity` in the next step (any force up to MAX_FORCE)."""
    pb.setJointMotorControl2(body, 0, pb.VELOCITY_CONTROL, targetVelocity=velocity, force=MAX_FORCE, physicsClientId=c)


def release_length(c: int, body: int) -> None:
    pb.setJointMotorControl2(body, 0, pb.VELOCITY_CONTROL, targetVelocity=0.0, force=0.0, physicsClientId=c)


class CableStatus:
    """Per-cable taut / broken flags, the break events, and the work between physics steps.

    `taut` and `broken` are arrays of n floats (1.0 / 0.0) that the plant updates in place; `events`
    is a list of {"t_s", "cable", "tension_N", "max_tension_N"} dicts, one per broken cable."""

    def __init__(self, client: int, spec, bodies: list[int], payload_joints: list[int], quad_joints: list[int],
                 dt: float):
        n = len(bodies)
        self.client, self.dt = client, dt
        self.slack_model = spec.cable_model == "slack"
        self.limits = per_cable(spec.max_tension, n)
        self.bodies, self.payload_joints, self.quad_joints = bodies, payload_joints, quad_joints
        self.taut = np.ones(n)
        self.broken = np.zeros(n)
        self.events: list[dict] = []
        self._holding = [True] * n  # slack model: whether the length bound is on
        self._target = [0.0] * n  # and its target velocity
        self._intact = list(range(n))

    @property
    def active(self) -> bool:
        """Whether anything must happen between physics steps (never for unbreakable rods)."""
        return self.slack_model or self.limits is not None

    def reset_joints(self) -> None:
        """Full length, at rest, bound on (after the plant's priming step)."""
        if self.slack_model:
            for i, body in enumerate(self.bodies):
                pb.resetJointState(body, 0, 0.0, 0.0, physicsClientId=self.client)
                hold_length(self.client, body, 0.0)
                self._holding[i], self._target[i] = True, 0.0

    def before_step(self) -> None:
        """The length bound of each intact slack cable for the next physics step (module docstring).

        On: target velocity -s/dt, so the cable is exactly at full length after the step, and an
        extension at speed v stops within the step (the snap is inelastic, as for an inextensible
        cable). It goes off when the previous step's motor force pushed (> 0: along +s), or when the
        ends already move together (s + s_dot dt < -RELEASE_BELOW_M, e.g. after a joint rate set with
        resetJointState; holding them would be a push). It comes on when
        s + s_dot dt > 0, i.e. the cable would pass full length during this step."""
        c, dt = self.client, self.dt
        state = pb.getJointState
        holding, target = self._holding, self._target
        for i in self._intact:
            body = self.bodies[i]
            s, s_dot, _, motor_force = state(body, 0, c)
            if holding[i]:
                # After a catch-up step the joint moves at the motor's own target velocity -s/dt: that
                # is not the ends moving together, and releasing on it would let go of a taut cable
                # every other step (held, released, held ...), so only another rate counts.
                own_rate = abs(s_dot - target[i]) <= 1e-9 + 1e-6 * abs(target[i])
                if motor_force > 0.0 or (s + s_dot * dt < -RELEASE_BELOW_M and not own_rate):
                    release_length(c, body)
                    holding[i] = False
                    continue
            elif s + s_dot * dt <= 0.0:
                continue
            want = -s / dt
            if not holding[i] or want != target[i]:
                hold_length(c, body, want)
                holding[i], target[i] = True, want

    def after_step(self, t: float) -> None:
        """Break every intact cable whose tension exceeds its limit. The tension is read as in
        read_state (payload-end constraint force along the cable), with the cable body's z axis for
        q_i: the two agree to the constraint error (micrometres over l_i)."""
        if self.limits is None:
            return
        c = self.client
        constraint_state, pose = pb.getConstraintState, pb.getBasePositionAndOrientation
        for i in list(self._intact):
            f = constraint_state(self.payload_joints[i], c)
            x, y, z, w = pose(self.bodies[i], c)[1]
            # third column of the rotation matrix of (x, y, z, w): the body's z axis in the world
            tension = f[0] * 2.0 * (x * z + w * y) + f[1] * 2.0 * (y * z - w * x) + f[2] * (1.0 - 2.0 * (x * x + y * y))
            if tension > self.limits[i]:
                self._break(i, t, tension, self.limits[i])

    def _break(self, i: int, t: float, tension: float, limit: float) -> None:
        for j in (self.payload_joints[i], self.quad_joints[i]):
            pb.removeConstraint(j, physicsClientId=self.client)
        self._intact.remove(i)
        self.broken[i] = 1.0
        self.taut[i] = 0.0
        self.events.append({"t_s": t, "cable": i, "tension_N": tension, "max_tension_N": limit})

    def update_taut(self, stretches: np.ndarray) -> None:
        """Slack model: hysteresis on the stretch (distance - l_i) read at this control step."""
        taut = self.taut
        for i in self._intact:
            if taut[i]:
                if stretches[i] < -SLACK_BELOW_M:
                    taut[i] = 0.0
            elif stretches[i] >= -TAUT_WITHIN_M:
                taut[i] = 1.0
