"""`sandbox bench --web`: the web sandbox with one headless Chromium page, measured from both ends.

The App (web/app.py) runs in this process on scenarios/paper_group_b.yaml at speed x1 (then the
side-by-side mode, baseline and adaptive_neuro on paper_group_b_cable.yaml, which both fly for 20 s), with
hooks on four methods of it and its session that only take timestamps (`time.time()`, the clock the page's
`performance.timeOrigin + performance.now()` also reads): `publish` (simulated time against wall
time), `scene.update` (a scene update handed to Viser), `_put` (a payload-mass change queued by
the GUI callback) and `_apply_knob` (the plant's mass changed, at a control-step boundary).

The page runs in a child process (`python -m web.bench --drive URL`): Playwright forwards every
websocket frame to its Python side whether anyone listens or not, and parsing those here would take
the GIL from the simulation thread. Viser's client runs its websocket in a Web Worker that posts
each decoded window of messages to the page, so a script installed before the page loads wraps
`Worker`: every batch the page receives is counted (a scene update is a batch that moves
`/payload`), every `GuiUpdateMessage` the page sends is timestamped, and requestAnimationFrame
counts the frames the page draws. The payload-mass slider is moved with the keyboard, as
tests/browser/test_web_browser.py does (ArrowRight / ArrowLeft: 5.00 <-> 5.05 kg, so the flight stays the
same); the latency runs from the page's send to the plant's change, split at the queue.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from sandbox.core.errors import ConfigError

REPO = Path(__file__).resolve().parents[1]
SCENARIO = REPO / "scenarios" / "paper_group_b.yaml"
TARGET_RTF = 1.0  # x1 paces the simulation to wall time, so 1.00 is also the most it can show
RTF_MET = 0.995  # 1.00 at the two decimals printed
TARGET_UPDATES_PER_S = 30.0  # the scene's rate to a page that draws at least this many frames/s
# The scene follows the page's acknowledgements (web/acks.py): to a slower page the server sends at
# least this share of the frames it draws, and the page receives at most MAX_SCENES_PER_FRAME per frame.
PAGE_SHARE_MET = 0.8
MAX_SCENES_PER_FRAME = 2.0
TARGET_LATENCY_MS = 100.0
TARGET_BOX_S = 2.0  # a value typed into a number box is taken within this, on software WebGL
BOX_VALUES = ("5.5", "4.5e0", "5", "6", "5")  # typed into the payload-mass box after the window, in turn
# After the page is connected and shows the plant's mass, before the window opens: in its first ~10 s
# the software-rendered headless page stalled for up to 7 s (no update handled), then caught up.
WARMUP_S = 10.0
RESULT = "BENCH-RESULT "
SIDE_BY_SIDE = ("baseline", "adaptive_neuro")  # the pair of the side-by-side measurement
# Group B on the cable plant: both controllers fly it (README); on paper_group_b.yaml the adaptive-neuro
# control diverges at 1.3 s, and resetting twice a second would measure rebuilds, not the two runs.
PAIR_SCENARIO = REPO / "scenarios" / "paper_group_b_cable.yaml"

PAGE_HOOK = r"""
(() => {
  const B = window.__bench = {workers: 0, batches: 0, scene: [], sends: [], frames: 0};
  const now = () => performance.timeOrigin + performance.now();
  const isScene = (d) => !!d && d.type === 'message_batch' && Array.isArray(d.messages) &&
      d.messages.some((m) => m && m.type === 'SetPositionMessage' && m.name === '/payload');
  const W = window.Worker;
  function Hooked(...args) {
    const w = new W(...args);
    B.workers++;
    w.addEventListener('message', (ev) => { B.batches++; if (isScene(ev.data)) B.scene.push(now()); });
    const post = w.postMessage.bind(w);
    w.postMessage = (m, ...rest) => {
      const msg = m && m.type === 'send' ? m.message : null;
      if (msg && msg.type === 'GuiUpdateMessage' && msg.updates && 'value' in msg.updates)
        B.sends.push([now(), msg.uuid, msg.updates.value]);
      return post(m, ...rest);
    };
    return w;
  }
  Hooked.prototype = W.prototype;
  window.Worker = Hooked;
  const tick = () => { B.frames++; requestAnimationFrame(tick); };
  requestAnimationFrame(tick);
})();
"""
SNAPSHOT = "() => { const B = window.__bench; return {t: performance.timeOrigin + performance.now(), " \
           "workers: B.workers, batches: B.batches, frames: B.frames, scene: B.scene.length, sends: B.sends.length}; }"


# ---------------------------------------------------------------------------------------- the page
def drive(url: str, duration: float, changes: int) -> dict:
    """In the child process: one page, `changes` slider moves spread over `duration` seconds."""
    from web.browser import headless_chromium

    with headless_chromium() as ctx:
        page = ctx.new_page()
        page.add_init_script(PAGE_HOOK)
        page.goto(url)
        page.wait_for_function("() => !document.body.innerText.includes('Connecting')"
                               " && document.body.innerText.includes('plant payload mass: 5.00 kg')",
                               timeout=60000, polling=200)
        page.wait_for_timeout(WARMUP_S * 1000)
        slider = page.get_by_role("slider").first  # the first slider of the panel: payload mass
        start = page.evaluate(SNAPSHOT)
        if not start["workers"]:
            raise RuntimeError("the page opened no Web Worker: this viser client is not the one the hook knows")
        t0 = start["t"] / 1000.0
        presses: list[dict[str, Any]] = []  # key, pressed, then sent and value (None if never sent)
        for i in range(changes):
            due = t0 + (i + 0.5) * duration / changes
            page.wait_for_timeout(max(0.0, due - time.time()) * 1000)
            key = "ArrowRight" if i % 2 == 0 else "ArrowLeft"
            pressed = time.time()
            slider.press(key)  # focuses the slider, then the key
            presses.append({"key": key, "pressed": pressed})
        page.wait_for_timeout(max(0.0, t0 + duration - time.time()) * 1000)
        end = page.evaluate(SNAPSHOT)
        data = page.evaluate("() => ({scene: window.__bench.scene, sends: window.__bench.sends})")
        # After the window: a value typed into the payload-mass box and Enter, as Playwright does it
        # for a user (its actionability checks included), each timed until the page has taken it.
        box = page.locator("div.mantine-Flex-root", has=page.locator("label", has_text="payload mass =")).last
        typed = []
        for text in BOX_VALUES:
            started = time.time()
            box.locator("input").fill(text)
            box.locator("input").press("Enter")
            typed.append(time.time() - started)
    t1 = end["t"] / 1000.0
    for p in presses:  # the first value update the page sent after the key press
        later = [s for s in data["sends"] if s[0] / 1000.0 >= p["pressed"] - 0.005]
        p["sent"], p["value"] = (later[0][0] / 1000.0, float(later[0][2])) if later else (None, None)
    return {"t0": t0, "t1": t1, "batches": end["batches"] - start["batches"], "frames": end["frames"] - start["frames"],
            "scene": [t / 1000.0 for t in data["scene"] if t0 <= t / 1000.0 <= t1], "presses": presses,
            "typed_s": typed}


# ---------------------------------------------------------------------------------------- the server
def _hook(app) -> dict:
    """Timestamps only: the hooked methods do what they did."""
    rec: dict[str, list] = {"publish": [], "render": [], "queued": [], "applied": []}
    session = app.session
    publish, render, put, apply_knob = session.publish, app.scene.update, session._put, session._apply_knob

    def _publish():
        publish()
        st = session.state
        running = not st.paused and any(status == "running" for _, status, _ in st.runs)
        rec["publish"].append((time.time(), st.t, st.epoch, running))

    def _render(*args, **kwargs):
        render(*args, **kwargs)
        rec["render"].append(time.time())

    def _put(kind, value=None):
        if kind == "knob" and value[0] == "payload_mass":
            rec["queued"].append((time.time(), float(value[1])))
        put(kind, value)

    def _apply_knob(key, value):
        before = app.runner.plant.payload_mass
        apply_knob(key, value)
        mass = app.runner.plant.payload_mass
        if mass != before:
            rec["applied"].append((time.time(), float(mass)))

    session.publish, app.scene.update, session._put, session._apply_knob = _publish, _render, _put, _apply_knob
    return rec


def _rtf(samples, t0: float, t1: float) -> tuple[float, float]:
    """(simulated time flown, wall time spent running) between two wall times: summed over pairs of
    consecutive published states of the same run that were both running, cut at the window's edges."""
    sim = wall = 0.0
    for (w0, s0, e0, run0), (w1, s1, e1, run1) in zip(samples, samples[1:]):
        if e0 != e1 or not (run0 and run1) or w1 <= t0 or w0 >= t1 or w1 <= w0:
            continue
        a, b = max(w0, t0), min(w1, t1)
        sim += (s1 - s0) * (b - a) / (w1 - w0)
        wall += b - a
    return sim, wall


