"""docs/refresh.py on the CI run with its variants: every generated block of the README and
docs/ is rewritten from the run's results, and the figures shown are copied."""

import importlib.util
import re
import shutil
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _refresh_module():
    spec = importlib.util.spec_from_file_location("refresh", ROOT / "docs/refresh.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_refresh_rewrites_every_block_from_the_run(ci_run, variants_run, tmp_path):
    refresh = _refresh_module()
    shutil.copy(ROOT / "README.md", tmp_path / "README.md")
    shutil.copytree(ROOT / "docs", tmp_path / "docs")
    refresh.refresh(variants_run, tmp_path, wall="1 min 2 s", before=ci_run,
                    variants_wall="1 min 3 s", bf16=ci_run)
    readme = (tmp_path / "README.md").read_text()
    table3 = (variants_run / "results/table3.md").read_text().rstrip()
    assert f"<!-- BEGIN table3 -->\n{table3}\n<!-- END table3 -->" in readme
    pages = [readme] + [p.read_text() for p in (tmp_path / "docs").glob("*.md")]
    names = {n for page in pages for n in re.findall(r"<!-- BEGIN (\w+) -->", page)}
    assert {"table3", "claims", "claims_words", "columns", "variants", "bench", "robustness",
            "rulegraph", "layouts", "numerics", "matmul", "lengths", "six_dof"} <= names
    answer = (variants_run / "results/layouts/answer.md").read_text().rstrip()
    assert answer in (tmp_path / "docs/robustness.md").read_text()
    claims = __import__("pandas").read_csv(variants_run / "results/claims.csv")
    for r in claims.itertuples():  # every claim's verdict, in words, from the run
        assert f"- **{r.claim}** {r.statement} **{r.verdict}**" in readme
    speed = (tmp_path / "docs/numerics.md").read_text()  # the comparison with an earlier run
    before = __import__("pandas").read_csv(ci_run / "results/claims.csv")
    for r in before.merge(claims, on="claim", suffixes=("_b", "_a")).itertuples():
        assert f"| {r.claim} | {r.verdict_b} | {r.verdict_a} |" in speed
    assert "| all benchmarked jobs |" in speed
    assert "| claim | verdict fp32 | verdict bf16 | moved |" in speed  # training.matmul's
    pipeline = (tmp_path / "docs/pipeline.md").read_text()
    assert "**1 min 2 s**" in pipeline  # the measured wall time, as given
    # the rule graph is the workflow's, every rule of the default target in it
    graph = (tmp_path / "docs/rulegraph.mmd").read_text()
    assert graph in pipeline and "[robustness_world]" in graph and "[layout_family]" in graph
    variants = (tmp_path / "docs/variants.md").read_text()
    studies = [p.stem for p in (variants_run / "results/variants").iterdir()
               if (p / "results/table3.csv").exists()]
    assert studies and all(f"({s})" in variants or f"{s} " in variants for s in studies)
    assert "**1 min 3 s**" in variants  # the variants' wall time, as given
    assert f"commit {refresh._ran_at(variants_run / 'results/variants')}: **1 min 3 s**" in variants
    nominal = __import__("pandas").read_csv(variants_run / "results/calibration/vehicle.csv")
    left = nominal[(nominal.direction == "left") & (nominal.rotor == -300)].sort_values("rudder")
    assert len(left) and "- Turning radius at rudder " in variants
    assert f"nominal {' / '.join(f'{r:.2f}' for r in left.radius_m)} m" in variants
    matrix = __import__("pandas").read_csv(variants_run / "results/variants/claims_matrix.csv")
    same = (matrix.nominal_verdict == matrix.ci_six_dof_verdict).sum()
    vehicle = (tmp_path / "docs/vehicle.md").read_text()  # the 6-DOF variant against nominal
    assert f"**{same} of {len(matrix)} verdicts are the nominal study's**" in vehicle
    assert (tmp_path / "docs/variants/six_dof_fig08.png").read_bytes() == (
        variants_run / "results/variants/ci_six_dof/figures/fig08.png").read_bytes()
    for target, source, copy in refresh.COPIES:  # the default run's figures, copied
        if target is None and source.endswith(".png"):
            assert (tmp_path / "docs" / copy).read_bytes() == (variants_run / source).read_bytes()


def test_the_rule_graph_is_written_in_one_order_whatever_snakemakes_order():
    refresh = _refresh_module()
    head = "---\ntitle: DAG\n---\nflowchart TB\n\tid0[all]\n\tid1[a]\n\tid2[b]"
    tail = "\tstyle id0 fill:#D95757\n\tstyle id1 fill:#57D960"
    one = f"{head}\n\tid2 --> id0\n\tid1 --> id0\n\tid10 --> id2\n{tail}"
    two = f"{head}\n\tid10 --> id2\n\tid2 --> id0\n\tid1 --> id0\n{tail}"
    assert refresh.canonical_graph(one) == refresh.canonical_graph(two) == (
        f"{head}\n\tid1 --> id0\n\tid2 --> id0\n\tid10 --> id2\n{tail}")


def test_the_two_vehicle_models_table_is_the_runs(config, tmp_path):
    """The six_dof_checks block: each manoeuvre's row of results/calibration/six_dof.csv."""
    from auvpaper.io import write_csv
    from auvpaper.sim.calibration import compare_models

    refresh = _refresh_module()
    assert refresh.six_dof_checks_block(tmp_path) is None  # the rule did not run: kept
    rows, _ = compare_models(config)
    write_csv(__import__("pandas").DataFrame(rows), tmp_path / "results/calibration/six_dof.csv")
    text = refresh.six_dof_checks_block(tmp_path)
    turn = rows[2]
    assert f"| rudder {turn['rudder']:.3g} rad | {turn['speed_planar']:.3f} / " in text
    assert f"{turn['radius_m_planar']:.3f} / {turn['radius_m_six_dof']:.3f}" in text
    assert len([line for line in text.splitlines() if line.startswith("| ")]) == len(rows) + 1


def test_the_methods_block_is_the_methods_table_and_each_methods_area(tmp_path):
    """The methods block: results/methods/methods.md as written, then each method's mean
    normalised AUC per agent from the methods study's training summary."""
    import pandas as pd

    refresh = _refresh_module()
    (tmp_path / "results/methods/results/summary").mkdir(parents=True)
    (tmp_path / "results/methods/methods.md").write_text("| method | x |\n|---|---|\n| a | 1 |\n")
    pd.DataFrame({"method": ["mappo"] * 4 + ["magail_bc_init"] * 2,
                  "agent": ["leader", "follower"] * 3,
                  "auc_normalised": [0.8, 0.6, 0.9, 0.7, 0.94, 0.88]}).to_csv(
        tmp_path / "results/methods/results/summary/training.csv", index=False)
    text = refresh.methods_block(tmp_path)
    assert "| method | x |\n|---|---|\n| a | 1 |" in text
    assert "mappo 0.85 / 0.65; magail_bc_init 0.94 / 0.88." in text


def test_a_targets_commit_is_the_one_its_files_record_not_the_checkouts(tmp_path):
    """_ran_at: the git_commit of the newest HDF5 file under the folder (a target run at one
    commit keeps its label after the checkout moves on); none recorded: unknown."""
    import os

    import h5py

    refresh = _refresh_module()
    assert refresh._ran_at(tmp_path) == "unknown commit"
    for name, commit, age in (("old.h5", "a" * 40, 100), ("new.h5", "b" * 40, 10),
                              ("newest.h5", "unknown", 0)):
        with h5py.File(tmp_path / name, "w") as f:
            f.attrs["git_commit"] = commit
        os.utime(tmp_path / name, (1e9 - age, 1e9 - age))
    assert refresh._ran_at(tmp_path) == "bbbbbbb"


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
    assert f"<!-- BEGIN table3 -->\n{table3}\n<!-- END table3 -->" in first["README.md"].decode()
    assert "(`snakemake` alone, from its log)" in first["docs/pipeline.md"].decode()
    assert not (work / "results").joinpath("docs").exists()  # it wrote the pages, nothing else
    assert docs_run() == first
