"""The analytic plant (Lee 2018's equations on massless inextensible cables) on its own: rest,
energy, the order of its integrators, and the interface the runner and the web app rely on."""

import numpy as np
import pytest

from sandbox.run.assembly import assemble
from sandbox.config.load import load_scenario

HOVER = {"name": "analytic", "plant": {"type": "analytic"}, "trajectory": {"type": "hover", "position_m": [0, 0, 1]}}


def _plant(overrides=None, **plant):
    s = load_scenario({**HOVER, "plant": {"type": "analytic", **plant}}, overrides or {})
    return assemble(s).plant


def _spin(plant, rate=2.0, swing=0.3):
    """Turn the rest state into a rigid spin about e3 at `rate` rad/s with each cable swinging at
    `swing` rad/s out of that motion, and let every quadrotor tumble a little: no quantity stays at
    rest, so every term of the equations of motion is exercised."""
    y, s = plant.y, plant._slices
    n = plant.n
    w = rate * np.array([0.0, 0.0, 1.0])
    q = y[s["q"]].reshape(n, 3)
    tangent = np.cross(q, np.array([0.0, 0.0, 1.0]))
    omega = w - (q @ w)[:, None] * q + swing * tangent / np.linalg.norm(tangent, axis=1, keepdims=True)
    y[s["omega"]] = omega.ravel()
    R_all = plant._R()
    Omega = np.einsum("nji,j->ni", R_all, w)  # R^T w: the same spin in each body frame
    Omega[1:] += [[0.4, -0.2, 0.1]] * n
    y[s["Omega"]] = Omega.ravel()
    y[s["vc"]] = np.cross(w, R_all[0] @ plant._c)  # the composite centre turns about the payload's


def _energy(plant) -> float:
    state = plant.read_state()
    y, s = plant.y, plant._slices
    R_all, Omega = plant._R(), plant._Omega()
    vc = y[s["vc"]]
    kinetic = 0.5 * plant._M * vc @ vc + 0.5 * Omega[0] @ plant._J @ Omega[0]
    kinetic += 0.5 * (plant.quad_mass * (state.v**2).sum(1)).sum()
    kinetic += 0.5 * (plant.quad_inertia * Omega[1:] ** 2).sum()
    potential = plant.g * (plant._M * y[s["xc"]][2] + (plant.quad_mass * state.x[:, 2]).sum())
    return float(kinetic + potential)


def _free(plant, seconds):
    plant.hold(np.zeros(plant.n), np.zeros((plant.n, 3)))
    plant.step(int(round(seconds / plant.dt)))


def test_rest_state_holds_and_tensions_carry_the_weight():
    plant = _plant()
    start = plant.read_state()
    plant.hold(plant.rest_thrust, np.zeros((plant.n, 3)))
    plant.step(1000)
    end = plant.read_state()
    # 1 s at the rest thrust: anything above round-off is an unbalanced force (1e-6 m is a
    # residual acceleration of 2e-6 m/s^2, 2e-7 g).
    assert np.abs(end.x0 - start.x0).max() < 1e-6
    assert np.abs(end.x - start.x).max() < 1e-6
    # The cable pulls, measured where each cable meets the payload (as on the PyBullet plant), carry
    # the payload: within 1 %, since the lumped rod halves (1.5 % of the payload here) load the
    # cable's payload end only with their component along the cable.
    supported = plant.payload_mass * plant.g
    vertical = -(end.tension[:, None] * end.q)[:, 2].sum()
    assert vertical == pytest.approx(supported, rel=0.01)
    assert end.stretch.max() == 0.0  # inextensible by construction


@pytest.mark.parametrize("integrator", ["rk4", "ode3"])
def test_unforced_spinning_system_conserves_energy_and_constraints(integrator):
    """With zero thrust and zero gravity the cable forces do no work: total kinetic energy is
    constant. A wrong sign in any coupling term (centripetal, Coriolis, gyroscopic) breaks it."""
    plant = _plant({"plant.gravity_mps2": 0.0}, integrator=integrator)
    _spin(plant)
    before = _energy(plant)
    _free(plant, 3.0)
    after = _energy(plant)
    assert before > 1.0  # J: the spin carries real energy
    assert abs(after - before) / before < 1e-6
    state = plant.read_state()
    rho_w = plant.spec.rho @ state.R0.T
    distance = np.linalg.norm(state.x0 + rho_w - state.x, axis=1)
    assert np.abs(distance - plant.length).max() < 1e-9  # the constraint x_i = x0 + R0 rho_i - l_i q_i holds
    assert np.abs(np.einsum("nij,nkj->nik", state.R, state.R) - np.eye(3)).max() < 1e-12


@pytest.mark.parametrize("integrator, order", [("rk4", 4), ("ode3", 3)])
def test_integrator_converges_at_its_order(integrator, order):
    """Halving the step divides the error by 2^order: the integrator is the method it claims."""
    finals = {}
    for hz in (100, 200, 400, 3200):
        plant = _plant({"rates.physics_hz": hz, "rates.control_hz": 50, "plant.gravity_mps2": 0.0},
                       integrator=integrator)
        _spin(plant, rate=3.0, swing=1.0)
        _free(plant, 0.5)
        state = plant.read_state()
        finals[hz] = (state.x.copy(), state.R0.copy())
    ref_x, _ = finals[3200]
    errors = [np.abs(finals[hz][0] - ref_x).max() for hz in (100, 200, 400)]
    observed = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert observed == pytest.approx([order, order], abs=0.4), errors


def test_closed_loop_with_a_mass_change_matches_the_pybullet_plant():
    """Group B (5 kg payload, 1 kg reference model), the web slider moving the payload to 6 kg
    after 1 s: the baseline sags by most of a metre on either plant, and the two plants agree."""
    from sandbox.run.runner import Runner

    results = {}
    for plant_type in ("pybullet", "analytic"):
        s = load_scenario("scenarios/paper_group_b.yaml", {"plant.type": plant_type, "duration_s": 2.0})
        runner = Runner(assemble(s))
        for _ in range(500):
            runner.step()
        plant = runner.a.plant
        before = plant.read_state()
        plant.set_payload_mass(6.0)
        after = plant.read_state()
        assert plant.payload_mass == 6.0
        # a mass change moves no body: the slider must not make the payload jump
        assert np.abs(after.x0 - before.x0).max() < 1e-9 and np.abs(after.v0 - before.v0).max() < 1e-9
        result = runner.run()
        plant.close()
        assert result.status.value == "completed", result.reason
        results[plant_type] = result.metrics
    assert results["analytic"]["tension_min_N"] > 0
    assert results["pybullet"]["pos_max_m"] > 0.3  # the case is not trivial
    assert results["analytic"]["pos_max_m"] == pytest.approx(results["pybullet"]["pos_max_m"], abs=5e-3)
    assert results["analytic"]["tension_min_N"] == pytest.approx(results["pybullet"]["tension_min_N"], rel=0.02)