def _cpu_ticks() -> tuple[int, int] | None:
    """(busy, total) jiffies of all cores since boot, from /proc/stat (Linux); None elsewhere."""
    try:
        values = [int(v) for v in Path("/proc/stat").read_text().split("\n", 1)[0].split()[1:]]
    except (OSError, ValueError):
        return None
    idle = values[3] + (values[4] if len(values) > 4 else 0)  # idle + iowait
    return sum(values) - idle, sum(values)


def _per_second(times: list[float], t0: float, t1: float) -> list[int]:
    """Counts in each whole second of the window."""
    bins = [0] * max(int(t1 - t0), 1)
    for t in times:
        k = int(t - t0)
        if 0 <= k < len(bins):
            bins[k] += 1
    return bins


def _gap_ms(times: list[float], t0: float, t1: float) -> float:
    """The longest wait for the next update in the window, window edges included."""
    edges = [t0, *sorted(times), t1]
    return max(b - a for a, b in zip(edges, edges[1:])) * 1e3


def _match(presses, queued, applied) -> list[dict]:
    """Each press's send -> the first later queued change of that value -> the first later plant change."""
    rows, qi, ai = [], 0, 0
    for p in presses:
        if p["sent"] is None:
            rows.append({**p, "queued": None, "applied": None})
            continue
        while qi < len(queued) and not (queued[qi][0] >= p["sent"] - 0.005 and abs(queued[qi][1] - p["value"]) < 1e-6):
            qi += 1
        q = queued[qi][0] if qi < len(queued) else None
        while q is not None and ai < len(applied) and not (applied[ai][0] >= q and abs(applied[ai][1] - p["value"]) < 1e-6):
            ai += 1
        a = applied[ai][0] if q is not None and ai < len(applied) else None
        rows.append({**p, "queued": q, "applied": a})
    return rows


