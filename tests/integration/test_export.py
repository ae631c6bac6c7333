"""`sandbox export --csv`, `sandbox render` and `sandbox export --html` on one short run whose payload
moves (hover scenario with a 0.45 m minimum-jerk move in 1.5 s), read back with other tools than
the ones that wrote them: the csv module, PyAV's decoder, Pillow, and headless Chromium.

The CSV must hold the NPZ's numbers (to 1e-12, in fact bit for bit); the videos must have
ceil(span / speed * fps) frames of the requested size, with the payload at the centre of every
frame (the camera follows it); the HTML page must play the run from a file:// URL and show the
payload where the log puts it at two times."""

from __future__ import annotations

import csv
import math
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from sandbox.api import simulate
from sandbox.run.log import read_log
from sandbox.report.export import read_csv, write_csv
from sandbox.report.render import RenderSpec, frame_count, render
from tests.support.paths import REPO

MOVE = {"trajectory": {"type": "min_jerk", "start_m": [0, 0, 1], "goal_m": [0.4, 0.2, 1.1], "duration_s": 1.5}}
DURATION = 1.5
VIEWPORT = {"width": 800, "height": 520}  # software WebGL: fewer pixels, faster frames


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("moving")
    result, _ = simulate(REPO / "scenarios" / "hover.yaml", duration=DURATION, out=out, overrides=MOVE)
    assert result.status.value == "completed"
    return out


def payload_pixels(rgb: np.ndarray) -> np.ndarray:
    """Mask of the payload's orange (200, 150, 60) under any shading: red > green > blue, far from
    grey, and inside a filled area. The grid, the quadrotors' dark bodies, the blue reference and
    the red rotors fail the colour test; the cables (tan when half loaded) pass it but are lines a
    few pixels wide, which two erosions by one pixel remove, while the box keeps its inside."""
    r, g, b = (rgb[..., i].astype(int) for i in range(3))
    mask = (r - b > 35) & (g - b > 10) & (r > g) & (r - g < 80)
    for _ in range(2):
        inner = mask[1:-1, 1:-1] & mask[:-2, 1:-1] & mask[2:, 1:-1] & mask[1:-1, :-2] & mask[1:-1, 2:]
        mask = np.zeros_like(mask)
        mask[1:-1, 1:-1] = inner
    return mask


# ---------------------------------------------------------------------------------------------- CSV
def test_csv_holds_the_npz_numbers(run_dir):
    path = write_csv(run_dir)
    channels, _ = read_log(run_dir / "log.npz")
    with path.open(newline="") as f:  # the plain csv module, not our reader
        rows = list(csv.reader(f))
    header, body = rows[0], np.array([[float(v) for v in row] for row in rows[1:]])
    assert header[0] == "t" and len(body) == len(channels["t"]) == round(DURATION * 500)
    column = {name: body[:, j] for j, name in enumerate(header)}
    # Named columns against the arrays they come from (index order as numpy's).
    np.testing.assert_array_equal(column["R0[1][2]"], channels["R0"][:, 1, 2])
    np.testing.assert_array_equal(column["tension[2]"], channels["tension"][:, 2])
    np.testing.assert_array_equal(column["R[1][2][0]"], channels["R"][:, 1, 2, 0])
    expected = sum(int(np.prod(a.shape[1:])) for a in channels.values())
    assert len(header) == len(set(header)) == expected  # every scalar once
    for name, array in channels.items():
        flat = array.reshape(len(array), -1)
        cols = [h for h in header if h == name or h.startswith(name + "[")]
        got = np.stack([column[h] for h in cols], axis=1)
        np.testing.assert_allclose(got, flat, rtol=0.0, atol=1e-12, err_msg=name)
    assert np.abs(channels["x0"]).max() > 0.1  # the numbers compared are not all zeros


def test_read_csv_rebuilds_every_channel_with_its_shape(run_dir, tmp_path):
    channels, _ = read_log(run_dir / "log.npz")
    back = read_csv(write_csv(run_dir, tmp_path / "sub" / "run.csv"))
    assert set(back) == set(channels)
    for name, array in channels.items():
        assert back[name].shape == array.shape, name
        assert np.array_equal(back[name], array, equal_nan=True), name


