"""One run of a sweep: a plain function call, the same for the local process pool and a dask worker."""

from __future__ import annotations

import json
from pathlib import Path


def run_one(task: dict) -> dict:
    """task: {run_id, base, overrides, out}. Runs one simulation, writes out/log.npz + metrics.json,
    returns the metrics.json content. A run that raises is returned (and written) with status "error"."""
    out = Path(task["out"])
    try:
        from sandbox.api import simulate

        simulate(task["base"], overrides=task["overrides"], out=out)
        return json.loads((out / "metrics.json").read_text())
    except Exception as exc:  # recorded, the sweep goes on
        reason = " ".join(f"{type(exc).__name__}: {exc}".split())[:500]
        summary = {"status": "error", "reason": reason}
        out.mkdir(parents=True, exist_ok=True)
        (out / "metrics.json").write_text(json.dumps(summary, indent=2) + "\n")
        return summary
