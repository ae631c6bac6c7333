"""The one figure style (sandbox/report/style.py) in every command that draws: run plots, compare,
sweep summary, crosscheck.

Read back from what is written: PNG pixel size and its pHYs chunk (300 dpi), the PDF MediaBox and
the SVG size in points (figsize x 72). Checked on the drawn figures: every legend and note lies
outside every axes and inside the figure; every axis label ends in a unit; the estimate figures
hold the plant's true value and the bounds m_max, J_max, and say which axis [1], [2], [3] is; the
sweep's axis labels come from the schema's label table, and its band is left out, with a note,
when the other axes change nothing; crosscheck has mm and degrees on separate axes."""

from __future__ import annotations

import re
import struct
import subprocess
import sys
from pathlib import Path

import msgspec.inspect as mi
import numpy as np
import pytest
from matplotlib.collections import PolyCollection

from sandbox.api import simulate
from sandbox.config.scenario import Scenario
from sandbox.core.conventions import expm_so3
from sandbox.report.crosscheck import Traces, plot_figure, write_plot
from sandbox.run.log import read_log
from sandbox.report import style
from sandbox.report.compare import make_figures, write_figures
from sandbox.report.labels import FIELDS, axis_label
from sandbox.report.plots import make_run_figures
from sandbox.sweep.summary import summary_figure, write_summary
from tests.support.paths import REPO

UNIT = re.compile(r"\([^()]+\)$")  # 'thrust (N)', 'position error (m)', 'seed (-)'
TRUE_MASS = 1.5  # plant's payload; the controllers' model says 1 kg


@pytest.fixture(scope="module")
def compare_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("compare")
    for name in ("baseline", "adaptive_neuro"):
        simulate(REPO / "scenarios" / "hover.yaml", controller=name, duration=0.4, out=out / name,
                 overrides={"payload.mass_kg": TRUE_MASS})
    return out


@pytest.fixture(scope="module")
def logs(compare_dir):
    return {name: read_log(compare_dir / name / "log.npz") for name in ("baseline", "adaptive_neuro")}


def traces() -> dict[str, Traces]:
    t = np.linspace(0.0, 1.0, 101)
    x0 = {"pybullet": np.stack([0.01 * t, 0.02 * t, 1 + 0 * t], 1), "analytic": np.stack([0.01 * t + 1e-4 * t, 0.02 * t,
                                                                                          1 + 0 * t], 1)}
    R0 = {"pybullet": expm_so3(np.outer(0.01 * t, [0, 0, 1])), "analytic": expm_so3(np.outer(0.012 * t, [0, 0, 1]))}
    return {"open_loop": Traces(t, x0, R0), "closed_loop": Traces(t, x0, R0)}


def sweep_rows(spread: bool) -> list[dict]:
    """Mass x seed x controller; with `spread` the seeds change the metric by 10 %."""
    return [{"payload.mass_kg": m, "seed": s, "controller.name": c, "status": "completed",
             "pos_rms_m": 0.01 * m * (2 if c == "baseline" else 1) * (1 + (0.1 * s if spread else 0.0))}
            for m in (1, 3, 5) for s in (0, 1, 2) for c in ("baseline", "adaptive_neuro")]


def all_figures(logs) -> dict:
    ch, meta = logs["baseline"]
    figures = {f"run/{k}": v for k, v in make_run_figures(ch, meta).items()}
    figures.update({f"compare/{k}": v for k, v in make_figures(logs).items()})
    figures["sweep/summary"] = summary_figure(["payload.mass_kg", "seed", "controller.name"], sweep_rows(True))
    figures["crosscheck"] = plot_figure(traces())
    return figures


# ------------------------------------------------------------------------------------- file formats
def png_size_and_dpi(path: Path) -> tuple[int, int, float]:
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    width, height = struct.unpack(">II", data[16:24])
    k = data.index(b"pHYs")
    ppx, ppy, unit = struct.unpack(">IIB", data[k + 4: k + 13])
    assert unit == 1 and ppx == ppy  # pixels per metre
    return width, height, ppx * 0.0254


def check_written(paths: list[Path], size_in) -> None:
    w_in, h_in = size_in
    by_suffix = {p.suffix: p for p in paths}
    assert set(by_suffix) == {".png", ".pdf", ".svg"}
    width, height, dpi = png_size_and_dpi(by_suffix[".png"])
    assert (width, height) == (round(w_in * 300), round(h_in * 300)) and dpi == pytest.approx(300, abs=0.01)
    box = re.search(rb"/MediaBox \[\s*0 0 ([\d.]+) ([\d.]+)\s*\]", by_suffix[".pdf"].read_bytes())
    assert box and (float(box[1]), float(box[2])) == pytest.approx((w_in * 72, h_in * 72), abs=0.01)
    head = by_suffix[".svg"].read_text()[:2000]
    svg = re.search(r'<svg[^>]*width="([\d.]+)pt" height="([\d.]+)pt"', head)
    assert svg and (float(svg[1]), float(svg[2])) == pytest.approx((w_in * 72, h_in * 72), abs=0.01)


