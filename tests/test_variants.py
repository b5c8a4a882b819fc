"""Study variants: overlays read and checked (auvpaper.pipeline.derived), the verdict matrix
(auvpaper.eval.matrix), and the CI config's two tiny variants run as Snakemake modules."""

import json
from pathlib import Path

import h5py
import numpy as np
import pandas as pd
import pytest

from auvpaper.config import ConfigError, load_config
from auvpaper.eval.matrix import verdict_matrix
from auvpaper.pipeline.derived import read_variant, read_variants, shared_training

BASE = load_config().merged


def write(tmp_path: Path, name: str, text: str) -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def test_a_variant_is_merged_over_the_config_and_names_its_reason(tmp_path):
    v = read_variant(write(tmp_path, "fast.yaml", "# Why: faster.\nsim: {control_period_s: 0.2}\n"),
                     BASE)
    assert (v.name, v.reason) == ("fast", "Why: faster.")
    assert v.config["sim"]["control_period_s"] == 0.2
    assert v.config["sim"]["physics_step_s"] == BASE["sim"]["physics_step_s"]
    assert v.config["variants"] == []  # a variant's study has no variants of its own


@pytest.mark.parametrize("name, text, message", [
    ("typo.yaml", "# r\nsim: {control_period: 0.2}\n", "typo.yaml.*control_period"),
    ("range.yaml", "# r\ncurrent: {speed_max: -1.0}\n", "range.yaml.*speed_max"),
    ("noreason.yaml", "sim: {control_period_s: 0.2}\n", "noreason.yaml.*comment"),
    ("Bad-Name.yaml", "# r\n", "Bad-Name"),
    ("nested.yaml", "# r\nvariants: [x.yaml]\n", "nested.yaml.*variants of its own"),
    ("list.yaml", "# r\n- 1\n", "list.yaml.*mapping"),
])
def test_a_bad_variant_file_is_a_clear_error_naming_the_file(tmp_path, name, text, message):
    with pytest.raises(ConfigError, match=message):
        read_variant(write(tmp_path, name, text), BASE)


def test_a_missing_variant_file_and_a_repeated_name_are_errors(tmp_path):
    with pytest.raises(ConfigError, match="nosuch.yaml.*cannot be read"):
        read_variant(tmp_path / "nosuch.yaml", BASE)
    a = write(tmp_path, "a.yaml", "# r\n")
    (tmp_path / "sub").mkdir()
    b = write(tmp_path / "sub", "a.yaml", "# r\n")
    with pytest.raises(ConfigError, match="used twice"):
        read_variants([str(a), str(b)], BASE)


ALL = ("magail_optimal", "magail_suboptimal", "magail_uniform", "ippo", "ippo_tuned", "bc")
PPO = ("ippo", "ippo_tuned")  # the methods that learn from no demonstrations
MAGAIL = ("magail_optimal", "magail_suboptimal", "magail_uniform")


@pytest.mark.parametrize("overlay, experts, methods", [
    # evaluation keys: the training chain reads none of them
    ("tasks: {dense_closure: {rings: [{centre: [85.0, 0.0], radius: 15.0, slots: 32, "
     "cylinder_radius: 1.5, open_slots: [31, 0, 1, 15, 16, 17]}]}}\n", True, ALL),
    ("evaluation: {episodes: 50}\ndelay_sweep: {delays: [0.0, 1.0]}\n", True, ALL),
    ("claims: {table3_points: 0.2}\nlayouts: {per_level: 5}\n", True, ALL),
    # how seeds are grouped into jobs changes no run
    ("runs: {seeds_per_job: 2}\nexperts: {seeds_per_job: 1}\n", True, ALL),
    # fewer seeds: a run depends on its own seed only; a seed the nominal study lacks: its own
    ("runs: {seeds: [1, 2, 3, 4, 5]}\n", True, ALL),
    ("runs: {seeds: [1, 11]}\n", True, ()),
    # the environment the training sees: nothing shared
    ("sim: {control_period_s: 0.8}\n", False, ()),
    ("tasks: {original: {obstacles: []}}\n", False, ()),
    ("current: {speed_max: 0.6}\n", False, ()),
    # the experts' selection: the runs that learn from no demonstrations only
    ("experts: {targets: {optimal: [190.0, 190.0]}}\n", False, PPO),
    # one method's or one kind's settings: the rest is shared
    ("bc: {epochs: 31}\n", True, (*MAGAIL, *PPO)),
    ("magail: {reward_form: negative}\n", True, (*PPO, "bc")),
])
def test_a_variant_shares_each_training_job_whose_reads_are_the_nominal_ones(
        tmp_path, overlay, experts, methods):
    v = read_variant(write(tmp_path, "v.yaml", "# r\n" + overlay), BASE)
    shared = shared_training(v.config, BASE)
    assert shared.experts is experts
    assert set(shared.methods) == set(methods)
    assert shared.everything is (experts and set(methods) == set(ALL))


