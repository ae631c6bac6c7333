"""The App: a Viser server, one simulation thread, a command queue, and the runs on screen.

One run, or two side by side: the same scenario, seed and disturbances under two controllers,
stepped together (one control step of each per step), drawn in one scene (the second ghosted) and
overlaid in every plot; every control acts on both.

Every live change is a `Runner.apply_event` at a control-step boundary (payload mass, tunables,
disturbance factors, sensor noise, wind, turbulence, motor time constant; speed and pause too, as
events that change no physics), so a saved run holds the scenario as it was built plus the timed
event list, and `sandbox run --replay-events DIR` reproduces it bit for bit.

Threads: Viser runs its own (asyncio) thread and calls GUI callbacks on a pool. Those callbacks, and
any other caller of the public setters, check the value (a refusal comes back at once, for the
message beside the box) and only append to the command queue. The simulation thread (or a test
calling `apply_pending` / `advance` with no thread running) is the only one that touches the
runners, the plants (PyBullet) and the scene; it applies queued commands in order, at a
control-step boundary, under `_lock`.
"""

from __future__ import annotations

import json
import threading
import time
import traceback
from collections import deque
from concurrent.futures import Future
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from sandbox.api import make_runner
from sandbox.control.registry import controller_names
from sandbox.config.load import find_scenario
from sandbox.core.errors import ConfigError
from sandbox.run.runner import ExitStatus
from sandbox.core.state import StateView
from web.atlas import Cell
from web.notices import Notices
from web.settings import (AMPLITUDE, SPEEDS, DisturbanceState, check_controller, knob_value, knobs_for,
                          scenario_files)

WEB_DURATION_S = 3600.0  # the web run keeps going; the scenario's own duration is for `sandbox run`
WEB_LOG_KEEP_S = 120.0  # the log keeps the last 2-4 simulated minutes: at most ~0.25 GB at 500 Hz
FRAME_S = 1.0 / 60.0  # scene refresh period (at most this often; >= 30 Hz left under CPU contention)
PLOT_S = 1.0 / 12.0
# When the simulation cannot keep up (two runs side by side on a loaded machine, or speed max), the
# scene and plots give way to it: drawing two scenes at 60 Hz costs about what stepping them does.
BEHIND_FRAME_S, BEHIND_PLOT_S = 1.0 / 30.0, 1.0 / 6.0
STATUS_S = 0.2
REPO = Path(__file__).resolve().parents[1]
REBUILDS = ("reset", "controller", "compare", "scenario", "cell")


@dataclass(frozen=True)
class AppState:
    """A consistent snapshot, published by the simulation thread; read it from any thread."""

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


class RunClock:
    """Wall time each run spent running (not paused, not ended): its metrics' wall_s, so that
    realtime_factor = t_end / wall_s is the speed the session actually ran at."""

    def __init__(self, n: int):
        self.wall = [0.0] * n
        self._last: float | None = None

    def tick(self, now: float, running: list[bool]) -> None:
        if self._last is not None:
            for i, on in enumerate(running):
                if on:
                    self.wall[i] += now - self._last
        self._last = now


