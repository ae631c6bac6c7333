"""`sandbox serve --replay DIR`: any saved log played back in the web app's scene and plots.

DIR is a run folder (log.npz, as `sandbox run`, the web app's Save or `sandbox run --replay-events`
write it), a `sandbox compare` folder or a side-by-side save (DIR/<controller>/log.npz), or a
sweep folder (DIR/runs/<run_id>/log.npz). With two logs in the folder both are shown, the second
ghosted in the scene and dashed in the plots, as in the live side-by-side mode; the menus pick any
other pair.

The page has a time scrubber (the slider, and a box that takes a time in seconds), Play/Pause and
a speed. The scene at time t shows each log's last row at or before t (a run that ended earlier
stays where it ended). One playback thread draws; GUI callbacks only change what it is asked to
show and wake it, as in the live app.
"""

from __future__ import annotations

import threading
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from sandbox.run.assembly import attachment_points
from sandbox.config.load import load_scenario
from sandbox.config.scenario import Scenario
from sandbox.core.errors import ConfigError
from sandbox.run.log import read_log
from sandbox.report.geometry import attachment_world, quad_arm_length
from web.acks import PageAcks
from web.controls import ORDER, PAGE_HTML, fmt
from web.loop import Loop, run_until_interrupted
from web.plots import Plots, PlotSpec, log_window
from web.scene import PATH_DECIMATE, PATH_SECONDS, Scene

SPEEDS = {"x0.25": 0.25, "x0.5": 0.5, "x1": 1.0, "x2": 2.0, "x4": 4.0, "x8": 8.0}
FRAME_S = 1.0 / 30.0  # playing: a log replays smoothly at 30 frames/s, and leaves the CPU to the page
PLOT_S = 1.0 / 10.0
IDLE_S = 0.5  # paused: a look now and then; a seek or Play wakes the thread at once
NONE = "none"


@dataclass
class Recording:
    label: str
    channels: dict
    meta: dict
    scenario: Scenario
    control_dt: float
    rho: np.ndarray

    @property
    def t(self) -> np.ndarray:
        return self.channels["t"]

    def row(self, t: float) -> int:
        """The last row at or before t (the first row before the log starts)."""
        return int(np.clip(np.searchsorted(self.t, t + 1e-9 * self.control_dt, side="right") - 1, 0, len(self.t) - 1))


def find_logs(root: str | Path) -> dict[str, Path]:
    """label -> folder holding a log.npz: DIR itself, else DIR/*/ and DIR/runs/*/ (sorted)."""
    root = Path(root)
    if (root / "log.npz").is_file():
        return {root.name or str(root): root}
    found = sorted({p.parent for pattern in ("*/log.npz", "runs/*/log.npz") for p in root.glob(pattern)})
    if not found:
        raise ConfigError("--replay", f"no log.npz in {root} nor in its subfolders; give a folder that `sandbox run`, "
                          "`sandbox compare`, `sandbox sweep` or the web app's Save wrote")
    return {str(p.relative_to(root)): p for p in found}


def load_recording(label: str, folder: Path) -> Recording:
    channels, meta = read_log(folder / "log.npz")
    try:
        scenario = load_scenario(meta["scenario"])
    except (KeyError, ConfigError) as exc:
        raise ConfigError("--replay", f"{folder / 'log.npz'}: its metadata holds no scenario this version can read "
                          f"({exc})") from None
    if not len(channels.get("t", ())):
        raise ConfigError("--replay", f"{folder / 'log.npz'} holds no rows")
    return Recording(label, channels, meta, scenario, 1.0 / scenario.rates.control_hz, attachment_points(scenario))


