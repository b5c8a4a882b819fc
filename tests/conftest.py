"""Shared fixtures: the default and CI configurations, a calm-water variant for exact tests, and
one CI-config pipeline run (with helpers to copy the pipeline and compare results)."""

import shutil
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

from auvpaper.config import load_config

ROOT = Path(__file__).resolve().parents[1]
CI_CONFIG = ROOT / "tests" / "config-ci.yaml"

CALM = {"current": {"speed_min": 0.0, "speed_max": 0.0, "initial_speed": [0.0, 0.0]}}


@pytest.fixture(scope="session")
def config():
    return load_config()


@pytest.fixture(scope="session")
def calm_config():
    """No current: the episode is deterministic in the actions alone."""
    return load_config(overrides=CALM)


# The files a fresh clone needs to run the pipeline (the package itself is installed).
PIPELINE_FILES = ("Snakefile", "config.yaml", "workflow", "profiles", "tests/config-ci.yaml")
SNAKEMAKE = [sys.executable, "-m", "snakemake"]


def copy_pipeline(dst: Path) -> Path:
    """Copy the workflow (not its results) into ``dst``, as a fresh clone would have it."""
    for item in PIPELINE_FILES:
        src = ROOT / item
        target = dst / item
        target.parent.mkdir(parents=True, exist_ok=True)
        (shutil.copytree if src.is_dir() else shutil.copy)(src, target)
    return dst


def run_snakemake(*args, cwd=ROOT, timeout=900):
    return subprocess.run([*SNAKEMAKE, *args], cwd=cwd, capture_output=True, text=True,
                          timeout=timeout)


@pytest.fixture(scope="session")
def ci_run(tmp_path_factory):
    """A copy of the pipeline after `snakemake --cores 2 --configfile tests/config-ci.yaml`: run
    once per session and shared by the tests that check its outputs or compare against them
    (they must not change it)."""
    path = copy_pipeline(tmp_path_factory.mktemp("ci-run"))
    proc = run_snakemake("--cores", "2", "--configfile", "tests/config-ci.yaml", cwd=path)
    assert proc.returncode == 0, proc.stderr[-3000:]
    return path


def result_tables(root: Path, only: list[str] | None = None) -> dict[str, pd.DataFrame]:
    """Every CSV under ``root/results`` (or the paths ``only``) without its wall-clock columns:
    what two runs of the same config must agree on. The benchmark tables are all wall time."""
    paths = [root / p for p in only] if only else sorted((root / "results").rglob("*.csv"))
    tables = {}
    for path in paths:
        if path.name.startswith("benchmarks"):
            continue
        table = pd.read_csv(path)
        tables[str(path.relative_to(root))] = table.drop(
            columns=[c for c in table.columns if c.startswith("wall")])
    return tables


def assert_same_results(a: dict[str, pd.DataFrame], b: dict[str, pd.DataFrame]) -> None:
    assert sorted(a) == sorted(b)
    for name in a:
        pd.testing.assert_frame_equal(a[name], b[name], check_exact=True, obj=name)
