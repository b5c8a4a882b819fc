"""Every relative link of the README, the changelog and docs/ names a file that exists and, with
an anchor, a heading of that file (GitHub's slugs): pages move, links must follow."""

import re

import pytest

from conftest import ROOT

PAGES = [ROOT / "README.md", ROOT / "CHANGELOG.md", *sorted((ROOT / "docs").glob("*.md"))]
LINK = re.compile(r"\]\(([^)\s]+)\)")


def slug(heading: str) -> str:
    """GitHub's anchor of a heading: lower case, punctuation dropped, spaces to hyphens."""
    text = re.sub(r"[^\w\- ]", "", heading.strip().lower())
    return text.replace(" ", "-")


def anchors(path) -> set[str]:
    text = re.sub(r"```.*?```", "", path.read_text(), flags=re.S)
    return {slug(m) for m in re.findall(r"^#+ (.+)$", text, flags=re.M)}


def test_slugs_are_githubs():
    assert slug("What OpenBLAS's kernels move") == "what-openblass-kernels-move"
    assert slug("Where the paper's 43 % could come from") == "where-the-papers-43--could-come-from"
    assert slug("Mixed precision built: `training.matmul` (2026-12-21, commit 1a3c1db)") == (
        "mixed-precision-built-trainingmatmul-2026-12-21-commit-1a3c1db")


@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.relative_to(ROOT).as_posix())
def test_every_relative_link_resolves(page):
    bad = []
    for target in LINK.findall(re.sub(r"```.*?```", "", page.read_text(), flags=re.S)):
        if re.match(r"^[a-z]+:", target) or target.startswith("mailto:"):
            continue  # a URL
        file, _, anchor = target.partition("#")
        path = (page.parent / file).resolve() if file else page
        if not path.exists():
            where = path.relative_to(ROOT) if ROOT in path.parents else path
            bad.append(f"{target}: no file {where}")
        elif anchor and path.suffix == ".md" and anchor not in anchors(path):
            bad.append(f"{target}: no heading #{anchor} in {path.name}")
    assert not bad, "\n".join(bad)
