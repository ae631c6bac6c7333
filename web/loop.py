"""A background loop: one daemon thread that calls a function over and over until stopped.

The live app's simulation thread and the replay's playback thread are both this. The function
returns how long to wait before its next call (0: at once); `wake` cuts that wait short, so a
GUI callback that queued something is served without waiting out the period. `stop` ends the
loop after the call in progress and joins the thread.
"""

from __future__ import annotations

import threading
from typing import Callable

JOIN_S = 5.0  # how long `stop` waits for the call in progress (a frame takes milliseconds)


class Loop:
    def __init__(self, name: str, tick: Callable[[], float],
                 on_error: Callable[[Exception], float] | None = None):
        """tick() -> seconds to wait before the next call. on_error(exc) -> seconds to wait before
        calling tick again; without it an exception from tick ends the thread (with its traceback)."""
        self.name = name
        self.tick = tick
        self.on_error = on_error
        self._wake = threading.Event()
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None

    def start(self) -> "Loop":
        self._thread = threading.Thread(target=self._run, name=self.name, daemon=True)
        self._thread.start()
        return self

    def wake(self) -> None:
        self._wake.set()

    def is_alive(self) -> bool:
        return self._thread is not None and self._thread.is_alive()

    def stop(self) -> None:
        """Ask the loop to end, wake it, and wait for the thread (a loop never started: nothing to do)."""
        self._stop.set()
        self._wake.set()
        if self._thread is not None:
            self._thread.join(timeout=JOIN_S)

    def _run(self) -> None:
        while not self._stop.is_set():
            try:
                wait_s = self.tick()
            except Exception as exc:
                if self.on_error is None:
                    raise
                wait_s = self.on_error(exc)
            if wait_s > 0 and not self._stop.is_set():
                self._wake.wait(wait_s)
                self._wake.clear()


def run_until_interrupted(app, poll: Callable[[], None] | None = None, poll_s: float = 0.1) -> int:
    """The main thread of `sandbox serve`, while the loops run: wait (calling poll every poll_s)
    until Ctrl-C or SIGTERM (`kill` stops it as cleanly as Ctrl-C), then stop the app."""
    import signal
    import time

    def _terminate(_signum, _frame):
        raise KeyboardInterrupt

    signal.signal(signal.SIGTERM, _terminate)
    try:
        while True:
            time.sleep(poll_s)
            if poll is not None:
                poll()
    except KeyboardInterrupt:
        pass
    finally:
        app.stop()
    return 0
