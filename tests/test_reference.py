"""A run against a reference run (auvpaper.eval.reference, `auvpaper compare`) on synthetic
studies whose answer is known: a run agrees with itself, a broken one does not."""

import json

import pytest
import synthetic as syn
from test_claims import FAST

from auvpaper.cli import main
from auvpaper.eval.claims import CLAIMS
from auvpaper.eval.reference import (
    PACKAGED,
    compare,
    format_comparison,
    load_reference,
    reference_data,
    run_reference,
    write_reference,
)
from auvpaper.eval.stats import Bootstrap
from auvpaper.eval.verdicts import Study, claims_tables
from auvpaper.plots.markdown import table3

B = Bootstrap(resamples=500)


def _run(folder, success_shift=0.0, paper_like=True):
    """A run folder with the four tables `compare` reads; IPPO's success moved by the shift."""
    training, evaluation, delays, sel = syn.scenario(paper_like=paper_like)
    ippo = evaluation.method == "ippo"
    evaluation.loc[ippo, "success_rate"] = (evaluation.loc[ippo, "success_rate"]
                                            + success_shift).clip(0, 1)
    study = Study(training, evaluation, delays, sel, syn.ROLES, syn.DEMOS, "magail_optimal",
                  FAST)
    claims, parts = claims_tables(CLAIMS, study)
    t3 = table3(evaluation, list(syn.TASKS), syn.ROLES, B)
    r = folder / "results"
    (r / "eval").mkdir(parents=True)
    for name, frame in (("table3.csv", t3), ("eval/summary.csv", evaluation),
                        ("claims.csv", claims), ("claims_parts.csv", parts)):
        frame.to_csv(r / name, index=False)
    write_reference(reference_data(t3, evaluation, claims, parts, {"cpu": "test CPU"}),
                    r / "reference.json")
    return folder


def test_a_run_agrees_with_itself(tmp_path):
    run = run_reference(_run(tmp_path / "a"))
    table = compare(run, run, B)
    cells, claims = table[table.kind == "table3"], table[table.kind == "claim"]
    assert len(cells) == 6 and cells.agrees.all()
    assert len(claims) == 11 and claims.same_verdict.all() and not claims.contradiction.any()
    text = format_comparison(table, run, run)
    assert "Run: test CPU" in text and "consistent with the reference: a draw" in text


def test_a_broken_run_is_told_from_a_draw(tmp_path):
    good = run_reference(_run(tmp_path / "a"))
    broken = run_reference(_run(tmp_path / "b", success_shift=-0.3))
    table = compare(broken, good, B)
    cells = table[table.kind == "table3"].set_index("item")
    assert not cells.loc["original IPPO", "agrees"]
    assert cells.loc["original MAGAIL", "agrees"]  # untouched
    assert "NOT consistent with the reference" in format_comparison(table, broken, good)
    contrary = run_reference(_run(tmp_path / "c", paper_like=False))
    claims = compare(contrary, good, B).query("kind == 'claim'").set_index("item")
    assert claims.loc["C1", "contradiction"] and not claims.loc["C1", "same_verdict"]


def test_compare_on_the_command_line(tmp_path, capsys):
    run = _run(tmp_path / "a")
    assert main(["compare", str(run), str(run / "results" / "reference.json")]) == 0
    assert "| original IPPO |" in capsys.readouterr().out
    assert main(["compare", str(run), str(run / "results" / "reference.json"), "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert {r["kind"] for r in rows} == {"table3", "claim"}
    assert main(["compare", str(tmp_path / "nowhere")]) == 2
    assert "run snakemake there first" in capsys.readouterr().err
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"version": 99}))
    assert main(["compare", str(run), str(bad)]) == 2
    assert "version 99" in capsys.readouterr().err



def test_the_published_reference_is_shipped_and_readable():
    if not PACKAGED.is_file():
        pytest.fail(f"{PACKAGED} missing: copy results/reference.json of the reference run")
    data = load_reference(PACKAGED)
    assert data["about"]["cpu"] and len(data["table3"]) == 6 and len(data["claims"]) == 11
    assert len(data["about"]["experts"]) == len(data["about"]["seeds"])  # one expert per seed


def test_a_rejudged_reference_names_the_run_not_the_checkout(tmp_path):
    """about: the commit and date the evaluation's traces record (a re-judge at a later checkout
    wrote its own commit there), the checkout's only where no trace records one."""
    import os

    import h5py

    from auvpaper.data.demos import git_commit
    from auvpaper.eval.reference import run_about

    assert run_about(tmp_path, "cpu", [0], [1])["commit"] == git_commit()[:7]
    with h5py.File(tmp_path / "original_ippo.h5", "w") as f:
        f.attrs["git_commit"] = "8bca406" + "0" * 33
    os.utime(tmp_path / "original_ippo.h5", (1e9, 1e9))
    about = run_about(tmp_path, "AMD EPYC", [0, 1], [1, 2])
    assert about == {"cpu": "AMD EPYC", "commit": "8bca406", "date": "2001-09-09",
                     "experts": [0, 1], "seeds": [1, 2]}
