"""The one figure style of every command (`sandbox plot`, `run --plot`, `compare`, `sweep`, `crosscheck`).

Rules, each applied here so no figure can forget it:
- legends sit outside the data, in a column right of the axes (`legend_outside`), and notes go
  below that legend, never on the curves;
- every axis carries its unit, `quantity (unit)`; a dimensionless one says `(-)`;
- a commanded signal is dashed and thin, what was applied solid (`COMMANDED`, `APPLIED`); a true
  value is solid black (`TRUE`), a bound dotted grey (`BOUND`), a reference dashed black
  (`REFERENCE`);
- PNG at 300 dpi; PDF and SVG on request (`--format png,pdf,svg`). Pixel size is figsize x 300,
  exactly (no `bbox_inches="tight"`), so the layout is what the margins below say.

Nothing here touches pyplot or the global rcParams: figures are `matplotlib.figure.Figure` objects on
an Agg canvas, and every size and style is passed explicitly, so figures can be drawn from several
threads at once (the CLI, the tests, a web app).
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

from sandbox.core.errors import ConfigError
from sandbox.report.labels import timed_events

if TYPE_CHECKING:  # matplotlib takes about 0.4 s to import: `figure` imports it, parse_formats need not
    from matplotlib.figure import Figure

DPI = 300
FORMATS = ("png", "pdf", "svg")
DEFAULT_FORMATS = ("png",)

FONT = 9  # axis labels and ticks, pt
SMALL = 8  # legends and notes
TITLE = 10

LEGEND_IN = 2.1  # width of the legend column right of the axes, inches
LEFT_IN, RIGHT_PAD_IN, BOTTOM_IN, TOP_IN = 0.85, 0.15, 0.55, 0.5

# Line keyword arguments, splatted into matplotlib calls whose parameters each have their own type.
LineStyle = dict[str, Any]
APPLIED: LineStyle = {"ls": "-", "lw": 1.4}
COMMANDED: LineStyle = {"ls": "--", "lw": 0.9}
TRUE: LineStyle = {"color": "k", "ls": "-", "lw": 1.1}
BOUND: LineStyle = {"color": "0.45", "ls": ":", "lw": 1.3}
REFERENCE: LineStyle = {"color": "k", "ls": "--", "lw": 0.9}
CONTROLLER_COLORS = {"baseline": "tab:blue", "adaptive_neuro": "tab:red"}  # the same in every command
AXIS_NAMES = ("x", "y", "z")  # the [1], [2], [3] of the paper's per-axis estimates


def parse_formats(text: str | None) -> tuple[str, ...]:
    """`--format` value -> formats, e.g. 'png,pdf' -> ('png', 'pdf'); None -> ('png',)."""
    if text is None:
        return DEFAULT_FORMATS
    formats = tuple(dict.fromkeys(f.strip().lower().lstrip(".") for f in text.split(",") if f.strip()))
    bad = [f for f in formats if f not in FORMATS]
    if bad or not formats:
        raise ConfigError("--format", f"allowed: {', '.join(FORMATS)} (comma-separated, e.g. png,pdf); got '{text}'")
    return formats


def figure(width_in: float, rows: int, row_height_in: float, title: str, cols: int = 1,
           sharex: bool | Literal["none", "all", "row", "col"] = True,
           legend: bool = True, hspace_in: float = 0.25, wspace_in: float = 0.0,
           bottom_in: float = BOTTOM_IN) -> tuple[Figure, list[list]]:
    """A figure of rows x cols axes with fixed margins in inches and, when `legend`, a column of
    LEGEND_IN inches on the right for the legends. Returns (figure, axes[row][col])."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    lines = title.count("\n") + 1
    top = TOP_IN + 0.17 * (lines - 1)
    height = bottom_in + top + rows * row_height_in + (rows - 1) * hspace_in
    fig = Figure(figsize=(width_in, height), dpi=DPI)
    FigureCanvasAgg(fig)
    right = (LEGEND_IN if legend else 0.0) + RIGHT_PAD_IN
    plot_w = width_in - LEFT_IN - right - (cols - 1) * wspace_in
    fig.subplots_adjust(left=LEFT_IN / width_in, right=1.0 - right / width_in, bottom=bottom_in / height,
                        top=1.0 - top / height, hspace=hspace_in / row_height_in,
                        wspace=wspace_in / (plot_w / cols) if cols > 1 else 0.2)
    axes = fig.subplots(rows, cols, sharex=sharex, squeeze=False).tolist()
    fig.suptitle(title, fontsize=TITLE, y=1.0 - 0.1 / height, va="top")
    for row in axes:
        for ax in row:
            style_axes(ax)
    return fig, axes


