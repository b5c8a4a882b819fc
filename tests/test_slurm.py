"""The cluster profile on a real Slurm: the CI config through `--profile profiles/slurm` gives the
local run's results, and a failing Slurm job is reported with its log and resumed after a fix.

Runs when a Slurm controller answers `sinfo` and the `cluster` extra is installed; otherwise the
tests skip, saying how to get both (CI has no Slurm)."""

import importlib.util
import re
import shutil
import subprocess
import textwrap

import pytest

from conftest import ROOT, assert_same_results, copy_pipeline, result_tables, run_snakemake

# The local test cluster has no accounting database, so job states come from squeue (finished
# jobs stay there for MinJobAge, 1 h in local-slurm.sh: a loaded run of the CI config and its
# variants took 13.5 min, and with 10 min its first jobs were gone when the test asked); a short
# wait before the first check keeps the tests quick.
LOCAL_SLURM = ["--slurm-status-command", "squeue", "--slurm-init-seconds-before-status-checks",
               "5"]


def slurm_answers() -> bool:
    if shutil.which("sinfo") is None:
        return False
    try:
        proc = subprocess.run(["sinfo", "--noheader"], capture_output=True, text=True, timeout=20)
    except subprocess.TimeoutExpired:
        return False
    return proc.returncode == 0 and bool(proc.stdout.strip())


pytestmark = [
    pytest.mark.skipif(not slurm_answers(),
                       reason="no Slurm controller answers `sinfo`; bring up a single-node one "
                              "as root with `bash profiles/slurm/local-slurm.sh`"),
    pytest.mark.skipif(importlib.util.find_spec("snakemake_executor_plugin_slurm") is None,
                       reason="the Slurm executor plugin is missing: pip install -e '.[cluster]'"),
]


def slurm_job_ids(output: str) -> list[str]:
    return re.findall(r"has been submitted with SLURM jobid (\d+)", output)


def finished_jobs(job_ids: list[str]) -> dict[str, tuple[str, str, str]]:
    """State, working directory and comment (``rule_<name>...``, the plugin's: the rule of the
    job, or of a group job's first job) of the given jobs, from squeue's memory of finished jobs."""
    proc = subprocess.run(["squeue", "--noheader", "--states=all", "--jobs", ",".join(job_ids),
                           "--format=%i|%T|%Z|%k"], capture_output=True, text=True, check=True)
    rows = (line.split("|", maxsplit=3) for line in proc.stdout.splitlines() if line.strip())
    return {job: (state, workdir, comment) for job, state, workdir, comment in rows}


def local_rules(output: str) -> set[str]:
    """The rules whose jobs Snakemake ran itself (``localrule NAME:``), not through Slurm."""
    return set(re.findall(r"^localrule (\S+):", output, flags=re.MULTILINE))


TRAINING_VARIANTS = ("ci_six_dof",)  # the CI variant that trains (ci_closure shares)


def test_ci_config_through_slurm_matches_the_local_run(tmp_path, ci_run, variants_run):
    """The nominal study and the CI config's variants (targets all and variants)."""
    work = copy_pipeline(tmp_path / "cluster")
    proc = run_snakemake("--profile", "profiles/slurm", "all", "variants", "--configfile",
                         "tests/config-ci.yaml", *LOCAL_SLURM, cwd=work, timeout=2700)
    output = proc.stdout + proc.stderr
    (tmp_path / "cluster.log").write_text(output)  # for a failure's post-mortem
    assert proc.returncode == 0, output[-3000:]
    assert "Using profiles profiles/slurm and workflow specific profile" in output
    # every job that is not a local rule went through Slurm, and Slurm ran it to completion here
    job_ids = slurm_job_ids(output)
    assert len(job_ids) >= 8, output[-3000:]
    jobs = finished_jobs(job_ids)
    assert set(jobs) == set(job_ids)
    assert {state for state, _, _ in jobs.values()} == {"COMPLETED"}
    assert {workdir for _, workdir, _ in jobs.values()} == {str(work)}
    # the small jobs were bundled (groups in the profile)
    assert "group_evaluation" in output
    # each variant's study trained and evaluated in Slurm jobs of its own, and it ran locally
    # only what the nominal study runs locally (its summaries, figures, tables)
    local = local_rules(output)
    for name in TRAINING_VARIANTS:
        prefix = f"variant_{name}_"
        slurm_rules = {c.removeprefix("rule_") for _, _, c in jobs.values()
                       if c.startswith(f"rule_{prefix}")}
        assert any(r.startswith(f"{prefix}train_expert_") for r in slurm_rules), slurm_rules
        assert any(r.startswith(f"{prefix}train_magail_") for r in slurm_rules), slurm_rules
        ran_here = {r.removeprefix(prefix) for r in local if r.startswith(prefix)}
        assert ran_here and ran_here <= local, (name, ran_here - local)
    assert "claims_matrix" in local
    # same layout and the same numbers as `snakemake --cores 2` (then `variants`) on this machine
    tables = result_tables(work)
    for name in TRAINING_VARIANTS:
        assert f"results/variants/{name}/results/claims.csv" in tables
    assert "results/variants/claims_matrix.csv" in tables
    assert_same_results(tables, result_tables(variants_run))
    assert (work / "results/demos/e0/optimal.h5").stat().st_size > 0


FLAKY_WORKFLOW = '''
rule all:
    input:
        "b.txt",


rule a:
    output:
        "a.txt",
    log:
        "logs/a.log",
    resources:
        mem_mb=100,
        runtime=1,
    shell:
        "echo a > {output} 2> {log}"


rule b:
    input:
        "a.txt",
    output:
        "b.txt",
    log:
        "logs/b.log",
    resources:
        mem_mb=100,
        runtime=1,
    shell:
        "if [ -e fixed ]; then cp {input} {output} 2> {log}; "
        "else echo 'b failed on purpose' > {log}; exit 3; fi"
'''


def test_a_failed_slurm_job_names_its_log_and_a_rerun_resumes(tmp_path):
    (tmp_path / "Snakefile").write_text(textwrap.dedent(FLAKY_WORKFLOW))
    # profiles/default is not in this folder: its show-failed-logs is passed here
    args = ["--profile", str(ROOT / "profiles/slurm"), "--retries", "0", "--show-failed-logs",
            *LOCAL_SLURM]
    failed = run_snakemake(*args, cwd=tmp_path, timeout=600)
    output = failed.stdout + failed.stderr
    assert failed.returncode != 0
    assert "Error in rule b" in output and "logs/b.log" in output, output[-3000:]
    assert "b failed on purpose" in output  # show-failed-logs: the log's content is printed
    assert (tmp_path / "a.txt").exists() and not (tmp_path / "b.txt").exists()
    a_time = (tmp_path / "a.txt").stat().st_mtime_ns

    (tmp_path / "fixed").touch()
    rerun = run_snakemake(*args, cwd=tmp_path, timeout=600)
    output = rerun.stdout + rerun.stderr
    assert rerun.returncode == 0, output[-3000:]
    assert "rule b:" in output and "rule a:" not in output  # only the failed job runs again
    assert len(slurm_job_ids(output)) == 1
    assert (tmp_path / "b.txt").read_text() == "a\n"
    assert (tmp_path / "a.txt").stat().st_mtime_ns == a_time