def _ms(values):
    values = [v * 1e3 for v in values]
    return (statistics.median(values), max(values)) if values else (float("nan"), float("nan"))


def _verdict(ok: bool) -> str:
    return "met" if ok else "not met"


def run_web_benchmarks(duration: float = 60.0, changes: int = 10, echo=print) -> dict:
    """`sandbox bench --web`: the app with one page, one run and then two side by side (baseline and
    adaptive_neuro stepped together), each over its own window; and the side-by-side stepping
    without a page or scene, the headroom the two runs leave at x1."""
    solo = run_web_benchmark(duration, changes, echo)
    echo("")
    pair = run_web_benchmark(duration, changes, echo, compare=SIDE_BY_SIDE[1])
    pair["capacity"] = side_by_side_capacity()
    c = pair["capacity"]
    echo(f"  both runs stepped together, no page or scene: x{c['rtf']:.2f} real time ({c['step_us']:.0f} us per "
         f"step of the pair, {c['simulated_s']:g} s simulated)")
    m = c["app_max_speed"]
    echo(f"  the app side by side at speed max, both scenes and the plots drawn, no page: x{m['rtf']:.2f} real time, "
         f"{m['simulated_s_per_cpu_s']:.2f} simulated s per CPU s of this process")
    return {"solo": solo, "side_by_side": pair}


