"""The short user API (RotorPy-style): a scenario in, a finished run out.

    from sandbox.api import simulate
    result, runner = simulate("scenarios/circle.yaml", controller="baseline", out="runs/circle")
    print(result.status, result.metrics["pos_rms_m"])
    channels = runner.log.channels()          # every logged channel as numpy arrays

It works from any folder: a scenario path not found from the current folder is looked up in the
repository, then in its scenarios/ ("circle.yaml"), and the URDF models always come from urdf/.
"""

from __future__ import annotations

from pathlib import Path

from sandbox.run.assembly import assemble
from sandbox.config.load import scenario_of
from sandbox.run.runner import RunResult, Runner


def make_runner(scenario, controller: str | None = None, duration: float | None = None, seed: int | None = None,
                overrides: dict | None = None, log_keep_s: float | None = None) -> Runner:
    """A Runner ready to `run()` or `step()`; the arguments are those of `simulate`. log_keep_s
    keeps only the last seconds of the log (the web app's open-ended runs); None keeps it all."""
    return Runner(assemble(scenario_of(scenario, controller, duration, seed, overrides)), log_keep_s=log_keep_s)


def simulate(scenario, controller=None, duration=None, seed=None, out: str | Path | None = None,
             progress=None, overrides=None) -> tuple[RunResult, Runner]:
    """Run one scenario to its end and return (result, runner).

    scenario: a YAML path (looked up as the module docstring says), a mapping of scenario fields,
        or an already validated Scenario. The file is validated as written, then with the overrides.
    controller, duration, seed: override controller.name, duration_s (simulated seconds) and seed.
    overrides: more dotted fields, e.g. {"payload.mass_kg": 5.0, "plant.type": "analytic"}.
    out: a folder to write log.npz and metrics.json into (as `sandbox run` does); None writes nothing.
    progress: called as progress(k, total) with the control step count while running.

    result.status is completed, diverged or stopped (result.reason says why); result.metrics holds
    what metrics.json holds. runner.log.channels() gives every logged channel as numpy arrays.
    Bad input raises sandbox.core.errors.ConfigError naming the field. The plant is closed on return.
    """
    runner = make_runner(scenario, controller, duration, seed, overrides)
    try:
        result = runner.run(progress=progress)
        if out is not None:
            result = runner.save(Path(out))
    finally:
        runner.close()
    return result, runner
