"""The one decorator for compiled code: numba's `njit` with its on-disk cache.

The per-step path (plant read-out arithmetic, the control levels, the divergence check, the log row)
is compiled, because one CPython call on a 3-vector costs about a microsecond, more than the
arithmetic inside it (docs/results/performance.md). The first run compiles and caches; later runs, and
sweep worker processes, load the cache. With NUMBA_DISABLE_JIT=1 the same source runs as plain
Python and numpy: that is the readable reference for debugging, and what the kernel tests compare
the compiled code against.

numba keys a cached kernel on its own file only, so a kernel that calls into another module (the
controller's `control_step` calls `first_level`) would keep running stale code after an edit of
the callee. The cache therefore lives in a folder named by a hash of every source file of the
package that holds compiled code, `.numba_cache/<hash>` beside it: an edit of any of them compiles
every kernel afresh; other files (the CLI, the reports) can change without a compile. A
NUMBA_CACHE_DIR set by the user is left as it is.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

import numba
from numba import njit

PACKAGE = Path(__file__).resolve().parents[1]  # sandbox/


def source_hash() -> str:
    """A short hash of the names and contents of the package's .py files that hold compiled code."""
    digest = hashlib.sha256()
    for path in sorted(PACKAGE.rglob("*.py")):
        text = path.read_bytes()
        if b"@jit" in text or b"njit" in text:
            digest.update(str(path.relative_to(PACKAGE)).encode())
            digest.update(text)
    return digest.hexdigest()[:16]


if not os.environ.get("NUMBA_CACHE_DIR"):
    # numba.config fills its settings in as module globals at import: mypy sees no CACHE_DIR.
    numba.config.CACHE_DIR = str(PACKAGE.parent / ".numba_cache" / source_hash())  # type: ignore[attr-defined]

jit = njit(cache=True)
