"""The bench's reference layers: how fast one control step could be with less around PyBullet.

`sandbox bench` times the closed loop against bare physics, and beside them three layers of the
same world that each leave something out, so that the ratio's gap can be read part by part:

- the API floor: physics plus only the PyBullet calls the plant's read-out makes;
- the core loop: the plant's whole read-out, the reference row and the controller, its command
  held as it is (no disturbances, actuator, divergence check or log);
- the compiled loop: the closed loop's whole work with the ideal stages (wrench actuator, no
  sensors, no delay, no drag), with everything between the PyBullet calls in one compiled call per
  step: read-out arithmetic, controller, disturbances, actuator clip, body wrenches, divergence
  check and log row. Its log equals the runner's bit for bit (tests/integration/test_bench_layers.py), so it
  measures the same work; what it saves is the runner's Python between the stages' kernels.

Each layer is a function of no arguments that runs one control step; the bench times them in
alternating chunks with the closed loop (sandbox/bench/closed_loop.py).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from sandbox.actuation.actuators import WrenchActuator
from sandbox.actuation.kernels import wrench_step
from sandbox.control.geometric import GeometricController, control_step
from sandbox.core.jit import jit
from sandbox.plant.inputs import plant_wrenches, scaled_disturbances
from sandbox.plant.pybullet_plant import PyBulletPlant
from sandbox.plant.quiet import quiet_native_stdout
from sandbox.plant.readout import fill_state
from sandbox.run.runner import Runner
from sandbox.run.schedule import Schedule
from sandbox.run.kernels import divergence, write_row
from sandbox.core.state import state_views

with quiet_native_stdout():
    import pybullet as pb


def pybullet_plant(runner: Runner) -> PyBulletPlant:
    """`runner`'s plant, which the API floor and the core loop need to be the PyBullet one."""
    plant = runner.plant
    if not isinstance(plant, PyBulletPlant):
        raise ValueError(f"the bench's layers are of the PyBullet world, not of {type(plant).__name__}")
    return plant


def api_floor(runner: Runner) -> Callable[[], None]:
    """One control step of the API floor: only the PyBullet calls the plant's `read` makes (pose and
    velocity of every body, each cable's constraint force), with none of the Python around them,
    then the physics. A controller, read-out and log that cost nothing could run no faster."""
    plant, substeps = pybullet_plant(runner), runner.substeps
    c = plant.client
    pose, velocity, constraint = pb.getBasePositionAndOrientation, pb.getBaseVelocity, pb.getConstraintState
    bodies, joints = plant.bodies, plant.payload_joints

    def one_step() -> None:
        for body in bodies:
            pose(body, c)
            velocity(body, c)
        for joint in joints:
            constraint(joint, c)
        plant.step(substeps)

    return one_step


def core_loop(runner: Runner) -> Callable[[], None]:
    """One control step of the core loop: the plant's whole read-out, the reference row, the
    controller, and its thrust and moment held as they are. What the closed loop costs beyond this
    is the disturbances, the actuator, the divergence check, the log and the runner's glue."""
    plant, controller, substeps, dt = pybullet_plant(runner), runner.controller, runner.substeps, runner.control_dt
    schedule = Schedule(runner.schedule.trajectory, None, dt)
    steps = iter(range(runner.total_steps))

    def one_step() -> None:
        k = next(steps)
        command = controller.update(k * dt, plant.read(), schedule.reference(k))
        plant.hold(command.thrust, command.moment)
        plant.step(substeps)

    return one_step


@jit
def compiled_step(raw, rho, length, broken, state, ref, dt, params, p3, centers, inv_two_b2, ctrl_rho, p_pinv,
                  internal_gain, normals, quad, mem3, W, delta_xi, R_c_prev, q_d_prev, indi_mem, rotor_speeds, wrench_offset,
                  telemetry, f, M, dist_raw, scales, dist_row, f_lo, f_hi, m_max, table, applied, reduced, quad_aero, payload_aero,
                  wrench, thrust, moment, limits, log_table, slot, t, parts):
    """The runner's step for the ideal stages, between the PyBullet calls, in the runner's order:
    read-out arithmetic, controller, scaled disturbances, actuator clip, body wrenches, divergence
    check (its code, value, index are returned), log row. Every part is the stage's own kernel.
    f (n,) and M (n, 3) are the controller's thrust_cmd and moment_cmd: views of `telemetry`
    that its telemetry layout gives (Command.from_telemetry), so control_step fills them."""
    n = rho.shape[0]
    fill_state(raw, rho, length, broken, state)
    control_step(state, ref, dt, params, p3, centers, inv_two_b2, ctrl_rho, p_pinv, internal_gain, normals, quad,
                 mem3, W, delta_xi, R_c_prev, q_d_prev, indi_mem, rotor_speeds, wrench_offset, telemetry)
    x0, v0, R0, Omega0, x, v, R, Omega, q, omega = state_views(state, n)
    scaled_disturbances(dist_raw, scales, dist_row)
    wrench_step(f, M, f_lo, f_hi, m_max, table, applied, reduced)
    plant_wrenches(table, R0, R, dist_row, quad_aero, payload_aero, applied, wrench, thrust, moment)
    code, value, index = divergence(state, ref, f, M, limits[0], limits[1], limits[2])
    write_row(log_table, slot, t, parts)
    return code, value, index


