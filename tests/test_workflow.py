"""The Snakemake workflow: lint, dry runs of the full and CI configs, and a real CI-config run."""

import json
import shutil
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np
import pandas as pd
import pytest

from auvpaper.data import load_demos
from conftest import ROOT, copy_pipeline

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
    for rule in ("calibration", "scenarios", "train_expert_seeds0", "select_experts",
                 "export_demos", "train_magail_optimal_seeds1", "training_summary",
                 "evaluate_magail_optimal_seeds1", "evaluate_expert", "evaluation_summary",
                 "expert_summary", "fig08", "scores", "table3", "delay_sweep", "fig14", "claims",
                 "fig_episodes", "robustness_world", "robustness_tables", "fig_robustness",
                 "benchmarks_table"):
        assert f"rule {rule}" in proc.stdout, rule
    # one training job per method (all seeds in one job); experts {0..4} and {5..9} by default
    # (the CI config adds the example plug-in method, docs/methods.md)
    assert proc.stdout.count("rule train_") == (6 + 2 if configfile is None else 7 + 1)
    # and one evaluation job per method, grouped like the training
    evaluations = proc.stdout.count("rule evaluate_") - proc.stdout.count("rule evaluate_expert:")
    assert evaluations == (6 if configfile is None else 7)
    assert proc.stdout.count("rule select_experts:") == (10 if configfile is None else 2)


def job_files(stdout: str, field: str = "output") -> dict[str, set[str]]:
    """rule name -> the files its job(s) list under ``field`` (output, benchmark), from a dry
    run's listing."""
    out, rule, key = {}, None, f"{field}: "
    for line in stdout.splitlines():
        if line.startswith(("rule ", "localrule ")):
            rule = line.split()[1].rstrip(":")
        elif rule and line.strip().startswith(key):
            out.setdefault(rule, set()).update(line.strip()[len(key):].split(", "))
    return out


def job_outputs(stdout: str) -> dict[str, set[str]]:
    """rule name -> the outputs of its job(s), from a dry run's listing."""
    return job_files(stdout, "output")


def job_priorities(stdout: str) -> dict[str, int]:
    """rule name -> its jobs' priority (0 where the listing names none), from a dry run."""
    out, rule = {}, None
    for line in stdout.splitlines():
        if line.startswith(("rule ", "localrule ")):
            rule = line.split()[1].rstrip(":")
            out.setdefault(rule, 0)
        elif rule and line.strip().startswith("priority: "):
            out[rule] = int(line.split(":")[1])
    return out


def test_the_longest_jobs_start_first():
    # the experts gate every learner; then MAGAIL's jobs (the longest), IPPO's, BC's, and only
    # then the evaluations: otherwise the last MAGAIL job starts late and the rules after the
    # training run on one core (CHANGELOG.md, "The schedule")
    proc = snakemake("-n", "--forceall", "--cores", "2")
    assert proc.returncode == 0, proc.stderr[-3000:]
    p = job_priorities(proc.stdout)
    assert p["train_expert_seeds0-4"] > p["train_magail_optimal_seeds1-10"]
    assert (p["train_magail_suboptimal_seeds1-10"] > p["train_ippo_seeds1-10"]
            == p["train_ippo_tuned_seeds1-10"] > p["train_bc_seeds1-10"]
            > p["evaluate_magail_optimal_seeds1-10"])


def test_training_jobs_declare_every_table_their_runs_write():
    # diagnostics.csv (every PPO run, auvpaper.rl.train) and discriminator.csv (MAGAIL,
    # auvpaper.rl.magail) are outputs, so Snakemake removes them on a rerun; BC writes neither
    proc = snakemake("-n", "--forceall", "--cores", "2", "--configfile", "tests/config-ci.yaml")
    assert proc.returncode == 0, proc.stderr[-3000:]
    outputs = job_outputs(proc.stdout)
    for method, tables in (("ippo", {"diagnostics"}), ("ippo_tuned", {"diagnostics"}),
                           ("magail_optimal", {"diagnostics", "discriminator"}),
                           ("magail_uniform", {"diagnostics", "discriminator"}),
                           ("bc", set())):
        declared = outputs[f"train_{method}_seeds1-2"]
        for seed in (1, 2):
            run = f"results/runs/{method}/seed{seed}"
            tables_there = {t for t in ("diagnostics", "discriminator")
                            if f"{run}/{t}.csv" in declared}
            assert tables_there == tables, (method, seed, sorted(declared))
            assert {f"{run}/curve.csv", f"{run}/final.pt"} <= declared
            # every PPO run's snapshots (the mechanism's budget levels play them)
            assert (f"{run}/snapshots.pt" in declared) is (method != "bc"), method
    experts = outputs["train_expert_seeds0-1"]  # the experts are PPO runs too
    for k in (0, 1):
        assert {f"results/experts/e{k}/train/{f}" for f in (
            "curve.csv", "final.pt", "snapshots.pt", "diagnostics.csv")} <= experts, k


