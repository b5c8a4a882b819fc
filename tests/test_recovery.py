"""Crash recovery: a run killed with SIGKILL at a random point is finished by `auvpaper resume`,
with the results of an uninterrupted run (README "After a crash")."""

import json
import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

import h5py
import numpy as np
import pytest

from auvpaper.pipeline.resume import ATOMIC_TMP, stale_temporary_files
from conftest import (
    SNAKEMAKE,
    Processes,
    assert_same_results,
    background,
    copy_pipeline,
    result_tables,
)

# One seed per training job (split.yaml): a slice of the pipeline with every kind of step (expert
# training and selection, demonstrations, MAGAIL and BC training, an evaluation) in 8 jobs. A
# training job reads the demonstrations of every seed's replicate (so replicate 0's are made
# too), and a method's evaluation job reads every seed's policy, so the evaluation here is an
# expert's. It is compared with the CI run, where seeds 1 and 2 share each job: a run's results
# do not depend on its group.
CONFIG = ["--configfile", "tests/config-ci.yaml", "split.yaml"]  # last: takes every word after it
TABLES = ["results/experts/e1/selection.csv", "results/experts/e1/candidates.csv",
          "results/experts/e1/train/curve.csv", "results/runs/magail_optimal/seed1/curve.csv",
          "results/runs/magail_optimal/seed1/discriminator.csv",
          "results/runs/magail_optimal/seed1/diagnostics.csv",
          "results/runs/bc/seed1/curve.csv", "results/eval/expert/e1/metrics.csv"]
DEMOS = ["results/demos/e1/optimal.h5"]
TARGETS = TABLES + DEMOS  # every table here is a declared output (discriminator.csv too)
# train_expert, select_experts x 2, export_demos x 2, train MAGAIL and BC, evaluate_expert
JOBS = 8


def datasets(path) -> dict[str, np.ndarray]:
    found = {}
    with h5py.File(path, "r") as f:
        f.visititems(lambda name, obj: found.__setitem__(name, obj[()])
                     if isinstance(obj, h5py.Dataset) else None)
    return found


def without_seeds_per_job(config_json) -> dict:
    config = json.loads(config_json)
    config["runs"].pop("seeds_per_job")
    return config


def finished_jobs(log_path) -> int:
    return log_path.read_text().count("Finished jobid")


def test_atomic_temporary_names_are_recognised(tmp_path):
    from auvpaper.io import atomic_path

    with atomic_path(tmp_path / "results" / "curve.csv") as tmp:
        assert ATOMIC_TMP.match(tmp.name), tmp.name
        tmp.write_text("partial")
        assert stale_temporary_files(tmp_path) == [tmp]
    assert stale_temporary_files(tmp_path) == []
    assert not ATOMIC_TMP.match("curve.csv") and not ATOMIC_TMP.match(".gitignore")


@background("killed_and_resumed")
def kill_and_resume(folder: Path, procs: Processes, earlier: dict) -> dict:
    """Run the slice, SIGKILL it after a random number of finished jobs, meet the lock as a user
    would, then `auvpaper resume`. Started after the CI run's expert training (when both run,
    so that the compiled kernels are in numba's cache, not compiled twice at once)."""
    if "ci_run" in earlier:
        earlier["ci_run"].wait_for("results/experts/e1/train/curve.csv")
    seed = int(os.environ.get("RECOVERY_SEED", random.randrange(10**6)))
    rng = random.Random(seed)
    work = copy_pipeline(folder / "pipeline")
    (work / "split.yaml").write_text("runs: {seeds_per_job: 1}\n")
    log_path = folder / "killed.log"
    kill_after = rng.randint(1, JOBS - 3)  # finished jobs before the kill
    proc = procs.popen([*SNAKEMAKE, "--cores", "2", *TARGETS, *CONFIG], cwd=work, log=log_path)
    deadline = time.monotonic() + 600
    while finished_jobs(log_path) < kill_after and proc.poll() is None:
        assert time.monotonic() < deadline, log_path.read_text()[-3000:]
        time.sleep(0.2)
    ended_early = proc.poll() is not None
    time.sleep(rng.uniform(0.0, 3.0))
    os.killpg(proc.pid, signal.SIGKILL)  # snakemake and the jobs it started
    proc.wait()
    where = f"seed {seed}, killed after {finished_jobs(log_path)} jobs"
    # what a user meets after the crash (a dry run does not lock, so a real one)
    plain = procs.run([*SNAKEMAKE, "--cores", "2", *TARGETS, *CONFIG], cwd=work,
                      log=folder / "plain.log")
    resumed = procs.run([sys.executable, "-m", "auvpaper.cli", "resume", "--", *TARGETS, *CONFIG],
                        cwd=work, log=folder / "resumed.log")
    return {"work": work, "where": where, "ended_early": ended_early, "plain": plain,
            "resumed": resumed}


def test_a_run_killed_at_a_random_point_resumes_with_one_command(killed_and_resumed, ci_run):
    run = killed_and_resumed
    work, where = run["work"], run["where"]
    assert not run["ended_early"], f"{where}: the run ended before the kill"
    code, log = run["plain"]
    assert code != 0 and "cannot be locked" in log, f"{where}\n{log[-3000:]}"
    code, log = run["resumed"]
    assert code == 0, f"{where}\n{log[-3000:]}"

    assert_same_results(result_tables(work, only=TABLES), result_tables(ci_run, only=TABLES))
    for demo in DEMOS:
        ours, reference = datasets(work / demo), datasets(ci_run / demo)
        assert sorted(ours) == sorted(reference), demo
        for name in ours:
            if name == "config":  # the run's config, which differs in runs.seeds_per_job only
                ours[name], reference[name] = (without_seeds_per_job(c)
                                               for c in (ours[name], reference[name]))
            assert np.array_equal(ours[name], reference[name]), f"{where}: {demo}/{name}"
    ran = sorted(p.relative_to(work / "benchmarks") for p in (work / "benchmarks").rglob("*.tsv"))
    assert len(ran) == JOBS, f"{where}: the slice ran {len(ran)} jobs, not {JOBS}: {ran}"
    assert stale_temporary_files(work) == [], where
    assert not list((work / ".snakemake/incomplete").glob("*")), where
    assert not list((work / ".snakemake/locks").glob("*")), where


@pytest.fixture(scope="session")
def killed_and_resumed(_background):
    """The crash-and-resume scenario's record (run in the background from the session's start)."""
    return _background["killed_and_resumed"].result()


def test_resume_refuses_while_snakemake_still_runs_here(tmp_path):
    from auvpaper.pipeline.resume import StillRunning, check_idle

    # a stand-in with snakemake's name, working in tmp_path
    fake = tmp_path / "bin" / "snakemake"
    fake.parent.mkdir()
    fake.write_text("import time\ntime.sleep(60)\n")
    proc = subprocess.Popen([sys.executable, str(fake)], cwd=tmp_path)
    try:
        deadline = time.monotonic() + 10
        while True:
            try:
                check_idle(tmp_path)
            except StillRunning as exc:
                assert f"pid {proc.pid}" in str(exc)
                break
            assert time.monotonic() < deadline, "the running process was not noticed"
            time.sleep(0.1)
    finally:
        proc.kill()
        proc.wait()
    check_idle(tmp_path)  # nothing left: no error
