"""The generated blocks (auvpaper.docs.blocks) on the CI run with its variants, their first
line (auvpaper.docs.pages.provenance), and `snakemake docs` writing them into the pages."""

import re
import shutil
from pathlib import Path

import pandas as pd

from auvpaper.data.commits import recorded_commit, recorded_date
from auvpaper.docs import blocks
from auvpaper.docs.blocks import BLOCKS, build
from auvpaper.docs.pages import RUN, pages_of, provenance, shown, write_pages
from auvpaper.pipeline.schedule import run_wall

ROOT = Path(__file__).resolve().parents[1]


def test_every_block_is_built_from_the_run(ci_run, variants_run, tmp_path):
    """Each block of the default run and of the variants, from the run's results; the
    comparisons with another run; written into copies of the pages, each in its one page."""
    run = variants_run
    texts = {name: build(name, run, ci_run if b.compare else None)
             for name, b in BLOCKS.items() if b.target in ("all", "variants", "workflow")
             or b.compare}
    assert texts["table3"] == (run / "results/table3.md").read_text()
    claims = pd.read_csv(run / "results/claims.csv")
    for r in claims.itertuples():  # every claim's verdict, in words, from the run
        assert f"- **{r.claim}** {r.statement} **{r.verdict}**" in texts["claims_words"]
    assert (run / "results/layouts/answer.md").read_text().rstrip() in texts["layouts"]
    before = pd.read_csv(ci_run / "results/claims.csv")  # the comparison with an earlier run
    for r in before.merge(claims, on="claim", suffixes=("_b", "_a")).itertuples():
        assert f"| {r.claim} | {r.verdict_b} | {r.verdict_a} |" in texts["numerics"]
    assert "| all benchmarked jobs |" in texts["numerics"]
    assert "| claim | verdict fp32 | verdict bf16 | moved |" in texts["matmul"]
    # the wall times are the runs' own, from their Snakemake logs
    assert f"**{run_wall(run)} (`snakemake` alone, from its log)**" in texts["bench"]
    assert (f"commit {recorded_commit(run / 'results/variants')}: "
            f"**{run_wall(run, 'variants')}**") in texts["variants"]
    # the rule graph is the workflow's, every rule of the default target in it
    assert "[robustness_world]" in texts["rulegraph"] and "[layout_family]" in texts["rulegraph"]
    studies = [p.stem for p in (run / "results/variants").iterdir()
               if (p / "results/table3.csv").exists()]
    assert studies and all(f"({s})" in texts["variants"] or f"{s} " in texts["variants"]
                           for s in studies)
    nominal = pd.read_csv(run / "results/calibration/vehicle.csv")
    left = nominal[(nominal.direction == "left") & (nominal.rotor == -300)].sort_values("rudder")
    assert len(left) and f"nominal {' / '.join(f'{r:.2f}' for r in left.radius_m)} m" in texts[
        "variants"]

    shutil.copy(ROOT / "README.md", tmp_path / "README.md")
    shutil.copytree(ROOT / "docs", tmp_path / "docs")
    copies = {f"{RUN}/{p}": run / p for p in shown(ROOT) if (run / p).exists()}
    assert "run/figures/fig08.png" in copies
    write_pages(tmp_path, {n: t for n, t in texts.items() if t is not None}, copies)
    readme = (tmp_path / "README.md").read_text()
    assert f"<!-- BEGIN table3 -->\n{texts['table3'].rstrip()}\n<!-- END table3 -->" in readme
    graph = (tmp_path / "docs/rulegraph.mmd").read_text()
    assert graph in (tmp_path / "docs/pipeline.md").read_text()
    for copy, source in copies.items():  # the default run's figures and tables, copied
        assert (tmp_path / "docs" / copy).read_bytes() == source.read_bytes()


