"""Live uPlot charts of the last PLOT_SECONDS of one run or two side by side (the second dashed),
fed from the runners' logs (the live app) or from saved logs (replay). Simulation or playback
thread only.

Every chart shares one time axis: the run that reached furthest sets it, and a run that ended
earlier (diverged, say) holds its last logged value from there on. The estimate charts draw the
bounds the adaptive estimates are held in (the scenario's `controller.adaptation`), so a true mass
above m_max reads as what it is.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np
import viser
import viser.uplot as uplot

from sandbox.core.conventions import rotation_angle
from sandbox.report.labels import controller_label, timed_events

PLOT_SECONDS = 10.0
PLOT_POINTS = 400
PLOTS_ORDER = 100  # below the controls (web/controls.py ORDER)
COLORS = ("#d62728", "#2ca02c", "#1f77b4", "#9467bd", "#ff7f0e", "#8c564b", "#e377c2", "#7f7f7f")
# The second run side by side: another family of colours (and dashed), so no curve of one run can be
# taken for the other's.
COLORS_SIDE = ("#ff9e1b", "#17becf", "#b07aa1", "#bcbd22", "#f1ce63", "#86bcb6", "#ff9d9a", "#79706e")
TRUE = "#000000"
BOUND = "#888888"
EVENTS = "#555555"
RECENT_EVENTS = 4  # live changes listed under the plots
# uPlot's legend draws each series' colour only (its marker style is one for the whole chart), so a
# label ends with its line's style, drawn in text, wherever a chart holds more than one style.
SECOND_RUN_DASH, TRUE_DASH, BOUND_DASH = (6.0, 4.0), (2.0, 3.0), (8.0, 3.0, 2.0, 3.0)
STYLE_GLYPH = {None: "\u2014\u2014", SECOND_RUN_DASH: "- - -", TRUE_DASH: "\u00b7\u00b7\u00b7", BOUND_DASH: "\u2014\u00b7\u2014"}


@dataclass
class Window:
    """One run's last rows: times t (m,) and get(name) -> (m, ...) rows of the same steps, and the
    run's live events (Runner.apply_event's records)."""

    t: np.ndarray
    get: Callable[[str], np.ndarray]
    has: Callable[[str], bool]
    events: list = field(default_factory=list)


def live_window(runner, seconds: float = PLOT_SECONDS) -> Window:
    log = runner.log
    keep = int(seconds / runner.control_dt)
    return Window(log.channel("t", last=keep), lambda name: log.channel(name, last=keep), lambda name: name in log,
                  runner.events)


def log_window(channels: dict, row: int, control_dt: float, seconds: float = PLOT_SECONDS,
               events: list | None = None) -> Window:
    lo = max(0, row + 1 - int(seconds / control_dt))
    return Window(channels["t"][lo:row + 1], lambda name: channels[name][lo:row + 1], lambda name: name in channels,
                  events or [])


def event_spikes(grid: np.ndarray, marks: list[tuple[float, str]]) -> np.ndarray:
    """A series on the 0..1 `events` scale: a spike from 0 to 1 at the grid point of each event in
    the window, NaN (no line) elsewhere, so each live change reads as a vertical mark."""
    out = np.full(len(grid), np.nan)
    for t, _ in marks:
        if len(grid) < 3 or not grid[0] <= t <= grid[-1]:
            continue
        i = int(np.clip(np.searchsorted(grid, t), 1, len(grid) - 2))
        out[i - 1], out[i], out[i + 1] = 0.0, 1.0, 0.0
    return out


@dataclass(frozen=True)
class PlotSpec:
    """What the charts show: the runs' names, the cable count, and the bounds to draw."""

    names: tuple
    n: int
    m_bounds: tuple | None  # (m_min, m_max) kg when the adaptation is on
    J_max: tuple | None
    wind: bool

    @classmethod
    def of(cls, scenarios: list, names: list[str], wind: bool) -> "PlotSpec":
        s = scenarios[0]
        ad = s.controller.adaptation
        adaptive = ad.enabled and "adaptive_neuro" in names
        return cls(tuple(names), s.quadrotors.count, (ad.m_min, ad.m_max) if adaptive else None,
                   tuple(ad.J_max) if adaptive else None, wind)


