"""End to end: `sandbox serve` in a subprocess, the page in headless Chromium (Playwright). Skips
locally without /usr/bin/chromium or playwright; fails in CI.

1. The payload-mass slider moved with the keyboard, and the change seen both on the page (status
   line) and in the server's own output. The bound is in simulated time, so a loaded machine
   cannot break it: the simulation thread applies every queued command at the start of its next
   frame, before it steps, and a frame at x1 steps at most what MAX_DEBT_WALL_S of wall time owes
   (web/pacer.py: a larger debt is dropped, not caught up), so the runs make at most that many
   control steps (126 at 500 Hz) between the GUI callback queueing the change and the plant's mass
   changing. The wall time of that wait is printed (`sandbox bench --web` measures it), not
   asserted. The page's own part (key event to websocket message) is not bounded: under a load of 9
   on two cores the software-rendered page can take 3.5 s to send it, so that part only has to
   arrive within 10 s.
   The run waits for the page: opened LATE_S after the URL, the first view's simulated time is at
   most the wall time since the page was opened.
2. Refused input (out of range, not a number) gives its message beside the box and leaves the plant
   alone (the server's own lines say so); a value typed into a number box reaches the plant within
   the slider's bound in control steps; the scene reaches the page no faster than it draws; the
   page shows its own frame rate; a divergence is explained in words and Pause is off; the notices
   of a diverged run go at Reset.
3. `serve --replay`: the time scrubber moves the scene to the log's rows (the positions the page
   received, against the log at two times).
4. `serve --atlas`: a click on a cell opens that scenario live.
"""

import math
import os
import queue
import re
import shutil
import signal
import subprocess
import sys
import threading
import time
from contextlib import contextmanager

import pytest

from sandbox.cli import DEFAULT_WEB_SCENARIO
from sandbox.config.load import load_scenario
from tests.support.paths import REPO
from web import browser
from web.acks import WAIT_S
from web.pacer import MAX_DEBT_WALL_S, STEP_ROUNDING

# The module docstring says why: one frame of steps at x1 at most, whatever the load. `sandbox serve`
# with no scenario serves the default one, at its control rate.
CONTROL_HZ = load_scenario(DEFAULT_WEB_SCENARIO).rates.control_hz
QUEUED_TO_PLANT_MAX_STEPS = math.floor(MAX_DEBT_WALL_S * CONTROL_HZ + STEP_ROUNDING) + 1
SCREENSHOT_AT_S = 4.0  # simulated seconds flown before the picture
# A software-rendered page on two loaded cores takes up to ~30 s for its first input, and longer
# while the other test worker runs an atlas (a fresh clone's suite: the pause took over 30 s).
# Waits on the page use this; the latency bound asserted is the server's (QUEUED_TO_PLANT_MAX_STEPS).
SLOW_PAGE_MS = 120000
SIM_TIME_JS = r"/t = (\d+\.\d+) s/"  # the status line's simulated time
APPLIED = re.compile(r"event at t = [\d.]+ s: m0 10 kg \(queued -> applied (?P<ms>[\d.]+) ms, "
                     r"(?P<steps>\d+) control steps\)")
LATE_S = 5.0  # the page opens this long after the URL appears: the run must wait for it
# A software-rendered page costs about its pixels: the tests' pages are smaller than a screen, except
# the one whose screenshot may refresh the README's picture.
TEST_VIEWPORT = {"width": 960, "height": 600}


def _require_browser():
    missing = browser.missing()
    if missing:
        msg = "browser test needs " + " and ".join(missing)
        if os.environ.get("CI", "").lower() in ("true", "1", "yes"):
            pytest.fail(msg + " -- in CI this is a failure, not a skip (make test installs both)")
        pytest.skip(msg)


