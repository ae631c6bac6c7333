"""The pace of a live session: how fast simulated time goes against wall time, and the frame loop of
the simulation thread that keeps it.

`Pace` is the clock: the speed (x0.25 .. x4, or None: as fast as the machine goes), the anchor
(wall time, simulated time) the speed is measured from, each run's wall time spent running
(`RunClock`, for metrics.json), the real-time factor of the last second and the scene updates of
the last second. `FrameLoop` is what the simulation thread does each frame: apply the queued
commands, step the runs as far as the speed asks (within one frame's time), draw when a frame or a
plot refresh is due and every page has acknowledged the last scene (`Pace.acks`, web/acks.py),
publish the state. Neither knows Viser: drawing is a function handed in. The steps never wait for a
page: only the drawing does.
"""

from __future__ import annotations

import time
import traceback
from collections import deque
from typing import Callable

from web.acks import PageAcks
from web.loop import Loop

FRAME_S = 1.0 / 60.0  # scene refresh period (at most this often; >= 30 Hz left under CPU contention)
PLOT_S = 1.0 / 12.0
# When the simulation cannot keep up (two runs side by side on a loaded machine, or speed max), the
# scene and plots give way to it: drawing two scenes at 60 Hz costs about what stepping them does.
BEHIND_FRAME_S, BEHIND_PLOT_S = 1.0 / 30.0, 1.0 / 6.0
STATUS_S = 0.2  # the status line under the title: people read it, 5 Hz is plenty
FRAME_EARLY = 0.9  # a frame is due at 90 % of its period: the wait before it tends to wake a little late
# Control steps made between two looks at the frame deadline: a look costs about what a step does,
# and a frame overruns its deadline by at most this many steps.
STEP_CHUNK = 10
# Further behind the speed's schedule than this many wall seconds' worth of simulated time: the runs
# cannot keep up. The debt is dropped (the anchor moves to now) instead of being caught up in one
# burst that would freeze the page, and the real-time factor then shows the pace actually reached.
MAX_DEBT_WALL_S = 0.25
# Steps due = floor(time owed / dt), and a whole number of steps owed can come out a hair under it
# ((0.03 - 0.01) / 0.002 = 9.999...): without the margin that step would wait a frame.
STEP_ROUNDING = 1e-9
WINDOW_S = 1.0  # the real-time factor and the update rate are measured over the last second
RETRY_S = 0.1  # after an internal error: the pause before the loop tries again


class RunClock:
    """Wall time each run spent running (not paused, not ended): its metrics' wall_s, so that
    realtime_factor = t_end / wall_s is the speed the session actually ran at."""

    def __init__(self, n: int):
        self.wall = [0.0] * n
        self._last: float | None = None

    def tick(self, now: float, running: list[bool]) -> None:
        if self._last is not None:
            for i, on in enumerate(running):
                if on:
                    self.wall[i] += now - self._last
        self._last = now


class Pace:
    def __init__(self, speed: float | None = 1.0):
        self.speed = speed
        self.clock = RunClock(1)
        self._anchor = (time.perf_counter(), 0.0)
        self._rtf_window: deque = deque()  # (wall, simulated) at each publish
        self._frame_times: deque = deque()  # wall time of each scene update
        self.acks: PageAcks | None = None  # the pages' acknowledgements (a server's app sets them); None: no pacing

    def restart(self, runs: int, t: float) -> None:
        """A new set of runs: their clocks from zero, no history in the rates."""
        self.clock = RunClock(runs)
        self._rtf_window.clear()
        self._frame_times.clear()
        self.reanchor(t)

    def reanchor(self, t: float) -> None:
        """Measure the speed from now on (after a pause, a single step, a change of speed)."""
        self._anchor = (time.perf_counter(), t)

    def steps_due(self, now: float, t: float, dt: float) -> int:
        """Control steps the speed asks for at wall time `now`, the runs being at simulated time t."""
        speed = self.speed
        if speed is None:
            raise ValueError("steps_due needs a finite speed (at speed max the runs fill each frame)")
        wall0, t0 = self._anchor
        target = t0 + speed * (now - wall0)
        if target - t > MAX_DEBT_WALL_S * speed:
            self._anchor = (now, t)
            target = t
        return int((target - t) / dt + STEP_ROUNDING)

    def rtf(self, now: float, t: float) -> float:
        """Simulated seconds per wall second over the last second (t: the runs' time now)."""
        win = self._rtf_window
        win.append((now, t))
        while len(win) > 2 and now - win[0][0] > WINDOW_S:
            win.popleft()
        if len(win) > 1 and win[-1][0] > win[0][0]:
            return (win[-1][1] - win[0][1]) / (win[-1][0] - win[0][0])
        return 0.0

    def frame_drawn(self) -> None:
        self._frame_times.append(time.perf_counter())
        if self.acks is not None:
            self.acks.frame_sent()

    def pages_ready(self) -> bool:
        """May the next scene go? (Every page has acknowledged the last one, web/acks.py.)"""
        return self.acks is None or self.acks.ready()

    def page_round_trip_s(self) -> float | None:
        return None if self.acks is None else self.acks.slowest_round_trip_s()

    def updates_per_s(self, now: float) -> float:
        frames = self._frame_times
        while frames and now - frames[0] > WINDOW_S:
            frames.popleft()
        return float(len(frames))


