"""The repository's folders as the tests see them, whichever folder a test file sits in."""

from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
SCENARIOS = REPO / "scenarios"
