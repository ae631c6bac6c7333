"""`sandbox bench --env`: environment steps per second, for one env and for one env per core
(gymnasium's AsyncVectorEnv, one process each), on the circle scenario in residual mode.

Each env steps the zero residual (the geometric controller alone) for `duration` simulated seconds
without a reset inside the timed window (the episode is made longer than the window), so the
figure is the cost of steps, not of building plants. The bare Runner's control steps per second
are timed in the same process, in turn with the env's, as the reference the env's overhead is read against.
"""

from __future__ import annotations

import os
import time
from functools import partial

import numpy as np

from sandbox.api import make_runner
from sandbox.envs.cable_transport import CableTransportEnv

SCENARIO = "circle.yaml"


CHUNK = 250  # control steps of one, then of the other, in turn (as sandbox/bench/closed_loop.py times its pair)


def _make(duration: float):
    return CableTransportEnv(SCENARIO, overrides={"duration_s": duration + 1.0, "rates.control_hz": 500})


def _single_rates(steps: int, duration: float) -> tuple[float, float]:
    """(bare Runner control steps/s, 1 env steps/s), timed in alternating chunks in one process, so
    a load that comes and goes on a shared machine slows both alike."""
    runner = make_runner(SCENARIO, duration=duration + 1.0, overrides={"rates.control_hz": 500})
    env = _make(duration)
    env.reset(seed=0)
    zero = np.zeros(env.action_space.shape, dtype=np.float32)
    clock = time.perf_counter
    spent = [0.0, 0.0]
    for start in range(0, steps, CHUNK):
        count = min(CHUNK, steps - start)
        t0 = clock()
        for _ in range(count):
            runner.step()
        t1 = clock()
        for _ in range(count):
            env.step(zero)
        spent[0] += t1 - t0
        spent[1] += clock() - t1
    runner.close()
    env.close()
    return steps / spent[0], steps / spent[1]


def _vector_rate(workers: int, steps: int, duration: float) -> float:
    import gymnasium as gym

    vec = gym.vector.AsyncVectorEnv([partial(_make, duration)] * workers)
    try:
        vec.reset(seed=list(range(workers)))
        assert vec.action_space.shape is not None  # a Box: the quadrotors' commands
        zero = np.zeros(vec.action_space.shape, dtype=np.float32)
        vec.step(zero)  # the workers' first step (page faults, caches) outside the window
        start = time.perf_counter()
        for _ in range(steps):
            vec.step(zero)
        elapsed = time.perf_counter() - start
    finally:
        vec.close()
    return workers * steps / elapsed


def env_benchmark(duration: float = 10.0, echo=print) -> dict:
    """Steps per second: the bare Runner, 1 env, and one env per core together (total)."""
    steps = int(round(duration * 500))
    cores = os.cpu_count() or 1
    runner, single = _single_rates(steps, duration)
    vector = _vector_rate(cores, steps, duration)
    figures = {"scenario": SCENARIO, "control_hz": 500, "steps": steps, "runner_steps_per_s": runner,
               "env_steps_per_s": single, "env_to_runner": single / runner, "workers": cores,
               "vector_env_steps_per_s": vector, "vector_per_worker_steps_per_s": vector / cores,
               "parallel_efficiency": vector / (cores * single)}
    echo(f"env, {SCENARIO}, residual mode (zero residual), {steps} steps of 1/500 s:")
    echo(f"  bare Runner            {runner:8.0f} control steps/s")
    echo(f"  1 env                  {single:8.0f} env steps/s ({single / runner:.2f} of the Runner's rate)")
    echo(f"  {cores} envs (AsyncVector) {vector:8.0f} env steps/s in total, {vector / cores:.0f} per worker "
         f"(parallel efficiency {figures['parallel_efficiency']:.2f})")
    return figures