def test_the_shipped_variants_share_training_only_where_they_change_evaluation():
    shipped = {v.name: shared_training(v.config, BASE) for v in read_variants(BASE["variants"],
                                                                               BASE)}
    assert {n for n, s in shipped.items() if s.everything} == {"tight_closure"}
    assert all(s.nothing for n, s in shipped.items() if n != "tight_closure")


def claims(verdicts: dict[str, str]) -> tuple[pd.DataFrame, pd.DataFrame]:
    table = pd.DataFrame({"claim": list(verdicts), "statement": list(verdicts),
                          "verdict": list(verdicts.values()), "mde_80": ""})
    parts = pd.DataFrame({"claim": list(verdicts), "subset": "all", "part": "effect",
                          "point": 0.1, "low": 0.0, "high": 0.2})
    return table, parts


def test_robust_means_the_same_verdict_in_every_study():
    matrix = verdict_matrix({
        "nominal": claims({"C1": "supported", "C2": "not supported", "C3": "inconclusive"}),
        "a": claims({"C1": "supported", "C2": "inconclusive", "C3": "inconclusive"}),
        "b": claims({"C1": "supported", "C2": "not supported"}),  # C3 not judged in b
    })
    assert list(matrix.robust) == [True, False, False]
    assert list(matrix.a_verdict) == ["supported", "inconclusive", "inconclusive"]
    assert matrix.nominal_estimate.iloc[0] == "effect: +0.1 [+0, +0.2]"


def test_the_nominal_claims_gain_the_robustness_of_each_verdict():
    from auvpaper.eval.matrix import claims_with_robustness

    studies = {"nominal": claims({"C1": "supported", "C2": "not supported"}),
               "a": claims({"C1": "supported", "C2": "inconclusive"}),
               "b": claims({"C1": "supported", "C2": "supported"})}
    table = claims_with_robustness(studies["nominal"][0], verdict_matrix(studies), list(studies))
    assert list(table.robust) == [True, False]
    assert list(table.differs_in) == ["", "a b"]
    assert list(table.verdict) == ["supported", "not supported"]  # the nominal verdicts


def test_a_variants_success_is_set_against_the_nominal_studys_paired_by_seed():
    """success_differences: variant - nominal per task and method, its CI paired by seed (a
    shift every seed shares is resolved though the seeds spread widely; none is not)."""
    from auvpaper.eval.matrix import success_differences
    from auvpaper.eval.stats import Bootstrap

    seeds = np.arange(1, 11)
    base = np.linspace(0.55, 0.95, 10)  # seeds spread widely, each with its expert replicate

    def summary(rates, method="ippo"):
        return pd.DataFrame({"method": method, "seed": seeds, "task": "dense_closure",
                             "greedy": False, "episodes": 100, "success_rate": rates,
                             "expert": seeds - 1})

    table = success_differences({"nominal": summary(base), "lower": summary(base - 0.08),
                                 "same": summary(base.copy()),
                                 "other": summary(base, "magail_optimal")}, Bootstrap())
    rows = table.set_index("study")
    assert list(table.study) == ["lower", "same"]  # no nominal runs of that method: none
    assert rows.loc["lower", "difference"] == pytest.approx(-0.08)
    assert rows.loc["lower", "moved"] == "lower" and bool(rows.loc["lower", "paired"])
    assert rows.loc["same", "moved"] == "not resolved"
    assert rows.loc["same", "low"] < 0 < rows.loc["same", "high"]  # the episodes' noise


# ------------------------------------------------------------------ the CI config's variants

VARIANT_CONFIG = ["--configfile", "tests/config-ci.yaml"]
# ci_six_dof trains its whole chain, ci_closure shares all of the training (a study that shares
# all but the MAGAIL runs: the mechanism's retrained levels, tests/test_mechanism.py)
CI_VARIANTS = ("ci_six_dof", "ci_closure")


# variants_run (conftest): `snakemake variants` in a copy of the finished CI run


