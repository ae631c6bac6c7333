"""`sandbox bench`: how fast the closed loop runs against bare physics, measured in one process.

Both figures come from the same world (the default 3-quadrotor circle scenario, 1 kHz physics,
500 Hz control, logging on), so their ratio is meaningful on any machine: bare physics steps the
plant with a held wrench applied before every physics step and runs no controller.
"""

from __future__ import annotations

import time
from pathlib import Path

from sandbox.api import make_runner

DEFAULT_SCENARIO = Path(__file__).resolve().parents[1] / "scenarios" / "circle.yaml"
RATES = {"rates.physics_hz": 1000, "rates.control_hz": 500}


def closed_loop(duration: float) -> dict:
    runner = make_runner(DEFAULT_SCENARIO, duration=duration, overrides=RATES)
    result = runner.run()
    runner.a.plant.close()
    split = result.timings.as_dict()
    per_step = {k.replace("_s", "_us_per_control_step"): v / result.steps * 1e6 for k, v in split.items()}
    return {"closed_loop_rtf": result.realtime_factor, "status": result.status.value,
            "split_fraction": {k.replace("_s", ""): v / result.wall_s for k, v in split.items()}, **per_step}


def bare_physics(duration: float) -> float:
    runner = make_runner(DEFAULT_SCENARIO, duration=duration, overrides=RATES)
    plant = runner.a.plant
    steps = runner.total_steps
    start = time.perf_counter()
    for _ in range(steps):  # the rest-state wrench stays held and is re-applied before every step
        plant.step(runner.substeps)
    wall = time.perf_counter() - start
    plant.close()
    return duration / wall


def run_benchmark(duration: float = 10.0, echo=print) -> dict:
    physics = bare_physics(duration)
    loop = closed_loop(duration)
    figures = {"closed_loop_rtf": loop["closed_loop_rtf"], "physics_rtf": physics,
               "ratio": loop["closed_loop_rtf"] / physics, "duration_s": duration, **{
                   k: v for k, v in loop.items() if k != "closed_loop_rtf"}}
    echo(f"scenario {DEFAULT_SCENARIO.name}: 3 quadrotors, 1000 Hz physics, 500 Hz control, logging on, "
         f"{duration:g} s simulated")
    echo(f"  closed loop   {figures['closed_loop_rtf']:6.2f} x real time")
    echo(f"  bare physics  {physics:6.2f} x real time")
    echo(f"  ratio         {figures['ratio']:6.2f}")
    echo("  time per control step (us):  " + ", ".join(
        f"{k.split('_us')[0]} {v:.1f}" for k, v in loop.items() if k.endswith("_us_per_control_step")))
    return figures


def solver_comparison(echo=print) -> list[dict]:
    """The evidence behind the default solver: rod stretch and cost per physics step for each
    solver, on the circle scenario's closed loop (1 kg) and with a 5 kg payload (group B's mass)."""
    rows = []
    for solver in ("dantzig", "pgs"):
        for mass in (1.0, 5.0):
            overrides = {**RATES, "plant.solver": solver, "payload.mass_kg": mass,
                         "controller.reference.payload_mass_kg": mass}
            runner = make_runner(DEFAULT_SCENARIO, duration=5.0, overrides=overrides)
            result = runner.run()
            runner.a.plant.close()
            physics_us = result.timings.physics / (result.steps * runner.substeps) * 1e6
            rows.append({"solver": solver, "payload_kg": mass, "status": result.status.value,
                         "stretch_max_mm": result.metrics["cable_stretch_max_mm"],
                         "pos_rms_m": result.metrics["pos_rms_m"], "physics_us_per_step": physics_us})
            echo(f"  {solver:8s} payload {mass:3.0f} kg: stretch max {rows[-1]['stretch_max_mm']:.2e} mm, "
                 f"pos rms {rows[-1]['pos_rms_m']:.4f} m, {physics_us:5.1f} us per physics step ({result.status.value})")
    return rows
