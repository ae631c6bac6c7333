"""The half of a session (web/session.py) that any thread may call: check a value, then queue it.

A GUI callback (Viser's pool), a test or the benchmark calls these. A value out of range, or text
that is not a number, is refused at once with one line naming the control and the allowed values
(ValueError), and nothing is queued; an accepted one waits in the queue for the simulating thread,
which applies it at the next control-step boundary. The checks read the session's `knobs` and
`scenarios`, which only the simulating thread replaces (at a rebuild).
"""

from __future__ import annotations

import threading
import time
from collections import deque
from concurrent.futures import Future
from pathlib import Path
from typing import Any, Callable

from web.notices import Notices
from web.settings import AMPLITUDE, SPEEDS, Knob, check_controller

LATENCY_KEEP = 200  # payload-mass changes whose queue -> plant latency is kept (log line, benchmark)


class Commands:
    # What the checks read, set by the session (web/session.py) and replaced at a rebuild:
    knobs: dict[str, Knob]  # the live controls by key
    notices: Notices  # where a refusal is shown
    scenarios: dict[str, Path]  # the scenario files by name

    def __init__(self):
        self.lock = threading.RLock()  # the runners and the plants: held by whoever simulates
        self._qlock = threading.Lock()
        self._queue: list[tuple[str, Any, float, int]] = []  # the value's type is the kind's
        self.on_queued: Callable[[], None] | None = None  # wakes the simulating thread
        self.mass_latency_s: deque = deque(maxlen=LATENCY_KEEP)  # wall time from queued to applied
        self.mass_latency_steps: deque = deque(maxlen=LATENCY_KEEP)  # control steps made meanwhile
        self.steps_made = 0  # control steps of the runs so far, over every rebuild (the session counts)

    def _put(self, kind: str, value=None) -> None:
        with self._qlock:
            self._queue.append((kind, value, time.perf_counter(), self.steps_made))
        if self.on_queued is not None:
            self.on_queued()

    def take_commands(self) -> list[tuple[str, Any, float, int]]:
        """Everything queued so far, oldest first: (kind, value, perf_counter and steps_made when queued)."""
        with self._qlock:
            cmds, self._queue = self._queue, []
        return cmds

    def set_knob(self, key: str, value) -> float:
        """A live control by key (`self.knobs`): ValueError at once, one line naming the control and
        the allowed values, for a value out of range or not a number; nothing is queued then."""
        knob = self.knobs.get(key)
        if knob is None:
            raise ValueError(f"unknown control '{key}'; allowed: {', '.join(self.knobs)}")
        value = knob.check(value)
        self._put("knob", (key, value))
        return value

    def submit(self, key: str, text) -> str | None:
        """What a box does on Enter: queue the value, or keep the refusal for beside the box (returned)."""
        try:
            self.set_knob(key, text)
        except ValueError as exc:
            self.notices.error(key, str(exc))
            return str(exc)
        self.notices.clear_error(key)
        return None

    def set_payload_mass(self, kg) -> float:
        return self.set_knob("payload_mass", kg)

    def set_tunable(self, name: str, value) -> float:
        return self.set_knob(f"tunable:{name}", value)

    def set_disturbance(self, amplitude=None, payload_force: bool | None = None,
                        payload_moment: bool | None = None, quads: bool | None = None) -> None:
        change = {}
        if amplitude is not None:
            change["amplitude"] = AMPLITUDE.check(amplitude)
        for key, v in (("payload_force", payload_force), ("payload_moment", payload_moment), ("quads", quads)):
            if v is not None:
                change[key] = bool(v)
        self._put("disturbance", change)

    def set_speed(self, speed) -> None:
        """A SPEEDS label ('x0.25' .. 'x4', 'max')."""
        if speed not in SPEEDS:
            raise ValueError(f"unknown speed {speed!r}; allowed: {', '.join(SPEEDS)}")
        self._put("speed", speed)

    def set_controller(self, name: str) -> None:
        self._put("controller", check_controller(name))

    def set_compare(self, name: str | None) -> None:
        """Run this controller side by side with the first (None or "none": one run)."""
        self._put("compare", None if name in (None, "none") else check_controller(name))

    def set_scenario(self, name: str) -> None:
        name = Path(name).stem
        if name not in self.scenarios:
            raise ValueError(f"unknown scenario '{name}'; allowed: {', '.join(self.scenarios)}")
        self._put("scenario", name)

    def open_cell(self, cell) -> None:
        """An atlas cell (web.atlas.Cell): its scenario, seed and controller, live."""
        self._put("cell", cell)

    def page_opened(self) -> None:
        """A page connected: a session waiting for its first page starts its runs."""
        self._put("page")

    def pause(self) -> None:
        self._put("pause", True)

    def resume(self) -> None:
        self._put("pause", False)

    def toggle_pause(self) -> None:
        self._put("pause", None)

    def step_once(self) -> None:
        self._put("step")

    def reset(self, keep: bool = False) -> None:
        """Rebuild the runs from the scenario (same scenario, controllers and cell): values back to
        it, or with keep=True the values changed live carried over to the new runs."""
        self._put("reset", bool(keep))

    def save_run(self, out_dir: str | Path | None = None) -> Future:
        """Save at the next step boundary; the Future gets the folder (one per controller inside it
        when two run side by side, as `sandbox compare` writes them)."""
        fut: Future = Future()
        self._put("save", (out_dir, fut))
        return fut
