"""`sandbox render DIR --out run.mp4|run.gif`: a finished run as a video, drawn offscreen from its log.

Each frame is a matplotlib 3D view (Agg, no display, no GPU) of the payload box, the quadrotors
(body, arms, rotor discs), the cables coloured by tension as in the web scene, the desired payload
pose (blue wireframe), the reference path (blue dashed) and the flown trail (dark). The camera looks
from a fixed direction and follows the payload: the view is centred on the payload's centre in every
frame, with a fixed half-width that holds every quadrotor of the run.

Timing: frame k shows simulated time t_start + k * speed / fps, drawing the last log row at or
before it. A video of a span S at `speed` lasts S / speed seconds and has
`ceil(S / speed * fps)` frames (every frame time lies in [t_start, t_end)). The default span is the
whole run, [t_0, t_K-1 + 1/control_hz]: a completed 10 s run at 30 fps gives 300 frames.

Encoders: MP4 is H.264 (libx264, yuv420p) through PyAV, whose wheel carries FFmpeg; GIF through
Pillow (already needed by matplotlib), frame delays rounded to GIF's 10 ms unit. Nothing is
downloaded at run time.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, cast

import numpy as np

from sandbox.core.errors import ConfigError
from sandbox.run.log import read_log
from sandbox.report import geometry as geo
from sandbox.report.labels import controller_label, scenario_label
from sandbox.report.export import require_run_dir

if TYPE_CHECKING:  # mplot3d ships no type information: its axes are Any to mypy
    from mpl_toolkits.mplot3d import Axes3D

FORMATS = (".mp4", ".gif")
VIEW_ELEV_DEG, VIEW_AZIM_DEG = 22.0, -58.0
TRAIL_POINTS = 1500  # the flown trail and the reference path are decimated to about this many points
MARGIN_M = 0.35  # view half-width beyond the farthest quadrotor
ZOOM = 1.1  # the 3D box nearly fills the frame (more clips the x axis labels)
FIGURE_WIDTH_IN = 9.6  # the frame is drawn as a figure this wide (inches), or narrower for a small frame:
MIN_DPI = 110.0  # at least this many pixels per inch, so 7 pt text is at least 10.7 px high and readable


@dataclass(frozen=True)
class RenderSpec:
    fps: int = 30
    width: int = 1280
    height: int = 720
    t_start: float | None = None  # None: the run's first row
    t_end: float | None = None  # None: the end of the run's last control period
    speed: float = 1.0  # simulated seconds per video second


def frame_count(span_s: float, fps: int, speed: float) -> int:
    """ceil(span / speed * fps): frames whose times t_start + k speed / fps fall inside the span.
    (The 1e-9 keeps 1.5 s * 10 fps at 15 frames despite 1.5 * 10 being 15.000000000000002.)"""
    return max(int(math.ceil(span_s / speed * fps - 1e-9)), 1)


def frame_rows(t: np.ndarray, control_dt: float, spec: RenderSpec) -> tuple[np.ndarray, np.ndarray]:
    """(frame times, log row of each frame): the last row at or before each frame time."""
    t_first, t_stop = float(t[0]), float(t[-1]) + control_dt
    start = t_first if spec.t_start is None else spec.t_start
    end = t_stop if spec.t_end is None else spec.t_end
    if not t_first <= start < t_stop:
        raise ConfigError("--start", f"must lie in the run, [{t_first:g}, {t_stop:g}) s; got {start:g}")
    if not start < end <= t_stop + 1e-9:
        raise ConfigError("--end", f"must lie in ({start:g}, {t_stop:g}] s (after --start, within the run); got {end:g}")
    times = start + np.arange(frame_count(end - start, spec.fps, spec.speed)) * (spec.speed / spec.fps)
    rows = np.clip(np.searchsorted(t, times + 1e-9 * control_dt, side="right") - 1, 0, len(t) - 1)
    return times, rows


def check_spec(out: Path, spec: RenderSpec) -> str:
    """The container ('.mp4' or '.gif'); one ConfigError per bad option."""
    suffix = Path(out).suffix.lower()
    if suffix not in FORMATS:
        raise ConfigError("--out", f"must end in .mp4 or .gif; got '{Path(out).name}'")
    if not 1 <= spec.fps <= 120:
        raise ConfigError("--fps", f"must be an integer in [1, 120]; got {spec.fps}")
    if not (16 <= spec.width <= 3840 and 16 <= spec.height <= 2160):
        raise ConfigError("--size", f"must be WIDTHxHEIGHT within 16x16 .. 3840x2160 pixels; got {spec.width}x{spec.height}")
    if suffix == ".mp4" and (spec.width % 2 or spec.height % 2):  # yuv420p halves both axes for colour
        raise ConfigError("--size", f"width and height must be even for MP4 (H.264, yuv420p); got {spec.width}x{spec.height}")
    if not (math.isfinite(spec.speed) and spec.speed > 0):
        raise ConfigError("--speed", f"must be a number > 0 (simulated seconds per video second); got {spec.speed}")
    return suffix


class FrameDrawer:
    """One matplotlib figure reused for every frame; `draw(row)` returns (height, width, 3) uint8."""

    def __init__(self, channels: dict, meta: dict, spec: RenderSpec):
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
        from matplotlib.ticker import MaxNLocator
        from mpl_toolkits.mplot3d.art3d import Line3DCollection, Poly3DCollection

        from sandbox.run.assembly import attachment_points
        from sandbox.config.load import load_scenario

        try:
            scenario = load_scenario(meta["scenario"])
        except (KeyError, ConfigError) as exc:
            raise ConfigError("log.npz", f"its metadata holds no scenario this version can read ({exc})") from None
        self.ch, self.meta = channels, meta
        self.n = scenario.quadrotors.count
        self.scale = geo.tension_scale(scenario)
        self.box = geo.box_corners(geo.payload_box_size(scenario))
        self.attach = geo.attachment_world(channels["x0"], channels["R0"], attachment_points(scenario))
        self.rotors = geo.rotor_offsets(geo.quad_arm_length(scenario))
        reach = np.abs(channels["x"] - channels["x0"][:, None, :]).max()
        self.half = float(max(reach, np.abs(self.box).max()) + MARGIN_M)
        step = max(1, len(channels["t"]) // TRAIL_POINTS)
        self.trail_step = step

        # A figure 9.6 in wide at width / 9.6 dpi keeps text and lines in proportion to the frame; a
        # frame under 9.6 * MIN_DPI px wide is drawn narrower instead, so its text stays readable.
        width_in = min(FIGURE_WIDTH_IN, spec.width / MIN_DPI)
        dpi = spec.width / width_in
        self.size = (spec.height, spec.width)
        self.fig = Figure(figsize=(width_in, spec.height / dpi), dpi=dpi)
        self.canvas = FigureCanvasAgg(self.fig)
        # add_axes is typed as returning a 2-D Axes; with projection="3d" it is an Axes3D (untyped).
        ax = self.ax = cast("Axes3D", self.fig.add_axes((0.0, 0.0, 1.0, 1.0), projection="3d"))
        ax.set_proj_type("persp", focal_length=1.0)
        ax.view_init(elev=VIEW_ELEV_DEG, azim=VIEW_AZIM_DEG)
        ax.set_box_aspect((1.0, 1.0, 1.0), zoom=ZOOM)
        for axis in (ax.xaxis, ax.yaxis, ax.zaxis):  # tick labels are most of a frame's cost: few of them
            axis.set_major_locator(MaxNLocator(4))
        ax.set_xlabel("x (m)", fontsize=8, labelpad=-6)
        ax.set_ylabel("y (m)", fontsize=8, labelpad=-6)
        ax.set_zlabel("z (m)", fontsize=8, labelpad=-6)
        ax.tick_params(labelsize=7, pad=-2)
        rgb = lambda c: tuple(v / 255.0 for v in c)  # noqa: E731
        ref = channels["x0_ref"][::step]
        ax.plot(ref[:, 0], ref[:, 1], ref[:, 2], ls="--", lw=1.0, color=rgb(geo.REFERENCE_RGB), axlim_clip=True)
        (self.trail,) = ax.plot([], [], [], lw=1.2, color=rgb(geo.TRAIL_RGB), axlim_clip=True)
        self.payload = Poly3DCollection([], facecolor=rgb(geo.PAYLOAD_RGB), edgecolor=(0.35, 0.25, 0.1),
                                        linewidths=0.6, alpha=0.95)
        self.ghost = Line3DCollection([], colors=[rgb(geo.REFERENCE_RGB)], linewidths=0.8)
        self.bodies = Poly3DCollection([], facecolor=(0.2, 0.2, 0.24), edgecolor=(0.1, 0.1, 0.1), linewidths=0.4)
        self.arms = Line3DCollection([], colors=[(0.31, 0.31, 0.35)], linewidths=2.0)
        self.discs = Line3DCollection([], linewidths=1.0)
        self.cables = Line3DCollection([], linewidths=1.6)
        for artist in (self.ghost, self.cables, self.arms, self.discs, self.bodies, self.payload):
            ax.add_collection3d(artist, autolim=False)  # the view follows the payload instead
        title = (f"{scenario_label(meta.get('scenario', {}).get('name', '?'))} | "
                 f"{controller_label(meta.get('controller', '?'))}")
        self.fig.text(0.01, 0.98, title, fontsize=9, va="top")
        self.clock = self.fig.text(0.01, 0.93, "", fontsize=9, va="top", family="monospace")
        self.fig.text(0.99, 0.98, "blue dashed: reference path, blue frame: desired pose, dark: flown trail;\n"
                      "cables green -> red with tension, magenta slack or pushing", fontsize=7, va="top",
                      ha="right")
        disc = np.linspace(0.0, 2.0 * np.pi, 13)
        self.disc = geo.ROTOR_RADIUS_M * np.stack([np.cos(disc), np.sin(disc), np.zeros_like(disc)], axis=1)
        front, back = (0.9, 0.31, 0.24), (0.24, 0.24, 0.24)
        self.disc_colors = [front if j < geo.FRONT_ROTORS else back for _ in range(self.n) for j in range(4)]
        self.body = geo.box_corners(geo.QUAD_BODY_M)

    def draw(self, row: int, t_sim: float, speed: float) -> np.ndarray:
        ch = self.ch
        x0, R0, x, R = ch["x0"][row], ch["R0"][row], ch["x"][row], ch["R"][row]
        faces = lambda corners: [corners[list(f)] for f in geo.BOX_FACES]  # noqa: E731
        self.payload.set_verts(faces(x0 + self.box @ R0.T))
        ghost = ch["x0_ref"][row] + self.box @ ch["R0_ref"][row].T
        self.ghost.set_segments([ghost[list(e)] for e in geo.BOX_EDGES])
        bodies, arms, discs = [], [], []
        for i in range(self.n):
            bodies += faces(x[i] + self.body @ R[i].T)
            tips = x[i] + self.rotors @ R[i].T
            arms += [np.stack([tips[0], tips[2]]), np.stack([tips[1], tips[3]])]
            discs += [tips[j] + self.disc @ R[i].T for j in range(4)]
        self.bodies.set_verts(bodies)
        self.arms.set_segments(arms)
        self.discs.set_segments(discs)
        self.discs.set_color(self.disc_colors)
        broken = ch["broken"][row] if "broken" in ch else None
        taut = ch["taut"][row] if "taut" in ch else None
        self.cables.set_segments(list(geo.cable_segments(x, self.attach[row], broken)))
        self.cables.set_color(geo.tension_colors(ch["tension"][row], self.scale, taut)[:, 0] / 255.0)
        trail = np.concatenate([ch["x0"][: row + 1: self.trail_step], ch["x0"][row: row + 1]])
        self.trail.set_data_3d(trail[:, 0], trail[:, 1], trail[:, 2])
        h = self.half
        self.ax.set_xlim(x0[0] - h, x0[0] + h)
        self.ax.set_ylim(x0[1] - h, x0[1] + h)
        self.ax.set_zlim(x0[2] - h, x0[2] + h)
        self.clock.set_text(f"t = {t_sim:7.3f} s   x{speed:g}")
        self.canvas.draw()
        image = np.asarray(self.canvas.buffer_rgba())[:, :, :3]
        if image.shape[:2] != self.size:  # figsize * dpi rounded the other way: pad or crop one pixel
            out = np.full(self.size + (3,), 255, dtype=np.uint8)
            h, w = min(self.size[0], image.shape[0]), min(self.size[1], image.shape[1])
            out[:h, :w] = image[:h, :w]
            return out
        return image.copy()


def _write_mp4(frames, out: Path, spec: RenderSpec) -> None:
    import av

    with av.open(str(out), mode="w") as container:
        stream = container.add_stream("libx264", rate=spec.fps)
        stream.width, stream.height, stream.pix_fmt = spec.width, spec.height, "yuv420p"
        stream.options = {"crf": "20"}
        for image in frames:
            for packet in stream.encode(av.VideoFrame.from_ndarray(image, format="rgb24")):
                container.mux(packet)
        for packet in stream.encode():  # flush the encoder's delayed frames
            container.mux(packet)


def _write_gif(frames, out: Path, spec: RenderSpec) -> None:
    from PIL import Image

    images = [Image.fromarray(image).quantize(colors=128, method=Image.Quantize.FASTOCTREE) for image in frames]
    images[0].save(out, save_all=True, append_images=images[1:], duration=round(1000.0 / spec.fps), loop=0,
                   optimize=False, disposal=1)


def render(run_dir: Path, out: Path, spec: RenderSpec = RenderSpec(), progress=None) -> dict:
    """Write the video; returns {"path", "frames", "fps", "size", "t_start", "t_end", "speed"}."""
    run_dir = require_run_dir(run_dir)
    out = Path(out)
    suffix = check_spec(out, spec)
    channels, meta = read_log(run_dir / "log.npz")
    control_dt = 1.0 / float(meta.get("control_hz") or meta["scenario"]["rates"]["control_hz"])
    times, rows = frame_rows(channels["t"], control_dt, spec)
    drawer = FrameDrawer(channels, meta, spec)

    def frames():
        for k, (t_sim, row) in enumerate(zip(times, rows)):
            yield drawer.draw(int(row), float(t_sim), spec.speed)
            if progress is not None:
                progress(k + 1, len(times))

    out.parent.mkdir(parents=True, exist_ok=True)
    (_write_mp4 if suffix == ".mp4" else _write_gif)(frames(), out, spec)
    return {"path": out, "frames": len(times), "fps": spec.fps, "size": (spec.width, spec.height),
            "t_start": float(times[0]), "t_end": float(times[-1] + spec.speed / spec.fps), "speed": spec.speed}