def _series(spec: PlotSpec, labels, true_label=None, bounds=()) -> tuple:
    side = len(spec.names) > 1
    styled = side or bool(true_label) or bool(bounds)  # more than one line style in the chart
    mark = (lambda label, dash: f"{label} {STYLE_GLYPH[dash]}") if styled else (lambda label, dash: label)
    out = [uplot.Series(label="t [s]")]
    for lane, name in enumerate(spec.names):
        dash = SECOND_RUN_DASH if lane else None
        palette = COLORS_SIDE if lane else COLORS
        for i, label in enumerate(labels):
            text = mark(label, dash) + (f" {controller_label(name)}" if side else "")
            # The ignore: viser's Series type has no None for `dash`; None (sent as null) is uPlot's solid line.
            out.append(uplot.Series(label=text, stroke=palette[i % len(palette)], width=1.5,
                                    dash=dash))  # type: ignore[typeddict-item]
    if true_label:
        out.append(uplot.Series(label=mark(true_label, TRUE_DASH), stroke=TRUE, width=1.5, dash=TRUE_DASH))
    for label in bounds:
        out.append(uplot.Series(label=mark(label, BOUND_DASH), stroke=BOUND, width=1.0, dash=BOUND_DASH))
    out.append(uplot.Series(label="live change", stroke=EVENTS, width=1.0, scale="events", spanGaps=False))
    return tuple(out)