class CompiledLoop:
    """The closed loop of `runner`'s world with one compiled call per control step (module
    docstring). Only for the ideal stages: the PyBullet plant with unbreakable rods, a geometric controller,
    the wrench actuator, no sensors, delay or drag. It keeps its own buffers and log (`log`, the
    runner's layouts), and drives the runner's plant, controller and disturbances, which the
    runner itself must then not step."""

    def __init__(self, runner: Runner):
        a = runner.a
        if not (isinstance(a.plant, PyBulletPlant) and isinstance(a.controller, GeometricController)
                and isinstance(a.actuator, WrenchActuator) and a.sensors is None and a.delay is None
                and a.aerodynamics is None and a.plant.spec.cable_model == "rod"
                and a.plant.spec.max_tension is None):
            raise ValueError("the compiled loop covers the ideal stages only (PyBullet unbreakable rods, "
                             "geometric controller, wrench actuator, no sensors, delay or drag)")
        self.a, self.n, self.substeps, self.dt = a, runner.n, runner.substeps, runner.control_dt
        self.total_steps: int = runner.total_steps
        self.k: int = 0
        self.plant = plant = a.plant  # a PyBulletPlant, as checked above
        n = runner.n
        self.state = np.zeros_like(plant.truth)
        self.rho = np.ascontiguousarray(plant.spec.rho, dtype=float)
        self.length = np.ascontiguousarray(plant.spec.cable_length, dtype=float)
        self.dist_row = np.zeros(6 + 6 * n)
        self.wrench = np.zeros((1, n + 1, 6))
        self.thrust, self.moment = np.zeros(n), np.zeros((n, 3))
        self.quad_aero, self.payload_aero = np.zeros((n, 6)), np.zeros(6)
        self.mass = np.array([plant.payload_mass])
        self.tunables = runner.tunable_row.copy()
        d = a.scenario.divergence
        self.limits = np.array([d.max_position_error_m, np.cos(np.deg2rad(d.max_attitude_error_deg)),
                                np.cos(np.deg2rad(d.max_tilt_deg))], dtype=float)
        if runner.log is None:
            raise ValueError("the compiled loop writes the runner's log: build the runner with log=True")
        self.log, self.metrics = runner.log, runner.metrics  # the runner's own, which it then never steps
        self.schedule = Schedule(a.trajectory, a.disturbances, runner.control_dt)
        self.controller_arguments = a.controller.kernel_arguments()
        self.command = (a.controller.command.thrust, a.controller.command.moment)  # views of its telemetry
        act = a.actuator
        self.actuator_arguments = (act.thrust_min, act.thrust_max, act.moment_max, act.table, act.applied,
                                   act.reduced)
        self.diverged = False

    def step(self) -> bool:
        """One control step; False once the run is over (completed, or the divergence check failed)."""
        if self.diverged or self.k >= self.total_steps:
            return False
        a, plant, k = self.a, self.plant, self.k
        ref, push = self.schedule.at(k)  # the runner's samples
        raw = plant.read_raw()
        log = self.log
        parts = (self.state, ref, a.controller.telemetry, self.thrust, self.moment.reshape(-1), self.mass,
                 self.dist_row, plant.taut, plant.broken, self.tunables)
        # The ignore: mypy cannot count a *tuple of unknown length (controller_arguments), so it flags
        # every positional argument after it; tests/integration/test_bench_layers.py runs this call.
        code, _, _ = compiled_step(raw, self.rho, self.length, plant.broken, self.state, ref,  # type: ignore[call-arg]
                                   *self.controller_arguments, *self.command, push, a.disturbances.scales,
                                   self.dist_row, *self.actuator_arguments, self.quad_aero, self.payload_aero,
                                   self.wrench, self.thrust, self.moment, self.limits, log.table, log.slot(),
                                   k * self.dt, parts)
        log.commit()
        if code:
            self.diverged = True
            return False
        plant.apply(self.wrench[0])
        plant.step(self.substeps)
        self.k += 1
        return True
