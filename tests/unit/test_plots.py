"""Run figures: the curves drawn are the logged numbers, the compression note appears exactly when a
tension is <= 0, and write_run_plots writes real PNGs of the stated size from a saved run.

The synthetic log has known answers (a 3-4-0 position offset is 5 m; a rotation about z by a known
angle is that angle), so a figure plotting the wrong channel, column or unit fails here."""

import struct

import numpy as np
import pytest

from sandbox.run import metrics
from sandbox.core.conventions import expm_so3
from sandbox.plant.urdf_params import read_quadrotor, resolve_urdf
from sandbox.report.plots import COMPRESSION_NOTE, make_run_figures, write_run_plots
from sandbox.report.style import DPI
from tests.support.paths import SCENARIOS

K, N = 50, 3
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
META = {"scenario": {"name": "synthetic", "quadrotors": {"urdf": "quadrotor.urdf"}}, "controller": "baseline",
        "status": "completed", "reason": ""}


def synthetic_channels(tension_offset: float = 2.0) -> dict[str, np.ndarray]:
    t = np.arange(K) * 0.01
    angle = np.linspace(0.0, 0.5, K)  # rad, the attitude error the figure must show in degrees
    ref = np.stack([np.sin(t), np.cos(t), 1.0 + t], axis=1)
    tension = tension_offset + np.stack([np.sin(t + i) for i in range(N)], axis=1)  # min ~ offset - 1
    thrust = 10.0 + np.stack([np.cos(3 * t + i) for i in range(N)], axis=1)
    return {"t": t, "x0_ref": ref, "x0": ref + np.outer(t, [3.0, 4.0, 0.0]), "R0_ref": np.tile(np.eye(3), (K, 1, 1)),
            "R0": expm_so3(np.outer(angle, [0.0, 0.0, 1.0])), "tension": tension, "thrust": thrust,
            "thrust_cmd": thrust + 0.5}


def labelled(ax, prefix: str) -> list:
    return [line for line in ax.get_lines() if line.get_label().startswith(prefix)]


@pytest.fixture(scope="module")
def figures():
    return make_run_figures(synthetic_channels(), META)


def test_one_figure_per_name_titled_with_run(figures):
    assert set(figures) == {"position", "errors", "tensions", "thrusts"}
    for fig in figures.values():
        title = fig.get_suptitle()
        assert "synthetic" in title and "baseline" in title and "completed" in title
        assert fig.axes[-1].get_xlabel() == "t (s)"


def test_position_lines_are_payload_and_reference():
    ch = synthetic_channels()
    axes = make_run_figures(ch, META)["position"].axes
    assert len(axes) == 3
    for i, ax in enumerate(axes):
        (payload,), (reference,) = labelled(ax, "payload"), labelled(ax, "reference")
        np.testing.assert_array_equal(payload.get_xdata(), ch["t"])
        np.testing.assert_array_equal(payload.get_ydata(), ch["x0"][:, i])
        np.testing.assert_array_equal(reference.get_ydata(), ch["x0_ref"][:, i])
        assert "(m)" in ax.get_ylabel()


def test_error_lines_equal_metrics_and_known_values():
    ch = synthetic_channels()
    ax_pos, ax_att = make_run_figures(ch, META)["errors"].axes
    pos, att = ax_pos.get_lines()[0].get_ydata(), ax_att.get_lines()[0].get_ydata()
    np.testing.assert_allclose(pos, metrics.position_error_m(ch))
    np.testing.assert_allclose(att, metrics.attitude_error_deg(ch))
    np.testing.assert_allclose(pos, 5.0 * ch["t"], atol=1e-12)  # |(3, 4, 0) t|
    np.testing.assert_allclose(att, np.rad2deg(np.linspace(0.0, 0.5, K)), atol=1e-9)  # degrees, not radians
    assert "(m)" in ax_pos.get_ylabel() and "(deg)" in ax_att.get_ylabel()


def test_tension_lines_equal_log_with_dashed_zero_line(figures):
    ch = synthetic_channels()
    (ax,) = figures["tensions"].axes
    cables = labelled(ax, "cable")
    assert len(cables) == N
    for i, line in enumerate(cables):
        np.testing.assert_array_equal(line.get_ydata(), ch["tension"][:, i])
    zero = [line for line in ax.get_lines() if line not in cables]
    assert len(zero) == 1 and zero[0].get_linestyle() == "--" and set(zero[0].get_ydata()) == {0.0}
    assert "(N)" in ax.get_ylabel()


