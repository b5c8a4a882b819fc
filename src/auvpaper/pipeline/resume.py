"""Resume the pipeline after a crash: one command instead of ``--unlock`` plus a rerun.

A hard kill (power loss, ``kill -9``, an out-of-memory kill) leaves Snakemake's lock in
``.snakemake/locks`` (Snakemake 9 does not record who holds it, so it cannot tell a stale lock from
a live run and stops with "Directory cannot be locked"), the outputs of the jobs that were running
marked incomplete, and possibly the temporary files of ``auvpaper.io.atomic_path``. ``resume``
first makes sure that nothing of the old run is still at work in the directory (a Snakemake
process or job on this machine, or a Slurm job started there), then removes the lock and those
temporary files and reruns the pipeline with ``--rerun-incomplete``.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

# atomic_path's temporary files: "." + stem + "." + tempfile's 8 random characters + suffix
ATOMIC_TMP = re.compile(r"^\..+\.[a-z0-9_]{8}(\.[A-Za-z0-9]+)?$")
# the folders only the pipeline writes into
OUTPUT_DIRS = ("results", "figures")


class StillRunning(RuntimeError):
    """Something of the crashed run is still at work in the directory."""


def snakemake_processes(directory: Path) -> list[tuple[int, str]]:
    """Snakemake processes and job scripts (not this process or its ancestors) in ``directory``."""
    import psutil  # a dependency of snakemake

    directory = directory.resolve()
    mine = {os.getpid(), *(p.pid for p in psutil.Process().parents())}
    found = []
    for proc in psutil.process_iter(["pid", "cmdline", "cwd"]):
        info = proc.info
        cmdline = info.get("cmdline") or []
        if info["pid"] in mine or not info.get("cwd"):
            continue
        # snakemake itself, or a job's script that it started (.snakemake/scripts/tmp*.py)
        if not any(Path(part).name == "snakemake" or ".snakemake/scripts/" in part
                   for part in cmdline):
            continue
        if Path(info["cwd"]).resolve() == directory:
            found.append((info["pid"], " ".join(cmdline)))
    return found


def slurm_jobs(directory: Path) -> list[str]:
    """Your pending or running Slurm jobs whose working directory is ``directory`` (none if no
    Slurm answers)."""
    if shutil.which("squeue") is None:
        return []
    proc = subprocess.run(["squeue", "--me", "--noheader", "--format=%i %Z"],
                          capture_output=True, text=True, timeout=60)
    if proc.returncode != 0:
        return []
    directory = directory.resolve()
    jobs = []
    for line in proc.stdout.splitlines():
        job_id, _, workdir = line.strip().partition(" ")
        if workdir and Path(workdir).resolve() == directory:
            jobs.append(job_id)
    return jobs


def check_idle(directory: Path) -> None:
    """Raise StillRunning naming what of an earlier run is still at work in ``directory``."""
    procs = snakemake_processes(directory)
    if procs:
        listed = "; ".join(f"pid {pid}: {cmd}" for pid, cmd in procs)
        raise StillRunning(f"Snakemake is still running in {directory} ({listed}); "
                           "let it finish or stop it first")
    jobs = slurm_jobs(directory)
    if jobs:
        raise StillRunning(f"Slurm jobs started in {directory} are still queued or running "
                           f"({', '.join(jobs)}); wait for them or `scancel {' '.join(jobs)}`")


def stale_temporary_files(directory: Path) -> list[Path]:
    """Temporary files of atomic writes that a killed job left in the output folders."""
    found = []
    for name in OUTPUT_DIRS:
        root = directory / name
        if root.is_dir():
            found += [p for p in root.rglob(".*") if p.is_file() and ATOMIC_TMP.match(p.name)]
    return sorted(found)


def resume(directory: Path, snakemake_args: list[str], cores: str = "2") -> int:
    """Check, unlock, tidy and rerun; returns the rerun's exit code."""
    directory = Path(directory)
    check_idle(directory)
    snakemake = [sys.executable, "-m", "snakemake"]
    unlock = subprocess.run([*snakemake, "--unlock", *snakemake_args], cwd=directory,
                            capture_output=True, text=True)
    if unlock.returncode != 0:
        sys.stderr.write(unlock.stdout + unlock.stderr)
        return unlock.returncode
    for path in stale_temporary_files(directory):
        print(f"auvpaper resume: removing {path.relative_to(directory)} (left by a killed job)")
        path.unlink()
    run = subprocess.run([*snakemake, "--cores", cores, "--rerun-incomplete", *snakemake_args],
                         cwd=directory)
    return run.returncode