def test_seeds_per_job_splits_the_training_jobs(tmp_path):
    split = tmp_path / "split.yaml"
    split.write_text("runs: {seeds_per_job: 4}\nexperts: {seeds_per_job: 1}\n")
    proc = snakemake("-n", "--forceall", "--cores", "2", "--configfile", str(split))
    assert proc.returncode == 0, proc.stderr[-3000:]
    for label in ("seeds1-4", "seeds5-8", "seeds9-10"):
        assert f"rule train_ippo_{label}:" in proc.stdout, label
        assert f"rule evaluate_ippo_{label}:" in proc.stdout, label
    assert all(f"rule train_expert_seeds{k}:" in proc.stdout for k in (0, 1, 2))


@pytest.mark.parametrize("cores, expected", [
    (1, ["train_expert_seeds0-9", "train_magail_optimal_seeds1-10", "train_ippo_seeds1-10"]),
    (16, [*(f"train_expert_seeds{k}" for k in range(10)), "train_magail_optimal_seeds9-10",
          "evaluate_magail_optimal_seeds9-10", "train_ippo_seeds8-10"]),
])
def test_auto_splits_the_default_run_by_the_cores(cores, expected):
    """seeds_per_job: auto (the default): one job of every replicate on one core; on 16, one
    per replicate, five per MAGAIL method, three per IPPO method (auvpaper.pipeline.jobs)."""
    proc = snakemake("-n", "--forceall", "--cores", str(cores))
    assert proc.returncode == 0, proc.stderr[-3000:]
    for rule in expected:
        assert f"rule {rule}:" in proc.stdout, rule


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
                "results/experts/e0/train/curve.csv", "results/experts/e1/selection.csv",
                "results/demos/e0/optimal.h5", "results/demos/e1/suboptimal.h5",
                "benchmarks/train_expert/seeds0-1.tsv",
                "results/runs/magail_optimal/seed2/curve.csv",
                "results/runs/ippo/seed1/diagnostics.csv", "results/runs/bc/seed1/final.pt",
                "results/runs/magail_uniform/seed2/discriminator.csv",
                "results/summary/training.csv", "results/eval/expert/e1/dense_closure.h5",
                "results/eval/summary.csv", "figures/fig08.png", "figures/fig08_extra.pdf",
                "figures/scores.png", "results/table3.md", "figures/fig14.pdf",
                "results/delay/episodes.csv", "results/claims.md", "figures/fig09.png",
                "figures/fig13.pdf", "results/benchmarks_per_rule.csv"):
        assert (tmp_path / out).stat().st_size > 0, out
    table = (tmp_path / "results/calibration/vehicle.csv").read_text()
    assert table.startswith("manoeuvre,") and table.count("\n") == 16
    assert not list(Path(tmp_path).rglob(".*.tmp*"))
    for k in (0, 1):
        selection = pd.read_csv(tmp_path / f"results/experts/e{k}/selection.csv")
        assert set(selection.selection) == {"optimal", "suboptimal"}
    demos = load_demos(tmp_path / "results/demos/e1/suboptimal.h5")
    assert demos.attrs["selection"] == "suboptimal" and len(demos.lengths) == 16
    summary = pd.read_csv(tmp_path / "results/summary/training.csv")
    assert len(summary) == 2 * 2 * 7  # (method, seed, agent): 6 methods and the plug-in, 2 seeds
    # imitation run s learns from replicate experts.seeds[s % 2]; IPPO from none
    magail = summary[summary.method == "magail_optimal"].groupby("seed").expert.first()
    assert magail.to_dict() == {1: 1, 2: 0}
    assert summary[summary.method == "ippo"].expert.isna().all()
    experts = pd.read_csv(tmp_path / "results/summary/experts.csv")
    assert experts.replicate.tolist() == ["e0", "e1", "mean", "min", "max", "std"]
    assert "Expert replicates" in (tmp_path / "results/claims.md").read_text()
    evaluation = pd.read_csv(tmp_path / "results/eval/summary.csv")
    assert len(evaluation) == (14 + 2) * 3  # (14 runs + 2 expert replicates) x 3 tasks
    # the example plug-in method (docs/methods.md), end to end: its expert replicates as BC's,
    # its rows in Table 3 and its bar in the scores' training summary
    plugin = summary[summary.method == "bc_quarter"].groupby("seed").expert.first()
    assert plugin.to_dict() == {1: 1, 2: 0}
    table3 = pd.read_csv(tmp_path / "results/table3.csv")
    assert (table3.algorithm == "bc_quarter").sum() == 3 and table3.paper_success_rate.isna().any()
    claims = pd.read_csv(tmp_path / "results/claims.csv")
    assert claims.claim.tolist() == [f"C{i}" for i in range(1, 12)]
    assert set(claims.verdict) <= {"supported", "not supported", "inconclusive"}
    rules = pd.read_csv(tmp_path / "results/benchmarks_per_rule.csv")
    assert {"train", "train_expert", "evaluate"} <= set(rules.rule)
    report = snakemake("--report", "report.html", "--configfile", "tests/config-ci.yaml",
                       cwd=tmp_path)
    assert report.returncode == 0, report.stderr[-2000:]
    assert (tmp_path / "report.html").stat().st_size > 100_000
    # editing an environment section of the config reruns everything that rolls the env out
    up_to_date = snakemake("-n", "--cores", "2", "--configfile", "tests/config-ci.yaml",
                           cwd=tmp_path)
    assert up_to_date.returncode == 0 and "rule train_" not in up_to_date.stdout
    (tmp_path / "angle.yaml").write_text("observation_scale: {angle: 1.0}\n")
    changed = snakemake("-n", "--cores", "2", "--configfile", "tests/config-ci.yaml", "angle.yaml",
                        cwd=tmp_path)
    assert changed.returncode == 0, changed.stderr[-2000:]
    for rule in ("train_expert_seeds0-1", "select_experts", "export_demos",
                 "train_ippo_seeds1-2", "evaluate_ippo_seeds1-2", "delay_sweep"):
        assert f"rule {rule}:" in changed.stdout, rule