class App:
    def __init__(self, scenario: str | Path = REPO / "scenarios" / "group_b_open_ended.yaml", controller: str | None = None,
                 host: str = "127.0.0.1", port: int = 8080, duration: float = WEB_DURATION_S, server: bool = True,
                 runs_dir: str | Path = "runs", overrides: dict | None = None, compare: str | None = None,
                 seed: int | None = None, atlas: str | Path | None = None):
        """overrides: dotted scenario fields applied to every scenario the app builds (for
        example {"plant.type": "analytic"}), so a scenario switch keeps the chosen plant.
        compare: a second controller run side by side. atlas: a folder `sandbox atlas` wrote,
        whose maps the page shows; a click on a cell opens it live."""
        scenario = Path(scenario)
        self.overrides = dict(overrides or {})
        self.scenarios = scenario_files(scenario.parent)
        self.scenarios.setdefault(scenario.stem, scenario)
        self.scenario_name = scenario.stem
        self.duration = float(duration)
        self.runs_dir = Path(runs_dir)
        self.host = host
        self.seed = seed
        self.cell: Cell | None = None
        self._lock = threading.RLock()  # the runners, the plants and the scene: held by whoever simulates
        self._qlock = threading.Lock()
        self._queue: list[tuple[str, object, float]] = []
        self._wake = threading.Event()
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self.epoch = 0
        self.paused = False
        self.speed: float | None = 1.0
        self.mass_latency_s: deque = deque(maxlen=200)  # queue -> applied, for the log line and the benchmark
        self.server = None
        if server:
            import viser

            self.server = viser.ViserServer(host=host, port=port, verbose=False)
            self.server.gui.configure_theme(control_width="large")
        self.notices = Notices(self.server)
        try:
            self.lanes = self._make_lanes(scenario, controller, compare, None)
        except BaseException:
            if self.server is not None:
                self.server.stop()
            raise
        self.controller_name = self.lanes[0].scenario.controller.name
        self.compare_name = compare
        self._fresh_run()
        self.scene = self.side_scene = self.plots = self.controls = self.atlas = None
        if server:
            from web.controls import Controls
            from web.plots import Plots
            from web.scene import Scene

            self.scene = Scene(self.server)
            self.controls = Controls(self, self.server)
            self.plots = Plots(self.server)
            if atlas is not None:
                from web.atlas import AtlasView

                self.atlas = AtlasView(self, self.server, atlas)
            self._on_rebuild()
        self._publish()

    @property
    def runner(self):
        """The first run (the one the controller menu names)."""
        return self.lanes[0]

    # ------------------------------------------------------------------ any thread: check, then queue
    def _put(self, kind: str, value=None) -> None:
        with self._qlock:
            self._queue.append((kind, value, time.perf_counter()))
        self._wake.set()

    def set_knob(self, key: str, value) -> float:
        """A live control by key (`self.knobs`): ValueError at once, one line naming the control and
        the allowed values, for a value out of range or not a number; nothing is queued then."""
        knob = self.knobs.get(key)
        if knob is None:
            raise ValueError(f"unknown control '{key}'; allowed: {', '.join(self.knobs)}")
        value = knob.check(value)
        self._put("knob", (key, value))
        return value

    def submit(self, key: str, text) -> str | None:
        """What a box does on Enter: queue the value, or keep the refusal for beside the box (returned)."""
        try:
            self.set_knob(key, text)
        except ValueError as exc:
            self.notices.error(key, str(exc))
            return str(exc)
        self.notices.clear_error(key)
        return None

    def set_payload_mass(self, kg) -> float:
        return self.set_knob("payload_mass", kg)

    def set_tunable(self, name: str, value) -> float:
        return self.set_knob(f"tunable:{name}", value)

    def set_disturbance(self, amplitude=None, payload_force: bool | None = None,
                        payload_moment: bool | None = None, quads: bool | None = None) -> None:
        change = {}
        if amplitude is not None:
            change["amplitude"] = AMPLITUDE.check(amplitude)
        for key, v in (("payload_force", payload_force), ("payload_moment", payload_moment), ("quads", quads)):
            if v is not None:
                change[key] = bool(v)
        self._put("disturbance", change)

    def set_speed(self, speed) -> None:
        """A SPEEDS label ('x0.25' .. 'x4', 'max')."""
        if speed not in SPEEDS:
            raise ValueError(f"unknown speed {speed!r}; allowed: {', '.join(SPEEDS)}")
        self._put("speed", speed)

    def set_controller(self, name: str) -> None:
        self._put("controller", check_controller(name))

    def set_compare(self, name: str | None) -> None:
        """Run this controller side by side with the first (None or "none": one run)."""
        self._put("compare", None if name in (None, "none") else check_controller(name))

    def set_scenario(self, name: str) -> None:
        name = Path(name).stem
        if name not in self.scenarios:
            raise ValueError(f"unknown scenario '{name}'; allowed: {', '.join(self.scenarios)}")
        self._put("scenario", name)

    def open_cell(self, cell: Cell) -> None:
        self._put("cell", cell)

    def pause(self) -> None:
        self._put("pause", True)

    def resume(self) -> None:
        self._put("pause", False)

    def toggle_pause(self) -> None:
        self._put("pause", None)

    def step_once(self) -> None:
        self._put("step")

    def reset(self) -> None:
        """Rebuild the runs from the scenario (same scenario, controllers and cell): values back to it."""
        self._put("reset")

    def save_run(self, out_dir: str | Path | None = None) -> Future:
        """Save at the next step boundary; the Future gets the folder (one per controller inside it
        when two run side by side, as `sandbox compare` writes them)."""
        fut: Future = Future()
        self._put("save", (out_dir, fut))
        return fut

    @property
    def state(self) -> AppState:
        return self._state

    @property
    def url(self) -> str:
        host = "127.0.0.1" if self.host in ("0.0.0.0", "::", "") else self.host
        return f"http://{host}:{self.server.get_port()}" if self.server else ""

    # ------------------------------------------------------------------ the simulating thread
    def apply_pending(self) -> int:
        """Apply every queued command in order (rebuilds coalesced); return how many were applied."""
        with self._qlock:
            cmds, self._queue = self._queue, []
        if not cmds:
            return 0
        with self._lock:
            rebuild = None  # the runs waiting to be built: {scenario, controller, compare, cell}
            steps = 0
            now = time.perf_counter()
            for kind, value, queued in cmds:
                if kind in REBUILDS:
                    rebuild = self._merge_rebuild(rebuild, kind, value)
                    continue
                if rebuild is not None:
                    self._rebuild(rebuild)
                    rebuild = None
                if kind == "knob":
                    self._apply_knob(*value)
                    if value[0] == "payload_mass":
                        self.mass_latency_s.append(now - queued)
                elif kind == "disturbance":
                    self._apply_disturbance(value)
                elif kind == "speed":
                    self.speed = SPEEDS[value]
                    self._record("speed", value, 0.0 if self.speed is None else self.speed)
                    self._reanchor()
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
                self._step(steps)
                self._reanchor()
            if self.controls is not None:
                self.controls.sync(self)
            self._publish()
        return len(cmds)

    def _record(self, kind: str, name: str, value: float) -> None:
        """Pacing (speed, pause) as events of every run: recorded, no physics changed."""
        for r in self.lanes:
            r.apply_event(kind, name, value)

    def _set_paused(self, paused: bool) -> None:
        if paused != self.paused:
            self.paused = paused
            self._record("pause", "", 1.0 if paused else 0.0)
        self._reanchor()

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
                raise ValueError(f"{knob.label}: not used by {' or '.join(self._names())}")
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

    def _names(self) -> list[str]:
        return [r.scenario.controller.name for r in self.lanes]

    def _merge_rebuild(self, spec: dict | None, kind: str, value) -> dict:
        spec = dict(spec or {"scenario": self.scenario_name, "controller": self.controller_name,
                             "compare": self.compare_name, "cell": self.cell})
        if kind == "controller":
            if value == spec["compare"]:  # the two swap places
                spec["compare"] = spec["controller"]
            spec["controller"] = value
        elif kind == "compare":
            if value is not None and value == spec["controller"]:
                self.notices.message = f"side by side: choose a controller other than {value}"
            else:
                spec["compare"] = value
        elif kind == "scenario":
            spec["scenario"], spec["cell"] = value, None
        elif kind == "cell":
            spec["cell"], spec["controller"] = value, value.controller
            if spec["compare"] == value.controller:
                spec["compare"] = None
        return spec

    def _make_lanes(self, source, controller, compare, cell: Cell | None) -> list:
        overrides, seed, duration = self.overrides, self.seed, self.duration
        if cell is not None:
            source, seed = cell.base, cell.seed
            overrides = {**self.overrides, **cell.overrides}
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

    def _fresh_run(self) -> None:
        """The state a new set of runs starts from: knobs, disturbance switches, clocks, notices."""
        self.knobs = knobs_for(self.lanes)
        self.disturbance = DisturbanceState()
        self.clock = RunClock(len(self.lanes))
        self._rtf_window: deque = deque()
        self._frame_times: deque = deque()
        self._frames = 0
        self.notices.clear()
        self._reanchor()
        # The pacing the runs start with, as their first events: the event list tells it all.
        label = next(k for k, v in SPEEDS.items() if v == self.speed)
        self._record("speed", label, 0.0 if self.speed is None else self.speed)
        if self.paused:
            self._record("pause", "", 1.0)

    def _rebuild(self, spec: dict) -> None:
        cell = spec["cell"]
        source = cell.base if cell is not None else self.scenarios[spec["scenario"]]
        try:
            lanes = self._make_lanes(source, spec["controller"], spec["compare"], cell)
        except (ConfigError, ValueError) as exc:
            what = cell.label if cell is not None else spec["scenario"]
            self.notices.message = f"could not build {what} [{spec['controller']}]: {exc}"
            return
        for r in self.lanes:
            r.close()
        self.lanes = lanes
        self.controller_name, self.compare_name, self.cell = spec["controller"], spec["compare"], cell
        self.scenario_name = Path(source).stem if cell is not None else spec["scenario"]
        if cell is not None:
            self.scenarios.setdefault(self.scenario_name, Path(source))
        self.epoch += 1
        self._fresh_run()
        self._on_rebuild()

    def _on_rebuild(self) -> None:
        if self.scene is None:
            return
        from web.scene import Scene

        self.scene.rebuild(self.runner)
        if len(self.lanes) > 1:
            if self.side_scene is None:
                self.side_scene = Scene(self.server, prefix="/side", ghost=True)
            self.side_scene.rebuild(self.lanes[1])
        elif self.side_scene is not None:
            self.side_scene.hide()
        self.plots.rebuild(self.lanes)
        self.controls.rebuild(self)
        self._render(with_path=True, plots=True)

    def _scenes(self) -> list:
        return [self.scene] + ([self.side_scene] if len(self.lanes) > 1 else [])

    def _save(self, out_dir, fut: Future) -> None:
        names = self._names()
        s = self.runner.scenario
        if out_dir is None:
            out_dir = self.runs_dir / f"web-{s.name}-{'-vs-'.join(names)}-{time.strftime('%Y%m%d-%H%M%S')}"
        out_dir = Path(out_dir)
        try:
            for i, r in enumerate(self.lanes):
                folder = out_dir if len(self.lanes) == 1 else out_dir / names[i]
                r.wall_s = self.clock.wall[i]  # the wall time it ran: metrics.json's wall_s and realtime_factor
                web = {"speed": self.speed, "paused": self.paused, "side_by_side": names if len(names) > 1 else None,
                       "cell": None if self.cell is None else {"label": self.cell.label, "overrides": self.cell.overrides},
                       "compute_s": sum(r.timings.as_dict().values())}
                r.save(folder, status=ExitStatus.INTERACTIVE, extra_meta={"log_keep_s": WEB_LOG_KEEP_S, "web": web})
                metrics = folder / "metrics.json"  # what the session adds: the time spent stepping
                summary = json.loads(metrics.read_text())
                summary["compute_s"] = web["compute_s"]
                metrics.write_text(json.dumps(summary, indent=2) + "\n")
            t = self.runner.t
            self.notices.message = f"saved {t:.2f} s of {s.name} [{', '.join(names)}] to {out_dir.resolve()}"
            fut.set_result(out_dir)
            self.notices.toast("Run saved", self.notices.message, auto_close_s=8.0)
        except Exception as exc:  # disk full, permissions: say so, keep running
            self.notices.message = f"save failed: {exc}"
            fut.set_exception(exc)
            self.notices.toast("Save failed", self.notices.message, color="red")

    def _step(self, n: int) -> int:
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
        for r, was in zip(lanes, was_running):
            if was and r.status in (ExitStatus.DIVERGED, ExitStatus.STOPPED):
                who = f" [{r.scenario.controller.name}]" if len(lanes) > 1 else ""
                self._announce(f"{r.status.value.capitalize()}{who}: {r.reason}", r.status.value)
        return done

    def advance(self, steps: int) -> int:
        """Tests without the thread: apply queued commands, then `steps` control steps."""
        self.apply_pending()
        with self._lock:
            self.clock.tick(time.perf_counter(), self._running())
            done = self._step(steps)
            self.clock.tick(time.perf_counter(), self._running())
            self._publish()
        return done

    def _running(self) -> list[bool]:
        return [not self.paused and r.status is ExitStatus.RUNNING for r in self.lanes]

    def _announce(self, text: str, status: str = "diverged") -> None:
        self.notices.message = text
        self.notices.toast(f"Simulation {status}", text, color="red")

    def _clock_t(self) -> float:
        return max(r.t for r in self.lanes)

    def _reanchor(self) -> None:
        self._anchor = (time.perf_counter(), self._clock_t())

    def _publish(self) -> None:
        r = self.runner
        now = time.perf_counter()
        t = self._clock_t()
        win = self._rtf_window
        win.append((now, t))
        while len(win) > 2 and now - win[0][0] > 1.0:
            win.popleft()
        rtf = (win[-1][1] - win[0][1]) / (win[-1][0] - win[0][0]) if len(win) > 1 and win[-1][0] > win[0][0] else 0.0
        frames = self._frame_times
        while frames and now - frames[0] > 1.0:
            frames.popleft()
        runs = tuple((x.scenario.controller.name, x.status.value, x.reason) for x in self.lanes)
        self._state = AppState(self.epoch, t, max(x.k for x in self.lanes), r.status.value, r.reason,
                               self.controller_name, self.compare_name, self.scenario_name,
                               float(r.plant.payload_mass), self.paused, self.speed, rtf, float(len(frames)),
                               self.notices.message, self.notices.snapshot(), runs,
                               None if self.cell is None else self.cell.label, mixer_text(self.lanes))

    def _render(self, with_path: bool, plots: bool) -> None:
        self._frames += 1
        for i, (scene, r) in enumerate(zip(self._scenes(), self.lanes)):
            # The ghost every other frame (and with every path or plot refresh): a scene update costs
            # about 4 ms of Viser bookkeeping, and two at full rate take the time the steps need.
            if i == 0 or with_path or plots or self._frames % 2 == 0:
                scene.update(r, StateView(r.plant.truth if r.k else r.plant.read(), r.n), with_path)
        self._frame_times.append(time.perf_counter())
        if plots:
            self.plots.update_live(self.lanes)

    def _loop(self) -> None:
        while not self._stop.is_set():
            try:
                self._run_frames()
            except Exception as exc:  # keep serving: pause and say what broke
                traceback.print_exc()
                with self._lock:
                    self.paused = True
                    self.notices.message = f"internal error (paused): {type(exc).__name__}: {exc}"
                    self._publish()
                time.sleep(0.1)

    def _run_frames(self) -> None:
        last_frame = last_plot = last_status = 0.0
        behind = False
        while not self._stop.is_set():
            frame_s, plot_s = (BEHIND_FRAME_S, BEHIND_PLOT_S) if behind else (FRAME_S, PLOT_S)
            self.apply_pending()
            with self._lock:
                lanes = self.lanes
                running = not self.paused and any(r.status is ExitStatus.RUNNING for r in lanes)
                start = time.perf_counter()
                self.clock.tick(start, self._running())
                behind = False
                if running:
                    deadline = start + FRAME_S
                    dt = lanes[0].control_dt
                    if self.speed is None:
                        while time.perf_counter() < deadline and self._step(10) == 10:
                            pass
                        behind = True
                    else:
                        wall0, t0 = self._anchor
                        now_t = self._clock_t()
                        target = t0 + self.speed * (start - wall0)
                        if target - now_t > 0.25 * self.speed:  # cannot keep up: drop the debt, report the RTF
                            self._anchor = (start, now_t)
                            target = now_t
                        todo = int((target - now_t) / dt + 1e-9)
                        while todo > 0 and time.perf_counter() < deadline:
                            todo -= self._step(min(todo, 10)) or todo
                        behind = todo > 0
                    self.clock.tick(time.perf_counter(), self._running())
                now = time.perf_counter()
                if self.scene is not None and now - last_frame >= frame_s * 0.9:
                    do_plot = now - last_plot >= plot_s
                    self._render(with_path=do_plot, plots=do_plot)
                    last_frame = now
                    if do_plot:
                        last_plot = now
                self._publish()
                if self.controls is not None and now - last_status >= STATUS_S:
                    self.controls.show_status(self._state)
                    last_status = now
            if not behind:
                self._wake.wait(max(0.0, last_frame + FRAME_S - time.perf_counter()))
                self._wake.clear()

    # ------------------------------------------------------------------ lifecycle
    def start(self) -> "App":
        self._thread = threading.Thread(target=self._loop, name="simulation", daemon=True)
        self._thread.start()
        return self

    def stop(self) -> None:
        self._stop.set()
        self._wake.set()
        if self._thread is not None:
            self._thread.join(timeout=5.0)
        with self._lock:
            for r in self.lanes:
                r.close()
        if self.server is not None:
            self.server.stop()


