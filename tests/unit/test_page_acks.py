"""Frame acknowledgements (web/acks.py): the next scene waits for every page's answer to the last,
or WAIT_S; a page gone paces nothing. Fake pages answer when the test lets them, on a fake clock."""

import threading

import pytest

from web.acks import KEY, WAIT_S, PageAcks

ANSWER_S = 5.0  # how long a test waits for a page's thread: generous, only a hung thread reaches it


class FakePage:
    """A page that answers each read of KEY when `answer()` lets it (or raises `fail` when set)."""

    def __init__(self, client_id: int):
        self.client_id = client_id
        self.local_storage = self
        self.asked = threading.Semaphore(0)  # one release per read received
        self._go = threading.Semaphore(0)
        self.fail: Exception | None = None

    def get_item(self, key: str, timeout: float | None = None) -> str | None:
        assert key == KEY
        self.asked.release()
        self._go.acquire()
        if self.fail is not None:
            raise self.fail
        return None

    def answer(self, fail: Exception | None = None) -> None:
        self.fail = fail
        self._go.release()


class Clock:
    def __init__(self):
        self.t = 100.0

    def __call__(self) -> float:
        return self.t


class Acks(PageAcks):
    """PageAcks on a fake clock, counting its acknowledgements."""

    def __init__(self):
        self.clock_, self.answered = Clock(), threading.Semaphore(0)
        super().__init__(on_ack=self.answered.release, clock=self.clock_)


@pytest.fixture
def acks():
    return Acks()


def _asked(page: FakePage) -> None:
    assert page.asked.acquire(timeout=ANSWER_S), "the page was never asked"


def test_the_next_scene_waits_for_every_pages_answer(acks):
    assert acks.ready()  # no page: nothing to wait for
    fast, slow = FakePage(1), FakePage(2)
    acks.add(fast)
    acks.add(slow)
    assert acks.ready()  # nothing sent yet
    acks.frame_sent()
    _asked(fast), _asked(slow)
    assert not acks.ready()
    acks.clock_.t += 0.2
    fast.answer()
    assert acks.answered.acquire(timeout=ANSWER_S)
    assert not acks.ready()  # the slow page has not drawn it yet
    acks.frame_sent()  # a scene sent meanwhile (after WAIT_S) asks the fast page again, not the slow one twice
    _asked(fast)
    assert not slow.asked.acquire(timeout=0.05)
    acks.clock_.t += 0.1
    slow.answer(), fast.answer()
    for _ in range(2):
        assert acks.answered.acquire(timeout=ANSWER_S)
    assert acks.ready()
    # Round trips on the page's own clock: fast 0.2 s, slow 0.3 s; the slowest is reported.
    assert acks.slowest_round_trip_s() == pytest.approx(0.3)


def test_a_page_that_does_not_answer_is_waited_for_no_longer_than_wait_s(acks):
    page = FakePage(1)
    acks.add(page)
    acks.frame_sent()
    _asked(page)
    acks.clock_.t += WAIT_S * 0.99
    assert not acks.ready()
    acks.clock_.t += WAIT_S * 0.02
    assert acks.ready()
    acks.frame_sent()  # sent without the answer: the next one waits WAIT_S again, and no second read is asked
    assert not acks.ready() and not page.asked.acquire(timeout=0.05)
    acks.clock_.t += WAIT_S
    assert acks.ready()
    page.answer()


def test_a_page_gone_paces_nothing(acks):
    left, broken = FakePage(1), FakePage(2)
    acks.add(left)
    acks.add(broken)
    acks.frame_sent()
    _asked(left), _asked(broken)
    acks.remove(left.client_id)  # Viser's disconnect callback
    broken.answer(RuntimeError("localStorage request failed: the client disconnected"))  # its read failing
    assert acks.answered.acquire(timeout=0.5) is False  # no acknowledgement came from either
    assert _eventually(lambda: acks.pages() == 0)
    assert acks.ready() and acks.slowest_round_trip_s() is None
    left.answer()


def _eventually(cond) -> bool:
    done = threading.Event()
    for _ in range(int(ANSWER_S / 0.01)):
        if cond():
            return True
        done.wait(0.01)
    return False