@pytest.mark.parametrize("offset, slack_at, expect_note", [
    (2.0, None, False),  # min tension 1 N: taut everywhere
    (2.0, 0.0, True),  # exactly zero counts: the rod carries no load, a cable would be slack
    (2.0, -0.3, True),  # compression
    (2.0, 1e-9, False),  # tiny but positive is still a cable
])
def test_compression_note_exactly_when_tension_not_positive(offset, slack_at, expect_note):
    ch = synthetic_channels(offset)
    if slack_at is not None:
        ch["tension"][K // 2, 1] = slack_at
    (ax,) = make_run_figures(ch, META)["tensions"].axes
    notes = [text for text in ax.texts if COMPRESSION_NOTE in text.get_text()]
    assert len(notes) == (1 if expect_note else 0)


def test_thrust_lines_and_actuator_limit(figures):
    ch = synthetic_channels()
    (ax,) = figures["thrusts"].axes
    quads = labelled(ax, "quad")
    applied, commanded = ([line for line in quads if line.get_label().endswith(kind)] for kind in ("applied", "commanded"))
    assert len(applied) == len(commanded) == N
    for i in range(N):
        np.testing.assert_array_equal(applied[i].get_ydata(), ch["thrust"][:, i])
        np.testing.assert_array_equal(commanded[i].get_ydata(), ch["thrust_cmd"][:, i])
        assert commanded[i].get_linestyle() == "--" and commanded[i].get_linewidth() < applied[i].get_linewidth()
        assert applied[i].get_linestyle() == "-" and applied[i].get_color() == commanded[i].get_color()
    # The legend says which style is which, once, instead of 2 n look-alike entries.
    texts = [t.get_text() for t in ax.get_legend().get_texts()]
    assert "applied (after limits)" in texts and "commanded (before limits)" in texts
    styles = {t.get_text(): h.get_linestyle() for t, h in zip(ax.get_legend().get_texts(), ax.get_legend().get_lines())}
    assert styles["applied (after limits)"] == "-" and styles["commanded (before limits)"] == "--"
    (limit,) = labelled(ax, "thrust_max")
    assert set(limit.get_ydata()) == {read_quadrotor(resolve_urdf("quadrotor.urdf")).thrust_max}


def test_thrust_limit_left_out_when_meta_has_no_scenario():
    (ax,) = make_run_figures(synthetic_channels(), {})["thrusts"].axes
    assert labelled(ax, "thrust_max") == [] and len(labelled(ax, "quad")) == 2 * N


@pytest.fixture(scope="module")
def hover_run(tmp_path_factory):
    from sandbox.api import simulate

    out = tmp_path_factory.mktemp("hover")
    simulate(SCENARIOS / "hover.yaml", duration=0.5, out=out)
    return out


def test_write_run_plots_writes_four_pngs_of_figure_size(hover_run):
    sizes = {name: fig.get_size_inches() for name, fig in make_run_figures(*_read(hover_run)).items()}
    paths = write_run_plots(hover_run)
    assert [p.name for p in paths] == ["position.png", "errors.png", "tensions.png", "thrusts.png"]
    for path in paths:
        assert path.parent == hover_run
        header = path.read_bytes()[:24]
        assert header[:8] == PNG_SIGNATURE and header[12:16] == b"IHDR"
        width, height = struct.unpack(">II", header[16:24])
        w_in, h_in = sizes[path.stem]
        assert (width, height) == (round(w_in * DPI), round(h_in * DPI))
        assert width >= 2400  # a paper's full text width at 300 dpi, not the 880 px of before


def _read(run_dir):
    from sandbox.run.log import read_log

    return read_log(run_dir / "log.npz")


# --------------------------------------------------------------------------- live events on the figures
EVENTS = [{"step": 0, "t": 0.0, "kind": "speed", "name": "x1", "value": 1.0},  # the starting pace: not marked
          {"step": 10, "t": 0.1, "kind": "payload_mass", "name": "", "value": 7.5},
          {"step": 10, "t": 0.1, "kind": "tunable", "name": "h_x0", "value": 2.0},  # same step: one mark
          {"step": 20, "t": 0.2, "kind": "disturbance", "name": "payload_force", "value": 2.0},
          {"step": 30, "t": 0.3, "kind": "pause", "name": "", "value": 1.0},
          {"step": 30, "t": 0.3, "kind": "pause", "name": "", "value": 0.0}]


def event_lines(ax) -> list[float]:
    """x of the vertical event marks (a line at one x across the whole height, axes coordinates)."""
    return [line.get_xdata()[0] for line in ax.get_lines()
            if line.get_linestyle() != "-" and list(line.get_ydata()) == [0, 1] and len(set(line.get_xdata())) == 1]


def test_every_figure_marks_each_live_event_on_every_axes_with_its_words():
    figures = make_run_figures(synthetic_channels(), {**META, "events": EVENTS})
    for name, fig in figures.items():
        for ax in fig.axes:
            assert event_lines(ax) == [0.1, 0.2, 0.3], name
        words = [t.get_text().strip() for t in fig.axes[0].texts]
        assert words == ["m0 7.5 kg, h_x0 2", "payload force x2", "pause, resume"], (name, words)


def test_a_run_without_live_events_has_no_marks():
    figures = make_run_figures(synthetic_channels(), {**META, "events": EVENTS[:1]})
    assert all(event_lines(ax) == [] and not ax.texts for fig in figures.values() for ax in fig.axes)
