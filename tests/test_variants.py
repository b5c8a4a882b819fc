"""Study variants: overlays read and checked (auvpaper.variants), the verdict matrix
(auvpaper.eval.matrix), and the CI config's two tiny variants run as Snakemake modules."""

import json
from pathlib import Path

import h5py
import pandas as pd
import pytest

from auvpaper.config import ConfigError, load_config
from auvpaper.eval.matrix import verdict_matrix
from auvpaper.variants import read_variant, read_variants
from conftest import Processes, background, target_on_ci_copy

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


def claims(verdicts: dict[str, str]) -> tuple[pd.DataFrame, pd.DataFrame]:
    table = pd.DataFrame({"claim": list(verdicts), "statement": list(verdicts),
                          "verdict": list(verdicts.values()), "detectable": ""})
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


# ------------------------------------------------------------------ the CI config's variants

VARIANT_CONFIG = ["--configfile", "tests/config-ci.yaml"]


@background("variants_run")
def run_variants(folder: Path, procs: Processes, earlier: dict) -> Path:
    """`snakemake variants` in a copy of the finished CI run (its nominal study reused)."""
    return target_on_ci_copy("variants", folder, procs, earlier["ci_run"].result())


@pytest.fixture(scope="session")
def variants_run(_background):
    return _background["variants_run"].result()


def test_the_variants_write_the_matrix_table3_and_figure(variants_run):
    out = variants_run / "results/variants"
    matrix = pd.read_csv(out / "claims_matrix.csv")
    assert list(matrix.claim) == [f"C{i}" for i in range(1, 12)]
    for study in ("nominal", "ci_period", "ci_current"):
        assert set(matrix[f"{study}_verdict"]) <= {"supported", "not supported", "inconclusive"}
    nominal = pd.read_csv(variants_run / "results/claims.csv")
    assert list(matrix.nominal_verdict) == list(nominal.verdict)
    text = (out / "claims_matrix.md").read_text()
    assert "| robust |" in text and "detectable difference" in text
    assert "ci_period" in (out / "table3.md").read_text()
    assert (variants_run / "figures/variants/claims_matrix.png").stat().st_size > 10_000
    robust = pd.read_csv(out / "claims.csv")  # the nominal claims table gains the column
    assert list(robust.verdict) == list(nominal.verdict)
    assert list(robust.robust) == list(matrix.robust)
    for r in robust.itertuples():
        disagree = {s for s in ("ci_period", "ci_current")
                    if matrix.set_index("claim").loc[r.claim, f"{s}_verdict"] != r.verdict}
        assert set(str(r.differs_in).split()) - {"nan"} == disagree


def test_a_variants_overlay_reaches_its_jobs(variants_run):
    demos = variants_run / "results/variants/ci_period/results/demos/e0/optimal.h5"
    with h5py.File(demos) as f:
        config = json.loads(f["config"][()])
    assert config["sim"]["control_period_s"] == 0.8
    assert config["world"]["time_limit_steps"] == 225
    with h5py.File(variants_run / "results/demos/e0/optimal.h5") as f:
        assert json.loads(f["config"][()])["sim"]["control_period_s"] == 0.4


def test_editing_one_variant_reruns_only_that_variant(variants_run, tmp_path):
    from test_workflow import snakemake

    path = variants_run / "tests/variants/ci_current.yaml"
    original = path.read_text()
    try:
        path.write_text(original.replace("[0.0, 0.6]", "[0.0, 0.5]"))
        proc = snakemake("-n", "--cores", "2", "variants", *VARIANT_CONFIG, cwd=variants_run)
    finally:
        path.write_text(original)
    assert proc.returncode == 0, proc.stderr[-2000:]
    rules = {line.split()[1].rstrip(":") for line in proc.stdout.splitlines()
             if line.startswith(("rule ", "localrule "))}
    assert "variant_ci_current_train_ippo_seeds1-2" in rules
    assert rules - {"variants", "claims_matrix", "variant_ci_current"} == {
        r for r in rules if r.startswith("variant_ci_current_")}
