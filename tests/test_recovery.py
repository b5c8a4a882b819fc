"""Crash recovery: a run killed with SIGKILL at a random point is finished by `auvpaper resume`,
with the results of an uninterrupted run (README "After a crash")."""

import os
import random
import signal
import subprocess
import sys
import time

import h5py
import numpy as np

from auvpaper.resume import ATOMIC_TMP, stale_temporary_files
from conftest import SNAKEMAKE, assert_same_results, copy_pipeline, result_tables, run_snakemake

CONFIG = ["--configfile", "tests/config-ci.yaml"]  # last: --configfile takes every word after it
# A slice of the pipeline with every kind of step (expert training and selection, demonstrations,
# MAGAIL and BC training, evaluation): 10 jobs, about a minute here. In the CI config seed 1
# learns from expert replicate 1 and seed 2 from replicate 0.
TABLES = ["results/experts/e0/selection.csv", "results/experts/e1/candidates.csv",
          "results/experts/e1/train/curve.csv", "results/runs/magail_optimal/seed1/curve.csv",
          "results/runs/magail_optimal/seed1/discriminator.csv",
          "results/runs/magail_optimal/seed2/diagnostics.csv",
          "results/runs/bc/seed1/curve.csv", "results/eval/magail_optimal/seed1/metrics.csv",
          "results/eval/bc/seed1/metrics.csv"]
DEMOS = ["results/demos/e1/optimal.h5", "results/demos/e1/suboptimal.h5"]
TARGETS = TABLES + DEMOS  # every table here is a declared output (discriminator.csv too)


def datasets(path) -> dict[str, np.ndarray]:
    found = {}
    with h5py.File(path, "r") as f:
        f.visititems(lambda name, obj: found.__setitem__(name, obj[()])
                     if isinstance(obj, h5py.Dataset) else None)
    return found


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


def test_a_run_killed_at_a_random_point_resumes_with_one_command(tmp_path, ci_run):
    seed = int(os.environ.get("RECOVERY_SEED", random.randrange(10**6)))
    rng = random.Random(seed)
    work = copy_pipeline(tmp_path / "pipeline")
    log_path = tmp_path / "killed.log"
    kill_after = rng.randint(1, 5)  # finished jobs (of 10) before the kill
    with open(log_path, "w") as log:
        proc = subprocess.Popen([*SNAKEMAKE, "--cores", "2", *TARGETS, *CONFIG], cwd=work,
                                stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
        deadline = time.monotonic() + 600
        while finished_jobs(log_path) < kill_after and proc.poll() is None:
            assert time.monotonic() < deadline, log_path.read_text()[-3000:]
            time.sleep(0.2)
        assert proc.poll() is None, f"seed {seed}: the run ended before the kill"
        time.sleep(rng.uniform(0.0, 3.0))
        os.killpg(proc.pid, signal.SIGKILL)  # snakemake and the jobs it started
        proc.wait()
    where = f"seed {seed}, killed after {finished_jobs(log_path)} jobs"

    # what a user meets after the crash (a dry run does not lock, so a real one)
    plain = run_snakemake("--cores", "2", *TARGETS, *CONFIG, cwd=work)
    assert plain.returncode != 0 and "cannot be locked" in plain.stdout + plain.stderr, where

    resumed = subprocess.run([sys.executable, "-m", "auvpaper.cli", "resume", "--", *TARGETS,
                              *CONFIG], cwd=work, capture_output=True, text=True, timeout=900)
    assert resumed.returncode == 0, f"{where}\n{resumed.stderr[-3000:]}"

    assert_same_results(result_tables(work, only=TABLES), result_tables(ci_run, only=TABLES))
    for demo in DEMOS:
        ours, reference = datasets(work / demo), datasets(ci_run / demo)
        assert sorted(ours) == sorted(reference), demo
        for name in ours:
            assert np.array_equal(ours[name], reference[name]), f"{where}: {demo}/{name}"
    assert stale_temporary_files(work) == [], where
    assert not list((work / ".snakemake/incomplete").glob("*")), where
    assert not list((work / ".snakemake/locks").glob("*")), where


def test_resume_refuses_while_snakemake_still_runs_here(tmp_path):
    from auvpaper.resume import StillRunning, check_idle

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
