"""Frame acknowledgements: the server sends a new scene only when every page has applied the last one,
so a page that draws slowly (software WebGL, a loaded laptop) never holds a queue of stale scene
updates in front of its own input events, and a fast page still gets the frame loop's full rate.

The acknowledgement is a round trip through Viser's public `ClientHandle.local_storage.get_item`:
Viser's page applies the messages it receives in its render loop, in order, and answers the read
when it applies it, so the answer comes once the page has taken in what was sent before it (to
within one frame: the scene is broadcast and the read goes on the page's own channel, two streams
that are each in order). A page's thread asks after each scene sent (`frame_sent`) and records
the answer; `ready` says whether the next scene may go.

A page that has not answered within WAIT_S is sent the next scene anyway and waited for WAIT_S
again: a stuck page gets a scene every WAIT_S, and slows the others to that rate at worst. A page
that has gone is dropped (`remove`, or its read failing). Nothing here imports Viser: a page is any object
with `client_id` and `local_storage.get_item(key, timeout=...)`.
"""

from __future__ import annotations

import threading
import time
from dataclasses import dataclass, field
from typing import Callable, Protocol

KEY = "sandbox-frame-ack"  # the key read (never written: the answer is None, only its arrival counts)
WAIT_S = 0.5  # the longest the scene waits for a page's acknowledgement
READ_TIMEOUT_S = 10.0  # a read unanswered this long is given up and asked again
ROUND_TRIPS_KEPT = 20  # the round trips a page's figure is the median of


class Storage(Protocol):
    def get_item(self, key: str, timeout: float | None = None) -> str | None: ...


class Client(Protocol):
    """What a page is to this module (Viser's ClientHandle is one)."""

    @property
    def client_id(self) -> int: ...

    @property
    def local_storage(self) -> Storage: ...


@dataclass
class _Page:
    client: Client
    asked: threading.Event = field(default_factory=threading.Event)  # a scene went: ask this page
    waiting_since: float | None = None  # wall time of the scene not yet acknowledged
    round_trips: list[float] = field(default_factory=list)
    gone: bool = False


class PageAcks:
    def __init__(self, on_ack: Callable[[], None] | None = None, clock: Callable[[], float] = time.perf_counter):
        """on_ack(): called (from a page's thread) at each acknowledgement, to wake the frame loop."""
        self.on_ack = on_ack
        self.clock = clock
        self._pages: dict[int, _Page] = {}
        self._lock = threading.Lock()

    def add(self, client: Client) -> None:
        """A page connected: from its first acknowledgement on, the scene waits for it."""
        page = _Page(client)
        with self._lock:
            self._pages[client.client_id] = page
        threading.Thread(target=self._serve, args=(page,), name=f"acks-{client.client_id}", daemon=True).start()

    def remove(self, client_id: int) -> None:
        with self._lock:
            page = self._pages.pop(client_id, None)
        if page is not None:
            page.gone = True
            page.asked.set()

    def frame_sent(self) -> None:
        """A scene went to every page: each page not already asked is asked to acknowledge it (a
        page still asked keeps its one read outstanding: its answer covers this scene too)."""
        now = self.clock()
        with self._lock:
            for page in self._pages.values():
                if page.waiting_since is None:
                    page.waiting_since = now
                    page.asked.set()
                elif now - page.waiting_since >= WAIT_S:
                    page.waiting_since = now  # sent without its answer: the next waits WAIT_S again

    def ready(self) -> bool:
        """True when the next scene may go: every page has acknowledged, or waited past WAIT_S."""
        now = self.clock()
        with self._lock:
            return all(p.waiting_since is None or now - p.waiting_since >= WAIT_S for p in self._pages.values())

    def pages(self) -> int:
        with self._lock:
            return len(self._pages)

    def slowest_round_trip_s(self) -> float | None:
        """The slowest page's median round trip over its last acknowledgements (None: no answer yet)."""
        with self._lock:
            medians = [sorted(p.round_trips)[len(p.round_trips) // 2] for p in self._pages.values() if p.round_trips]
        return max(medians) if medians else None

    def _serve(self, page: _Page) -> None:
        """A page's thread: after each scene sent, read the key and record when the answer came."""
        while True:
            page.asked.wait()
            page.asked.clear()
            if page.gone:
                return
            start = self.clock()
            try:
                page.client.local_storage.get_item(KEY, timeout=READ_TIMEOUT_S)
            except TimeoutError:
                pass  # unanswered: the scene has gone on without it (WAIT_S); ask again after the next
            except RuntimeError:  # the page disconnected (or its browser refuses local storage)
                self.remove(page.client.client_id)
                return
            else:
                page.round_trips = (page.round_trips + [self.clock() - start])[-ROUND_TRIPS_KEPT:]
            with self._lock:
                page.waiting_since = None
            if self.on_ack is not None:
                self.on_ack()