def test_plot_cli_writes_every_requested_format_at_300_dpi(compare_dir):
    run = compare_dir / "baseline"
    done = subprocess.run([sys.executable, "-m", "sandbox.cli", "plot", str(run), "--format", "png,pdf,svg"],
                          cwd=REPO, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    sizes = {k: f.get_size_inches() for k, f in make_run_figures(*read_log(run / "log.npz")).items()}
    for name, size in sizes.items():
        check_written([run / f"{name}.{fmt}" for fmt in ("png", "pdf", "svg")], size)


def test_compare_sweep_and_crosscheck_write_every_format_at_300_dpi(compare_dir, logs, tmp_path):
    formats = ("png", "pdf", "svg")
    sizes = {k: f.get_size_inches() for k, f in make_figures(logs).items()}
    paths = write_figures(compare_dir, ["baseline", "adaptive_neuro"], formats)
    for stem, size in sizes.items():
        check_written([p for p in paths if p.stem == stem], size)
    fields, rows = ["payload.mass_kg", "seed", "controller.name"], sweep_rows(True)
    assert write_summary(tmp_path, fields, rows, formats=formats) == tmp_path / "summary.png"
    check_written([tmp_path / f"summary.{f}" for f in formats], summary_figure(fields, rows).get_size_inches())
    check_written(write_plot(traces(), tmp_path / "crosscheck", formats), plot_figure(traces()).get_size_inches())


def test_png_is_the_default_and_a_bad_format_is_one_line_exit_2(compare_dir):
    assert style.parse_formats(None) == ("png",)
    assert style.parse_formats("PDF, svg,pdf") == ("pdf", "svg")
    for command in (["plot", str(compare_dir / "baseline")], ["run", "scenarios/hover.yaml", "--duration", "0.1"]):
        done = subprocess.run([sys.executable, "-m", "sandbox.cli", *command, "--format", "png,jpg"], cwd=REPO,
                              capture_output=True, text=True)
        assert done.returncode == 2 and done.stderr.count("\n") == 1, done.stderr
        assert done.stderr.startswith("error: --format: allowed: png, pdf, svg") and "'png,jpg'" in done.stderr


# ------------------------------------------------------------------------------------ layout, units
def test_legends_and_notes_lie_outside_every_axes_and_inside_the_figure(logs):
    for name, fig in all_figures(logs).items():
        fig.canvas.draw()
        renderer = fig.canvas.get_renderer()
        boxes = [ax.get_window_extent(renderer) for ax in fig.axes]
        outside = [ax.get_legend() for ax in fig.axes if ax.get_legend() is not None]
        outside += [t for ax in fig.axes for t in ax.texts]
        assert any(ax.get_legend() is not None for ax in fig.axes), name
        for artist in outside:
            box = artist.get_window_extent(renderer)
            for axes_box in boxes:
                assert not box.overlaps(axes_box), f"{name}: {artist} over the data"
            assert box.x0 >= 0 and box.y0 >= 0 and box.x1 <= fig.bbox.width + 0.5 and box.y1 <= fig.bbox.height + 0.5, \
                f"{name}: {artist} cut off by the figure's edge"


def test_every_axis_has_its_unit(logs):
    for name, fig in all_figures(logs).items():
        for ax in fig.axes:
            assert UNIT.search(ax.get_ylabel()), f"{name}: y label '{ax.get_ylabel()}' has no unit"
            if ax.get_subplotspec().is_last_row():
                assert UNIT.search(ax.get_xlabel().split("\n")[0]), f"{name}: x label '{ax.get_xlabel()}'"


def test_estimate_figures_show_the_true_value_the_bound_and_which_axis(logs):
    figures = make_figures(logs)
    ch, meta = logs["baseline"]
    ad, payload = meta["scenario"]["controller"]["adaptation"], meta["scenario"]["payload"]
    for stem, est, true, bound, phi_unit in (("mass_phi_x", "m_bar", [TRUE_MASS] * 3, [ad["m_max"]] * 3, "(m/s^2)"),
                                             ("inertia_phi_R", "J_bar", payload["inertia_kgm2"], ad["J_max"],
                                              "(rad/s^2)")):
        axes = figures[stem].axes  # row-major: (x est, x phi), (y est, y phi), (z est, z phi)
        for j, axis in enumerate("xyz"):
            left, right = axes[2 * j], axes[2 * j + 1]
            assert f"[{j + 1}] = {axis}" in left.get_ylabel() and f"[{j + 1}] = {axis}" in right.get_ylabel()
            assert right.get_ylabel().endswith(phi_unit)
            lines = {line.get_label(): line for line in left.get_lines()}
            np.testing.assert_array_equal(lines["true (plant)"].get_ydata(),
                                          ch["payload_mass_true"] if est == "m_bar" else np.full(len(ch["t"]), true[j]))
            assert set(np.asarray(lines["true (plant)"].get_ydata())) == {true[j]}
            (bound_line,) = [line for label, line in lines.items() if label.startswith("bound")]
            assert set(bound_line.get_ydata()) == {bound[j]} and bound_line.get_linestyle() == ":"
            np.testing.assert_array_equal(lines["adaptive-neuro"].get_ydata(), logs["adaptive_neuro"][0][est][:, j])
        notes = " ".join(t.get_text() for ax in axes for t in ax.texts)
        assert "[1] [2] [3]" in notes and "x, y, z" in notes


# ---------------------------------------------------------------------------------------- sweep
def _numeric_scalar_fields(t, path=()) -> set[str]:
    """Dotted paths of the schema's int/float fields (a float-or-list field counts; a vector does not)."""
    if isinstance(t, mi.Metadata):
        return _numeric_scalar_fields(t.type, path)
    if isinstance(t, mi.StructType):
        return set().union(*(_numeric_scalar_fields(f.type, (*path, f.name)) for f in t.fields))
    if isinstance(t, mi.UnionType):
        return set().union(*(_numeric_scalar_fields(m, path) for m in t.types))
    if isinstance(t, (mi.FloatType, mi.IntType)):
        return {".".join(path)}
    return set()


def test_every_numeric_scenario_field_has_a_readable_label_with_a_unit():
    fields = _numeric_scalar_fields(mi.type_info(Scenario)) - {p for p in _numeric_scalar_fields(
        mi.type_info(Scenario)) if p.startswith("disturbances.")}  # disturbances are 3-vectors of terms
    missing = sorted(fields - set(FIELDS))
    assert not missing, f"no label in sandbox/report/labels.py for: {missing}"
    assert "payload.mass_kg" in fields and "controller.adaptation.m_max" in fields  # the walk finds them
    for name in fields:
        description, unit = FIELDS[name]
        assert description and unit and description != name.rsplit(".", 1)[-1], name


def test_sweep_axes_are_labelled_from_the_schema_and_the_band_is_min_max():
    fields = ["payload.mass_kg", "seed", "controller.name"]
    ax = summary_figure(fields, sweep_rows(True)).axes[0]
    assert ax.get_xlabel() == axis_label("payload.mass_kg") == "true payload mass m0 (kg)\npayload.mass_kg"
    assert ax.get_ylabel() == "payload position error, RMS (m)"
    bands = [c for c in ax.collections if isinstance(c, PolyCollection)]
    assert len(bands) == 2
    for band in bands:  # per controller: from the min (seed 0) to the max (seed 2, +20 %)
        ys = band.get_paths()[0].vertices[:, 1]
        assert ys.max() / ys[ys > 0].min() == pytest.approx(1.2 * 5, rel=1e-9)  # 1 kg seed 0 .. 5 kg seed 2
    assert any("band: min-max" in t.get_text() for t in ax.texts)


def test_sweep_band_is_left_out_and_explained_when_the_other_axes_change_nothing():
    fields = ["payload.mass_kg", "seed", "controller.name"]
    ax = summary_figure(fields, sweep_rows(False)).axes[0]
    assert not [c for c in ax.collections if isinstance(c, PolyCollection)]
    assert any("changed nothing" in t.get_text() for t in ax.texts)
    one = [r for r in sweep_rows(False) if r["seed"] == 0]
    ax = summary_figure(fields, one).axes[0]
    assert any("one run per point" in t.get_text() for t in ax.texts)


# ----------------------------------------------------------------------------------- crosscheck
def test_crosscheck_puts_mm_and_degrees_on_separate_axes():
    tr = traces()
    fig = plot_figure(tr)
    pos, att = tr["open_loop"].differences()
    mm = [ax for ax in fig.axes if ax.get_ylabel().endswith("(mm)")]
    deg = [ax for ax in fig.axes if ax.get_ylabel().endswith("(deg)")]
    assert len(mm) == 4 and len(deg) == 2 and not set(mm) & set(deg)
    for ax in deg:
        (line,) = ax.get_lines()
        np.testing.assert_allclose(line.get_ydata(), att)
    diff = [ax for ax in mm if "position" in ax.get_ylabel()]
    assert len(diff) == 2
    for ax in diff:
        (line,) = ax.get_lines()
        np.testing.assert_allclose(line.get_ydata(), pos * 1e3)