def test_export_cli_writes_the_csv_and_refuses_a_folder_without_log(run_dir, tmp_path):
    out = tmp_path / "x.csv"
    done = subprocess.run([sys.executable, "-m", "sandbox.cli", "export", str(run_dir), "--csv", "--out", str(out)],
                          cwd=REPO, capture_output=True, text=True)
    assert done.returncode == 0 and out.is_file(), done.stderr
    bad = subprocess.run([sys.executable, "-m", "sandbox.cli", "export", str(tmp_path), "--csv"], cwd=REPO,
                         capture_output=True, text=True)
    assert bad.returncode == 2 and bad.stderr.startswith("error: run_dir: no log.npz") and bad.stderr.count("\n") == 1


# -------------------------------------------------------------------------------------------- render
def test_frame_count_is_ceil_of_span_over_speed_times_fps():
    assert frame_count(1.5, 10, 1.0) == 15  # 1.5 * 10 is 15.000000000000002 in floats
    assert frame_count(10.0, 30, 1.0) == 300
    assert frame_count(1.2, 8, 0.5) == 20  # ceil(19.2)
    assert frame_count(1.5, 30, 4.0) == 12  # ceil(11.25): the last frame at 1.4667 s < 1.5 s


def test_render_mp4_has_the_frame_count_size_and_rate_and_follows_the_payload(run_dir, tmp_path):
    import av

    out = tmp_path / "run.mp4"
    done = render(run_dir, out, RenderSpec(fps=10, width=320, height=240))
    with av.open(str(out)) as container:
        stream = container.streams.video[0]
        rate = stream.average_rate
        frames = [f.to_ndarray(format="rgb24") for f in container.decode(stream)]
    assert done["frames"] == len(frames) == 15
    assert rate == 10 and all(f.shape == (240, 320, 3) for f in frames)
    channels, _ = read_log(run_dir / "log.npz")
    moved = np.linalg.norm(channels["x0"][-1] - channels["x0"][0])
    assert moved > 0.4  # a fixed camera would put the payload ~10 % of the frame off centre
    for f in (frames[0], frames[-1]):
        ys, xs = np.nonzero(payload_pixels(f))
        assert len(xs) > 300
        assert abs(xs.mean() / 320 - 0.5) < 0.05 and abs(ys.mean() / 240 - 0.5) < 0.06


def test_render_gif_with_span_and_speed(run_dir, tmp_path):
    from PIL import Image

    out = tmp_path / "run.gif"
    done = render(run_dir, out, RenderSpec(fps=8, width=200, height=150, t_start=0.2, t_end=1.4, speed=0.5))
    with Image.open(out) as gif:
        assert gif.size == (200, 150)
        assert gif.n_frames == done["frames"] == math.ceil(1.2 / 0.5 * 8)  # 20
        assert abs(gif.info["duration"] - 1000 / 8) <= 5  # ms per frame: 1 / 8 fps, in GIF's 10 ms unit


@pytest.mark.parametrize("args, field", [
    (["--out", "run.avi"], "--out"),
    (["--size", "321x240"], "--size"),  # odd width: H.264 yuv420p needs even sizes
    (["--size", "big"], "--size"),
    (["--fps", "0"], "--fps"),
    (["--speed", "-1"], "--speed"),
    (["--start", "1.0", "--end", "0.5"], "--end"),
    (["--end", "9"], "--end"),
])
def test_render_refuses_bad_options_with_one_line(run_dir, tmp_path, args, field):
    if "--out" not in args:
        args = args + ["--out", str(tmp_path / "x.mp4")]
    done = subprocess.run([sys.executable, "-m", "sandbox.cli", "render", str(run_dir), *args], cwd=REPO,
                          capture_output=True, text=True)
    assert done.returncode == 2
    assert done.stderr.startswith(f"error: {field}: ") and done.stderr.count("\n") == 1, done.stderr
    assert not (tmp_path / "x.mp4").exists()


