"""The compiled per-step path against the same source run as plain Python (NUMBA_DISABLE_JIT=1):
the readable reference and the kernels must fly the same run. Both controllers, on
circle with the bounded allocation's QP forced active by a low cone, for 0.2 s (100 control
steps): every logged channel agrees to 1e-9 of its size (LLVM may contract a multiply-add, so
the two are not bit-identical; a wrong kernel differs by far more)."""

import os
import subprocess
import sys

import numpy as np
import pytest

from sandbox.api import simulate
from sandbox.run.log import read_log
from tests.support.paths import REPO, SCENARIOS

# A 20 deg cone on 30 deg cables: the allocation's bounds are active on every step, so the QP runs too.
OVERRIDES = {"controller.allocation.max_cable_angle_deg": 20.0}
UNCOMPILED = """
import sys
from sandbox.api import simulate
simulate(sys.argv[1], controller=sys.argv[2], duration=0.2, out=sys.argv[3],
         overrides={"controller.allocation.max_cable_angle_deg": 20.0})
"""


@pytest.mark.parametrize("controller", ["baseline", "adaptive_neuro"])
def test_uncompiled_source_flies_the_compiled_run(controller, tmp_path):
    _, runner = simulate(SCENARIOS / "circle.yaml", controller=controller, duration=0.2, overrides=OVERRIDES)
    compiled = runner.log.channels()
    env = {**os.environ, "NUMBA_DISABLE_JIT": "1", "PYTHONPATH": str(REPO)}
    subprocess.run([sys.executable, "-c", UNCOMPILED, str(SCENARIOS / "circle.yaml"), controller, str(tmp_path)],
                   check=True, env=env, cwd=REPO, timeout=300)
    plain = read_log(tmp_path / "log.npz")[0]
    assert compiled["allocation_bounded"].min() == 1.0  # the QP ran on every step
    for name, values in compiled.items():
        scale = max(1.0, float(np.max(np.abs(values))))
        np.testing.assert_allclose(plain[name], values, rtol=0, atol=1e-9 * scale, err_msg=name)
