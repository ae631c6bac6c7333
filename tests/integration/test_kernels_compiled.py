"""Every compiled kernel against its own source run as plain Python, one kernel at a time.

A subprocess runs short closed-loop simulations with NUMBA_DISABLE_JIT=1, where each kernel is a plain
function that its callers look up by name, so a recorder in place of every kernel sees every call,
the inner ones too. It keeps 200 calls per kernel, drawn evenly from the run by reservoir sampling
(fixed seed): the inputs before the call, and the in-place outputs and the return value after it.
This process then calls the compiled kernel on a copy of each recorded input and asserts the same
outputs to 1e-12 of their size. The runs cover both controllers with the bounded allocation's QP
active, the paper's group B with its disturbances, and hover with every realistic stage (rotors,
motion capture and the Kalman filter, drag, turbulence, a gust and downwash).
"""

from __future__ import annotations

import copy
import importlib
import os
import pickle
import pkgutil
import subprocess
import sys

import numpy as np
import pytest
from numba.core.registry import CPUDispatcher

import sandbox
from tests.support.paths import REPO

CALLS = 200
TOLERANCE = 1e-12
LARGE_BYTES = 1 << 18  # calls whose arguments hold more (the log row's whole table) are left to
# tests/integration/test_compiled_reference.py, which flies the whole loop both ways

NOT_HERE = {
    "sandbox.run.kernels.write_row": "its argument is the log's whole chunk (LARGE_BYTES); "
                                        "tests/integration/test_compiled_reference.py flies the loop both ways",
    "sandbox.bench.layers.compiled_step": "the bench's compiled loop; its arguments hold the log's whole chunk "
                                          "(LARGE_BYTES); tests/integration/test_bench_layers.py matches its log "
                                          "to the runner's",
    "sandbox.aero.wind._wind_kernel": "off the per-step path: WindField.sample, for plots and tests",
    "sandbox.envs.reward.clip_action": "the learning environments' step (tests/integration/test_envs.py)",
    "sandbox.envs.reward.step_costs": "the learning environments' step (tests/integration/test_envs.py)",
    "sandbox.actuation.kernels.speed_step": "rotor speeds as the action of a learning environment",
}

RECORD = r"""
import copy, importlib, pickle, sys
import numpy as np

kernels = pickle.load(open(sys.argv[1], "rb"))
LIMIT, LARGE = int(sys.argv[3]), int(sys.argv[4])
rng = np.random.default_rng(0)
seen = {}     # kernel -> calls so far
kept = {}     # kernel -> [(args before, args after, result)]


def size(value):
    if isinstance(value, np.ndarray):
        return value.nbytes
    if isinstance(value, (tuple, list)):
        return sum(size(v) for v in value)
    return 8


def recorder(key, f):
    def call(*args):
        before = copy.deepcopy(args) if size(args) <= LARGE else None
        result = f(*args)
        if before is None:
            return result
        k = seen[key] = seen.get(key, 0) + 1
        bucket = kept.setdefault(key, [])
        entry = (before, copy.deepcopy(args), copy.deepcopy(result))
        if len(bucket) < LIMIT:
            bucket.append(entry)
        else:
            j = int(rng.integers(0, k))
            if j < LIMIT:
                bucket[j] = entry
        return result
    return call


modules = {name: importlib.import_module(name) for name in sorted({m for m, _ in kernels})}
for mod_name, fn_name in kernels:
    f = getattr(modules[mod_name], fn_name)
    wrapped = recorder((mod_name, fn_name), f)
    for other in list(sys.modules.values()):  # every module that imported it by name
        if getattr(other, "__name__", "").startswith("sandbox") and vars(other).get(fn_name) is f:
            setattr(other, fn_name, wrapped)

from sandbox.api import simulate

runs = [
    ("circle.yaml", "baseline", {"controller.allocation.max_cable_angle_deg": 20.0}),
    ("circle.yaml", "adaptive_neuro", {"controller.allocation.max_cable_angle_deg": 20.0}),
    ("paper_group_b_cable.yaml", "adaptive_neuro", {}),
    ("circle.yaml", "adaptive_neuro", {"controller.attitude.max_axis_rate": 2.0,
                                       "controller.cable.max_direction_rate": 1.0}),
    ("circle.yaml", "adaptive_neuro", {"plant.type": "payload_only"}),
    ("hover.yaml", "adaptive_neuro", {
        "actuation.model": "rotors", "sensing.model": "mocap_gyro", "estimation.model": "filter",
        "aerodynamics.enabled": True, "aerodynamics.downwash.enabled": True, "wind.mean_mps": [2.0, 0.5, 0.0],
        "wind.turbulence.intensity": "light",
        "wind.gusts": [{"start_s": 0.05, "duration_s": 0.1, "velocity_mps": [0.0, 1.0, 0.0]}]}),
    ("figure8.yaml", "baseline", {"sensing.model": "mocap_imu", "estimation.model": "filter"}),
    ("circle.yaml", "baseline", {"controller.attitude.law": "indi", "controller.attitude.indi.force": True}),
    ("circle.yaml", "adaptive_neuro", {"controller.attitude.law": "indi", "controller.attitude.indi.force": True,
                                       "actuation.model": "rotors", "sensing.rotor_speeds.enabled": True}),
]
for scenario, controller, overrides in runs:
    simulate("scenarios/" + scenario, controller=controller, duration=0.1, overrides=overrides)
pickle.dump(kept, open(sys.argv[2], "wb"))
"""