# ---------------------------------------------------------------------------------------------- HTML
def _require_browser():
    from web import browser

    missing = browser.missing()
    if missing:
        msg = "browser test needs " + " and ".join(missing)
        if os.environ.get("CI", "").lower() in ("true", "1", "yes"):
            pytest.fail(msg + " -- in CI this is a failure, not a skip (make test installs both)")
        pytest.skip(msg)


def _payload_centroid_at(page, t: float, shot: Path) -> tuple[float, float, int]:
    """Seek the player to t (this pauses it), let the scene settle, and find the payload's pixels."""
    from PIL import Image

    page.locator("input").first.fill(f"{t}")
    time.sleep(2.0)  # nodes fade in after a seek; a software-rendered page draws about 1-5 frames/s
    page.screenshot(path=str(shot), timeout=120000)  # waits for a drawn frame: slow on 2 busy cores
    rgb = np.asarray(Image.open(shot).convert("RGB"))[:-60]  # without the player's bar
    ys, xs = np.nonzero(payload_pixels(rgb))
    return float(xs.mean()) if len(xs) else math.nan, float(ys.mean()) if len(xs) else math.nan, len(xs)


def test_html_export_opens_from_a_file_url_and_shows_the_run(run_dir, tmp_path):
    _require_browser()
    from web.browser import headless_chromium
    from web.export import write_html

    page_file = write_html(run_dir, tmp_path / "replay.html", fps=20)
    assert page_file.stat().st_size < 3_000_000
    with headless_chromium(tmp_path / "profile", viewport=VIEWPORT) as ctx:
        page = ctx.new_page()
        console: list[str] = []
        page.on("console", lambda m: console.append(m.text))
        page.goto(page_file.as_uri())
        slider = page.locator("[role=slider]").first  # (hidden from get_by_role: its thumb is display: none)
        slider.wait_for(state="attached", timeout=60000)  # the time bar: the recording is decoded
        # The timeline is the run: ceil(1.5 s * 20 fps) = 30 frames of 1/20 s.
        assert float(slider.get_attribute("aria-valuemax")) == pytest.approx(DURATION, abs=1e-6)
        assert any("Embedded data loaded" in line for line in console), console
        page.keyboard.press("Space")  # pause: a playing page redraws without pause, starving the screenshots
        x_a, y_a, n_a = _payload_centroid_at(page, 0.05, tmp_path / "early.png")
        x_b, y_b, n_b = _payload_centroid_at(page, 1.45, tmp_path / "late.png")
    assert n_a > 2000 and n_b > 2000, (n_a, n_b)  # the payload box is drawn at both times (~4000-6000 px)
    # The camera looks from (+1.8, -2.8, +1.5) m of the run's mean position: the payload's +x, +y move
    # takes it right on the screen; a scene that does not follow the timeline stays put.
    assert x_b - x_a > 20, (x_a, x_b)


def test_replays_and_videos_draw_the_arm_length_of_the_run_s_quadrotor_urdf(tmp_path):
    """A saved run is drawn with its own quadrotor: the rotors at the URDF's arm length from the
    centre (0.25 m from a modified URDF), not a constant of the drawing code."""
    from sandbox.config.load import load_scenario
    from sandbox.plant.urdf_params import resolve_urdf
    from sandbox.report import geometry as geo

    shipped = resolve_urdf("quadrotor.urdf").read_text()
    assert 'arm_length_m="0.169"' in shipped
    long_arms = tmp_path / "long_arms.urdf"
    long_arms.write_text(shipped.replace('arm_length_m="0.169"', 'arm_length_m="0.25"'))
    for urdf, arm in (("quadrotor.urdf", 0.169), (str(long_arms), 0.25)):
        scenario = load_scenario({"quadrotors": {"urdf": urdf}})
        rotors = geo.rotor_offsets(geo.quad_arm_length(scenario))
        np.testing.assert_allclose(np.linalg.norm(rotors[:, :2], axis=1), arm, rtol=1e-12)
