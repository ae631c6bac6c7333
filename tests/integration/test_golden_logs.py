"""Behaviour pinned bit for bit: every shipped scenario, both controllers, 2 s, hashed channel by channel.

The hashes in tests/data/golden_logs.json are written from the repository root by
`python -m tests.integration.test_golden_logs --write`, from a commit whose behaviour was checked
(docs/results/reproduction.md). A refactor that means to change
nothing must leave every hash as it is; a change of behaviour rewrites the file in the same commit,
and says why in its message. The hash covers the logged channels (names, shapes, float64 bytes),
not the metadata, so a new scenario field does not count as a change of behaviour.
"""

from __future__ import annotations

import hashlib
import json
import sys

import numpy as np
import pytest
from tests.support.paths import REPO

GOLDEN = REPO / "tests" / "data" / "golden_logs.json"
CONTROLLERS = ("baseline", "adaptive_neuro")
DURATION_S = 2.0


def scenario_names() -> list[str]:
    return sorted(p.stem for p in (REPO / "scenarios").glob("*.yaml"))


def fingerprint(scenario: str, controller: str) -> str:
    from sandbox.api import simulate

    _, runner = simulate(REPO / "scenarios" / f"{scenario}.yaml", controller=controller, duration=DURATION_S)
    digest = hashlib.sha256()
    for name, array in sorted(runner.log.channels().items()):
        array = np.ascontiguousarray(array, dtype=np.float64)
        digest.update(f"{name}{array.shape}".encode())
        digest.update(array.tobytes())
    return digest.hexdigest()


@pytest.mark.integration
@pytest.mark.parametrize("controller", CONTROLLERS)
@pytest.mark.parametrize("scenario", scenario_names())
def test_log_is_bit_identical_to_the_pinned_one(scenario, controller):
    pinned = json.loads(GOLDEN.read_text())
    key = f"{scenario}/{controller}"
    assert key in pinned, f"{key} has no pinned hash: run `python -m tests.integration.test_golden_logs --write`"
    assert fingerprint(scenario, controller) == pinned[key]


if __name__ == "__main__":
    if "--write" not in sys.argv:
        sys.exit("usage: python -m tests.integration.test_golden_logs --write (from the repository root)")
    hashes = {f"{s}/{c}": fingerprint(s, c) for s in scenario_names() for c in CONTROLLERS}
    GOLDEN.write_text(json.dumps(hashes, indent=1, sort_keys=True) + "\n")
    print(f"wrote {len(hashes)} hashes to {GOLDEN.relative_to(REPO)}")
