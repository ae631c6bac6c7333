"""`sandbox compare`: several controllers on one scenario, a table and the paper-style figures.

Each controller's run lands in DIR/<controller>/ exactly as `sandbox run` writes it (log.npz,
metrics.json with the final estimates). DIR/report.md has the table, and the figures follow the
paper: tracking of position and attitude by every controller (Fig. 4), m0_bar and phi_bar_x over
time (Fig. 3a), J0_bar and phi_bar_R over time (Fig. 3b), one row per axis x, y, z (the paper's
[1], [2], [3]), with the plant's true value and the estimate's bound; style in report/style.py.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from sandbox.api import make_runner
from sandbox.config.load import load_scenario
from sandbox.core.conventions import rpy_from_matrix
from sandbox.run.log import read_log
from sandbox.report import style
from sandbox.report.labels import controller_label, scenario_label, timed_events

COLORS = style.CONTROLLER_COLORS


def run_comparison(scenario, controllers: list[str], out: Path, overrides: dict | None = None,
                   progress_factory=None, formats=style.DEFAULT_FORMATS) -> dict[str, dict]:
    out = Path(out)
    # Every controller's scenario is validated before the first run: a bad name or value must not
    # cost a full run of the controllers before it.
    scenarios = {name: load_scenario(scenario, {**(overrides or {}), "controller.name": name}) for name in controllers}
    summaries = {}
    for name in controllers:
        runner = make_runner(scenarios[name])
        bar, update = progress_factory(runner.total_steps, name) if progress_factory else (None, None)
        try:
            runner.run(progress=update)
        finally:
            if bar is not None:
                bar.close()
            runner.close()
        runner.save(out / name)
        summaries[name] = json.loads((out / name / "metrics.json").read_text())
    write_report(out, summaries)
    write_figures(out, controllers, formats)
    return summaries


def _fmt(value, digits=4) -> str:
    if value is None:
        return "–"
    if isinstance(value, list):
        return "(" + ", ".join(_fmt(v, 3) for v in value) + ")"
    return f"{value:.{digits}g}" if isinstance(value, float) else str(value)


def ratio_text(candidate: dict, reference: dict, key: str) -> str:
    """candidate / reference for one metric; a diverged reference counts as met (the candidate did not do worse)."""
    if reference["status"] != "completed":
        return "baseline diverged (met)"
    if candidate["status"] != "completed":
        return "diverged"
    return f"{candidate[key] / reference[key]:.3f}" if reference[key] else "–"


def write_report(out: Path, summaries: dict[str, dict]) -> Path:
    names = list(summaries)
    rows = [("status", "status"), ("t_end (s)", "t_end"), ("pos RMS (m)", "pos_rms_m"), ("pos max (m)", "pos_max_m"),
            ("att RMS (deg)", "att_rms_deg"), ("att max (deg)", "att_max_deg"), ("tension min (N)", "tension_min_N"),
            ("tension max (N)", "tension_max_N"), ("thrust peak (N)", "thrust_max_N"),
            ("m_bar max (kg)", "m_bar_max_kg"), ("J_bar max (kg m^2)", "J_bar_max_kgm2")]
    first = summaries[names[0]]
    lines = [f"# Comparison: {first['scenario']}", "", "| | " + " | ".join(names) + " |",
             "|---|" + "---|" * len(names)]
    for label, key in rows:
        lines.append(f"| {label} | " + " | ".join(_fmt(summaries[n].get(key)) for n in names) + " |")
    for label, key in (("final m_bar (kg)", "m_bar"), ("final J_bar (kg m^2)", "J_bar")):
        lines.append(f"| {label} | " + " | ".join(_fmt(summaries[n]["final_estimates"].get(key)) for n in names) + " |")
    if len(names) > 1:
        lines += ["", f"Ratios to `{names[0]}` (RMS; a diverged `{names[0]}` counts as a ratio met):", "",
                  "| | pos RMS ratio | att RMS ratio |", "|---|---|---|"]
        for n in names[1:]:
            lines.append(f"| {n} | {ratio_text(summaries[n], first, 'pos_rms_m')} | "
                         f"{ratio_text(summaries[n], first, 'att_rms_deg')} |")
    reasons = [f"- `{n}`: {summaries[n]['reason']}" for n in names if summaries[n].get("reason")]
    if reasons:
        lines += ["", "Divergences:", *reasons]
    lines += ["", "Figures: `tracking.png` (Fig. 4 style), `mass_phi_x.png` (Fig. 3a), `inertia_phi_R.png` (Fig. 3b)."]
    path = out / "report.md"
    path.write_text("\n".join(lines) + "\n")
    return path


def write_figures(out: Path, controllers: list[str], formats=style.DEFAULT_FORMATS) -> list[Path]:
    logs = {name: read_log(out / name / "log.npz") for name in controllers}
    paths = []
    for stem, fig in make_figures(logs).items():
        paths += style.save(fig, out / stem, formats)
    return paths


def make_figures(logs: dict[str, tuple[dict, dict]]) -> dict[str, Figure]:
    """{file stem: figure} from {controller: (channels, meta)} of runs on one scenario."""
    scenario = next(iter(logs.values()))[1]["scenario"]
    figures = {"tracking": tracking_figure(logs, scenario_label(scenario["name"]))}
    ad = scenario["controller"]["adaptation"]
    payload = scenario["payload"]
    for stem, est, phi, unit, phi_unit, title, true, bound in (
            ("mass_phi_x", "m_bar", "phi_x", "kg", "m/s^2", "m0_bar and phi_bar_x (Fig. 3a)", None,
             [ad["m_max"]] * 3),
            ("inertia_phi_R", "J_bar", "phi_R", "kg m^2", "rad/s^2", "J0_bar and phi_bar_R (Fig. 3b)",
             list(payload["inertia_kgm2"]), list(ad["J_max"]))):
        with_estimates = {name: log for name, log in logs.items() if est in log[0] and phi in log[0]}
        if with_estimates:  # a controller of your own may log neither
            figures[stem] = estimate_figure(with_estimates, f"{scenario_label(scenario['name'])}: {title}", est, phi, unit, phi_unit,
                                            true, bound)
    # The runs' live events (a side-by-side web save applies each to both runs): once if they are
    # the same for every run, else each run's in its colour.
    marks = {name: timed_events(meta.get("events", [])) for name, (_, meta) in logs.items()}
    same = len({repr(m) for m in marks.values()}) == 1
    marked = list(logs.items())[:1] if same else list(logs.items())
    for fig in figures.values():
        for name, (_, meta) in marked:
            style.mark_events(fig.axes, meta.get("events", []), color=None if same else COLORS.get(name))
    return figures


def tracking_figure(logs, scenario: str) -> Figure:
    fig, grid = style.figure(9.0, 6, 1.35, f"{scenario}: payload tracking", hspace_in=0.18)
    axes = [row[0] for row in grid]
    for name, (ch, _) in logs.items():
        rpy = np.rad2deg(rpy_from_matrix(ch["R0"]))
        for j, axis in enumerate(style.AXIS_NAMES):
            axes[j].plot(ch["t"], ch["x0"][:, j], color=COLORS.get(name), label=controller_label(name), lw=style.APPLIED["lw"])
            axes[3 + j].plot(ch["t"], rpy[:, j], color=COLORS.get(name), label=controller_label(name), lw=style.APPLIED["lw"])
    ch = next(iter(logs.values()))[0]
    rpy_ref = np.rad2deg(rpy_from_matrix(ch["R0_ref"]))
    for j, axis in enumerate(style.AXIS_NAMES):
        axes[j].plot(ch["t"], ch["x0_ref"][:, j], label="reference", **style.REFERENCE)
        axes[3 + j].plot(ch["t"], rpy_ref[:, j], label="reference", **style.REFERENCE)
        style.label(axes[j], f"{axis}0 (m)")
        style.label(axes[3 + j], f"{('roll', 'pitch', 'yaw')[j]} (deg)")
    style.label(axes[-1], xlabel="t (s)")
    style.legend_outside(axes[0])
    return fig


def estimate_figure(logs, title: str, est: str, phi: str, unit: str, phi_unit: str, true, bound) -> Figure:
    """Left column: the estimate of axis x, y, z (the paper's [1], [2], [3]) of every controller,
    the true value (the plant's, black) and the bound (dotted); right column: the network output.
    `true` None means the logged true payload mass (the web app can change it during a run)."""
    fig, grid = style.figure(11.0, 3, 1.7, title, cols=2, wspace_in=0.95)
    for name, (ch, _) in logs.items():
        for j in range(3):
            grid[j][0].plot(ch["t"], ch[est][:, j], color=COLORS.get(name), label=controller_label(name), lw=style.APPLIED["lw"])
            grid[j][1].plot(ch["t"], ch[phi][:, j], color=COLORS.get(name), label=controller_label(name), lw=style.APPLIED["lw"])
    ch = next(iter(logs.values()))[0]
    symbol = {"m_bar": "m0_bar", "J_bar": "J0_bar"}[est]
    for j, axis in enumerate(style.AXIS_NAMES):
        left, right = grid[j]
        truth = ch["payload_mass_true"] if true is None else np.full(len(ch["t"]), true[j])
        left.plot(ch["t"], truth, label="true (plant)", **style.TRUE)
        left.axhline(bound[j], label=f"bound {'m_max' if est == 'm_bar' else 'J_max'}", **style.BOUND)
        style.label(left, f"{symbol} [{j + 1}] = {axis} ({unit})")
        style.label(right, f"phi_bar_{phi[-1]} [{j + 1}] = {axis} ({phi_unit})")
    for ax in grid[-1]:
        style.label(ax, xlabel="t (s)")
    style.note_outside(grid[-1][1], "[1] [2] [3]: the estimate\nand network of axis\nx, y, z (the paper's index)")
    # The left column's own legend entries (true, bound) join the right column's legend.
    handles, labels = grid[0][1].get_legend_handles_labels()
    extra = [(h, lab) for h, lab in zip(*grid[0][0].get_legend_handles_labels()) if lab not in labels]
    style.legend_outside(grid[0][1], handles + [h for h, _ in extra], labels + [lab for _, lab in extra])
    return fig
