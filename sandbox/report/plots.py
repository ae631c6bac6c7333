"""Figures of one run, drawn from its log alone, so any saved run can be re-plotted.

The style (legends beside the axes, units, commanded dashed and applied solid, 300 dpi, PNG/PDF/SVG)
is sandbox/report/style.py's. Figures are `matplotlib.figure.Figure` objects on an Agg canvas and
never touch pyplot's global state: the CLI, the tests and the web app may draw at the same time.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from sandbox.core.errors import ConfigError
from sandbox.run.log import read_log
from sandbox.run.metrics import attitude_error_deg, position_error_m
from sandbox.plant.urdf_params import read_quadrotor, resolve_urdf
from sandbox.report import style
from sandbox.report.labels import controller_label, scenario_label

WIDTH_IN = 9.0
ROW_IN = {"position": 1.9, "errors": 2.0, "tensions": 3.2, "thrusts": 3.2}  # height of one axes, inches
ROWS = {"position": 3, "errors": 2, "tensions": 1, "thrusts": 1}
COMPRESSION_NOTE = "compression"  # the word the tensions note always contains (tests look for it)


def _figure(name: str, meta: dict) -> tuple[Figure, list]:
    scenario = scenario_label(meta.get("scenario", {}).get("name", "?"))
    title = f"{scenario} | {controller_label(meta.get('controller', '?'))} | {meta.get('status', '?')}"
    if meta.get("reason"):  # a divergence says when and why; worth reading next to the curves
        title += f"\n{meta['reason']}"
    fig, grid = style.figure(WIDTH_IN, ROWS[name], ROW_IN[name], title)
    axes = [row[0] for row in grid]
    style.label(axes[-1], xlabel="t (s)")
    return fig, axes


def _thrust_limits(meta: dict) -> tuple[float, float] | None:
    """(thrust_min, thrust_max) in N from the scenario's quadrotor URDF; None if it cannot be read
    (an old log, or a URDF moved since the run), since the plot is still useful without it."""
    try:
        quad = read_quadrotor(resolve_urdf(meta["scenario"]["quadrotors"]["urdf"]))
    except (KeyError, TypeError, ConfigError, OSError):
        return None
    return quad.thrust_min, quad.thrust_max


def position_figure(ch: dict, meta: dict) -> Figure:
    fig, axes = _figure("position", meta)
    t = ch["t"]
    for i, (ax, axis) in enumerate(zip(axes, "xyz")):
        ax.plot(t, ch["x0"][:, i], color="C0", lw=style.APPLIED["lw"], label="payload")
        ax.plot(t, ch["x0_ref"][:, i], label="reference", **style.REFERENCE)
        style.label(ax, f"{axis}0 (m)")
    style.legend_outside(axes[0])
    return fig


def errors_figure(ch: dict, meta: dict) -> Figure:
    fig, (ax_pos, ax_att) = _figure("errors", meta)
    ax_pos.plot(ch["t"], position_error_m(ch), color="C0", label="|x0 - x0_ref|")
    style.label(ax_pos, "position error (m)")
    ax_att.plot(ch["t"], attitude_error_deg(ch), color="C1", label="angle of R0_ref^T R0")
    style.label(ax_att, "attitude error (deg)")
    for ax in (ax_pos, ax_att):
        ax.set_ylim(bottom=0.0)
        style.legend_outside(ax)
    return fig


def tensions_figure(ch: dict, meta: dict) -> Figure:
    fig, (ax,) = _figure("tensions", meta)
    t, tension = ch["t"], ch["tension"]
    for i in range(tension.shape[1]):
        ax.plot(t, tension[:, i], color=f"C{i}", label=f"cable {i}")
    ax.axhline(0.0, color="k", ls="--", lw=0.8, label="_zero")
    slack = tension <= 0.0
    if slack.any():  # the plant's links are rods: they push where a real cable would go slack
        style.note_outside(ax, f"tension <= 0 at\n{int(slack.any(axis=1).sum())} steps\n(min {np.nanmin(tension):.2f} N):\n"
                           f"{COMPRESSION_NOTE},\na rod, not a cable", color="C3")
    style.label(ax, "cable tension (N)")
    style.legend_outside(ax, ncol=1 if tension.shape[1] <= 8 else 2)
    return fig


def thrusts_figure(ch: dict, meta: dict) -> Figure:
    fig, (ax,) = _figure("thrusts", meta)
    t = ch["t"]
    n = ch["thrust"].shape[1]
    for i in range(n):
        ax.plot(t, ch["thrust"][:, i], color=f"C{i}", label=f"quad {i} applied", **style.APPLIED)
        ax.plot(t, ch["thrust_cmd"][:, i], color=f"C{i}", label=f"quad {i} commanded", **style.COMMANDED)
    limits = _thrust_limits(meta)
    bounds = []
    if limits is not None:
        lo, hi = limits
        bounds.append(ax.axhline(hi, label=f"thrust_max {hi:g} N", **style.BOUND))
        if lo > 0.0:
            bounds.append(ax.axhline(lo, label=f"thrust_min {lo:g} N", **style.BOUND))
    style.label(ax, "thrust (N)")
    # One entry per quadrotor colour and one per line style, not 2 n entries.
    handles = [Line2D([], [], color=f"C{i}", label=f"quad {i}", **style.APPLIED) for i in range(n)]
    handles += [Line2D([], [], color="0.3", label="applied (after limits)", **style.APPLIED),
                Line2D([], [], color="0.3", label="commanded (before limits)", **style.COMMANDED), *bounds]
    style.legend_outside(ax, handles, ncol=1 if n <= 6 else 2)
    return fig


def make_run_figures(channels: dict, meta: dict) -> dict[str, Figure]:
    """The four figures, each with the run's live events (a web session's changes of mass,
    disturbance, gains, pause) marked where they happened."""
    figures = {"position": position_figure(channels, meta), "errors": errors_figure(channels, meta),
               "tensions": tensions_figure(channels, meta), "thrusts": thrusts_figure(channels, meta)}
    for fig in figures.values():
        style.mark_events(fig.axes, meta.get("events", []))
    return figures


def write_run_plots(run_dir: Path, formats=style.DEFAULT_FORMATS) -> list[Path]:
    """Read run_dir/log.npz and write position, errors, tensions and thrusts beside it, one file per
    format (e.g. position.png, position.pdf)."""
    run_dir = Path(run_dir)
    channels, meta = read_log(run_dir / "log.npz")
    paths = []
    for name, fig in make_run_figures(channels, meta).items():
        paths += style.save(fig, run_dir / name, formats)
    return paths
