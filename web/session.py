"""A live session: the runs on screen (one, or two side by side), the command queue, the rebuilds,
Save, and the state snapshot. No Viser: tests drive it with `advance`, the app (web/app.py) draws it
and web/pacer.py's FrameLoop runs it in the simulation thread.

Two runs are the same scenario, seed and disturbances under two controllers, stepped together (one
control step of each per step); every command acts on both. Every live change is a
`Runner.apply_event` at a control-step boundary (payload mass, tunables, disturbance factors, sensor
noise, wind, turbulence, motor time constant; speed and pause too, as events that change no physics),
so a saved run holds the scenario as it was built plus the timed event list, and
`sandbox run --replay-events DIR` reproduces it bit for bit.

Threads: any thread may call the setters (web/commands.py), which check and queue. One thread at a
time (the simulation thread, or a test calling `apply_pending` / `advance`) touches the runners and
the plants (PyBullet): it applies queued commands in order, at a control-step boundary, under `lock`.
"""

from __future__ import annotations

import time
from concurrent.futures import Future
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from sandbox.core.errors import ConfigError
from sandbox.report.diagnose import explain_run
from sandbox.run.runner import ExitStatus
from web.commands import Commands
from web.notices import Notices
from web.pacer import Pace
from web.runs import (REBUILDS, SAME_RUNS_IF_UNCHANGED, WEB_DURATION_S, default_folder, make_lanes, merge_rebuild,
                      mixer_text, names_of, same_runs, save_lanes)
from web.settings import SPEEDS, DisturbanceState, knob_value, knobs_for, scenario_files

REPO = Path(__file__).resolve().parents[1]
DEFAULT_SCENARIO = REPO / "scenarios" / "group_b_open_ended.yaml"


@dataclass(frozen=True)
class SessionState:
    """A consistent snapshot, published by the simulating thread; read it from any thread."""

    epoch: int  # +1 at every rebuild (reset, controller, comparison, scenario or cell); t restarts then
    t: float  # the latest of the runs' times
    steps: int
    status: str  # the first run's (the one the controller menu names)
    reason: str
    controller: str
    compare: str | None  # the second controller, side by side; None: one run
    scenario: str
    payload_mass: float  # the plant's, as applied
    paused: bool
    speed: float | None
    rtf: float
    updates_per_s: float  # scene updates sent by the server in the last second
    message: str
    errors: dict  # knob key -> the refusal shown beside its box
    runs: tuple  # (controller, status, reason) of each run on screen
    cell: str | None  # the atlas cell on screen, if one was opened
    mixer: str = ""  # with rotors: which quadrotors' mixers gave up thrust, tilt or yaw in the last step
    explanations: tuple = ()  # per run: why it ended, in words (sandbox/report/diagnose.py); "" while it runs
    waiting: bool = False  # the runs wait for the first page to open before they start
    page_round_trip_s: float | None = None  # the slowest page's acknowledgement of a scene (web/acks.py)


