"""The 3D scene: quadrotors, cables coloured by tension, payload and its desired pose, paths, grid;
with the realistic stages, the wind at every body (arrows) and the rotors at a speed limit.

Nodes are created once and updated in place (re-adding a node invalidates its handle). Only the
simulation (or playback) thread calls `update` / `draw`; nothing here touches PyBullet.

A second run side by side gets a ghosted Scene of its own (`ghost=True`, under another prefix):
the same bodies, translucent and blue-grey, in the same place, so where the two runs part is where
they differ. The grid, camera, reference path and desired pose belong to the first scene only.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from sandbox.core.conventions import quat_wxyz_from_matrix
# The geometry lives in sandbox/report/geometry.py, shared with `sandbox render` and `sandbox export
# --html`; the names stay importable from here.
from sandbox.report.geometry import (FRONT_ROTORS, PAYLOAD_RGB, QUAD_BODY_M, REFERENCE_RGB,  # noqa: F401
                                     ROTOR_DIRECTIONS, ROTOR_RADIUS_M, SLACK, TRAIL_RGB, attachment_world,
                                     cable_segments, payload_box_size, tension_colors, tension_scale)

if TYPE_CHECKING:  # for annotations only: the scene uses the server it is handed
    import viser

PATH_SECONDS = 60.0  # flown path kept on screen
PATH_DECIMATE = 25  # one path point every 25 control steps (20 Hz at 500 Hz control)
TRAJ_SECONDS, TRAJ_DT = 30.0, 0.05
# Shadows double the render passes; a software-rendered (headless) client then lags by seconds.
NO_SHADOW = {"cast_shadow": False, "receive_shadow": False}
# The flown and reference paths (hundreds of segments each) in screen pixels: a line of world
# thickness is drawn twice (a core, then an antialiased fringe), and on a software-rendered page the
# two paths alone cost about a quarter of each frame.
PATH_LINE = {"thickness": 2.0, "thickness_units": "screen"}
GHOST_RGB, GHOST_OPACITY = (95, 115, 235), 0.75  # a lighter copy in blue, opaque enough to read on any renderer
WIND_M_PER_MPS = 0.1  # arrow length per m/s of wind (a 5 m/s wind: half a metre)
WIND_RGB = (0, 170, 200)
ROTOR_RGB = {"front": (230, 80, 60), "back": (60, 60, 60), "top": (255, 210, 0), "bottom": (0, 200, 255)}


def _segments(points: np.ndarray) -> np.ndarray:
    if len(points) < 2:
        points = np.zeros((2, 3)) if len(points) == 0 else np.repeat(points[:1], 2, axis=0)
    return np.stack([points[:-1], points[1:]], axis=1).astype(np.float32)


def rotor_colours(limit, front: bool) -> list:
    """Per rotor: top speed (yellow), bottom speed (cyan), else its plain colour (front rotors red)."""
    plain = [ROTOR_RGB["front"] if j < FRONT_ROTORS else ROTOR_RGB["back"] for j in range(len(ROTOR_DIRECTIONS))]
    if limit is None:
        return plain
    return [ROTOR_RGB["top"] if v > 0.5 else ROTOR_RGB["bottom"] if v < -0.5 else plain[j]
            for j, v in enumerate(np.asarray(limit))]


class Scene:
    def __init__(self, server, prefix: str = "", ghost: bool = False):
        self.server = server
        self.prefix, self.is_ghost = prefix, ghost
        sc = server.scene
        p = prefix
        if not ghost:
            # Nothing here casts a shadow (NO_SHADOW), yet the default lights' shadow pass costs a
            # software-rendered page about a third of each frame (docs/results/performance.md).
            sc.configure_default_lights(enabled=True, cast_shadow=False)
            sc.set_up_direction("+z")
            server.initial_camera.position = (2.6, -3.4, 3.2)
            server.initial_camera.look_at = (0.6, 0.0, 1.5)
            sc.add_grid("/ground", width=8.0, height=8.0, cell_size=0.5, section_size=1.0, shadow_opacity=0.0)
        self.quads: list = []  # one frame per quadrotor (body and rotors are its children)
        self.payload = sc.add_frame(f"{p}/payload", axes_length=0.4, axes_radius=0.015, show_axes=not ghost)
        self.payload_box: viser.BoxHandle | None = None
        self.ghost_box: viser.BoxHandle | None = None
        self.ghost = None  # the desired pose (first scene only)
        self.trajectory = None
        if not ghost:
            self.ghost = sc.add_frame("/desired", axes_length=0.3, axes_radius=0.008)
            self.trajectory = sc.add_line_segments("/trajectory", np.zeros((1, 2, 3), np.float32), REFERENCE_RGB,
                                                   **PATH_LINE)
        self.cables = sc.add_line_segments(f"{p}/cables", np.zeros((1, 2, 3), np.float32), (0, 0, 0),
                                           thickness=0.009 if ghost else 0.015)
        self.path = sc.add_line_segments(f"{p}/path", np.zeros((1, 2, 3), np.float32),
                                         GHOST_RGB if ghost else TRAIL_RGB, **PATH_LINE)
        self.wind = sc.add_arrows(f"{p}/wind", np.zeros((1, 2, 3), np.float32), WIND_RGB, shaft_radius=0.01,
                                  head_radius=0.03, head_length=0.06, visible=False)
        self.rotors: list = []  # per quadrotor, its four rotor discs
        self._rotor_rgb: list = []  # the colour each disc shows now (sent only when it changes)
        self._arm_length: float | None = None  # the quadrotors' as drawn
        self.frames = 0
        self._box: tuple[float, float, float] | None = None  # the payload box's size as drawn
        self._n = 0

    def hide(self) -> None:
        """No run to show (the side-by-side run was closed): every node of this scene out of view."""
        for node in [self.payload, self.cables, self.path, self.wind, *self.quads]:
            node.visible = False

    def rebuild(self, runner) -> None:
        """A new runner (reset, controller or scenario change): same nodes, new sizes and counts."""
        t = np.arange(0.0, min(TRAJ_SECONDS, runner.duration) + TRAJ_DT / 2, TRAJ_DT)
        self.configure(runner.scenario, runner.schedule.trajectory.sample(t).x, float(runner.quad.arm_length))

    def configure(self, scenario, reference_points: np.ndarray, arm_length: float) -> None:
        """Sizes and counts from a scenario, the reference path as (m, 3) points, and the quadrotor's
        arm length (centre to rotor axis, as its URDF gives it). Used by `rebuild` (a live runner),
        by replay and by the HTML export (a saved log)."""
        sc = self.server.scene
        p = self.prefix
        box = payload_box_size(scenario)
        if box != self._box:  # a box's size is fixed at creation: replace it (child nodes only)
            self._box = box
            if self.payload_box is not None:
                self.payload_box.remove()
                if self.ghost_box is not None:
                    self.ghost_box.remove()
            if self.is_ghost:
                self.payload_box = sc.add_box(f"{p}/payload/box", color=GHOST_RGB, dimensions=box,
                                              opacity=GHOST_OPACITY, **NO_SHADOW)
            else:
                self.payload_box = sc.add_box("/payload/box", color=PAYLOAD_RGB, dimensions=box, **NO_SHADOW)
                self.ghost_box = sc.add_box("/desired/box", color=REFERENCE_RGB, dimensions=box, opacity=0.25,
                                            **NO_SHADOW)
        self._n = n = scenario.quadrotors.count
        if arm_length != self._arm_length:  # another quadrotor model: its bodies are drawn anew
            for frame in self.quads:
                frame.remove()  # with its children (body, arms, rotors)
            self.quads, self.rotors, self._rotor_rgb = [], [], []
            self._arm_length = arm_length
        while len(self.quads) < n:
            self._add_quad(len(self.quads), arm_length)
        for i, frame in enumerate(self.quads):
            frame.visible = i < n
        for node in (self.payload, self.cables, self.path):
            node.visible = True
        self.wind.visible = False  # until a frame brings the wind
        self._tension_scale = tension_scale(scenario)
        if self.trajectory is not None:
            self.trajectory.points = _segments(np.asarray(reference_points))
        self.path.points = _segments(np.zeros((0, 3)))

    def _add_quad(self, i: int, arm_length: float) -> None:
        """An X quadrotor: rotors on the body diagonals, `arm_length` from the centre; the arms reach them."""
        sc = self.server.scene
        p, ghost = self.prefix, self.is_ghost
        look = {"opacity": GHOST_OPACITY} if ghost else {}
        frame = sc.add_frame(f"{p}/quads/q{i}", axes_length=0.15, axes_radius=0.006, show_axes=not ghost)
        sc.add_box(f"{p}/quads/q{i}/body", color=GHOST_RGB if ghost else (50, 50, 60), dimensions=QUAD_BODY_M,
                   **NO_SHADOW, **look)
        d = arm_length / np.sqrt(2.0)  # the rotor's x and y in the body frame
        rotors = []
        colours = rotor_colours(None, True)
        for j, (sx, sy) in enumerate(ROTOR_DIRECTIONS):
            yaw = np.pi / 4 * (1 if sx * sy > 0 else -1)  # the arm's direction
            sc.add_box(f"{p}/quads/q{i}/arm{j}", color=GHOST_RGB if ghost else (80, 80, 90),
                       dimensions=(arm_length, 0.02, 0.015), **NO_SHADOW, **look,
                       position=(sx * d / 2, sy * d / 2, 0.0), wxyz=(np.cos(yaw / 2), 0, 0, np.sin(yaw / 2)))
            rotors.append(sc.add_cylinder(f"{p}/quads/q{i}/rotor{j}", radius=ROTOR_RADIUS_M, height=0.01,
                                          color=colours[j], position=(sx * d, sy * d, 0.03), wxyz=(1, 0, 0, 0),
                                          **NO_SHADOW, **look))
        self.quads.append(frame)
        self.rotors.append(rotors)
        self._rotor_rgb.append(list(colours))

    def update(self, runner, state, with_path: bool) -> None:
        """One frame from the runner's last state (a StateView) and log (simulation thread only)."""
        a = runner.a
        x0, R0 = np.asarray(state.x0), np.asarray(state.R0)
        log = runner.log
        if log is not None and log.size:
            ref_x, ref_R = log.last("x0_ref"), log.last("R0_ref")
        else:
            ref = a.trajectory.sample(np.array([runner.t]))
            ref_x, ref_R = ref.x[0], ref.R[0]
        path = wind = limit = None
        if log is not None and log.size:
            if with_path:
                pts = log.channel("x0", last=int(PATH_SECONDS / runner.control_dt))
                path = pts[(len(pts) - 1) % PATH_DECIMATE::PATH_DECIMATE]
            if "wind_velocity" in log:
                wind = log.last("wind_velocity")
            if "rotor_at_limit" in log:
                limit = log.last("rotor_at_limit")
        self.draw(np.asarray(state.x), np.asarray(state.R), x0, R0, attachment_world(x0, R0, a.rho), ref_x, ref_R,
                  np.asarray(state.tension), a.plant.taut, a.plant.broken, path, wind, limit)

    def draw(self, x, R, x0, R0, attach, ref_x, ref_R, tension, taut=None, broken=None, path=None, wind=None,
             rotor_limit=None) -> None:
        """One frame from arrays: quadrotor poses (n, 3) and (n, 3, 3), payload pose, attachment
        points (n, 3), reference pose, tensions (n,), the optional taut/broken flags (n,), the
        flown path (m, 3) (None: left as it is), the wind at each quadrotor then the payload
        (n + 1, 3) m/s, and each rotor's speed limit flag (n, 4): +1 top, -1 bottom, 0 inside."""
        n = self._n
        with self.server.atomic():
            for i in range(n):
                self.quads[i].position = x[i]
                self.quads[i].wxyz = quat_wxyz_from_matrix(R[i])
            self.payload.position = x0
            self.payload.wxyz = quat_wxyz_from_matrix(R0)
            if self.ghost is not None:
                self.ghost.position = ref_x
                self.ghost.wxyz = quat_wxyz_from_matrix(ref_R)
            self.cables.points = cable_segments(x, attach, broken).astype(np.float32)
            colours = tension_colors(tension, self._tension_scale, taut)
            if self.is_ghost:  # lighter, so the first run's cables read first
                colours = (255 - (255 - colours.astype(np.int16)) // 2).astype(np.uint8)
            self.cables.colors = colours
            if path is not None:
                self.path.points = _segments(np.asarray(path))
            if wind is not None:
                starts = np.vstack([x[:n], x0[None, :]])
                self.wind.points = np.stack([starts, starts + WIND_M_PER_MPS * np.asarray(wind)[: n + 1]],
                                            axis=1).astype(np.float32)
                if not self.wind.visible:
                    self.wind.visible = True
            if rotor_limit is not None:
                for i in range(n):
                    for j, rgb in enumerate(rotor_colours(rotor_limit[i], True)):
                        if self._rotor_rgb[i][j] != rgb:  # sent only when a rotor meets or leaves a limit
                            self.rotors[i][j].color = rgb
                            self._rotor_rgb[i][j] = rgb
        self.frames += 1
