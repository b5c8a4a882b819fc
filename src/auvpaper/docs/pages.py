"""The pages' side of the generated docs: which run a block came from (its first line), what
docs/ copies of a run (``shown``: what the pages show under docs/run/), and writing the blocks
between their ``<!-- BEGIN name -->`` and ``<!-- END name -->`` markers in README.md and
docs/*.md."""

from __future__ import annotations

import json
import re
import subprocess
from datetime import UTC, datetime
from pathlib import Path

from auvpaper.data.commits import recorded_commit
from auvpaper.docs.blocks import WORKFLOW, cpu_of
from auvpaper.io import atomic_path, write_text

RUN = "run"  # docs/run/ mirrors a run's folder: docs/run/<path> is a copy of the run's <path>
_LINK = re.compile(r"\]\(([^)#\s]+)")


def shown(root: Path) -> list[str]:
    """The files of a run that root's pages show or link (images and links into docs/run/), as
    paths in the run's folder: what `snakemake docs` copies, read from the pages themselves."""
    run = (root / "docs" / RUN).resolve()
    found = {target.relative_to(run).as_posix() for page in pages_of(root)
             for link in _LINK.findall(page.read_text())
             if (target := (page.parent / link).resolve()).is_relative_to(run)}
    return sorted(found)


WORKFLOW_FILES = ("Snakefile", "config.yaml", "workflow")  # what the workflow's blocks describe


def workflow_commit(folder: Path) -> str:
    """The last commit that changed the workflow's files (``WORKFLOW_FILES``), short; "unknown
    commit" outside a git checkout. Not the checkout's HEAD: committing the docs it wrote moves
    HEAD, and a second `snakemake docs` would then rewrite the workflow's blocks."""
    out = subprocess.run(["git", "log", "-1", "--format=%h", "--abbrev=7", "--", *WORKFLOW_FILES],
                         cwd=folder, capture_output=True, text=True)
    commit = out.stdout.strip()
    return commit if out.returncode == 0 and commit else "unknown commit"


def provenance(run: Path, target: str, inputs: list[Path]) -> str:
    """A block's first line: the run it came from (commit, CPU, date). The default run's: the
    commit its evaluation's newest HDF5 file records, CPU and date from its own record
    (results/reference.json); a target's, the commit its newest HDF5 file records and its
    newest input's date; the workflow's blocks, the last commit that changed it."""
    if target == WORKFLOW:
        return f"*From the workflow of {_commit(workflow_commit(run))}.*"
    reference = run / "results/reference.json"
    about = json.loads(reference.read_text())["about"] if reference.exists() else None
    if target == "all" and about is not None:  # the commit its episodes were played at
        commit = recorded_commit(run / "results/eval")
        commit = about["commit"] if commit.startswith("unknown") else commit
        cpu, date = about["cpu"], about["date"]
    else:
        # the folders of the target's own files (not their common parent, nor results/ for
        # the default run's record every block reads: a target's files beside the variants'
        # would name the newest run of any of them)
        top = run / "results"
        folders = {p.parent for p in inputs if p.is_relative_to(top) and p.parent != top}
        commit = recorded_commit(*sorted(folders or {top}))
        cpu = about["cpu"] if about else cpu_of(run)  # the machine, named as its record does
        newest = max((p.stat().st_mtime for p in inputs if p.exists()), default=0.0)
        date = datetime.fromtimestamp(newest, UTC).date().isoformat()
    return f"*From the run of {_commit(commit)} on {cpu}, {date}.*"


def _commit(commit: str) -> str:
    """A commit in words: "commit abc1234", or "an unknown commit"."""
    return "an unknown commit" if commit.startswith("unknown") else f"commit {commit}"


def marked(name: str) -> re.Pattern:
    """Block ``name`` between its markers in a page."""
    return re.compile(f"(<!-- BEGIN {name} -->\n).*?(<!-- END {name} -->)", re.S)


def write_block(page: str, name: str, text: str) -> str:
    """``page`` with block ``name``'s text replaced by ``text``."""
    pattern = marked(name)
    if not pattern.search(page):
        raise SystemExit(f"no block {name} in the page")
    return pattern.sub(lambda m: m.group(1) + text.rstrip() + "\n" + m.group(2), page)


def pages_of(root: Path) -> list[Path]:
    """The pages that hold generated blocks: README.md and docs/*.md (those there are: a copy
    of the workflow alone has none)."""
    return [p for p in (root / "README.md", *sorted((root / "docs").glob("*.md"))) if p.exists()]


def write_pages(root: Path, blocks: dict[str, str], copies: dict[str, Path]) -> None:
    """Write each block's text (``blocks``, by name) into the one page of root's that holds
    its markers, and each copy (``copies``: path under docs/ -> the file) into docs/; every
    page and copy written to a temporary file first, then renamed."""
    docs = root / "docs"
    for copy, source in copies.items():
        with atomic_path(docs / copy) as tmp:
            tmp.write_bytes(source.read_bytes())
    pages = {path: path.read_text() for path in pages_of(root)}
    for name, text in blocks.items():  # each block lives in one page: the README or a docs page
        holders = [path for path, page in pages.items() if f"<!-- BEGIN {name} -->" in page]
        if len(holders) != 1:
            raise SystemExit(f"block {name} is in {len(holders)} pages, not one")
        pages[holders[0]] = write_block(pages[holders[0]], name, text)
    if "rulegraph" in blocks:  # the chart's source beside the page that shows it
        chart = re.search(r"```mermaid\n(.*?)\n```", blocks["rulegraph"], re.S)
        if chart:
            write_text(docs / "rulegraph.mmd", chart.group(1) + "\n")
    for path, page in pages.items():
        if page != path.read_text():
            write_text(path, page)