def style_axes(ax) -> None:
    ax.grid(True, alpha=0.3, lw=0.6)
    ax.tick_params(labelsize=FONT - 1)
    ax.xaxis.label.set_fontsize(FONT)
    ax.yaxis.label.set_fontsize(FONT)
    ax.ticklabel_format(axis="y", useOffset=False)  # an offset like "+1.499" hides the value itself


def label(ax, ylabel: str | None = None, xlabel: str | None = None) -> None:
    """Axis labels at the style's size; each must end in its unit, e.g. 'tension (N)'."""
    if ylabel is not None:
        ax.set_ylabel(ylabel, fontsize=FONT)
    if xlabel is not None:
        ax.set_xlabel(xlabel, fontsize=FONT)


def legend_outside(ax, handles=None, labels=None, title: str | None = None, ncol: int = 1):
    """The legend in the column right of `ax`, top-aligned with it: never over the data."""
    kwargs = {"loc": "upper left", "bbox_to_anchor": (1.02, 1.0), "borderaxespad": 0.0, "fontsize": SMALL,
              "frameon": False, "ncol": ncol, "handlelength": 2.6, "title": title, "title_fontsize": SMALL,
              "alignment": "left"}
    if handles is not None:
        return ax.legend(handles, labels if labels is not None else [h.get_label() for h in handles], **kwargs)
    return ax.legend(**kwargs)


def note_outside(ax, text: str, color: str = "k"):
    """A note in the legend column, at the bottom of `ax` (below its legend)."""
    return ax.text(1.02, 0.0, text, transform=ax.transAxes, ha="left", va="bottom", fontsize=SMALL, color=color,
                   wrap=False)


def save(fig: Figure, stem: Path, formats=DEFAULT_FORMATS) -> list[Path]:
    """Write `stem`.png/.pdf/.svg as asked; returns the paths in the order of `formats`."""
    stem = Path(stem)
    stem.parent.mkdir(parents=True, exist_ok=True)
    paths = []
    for fmt in formats:
        path = stem.with_name(f"{stem.name}.{fmt}")
        # Fixed metadata: the same figure gives the same PDF/SVG bytes (no creation date).
        metadata = {"png": None, "pdf": {"CreationDate": None}, "svg": {"Date": None}}[fmt]
        fig.savefig(path, format=fmt, dpi=DPI, metadata=metadata)
        paths.append(path)
    return paths


# --------------------------------------------------------------------------- live events
EVENT_LINE = {"color": "0.35", "lw": 0.7, "ls": (0, (1, 1.5)), "zorder": 1.5}
def mark_events(axes: list, events: list[dict], color: str | None = None) -> int:
    """A dotted vertical line at each timed event on every axes, its words at the top of the
    first; returns how many were marked."""
    marks = timed_events(events)
    if not marks or not axes:
        return 0
    top = axes[0]
    line = {**EVENT_LINE, **({"color": color} if color else {})}
    for t, text in marks:
        for ax in axes:
            ax.axvline(t, **line)
        top.text(t, 1.0, f" {text}", transform=top.get_xaxis_transform(), rotation=90, va="top", ha="right",
                 fontsize=SMALL - 1, color=line["color"], clip_on=False)
    return len(marks)
