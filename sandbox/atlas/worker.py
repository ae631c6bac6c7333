"""One atlas run: metrics only, no log.npz (an atlas has hundreds of runs; a 20 s run's log is ~10 MB).

The same plain function for the local process pool and a dask worker (`run_sweep(run_fn=...)`). The
log stays in memory for the run, since the metrics are computed from it (sandbox/run/metrics.py), and is
dropped with the process: only DIR/runs/<run_id>/metrics.json is written.
"""

from __future__ import annotations

import json
import os
import time
from pathlib import Path

import msgspec


def _write_atomically(path: Path, summary: dict) -> None:
    """A run killed mid-write must leave no half metrics.json, which --resume would take as done."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".json.tmp")
    tmp.write_bytes(msgspec.json.format(msgspec.json.encode(summary), indent=2) + b"\n")
    os.replace(tmp, path)


def run_metrics_only(task: dict) -> dict:
    """task: {run_id, base, overrides, out} as the sweep machinery gives it. Returns (and writes as
    out/metrics.json) what `sandbox run` puts in metrics.json, less the final estimates, plus cpu_s:
    the process CPU time of building and running the simulation (not the process start-up)."""
    out = Path(task["out"])
    cpu0 = time.process_time()
    try:
        from sandbox.api import make_runner

        runner = make_runner(task["base"], overrides=task["overrides"])
        try:
            result = runner.run()
        finally:
            runner.close()
        s = runner.scenario
        summary = {"status": result.status.value, "reason": result.reason, "t_end": result.t_end,
                   "controller": s.controller.name, "scenario": s.name, "seed": s.seed, **result.metrics,
                   "wall_s": result.wall_s, "realtime_factor": result.realtime_factor}
    except Exception as exc:  # recorded, the atlas goes on
        summary = {"status": "error", "reason": " ".join(f"{type(exc).__name__}: {exc}".split())[:500]}
    summary["cpu_s"] = time.process_time() - cpu0
    summary = json.loads(msgspec.json.encode(summary))  # plain JSON types, as read back on --resume
    _write_atomically(out / "metrics.json", summary)
    return summary
