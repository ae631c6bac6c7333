"""The indi law cancels a step moment on one quadrotor, which the default law holds only as an
attitude error D / (J kR) (docs/reference/indi.md, "Bandwidth and margin")."""

from __future__ import annotations

import numpy as np
import pytest

from sandbox.config.load import scenario_of
from sandbox.core.tunables import NO_TUNABLES
from sandbox.run.assembly import assemble
from sandbox.run.runner import Runner
from tests.support.paths import SCENARIOS

STEP_AT_S = 1.0  # the start (the rest state's small mismatch with the command) has settled below 1e-4 rad by 0.7 s
MOMENT_NM = np.array([0.4, -0.3, 0.0])  # on quadrotor 0, its body frame: a quarter of what its rotors can give
SETTLE_S = 0.3  # the rejection time stated in the docs: about 3 (tau + 1.41 / omega_f), and the PD loop's return


class StepOnOneQuadrotor:
    """A Disturbances stage of the test's own (sandbox/core/protocols.py): a step moment on
    quadrotor 0 only, nothing else."""

    tunables = NO_TUNABLES

    def __init__(self, n: int):
        self.n = n
        self.scales = np.ones(4)

    def sample_rows(self, t: np.ndarray) -> np.ndarray:
        rows = np.zeros((t.shape[0], 6 + 6 * self.n))
        at = 6 + 3 * self.n  # the quadrotor moments follow the payload's wrench and the quadrotor forces
        rows[t >= STEP_AT_S, at:at + 3] = MOMENT_NM
        return rows


def attitude_error_after_the_step(law: str, actuation: str) -> tuple[float, float]:
    """(largest |e_R| of quadrotor 0 from SETTLE_S after the step to the end, J kR of the law)."""
    overrides = {"controller.attitude.law": law, "actuation.model": actuation, "duration_s": 2.0}
    assembly = assemble(scenario_of(SCENARIOS / "hover.yaml", overrides=overrides))
    assembly.disturbances = StepOnOneQuadrotor(assembly.scenario.quadrotors.count)
    runner = Runner(assembly)
    try:
        result = runner.run()
    finally:
        runner.close()
    assert result.status.value == "completed", result.reason
    assert runner.log is not None
    t, e_R = runner.log.channel("t"), runner.log.channel("e_Ri")[:, 0]
    late = t >= STEP_AT_S + SETTLE_S
    settled = (t >= STEP_AT_S - 0.1) & (t < STEP_AT_S)
    assert np.max(np.linalg.norm(e_R[settled], axis=1)) < 2e-4  # the start settled before the step
    att = assembly.scenario.controller.attitude
    return float(np.max(np.linalg.norm(e_R[late], axis=1))), float(assembly.quad.inertia_diag[0] * att.kR[0])


@pytest.mark.parametrize("actuation", ["wrench", "rotors"])
def test_indi_cancels_a_step_moment_that_the_default_law_holds_as_an_error(actuation):
    held, stiffness = attitude_error_after_the_step("tilt_prioritized", actuation)
    cancelled, _ = attitude_error_after_the_step("indi", actuation)
    static = float(np.linalg.norm(MOMENT_NM)) / stiffness  # D / (J kR), rad
    assert held > 0.5 * static  # the default law keeps the error a PD law must
    assert cancelled < 0.1 * static  # the indi law has removed it within SETTLE_S