class FrameLoop:
    """The simulation thread of a session (web/session.py). draw(with_path, plots) draws the scene
    (and the plots when asked), once every page has acknowledged the last (`Pace.pages_ready`);
    show_status(state) writes the status line. Without them it only steps and publishes, at the same
    frame rate."""

    def __init__(self, session, draw: Callable[[bool, bool], None] | None = None,
                 show_status: Callable[[object], None] | None = None):
        self.session = session
        self.draw = draw
        self.show_status = show_status
        self.thread = Loop("simulation", self.tick, self._failed)
        session.on_queued = self.thread.wake
        self._restart()

    def start(self) -> "FrameLoop":
        self.thread.start()
        return self

    def stop(self) -> None:
        self.thread.stop()

    def _restart(self) -> None:
        self.last_frame = self.last_plot = self.last_status = 0.0
        self.behind = False

    def tick(self) -> float:
        """One frame; returns the wait before the next (none while the runs are behind the speed)."""
        s = self.session
        frame_s, plot_s = (BEHIND_FRAME_S, BEHIND_PLOT_S) if self.behind else (FRAME_S, PLOT_S)
        s.apply_pending()
        with s.lock:
            start = time.perf_counter()
            s.pace.clock.tick(start, s.running())
            self.behind = self._step_frame(start) if any(s.running()) else False
            now = time.perf_counter()
            due = now - self.last_frame >= frame_s * FRAME_EARLY
            held = due and not s.pace.pages_ready()  # a page still drawing the last scene: the steps go on
            if due and not held:
                if self.draw is not None:
                    do_plot = now - self.last_plot >= plot_s
                    self.draw(do_plot, do_plot)
                    s.pace.frame_drawn()
                    if do_plot:
                        self.last_plot = now
                self.last_frame = now
            s.publish()
            if self.show_status is not None and now - self.last_status >= STATUS_S:
                self.show_status(s.state)
                self.last_status = now
        if self.behind:
            return 0.0
        # Held: the next look comes after a frame's time, or at once when the page answers (acks wake the loop).
        return FRAME_S if held else max(0.0, self.last_frame + FRAME_S - time.perf_counter())

    def _step_frame(self, start: float) -> bool:
        """Step the runs for at most one frame's time; True if they are still behind the speed."""
        s, pace = self.session, self.session.pace
        deadline = start + FRAME_S
        if pace.speed is None:  # as fast as it goes: fill the frame
            while time.perf_counter() < deadline and s.step_runs(STEP_CHUNK) == STEP_CHUNK:
                pass
            behind = True
        else:
            todo = pace.steps_due(start, s.clock_t(), s.runner.control_dt)
            while todo > 0 and time.perf_counter() < deadline:
                todo -= s.step_runs(min(todo, STEP_CHUNK)) or todo  # all runs ended: nothing more is due
            behind = todo > 0
        pace.clock.tick(time.perf_counter(), s.running())
        return behind

    def _failed(self, exc: Exception) -> float:
        """Keep serving: pause, and say what broke."""
        traceback.print_exc()
        self.session.halt(f"internal error (paused): {type(exc).__name__}: {exc}")
        self._restart()
        return RETRY_S
