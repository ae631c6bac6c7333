"""Energy and cable length on the PyBullet plant.

An unforced system conserves its energy exactly; the plant must keep it to 0.5 % over 10 s. With
gravity on, zero thrust means free fall, whose kinetic energy grows without bound and makes a
relative bound meaningless, so gravity is 0 here. The whole system spins about the vertical axis
with the cables radial, which keeps them taut (the centrifugal pull), and each cable also swings out
of the spin plane, so the cables and quadrotors move relative to the payload.
"""

import dataclasses

import numpy as np
import pybullet as pb
import pytest

from sandbox.api import make_runner
from sandbox.run.assembly import assemble
from sandbox.config.load import load_scenario
from sandbox.plant.pybullet_plant import InitialState, PyBulletPlant
from tests.support.paths import SCENARIOS

SPIN = 1.0  # rad/s about the vertical axis
SWING = 0.3  # rad/s, each cable about its own tangential axis (out of the spin plane)
LEVEL = np.eye(3)


def spinning_plant(model: str) -> PyBulletPlant:
    """Gravity 0, cables radial (quadrotors on a 1.5 m circle around a payload with attachment
    points on a 0.5 m circle), then a rigid rotation plus a swing of every cable."""
    s = load_scenario({"cables": {"model": model}})
    rest = assemble(s).plant  # only for its spec; the equilibrium builder needs gravity
    spec = dataclasses.replace(rest.spec, gravity=0.0)
    rest.close()
    n = spec.rho.shape[0]
    radial = spec.rho * [1.0, 1.0, 0.0]
    radial /= np.linalg.norm(radial, axis=1, keepdims=True)
    init = InitialState(x0=np.array([0.0, 0.0, 1.0]), R0=LEVEL, q=-radial, R=np.tile(LEVEL, (n, 1, 1)),
                        tension=np.zeros(n))
    plant = PyBulletPlant(spec, init)
    plant.hold(np.zeros(n), np.zeros((n, 3)))
    c = plant.client
    parts = system_parts(plant)
    masses = [m for _, _, m, _ in parts]
    positions = [np.array(pose(plant, b, link)[0]) for b, link, _, _ in parts]
    centre = np.average(positions, axis=0, weights=masses)
    spin = np.array([0.0, 0.0, SPIN])
    state = plant.read_state()
    attach = state.x0 + spec.rho @ state.R0.T
    for (body, link, _, _), x in zip(parts, positions):
        v, w = np.cross(spin, x - centre), spin.copy()
        i = cable_of(plant, body)
        if i is not None:  # the cable and its quadrotor turn about the attachment point as well
            axis = np.cross(-state.q[i], [0.0, 0.0, 1.0])
            swing = SWING * axis / np.linalg.norm(axis)
            v = v + np.cross(swing, x - attach[i])
            w = w + swing if body != plant.quads[i] else w
        if link < 0:
            pb.resetBaseVelocity(body, v.tolist(), w.tolist(), physicsClientId=c)
    if model == "slack":  # the quadrotor half moves as the payload half does: joint rate 0
        for b in plant.rods:
            pb.resetJointState(b, 0, 0.0, 0.0, physicsClientId=c)
    return plant


def cable_of(plant, body):
    for i, (quad, rod) in enumerate(zip(plant.quads, plant.rods)):
        if body in (quad, rod):
            return i
    return None


def system_parts(plant):
    """(body, link, mass, inertia diagonal) of every rigid part, as PyBullet has them."""
    c, parts = plant.client, []
    for body in (plant.payload, *plant.quads, *plant.rods):
        for link in range(-1, pb.getNumJoints(body, physicsClientId=c)):
            info = pb.getDynamicsInfo(body, link, physicsClientId=c)
            parts.append((body, link, info[0], np.array(info[2])))
    return parts


def pose(plant, body, link):
    if link < 0:
        return pb.getBasePositionAndOrientation(body, physicsClientId=plant.client)
    return pb.getLinkState(body, link, physicsClientId=plant.client)[:2]


def velocity(plant, body, link):
    if link < 0:
        return pb.getBaseVelocity(body, physicsClientId=plant.client)
    return pb.getLinkState(body, link, computeLinkVelocity=1, physicsClientId=plant.client)[6:8]


def kinetic_energy(plant, parts) -> float:
    """Sum of m v^2 / 2 + Omega^T J Omega / 2 over every part (Omega in the part's principal frame;
    PyBullet's base and link poses are those of the inertial frames). Gravity is 0: no potential."""
    energy = 0.0
    for body, link, mass, inertia in parts:
        orn = pose(plant, body, link)[1]
        v, w = velocity(plant, body, link)
        R = np.array(pb.getMatrixFromQuaternion(orn)).reshape(3, 3)
        omega_body = R.T @ np.array(w)
        energy += 0.5 * mass * np.dot(v, v) + 0.5 * omega_body @ (inertia * omega_body)
    return energy


@pytest.mark.parametrize("model", ["rod", "slack"])
def test_unforced_spinning_system_keeps_its_energy_and_cable_length(model):
    plant = spinning_plant(model)
    parts = system_parts(plant)
    e0 = kinetic_energy(plant, parts)
    energies, stretch, tension_min = [], 0.0, np.inf
    every = int(0.01 / plant.dt)  # sample at 100 Hz
    for _ in range(int(10.0 / plant.dt) // every):
        plant.step(every)
        energies.append(kinetic_energy(plant, parts))
        state = plant.read_state()
        stretch = max(stretch, float(np.abs(state.stretch).max()))
        tension_min = min(tension_min, float(state.tension.min()))
    drift = np.abs(np.array(energies) - e0).max() / e0
    plant.close()
    assert tension_min > 0.0  # the set-up keeps every cable taut, so the slack model is a rod here too
    assert drift < 0.005, f"energy drift {drift:.3%}"
    assert stretch <= 1e-5, f"stretch {stretch * 1e3:.4f} mm"  # 0.01 mm at 1 kHz


@pytest.mark.parametrize("model", ["rod", "slack"])
def test_closed_loop_circle_keeps_cable_length(model):
    s = load_scenario(SCENARIOS / "circle.yaml", {"duration_s": 5.0, "cables.model": model})
    runner = make_runner(s)
    result = runner.run()
    runner.a.plant.close()
    assert result.status.value == "completed"
    assert result.metrics["slack_events"] == 0  # the circle never unloads a cable
    assert result.metrics["cable_stretch_max_mm"] <= 0.01
    assert result.metrics["cable_overstretch_max_mm"] <= 0.01
