"""PNG figures of one run, drawn from its log alone, so any saved run can be re-plotted.

Figures are built with the object-oriented API (`matplotlib.figure.Figure` on an Agg canvas) and
never touch pyplot's global state: the CLI, the tests and the web app may draw at the same time.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from sandbox.errors import ConfigError
from sandbox.log import read_log
from sandbox.metrics import attitude_error_deg, position_error_m
from sandbox.plant.urdf_params import read_quadrotor, resolve_urdf

DPI = 110
SIZES = {"position": (8.0, 7.0), "errors": (8.0, 5.0), "tensions": (8.0, 4.5), "thrusts": (8.0, 4.5)}  # inches
COMPRESSION_NOTE = "compression"  # the word the tensions note always contains (tests look for it)


def _figure(name: str, meta: dict, rows: int = 1) -> tuple[Figure, list]:
    width, height = SIZES[name]
    fig = Figure(figsize=(width, height), dpi=DPI)
    FigureCanvasAgg(fig)
    # Fixed margins in inches instead of constrained layout, which doubled the time to save a figure.
    top = 0.75 if meta.get("reason") else 0.5
    fig.subplots_adjust(left=0.85 / width, right=1 - 0.2 / width, bottom=0.55 / height, top=1 - top / height,
                        hspace=0.12)
    axes = fig.subplots(rows, 1, sharex=True, squeeze=False)[:, 0].tolist()
    scenario = meta.get("scenario", {}).get("name", "?")
    title = f"{scenario} | controller {meta.get('controller', '?')} | {meta.get('status', '?')}"
    if meta.get("reason"):  # a divergence says when and why; worth reading next to the curves
        title += f"\n{meta['reason']}"
    fig.suptitle(title, fontsize=10, y=1 - 0.1 / height, va="top")
    axes[-1].set_xlabel("t (s)")
    for ax in axes:
        ax.grid(True, alpha=0.3)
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
    fig, axes = _figure("position", meta, rows=3)
    t = ch["t"]
    for i, (ax, axis) in enumerate(zip(axes, "xyz")):
        ax.plot(t, ch["x0"][:, i], color="C0", label="payload")
        ax.plot(t, ch["x0_ref"][:, i], color="k", ls="--", lw=1.0, label="reference")
        ax.set_ylabel(f"{axis}0 (m)")
        ax.ticklabel_format(axis="y", useOffset=False)  # a "+1.499" offset hides the height itself
    axes[0].legend(loc="upper right", fontsize=8)
    return fig


def errors_figure(ch: dict, meta: dict) -> Figure:
    fig, (ax_pos, ax_att) = _figure("errors", meta, rows=2)
    ax_pos.plot(ch["t"], position_error_m(ch), color="C0", label="|x0 - x0_ref|")
    ax_pos.set_ylabel("position error (m)")
    ax_att.plot(ch["t"], attitude_error_deg(ch), color="C1", label="angle(R0_ref^T R0)")
    ax_att.set_ylabel("attitude error (deg)")
    for ax in (ax_pos, ax_att):
        ax.set_ylim(bottom=0.0)
        ax.legend(loc="upper right", fontsize=8)
    return fig


def tensions_figure(ch: dict, meta: dict) -> Figure:
    fig, (ax,) = _figure("tensions", meta)
    t, tension = ch["t"], ch["tension"]
    for i in range(tension.shape[1]):
        ax.plot(t, tension[:, i], color=f"C{i}", label=f"cable {i}")
    ax.axhline(0.0, color="k", ls="--", lw=0.8, label="_zero")
    slack = tension <= 0.0
    if slack.any():  # the plant's links are rods: they push where a real cable would go slack
        ax.text(0.01, 0.97, f"tension <= 0 at {int(slack.any(axis=1).sum())} steps (min {np.nanmin(tension):.2f} N): "
                f"{COMPRESSION_NOTE}, a rod not a cable", transform=ax.transAxes, va="top", color="C3", fontsize=9,
                bbox={"facecolor": "white", "edgecolor": "C3", "alpha": 0.9})
    ax.set_ylabel("cable tension (N)")
    ax.legend(loc="upper right", fontsize=8, ncol=min(tension.shape[1], 4))
    return fig


def thrusts_figure(ch: dict, meta: dict) -> Figure:
    fig, (ax,) = _figure("thrusts", meta)
    t = ch["t"]
    for i in range(ch["thrust"].shape[1]):
        ax.plot(t, ch["thrust"][:, i], color=f"C{i}", label=f"quad {i} applied")
        ax.plot(t, ch["thrust_cmd"][:, i], color=f"C{i}", ls="--", lw=0.7, label=f"quad {i} commanded")
    limits = _thrust_limits(meta)
    if limits is not None:
        lo, hi = limits
        ax.axhline(hi, color="k", ls=":", lw=1.0, label=f"thrust_max {hi:g} N")
        if lo > 0.0:
            ax.axhline(lo, color="k", ls=":", lw=1.0, label=f"thrust_min {lo:g} N")
    ax.set_ylabel("thrust (N)")
    ax.legend(loc="upper right", fontsize=7, ncol=2)
    return fig


def make_run_figures(channels: dict, meta: dict) -> dict[str, Figure]:
    return {"position": position_figure(channels, meta), "errors": errors_figure(channels, meta),
            "tensions": tensions_figure(channels, meta), "thrusts": thrusts_figure(channels, meta)}


def write_run_plots(run_dir: Path) -> list[Path]:
    """Read run_dir/log.npz and write position.png, errors.png, tensions.png, thrusts.png beside it."""
    run_dir = Path(run_dir)
    channels, meta = read_log(run_dir / "log.npz")
    paths = []
    for name, fig in make_run_figures(channels, meta).items():
        path = run_dir / f"{name}.png"
        fig.savefig(path, dpi=DPI)  # no bbox_inches="tight": the pixel size stays figsize * dpi
        paths.append(path)
    return paths