def test_a_blocks_first_line_names_the_run_it_came_from(ci_run):
    """The default run's blocks: its own record (results/reference.json: commit, CPU, date);
    the workflow's: the last commit that changed the workflow."""
    import json

    about = json.loads((ci_run / "results/reference.json").read_text())["about"]
    played = recorded_commit(ci_run / "results/eval")  # the commit its episodes were played at
    commit = about["commit"] if played.startswith("unknown") else played
    assert provenance(ci_run, "all", []) == (
        f"*From the run of commit {commit} on {about['cpu']}, {about['date']}.*")
    assert provenance(ROOT, "workflow", []).startswith("*From the workflow of commit ")


def test_the_workflows_blocks_name_the_commit_that_changed_the_workflow_not_head(tmp_path):
    """Committing the docs a run wrote moves HEAD, not the workflow's commit: a second
    `snakemake docs` after that commit leaves the workflow's blocks as they are."""
    import subprocess

    from auvpaper.docs.pages import workflow_commit

    assert workflow_commit(tmp_path) == "unknown commit"  # no git checkout

    def commit(path: str, message: str) -> str:
        (tmp_path / path).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / path).write_text(message)
        for args in (["add", path], ["commit", "-qm", message]):
            subprocess.run(["git", "-c", "user.name=t", "-c", "user.email=t@t", *args],
                           cwd=tmp_path, check=True)
        return subprocess.run(["git", "rev-parse", "--short=7", "HEAD"], cwd=tmp_path,
                              capture_output=True, text=True, check=True).stdout.strip()

    subprocess.run(["git", "init", "-q"], cwd=tmp_path, check=True)
    rules = commit("workflow/rules/a.smk", "rules")
    commit("docs/page.md", "docs")
    assert workflow_commit(tmp_path) == rules
    assert commit("Snakefile", "snakefile") == workflow_commit(tmp_path)


def test_a_block_is_registered_once_and_every_page_marker_is_one():
    """Registering a second builder under a block's name fails; the pages' markers are the
    registry's, each in one page."""
    import pytest

    with pytest.raises(ValueError, match="'table3' registered twice"):
        blocks.block("table3")(lambda run: "")
    markers = [m for page in pages_of(ROOT) for m in
               re.findall(r"<!-- BEGIN (\w+) -->", page.read_text())]
    assert sorted(markers) == sorted(set(BLOCKS))


def test_the_rule_graph_is_written_in_one_order_whatever_snakemakes_order():
    head = "---\ntitle: DAG\n---\nflowchart TB\n\tid0[all]\n\tid1[a]\n\tid2[b]"
    tail = "\tstyle id0 fill:#D95757\n\tstyle id1 fill:#57D960"
    one = f"{head}\n\tid2 --> id0\n\tid1 --> id0\n\tid10 --> id2\n{tail}"
    two = f"{head}\n\tid10 --> id2\n\tid2 --> id0\n\tid1 --> id0\n{tail}"
    assert blocks.canonical_graph(one) == blocks.canonical_graph(two) == (
        f"{head}\n\tid1 --> id0\n\tid2 --> id0\n\tid10 --> id2\n{tail}")


def test_the_two_vehicle_models_table_is_the_runs(config, tmp_path):
    """The six_dof_checks block: each manoeuvre's row of results/calibration/six_dof.csv."""
    from auvpaper.io import write_csv
    from auvpaper.sim.calibration import compare_models

    assert blocks.six_dof_checks_block(tmp_path) is None  # the rule did not run: kept
    rows, _ = compare_models(config)
    write_csv(__import__("pandas").DataFrame(rows), tmp_path / "results/calibration/six_dof.csv")
    text = blocks.six_dof_checks_block(tmp_path)
    turn = rows[2]
    assert f"| rudder {turn['rudder']:.3g} rad | {turn['speed_planar']:.3f} / " in text
    assert f"{turn['radius_m_planar']:.3f} / {turn['radius_m_six_dof']:.3f}" in text
    assert len([line for line in text.splitlines() if line.startswith("| ")]) == len(rows) + 1


