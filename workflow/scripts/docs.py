"""Rule docs: docs/refresh.py over this folder's finished run, the wall time from its log.

Input: the run's results/ and figures/ as the default target left them (read in place, not
declared: the rule never reruns the study). Config: all of it (the pages show every part).
"""

import auvpaper.pipeline.start  # noqa: F401  (first: the collector off while imports load)

import importlib.util
from pathlib import Path

from auvpaper.pipeline.reads import job_config
from auvpaper.pipeline.schedule import run_wall

root = Path(".").resolve()
with job_config(snakemake):
    spec = importlib.util.spec_from_file_location("refresh", root / "docs" / "refresh.py")
    refresh = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(refresh)
    wall = run_wall(root)
    print(f"refreshing README.md and docs/ from {root}; the run's wall time {wall}")
    refresh.refresh(root, root, wall=f"{wall} (`snakemake` alone, from its log)")
