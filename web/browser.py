"""Headless Chromium for the browser test and `sandbox bench --web`: Debian's /usr/bin/chromium driven
by the playwright python package (no `playwright install`: no browser is downloaded)."""

from __future__ import annotations

import os
import shutil
import tempfile
from contextlib import contextmanager
from pathlib import Path

CHROMIUM = "/usr/bin/chromium"
CHROMIUM_ARGS = ["--no-sandbox", "--disable-gpu", "--disable-background-networking", "--disable-component-update",
                 "--disable-quic", "--no-first-run", "--disable-sync"]
VIEWPORT = {"width": 1200, "height": 760}


def missing() -> list[str]:
    """What is not installed, each with how to install it; [] when the browser can run."""
    out = []
    if not os.access(CHROMIUM, os.X_OK):
        out.append(f"{CHROMIUM} (apt-get install -y chromium)")
    try:
        import playwright.sync_api  # noqa: F401
    except ImportError:
        out.append("the playwright python package (pip install playwright; no `playwright install` needed)")
    return out


def launch(pw, user_data_dir: str | Path, viewport: dict | None = None):
    """A headless persistent context on a fresh profile folder, from a started `sync_playwright()`."""
    return pw.chromium.launch_persistent_context(str(user_data_dir), executable_path=CHROMIUM, headless=True,
                                                 args=CHROMIUM_ARGS, viewport=viewport or VIEWPORT)


@contextmanager
def headless_chromium(user_data_dir: str | Path | None = None, viewport: dict | None = None):
    """`with headless_chromium() as ctx: page = ctx.new_page()`; the profile is a new temporary
    folder (removed afterwards) unless one is given."""
    from playwright.sync_api import sync_playwright

    tmp = None
    if user_data_dir is None:
        user_data_dir = tmp = tempfile.mkdtemp(prefix="sandbox-chromium-")
    try:
        with sync_playwright() as pw:
            ctx = launch(pw, user_data_dir, viewport)
            try:
                yield ctx
            finally:
                ctx.close()
    finally:
        if tmp is not None:
            shutil.rmtree(tmp, ignore_errors=True)