def test_the_methods_block_is_the_methods_table_and_each_methods_area(tmp_path):
    """The methods block: results/methods/methods.md as written, then each method's mean
    normalised AUC per agent from the methods study's training summary."""
    import pandas as pd

    (tmp_path / "results/methods/results/summary").mkdir(parents=True)
    (tmp_path / "results/methods/methods.md").write_text("| method | x |\n|---|---|\n| a | 1 |\n")
    pd.DataFrame({"method": ["mappo"] * 4 + ["magail_bc_init"] * 2,
                  "agent": ["leader", "follower"] * 3,
                  "auc_normalised": [0.8, 0.6, 0.9, 0.7, 0.94, 0.88]}).to_csv(
        tmp_path / "results/methods/results/summary/training.csv", index=False)
    text = blocks.methods_block(tmp_path)
    assert "| method | x |\n|---|---|\n| a | 1 |" in text
    assert "mappo 0.85 / 0.65; magail_bc_init 0.94 / 0.88." in text


def test_the_six_dof_block_is_the_six_dof_studys_own_verdicts(ci_run, tmp_path):
    """`snakemake six_dof` alone re-judges the 6-DOF study: its block compares that study's
    claims with the nominal ones (no matrix of every variant needed)."""
    from auvpaper.io import write_csv

    assert blocks.six_dof_block(ci_run) is None  # the 6-DOF study did not run there
    nominal = pd.read_csv(ci_run / "results/claims.csv")
    variant = nominal.assign(verdict=["supported"] + list(nominal.verdict[1:]))
    folder = tmp_path / "results/variants/six_dof/results"
    folder.mkdir(parents=True)
    write_csv(nominal, tmp_path / "results/claims.csv")
    write_csv(variant, folder / "claims.csv")
    for table in (tmp_path / "results/table3.csv", folder / "table3.csv"):
        shutil.copy(ci_run / "results/table3.csv", table)
    text = blocks.six_dof_block(tmp_path)
    same = int((nominal.verdict == variant.verdict).sum())
    assert f"**{same} of {len(nominal)} verdicts are the nominal study's**" in text
    if same < len(nominal):
        assert f"- C1 moved: {nominal.verdict[0]} (nominal) → supported (six_dof)." in text
    assert "Dense closure, IPPO's success" in text


def test_a_targets_commit_is_the_one_its_files_record_not_the_checkouts(tmp_path):
    """recorded_commit: the git_commit of the newest HDF5 file under the folder (a target run at
    one commit keeps its label after the checkout moves on); none recorded: unknown. And
    recorded_date: the newest HDF5 file's UTC date."""
    import os

    import h5py

    assert recorded_commit(tmp_path) == "unknown commit" and recorded_date(tmp_path) is None
    for name, commit, age in (("old.h5", "a" * 40, 100), ("new.h5", "b" * 40, 10),
                              ("newest.h5", "unknown", 0)):
        with h5py.File(tmp_path / name, "w") as f:
            f.attrs["git_commit"] = commit
        os.utime(tmp_path / name, (1e9 - age, 1e9 - age))
    assert recorded_commit(tmp_path) == "bbbbbbb"
    assert recorded_date(tmp_path) == "2001-09-09"  # 1e9 s after the epoch, UTC


def test_a_benchmarks_commit_is_the_one_its_json_records(tmp_path):
    """The bench target writes JSON, no HDF5: its block names the commit `auvpaper bench`
    stamped on its rows (it printed "an unknown commit" before), an HDF5 file's wins."""
    import json

    (tmp_path / "env.json").write_text(json.dumps([{"num_envs": 1, "git_commit": "c" * 40}]))
    (tmp_path / "kernels.json").write_text(json.dumps({"cpu": "x"}))
    assert recorded_commit(tmp_path) == "ccccccc"