@contextmanager
def serving(*args):
    """`sandbox serve --port 0 ARGS` in a subprocess: yields (url, lines, output) and stops it after."""
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    proc = subprocess.Popen([sys.executable, "-m", "sandbox.cli", "serve", "--port", "0", *args], cwd=REPO, env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    lines: queue.Queue = queue.Queue()
    # Each line with its arrival time, so the test can time the server's report of an applied change.
    threading.Thread(target=lambda: [lines.put((time.monotonic(), line)) for line in proc.stdout], daemon=True).start()
    url, output = None, []
    deadline = time.monotonic() + 30
    while url is None and time.monotonic() < deadline and proc.poll() is None:
        try:
            _, line = lines.get(timeout=0.5)
        except queue.Empty:
            continue
        output.append(line)
        m = re.search(r"sandbox serve: (http://127\.0\.0\.1:\d+)", line)
        url = m.group(1) if m else None
    if url is None:
        proc.kill()
        pytest.fail("sandbox serve printed no URL:\n" + "".join(output))
    try:
        yield url, lines, output
    finally:
        proc.send_signal(signal.SIGTERM)
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()


@pytest.fixture
def server():
    with serving() as s:
        yield s


def test_mass_slider_in_a_real_browser_reaches_the_server(server, tmp_path):
    _require_browser()
    from playwright.sync_api import sync_playwright

    url, lines, output = server
    with sync_playwright() as pw:
        ctx = browser.launch(pw, tmp_path / "chromium-profile")
        try:
            page = ctx.new_page()
            time.sleep(LATE_S)  # a user who opens the URL late
            opened = time.monotonic()
            page.goto(url)
            page.wait_for_function("() => !document.body.innerText.includes('Connecting')"
                                   " && document.body.innerText.includes('plant payload mass: 5.00 kg')",
                                   timeout=SLOW_PAGE_MS, polling=200)
            # The run started when the page connected, not when the server did: at x1 simulated time
            # never runs ahead of wall time (a debt is dropped, web/pacer.py), so the first view's t
            # is at most the wall time since the page was opened; a run started with the server
            # would be LATE_S further on. Load only slows the run down.
            first_t = float(re.search(r"t = (\d+\.\d+) s", page.inner_text("body")).group(1))
            assert first_t <= time.monotonic() - opened + 0.5, (first_t, time.monotonic() - opened)
            assert "Diverged" not in page.inner_text("body")
            # A few seconds of flight, so the picture shows the flown path (before the 10 kg payload).
            page.wait_for_function(f"() => {{ const m = document.body.innerText.match({SIM_TIME_JS});"
                                   f" return m && parseFloat(m[1]) >= {SCREENSHOT_AT_S}; }}", timeout=60000, polling=200)
            notice = page.locator("[class*=Notification]").filter(has_text="Software WebGL").locator("button")
            if notice.count():  # the software-rendering notice would hide part of the picture
                try:
                    notice.first.click(timeout=1000)
                    notice.first.wait_for(state="detached", timeout=5000)
                except Exception:
                    pass
            # Paused for the picture: a page rendering in software under load can draw the cable lines
            # of a later update than the bodies. The status line comes after the last scene update
            # on the websocket, so once it says "paused" the page holds the final scene.
            page.get_by_role("button", name="Pause").click()
            page.wait_for_function("() => document.body.innerText.includes('| paused')", timeout=SLOW_PAGE_MS,
                                   polling=200)
            page.evaluate("() => new Promise(r => requestAnimationFrame(() => requestAnimationFrame(r)))")  # drawn
            shot = tmp_path / "screenshot.png"
            page.screenshot(path=str(shot), timeout=120000)  # a software-rendered page under load is slow
            page.get_by_role("button", name="Resume").click()
            page.wait_for_function("() => document.body.innerText.includes('| running')", timeout=SLOW_PAGE_MS,
                                   polling=200)
            slider = page.get_by_role("slider").first  # the first slider of the panel: payload mass
            assert slider.get_attribute("aria-valuenow") == "5"
            slider.focus()
            t0 = time.monotonic()
            slider.press("End")  # to the slider's maximum, 10 kg for this scenario
            # The server's own report (a line per applied plant-mass change), independent of the page.
            arrived, report = _server_report(lines, output, APPLIED, t0 + 10)
            assert report, "no report of the plant's mass change:\n" + "".join(output)
            applied_ms, applied_steps = float(report.group("ms")), int(report.group("steps"))
            assert applied_steps <= QUEUED_TO_PLANT_MAX_STEPS, f"queued -> plant {applied_steps} control steps"
            page.wait_for_function("() => document.body.innerText.includes('plant payload mass: 10.00 kg')",
                                   timeout=10000, polling=200)
            print(f"queued -> plant {applied_ms:.1f} ms ({applied_steps} control steps); keypress -> server report {(arrived - t0) * 1e3:.0f} ms; "
                  f"keypress -> page readout {(time.monotonic() - t0) * 1e3:.0f} ms")
        finally:
            ctx.close()
    assert shot.stat().st_size > 10_000
    # The README's picture is refreshed on request only: a test run must not edit the checkout.
    if os.environ.get("SANDBOX_UPDATE_SCREENSHOT") == "1":
        shutil.copyfile(shot, REPO / "docs" / "screenshot.png")


# ------------------------------------------------------------------------------------------------
# What the page receives: every decoded websocket batch passes from Viser's Web Worker to the page;
# wrapping `Worker` (as web/bench.py does) keeps the last position each scene node was sent
# (window.__positions) and counts the batches that move or reshape a scene node against the frames
# the page draws (window.__scene).
PAGE_HOOK = r"""
(() => {
  const P = window.__positions = {};
  const S = window.__scene = {batches: 0, frames: 0};
  const SCENE = new Set(['SetPositionMessage', 'SetOrientationMessage', 'SceneNodeUpdateMessage']);
  const W = window.Worker;
  function Hooked(...args) {
    const w = new W(...args);
    w.addEventListener('message', (ev) => {
      const d = ev.data;
      if (!d || !Array.isArray(d.messages)) return;
      if (d.messages.some((m) => m && SCENE.has(m.type))) S.batches++;
      for (const m of d.messages) if (m && m.type === 'SetPositionMessage') P[m.name] = m.position;
    });
    return w;
  }
  Hooked.prototype = W.prototype;
  window.Worker = Hooked;
  const tick = () => { S.frames++; requestAnimationFrame(tick); };
  requestAnimationFrame(tick);
})();
"""
PACED_WINDOW_S = 3.0
# Each scene goes when the page has acknowledged the last (web/acks.py); the scene is broadcast and
# the acknowledgement travels on the page's own channel, so one more may be under way: at most two
# per drawn frame, two at the window's edges, and one per WAIT_S the page takes to draw a frame (a
# frame that slow lets one scene go unacknowledged). Unpaced, the server's 30-60 updates/s would
# reach a software-rendered page drawing 5-15 frames/s.
MAX_SCENES_PER_FRAME, EDGE_SCENES = 2, 2
UNACKNOWLEDGED_SCENES = math.ceil(PACED_WINDOW_S / WAIT_S)


def _drain(lines: queue.Queue, output: list) -> None:
    """The server's lines so far, into `output`."""
    while True:
        try:
            output.append(lines.get_nowait()[1])
        except queue.Empty:
            return


def _server_report(lines: queue.Queue, output: list, pattern: re.Pattern, deadline: float):
    """(arrival time, match) of the server's first line matching `pattern` before `deadline`, or (None, None)."""
    while time.monotonic() < deadline:
        try:
            arrived, line = lines.get(timeout=0.2)
        except queue.Empty:
            continue
        output.append(line)
        m = pattern.search(line)
        if m:
            return arrived, m
    return None, None


def _box(page, label: str):
    """The text box whose label starts with `label` (Viser's label is not tied to the input)."""
    return page.locator("div.mantine-Flex-root", has=page.locator("label", has_text=label)).last.locator("input")


def _enter(page, label: str, text: str) -> None:
    box = _box(page, label)
    box.fill(text)
    box.press("Enter")


def _wait_text(page, text: str, present: bool = True, timeout: int = SLOW_PAGE_MS) -> None:
    page.wait_for_function("([t, p]) => document.body.innerText.includes(t) === p", arg=[text, present],
                           timeout=timeout, polling=200)


def _toasts(page, text: str):
    return page.locator(".mantine-Notification-root").filter(has_text=text)


def test_refused_input_the_pages_frame_rate_and_notices_that_go_at_reset(tmp_path):
    """Hover (1 kg) with a 0.2 m divergence bound: a 10 kg payload diverges within a second."""
    _require_browser()
    from playwright.sync_api import sync_playwright

    with serving("scenarios/hover.yaml", "--set", "divergence.max_position_error_m=0.2") as (url, lines, output):
        with sync_playwright() as pw:
            ctx = browser.launch(pw, tmp_path / "chromium-profile", TEST_VIEWPORT)
            try:
                page = ctx.new_page()
                page.add_init_script(PAGE_HOOK)
                page.goto(url)
                _wait_text(page, "plant payload mass: 1.00 kg")
                # The page's own drawn frame rate beside the server's update rate, which follows the
                # page's acknowledgements: no more scenes reach the page than it draws.
                page.wait_for_function("() => parseFloat(document.getElementById('sandbox-page-fps').textContent) > 0",
                                       timeout=SLOW_PAGE_MS, polling=200)
                _wait_text(page, "each when the page has drawn the last")
                assert re.search(r"server: \d+ scene updates/s, each when the page has drawn the last \(\d+ ms\)",
                                 page.inner_text("body"))
                before = page.evaluate("() => ({...window.__scene})")
                time.sleep(PACED_WINDOW_S)
                after = page.evaluate("() => ({...window.__scene})")
                frames, scenes = after["frames"] - before["frames"], after["batches"] - before["batches"]
                print(f"in {PACED_WINDOW_S:.0f} s the page drew {frames} frames and received {scenes} scene updates")
                most = MAX_SCENES_PER_FRAME * frames + EDGE_SCENES + UNACKNOWLEDGED_SCENES
                assert 0 < scenes <= most, (frames, scenes)
                # Refused: out of range, then not a number; the box shows the value in force again.
                _enter(page, "payload mass =", "50")
                _wait_text(page, "payload mass: 50 is out of range; allowed: [0.1, 10] kg")
                assert _box(page, "payload mass =").input_value() == "1"
                _enter(page, "disturbance x =", "abc")
                _wait_text(page, "disturbance x: not a number: 'abc'; allowed: [0, 3]")
                assert "plant payload mass: 1.00 kg" in page.inner_text("body")
                _drain(lines, output)
                assert not [ln for ln in output if "m0 50 kg" in ln], "a refused value reached the plant"
                # A payload the rotors cannot hold: the run diverges, the page says so. The typed value
                # reaches the plant within one frame of steps of its queueing (the slider test's bound,
                # in simulated time); the wall time from Enter to the server's report is printed.
                entered = time.monotonic()
                _enter(page, "payload mass =", "10")
                arrived, report = _server_report(lines, output, APPLIED, entered + 30)
                assert report, "no report of the plant's mass change:\n" + "".join(output)
                hover_hz = load_scenario(REPO / "scenarios" / "hover.yaml").rates.control_hz
                max_steps = math.floor(MAX_DEBT_WALL_S * hover_hz + STEP_ROUNDING) + 1
                assert int(report.group("steps")) <= max_steps, report.group(0)
                print(f"number box: Enter -> server report {(arrived - entered) * 1e3:.0f} ms "
                      f"(queued -> plant {report.group('steps')} control steps)")
                _toasts(page, "Simulation diverged").first.wait_for(timeout=SLOW_PAGE_MS)
                _wait_text(page, "Reset starts again with the scenario's values")
                _wait_text(page, "The payload was carried away")  # the banner says what happened, in words
                assert page.get_by_role("button", name="Pause").is_disabled()  # nothing left to pause
                page.get_by_role("button", name="Reset", exact=True).click()
                # Every notice of that run goes with it: the toast, the banner, the refusal.
                _wait_text(page, "Reset starts again with the scenario's values", present=False)
                _toasts(page, "Simulation diverged").first.wait_for(state="detached", timeout=SLOW_PAGE_MS)
                _wait_text(page, "not a number: 'abc'", present=False)
                _wait_text(page, "plant payload mass: 1.00 kg")
            finally:
                ctx.close()


def _choose(page, menu: str, option: str) -> None:
    page.get_by_role("combobox", name=menu, exact=True).click()
    page.get_by_role("option", name=option, exact=True).click()


def test_switching_scenario_controller_and_side_by_side_logs_no_console_error(tmp_path):
    """Five rounds of a scenario, a controller and a side-by-side change: every chart, control and
    scene node the page is sent an update for exists on the page (Viser logs "Tried to update
    non-existent component" otherwise). The status line names the new runs before the next change."""
    _require_browser()
    from playwright.sync_api import sync_playwright

    with serving("scenarios/hover.yaml") as (url, lines, output):
        with sync_playwright() as pw:
            ctx = browser.launch(pw, tmp_path / "chromium-profile", TEST_VIEWPORT)
            try:
                page = ctx.new_page()
                errors: list[str] = []
                page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
                page.goto(url)
                _wait_text(page, "plant payload mass: 1.00 kg")
                rounds = [("Scenario", "circle", "| circle |"), ("Controller", "adaptive_neuro", "| adaptive_neuro |"),
                          ("Side by side", "baseline", "adaptive_neuro vs baseline"),
                          ("Scenario", "hover", "| hover |"), ("Controller", "baseline", "| baseline vs adaptive_neuro"),
                          ("Side by side", "none", "| baseline |")]
                for _ in range(5):
                    for menu, option, status in rounds[:3] if _ % 2 == 0 else rounds[3:]:
                        _choose(page, menu, option)
                        _wait_text(page, status)
                page.wait_for_timeout(2000)  # the updates sent after the last change, drawn
                assert errors == [], errors[:5]
            finally:
                ctx.close()


def test_replay_serves_a_saved_log_and_the_time_scrubber_moves_the_scene(tmp_path):
    _require_browser()
    import numpy as np
    from playwright.sync_api import sync_playwright

    from sandbox.api import simulate
    from sandbox.run.log import read_log

    simulate(REPO / "scenarios" / "circle.yaml", duration=2.0, out=tmp_path / "run")
    ch, _ = read_log(tmp_path / "run" / "log.npz")

    def wait_for_pose(page, row: int) -> None:
        """The page received the payload and quadrotor 0 at the log's row (the positions as sent)."""
        want = {"/payload": ch["x0"][row], "/quads/q0": ch["x"][row, 0]}
        deadline = time.monotonic() + SLOW_PAGE_MS / 1000
        while time.monotonic() < deadline:
            got = page.evaluate("() => window.__positions")
            if all(name in got and np.allclose(got[name], p, rtol=0, atol=1e-12) for name, p in want.items()):
                return
            time.sleep(0.2)
        raise AssertionError(f"the page never showed row {row} (t = {ch['t'][row]:.3f} s): got {got}")

    with serving("--replay", str(tmp_path / "run")) as (url, lines, output):
        with sync_playwright() as pw:
            ctx = browser.launch(pw, tmp_path / "chromium-profile", TEST_VIEWPORT)
            try:
                page = ctx.new_page()
                page.add_init_script(PAGE_HOOK)
                page.goto(url)
                _wait_text(page, "replay t = 0.000 s")
                wait_for_pose(page, 0)
                scrubber = page.get_by_role("slider").first  # the time slider
                scrubber.focus()
                scrubber.press("End")  # to the log's last row
                wait_for_pose(page, len(ch["t"]) - 1)
                _wait_text(page, f"replay t = {ch['t'][-1]:.3f} s")
                _enter(page, "time =", "0.7311")  # a time between two rows: the row at or before it
                row = int(np.searchsorted(ch["t"], 0.7311, side="right") - 1)
                assert ch["t"][row] < 0.7311 < ch["t"][row + 1]
                wait_for_pose(page, row)
                assert not np.allclose(ch["x0"][row], ch["x0"][-1], atol=1e-3)  # the scene moved between them
            finally:
                ctx.close()


def test_serve_atlas_shows_the_maps_and_a_click_opens_the_cell_live(tmp_path):
    _require_browser()
    from playwright.sync_api import sync_playwright

    from sandbox.atlas import load_atlas, run_atlas

    spec = tmp_path / "atlas.yaml"
    spec.write_text(f"name: clicks\nbase: {REPO / 'scenarios' / 'hover.yaml'}\nduration_s: 0.3\n"
                    "axes:\n  - {field: payload.mass_kg, values: [1.0, 2.5]}\n"
                    "  - {field: cables.length_m, values: [1.0]}\ncontrollers: [baseline]\nseeds: [4]\n")
    run_atlas(load_atlas(spec), tmp_path / "atlas", workers=2, progress=False)
    with serving("scenarios/hover.yaml", "--atlas", str(tmp_path / "atlas")) as (url, lines, output):
        with sync_playwright() as pw:
            ctx = browser.launch(pw, tmp_path / "chromium-profile", TEST_VIEWPORT)
            try:
                page = ctx.new_page()
                page.goto(url)
                _wait_text(page, "plant payload mass: 1.00 kg")
                assert page.locator("img").count() >= 1  # the maps (atlas.png)
                page.get_by_role("button", name="2.5 ●").click()  # the 2.5 kg cell: every seed completed
                _wait_text(page, "atlas cell mass_kg = 2.5, length_m = 1, seed 4")
                _wait_text(page, "plant payload mass: 2.50 kg")
                _wait_text(page, "the atlas recorded")
            finally:
                ctx.close()
