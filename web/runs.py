"""The runs a live session shows: building them (one, or two side by side on the same scenario, seed
and disturbances) for a scenario or an atlas cell, what a rebuild command changes in the choice, and
saving them. No Viser here and no state of its own: web/session.py holds the runs.
"""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import TYPE_CHECKING

from sandbox.api import make_runner
from sandbox.control.registry import controller_names
from sandbox.run.runner import ExitStatus

if TYPE_CHECKING:
    from web.atlas import Cell

WEB_DURATION_S = 3600.0  # the web run keeps going; the scenario's own duration is for `sandbox run`
WEB_LOG_KEEP_S = 120.0  # the log keeps the last 2-4 simulated minutes: at most ~0.25 GB at 500 Hz
REBUILDS = ("reset", "controller", "compare", "scenario", "cell")  # the commands that build new runs
# A menu choice of the controller or side-by-side one already on screen builds nothing: the run goes
# on. (A reset, a scenario, which re-reads its file, and a cell always build.)
SAME_RUNS_IF_UNCHANGED = ("controller", "compare")


def same_runs(spec: dict, on_screen: dict) -> bool:
    return all(spec[k] == on_screen[k] for k in ("scenario", "controller", "compare", "cell"))


def names_of(lanes) -> list[str]:
    return [r.scenario.controller.name for r in lanes]


def make_lanes(source, controller: str | None, compare: str | None, cell: Cell | None, overrides: dict,
               seed: int | None, duration: float | None) -> list:
    """The runners: `controller` (None: the scenario's), and `compare` beside it if given. A cell
    brings its own base scenario, seed, fields and duration. Nothing is left open if one fails."""
    if cell is not None:
        source, seed = cell.base, cell.seed
        overrides = {**overrides, **cell.overrides}
        duration = cell.duration  # None: the scenario's own, as the atlas ran it
    lanes = []
    try:
        for name in [controller] + ([compare] if compare is not None else []):
            lanes.append(make_runner(source, name, duration=duration, seed=seed, overrides=overrides,
                                     log_keep_s=WEB_LOG_KEEP_S))
        if compare is not None and compare == lanes[0].scenario.controller.name:
            raise ValueError(f"side by side needs another controller than {compare}; allowed: "
                             f"{', '.join(n for n in controller_names() if n != compare)}")
    except BaseException:
        for r in lanes:
            r.close()
        raise
    return lanes


def merge_rebuild(spec: dict, kind: str, value) -> str | None:
    """Fold one rebuild command into `spec` ({scenario, controller, compare, cell, keep}, changed in
    place); returns the refusal to show when the command cannot be honoured (spec then unchanged).
    `keep`: the new runs take the values the user changed live. A reset keeps them when asked
    (value True); a change of controller or of the side-by-side one keeps them (same scenario); a
    scenario or an atlas cell brings its own."""
    if kind == "compare" and value is not None and value == spec["controller"]:
        return f"side by side: choose a controller other than {value}"
    spec["by"] = kind
    if kind == "reset":
        spec["keep"] = bool(value)
    elif kind in ("controller", "compare"):
        spec["keep"] = True
    else:
        spec["keep"] = False
    if kind == "controller":
        if value == spec["compare"]:  # the two swap places
            spec["compare"] = spec["controller"]
        spec["controller"] = value
    elif kind == "compare":
        spec["compare"] = value
    elif kind == "scenario":
        spec["scenario"], spec["cell"] = value, None
    elif kind == "cell":
        spec["cell"], spec["controller"] = value, value.controller
        if spec["compare"] == value.controller:
            spec["compare"] = None
    return None


def default_folder(runs_dir: Path, lanes) -> Path:
    name = lanes[0].scenario.name
    return runs_dir / f"web-{name}-{'-vs-'.join(names_of(lanes))}-{time.strftime('%Y%m%d-%H%M%S')}"


def save_lanes(lanes, out_dir: Path, wall: list[float], speed: float | None, paused: bool,
               cell: Cell | None) -> None:
    """Each run's log, metrics and metadata: in out_dir, or out_dir/<controller> for two side by side
    (as `sandbox compare` writes them). wall: the wall time each ran, for metrics.json's wall_s and
    realtime_factor."""
    names = names_of(lanes)
    for i, r in enumerate(lanes):
        folder = out_dir if len(lanes) == 1 else out_dir / names[i]
        r.wall_s = wall[i]
        web = {"speed": speed, "paused": paused, "side_by_side": names if len(names) > 1 else None,
               "cell": None if cell is None else {"label": cell.label, "overrides": cell.overrides},
               "compute_s": sum(r.timings.as_dict().values())}
        r.save(folder, status=ExitStatus.INTERACTIVE, extra_meta={"log_keep_s": WEB_LOG_KEEP_S, "web": web})
        metrics = folder / "metrics.json"  # what the session adds: the time spent stepping
        summary = json.loads(metrics.read_text())
        summary["compute_s"] = web["compute_s"]
        metrics.write_text(json.dumps(summary, indent=2) + "\n")


def mixer_text(lanes) -> str:
    """'q0 yaw, q2 tilt+yaw' from the log's last `mixer_reduced` rows (empty when no mixer gave up)."""
    parts = []
    for r in lanes:
        if r.log is None or not r.log.size or "mixer_reduced" not in r.log:
            continue
        reduced = r.log.last("mixer_reduced")
        who = f"[{r.scenario.controller.name}] " if len(lanes) > 1 else ""
        quads = [f"q{i} " + "+".join(part for part, on in zip(("thrust", "tilt", "yaw"), row) if on > 0.5)
                 for i, row in enumerate(reduced) if row.any()]
        if quads:
            parts.append(who + ", ".join(quads))
    return "; ".join(parts)