class ReplayApp:
    def __init__(self, root: str | Path, host: str = "127.0.0.1", port: int = 8080):
        import viser

        self.logs = find_logs(root)
        labels = list(self.logs)
        self._cache: dict[str, Recording] = {}
        self.selected = [self._load(labels[0])] + ([self._load(labels[1])] if len(labels) == 2 else [])
        self.host = host
        self.server = viser.ViserServer(host=host, port=port, verbose=False)
        self.server.gui.configure_theme(control_width="large")
        self._lock = threading.RLock()
        self.loop = Loop("playback", self._tick)
        # Each scene goes when every page has applied the last, as in the live app (web/acks.py).
        self.acks = acks = PageAcks(on_ack=self.loop.wake)
        self.server.on_client_connect(acks.add)
        self.server.on_client_disconnect(lambda client: acks.remove(client.client_id))
        self._last_wall = self._last_plot = 0.0
        self.playing = False
        self.speed = 1.0
        self.t = self.t_start
        self._dirty = True  # the scene must be drawn (time or selection changed)
        self._reconfigure = False  # the selection changed: scene, plots and scrubber follow
        self.frames = 0
        gui = self.server.gui
        self.status = gui.add_markdown("", order=ORDER["status"])
        self.page = gui.add_html(PAGE_HTML, order=ORDER["page"])
        with gui.add_folder("Replay", order=ORDER["run"]):
            self.time = gui.add_slider("time [s]", self.t_start, self.t_end, self._step_s(), self.t_start)
            with gui.add_form(None) as self.time_form:
                self.time_box = gui.add_text("time = [s]", fmt(self.t_start),
                                             hint="type a time in seconds, then Enter")
            self.time_message = gui.add_markdown("", visible=False)
            self.play = gui.add_button("Play")
            self.speed_menu = gui.add_dropdown("Speed", tuple(SPEEDS), initial_value="x1")
            self.run_menu = gui.add_dropdown("Log", tuple(labels), initial_value=self.selected[0].label)
            self.side_menu = gui.add_dropdown("Side by side", (NONE, *labels),
                                              initial_value=self.selected[1].label if len(self.selected) > 1 else NONE,
                                              hint="a second log, ghosted in the scene and dashed in the plots")
        self.scene = Scene(self.server)
        self.side_scene: Scene | None = None
        self.plots = Plots(self.server)
        self._local = threading.local()
        self._wire()
        self._configure()

    # ------------------------------------------------------------------ what is shown
    def _load(self, label: str) -> Recording:
        if label not in self._cache:
            self._cache[label] = load_recording(label, self.logs[label])
        return self._cache[label]

    @property
    def t_start(self) -> float:
        return min(float(r.t[0]) for r in self.selected)

    @property
    def t_end(self) -> float:
        return max(float(r.t[-1]) for r in self.selected)

    def _step_s(self) -> float:
        return max(self.selected[0].control_dt, 0.01)

    @property
    def url(self) -> str:
        host = "127.0.0.1" if self.host in ("0.0.0.0", "::", "") else self.host
        return f"http://{host}:{self.server.get_port()}"

    def _configure(self) -> None:
        """Scene, plots and the scrubber for the logs selected (playback thread or constructor)."""
        first = self.selected[0]
        self.scene.configure(first.scenario, first.channels["x0_ref"][:: max(1, len(first.t) // 3000)],
                             quad_arm_length(first.scenario))
        if len(self.selected) > 1:
            if self.side_scene is None:
                self.side_scene = Scene(self.server, prefix="/side", ghost=True)
            self.side_scene.configure(self.selected[1].scenario, np.zeros((0, 3)), quad_arm_length(self.selected[1].scenario))
        elif self.side_scene is not None:
            self.side_scene.hide()
        names = [r.scenario.controller.name if len(self.selected) == 1 or
                 self.selected[0].scenario.controller.name != self.selected[1].scenario.controller.name else r.label
                 for r in self.selected]
        wind = all("wind_velocity" in r.channels for r in self.selected)
        self.plots.configure(PlotSpec.of([r.scenario for r in self.selected], names, wind))
        self._muted(lambda: self._set_slider_range())
        self.t = min(max(self.t, self.t_start), self.t_end)
        self._dirty = True

    def _set_slider_range(self) -> None:
        self.time.min, self.time.max, self.time.step = self.t_start, self.t_end, self._step_s()

    def _muted(self, fn) -> None:
        self._local.syncing = True
        try:
            fn()
        finally:
            self._local.syncing = False

    # ------------------------------------------------------------------ GUI callbacks (Viser's pool)
    def _wire(self) -> None:
        def on(handle, fn):
            @handle.on_update
            def _(_event):
                if not getattr(self._local, "syncing", False):
                    fn(handle.value)

        on(self.time, self.seek)
        on(self.speed_menu, lambda v: self.set_speed(SPEEDS[v]))
        on(self.run_menu, lambda v: self.select(v, None if len(self.selected) < 2 else self.selected[1].label))
        on(self.side_menu, lambda v: self.select(self.selected[0].label, None if v == NONE else v))
        self.play.on_click(lambda _e: self.toggle())

        @self.time_form.on_submit
        def _(_event):
            text = self.time_box.value
            try:
                t = float(text)
                if not self.t_start <= t <= self.t_end:
                    raise ValueError
            except ValueError:
                self.time_message.content = (f"<span style='color:#c92a2a'>time: {text.strip()!r} is not a time in "
                                             f"this log; allowed: [{self.t_start:g}, {self.t_end:g}] s</span>")
                self.time_message.visible = True
                self.time_box.value = fmt(self.t)
                return
            self.time_message.visible = False
            self.seek(t)

    def seek(self, t: float) -> None:
        with self._lock:
            self.t = min(max(float(t), self.t_start), self.t_end)
            self._dirty = True
        self.loop.wake()

    def toggle(self) -> None:
        with self._lock:
            self.playing = not self.playing
            if self.playing and self.t >= self.t_end:  # Play at the end starts over
                self.t = self.t_start
            self._dirty = True
        self.loop.wake()

    def set_speed(self, speed: float) -> None:
        with self._lock:
            self.speed = float(speed)
        self.loop.wake()

    def select(self, label: str, side: str | None) -> None:
        recordings = [self._load(label)] + ([self._load(side)] if side is not None and side != label else [])
        with self._lock:
            self.selected = recordings
            self._reconfigure = True
        self.loop.wake()

    # ------------------------------------------------------------------ the playback thread
    def draw(self, t: float, plots: bool = True) -> list[int]:
        """The scene (and plots) at time t; returns each shown log's row."""
        rows = []
        scenes = [self.scene] if self.side_scene is None else [self.scene, self.side_scene]
        for rec, scene in zip(self.selected, scenes):
            ch, row = rec.channels, rec.row(t)
            keep = int(PATH_SECONDS / rec.control_dt)
            pts = ch["x0"][max(0, row + 1 - keep): row + 1]
            path = pts[(len(pts) - 1) % PATH_DECIMATE:: PATH_DECIMATE]
            attach = attachment_world(ch["x0"][row], ch["R0"][row], rec.rho)
            scene.draw(ch["x"][row], ch["R"][row], ch["x0"][row], ch["R0"][row], attach, ch["x0_ref"][row],
                       ch["R0_ref"][row], ch["tension"][row], ch["taut"][row] if "taut" in ch else None,
                       ch["broken"][row] if "broken" in ch else None, path,
                       ch["wind_velocity"][row] if "wind_velocity" in ch else None,
                       ch["rotor_at_limit"][row] if "rotor_at_limit" in ch else None)
            rows.append(row)
        if plots:
            self.plots.update([log_window(r.channels, row, r.control_dt, events=r.meta.get("events", []))
                               for r, row in zip(self.selected, rows)])
        self.frames += 1
        return rows

    def _status(self, rows: list[int]) -> None:
        parts = []
        for rec, row in zip(self.selected, rows):
            end = float(rec.t[-1])
            status = rec.meta.get("status", "?")
            parts.append(f"{rec.label}: {rec.scenario.name} [{rec.scenario.controller.name}], {status}"
                         f"{' at t = %.3f s' % end if status != 'completed' else ''}")
        state = "playing" if self.playing else "paused"
        self.status.content = (f"**replay t = {self.t:.3f} s** of [{self.t_start:.3f}, {self.t_end:.3f}] | "
                               f"speed x{self.speed:g} | **{state}**  \n" + "  \n".join(parts))

    def _tick(self) -> float:
        """One turn of the playback thread; returns the wait before the next."""
        now = time.perf_counter()
        with self._lock:
            if self._reconfigure:
                self._reconfigure = False
                self._configure()
                self._muted(lambda: setattr(self.run_menu, "value", self.selected[0].label))
                self._muted(lambda: setattr(self.side_menu, "value",
                                            self.selected[1].label if len(self.selected) > 1 else NONE))
            if self.playing:
                self.t = min(self.t + self.speed * (now - self._last_wall), self.t_end)
                self._dirty = True
                if self.t >= self.t_end:
                    self.playing = False
            draw = self._dirty and self.acks.ready()  # else drawn when the pages have caught up
            self._dirty = self._dirty and not draw
            t, playing = self.t, self.playing
        self._last_wall = now
        if draw:
            plots = not playing or now - self._last_plot >= PLOT_S
            rows = self.draw(t, plots=plots)
            self.acks.frame_sent()
            if plots:
                self._last_plot = now
            self._muted(lambda: self._show_time(t, playing))
            self._status(rows)
        return max(0.0, FRAME_S - (time.perf_counter() - now)) if playing else IDLE_S

    def _show_time(self, t: float, playing: bool) -> None:
        if abs(self.time.value - t) > 1e-12:
            # The ignores: viser's `value` has a setter, but not next to its getter, so mypy sees none.
            self.time.value = t  # type: ignore[misc]
        self.time_box.value = fmt(round(t, 6))  # type: ignore[misc]
        label = "Pause" if playing else "Play"
        if self.play.label != label:
            self.play.label = label

    def start(self) -> "ReplayApp":
        self._last_wall = time.perf_counter()
        self.loop.start()
        return self

    def stop(self) -> None:
        self.loop.stop()
        self.server.stop()


def serve_replay(root, host: str = "127.0.0.1", port: int = 8080) -> int:
    """`sandbox serve --replay DIR`: until Ctrl-C."""
    app = ReplayApp(root, host=host, port=port).start()
    shown = " and ".join(r.label for r in app.selected)
    print(f"sandbox serve: {app.url}  (replay of {shown}, {len(app.logs)} log(s) in {root}; Ctrl-C to stop)",
          flush=True)
    return run_until_interrupted(app)
