"""`sandbox run --replay-events SAVED_DIR`: run a saved run again, headless, and check it bit for bit.

A saved run's log.npz metadata holds the scenario as it stood when the run was built (seed and
controller included) and `events`, every live change with the control step it was applied at
(`Runner.apply_event`; the web app makes every slider move one). Replaying builds the same runner,
schedules the events at their steps (`Runner.schedule`) and steps it as far as the saved log goes.
The same scenario, seed and events give the same numbers, so every row the saved log holds must
come back identical, byte for byte.

The web app's log keeps only a window of the newest rows (`log_start_s` in the metadata says where
it starts); when the metadata names the window (`log_keep_s`) the replay keeps the same one, so a
long session replays in bounded memory, and the rows compared are those the saved log holds.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from sandbox.config.load import load_scenario
from sandbox.core.errors import ConfigError
from sandbox.run.log import read_log

if TYPE_CHECKING:  # the runner is built through sandbox.api, imported when a replay runs
    from sandbox.run.runner import Runner


@dataclass
class Replay:
    runner: Runner  # the runner that ran the replay (its plant closed)
    saved_rows: int
    channels: int
    t_first: float
    t_last: float
    events: int
    differences: list[str]  # empty: the saved rows are reproduced bit for bit

    @property
    def identical(self) -> bool:
        return not self.differences


def read_saved(run_dir: str | Path) -> tuple[dict, dict]:
    """(channels, meta) of a saved run, or ConfigError naming what is missing."""
    run_dir = Path(run_dir)
    if not (run_dir / "log.npz").is_file():
        held = sorted(p.parent.name for p in run_dir.glob("*/log.npz")) if run_dir.is_dir() else []
        hint = f"; this folder holds one per run in {', '.join(held)}: give one of those" if held else ""
        raise ConfigError("--replay-events", f"no log.npz in {run_dir}{hint}")
    channels, meta = read_log(run_dir / "log.npz")
    if "scenario" not in meta or not len(channels.get("t", ())):
        raise ConfigError("--replay-events", f"{run_dir / 'log.npz'} holds no scenario or no rows to replay")
    return channels, meta


def compare_channels(saved: dict, replayed: dict, control_dt: float) -> list[str]:
    """Each difference in one line: a channel missing on one side, or the first row that differs."""
    out = []
    for name in sorted(set(saved) | set(replayed)):
        if name not in saved or name not in replayed:
            out.append(f"channel {name}: only in the {'saved' if name in saved else 'replayed'} log")
            continue
        a, b = saved[name], replayed[name]
        if a.shape != b.shape:
            out.append(f"channel {name}: shape {a.shape} saved, {b.shape} replayed")
            continue
        if a.tobytes() != b.tobytes():
            rows = np.flatnonzero((a.reshape(len(a), -1).view(np.uint64) != b.reshape(len(b), -1).view(np.uint64)).any(1))
            row = int(rows[0])
            t = float(saved["t"][row]) if len(saved["t"]) > row else row * control_dt
            diff = float(np.max(np.abs(a[row] - b[row])))
            out.append(f"channel {name}: {len(rows)} rows differ, the first at t = {t:.3f} s (by up to {diff:.3g})")
    return out


def replay_events(run_dir: str | Path, progress=None) -> Replay:
    """Rebuild the saved run, replay its events, and compare the rows the saved log holds."""
    from sandbox.api import make_runner
    from sandbox.run.runner import PROGRESS_EVERY

    saved, meta = read_saved(run_dir)
    try:
        scenario = load_scenario(meta["scenario"])
    except ConfigError as exc:
        raise ConfigError("--replay-events", f"the saved scenario is not one this version can read ({exc})") from None
    events = list(meta.get("events", []))
    runner = make_runner(scenario, log_keep_s=meta.get("log_keep_s"))
    runner.schedule_events(events)
    dt = runner.control_dt
    last_step = int(round(float(saved["t"][-1]) / dt))
    try:
        with np.errstate(all="ignore"):  # a diverging run overflows before its check, as in Runner.run
            while runner.k <= last_step and runner.step():
                if progress is not None and runner.k % PROGRESS_EVERY == 0:
                    progress(runner.k, last_step + 1)
    finally:
        runner.close()
    assert runner.log is not None  # make_runner logs
    replayed = runner.log.channels()
    # The saved rows start at log_start_s: find that row in the replay (the same window, when kept).
    first = np.flatnonzero(replayed["t"] == saved["t"][0])
    if not len(first):
        differences = [f"the replay holds no row at the saved log's first time t = {saved['t'][0]:.3f} s"]
    else:
        rows = slice(int(first[0]), int(first[0]) + len(saved["t"]))
        differences = compare_channels(saved, {k: v[rows] for k, v in replayed.items()}, dt)
    return Replay(runner, len(saved["t"]), len(saved), float(saved["t"][0]), float(saved["t"][-1]), len(events),
                  differences)