def test_the_variants_write_the_matrix_table3_and_figure(variants_run):
    out = variants_run / "results/variants"
    matrix = pd.read_csv(out / "claims_matrix.csv")
    assert list(matrix.claim) == [f"C{i}" for i in range(1, 12)]
    for study in ("nominal", *CI_VARIANTS):
        assert set(matrix[f"{study}_verdict"]) <= {"supported", "not supported", "inconclusive"}
    nominal = pd.read_csv(variants_run / "results/claims.csv")
    assert list(matrix.nominal_verdict) == list(nominal.verdict)
    text = (out / "claims_matrix.md").read_text()
    assert "| robust |" in text and "minimum detectable effect" in text
    differences = pd.read_csv(out / "differences.csv")  # success, variant - nominal, paired
    assert set(differences.study) == set(CI_VARIANTS)
    runs = differences[differences.method != "expert"]  # a variant's own experts: other seeds
    assert len(runs) and runs.paired.all()
    assert "| study | task | method | nominal | variant |" in text
    assert "ci_six_dof" in (out / "table3.md").read_text()
    assert (variants_run / "figures/variants/claims_matrix.png").stat().st_size > 10_000
    for study in CI_VARIANTS:  # and each variant's study, as `variant_{name}` makes it
        folder = out / study
        for name in ("results/calibration/vehicle.csv", "results/summary/experts.csv",
                     "figures/fig08.png"):
            assert (folder / name).stat().st_size > 0, (study, name)
    robust = pd.read_csv(out / "claims.csv")  # the nominal claims table gains the column
    assert list(robust.verdict) == list(nominal.verdict)
    assert list(robust.robust) == list(matrix.robust)
    for r in robust.itertuples():
        disagree = {s for s in CI_VARIANTS
                    if matrix.set_index("claim").loc[r.claim, f"{s}_verdict"] != r.verdict}
        assert set(str(r.differs_in).split()) - {"nan"} == disagree


def test_a_variants_overlay_reaches_its_jobs(variants_run):
    demos = variants_run / "results/variants/ci_six_dof/results/demos/e0/optimal.h5"
    with h5py.File(demos) as f:
        config = json.loads(f["config"][()])
    assert config["vehicle"]["model"] == "six_dof"
    assert config["current"]["speed_max"] == 0.6
    with h5py.File(variants_run / "results/demos/e0/optimal.h5") as f:
        nominal = json.loads(f["config"][()])
    assert nominal["vehicle"]["model"] == "planar" and nominal["current"]["speed_max"] != 0.6


def test_editing_one_variant_reruns_only_that_variant(variants_run, tmp_path):
    from test_workflow import snakemake

    path = variants_run / "tests/variants/ci_six_dof.yaml"
    original = path.read_text()
    try:
        path.write_text(original.replace("[0.0, 0.6]", "[0.0, 0.5]"))
        proc = snakemake("-n", "--cores", "2", "variants", *VARIANT_CONFIG, cwd=variants_run)
    finally:
        path.write_text(original)
    assert proc.returncode == 0, proc.stderr[-2000:]
    rules = {line.split()[1].rstrip(":") for line in proc.stdout.splitlines()
             if line.startswith(("rule ", "localrule "))}
    assert "variant_ci_six_dof_train_ippo_seeds1-2" in rules
    assert rules - {"variants", "claims_matrix", "variant_ci_six_dof"} == {
        r for r in rules if r.startswith("variant_ci_six_dof_")}


def test_an_evaluation_only_variant_evaluates_the_nominal_training(variants_run):
    """ci_closure changes the dense closure only: it reads the nominal study's experts,
    demonstrations and runs in place (no training job of its own ran, no file of its own
    shares them, no link to them), and its evaluation of those policies equals the nominal one
    on the tasks it did not change."""
    variant = variants_run / "results/variants/ci_closure"
    for shared in ("results/experts", "results/demos", "results/runs"):
        assert not (variant / shared).exists(), shared
    assert not (variant / "logs/train").exists()
    assert not (variant / "benchmarks/train_expert").exists()
    nominal = {(p.stat().st_dev, p.stat().st_ino) for top in ("results", "figures")
               for p in (variants_run / top).rglob("*")
               if p.is_file() and "variants" not in p.relative_to(variants_run).parts}
    ours = [p for p in variant.rglob("*") if p.is_file()]
    assert ours and not [p for p in ours if (p.stat().st_dev, p.stat().st_ino) in nominal]
    for method, seed in (("magail_optimal", 1), ("ippo", 2), ("bc", 1)):
        ours = pd.read_csv(variant / f"results/eval/{method}/seed{seed}/metrics.csv")
        nominal = pd.read_csv(variants_run / f"results/eval/{method}/seed{seed}/metrics.csv")
        same = ours.task != "dense_closure"
        pd.testing.assert_frame_equal(ours[same].reset_index(drop=True),
                                      nominal[same].reset_index(drop=True), check_exact=True)
    # its dense closure is the tighter ring (the CI's untrained policies may fail before they
    # meet it, so the metrics need not differ; the traces record the layout they ran on)
    with h5py.File(variant / "results/eval/ippo/seed1/dense_closure.h5") as f:
        ring = json.loads(f["config"][()])["tasks"]["dense_closure"]["rings"][0]
    assert ring["radius"] == 15.0


