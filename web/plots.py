"""Live uPlot charts fed from the runner's log (last PLOT_SECONDS, decimated). Simulation thread only."""

from __future__ import annotations

import numpy as np
import viser
import viser.uplot as uplot

from sandbox.conventions import rotation_angle

PLOT_SECONDS = 10.0
PLOT_POINTS = 400
COLORS = ("#d62728", "#2ca02c", "#1f77b4", "#9467bd", "#ff7f0e", "#8c564b", "#e377c2", "#7f7f7f")


def _series(labels, dashed_last=False) -> tuple:
    out = [uplot.Series(label="t [s]")]
    for i, label in enumerate(labels):
        s = uplot.Series(label=label, stroke=COLORS[i % len(COLORS)], width=1.5)
        if dashed_last and i == len(labels) - 1:
            s = uplot.Series(label=label, stroke="#000000", width=1.5, dash=(6.0, 4.0))
        out.append(s)
    return tuple(out)


def _empty(k: int) -> tuple:
    return tuple(np.zeros(1) for _ in range(k + 1))


class Plots:
    def __init__(self, server: viser.ViserServer, folder_label: str = "Plots"):
        self.gui = server.gui
        self.folder = self.gui.add_folder(folder_label)
        self.handles: dict[str, object] = {}
        self._n = None

    def _add(self, key: str, title: str, labels, dashed_last=False):
        with self.folder:
            self.handles[key] = self.gui.add_uplot(
                data=_empty(len(labels)), series=_series(labels, dashed_last), title=title, aspect=2.0,
                scales={"x": uplot.Scale(time=False, auto=True), "y": uplot.Scale(auto=True)})

    def rebuild(self, runner) -> None:
        """(Re)create the charts whose series depend on n (the tension chart) when n changes."""
        n = runner.a.scenario.quadrotors.count
        if n == self._n:
            return
        for h in self.handles.values():
            h.remove()
        self.handles = {}
        self._add("pos", "payload position error e_x0 [m]", ("x", "y", "z"))
        self._add("att", "payload attitude error [deg]", ("angle(R0, R0d)",))
        self._add("mass", "m_bar [kg] vs plant mass", ("m_bar x", "m_bar y", "m_bar z", "true m0"), dashed_last=True)
        self._add("J", "J_bar diagonal [kg m^2]", ("J_xx", "J_yy", "J_zz"))
        self._add("T", "cable tensions [N]", tuple(f"T{i}" for i in range(n)))
        self._n = n

    def update(self, runner) -> None:
        log = runner.log
        if log is None or log.size < 2:
            return
        keep = int(PLOT_SECONDS / runner.control_dt)
        t = log.channel("t", last=keep)
        step = max(1, len(t) // PLOT_POINTS)
        sl = slice((len(t) - 1) % step, None, step)
        t = t[sl]

        def ch(name):
            return log.channel(name, last=keep)[sl]

        e_x = ch("e_x0")
        angle = np.rad2deg(rotation_angle(ch("R0"), ch("R0_ref")))
        m_bar, J_bar, m_true, tension = ch("m_bar"), ch("J_bar"), ch("payload_mass_true"), ch("tension")
        h = self.handles
        h["pos"].data = (t, *e_x.T)
        h["att"].data = (t, angle)
        h["mass"].data = (t, *m_bar.T, m_true)
        h["J"].data = (t, *J_bar.T)
        h["T"].data = (t, *tension.T)
