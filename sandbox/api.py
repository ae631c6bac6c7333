"""The short user API (RotorPy-style): a scenario in, a finished run out.

    from sandbox.api import simulate
    result, runner = simulate("scenarios/circle.yaml", controller="baseline", out="runs/circle")
    print(result.status, result.metrics["pos_rms_m"])
    channels = runner.log.channels()          # every logged channel as numpy arrays
"""

from __future__ import annotations

from pathlib import Path

from sandbox.build import assemble
from sandbox.config.load import load_scenario
from sandbox.runner import RunResult, Runner


def make_runner(scenario, controller: str | None = None, duration: float | None = None, seed: int | None = None,
                overrides: dict | None = None, log_keep_s: float | None = None) -> Runner:
    """scenario: a path, a mapping, or an already validated Scenario."""
    merged = dict(overrides or {})
    if controller is not None:
        merged["controller.name"] = controller
    if seed is not None:
        merged["seed"] = seed
    if duration is not None:
        merged["duration_s"] = duration
    s = scenario if hasattr(scenario, "controller") and not merged else load_scenario(
        scenario if not hasattr(scenario, "controller") else _as_dict(scenario), merged)
    return Runner(assemble(s), log_keep_s=log_keep_s)


def simulate(scenario, controller=None, duration=None, seed=None, out: str | Path | None = None,
             progress=None, overrides=None) -> tuple[RunResult, Runner]:
    runner = make_runner(scenario, controller, duration, seed, overrides)
    try:
        result = runner.run(progress=progress)
        if out is not None:
            result = runner.save(Path(out))
    finally:
        runner.a.plant.close()
    return result, runner


def _as_dict(scenario) -> dict:
    import msgspec

    return msgspec.to_builtins(scenario)
