"""Each test is marked with the group its folder names (tests/unit, tests/integration, tests/browser),
so `pytest -m unit` runs one group; the markers are declared in pyproject.toml. Shared helpers live
in tests/support, which holds no tests."""

from pathlib import Path

import pytest

GROUPS = ("unit", "integration", "browser")
TESTS = Path(__file__).resolve().parent


def pytest_collection_modifyitems(config, items):
    for item in items:
        path = Path(item.path).resolve()
        if not path.is_relative_to(TESTS):
            continue  # a file named on the command line from outside tests/
        group = path.relative_to(TESTS).parts[0]
        if group not in GROUPS:
            raise pytest.UsageError(f"{item.nodeid}: a test belongs in one of tests/{{{','.join(GROUPS)}}}/")
        item.add_marker(group)
