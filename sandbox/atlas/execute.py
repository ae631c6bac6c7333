"""Run an atlas on the sweep machinery (local pool or dask, resumable), then write cells.csv and the maps."""

from __future__ import annotations

import json
import os
import time
from pathlib import Path

from sandbox.atlas.cells import cell_rows, grids, write_cells
from sandbox.atlas.spec import Atlas
from sandbox.atlas.worker import run_metrics_only
from sandbox.core.errors import ConfigError
from sandbox.sweep import run_sweep
from sandbox.sweep.results import read_table


def _cpu_seconds(out: Path, atlas: Atlas) -> list[float]:
    """cpu_s of every finished run, from its metrics.json (also those a resumed atlas did not run again)."""
    found = []
    for run in atlas.sweep.runs:
        path = out / "runs" / run.run_id / "metrics.json"
        if path.is_file():
            cpu = json.loads(path.read_text()).get("cpu_s")
            if cpu is not None:
                found.append(float(cpu))
    return found


def run_atlas(atlas: Atlas, out: str | Path, workers: int | None = None, resume: bool = False,
              scheduler: str | None = None, progress: bool = True, run_fn=run_metrics_only, plot: bool = True) -> dict:
    """Returns the counts, the paths written, and the cost: {"total", "ran", "skipped", "statuses",
    "cells", "figures", "regions": {controller: cells with at least half the seeds completed},
    "cpu_s": [per finished run], "wall_s", "workers"}."""
    out = Path(out)
    if (out / "manifest.json").is_file() and not resume:
        raise ConfigError("--out", f"{out} already holds an atlas; pass --resume to finish it or choose another folder")
    out.mkdir(parents=True, exist_ok=True)
    (out / "atlas.json").write_text(json.dumps(atlas.as_dict(), indent=2) + "\n")
    start = time.perf_counter()
    done = run_sweep(atlas.sweep, out, workers=workers, resume=resume, scheduler=scheduler, run_fn=run_fn,
                     progress=progress, plot=False)
    wall = time.perf_counter() - start
    rows = cell_rows(atlas, read_table(out / "results.csv"))
    cells = write_cells(out / "cells.csv", atlas, rows)
    figures = []
    if plot:
        from sandbox.atlas.plot import write_atlas_figure

        figures = write_atlas_figure(out, atlas, rows)
    g = grids(atlas, rows)
    local = max(1, min(workers or os.cpu_count() or 1, done["ran"])) if done["ran"] else 0
    return {**{k: done[k] for k in ("total", "ran", "skipped", "statuses")}, "cells": cells, "figures": figures,
            "regions": {name: int((grid.completed >= 0.5).sum()) for name, grid in g.items()},
            "n_cells": len(atlas.axes[0].values) * len(atlas.axes[1].values),
            "cpu_s": _cpu_seconds(out, atlas), "wall_s": wall, "workers": None if scheduler else local}
