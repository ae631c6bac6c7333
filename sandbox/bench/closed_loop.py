"""`sandbox bench`: how fast the closed loop runs against bare physics, measured in one process.

Both figures come from the same world (the default 3-quadrotor circle scenario, 1 kHz physics,
500 Hz control, logging on), so their ratio is meaningful on any machine: bare physics steps the
plant with a held wrench applied before every physics step and runs no controller. Beside them run
three reference layers that each leave something out (the API floor, the core loop, the compiled
loop: sandbox/bench/layers.py), so the gap can be read part by part. All are timed in alternating
chunks of control steps within one pass, so a load that comes and goes on a shared machine slows
them alike and the ratios stay put; docs/results/performance.md reads the figures.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import numpy as np

from sandbox.api import make_runner
from sandbox.bench.layers import CompiledLoop, api_floor, core_loop
from sandbox.references import reference_rows
from sandbox.run.schedule import BLOCK_STEPS

DEFAULT_SCENARIO = Path(__file__).resolve().parents[2] / "scenarios" / "circle.yaml"
RATES = {"rates.physics_hz": 1000, "rates.control_hz": 500}


SECTIONS = ("physics", "readout", "controller", "logging")
SECTION_NOTES = {"physics": "plant.step: wrench re-applied + stepSimulation, per physics step",
                 "readout": "block refill (references, disturbances), reference row, plant.read_state",
                 "controller": "controller.update",
                 "logging": "disturbance row, actuator, body wrenches, plant.apply, divergence check, log row"}


LAYERS = ("api_floor", "core_loop", "compiled_loop")  # sandbox/bench/layers.py
CHUNK_STEPS = 250  # control steps of one, then of the other, in turn


def measure(duration: float, chunk: int = CHUNK_STEPS) -> dict:
    """One pass: the closed loop, bare physics and the three reference layers of the same world
    (sandbox/bench/layers.py), `duration` simulated seconds each, timed in alternating chunks of
    `chunk` control steps."""
    loop_runner, bare_runner, floor_runner, core_runner, compiled_runner = (
        make_runner(DEFAULT_SCENARIO, duration=duration, overrides=RATES) for _ in range(5))
    plant, substeps = bare_runner.plant, bare_runner.substeps
    compiled = CompiledLoop(compiled_runner)
    layers = {"api_floor": api_floor(floor_runner), "core_loop": core_loop(core_runner), "compiled_loop": compiled.step}
    clock = time.perf_counter
    loop_wall = bare_wall = 0.0
    layer_wall = dict.fromkeys(layers, 0.0)
    bare_steps = 0
    running = True
    with np.errstate(all="ignore"):  # as in Runner.run
        while running:
            start = clock()
            for _ in range(chunk):
                if not loop_runner.step():
                    running = False
                    break
            loop_wall += clock() - start
            todo = min(chunk, bare_runner.total_steps - bare_steps)
            start = clock()
            for _ in range(todo):  # the rest-state wrench stays held and is re-applied before every step
                plant.step(substeps)
            bare_wall += clock() - start
            for name, one_step in layers.items():
                start = clock()
                for _ in range(todo):
                    one_step()
                layer_wall[name] += clock() - start
            bare_steps += todo
    # The 1000-step blocks of references and disturbances each loop samples: their cost per step.
    times = np.arange(BLOCK_STEPS) * loop_runner.control_dt
    start = clock()
    reference_rows(loop_runner.schedule.trajectory, times)
    references_s = clock() - start
    loop_runner.schedule.disturbances.sample_rows(times)
    disturbances_s = clock() - start - references_s
    for runner in (loop_runner, bare_runner, floor_runner, core_runner, compiled_runner):
        runner.close()
    steps = loop_runner.k
    split = loop_runner.timings.as_dict()
    per_step = {k.replace("_s", "_us_per_control_step"): v / steps * 1e6 for k, v in split.items()}
    simulated = bare_steps * bare_runner.control_dt
    loop_rtf = steps * loop_runner.control_dt / loop_wall
    bare_rtf = simulated / bare_wall
    figures = {"closed_loop_rtf": loop_rtf, "physics_rtf": bare_rtf, "ratio": loop_rtf / bare_rtf,
               "status": loop_runner.status.value, "compiled_loop_completed": compiled.k == compiled.total_steps,
               "total_us_per_control_step": loop_wall / steps * 1e6,
               "split_fraction": {k.replace("_s", ""): v / loop_wall for k, v in split.items()}, **per_step,
               "bare_physics_us_per_control_step": bare_wall / bare_steps * 1e6,
               "bare_physics_us_per_physics_step": bare_wall / (bare_steps * substeps) * 1e6,
               "reference_block_us_per_control_step": references_s / BLOCK_STEPS * 1e6,
               "disturbance_block_us_per_control_step": disturbances_s / BLOCK_STEPS * 1e6}
    for name, wall in layer_wall.items():
        figures[f"{name}_rtf"] = simulated / wall
        figures[f"{name}_ratio"] = simulated / wall / bare_rtf
        figures[f"{name}_us_per_control_step"] = wall / bare_steps * 1e6
    return figures


def run_benchmark(duration: float = 10.0, echo=print, repeats: int = 3) -> dict:
    """`repeats` passes of `measure` in this process. The machine may be shared, so a slower pass
    measures its load: the real-time factors are the fastest of the passes, the ratio is theirs, and
    the split is that of the fastest closed-loop pass; each reference layer likewise (its fastest pass
    against the fastest bare physics)."""
    control_hz, physics_hz = RATES["rates.control_hz"], RATES["rates.physics_hz"]
    substeps = physics_hz // control_hz
    measure(0.02)  # loads (or, the first time, compiles) every kernel, the compiled loop's too
    passes = [measure(duration) for _ in range(max(int(repeats), 1))]
    best = max(passes, key=lambda run: run["closed_loop_rtf"])
    bare = max(passes, key=lambda run: run["physics_rtf"])
    figures = {**best, "physics_rtf": bare["physics_rtf"], "ratio": best["closed_loop_rtf"] / bare["physics_rtf"],
               "bare_physics_us_per_control_step": bare["bare_physics_us_per_control_step"],
               "bare_physics_us_per_physics_step": bare["bare_physics_us_per_physics_step"],
               "duration_s": duration, "repeats": len(passes),
               "passes": [{k: run[k] for k in ("closed_loop_rtf", "physics_rtf", "ratio")} for run in passes]}
    for layer in LAYERS:  # each layer's fastest pass against the fastest bare physics, as the headline ratio
        fastest = max(passes, key=lambda run: run[f"{layer}_rtf"])
        figures[f"{layer}_rtf"] = fastest[f"{layer}_rtf"]
        figures[f"{layer}_ratio"] = fastest[f"{layer}_rtf"] / bare["physics_rtf"]
        figures[f"{layer}_us_per_control_step"] = fastest[f"{layer}_us_per_control_step"]
    best = figures
    total, bare_us = best["total_us_per_control_step"], best["bare_physics_us_per_control_step"]
    us = {name: best[f"{name}_us_per_control_step"] for name in SECTIONS}
    echo(f"scenario {DEFAULT_SCENARIO.name}: 3 quadrotors, {physics_hz} Hz physics, {control_hz} Hz control, "
         f"logging on, {duration:g} s simulated; fastest of {len(passes)} passes")
    echo(f"  closed loop   {best['closed_loop_rtf']:6.2f} x real time   ({total:6.1f} us per control step)")
    echo(f"  bare physics  {best['physics_rtf']:6.2f} x real time   ({bare_us:6.1f} us per control step = {substeps} x "
         f"{bare_us / substeps:.1f} us per physics step)")
    echo(f"  ratio         {best['ratio']:6.2f}   (each pass: " + ", ".join(
        f"{run['closed_loop_rtf']:.2f} / {run['physics_rtf']:.2f} = {run['ratio']:.2f}" for run in passes) + ")")
    floor_us = best["api_floor_us_per_control_step"]
    echo(f"  API floor     {best['api_floor_rtf']:6.2f} x real time   ({floor_us:6.1f} us per control step): physics + "
         f"only the PyBullet calls of the read-out, no Python around them")
    echo(f"  ratio ceiling {best['api_floor_ratio']:6.2f}   (floor / bare physics: what a controller, read-out and log "
         f"costing nothing would reach; 0.5 leaves {2 * bare_us - floor_us:.1f} us per step for all of them)")
    core_us = best["core_loop_us_per_control_step"]
    echo(f"  core loop     {best['core_loop_rtf']:6.2f} x real time   ({core_us:6.1f} us per control step): "
         f"read-out, reference row, controller, its command held; no disturbances, actuator, check or log")
    echo(f"  core ratio    {best['core_loop_ratio']:6.2f}   (core loop / bare physics; 0.4 leaves "
         f"{2.5 * bare_us - core_us:.1f} us per step for the rest, which takes {total - core_us:.1f} in the closed loop)")
    echo(f"                (of the rest: sampling the references {best['reference_block_us_per_control_step']:.1f} us "
         f"and the disturbances {best['disturbance_block_us_per_control_step']:.1f} us per step, in blocks of "
         f"{BLOCK_STEPS})")
    compiled_us = best["compiled_loop_us_per_control_step"]
    echo(f"  compiled loop {best['compiled_loop_rtf']:6.2f} x real time   ({compiled_us:6.1f} us per control step): "
         f"the closed loop's work, one compiled call per step between the PyBullet calls (same log)")
    echo(f"  compiled ratio{best['compiled_loop_ratio']:6.2f}   (compiled loop / bare physics; the runner's glue "
         f"between the stages' kernels costs {total - compiled_us:.1f} us per step)")
    echo("  time per control step (us):  " + ", ".join(f"{name} {us[name]:.1f}" for name in SECTIONS))
    echo("  closed loop per control step:")
    for name in SECTIONS:
        echo(f"    {name:10s} {us[name]:6.1f} us  {us[name] / total:4.0%}   {SECTION_NOTES[name]}")
    other = total - sum(us.values())
    echo(f"    {'other':10s} {other:6.1f} us  {other / total:4.0%}   step() bookkeeping outside the four sections")
    echo(f"    (physics in the loop: {us['physics'] / bare_us:.2f} x bare physics per control step; the scenario's "
         f"payload disturbance adds a wrench, and the controller's work evicts the caches)")
    return figures


def realistic_comparison(duration: float = 10.0, chunk: int = CHUNK_STEPS, echo=print) -> dict:
    """The realistic stages beside the ideal ones: realistic_hover.yaml (rotors, drag, wind, motion
    capture, IMUs, the filter) and hover.yaml (every stage ideal), stepped in alternating chunks in
    this process, `duration` simulated seconds each."""
    folder = DEFAULT_SCENARIO.parent
    runners = {name: make_runner(folder / f"{name}.yaml", duration=duration, overrides=RATES)
               for name in ("hover", "realistic_hover")}
    wall = dict.fromkeys(runners, 0.0)
    clock = time.perf_counter
    with np.errstate(all="ignore"):
        while any(r.k < r.total_steps for r in runners.values()):
            for name, runner in runners.items():
                start = clock()
                for _ in range(chunk):
                    if runner.k >= runner.total_steps or not runner.step():
                        break
                wall[name] += clock() - start
    out: dict[str, dict[str, Any]] = {}
    for name, runner in runners.items():
        runner.close()
        steps = max(runner.k, 1)
        out[name] = {"rtf": runner.k * runner.control_dt / wall[name], "us_per_control_step": wall[name] / steps * 1e6,
                     "status": runner.status.value,
                     **{k.replace("_s", "_us"): v / steps * 1e6 for k, v in runner.timings.as_dict().items()}}
    ideal, real = out["hover"], out["realistic_hover"]
    echo(f"realistic stages beside ideal ones (hover, {duration:g} s simulated each, same process):")
    for label, f in (("ideal stages   ", ideal), ("realistic      ", real)):
        echo(f"  {label}{f['rtf']:6.2f} x real time   ({f['us_per_control_step']:6.1f} us per control step: " +
             ", ".join(f"{name} {f[name + '_us']:.1f}" for name in SECTIONS) + ")")
    echo(f"  realistic / ideal cost per step {real['us_per_control_step'] / ideal['us_per_control_step']:.2f}")
    return out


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
            runner.close()
            physics_us = result.timings.physics / (result.steps * runner.substeps) * 1e6
            rows.append({"solver": solver, "payload_kg": mass, "status": result.status.value,
                         "stretch_max_mm": result.metrics["cable_stretch_max_mm"],
                         "pos_rms_m": result.metrics["pos_rms_m"], "physics_us_per_step": physics_us})
            echo(f"  {solver:8s} payload {mass:3.0f} kg: stretch max {rows[-1]['stretch_max_mm']:.2e} mm, "
                 f"pos rms {rows[-1]['pos_rms_m']:.4f} m, {physics_us:5.1f} us per physics step ({result.status.value})")
    return rows


def scale_benchmark(duration: float = 5.0, sweep_runs: int = 6, sweep_duration: float = 10.0, echo=print) -> dict:
    """How cost grows with the number of quadrotors, and how well a sweep uses the cores.

    Closed-loop real-time factor of the circle scenario for n = 3, 6, 12; then the same sweep of
    `sweep_runs` seeds run with 1 worker and with one worker per core (the same process-per-run
    path `sandbox sweep` takes). Parallel efficiency = (t_1 / t_all) / cores."""
    import os
    import tempfile

    from sandbox.sweep.execute import run_sweep
    from sandbox.sweep.spec import load_sweep

    figures: dict = {"closed_loop_rtf": {}, "wall_s_per_sim_s": {}}
    for n in (3, 6, 12):
        runner = make_runner(DEFAULT_SCENARIO, duration=duration, overrides={**RATES, "quadrotors.count": n})
        result = runner.run()
        runner.close()
        figures["closed_loop_rtf"][n] = result.realtime_factor
        figures["wall_s_per_sim_s"][n] = 1.0 / result.realtime_factor
        echo(f"  n = {n:2d}: closed loop {result.realtime_factor:5.2f} x real time ({result.status.value})")
    cost = figures["wall_s_per_sim_s"]
    figures["cost_growth_3_to_12"] = cost[12] / cost[3]  # linear growth would be 12 / 3 = 4
    echo(f"  cost per simulated second, n = 12 vs n = 3: {figures['cost_growth_3_to_12']:.2f} x "
         f"(linear would be 4.00; target: no faster than linear) "
         f"{'met' if figures['cost_growth_3_to_12'] <= 4.0 else 'not met'}")

    cores = os.cpu_count() or 1
    sweep = load_sweep({"name": "bench_scale", "base": str(DEFAULT_SCENARIO), "duration_s": sweep_duration,
                        "axes": [{"field": "seed", "range": [0, sweep_runs]}]})
    walls = {}
    with tempfile.TemporaryDirectory() as tmp:
        for workers in (1, cores):
            start = time.perf_counter()
            run_sweep(sweep, Path(tmp) / f"w{workers}", workers=workers, progress=False, plot=False)
            walls[workers] = time.perf_counter() - start
    efficiency = (walls[1] / walls[cores]) / cores
    figures.update({"sweep_runs": sweep_runs, "cores": cores, "sweep_wall_s_1": walls[1],
                    "sweep_wall_s_all": walls[cores], "sweep_runs_per_s_1": sweep_runs / walls[1],
                    "sweep_runs_per_s_all": sweep_runs / walls[cores], "parallel_efficiency": efficiency})
    echo(f"  sweep of {sweep_runs} runs x {sweep_duration:g} s: 1 worker {walls[1]:.1f} s, {cores} workers "
         f"{walls[cores]:.1f} s -> parallel efficiency {efficiency:.2f} (target >= 0.85) "
         f"{'met' if efficiency >= 0.85 else 'not met'}")
    return figures