def side_by_side_capacity(simulated_s: float = 5.0) -> dict:
    """The two runners of the side-by-side mode stepped together as fast as they go (the app's
    `step_runs` at speed max, without the scene): the real-time factor x1 has to stay under."""
    from sandbox.api import make_runner
    from web.runs import WEB_LOG_KEEP_S

    runners = [make_runner(PAIR_SCENARIO, name, duration=simulated_s + 1.0, log_keep_s=WEB_LOG_KEEP_S)
               for name in SIDE_BY_SIDE]
    try:
        steps = int(round(simulated_s / runners[0].control_dt))
        start = time.perf_counter()
        for _ in range(steps):
            for r in runners:
                r.step()
        wall = time.perf_counter() - start
    finally:
        for r in runners:
            r.close()
    # The app itself at speed max, drawing both scenes and the plots, with no page: what the pair
    # and its drawing cost together, as simulated seconds per wall second of one core.
    from web.app import App

    runs = tempfile.mkdtemp(prefix="sandbox-bench-web-")
    app = App(PAIR_SCENARIO, SIDE_BY_SIDE[0], port=0, runs_dir=runs, compare=SIDE_BY_SIDE[1], wait_for_page=False)
    try:
        app.set_speed("max")
        cpu0 = time.process_time()
        app.start()
        time.sleep(simulated_s)
        flown, cpu = app.state.t, time.process_time() - cpu0
    finally:
        app.stop()
        shutil.rmtree(runs, ignore_errors=True)
    return {"scenario": PAIR_SCENARIO.name, "controllers": list(SIDE_BY_SIDE), "simulated_s": simulated_s,
            "wall_s": wall, "rtf": simulated_s / wall, "step_us": wall / steps * 1e6,
            "statuses": [r.status.value for r in runners],
            "app_max_speed": {"wall_s": simulated_s, "simulated_s": flown, "rtf": flown / simulated_s,
                              "cpu_s": cpu, "simulated_s_per_cpu_s": flown / cpu if cpu > 0 else None}}