class Plots:
    def __init__(self, server: viser.ViserServer, folder_label: str = "Plots"):
        self.gui = server.gui
        self.folder = self.gui.add_folder(folder_label, order=PLOTS_ORDER)
        with self.folder:
            self.key = self.gui.add_markdown("")  # side by side: which run is solid, which dashed
            self.events = self.gui.add_markdown("")  # the last live changes, in words
        self.handles: dict[str, viser.GuiUplotHandle] = {}  # the charts on screen, by key
        # Every chart made so far, by what it shows. A chart the runs no longer need is hidden, never
        # removed: a page still drawing the updates sent before a removal would apply them to a chart
        # it no longer has (a console error per update), and the same runs again reuse it.
        self._made: dict[str, viser.GuiUplotHandle] = {}
        self.spec: PlotSpec | None = None

    def _add(self, key: str, title: str, series: tuple):
        made = self._made.get(repr((key, title, series)))
        if made is not None:
            made.order = PLOTS_ORDER + len(self.handles)
            made.visible = True
            self.handles[key] = made
            return
        with self.folder:
            self.handles[key] = self._made[repr((key, title, series))] = self.gui.add_uplot(
                data=tuple(np.zeros(1) for _ in series), series=series, title=title, aspect=2.0,
                order=PLOTS_ORDER + len(self.handles),
                scales={"x": uplot.Scale(time=False, auto=True), "y": uplot.Scale(auto=True),
                        "events": uplot.Scale(auto=False, range=(0.0, 1.0))})

    def rebuild(self, runners) -> None:
        """The charts for these runs (live); kept when their series are the same."""
        wind = all("wind_velocity" in r.log for r in runners)
        self.configure(PlotSpec.of([r.scenario for r in runners], [r.scenario.controller.name for r in runners],
                                   wind))

    def configure(self, spec: PlotSpec) -> None:
        if spec == self.spec:
            return
        for h in self.handles.values():
            h.visible = False
        self.handles = {}
        names = spec.names
        # Which run is which is said once, above the charts: a title naming both is clipped at the panel's width.
        key = (f"solid: **{controller_label(names[0])}**, dashed: **{controller_label(names[1])}**"
               if len(names) > 1 else "")
        if self.key.content != key:
            self.key.content = key
        self._add("pos", "payload position error e_x0 [m]", _series(spec, ("x", "y", "z")))
        self._add("att", "payload attitude error [deg]", _series(spec, ("angle(R0, R0d)",)))
        m_bounds = ("m_min (bound)", "m_max (bound)") if spec.m_bounds else ()
        self._add("mass", "m_bar [kg] against the plant's true mass",
                  _series(spec, ("m_bar x", "m_bar y", "m_bar z"), "true m0", m_bounds))
        J_bounds = ("J_max xx", "J_max yy", "J_max zz") if spec.J_max else ()
        self._add("J", "J_bar diagonal [kg m^2]", _series(spec, ("J_xx", "J_yy", "J_zz"), None, J_bounds))
        self._add("T", "cable tensions [N]", _series(spec, tuple(f"T{i}" for i in range(spec.n))))
        if spec.wind:
            self._add("wind", "wind at the payload [m/s] (world x, y, z)", _series(spec, ("w_x", "w_y", "w_z")))
        self.spec = spec

    def update_live(self, runners) -> None:
        if any(r.log is None for r in runners) or max(r.log.size for r in runners) < 2:
            return
        self.update([live_window(r) for r in runners if r.log.size])

    def update(self, windows: list[Window]) -> None:
        """One refresh from each run's window (in the order of the spec's names)."""
        if self.spec is None or not windows:
            return
        ref = max(windows, key=lambda w: w.t[-1] if len(w.t) else -np.inf)
        t = ref.t
        if len(t) < 2:
            return
        step = max(1, len(t) // PLOT_POINTS)
        grid = t[(len(t) - 1) % step::step]
        rows = [np.clip(np.searchsorted(w.t, grid, side="right") - 1, 0, len(w.t) - 1) if len(w.t) else None
                for w in windows]

        def lane(name: str, i: int, width: int) -> list[np.ndarray]:
            w, idx = windows[i], rows[i]
            if idx is None or not w.has(name):
                return [np.zeros(len(grid))] * width
            data = w.get(name)[idx]
            return list(data.reshape(len(grid), -1).T)

        def each(name, width, fn=None) -> list[np.ndarray]:
            out = []
            for i in range(len(windows)):
                if fn is None:
                    out += lane(name, i, width)
                else:
                    w, idx = windows[i], rows[i]
                    out.append(fn(w, idx) if idx is not None else np.zeros(len(grid)))
            return out

        spec, h = self.spec, self.handles
        const = lambda v: np.full(len(grid), float(v))  # noqa: E731
        marks = timed_events(windows[0].events)  # the first run's: side by side, every change acts on both
        spikes = event_spikes(grid, marks)
        h["pos"].data = (grid, *each("e_x0", 3), spikes)
        h["att"].data = (grid, *each("", 1, lambda w, idx: np.rad2deg(rotation_angle(w.get("R0")[idx],
                                                                                      w.get("R0_ref")[idx]))), spikes)
        bounds = [const(v) for v in spec.m_bounds] if spec.m_bounds else []
        h["mass"].data = (grid, *each("m_bar", 3), lane("payload_mass_true", 0, 1)[0], *bounds, spikes)
        h["J"].data = (grid, *each("J_bar", 3), *([const(v) for v in spec.J_max] if spec.J_max else []), spikes)
        h["T"].data = (grid, *each("tension", spec.n), spikes)
        if spec.wind:
            h["wind"].data = (grid, *self._payload_wind(windows, rows, grid), spikes)
        text = ("live changes: " + "; ".join(f"t = {t:.2f} s {words}" for t, words in marks[-RECENT_EVENTS:])
                if marks else "")
        if self.events.content != text:
            self.events.content = text

    @staticmethod
    def _payload_wind(windows, rows, grid) -> list[np.ndarray]:
        out = []
        for w, idx in zip(windows, rows):
            if idx is None or not w.has("wind_velocity"):
                out += [np.zeros(len(grid))] * 3
            else:
                out += list(w.get("wind_velocity")[idx][:, -1, :].T)  # the last body is the payload
        return out
