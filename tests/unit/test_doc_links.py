"""Every relative link of the docs and the README leads to a file, every `docs/...` path written
anywhere in the repository names a file, and every `docs/<page>.md#<anchor>` names a heading of that
page (GitHub's anchors: lower case, punctuation dropped, spaces to hyphens)."""

import re
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
LINK = re.compile(r"\]\(([^)\s#]*)(#[^)\s]*)?\)")
DOC_PATH = re.compile(r"docs/[\w./-]+\.(?:md|png)(#[\w-]+)?")


def anchor(heading):
    text = re.sub(r"[^\w\- ]", "", heading.strip().lower())
    return text.replace(" ", "-")


def anchors(page):
    found, in_code = set(), False
    for line in page.read_text().splitlines():
        in_code ^= line.startswith("```")
        if not in_code and line.startswith("#"):
            found.add(anchor(line.lstrip("#")))
    return found


def tracked():
    names = subprocess.run(["git", "ls-files"], cwd=REPO, capture_output=True, text=True).stdout.split()
    return [REPO / n for n in names if n.endswith((".md", ".py", ".yaml", ".yml", ".toml")) or n == "Makefile"]


def test_anchor_rule():
    assert anchor(" A4: the upper bound of Eqs. 9 and 10") == "a4-the-upper-bound-of-eqs-9-and-10"
    assert anchor("Atlas: `sandbox serve --atlas DIR`") == "atlas-sandbox-serve---atlas-dir"


@pytest.mark.parametrize("page", [REPO / "README.md", *sorted((REPO / "docs").rglob("*.md"))],
                         ids=lambda p: str(p.relative_to(REPO)))
def test_relative_links_resolve(page):
    broken = []
    for target, fragment in LINK.findall(page.read_text()):
        if target.startswith(("http:", "https:", "mailto:")):
            continue
        path = (page.parent / target) if target else page
        if not path.exists():
            broken.append(target)
        elif fragment and path.suffix == ".md" and fragment[1:] not in anchors(path):
            broken.append(target + fragment)
    assert not broken, broken


def test_docs_paths_written_in_the_repository_exist():
    broken = []
    for path in tracked():
        if not path.exists():
            continue
        for m in DOC_PATH.finditer(path.read_text()):
            target, fragment = m[0].split("#")[0], m[1]
            if not (REPO / target).exists():
                broken.append(f"{path.relative_to(REPO)}: {m[0]}")
            elif fragment and fragment[1:] not in anchors(REPO / target):
                broken.append(f"{path.relative_to(REPO)}: {m[0]}")
    assert not broken, broken
