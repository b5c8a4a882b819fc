"""Rule docs: docs/refresh.py over this folder's finished run, the wall time from its log."""

import importlib.util
from pathlib import Path

from auvpaper.io import redirect_output
from auvpaper.pipeline.schedule import run_wall

root = Path(".").resolve()
with redirect_output(snakemake.log[0]):
    spec = importlib.util.spec_from_file_location("refresh", root / "docs" / "refresh.py")
    refresh = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(refresh)
    wall = run_wall(root)
    print(f"refreshing README.md and docs/ from {root}; the run's wall time {wall}")
    refresh.refresh(root, root, wall=f"{wall} (`snakemake` alone, from its log)")