def rules_to_rerun(root: Path, override: str, tmp_path: Path) -> set[str]:
    """The rules a dry run would run after merging ``override`` (YAML) over the CI config."""
    path = tmp_path / "override.yaml"
    path.write_text(override)
    proc = snakemake("-n", "--cores", "2", "--configfile", "tests/config-ci.yaml", str(path),
                     cwd=root)
    assert proc.returncode == 0, proc.stderr[-2000:]
    return {line.split()[1].rstrip(":") for line in proc.stdout.splitlines()
            if line.startswith(("rule ", "localrule "))} - {"all"}


REPORTS = {"training_summary", "evaluation_summary", "fig08", "scores", "table3", "claims",
           "reference", "benchmarks_table"}
MAGAIL_FIGURES = {"fig_episodes", "fig14"}  # read MAGAIL-optimal's traces and delay sweep
# read every final policy: the robustness sweeps, the zero-shot columns and the unseen layouts
ROBUSTNESS = {"robustness_world", "robustness_tables", "fig_robustness",
              "column_length", "column_tables", "fig_columns",
              "layout_family", "layout_tables", "fig_layouts"}


@pytest.mark.parametrize("override, expected", [
    # BC's epochs: the BC runs, their evaluation and what reads them; no other training
    ("bc: {epochs: 3}\n", {"train_bc_seeds1-2", "evaluate_bc_seeds1-2"} | REPORTS | ROBUSTNESS),
    # the experts' PPO: the experts, tuned IPPO (same settings) and all that reads demonstrations
    ("ppo: {expert: {entropy_coef: 0.002}}\n",
     {"train_expert_seeds0-1", "select_experts", "export_demos", "evaluate_expert",
      "expert_summary",
      "train_ippo_tuned_seeds1-2", "train_magail_optimal_seeds1-2",
      "train_magail_suboptimal_seeds1-2", "train_magail_uniform_seeds1-2", "train_bc_seeds1-2",
      "evaluate_ippo_tuned_seeds1-2", "evaluate_magail_optimal_seeds1-2",
      "evaluate_magail_suboptimal_seeds1-2", "evaluate_magail_uniform_seeds1-2",
      "evaluate_bc_seeds1-2", "delay_sweep",
      # the CI's plug-in method learns from the demonstrations too (docs/methods.md)
      "train_bc_quarter_seeds1-2", "evaluate_bc_quarter_seeds1-2"}
     | REPORTS | MAGAIL_FIGURES | ROBUSTNESS),
    # the discriminators: the MAGAIL runs only (and what reads them)
    ("magail: {discriminator: {learning_rate: 0.0002}}\n",
     {"train_magail_optimal_seeds1-2", "train_magail_suboptimal_seeds1-2",
      "train_magail_uniform_seeds1-2", "evaluate_magail_optimal_seeds1-2",
      "evaluate_magail_suboptimal_seeds1-2", "evaluate_magail_uniform_seeds1-2",
      "delay_sweep"} | REPORTS | MAGAIL_FIGURES | ROBUSTNESS),
    # a claims threshold: the tables and figures that show it, nothing trained or evaluated
    ("claims: {table3_points: 0.2}\n", {"claims", "table3", "fig08", "scores", "reference"}),
    # how seeds are split into jobs (training and evaluation) changes no result: nothing reruns
    ("runs: {seeds_per_job: 1}\n", set()),
    # a sweep's values: its world job (not the others, see test_robustness), tables and figure
    ("robustness: {sweeps: {packet_loss: {key: world.packet_loss, values: [0.0, 0.3]}}}\n",
     {"robustness_world", "robustness_tables", "fig_robustness"}),
    # a layout only evaluation sees (the dense closure's ring): every evaluation and what reads
    # it, no training (the training chain's environment holds the original task only)
    ("tasks: {dense_closure: {rings: [{centre: [85.0, 0.0], radius: 16.0, slots: 32, "
     "cylinder_radius: 1.5, open_slots: [31, 0, 1, 15, 16, 17]}]}}\n",
     {f"evaluate_{m}_seeds1-2" for m in ("ippo", "ippo_tuned", "magail_optimal",
                                         "magail_suboptimal", "magail_uniform", "bc",
                                         "bc_quarter")}
     | {"evaluate_expert", "expert_summary", "evaluation_summary", "delay_sweep", "scenarios"}
     | (REPORTS - {"training_summary", "fig08", "scores"}) | MAGAIL_FIGURES | ROBUSTNESS),
    # the zero-shot columns' episodes: their jobs, tables and figures only
    ("columns: {episodes: 3}\n", {"column_length", "column_tables", "fig_columns"}),
])
def test_a_config_edit_reruns_exactly_what_reads_it(ci_run, tmp_path, override, expected):
    rerun = rules_to_rerun(ci_run, override, tmp_path)
    downstream_only = {"benchmarks_table"}  # reads every output: reruns after any of them
    assert rerun - downstream_only == expected - downstream_only, (
        f"unexpected: {sorted(rerun - expected)}; missing: {sorted(expected - rerun)}")


