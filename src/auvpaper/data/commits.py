"""The commit and date a folder's outputs were made at, as the files themselves record them
(not the checkout's today): what a block's first line and results/reference.json name."""

from __future__ import annotations

import json
from datetime import UTC, datetime
from pathlib import Path

UNKNOWN = "unknown commit"


def _records(folders: tuple[Path, ...]) -> list[Path]:
    """The HDF5 files (newest first), then the benchmark JSON files (newest first)."""
    found = {p for folder in folders for pattern in ("*.h5", "*.json")
             for p in Path(folder).rglob(pattern)}
    return sorted(found, key=lambda p: (p.suffix == ".h5", p.stat().st_mtime), reverse=True)


def recorded_commit(*folders: Path) -> str:
    """The commit a target's jobs ran at: the ``git_commit`` attribute of the newest HDF5 file
    under the folders (every demonstration and trace file records it), or else the newest
    benchmark JSON's (``auvpaper bench`` records it), whatever the folder's checkout is now;
    "unknown commit" if none records one."""
    import h5py

    for path in _records(folders):
        if path.suffix == ".h5":
            with h5py.File(path, "r") as f:
                commit = str(f.attrs.get("git_commit", "unknown"))
        else:
            commit = json_commit(path)
        if commit != "unknown":
            return commit[:7]
    return UNKNOWN


def recorded_date(folder: Path) -> str | None:
    """The UTC date of the newest HDF5 file under ``folder`` (when its episodes were played),
    None if it holds none."""
    newest = max((p.stat().st_mtime for p in Path(folder).rglob("*.h5")), default=None)
    return None if newest is None else datetime.fromtimestamp(newest, UTC).date().isoformat()


def json_commit(path: Path) -> str:
    """The ``git_commit`` a benchmark's JSON records (an object or a list of them)."""
    try:
        data = json.loads(Path(path).read_text())
    except (OSError, ValueError):
        return "unknown"
    rows = data if isinstance(data, list) else [data]
    return next((str(r["git_commit"]) for r in rows
                 if isinstance(r, dict) and r.get("git_commit")), "unknown")
