"""The bench's compiled loop does the runner's work: its log is the runner's, bit for bit.

`sandbox bench` reads the compiled loop's speed as what the closed loop would cost with all its
arithmetic in one compiled call per step (sandbox/bench/layers.py). That reading holds only if the
two compute the same thing: the same read-out, controller, disturbances, actuator clip, body
wrenches, divergence check and log row, in the same order, so that the physics they drive stays
identical step after step. One differing bit in any stage would grow into a different trajectory.
"""

from __future__ import annotations

import numpy as np
import pytest

from sandbox.api import make_runner
from sandbox.bench.layers import CompiledLoop
from tests.support.paths import SCENARIOS


@pytest.mark.parametrize("controller", ["baseline", "adaptive_neuro"])
def test_compiled_loop_log_equals_the_runners(controller):
    # circle: gusts on the payload and the quadrotors, so the disturbance path is exercised; 2.5 s is
    # more than one log chunk (1024 rows at 500 Hz), so stored chunks and the open one both compare.
    runner = make_runner(SCENARIOS / "circle.yaml", controller=controller, duration=2.5)
    compiled = CompiledLoop(make_runner(SCENARIOS / "circle.yaml", controller=controller, duration=2.5))
    with np.errstate(all="ignore"):
        while runner.step():
            pass
        while compiled.step():
            pass
    assert runner.status.value == "completed" and compiled.k == runner.k == 1250
    ours, theirs = runner.log.channels(), compiled.log.channels()
    assert ours.keys() == theirs.keys()
    for name, values in ours.items():
        assert np.array_equal(values, theirs[name]), name
    # not a trivially equal pair: the payload went round the circle, the gusts acted
    assert np.ptp(ours["x0"][:, 0]) > 0.1 and np.abs(ours["dist_quad_force"]).max() > 0.01


def test_compiled_loop_refuses_stages_it_does_not_cover():
    with pytest.raises(ValueError, match="ideal stages only"):
        CompiledLoop(make_runner(SCENARIOS / "realistic_hover.yaml", duration=0.1))
