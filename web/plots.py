"""Live uPlot charts of the last PLOT_SECONDS of one run or two side by side (the second dashed),
fed from the runners' logs (the live app) or from saved logs (replay). Simulation or playback
thread only.

Every chart shares one time axis: the run that reached furthest sets it, and a run that ended
earlier (diverged, say) holds its last logged value from there on. The estimate charts draw the
bounds the adaptive estimates are held in (the scenario's `controller.adaptation`), so a true mass
above m_max reads as what it is.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np
import viser
import viser.uplot as uplot

from sandbox.core.conventions import rotation_angle

PLOT_SECONDS = 10.0
PLOT_POINTS = 400
PLOTS_ORDER = 100  # below the controls (web/controls.py ORDER)
COLORS = ("#d62728", "#2ca02c", "#1f77b4", "#9467bd", "#ff7f0e", "#8c564b", "#e377c2", "#7f7f7f")
TRUE = "#000000"
BOUND = "#888888"


@dataclass
class Window:
    """One run's last rows: times t (m,) and get(name) -> (m, ...) rows of the same steps."""

    t: np.ndarray
    get: Callable[[str], np.ndarray]
    has: Callable[[str], bool]


def live_window(runner, seconds: float = PLOT_SECONDS) -> Window:
    log = runner.log
    keep = int(seconds / runner.control_dt)
    return Window(log.channel("t", last=keep), lambda name: log.channel(name, last=keep), lambda name: name in log)


def log_window(channels: dict, row: int, control_dt: float, seconds: float = PLOT_SECONDS) -> Window:
    lo = max(0, row + 1 - int(seconds / control_dt))
    return Window(channels["t"][lo:row + 1], lambda name: channels[name][lo:row + 1], lambda name: name in channels)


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
    out = [uplot.Series(label="t [s]")]
    for lane, name in enumerate(spec.names):
        suffix = f" ({name})" if len(spec.names) > 1 else ""
        for i, label in enumerate(labels):
            # The ignore: viser's Series type has no None for `dash`; None (sent as null) is uPlot's solid line.
            out.append(uplot.Series(label=label + suffix, stroke=COLORS[i % len(COLORS)], width=1.5,
                                    dash=(6.0, 4.0) if lane else None))  # type: ignore[typeddict-item]
    if true_label:
        out.append(uplot.Series(label=true_label, stroke=TRUE, width=1.5, dash=(2.0, 3.0)))
    for label in bounds:
        out.append(uplot.Series(label=label, stroke=BOUND, width=1.0, dash=(8.0, 3.0, 2.0, 3.0)))
    return tuple(out)


class Plots:
    def __init__(self, server: viser.ViserServer, folder_label: str = "Plots"):
        self.gui = server.gui
        self.folder = self.gui.add_folder(folder_label, order=PLOTS_ORDER)
        self.handles: dict[str, viser.GuiUplotHandle] = {}
        self.spec: PlotSpec | None = None

    def _add(self, key: str, title: str, series: tuple):
        with self.folder:
            self.handles[key] = self.gui.add_uplot(
                data=tuple(np.zeros(1) for _ in series), series=series, title=title, aspect=2.0,
                scales={"x": uplot.Scale(time=False, auto=True), "y": uplot.Scale(auto=True)})

    def rebuild(self, runners) -> None:
        """The charts for these runs (live); kept when their series are the same."""
        wind = all("wind_velocity" in r.log for r in runners)
        self.configure(PlotSpec.of([r.scenario for r in runners], [r.scenario.controller.name for r in runners],
                                   wind))

    def configure(self, spec: PlotSpec) -> None:
        if spec == self.spec:
            return
        for h in self.handles.values():
            h.remove()
        self.handles = {}
        names = spec.names
        how = f" — solid {names[0]}, dashed {names[1]}" if len(names) > 1 else ""
        self._add("pos", "payload position error e_x0 [m]" + how, _series(spec, ("x", "y", "z")))
        self._add("att", "payload attitude error [deg]" + how, _series(spec, ("angle(R0, R0d)",)))
        m_bounds = ("m_min (bound)", "m_max (bound)") if spec.m_bounds else ()
        self._add("mass", "m_bar [kg] against the plant's true mass" + how,
                  _series(spec, ("m_bar x", "m_bar y", "m_bar z"), "true m0", m_bounds))
        J_bounds = ("J_max xx", "J_max yy", "J_max zz") if spec.J_max else ()
        self._add("J", "J_bar diagonal [kg m^2]" + how, _series(spec, ("J_xx", "J_yy", "J_zz"), None, J_bounds))
        self._add("T", "cable tensions [N]" + how, _series(spec, tuple(f"T{i}" for i in range(spec.n))))
        if spec.wind:
            self._add("wind", "wind at the payload [m/s] (world x, y, z)" + how, _series(spec, ("w_x", "w_y", "w_z")))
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
        h["pos"].data = (grid, *each("e_x0", 3))
        h["att"].data = (grid, *each("", 1, lambda w, idx: np.rad2deg(rotation_angle(w.get("R0")[idx],
                                                                                      w.get("R0_ref")[idx]))))
        bounds = [const(v) for v in spec.m_bounds] if spec.m_bounds else []
        h["mass"].data = (grid, *each("m_bar", 3), lane("payload_mass_true", 0, 1)[0], *bounds)
        h["J"].data = (grid, *each("J_bar", 3), *([const(v) for v in spec.J_max] if spec.J_max else []))
        h["T"].data = (grid, *each("tension", spec.n))
        if spec.wind:
            h["wind"].data = (grid, *self._payload_wind(windows, rows, grid))

    @staticmethod
    def _payload_wind(windows, rows, grid) -> list[np.ndarray]:
        out = []
        for w, idx in zip(windows, rows):
            if idx is None or not w.has("wind_velocity"):
                out += [np.zeros(len(grid))] * 3
            else:
                out += list(w.get("wind_velocity")[idx][:, -1, :].T)  # the last body is the payload
        return out
