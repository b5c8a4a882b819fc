"""The Snakemake workflow: lint, dry runs of the full and CI configs, and a real CI-config run."""

import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

from auvpaper.data import load_demos
from conftest import ROOT

SNAKEMAKE = [sys.executable, "-m", "snakemake"]
# We install with pip, not conda or containers, so this one lint finding stays by design.
ALLOWED_LINTS = {"Specify a conda environment or container for each rule."}


def snakemake(*args, cwd=ROOT, timeout=600):
    return subprocess.run([*SNAKEMAKE, *args], cwd=cwd, capture_output=True, text=True,
                          timeout=timeout)


def test_lint_reports_only_the_software_environment_finding():
    # snakemake 9.27's CLI ignores `--lint json`, so the text report is parsed
    proc = snakemake("--lint")
    text = proc.stdout + proc.stderr
    titles = {line.strip()[2:].rstrip(":") for line in text.splitlines()
              if line.startswith("    * ")}
    assert "Lints for snakefile" not in text, text
    assert titles <= ALLOWED_LINTS, titles - ALLOWED_LINTS


@pytest.mark.parametrize("configfile", [None, "tests/config-ci.yaml"])
def test_dry_run(configfile):
    # --forceall: the whole DAG, whatever outputs the working tree already holds
    args = ["-n", "--forceall", "--cores", "2"]
    args += ["--configfile", configfile] if configfile else []
    proc = snakemake(*args)
    assert proc.returncode == 0, proc.stderr[-3000:]
    for rule in ("calibration", "scenarios", "train_expert", "select_experts", "export_demos",
                 "train_run", "training_summary", "evaluate_run", "evaluate_expert",
                 "evaluation_summary", "fig08", "table3", "delay_sweep", "fig14", "claims",
                 "fig_episodes", "benchmarks_table"):
        assert rule in proc.stdout, rule
    assert proc.stdout.count("rule train_run:") == (18 if configfile is None else 6)


def test_bad_config_fails_the_dry_run_with_the_key(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("vehicle: {mass: heavy}\n")
    proc = snakemake("-n", "--cores", "1", "--configfile", str(bad))
    assert proc.returncode != 0
    text = proc.stdout + proc.stderr
    assert "mass" in text and "heavy" in text


def test_ci_config_runs_the_pipeline(ci_run):
    tmp_path = ci_run  # `snakemake --cores 2 --configfile tests/config-ci.yaml` in a fresh copy
    for out in ("results/calibration/vehicle.csv", "figures/vehicle_calibration.png",
                "figures/scenarios.png", "logs/calibration.log",
                "results/experts/train/curve.csv", "results/experts/selection.csv",
                "results/demos/optimal.h5", "results/demos/suboptimal.h5",
                "benchmarks/train_expert.tsv", "results/runs/magail_optimal/seed1/curve.csv",
                "results/runs/bc/seed1/final.pt", "results/summary/training.csv",
                "results/eval/expert/dense_closure.h5", "results/eval/summary.csv",
                "figures/fig08.png", "figures/fig08_extra.pdf", "results/table3.md",
                "figures/fig14.pdf", "results/delay/episodes.csv", "results/claims.md",
                "figures/fig09.png", "figures/fig13.pdf", "results/benchmarks_per_rule.csv"):
        assert (tmp_path / out).stat().st_size > 0, out
    table = (tmp_path / "results/calibration/vehicle.csv").read_text()
    assert table.startswith("manoeuvre,") and table.count("\n") == 16
    assert not list(Path(tmp_path).rglob(".*.tmp*"))
    selection = pd.read_csv(tmp_path / "results/experts/selection.csv")
    assert set(selection.selection) == {"optimal", "suboptimal"}
    demos = load_demos(tmp_path / "results/demos/suboptimal.h5")
    assert demos.attrs["selection"] == "suboptimal" and len(demos.lengths) == 16
    summary = pd.read_csv(tmp_path / "results/summary/training.csv")
    assert len(summary) == 2 * 6  # (method, seed, agent) rows: 6 methods, 1 seed in CI
    evaluation = pd.read_csv(tmp_path / "results/eval/summary.csv")
    assert len(evaluation) == (6 + 1) * 3  # (6 runs + the expert) x 3 tasks
    claims = pd.read_csv(tmp_path / "results/claims.csv")
    assert claims.claim.tolist() == [f"C{i}" for i in range(1, 12)]
    assert set(claims.verdict) <= {"supported", "not supported", "inconclusive"}
    rules = pd.read_csv(tmp_path / "results/benchmarks_per_rule.csv")
    assert {"train_run", "train_expert", "evaluate_run"} <= set(rules.rule)
    report = snakemake("--report", "report.html", "--configfile", "tests/config-ci.yaml",
                       cwd=tmp_path)
    assert report.returncode == 0, report.stderr[-2000:]
    assert (tmp_path / "report.html").stat().st_size > 100_000
    # editing an environment section of the config reruns everything that rolls the env out
    up_to_date = snakemake("-n", "--cores", "2", "--configfile", "tests/config-ci.yaml",
                           cwd=tmp_path)
    assert up_to_date.returncode == 0 and "rule train_expert:" not in up_to_date.stdout
    (tmp_path / "angle.yaml").write_text("observation_scale: {angle: 1.0}\n")
    changed = snakemake("-n", "--cores", "2", "--configfile", "tests/config-ci.yaml", "angle.yaml",
                        cwd=tmp_path)
    assert changed.returncode == 0, changed.stderr[-2000:]
    for rule in ("train_expert", "select_experts", "export_demos", "train_run", "evaluate_run",
                 "delay_sweep"):
        assert f"rule {rule}:" in changed.stdout, rule
