"""DIR/summary.png: pos_rms against the first numeric axis, one line per controller, spread over the rest."""

from __future__ import annotations

from collections import defaultdict
from pathlib import Path


def _number(value):
    if isinstance(value, bool):
        return None
    try:
        return float(value)
    except (TypeError, ValueError):
        return None


def write_summary(out: Path, fields: list[str], rows: list[dict], metric: str = "pos_rms_m") -> Path | None:
    numeric = [f for f in fields if f not in ("seed", "controller.name")
               and all(_number(r.get(f)) is not None for r in rows)]
    x_field = numeric[0] if numeric else ("seed" if "seed" in fields else None)
    done = [r for r in rows if r.get("status") == "completed" and _number(r.get(metric)) is not None]
    if x_field is None or not done:
        return None
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    groups: dict[str, dict[float, list[float]]] = defaultdict(lambda: defaultdict(list))
    for r in done:
        groups[str(r.get("controller.name", "scenario controller"))][_number(r[x_field])].append(_number(r[metric]))
    fig = Figure(figsize=(6.4, 4.2), constrained_layout=True)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    for name, by_x in sorted(groups.items()):
        xs = sorted(by_x)
        mean = [sum(by_x[x]) / len(by_x[x]) for x in xs]
        line, = ax.plot(xs, mean, marker="o", label=name)
        ax.fill_between(xs, [min(by_x[x]) for x in xs], [max(by_x[x]) for x in xs], color=line.get_color(), alpha=0.2)
    ax.set_xlabel(x_field)
    ax.set_ylabel(f"{metric} (mean, min-max band over the other axes)")
    ax.set_title(f"{len(done)} completed of {len(rows)} runs")
    ax.grid(True, alpha=0.3)
    ax.legend()
    path = Path(out) / "summary.png"
    fig.savefig(path, dpi=110)
    return path
