"""The PyBullet plant on its own: rest state, tension read-out, rod length, tension sign."""

import numpy as np
import pytest

from sandbox.run.assembly import assemble
from sandbox.config.load import load_scenario
from tests.support.plant import hold_rest_wrench


def build(mass=1.0, angle=30.0, count=3):
    s = load_scenario({"payload": {"mass_kg": mass}, "quadrotors": {"count": count},
                       "controller": {"allocation": {"cable_angle_deg": angle}}})
    return s, assemble(s).plant


@pytest.mark.parametrize("mass", [1.0, 5.0])
def test_hanging_payload_tensions_sum_to_its_weight(mass):
    s, plant = build(mass=mass, angle=0.0)
    state = hold_rest_wrench(plant, 0.5)
    weight = mass * s.plant.gravity_mps2
    # Vertical cables: the tensions carry the payload (and half of each 10 g rod, 0.15 % of 1 kg).
    assert abs(state.tension.sum() - weight) / weight < 0.01
    plant.close()


def test_angled_cables_carry_the_weight_and_read_positive():
    s, plant = build(mass=5.0, angle=30.0)
    state = hold_rest_wrench(plant, 0.5)
    vertical = np.sum(state.tension * -state.q[:, 2])
    weight = 5.0 * s.plant.gravity_mps2
    assert abs(vertical - weight) / weight < 0.01
    assert np.all(state.tension > 0)
    np.testing.assert_allclose(np.rad2deg(np.arccos(-state.q[:, 2])), 30.0, atol=0.01)
    plant.close()


def test_rest_state_holds_still_and_rods_keep_their_length():
    _, plant = build(mass=5.0, angle=30.0, count=4)
    start = plant.read_state()
    state = hold_rest_wrench(plant, 1.0)
    # The rest state is an exact equilibrium: after 1 s open loop nothing has moved by a micrometre.
    assert np.linalg.norm(state.x0 - start.x0) < 1e-6
    assert np.max(np.abs(state.x - start.x)) < 1e-6
    assert np.max(np.abs(state.stretch)) < 1e-8  # 0.01 um
    plant.close()


def test_pushed_rod_reads_negative_tension():
    """A rod under compression is not a cable: the read-out must say so with a negative sign."""
    _, plant = build(mass=1.0, angle=0.0)
    state = plant.read_state()
    # Drive the quadrotors down hard with zero thrust while the payload is pushed up from below.
    wrench = np.zeros((4, 6))
    wrench[0, :3] = state.R0.T @ [0.0, 0.0, 200.0]  # body frame, as the plant holds it
    plant.apply(wrench)
    plant.step(20)
    assert np.all(plant.read_state().tension < 0)
    plant.close()


def test_thrust_and_moment_are_clipped_to_the_urdf_limits():
    """The ideal wrench actuator the runner builds clips to the URDF's sandbox_actuator limits."""
    s = load_scenario({})
    a = assemble(s)
    quad = a.plant.spec.quad
    table = a.actuator.step(np.array([1e3, -5.0, 10.0]), np.array([(100.0, -100.0, 0.1)] * 3))
    assert table[0, :, 2].tolist() == [quad.thrust_max, quad.thrust_min, 10.0]
    assert tuple(table[0, 0, 3:]) == (quad.moment_max[0], -quad.moment_max[1], 0.1)
    a.plant.close()