def test_an_edit_of_the_nominal_training_reaches_a_variant_that_shares_it(variants_run,
                                                                          tmp_path):
    from test_workflow import snakemake

    override = tmp_path / "override.yaml"
    override.write_text("bc: {epochs: 3}\n")
    proc = snakemake("-n", "--cores", "2", "variants", *VARIANT_CONFIG, str(override),
                     cwd=variants_run)
    assert proc.returncode == 0, proc.stderr[-2000:]
    rules = {line.split()[1].rstrip(":") for line in proc.stdout.splitlines()
             if line.startswith(("rule ", "localrule "))}
    # the nominal BC runs retrain; the variant that shares them evaluates them again; the
    # variants with their own training retrain their own BC runs
    assert {"train_bc_seeds1-2", "variant_ci_closure_evaluate_bc_seeds1-2",
            "variant_ci_six_dof_train_bc_seeds1-2"} <= rules
    assert not {r for r in rules if r.startswith("variant_ci_closure_train_")}
    # a study that shares the BC runs but not MAGAIL's: the mechanism's retrained levels
    # (test_mechanism.py), the same sharing


def test_editing_an_evaluation_only_variant_reruns_its_evaluation_only(variants_run):
    from test_workflow import snakemake

    path = variants_run / "tests/variants/ci_closure.yaml"
    original = path.read_text()
    try:
        path.write_text(original.replace("radius: 15.0", "radius: 16.0"))
        proc = snakemake("-n", "--cores", "2", "variants", *VARIANT_CONFIG, cwd=variants_run)
    finally:
        path.write_text(original)
    assert proc.returncode == 0, proc.stderr[-2000:]
    rules = {line.split()[1].rstrip(":") for line in proc.stdout.splitlines()
             if line.startswith(("rule ", "localrule "))}
    assert "variant_ci_closure_evaluate_ippo_seeds1-2" in rules
    assert rules - {"variants", "claims_matrix", "variant_ci_closure"} == {
        r for r in rules if r.startswith("variant_ci_closure_")}
    assert not {r for r in rules if "train" in r}  # no training, its own or the nominal


def test_the_variants_write_only_under_their_own_folders():
    """Every job that `snakemake variants` adds to the nominal study's writes under
    results/variants/ or figures/variants/ only (the shared training's files are read in place,
    never rewritten, linked or touched), so running the variants never makes the nominal study
    stale, however many files a variant shares and however coarse the file-time clock."""
    from test_workflow import job_outputs, snakemake

    proc = snakemake("-n", "--cores", "2", "variants", *VARIANT_CONFIG)
    assert proc.returncode == 0, proc.stderr[-2000:]
    jobs = job_outputs(proc.stdout)
    nominal = job_outputs(snakemake("-n", "--cores", "2", *VARIANT_CONFIG).stdout)
    added = {rule: outs for rule, outs in jobs.items() if rule not in nominal}
    assert any(r.startswith("variant_ci_closure_evaluate_") for r in added)
    stray = {rule: [f for f in outs if not f.startswith(("results/variants/",
                                                          "figures/variants/"))]
             for rule, outs in added.items()}
    assert not {rule: outs for rule, outs in stray.items() if outs}
    # ci_closure's evaluation takes the nominal runs as inputs, under their own paths
    closure = proc.stdout.split("rule variant_ci_closure_evaluate_ippo_seeds1-2:")[1]
    assert closure.split("\n")[1].strip() == ("input: results/runs/ippo/seed1/final.pt, "
                                              "results/runs/ippo/seed2/final.pt")