class Session(Commands):
    disturbance: DisturbanceState  # the disturbance switches on screen (set by _fresh_run)

    def __init__(self, scenario: str | Path = DEFAULT_SCENARIO, controller: str | None = None,
                 duration: float = WEB_DURATION_S, runs_dir: str | Path = "runs", overrides: dict | None = None,
                 compare: str | None = None, seed: int | None = None, notices: Notices | None = None,
                 wait_for_page: bool = False):
        """overrides: dotted scenario fields applied to every scenario the session builds (for
        example {"plant.type": "analytic"}), so a scenario switch keeps the chosen plant.
        compare: a second controller run side by side. notices: where messages go (the app's
        carry pop-ups to the pages). wait_for_page: the runs start when `page_opened` is first
        called (the app's first page), so the first view shows a run from its start."""
        super().__init__()
        scenario = Path(scenario)
        self.overrides = dict(overrides or {})
        self.scenarios = scenario_files(scenario.parent)
        self.scenarios.setdefault(scenario.stem, scenario)
        self.scenario_name = scenario.stem
        self.duration = float(duration)
        self.runs_dir = Path(runs_dir)
        self.seed = seed
        self.cell = None  # the atlas cell (web.atlas.Cell) on screen, if one was opened
        self.notices = notices if notices is not None else Notices()
        self.epoch = 0
        self.paused = False
        self.waiting = bool(wait_for_page)
        self.pace = Pace(speed=1.0)
        self.on_rebuild: Callable[[], None] | None = None  # after new runs were built: redraw everything
        self.on_applied: Callable[[], None] | None = None  # after queued commands were applied
        self.lanes = make_lanes(scenario, controller, compare, None, self.overrides, seed, self.duration)
        self.controller_name = self.lanes[0].scenario.controller.name
        self.compare_name = compare
        self._fresh_run()
        self.publish()

    @property
    def runner(self):
        """The first run (the one the controller menu names)."""
        return self.lanes[0]

    @property
    def speed(self) -> float | None:
        return self.pace.speed

    @property
    def state(self) -> SessionState:
        return self._state

    # ------------------------------------------------------------------ the simulating thread
    def apply_pending(self) -> int:
        """Apply every queued command in order (rebuilds coalesced); return how many were applied."""
        cmds = self.take_commands()
        if not cmds:
            return 0
        with self.lock:
            rebuild = None  # the runs waiting to be built: {scenario, controller, compare, cell}
            steps = 0
            now = time.perf_counter()
            for kind, value, queued, queued_step in cmds:
                if kind in REBUILDS:
                    on_screen = {"scenario": self.scenario_name, "controller": self.controller_name,
                                 "compare": self.compare_name, "cell": self.cell, "keep": False}
                    spec = dict(rebuild or on_screen)
                    refused = merge_rebuild(spec, kind, value)
                    if refused:  # nothing changes, the run goes on
                        self.notices.message = refused
                    elif rebuild is not None or kind not in SAME_RUNS_IF_UNCHANGED or not same_runs(spec, on_screen):
                        rebuild = spec
                    continue
                if rebuild is not None:
                    self._rebuild(rebuild)
                    rebuild = None
                if kind == "knob":
                    self._apply_knob(*value)
                    if value[0] == "payload_mass":
                        self.mass_latency_s.append(now - queued)
                        self.mass_latency_steps.append(self.steps_made - queued_step)
                elif kind == "disturbance":
                    self._apply_disturbance(value)
                elif kind == "speed":
                    self.pace.speed = SPEEDS[value]
                    self._record("speed", value, 0.0 if self.speed is None else self.speed)
                    self.pace.reanchor(self.clock_t())
                elif kind == "page":
                    if self.waiting:
                        self.waiting = False
                        self.pace.reanchor(self.clock_t())
                elif kind == "pause":
                    self._set_paused((not self.paused) if value is None else bool(value))
                elif kind == "step":  # a single step pauses; a later resume in this batch wins
                    steps += 1
                    self._set_paused(True)
                elif kind == "save":
                    self._save(*value)
            if rebuild is not None:
                self._rebuild(rebuild)
            if steps:
                self.step_runs(steps)
                self.pace.reanchor(self.clock_t())
            if self.on_applied is not None:
                self.on_applied()
            self.publish()
        return len(cmds)

    def advance(self, steps: int) -> int:
        """Tests without the thread: apply queued commands, then `steps` control steps."""
        self.apply_pending()
        with self.lock:
            self.pace.clock.tick(time.perf_counter(), self.running())
            done = self.step_runs(steps)
            self.pace.clock.tick(time.perf_counter(), self.running())
            self.publish()
        return done

    def step_runs(self, n: int) -> int:
        """n control steps of every run, together; returns the steps made (0 once all have ended)."""
        lanes, done = self.lanes, 0
        was_running = [r.status is ExitStatus.RUNNING for r in lanes]
        with np.errstate(all="ignore"):
            while done < n:
                moved = False
                for r in lanes:
                    moved = r.step() or moved
                if not moved:
                    break
                done += 1
        self.steps_made += done
        for i, (r, was) in enumerate(zip(lanes, was_running)):
            if was and r.status in (ExitStatus.DIVERGED, ExitStatus.STOPPED):
                who = f" [{r.scenario.controller.name}]" if len(lanes) > 1 else ""
                self.explanations[i] = explain_run(r).text()
                self.notices.message = f"{r.status.value.capitalize()}{who}: {r.reason}"
                self.notices.toast(f"Simulation {r.status.value}{who}", self.explanations[i].split("\n")[0], color="red")
        return done

    def running(self) -> list[bool]:
        return [not self.paused and not self.waiting and r.status is ExitStatus.RUNNING for r in self.lanes]

    def clock_t(self) -> float:
        return max(r.t for r in self.lanes)

    def halt(self, message: str) -> None:
        """Pause with a message (the simulation thread after an internal error)."""
        with self.lock:
            self.paused = True
            self.notices.message = message
            self.publish()

    def publish(self) -> None:
        r, now, t = self.runner, time.perf_counter(), self.clock_t()
        runs = tuple((x.scenario.controller.name, x.status.value, x.reason) for x in self.lanes)
        self._state = SessionState(self.epoch, t, max(x.k for x in self.lanes), r.status.value, r.reason,
                                   self.controller_name, self.compare_name, self.scenario_name,
                                   float(r.plant.payload_mass), self.paused, self.speed, self.pace.rtf(now, t),
                                   self.pace.updates_per_s(now), self.notices.message, self.notices.snapshot(),
                                   runs, None if self.cell is None else self.cell.label, mixer_text(self.lanes),
                                   tuple(self.explanations), self.waiting, self.pace.page_round_trip_s())

    def close(self) -> None:
        """Release the plants; the logs stay readable."""
        with self.lock:
            for r in self.lanes:
                r.close()

    # ------------------------------------------------------------------ commands, applied
    def _record(self, kind: str, name: str, value: float) -> None:
        """Pacing (speed, pause) as events of every run: recorded, no physics changed."""
        for r in self.lanes:
            r.apply_event(kind, name, value)

    def _set_paused(self, paused: bool) -> None:
        if paused != self.paused:
            self.paused = paused
            self._record("pause", "", 1.0 if paused else 0.0)
        self.pace.reanchor(self.clock_t())

    def _apply_knob(self, key: str, value: float) -> None:
        knob = self.knobs.get(key)
        if knob is None:  # queued before a rebuild that removed it (another scenario)
            self.notices.error(key, f"{key}: not a control of this run any more")
            return
        try:
            value = knob.check(value)
            used = False
            for r in self.lanes:
                if knob.kind == "tunable":
                    t = r.controller.tunables
                    if knob.name not in t or not t[knob.name].applies:
                        continue  # the other controller's: this one has no use for it
                used = True
                if knob_value(r, knob) != value:  # an unchanged value is no event
                    r.apply_event(knob.kind, knob.name, value)
            if not used:
                raise ValueError(f"{knob.label}: not used by {' or '.join(names_of(self.lanes))}")
            self.notices.clear_error(key)
        except ValueError as exc:
            self.notices.error(key, str(exc))

    def _apply_disturbance(self, change: dict) -> None:
        new = self.disturbance.with_change(change)
        for r in self.lanes:
            for channel, factor in new.factors().items():
                if r.a.disturbances.factors[channel] != factor:
                    r.apply_event("disturbance", channel, factor)
        self.disturbance = new

    def _fresh_run(self) -> None:
        """The state a new set of runs starts from: knobs, disturbance switches, clocks, notices."""
        self.knobs = knobs_for(self.lanes)
        self.disturbance = DisturbanceState()
        self.explanations = [""] * len(self.lanes)
        self.notices.clear()
        self.pace.restart(len(self.lanes), self.clock_t())
        # The pacing the runs start with, as their first events: the event list tells it all.
        label = next(k for k, v in SPEEDS.items() if v == self.speed)
        self._record("speed", label, 0.0 if self.speed is None else self.speed)
        if self.paused:
            self._record("pause", "", 1.0)

    def _rebuild(self, spec: dict) -> None:
        cell = spec["cell"]
        source = cell.base if cell is not None else self.scenarios[spec["scenario"]]
        try:
            lanes = make_lanes(source, spec["controller"], spec["compare"], cell, self.overrides, self.seed,
                               self.duration)
        except (ConfigError, ValueError) as exc:
            what = cell.label if cell is not None else spec["scenario"]
            self.notices.message = f"could not build {what} [{spec['controller']}]: {exc}"
            return
        kept = self._user_settings() if spec.get("keep") else None
        for r in self.lanes:
            r.close()
        self.lanes = lanes
        self.controller_name, self.compare_name, self.cell = spec["controller"], spec["compare"], cell
        self.scenario_name = Path(source).stem if cell is not None else spec["scenario"]
        if cell is not None:
            self.scenarios.setdefault(self.scenario_name, Path(source))
        self.epoch += 1
        self._fresh_run()
        restored = self._restore(kept) if kept is not None else ""
        if spec.get("by") != "reset" or kept is not None:  # a menu choice (or a kept reset) says what it did
            what = {"controller": f"controller {self.controller_name}",
                    "compare": f"side by side {self.compare_name or 'off'}", "scenario": f"scenario {self.scenario_name}",
                    "cell": f"atlas cell {self.scenario_name}"}.get(str(spec.get("by")), "reset")
            self.notices.message = f"{what}: the run restarted at t = 0" + (restored or " with the file's values")
        if self.on_rebuild is not None:
            self.on_rebuild()

    def _user_settings(self) -> tuple[dict, DisturbanceState]:
        """What the user changed live in the runs on screen: the last value of each (kind, name)
        changed, and the disturbance switches."""
        changed: dict = {}
        for r in self.lanes:
            for e in r.events:
                if e["kind"] not in ("speed", "pause", "disturbance"):
                    changed[(e["kind"], e["name"])] = e["value"]
        return changed, self.disturbance

    def _restore(self, kept: tuple[dict, DisturbanceState]) -> str:
        """Apply the kept settings to the new runs where they apply (as events at step 0, so a save
        replays them); returns the message that says what was kept and what no longer applies."""
        changed, disturbance = kept
        by_event = {(k.kind, k.name): k for k in self.knobs.values()}
        applied, dropped = [], []
        for (kind, name), value in changed.items():
            knob = by_event.get((kind, name))
            lanes = [] if knob is None else [r for r in self.lanes if knob_value(r, knob) is not None]
            if knob is None or not lanes:
                dropped.append(name or kind)
                continue
            for r in lanes:
                if knob_value(r, knob) != value:
                    r.apply_event(kind, name, value)
            applied.append(f"{knob.label} {value:.4g}")
        if disturbance != DisturbanceState():
            self._apply_disturbance(asdict(disturbance))
            applied.append(f"disturbance x{disturbance.amplitude:g}")
        kept_text = f"; kept: {', '.join(applied)}" if applied else "; nothing had been changed"
        gone = f"; not used here, dropped: {', '.join(dropped)}" if dropped else ""
        return kept_text + gone

    def _save(self, out_dir, fut: Future) -> None:
        out_dir = Path(out_dir) if out_dir is not None else default_folder(self.runs_dir, self.lanes)
        try:
            save_lanes(self.lanes, out_dir, self.pace.clock.wall, self.speed, self.paused, self.cell)
            self.notices.message = (f"saved {self.runner.t:.2f} s of {self.runner.scenario.name} "
                                    f"[{', '.join(names_of(self.lanes))}] to {out_dir.resolve()}")
            fut.set_result(out_dir)
            self.notices.toast("Run saved", self.notices.message, auto_close_s=8.0)
        except Exception as exc:  # disk full, permissions: say so, keep running
            self.notices.message = f"save failed: {exc}"
            fut.set_exception(exc)
            self.notices.toast("Save failed", self.notices.message, color="red")