def test_the_models_block_is_the_bench_targets_median_passes(tmp_path):
    """Block ``models`` (docs/three_d.md): each model's median agent-steps/s, its speed over
    the planar model's and its passes' spread, from rule bench_models' JSON; nothing to show
    before the bench target ran."""
    import json

    from auvpaper.docs.blocks import build

    assert build("models", tmp_path) is None
    rows = [{"model": m, "num_envs": 1024, "steps": 200, "repeats": 5, "agent_steps_per_s": s,
             "ratio_to_first_model": s / 800_000, "pass_seconds": [0.6, 0.5, 0.7]}
            for m, s in (("planar", 800_000), ("three_d", 420_000))]
    (tmp_path / "results/bench").mkdir(parents=True)
    (tmp_path / "results/bench/models.json").write_text(json.dumps(rows))
    text = build("models", tmp_path)
    assert "--repeats 5" in text and "the median of 5 interleaved passes" in text
    assert "| three_d | 420,000 | 0.53 | 0.50-0.70 |" in text


def test_bench_prints_the_commit_it_measured_at(capsys):
    import json

    from auvpaper.cli import main
    from auvpaper.data.demos import git_commit

    assert main(["bench", "env", "--num-envs", "4", "--steps", "5", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["git_commit"] == git_commit()


def test_snakemake_docs_rewrites_the_pages_from_the_run_and_twice_changes_nothing(ci_run,
                                                                                   tmp_path):
    """`snakemake docs` in a finished run's folder: README.md's and docs/' blocks from its
    results (Table 3 here), the wall time from its log; run again, every page stays as is."""
    from conftest import run_snakemake

    work = tmp_path / "run"
    shutil.copytree(ci_run, work, symlinks=True)
    shutil.copy(ROOT / "README.md", work / "README.md")
    shutil.copytree(ROOT / "docs", work / "docs")
    if (ROOT / "CHANGELOG.md").exists():
        shutil.copy(ROOT / "CHANGELOG.md", work / "CHANGELOG.md")

    def docs_run() -> dict[str, bytes]:
        proc = run_snakemake("--cores", "1", "docs", "--configfile", "tests/config-ci.yaml",
                             cwd=work)
        assert proc.returncode == 0, proc.stderr[-3000:]
        pages = [work / "README.md", *sorted((work / "docs").rglob("*"))]
        return {p.relative_to(work).as_posix(): p.read_bytes() for p in pages if p.is_file()}

    first = docs_run()
    table3 = (work / "results/table3.md").read_text().rstrip()
    written = (work / "results/docs/table3.md").read_text()  # rule doc_block's output
    assert written == f"{provenance(work, 'all', [])}\n\n{table3}\n"
    assert f"<!-- BEGIN table3 -->\n{written}<!-- END table3 -->" in first["README.md"].decode()
    assert "(`snakemake` alone, from its log)" in first["docs/pipeline.md"].decode()
    made = {p.stem for p in (work / "results/docs").glob("*.md")}
    assert made == {n for n, b in BLOCKS.items()
                    if b.target in ("all", "workflow") and not b.compare}
    assert all((work / f"results/docs/{n}.md").read_text().startswith("*From the ")
               for n in made)
    assert docs_run() == first


def test_a_targets_first_line_names_its_own_runs_commit_not_a_neighbours(tmp_path):
    """The six_dof target's files sit beside the other variants' under results/: its block
    names the commit its own traces record, not the newest of any variant's."""
    import os

    import h5py

    for name, commit, age in (("six_dof", "a" * 40, 100), ("period_0p2s", "b" * 40, 0)):
        folder = tmp_path / f"results/variants/{name}/results/eval"
        folder.mkdir(parents=True)
        with h5py.File(folder / "original_ippo.h5", "w") as f:
            f.attrs["git_commit"] = commit
        os.utime(folder / "original_ippo.h5", (1e9 - age, 1e9 - age))
        (folder.parent / "claims.csv").write_text("claim\n")
    (tmp_path / "results/calibration").mkdir()
    (tmp_path / "results/calibration/six_dof.csv").write_text("x\n")
    inputs = [tmp_path / "results/calibration/six_dof.csv", tmp_path / "results/reference.json",
              tmp_path / "results/variants/six_dof/results/claims.csv"]
    assert provenance(tmp_path, "six_dof", inputs).startswith("*From the run of commit aaaaaaa")