def h5_contents(path: Path) -> dict:
    """Every dataset and attribute of an HDF5 file, by name (attributes as ``name@key``)."""
    with h5py.File(path, "r") as f:
        found = {f"@{k}": v for k, v in f.attrs.items()}

        def visit(name, obj):
            found.update({f"{name}@{k}": v for k, v in obj.attrs.items()})
            if isinstance(obj, h5py.Dataset):
                found[name] = obj[()]
        f.visititems(visit)
    return found


def test_other_cores_rerun_nothing(ci_run, tmp_path):
    """With seeds_per_job auto at --cores 8 the CI run's seeds split into other jobs: the same
    outputs, so a finished run is up to date at any number of cores."""
    auto = tmp_path / "auto.yaml"
    auto.write_text("runs: {seeds_per_job: auto}\nexperts: {seeds_per_job: auto}\n")
    proc = snakemake("-n", "--cores", "8", "--configfile", "tests/config-ci.yaml", str(auto),
                     cwd=ci_run)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert "Nothing to be done" in proc.stdout + proc.stderr, proc.stdout[-3000:]


def test_a_run_evaluates_the_same_alone_and_in_a_group(ci_run, tmp_path):
    """Seed 2, evaluated after seed 1 in one job (evaluate_ippo_seeds1-2, the CI run), and alone
    (evaluate_ippo_seeds2 with runs.seeds_per_job 1): the same metrics and traces. The traces
    record the config, which differs in runs.seeds_per_job only."""
    work = copy_pipeline(tmp_path / "alone")
    shutil.copytree(ci_run / "results/runs/ippo", work / "results/runs/ippo")  # its inputs
    (work / "split.yaml").write_text("runs: {seeds_per_job: 1}\n")
    out = "results/eval/ippo/seed2"
    proc = snakemake("--cores", "1", f"{out}/metrics.csv", "--configfile", "tests/config-ci.yaml",
                     "split.yaml", cwd=work)
    assert proc.returncode == 0, proc.stderr[-3000:]
    log = proc.stdout + proc.stderr
    jobs = [line.split()[1] for line in log.splitlines()
            if line.startswith(("rule ", "localrule "))]
    assert jobs == ["evaluate_ippo_seeds2:"], log[-3000:]
    assert not (work / "results/eval/ippo/seed1").exists()
    assert (work / out / "metrics.csv").read_text() == (ci_run / out / "metrics.csv").read_text()
    for task in ("original", "continuous", "dense_closure"):
        alone = h5_contents(work / out / f"{task}.h5")
        grouped = h5_contents(ci_run / out / f"{task}.h5")
        assert sorted(alone) == sorted(grouped), task
        configs = [json.loads(c.pop("config")) for c in (alone, grouped)]
        assert configs[0]["runs"].pop("seeds_per_job") == 1
        assert configs[1]["runs"].pop("seeds_per_job") == 0
        assert configs[0] == configs[1], task
        assert alone.pop("@config_sha256") != grouped.pop("@config_sha256")
        for name, value in grouped.items():
            assert np.array_equal(alone[name], value), (task, name)


