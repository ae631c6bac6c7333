"""`sandbox export DIR --html`: one HTML file that replays a saved run in any browser, without Python.

The scene is the web app's own (`web.scene.Scene`: same bodies, cable colours, desired pose,
reference and flown path), filled from log.npz instead of a live runner, and recorded with Viser's
scene serializer (`ViserServer.get_scene_serializer()`, viser >= 1.1): every frame's updates are
recorded, with `insert_sleep(1 / fps)` between frames, and `as_html()` writes the Viser client
with the recording embedded as base64. The page has the player's time bar, play/pause and speeds
(0.5x to 8x); the timeline is the run's simulated time.

Why one file and not a folder with a `.viser` recording: the client loads `?playbackPath=` with
`fetch`, which browsers refuse on file:// pages; the embedded recording needs no request at all,
so the file opens by double-click, from e-mail or a USB stick. The Viser server started here binds
127.0.0.1 on a free port only while the recording is made, and no browser connects to it.
"""

from __future__ import annotations

import contextlib
import io
from pathlib import Path

import numpy as np

from sandbox.run.assembly import attachment_points
from sandbox.config.load import load_scenario
from sandbox.core.errors import ConfigError
from sandbox.run.log import read_log
from sandbox.report.export import require_run_dir
from sandbox.report.geometry import attachment_world, quad_arm_length
from web.scene import PATH_DECIMATE, PATH_SECONDS, Scene

PATH_EVERY_S = 0.25  # the flown path is resent this often (simulated seconds): it is the largest message
REFERENCE_POINTS = 3000  # the reference path is decimated to about this many points


def scene_rows(t: np.ndarray, control_dt: float, fps: int) -> np.ndarray:
    """Log row of each recorded frame: frame k shows the last row at or before t_0 + k / fps."""
    span = float(t[-1]) + control_dt - float(t[0])
    times = float(t[0]) + np.arange(max(int(np.ceil(span * fps - 1e-9)), 1)) / fps
    return np.clip(np.searchsorted(t, times + 1e-9 * control_dt, side="right") - 1, 0, len(t) - 1)


def write_html(run_dir: Path, out: Path | None = None, fps: int = 20) -> Path:
    """run_dir/log.npz -> `out` (default run_dir/replay.html); returns the path written."""
    import viser

    run_dir = require_run_dir(run_dir)
    if not 1 <= fps <= 120:
        raise ConfigError("--fps", f"must be an integer in [1, 120]; got {fps}")
    ch, meta = read_log(run_dir / "log.npz")
    try:
        scenario = load_scenario(meta["scenario"])
    except (KeyError, ConfigError) as exc:
        raise ConfigError("log.npz", f"its metadata holds no scenario this version can read ({exc})") from None
    control_dt = 1.0 / scenario.rates.control_hz
    rows = scene_rows(ch["t"], control_dt, fps)
    attach = attachment_world(ch["x0"], ch["R0"], attachment_points(scenario))
    keep = int(PATH_SECONDS / control_dt)
    path_every = max(1, int(round(PATH_EVERY_S * fps)))
    quiet = contextlib.redirect_stdout(io.StringIO())  # Viser's banner would name a server nobody should open
    with quiet:
        server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    try:
        scene = Scene(server)
        scene.configure(scenario, ch["x0_ref"][:: max(1, len(ch["t"]) // REFERENCE_POINTS)], quad_arm_length(scenario))
        centre = ch["x0"].mean(axis=0)  # the whole run in view: look at its mean payload position
        server.initial_camera.look_at = tuple(centre)
        server.initial_camera.position = tuple(centre + np.array([1.8, -2.8, 1.5]))  # 3.6 m away: the quadrotors in view
        recording = server.get_scene_serializer()
        for k, row in enumerate(rows):
            path = None
            if k % path_every == 0 or k == len(rows) - 1:
                pts = ch["x0"][max(0, row + 1 - keep): row + 1]
                path = pts[(len(pts) - 1) % PATH_DECIMATE:: PATH_DECIMATE]
            scene.draw(ch["x"][row], ch["R"][row], ch["x0"][row], ch["R0"][row], attach[row], ch["x0_ref"][row],
                       ch["R0_ref"][row], ch["tension"][row], ch["taut"][row] if "taut" in ch else None,
                       ch["broken"][row] if "broken" in ch else None, path)
            recording.insert_sleep(1.0 / fps)
        html = recording.as_html()
    finally:
        with quiet:
            server.stop()
    out = Path(out) if out is not None else run_dir / "replay.html"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(html)
    return out
