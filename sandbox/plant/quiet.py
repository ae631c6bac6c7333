"""Silence text that Bullet prints from C straight to file descriptors 1 and 2."""

from __future__ import annotations

import contextlib
import ctypes
import os
import sys

_libc = ctypes.CDLL(None)


@contextlib.contextmanager
def quiet_native_stdout():
    """Bullet prints banners ("build time", "switched solver") from C, which would tear a progress bar
    or a JSON output apart. Point fds 1 and 2 at /dev/null meanwhile; C's buffers are flushed before
    they are restored, or the text would come out later anyway."""
    try:
        saved = {fd: os.dup(fd) for fd in (1, 2)}
    except OSError:  # a descriptor is closed: nothing to protect
        yield
        return
    sys.stdout.flush()
    sys.stderr.flush()
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        for fd in saved:
            os.dup2(devnull, fd)
        yield
    finally:
        _libc.fflush(None)
        for fd, copy in saved.items():
            os.dup2(copy, fd)
            os.close(copy)
        os.close(devnull)