def _kernels() -> list[tuple[str, str]]:
    """(module, name) of every compiled kernel in the package, where it is defined."""
    for info in pkgutil.walk_packages(sandbox.__path__, "sandbox."):
        if not info.name.startswith("sandbox.envs"):  # gymnasium is an optional extra
            importlib.import_module(info.name)
    found = set()
    for name, module in list(sys.modules.items()):
        if name.startswith("sandbox"):
            for value in vars(module).values():
                if isinstance(value, CPUDispatcher):
                    found.add((value.py_func.__module__, value.py_func.__name__))
    return sorted(found)


def _close(got, want, where: str) -> None:
    if isinstance(want, np.ndarray):
        scale = max(1.0, float(np.max(np.abs(want[np.isfinite(want)]), initial=0.0)))
        np.testing.assert_allclose(got, want, rtol=0, atol=TOLERANCE * scale, err_msg=where)
    elif isinstance(want, (tuple, list)):
        assert len(got) == len(want), where
        for i, (g, w) in enumerate(zip(got, want)):
            _close(g, w, f"{where}[{i}]")
    elif isinstance(want, (float, np.floating)):
        assert abs(got - want) <= TOLERANCE * max(1.0, abs(want)) or (np.isnan(got) and np.isnan(want)), where
    else:
        assert got == want, where


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    kernels = _kernels()
    folder = tmp_path_factory.mktemp("kernels")
    pickle.dump(kernels, open(folder / "kernels.pkl", "wb"))
    env = {**os.environ, "NUMBA_DISABLE_JIT": "1", "PYTHONPATH": str(REPO)}
    subprocess.run([sys.executable, "-c", RECORD, str(folder / "kernels.pkl"), str(folder / "calls.pkl"),
                    str(CALLS), str(LARGE_BYTES)], check=True, env=env, cwd=REPO, timeout=600)
    return kernels, pickle.load(open(folder / "calls.pkl", "rb"))


def test_every_compiled_kernel_gives_what_its_source_gives_as_plain_python(recorded):
    kernels, calls = recorded
    checked = 0
    for (module, name), entries in sorted(calls.items()):
        compiled = getattr(importlib.import_module(module), name)
        for k, (before, after, result) in enumerate(entries):
            args = copy.deepcopy(before)
            got = compiled(*args)
            _close(got, result, f"{module}.{name} call {k}: return")
            _close(args, after, f"{module}.{name} call {k}: outputs")
            checked += 1
    # Every kernel is checked but those named here, each for its reason; a new kernel must be reached.
    missing = {f"{m}.{n}" for m, n in set(kernels) - set(calls)}
    assert missing == set(NOT_HERE), sorted(missing ^ set(NOT_HERE))
    assert checked >= CALLS * (len(kernels) - len(NOT_HERE)) // 2, checked
