"""From a validated scenario to the objects a run needs: plant, controller, reference, disturbances.

This is the one place that reads both the plant's truth and the controller's model from the
scenario, and it keeps them apart: the controller gets a `ControllerModel` built from its own
reference parameters, never the plant's payload.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sandbox.config.scenario import Scenario
from sandbox.control.allocation import allocate_nominal, nominal_matrices
from sandbox.control.geometric import ControllerModel
from sandbox.control.registry import build_controller
from sandbox.core.conventions import E3, STANDARD_GRAVITY, cross
from sandbox.core.protocols import (Actuators, Aerodynamics, CommandDelay, Controller, Disturbances, Estimator, Plant,
                                     Reference, RotorTelemetry, Sensors)
from sandbox.disturbances import build_disturbances
from sandbox.plant.spec import InitialState, PlantSpec
from sandbox.plant.urdf_params import QuadrotorParams, read_quadrotor, resolve_urdf
from sandbox.references import build_trajectory


def attachment_points(s: Scenario) -> np.ndarray:
    n = s.quadrotors.count
    if s.cables.attachment_points_m is not None:
        return np.array(s.cables.attachment_points_m, dtype=float)
    angles = 2.0 * np.pi * np.arange(n) / n
    r = s.cables.attachment_radius_m
    return np.column_stack([r * np.cos(angles), r * np.sin(angles), np.full(n, s.cables.attachment_height_m)])


def cable_lengths(s: Scenario) -> np.ndarray:
    length = s.cables.length_m
    return np.array(length if isinstance(length, list) else [length] * s.quadrotors.count, dtype=float)


def equilibrium(s: Scenario, quad: QuadrotorParams, rho: np.ndarray, x0: np.ndarray, R0: np.ndarray) -> InitialState:
    """Rest state with the cables taut at the configured angle: the cable forces are what the
    controller's allocation would ask for to hold the TRUE payload still (so F = m0 g e3, M = 0),
    and each quadrotor's thrust axis balances its weight plus its cable's pull.

    Each rod's weight is shared by its two ends, so the payload carries half of every rod and each
    quadrotor the other half of its own; with that the rest state holds to machine precision."""
    g = s.plant.gravity_mps2
    rod = s.cables.rod_mass_kg
    n = rho.shape[0]
    p_pinv, internal_gain = nominal_matrices(rho, np.deg2rad(s.controller.allocation.cable_angle_deg))
    # The directions come from the allocation at standard gravity, so that without gravity (g = 0)
    # the cables still lie at the configured angle, taut at zero tension; tensions scale with g.
    weight = (s.payload.mass_kg + 0.5 * n * rod) * STANDARD_GRAVITY * E3
    mu = allocate_nominal(np.ascontiguousarray(R0, dtype=float), weight, np.zeros(3), p_pinv, internal_gain)
    q = -mu / np.linalg.norm(mu, axis=1)[:, None]
    tension_std = np.linalg.norm(mu, axis=1)
    tension = tension_std * (g / STANDARD_GRAVITY)
    thrust_vec = (quad.mass + 0.5 * rod) * STANDARD_GRAVITY * E3 - tension_std[:, None] * q  # f b3 = m g e3 - T q
    b3 = thrust_vec / np.linalg.norm(thrust_vec, axis=1, keepdims=True)
    b2 = cross(b3, np.array([1.0, 0.0, 0.0]))
    b2 /= np.linalg.norm(b2, axis=1, keepdims=True)
    R = np.stack([cross(b2, b3), b2, b3], axis=2)
    return InitialState(x0=x0, R0=R0, q=q, R=R, tension=tension)


@dataclass
class Assembly:
    """The stages of one run (sandbox/core/protocols.py). None marks an ideal stage the runner skips."""

    scenario: Scenario
    plant: Plant
    controller: Controller
    trajectory: Reference
    disturbances: Disturbances
    quad: QuadrotorParams
    rho: np.ndarray
    cable_length: np.ndarray
    actuator: Actuators  # sandbox.actuation: wrench (ideal) or rotors
    aerodynamics: Aerodynamics | None = None  # sandbox.aero: drag and wind on the bodies; None in still air
    sensors: Sensors | None = None  # sandbox.sensing; None: the controller reads the truth
    estimator: Estimator | None = None  # sandbox.estimation; None with no sensors
    delay: CommandDelay | None = None  # sandbox.actuation.delay; None: no command delay
    rotor_telemetry: RotorTelemetry | None = None  # sandbox.sensing.rotor_speeds; None: off


def build_plant(s: Scenario, quad: QuadrotorParams, rho, lengths, x0, R0):
    spec = PlantSpec(
        payload_urdf=str(resolve_urdf(s.payload.urdf, "payload.urdf")), payload_mass=s.payload.mass_kg,
        payload_inertia=np.array(s.payload.inertia_kgm2), quad_urdf=str(resolve_urdf(s.quadrotors.urdf, "quadrotors.urdf")), quad=quad,
        rho=rho, cable_length=lengths, rod_mass=s.cables.rod_mass_kg, physics_hz=s.rates.physics_hz,
        solver=s.plant.solver, solver_iterations=s.plant.solver_iterations, gravity=s.plant.gravity_mps2,
        cable_model=s.cables.model, max_tension=s.cables.max_tension_N, on_break=s.cables.on_break)
    initial = equilibrium(s, quad, rho, x0, R0)
    # Imported here so a run on one plant loads only that plant (the analytic one has no PyBullet).
    if s.plant.type == "analytic":
        from sandbox.plant.analytic import AnalyticPlant

        return AnalyticPlant(spec, initial, integrator=s.plant.integrator)
    if s.plant.type == "payload_only":
        from sandbox.plant.payload_only import PayloadOnlyPlant

        return PayloadOnlyPlant(spec, initial)
    from sandbox.plant.pybullet_plant import PyBulletPlant

    return PyBulletPlant(spec, initial)


def controller_model(s: Scenario, quad: QuadrotorParams, rho, lengths, limits) -> ControllerModel:
    """The controller's knowledge: the URDF's vehicle, the scenario's cables, and the limits of the
    actuator it commands (the URDF's box for `wrench`, the rotors' physical ones for `rotors`); with
    rotors, the moment of their squared speeds (the URDF's rotor layout, the scenario's k_f, k_m)."""
    n = s.quadrotors.count
    thrust_min, thrust_max, moment_max = limits
    moment_map = None  # [f, M] of the squared rotor speeds
    if s.actuation.model == "rotors":
        from sandbox.actuation.layout import read_rotor_layout
        from sandbox.actuation.mixer import allocation_matrix

        rotors = s.actuation.rotors
        layout = read_rotor_layout(resolve_urdf(s.quadrotors.urdf, "quadrotors.urdf"))
        moment_map = allocation_matrix(layout, rotors.k_f_Ns2, rotors.k_m_Nms2)
    return ControllerModel(rho=rho, cable_length=lengths, quad_mass=np.full(n, quad.mass),
                           quad_inertia=np.tile(quad.inertia_diag, (n, 1)), gravity=s.plant.gravity_mps2,
                           thrust_min=float(thrust_min), thrust_max=float(thrust_max),
                           moment_max=tuple(float(m) for m in moment_max), rotor_map=moment_map)


def build_actuator_stage(s: Scenario, quad: QuadrotorParams):
    from sandbox.actuation import build_actuator

    return build_actuator(s.actuation, n=s.quadrotors.count, substeps=s.rates.physics_hz // s.rates.control_hz,
                          physics_dt=1.0 / s.rates.physics_hz, thrust_min=quad.thrust_min, thrust_max=quad.thrust_max,
                          moment_max=quad.moment_max, urdf=resolve_urdf(s.quadrotors.urdf, "quadrotors.urdf"))


def build_aero_stage(s: Scenario):
    if not s.aerodynamics.enabled:
        return None
    from sandbox.actuation.layout import read_rotor_layout
    from sandbox.aero import build_aerodynamics

    hubs = None
    if s.aerodynamics.rotor_drag.enabled:
        hubs = read_rotor_layout(resolve_urdf(s.quadrotors.urdf, "quadrotors.urdf")).positions
    return build_aerodynamics(s.aerodynamics, s.wind, seed=s.seed, n=s.quadrotors.count,
                              control_hz=s.rates.control_hz, hubs=hubs, k_f=s.actuation.rotors.k_f_Ns2)


def assemble(s: Scenario) -> Assembly:
    quad = read_quadrotor(resolve_urdf(s.quadrotors.urdf, "quadrotors.urdf"))
    rho = attachment_points(s)
    lengths = cable_lengths(s)
    trajectory = build_trajectory(s.trajectory)
    start = trajectory.sample(np.zeros(1))
    plant = build_plant(s, quad, rho, lengths, start.x[0], start.R[0])
    actuator = build_actuator_stage(s, quad)
    actuator.reset(plant.rest_thrust, np.zeros((s.quadrotors.count, 3)))  # the rest state: rotors at their speeds
    controller = build_controller(s.controller, controller_model(s, quad, rho, lengths, actuator.limits()),
                                  1.0 / s.rates.control_hz)
    disturbances = build_disturbances(s.disturbances, s.quadrotors.count, s.seed)
    sensors = estimator = delay = None
    if s.sensing.model != "ideal":
        from sandbox.estimation import build_estimator
        from sandbox.sensing import build_sensors
        from sandbox.core.state import state_layout

        layout = state_layout(s.quadrotors.count)
        sensors = build_sensors(s.sensing, layout, s.rates.control_hz, s.seed, s.plant.gravity_mps2)
        estimator = build_estimator(s.estimation, s.sensing, layout, s.rates.control_hz, rho, plant.read().copy(),
                                    s.plant.gravity_mps2, np.full(s.quadrotors.count, quad.mass), plant.rest_thrust)
    if s.delay.steps > 0:
        from sandbox.actuation.delay import CommandDelay

        delay = CommandDelay(s.delay.steps, plant.rest_thrust, np.zeros((s.quadrotors.count, 3)))
    telemetry = None
    if s.sensing.rotor_speeds.enabled:
        from sandbox.sensing.rotor_speeds import RotorSpeedSensor

        rs = s.sensing.rotor_speeds
        telemetry = RotorSpeedSensor(s.quadrotors.count, s.rates.control_hz, rs.rate_hz, rs.noise_radps, s.seed)
    return Assembly(s, plant, controller, trajectory, disturbances, quad, rho, lengths, actuator=actuator,
                    aerodynamics=build_aero_stage(s), sensors=sensors, estimator=estimator, delay=delay,
                    rotor_telemetry=telemetry)