def run_web_benchmark(duration: float = 60.0, changes: int = 10, echo=print, compare: str | None = None) -> dict:
    """One configuration: the scenario's controller alone, or side by side with `compare`."""
    from web import browser
    from web.app import App

    if duration <= 0 or changes < 1:
        raise ConfigError("--duration", f"must be > 0 seconds; got {duration}")
    missing = browser.missing()
    if missing:
        raise ConfigError("--web", "needs " + " and ".join(missing))
    load_before = os.getloadavg()
    runs = tempfile.mkdtemp(prefix="sandbox-bench-web-")
    scenario = PAIR_SCENARIO if compare else SCENARIO
    app = App(scenario, SIDE_BY_SIDE[0] if compare else None, port=0, runs_dir=runs, compare=compare)
    app.set_speed("x1")
    rec = _hook(app)
    app.start()
    cpu0, wall0, ticks0 = time.process_time(), time.time(), _cpu_ticks()
    what = f"{app.controller_name} and {compare} side by side" if compare else app.controller_name
    echo(f"web benchmark: {scenario.name}, {what}, at x1, {app.url}, one headless Chromium page; "
         f"{duration:g} s window after {WARMUP_S:g} s connected, {changes} slider changes")
    cmd = [sys.executable, "-m", "web.bench", "--drive", app.url, "--duration", str(duration), "--changes", str(changes)]
    # (wall, simulated time, reason, run epoch) of each divergence, reset as the Reset button does
    resets: list[tuple[float, float, str, int]] = []
    with tempfile.TemporaryFile("w+") as out_f, tempfile.TemporaryFile("w+") as err_f:
        proc = subprocess.Popen(cmd, cwd=REPO, stdout=out_f, stderr=err_f, text=True,
                                env={**os.environ, "PYTHONPATH": str(REPO)})
        deadline = time.time() + duration + 120
        try:
            while proc.poll() is None and time.time() < deadline:
                st = app.state
                ended = [f"{c}: {r}" for c, status, r in st.runs if status == "diverged"]
                if ended and (not resets or resets[-1][3] != st.epoch):
                    resets.append((time.time(), st.t, "; ".join(ended), st.epoch))
                    app.reset()
                time.sleep(0.02)
            if proc.poll() is None:
                proc.kill()
            proc.wait()
            out_f.seek(0)
            err_f.seek(0)
            out, err = out_f.read(), err_f.read()
        finally:
            cpu = time.process_time() - cpu0
            wall = time.time() - wall0
            ticks1 = _cpu_ticks()
            app.stop()
            shutil.rmtree(runs, ignore_errors=True)
    load_after = os.getloadavg()
    busy = (ticks1[0] - ticks0[0]) / max(ticks1[1] - ticks0[1], 1) if ticks0 and ticks1 else float("nan")
    result = next((json.loads(ln[len(RESULT):]) for ln in (out or "").splitlines() if ln.startswith(RESULT)), None)
    if result is None:
        raise RuntimeError(f"the page driver failed (exit {proc.returncode}):\n{err}")

    t0, t1 = result["t0"], result["t1"]
    window = t1 - t0
    samples = rec["publish"]
    flown, running = _rtf(samples, t0, t1)
    rtf = flown / running if running > 0 else 0.0
    seconds = [_rtf(samples, t0 + k, t0 + k + 1) for k in range(int(window))]
    rtf_slowest = min((f / w for f, w in seconds if w > 0.5), default=rtf)
    resets_in = [r for r in resets if t0 <= r[0] <= t1]
    renders = [t for t in rec["render"] if t0 <= t <= t1]
    server_ups = len(renders) / window
    browser_ups = len(result["scene"]) / window
    rows = _match(result["presses"], rec["queued"], rec["applied"])
    done = [r for r in rows if r["applied"] is not None]
    lat_med, lat_max = _ms([r["applied"] - r["sent"] for r in done])
    net_med, net_max = _ms([r["queued"] - r["sent"] for r in done])
    app_med, app_max = _ms([r["applied"] - r["queued"] for r in done])
    key_med, key_max = _ms([r["sent"] - r["pressed"] for r in done])
    figures = {
        "scenario": scenario.name, "controllers": [r.scenario.controller.name for r in app.lanes], "speed": 1.0,
        "window_s": window, "cores": os.cpu_count(),
        "load_average_before": list(load_before), "load_average_after": list(load_after),
        "server_process_cpu_fraction": cpu / wall, "machine_cpu_busy_fraction": busy,
        "web_rtf": rtf, "web_rtf_slowest_1s": rtf_slowest, "web_rtf_whole_window": flown / window,
        "running_s": running, "divergences": [{"t_sim": r[1], "reason": r[2]} for r in resets_in],
        "server_updates_per_s": server_ups, "server_updates_each_second": _per_second(renders, t0, t1),
        "server_update_gap_ms_max": _gap_ms(renders, t0, t1),
        "browser_updates_per_s": browser_ups, "browser_updates_each_second": _per_second(result["scene"], t0, t1),
        "browser_update_gap_ms_max": _gap_ms(result["scene"], t0, t1),
        "browser_messages_per_s": result["batches"] / window, "page_frames_per_s": result["frames"] / window,
        "slider_changes": len(rows), "slider_changes_applied": len(done),
        "slider_latency_ms_median": lat_med, "slider_latency_ms_max": lat_max,
        "page_to_queue_ms_median": net_med, "page_to_queue_ms_max": net_max,
        "server_apply_ms_median": app_med, "server_apply_ms_max": app_max,
        "key_to_send_ms_median": key_med, "key_to_send_ms_max": key_max,
        "number_box_s": result["typed_s"],
        "targets": {"web_rtf": TARGET_RTF, "updates_per_s": TARGET_UPDATES_PER_S, "latency_ms": TARGET_LATENCY_MS,
                    "number_box_s": TARGET_BOX_S},
    }
    page_fps = figures["page_frames_per_s"]
    server_target = min(TARGET_UPDATES_PER_S, PAGE_SHARE_MET * page_fps)
    per_frame = browser_ups / page_fps if page_fps > 0 else float("inf")
    figures["browser_updates_per_frame"] = per_frame
    figures["targets"].update(server_updates_per_s=server_target, browser_updates_per_frame=MAX_SCENES_PER_FRAME)
    met = {"web_rtf": rtf >= RTF_MET, "server_updates_per_s": server_ups >= server_target,
           "browser_updates_per_frame": per_frame <= MAX_SCENES_PER_FRAME,
           "slider_latency_ms_median": len(done) == len(rows) and lat_med <= TARGET_LATENCY_MS,
           "slider_latency_ms_max": len(done) == len(rows) and lat_max <= TARGET_LATENCY_MS,
           "server_apply_ms_median": len(done) == len(rows) and app_med <= TARGET_LATENCY_MS,
           "number_box_s": max(result["typed_s"]) <= TARGET_BOX_S}
    figures["met"] = met
    figures["changes"] = [{k: r[k] for k in ("key", "value", "pressed", "sent", "queued", "applied")} for r in rows]

    la = lambda v: " / ".join(f"{x:.2f}" for x in v)  # noqa: E731
    echo(f"window: {window:.1f} s measured, {len(rows)} slider changes")
    echo(f"machine: {os.cpu_count()} cores, load average {la(load_before)} before, {la(load_after)} after (1/5/15 min); "
         f"all cores {busy:.0%} busy while it ran, of which this process (simulation + Viser) {cpu / wall / (os.cpu_count() or 1):.0%}")
    if resets_in:
        first = resets_in[0][2] + (f"; and {len(resets_in) - 1} more" if len(resets_in) > 1 else "")
        echo(f"  the run diverged {len(resets_in)} time(s) in the window ({first}) and was "
             f"reset, as the Reset button does: the factor below is over the {running:.1f} s it ran; over the whole "
             f"window, rebuilds included, it is {flown / window:.3f}")
    echo(f"  real-time factor (sim / wall)          {rtf:7.3f}         target >= {TARGET_RTF:.1f}   "
         f"{_verdict(met['web_rtf']):8s} (slowest 1 s: {rtf_slowest:.3f})")
    echo(f"  scene updates sent by the server /s    {server_ups:7.1f}         target >= {server_target:4.1f}  "
         f"{_verdict(met['server_updates_per_s']):8s} (min({TARGET_UPDATES_PER_S:.0f}, {PAGE_SHARE_MET:g} x the "
         f"{page_fps:.1f} frames/s the page drew); slowest 1 s: {min(figures['server_updates_each_second'])}; "
         f"longest gap {figures['server_update_gap_ms_max']:.0f} ms)")
    echo(f"  scene updates the page got per frame   {per_frame:7.2f}         target <= {MAX_SCENES_PER_FRAME:.0f}     "
         f"{_verdict(met['browser_updates_per_frame']):8s} ({browser_ups:.1f} /s; slowest 1 s: "
         f"{min(figures['browser_updates_each_second'])}; longest gap {figures['browser_update_gap_ms_max']:.0f} ms; "
         f"{figures['browser_messages_per_s']:.1f} batches/s in all)")
    echo(f"  slider -> plant, median / max ms       {lat_med:6.1f} / {lat_max:<6.1f} target <= {TARGET_LATENCY_MS:.0f}   "
         f"{_verdict(met['slider_latency_ms_median'])} / {_verdict(met['slider_latency_ms_max'])} "
         f"({len(done)} of {len(rows)} changes reached the plant)")
    echo(f"    page send -> queued (websocket, Viser) {net_med:6.1f} / {net_max:.1f} ms")
    echo(f"    queued -> plant (simulation thread)    {app_med:6.1f} / {app_max:.1f} ms   "
         f"{_verdict(met['server_apply_ms_median'])} (server part, median)")
    echo(f"    (not counted: key press -> page send {key_med:.1f} / {key_max:.1f} ms, the headless page's own main thread)")
    typed = result["typed_s"]
    echo(f"  number box: a typed value and Enter, s  {sorted(typed)[len(typed) // 2]:6.2f} / {max(typed):<6.2f} "
         f"target <= {TARGET_BOX_S:.0f}     {_verdict(met['number_box_s'])} (median / max of {len(typed)}, "
         "Playwright's actionability checks included)")
    return figures


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description="the page side of `sandbox bench --web` (a child process)")
    parser.add_argument("--drive", required=True, metavar="URL")
    parser.add_argument("--duration", type=float, default=60.0)
    parser.add_argument("--changes", type=int, default=10)
    args = parser.parse_args(argv)
    result = drive(args.drive, args.duration, args.changes)
    print(RESULT + json.dumps(result), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