def test_only_the_default_runs_jobs_write_into_its_benchmarks_folder():
    """results/benchmarks.csv tables the top-level benchmarks/: a job of another target writes
    its benchmark under its own results folder, so the default run's table holds its own jobs
    whatever ran in the folder before (the mechanism's levels and the 6-DOF models' job did
    not)."""
    ci = ("--configfile", "tests/config-ci.yaml")
    default = job_files(snakemake("-n", "--forceall", "--cores", "2", *ci).stdout, "benchmark")
    proc = snakemake("-n", "--forceall", "--cores", "2", "all", "mechanism", "formations",
                     "methods", "three_d", "draws", "variants", "vehicle_models", *ci)
    assert proc.returncode == 0, proc.stderr[-2000:]
    every = job_files(proc.stdout, "benchmark")
    assert set(every) > set(default)
    top = {rule for rule, paths in every.items() if any(p.startswith("benchmarks/") for p in paths)}
    assert top == set(default), sorted(top - set(default))


def test_the_benchmarks_table_waits_for_every_output_of_the_default_target():
    """benchmarks_table reads every job's benchmark file, so it must come after every other
    output the default target asks for (the unseen layouts' included)."""
    proc = snakemake("-n", "--cores", "2", "--configfile", "tests/config-ci.yaml")
    assert proc.returncode == 0, proc.stderr[-2000:]
    found, rule = {}, None
    for line in proc.stdout.splitlines():
        if line.startswith(("rule ", "localrule ")):
            rule = line.split()[1].rstrip(":")
        elif rule and line.strip().startswith("input:"):
            found[rule] = {f.strip() for f in line.split(":", 1)[1].split(",")}
            rule = None

    def inputs(rule: str) -> set[str]:
        return found[rule]

    wanted = inputs("all") - {"results/benchmarks.csv"}
    assert "results/layouts/answer.csv" in wanted
    assert inputs("benchmarks_table") == wanted