def serve(scenario, host: str = "127.0.0.1", port: int = 8080, controller: str | None = None,
          duration: float = WEB_DURATION_S, overrides: dict | None = None, compare: str | None = None,
          atlas: str | Path | None = None) -> int:
    """`sandbox serve`: run until Ctrl-C. Prints the URL (first line, flushed) for people and tests."""
    # Looked up as every command does (from here, then the repository, then scenarios/), before the
    # App lists the file's folder for its scenario menu.
    scenario = find_scenario(scenario)
    if atlas is not None:
        from web.atlas import check_atlas_dir

        check_atlas_dir(atlas)
    if compare is not None:
        check_controller_flag("--compare", compare)
    try:
        app = App(scenario, controller=controller, host=host, port=port, duration=duration, overrides=overrides,
                  compare=compare, atlas=atlas).start()
    except ConfigError:
        raise
    except ValueError as exc:  # the pair named twice
        raise ConfigError("--compare", str(exc)) from None
    names = app.controller_name + (f" vs {app.compare_name}" if app.compare_name else "")
    print(f"sandbox serve: {app.url}  ({app.scenario_name}, {names}; Ctrl-C to stop)", flush=True)
    return run_until_interrupted(app, _mass_lines(app))


def check_controller_flag(flag: str, name: str) -> None:
    try:
        check_controller(name)
    except ValueError as exc:
        raise ConfigError(flag, str(exc)) from None


def _mass_lines(app: App):
    """A log line per applied plant-mass change, with the queue -> plant latency."""
    last = [None]

    def poll() -> None:
        st = app.state
        if st.payload_mass != last[0]:
            lat = f" (queued -> applied {app.mass_latency_s[-1] * 1e3:.1f} ms)" if app.mass_latency_s else ""
            print(f"plant payload mass {st.payload_mass:.3f} kg at t = {st.t:.3f} s{lat}", flush=True)
            last[0] = st.payload_mass

    return poll


def run_until_interrupted(app, poll=None) -> int:
    """Serve until Ctrl-C or SIGTERM (`kill` stops it as cleanly as Ctrl-C), then stop the app."""
    import signal

    def _terminate(_signum, _frame):
        raise KeyboardInterrupt

    signal.signal(signal.SIGTERM, _terminate)
    try:
        while True:
            time.sleep(0.1)
            if poll is not None:
                poll()
    except KeyboardInterrupt:
        pass
    finally:
        app.stop()
    return 0
