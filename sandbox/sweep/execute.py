"""Run a sweep: the missing runs on a local spawn process pool (one fresh process per run) or on a
dask.distributed cluster; DIR/results.csv grows run by run; DIR/manifest.json names every run."""

from __future__ import annotations

import json
import os
import shutil
from collections.abc import Iterator
from concurrent.futures import ProcessPoolExecutor, as_completed
from multiprocessing import get_context
from pathlib import Path
from typing import Any

from sandbox.core.errors import ConfigError
from sandbox.sweep.results import ResultsTable, make_row, read_run_ids
from sandbox.sweep.spec import Sweep
from sandbox.sweep.worker import run_one


# (task, its finished future): a concurrent.futures or a dask.distributed one, each with .result().
Finished = Iterator[tuple[dict, Any]]

RUN_INPUTS = ("base", "duration_s", "set", "tied", "runs")  # what --resume must find unchanged in DIR/manifest.json


def _plain(value):
    return json.loads(json.dumps(value))


def _prepare(sweep: Sweep, out: Path, resume: bool) -> tuple[ResultsTable, list]:
    """Check the folder, write the manifest, rebuild results.csv from the finished runs; the runs to do."""
    out.mkdir(parents=True, exist_ok=True)
    manifest_path = out / "manifest.json"
    manifest = _plain(sweep.manifest())
    if manifest_path.is_file():
        if not resume:
            raise ConfigError("--out", f"{out} already holds a sweep; pass --resume to finish it or choose another folder")
        # Every input of a run, not only the runs' values: a changed duration or `set` would mix two sweeps.
        held = json.loads(manifest_path.read_text())
        changed = [k for k in RUN_INPUTS if held.get(k) != manifest.get(k)]
        if changed:
            raise ConfigError("--resume", f"the sweep's {', '.join(changed)} differ from those of {manifest_path}; "
                              "use another --out")
    manifest_path.write_text(json.dumps(manifest, indent=2) + "\n")
    listed = read_run_ids(out / "results.csv") if resume else set()
    table = ResultsTable(out / "results.csv", sweep.fields)
    todo = []
    for run in sweep.runs:
        metrics = out / "runs" / run.run_id / "metrics.json"
        if run.run_id in listed and metrics.is_file():  # done: metrics.json AND its row
            table.rows.append(make_row(run.run_id, _plain(run.values), json.loads(metrics.read_text())))
        else:
            todo.append(run)
    table.rewrite([r.run_id for r in sweep.runs])  # consistent with the finished runs only
    return table, todo


def _task(sweep: Sweep, run, out: Path) -> dict:
    return {"run_id": run.run_id, "base": str(sweep.base), "overrides": sweep.overrides(run),
            "out": str((out / "runs" / run.run_id).resolve())}


def _local(tasks: list[dict], workers: int, run_fn) -> Finished:
    pool = ProcessPoolExecutor(max_workers=workers, mp_context=get_context("spawn"), max_tasks_per_child=1)
    try:
        futures = {pool.submit(run_fn, t): t for t in tasks}
        for future in as_completed(futures):
            yield futures[future], future
    except BaseException:
        pool.shutdown(wait=False, cancel_futures=True)
        raise
    pool.shutdown()


def _dask(tasks: list[dict], scheduler: str, run_fn) -> Finished:
    from dask.distributed import Client, as_completed as dask_completed

    with Client(scheduler) as client:
        futures = {client.submit(run_fn, t, key=f"sweep-run-{t['run_id']}-{os.getpid()}-{id(t)}", pure=False): t
                   for t in tasks}
        try:
            for future in dask_completed(list(futures)):
                yield futures[future], future
        except BaseException:
            client.cancel(list(futures))
            raise


def run_sweep(sweep: Sweep, out: str | Path, workers: int | None = None, resume: bool = False,
              scheduler: str | None = None, run_fn=run_one, progress: bool = True, plot: bool = True,
              formats=("png",)) -> dict:
    """Returns {"total", "ran", "skipped", "statuses": {status: count}, "results": path, "summary": path|None}."""
    out = Path(out)
    table, todo = _prepare(sweep, out, resume)
    for run in todo:  # leftovers of an unfinished run
        shutil.rmtree(out / "runs" / run.run_id, ignore_errors=True)
    by_id = {r.run_id: r for r in sweep.runs}
    tasks = [_task(sweep, r, out) for r in todo]
    from tqdm import tqdm

    bar = tqdm(total=len(tasks), desc=f"sweep {sweep.name}", unit="run", disable=None if progress else True,
               dynamic_ncols=True)
    stream: Finished
    try:
        if not tasks:
            stream = iter(())
        elif scheduler:
            stream = _dask(tasks, scheduler, run_fn)
        else:
            stream = _local(tasks, max(1, min(workers or os.cpu_count() or 1, len(tasks))), run_fn)
        for task, future in stream:
            try:
                summary = future.result()
            except Exception as exc:  # the worker process died or the task could not run: a row
                # but no metrics.json, so --resume runs it again
                summary = {"status": "error", "reason": " ".join(f"{type(exc).__name__}: {exc}".split())[:500]}
            else:  # a dask worker on another machine: keep metrics.json here too
                metrics = Path(task["out"]) / "metrics.json"
                if not metrics.is_file():
                    metrics.parent.mkdir(parents=True, exist_ok=True)
                    metrics.write_text(json.dumps(summary, indent=2) + "\n")
            table.append(make_row(task["run_id"], _plain(by_id[task["run_id"]].values), summary))
            bar.update(1)
    finally:
        bar.close()
    table.rewrite([r.run_id for r in sweep.runs])
    summary_png = None
    if plot:
        from sandbox.sweep.results import read_table
        from sandbox.sweep.summary import write_summary

        summary_png = write_summary(out, sweep.fields, read_table(table.path), formats=formats)
    statuses: dict[str, int] = {}
    for row in table.rows:
        statuses[row["status"]] = statuses.get(row["status"], 0) + 1
    return {"total": len(sweep.runs), "ran": len(tasks), "skipped": len(sweep.runs) - len(tasks),
            "statuses": statuses, "results": table.path, "summary": summary_png}
