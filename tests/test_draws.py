"""Draws of the study (config key draws): the config of a draw, the side-by-side tables, and
`snakemake draws draws_paper_sized` on the CI config."""

import numpy as np
import pandas as pd
import pytest

from auvpaper.config import ConfigError, load_config
from auvpaper.eval.draws import compare_draws, summary
from auvpaper.eval.paper_sized import side_by_side, side_by_side_markdown
from auvpaper.pipeline.derived import ROLLOUT_SEEDS, draw_config
from conftest import CI_CONFIG, Processes, background, target_on_ci_copy


def test_a_draw_moves_every_seed_and_shares_none():
    base = load_config().merged
    d = draw_config(base, 2)
    assert d["runs"]["seeds"] == [s + 200 for s in base["runs"]["seeds"]]
    assert d["experts"]["seeds"] == [s + 200 for s in base["experts"]["seeds"]]
    for section, key in ROLLOUT_SEEDS:
        assert d[section][key] == base[section][key] + 2_000_000, (section, key)
    assert d["variants"] == d["formations"] == [] and d["draws"]["count"] == 0
    assert d["claims"] == base["claims"]  # the analysis is the same, only the draw differs
    assert base["runs"]["seeds"][0] == 1  # the nominal config is left as it was


def test_a_seed_step_that_lands_on_nominal_seeds_is_refused():
    base = load_config(overrides={"draws": {"seed_step": 5}}).merged
    # the ten expert replicates 0-9 moved by 5 land on 5-9 first
    with pytest.raises(ConfigError, match=r"draws.seed_step = 5 moves experts.seeds onto seeds "
                                          r"\[5, 6, 7, 8, 9\]"):
        draw_config(base, 1)
    base["experts"]["seeds"] = [0, 1, 2]
    with pytest.raises(ConfigError, match=r"draws.seed_step = 5 moves runs.seeds onto seeds "
                                          r"\[6, 7, 8, 9, 10\]"):
        draw_config(base, 1)


def _table3(rate: float, low: float, high: float) -> pd.DataFrame:
    return pd.DataFrame([{"task": "dense_closure", "algorithm": a, "success_rate": rate,
                          "success_rate_low": low, "success_rate_high": high}
                         for a in ("MAGAIL", "IPPO")])


def _claims(verdict: str, point: float, low: float, high: float):
    claims = pd.DataFrame({"claim": ["C1"], "verdict": [verdict]})
    parts = pd.DataFrame({"claim": ["C1", "C1"], "subset": ["all", "e0"],
                          "part": ["leader AUC"] * 2, "point": [point, 9.0],
                          "low": [low, 9.0], "high": [high, 9.0]})
    return claims, parts


def test_the_side_by_side_table_flags_what_a_second_draw_does_not_reproduce():
    tables = {"nominal": _table3(0.99, 0.98, 1.0), "draw1": _table3(0.93, 0.88, 0.97)}
    claims = {"nominal": _claims("supported", 0.03, 0.01, 0.05),
              "draw1": _claims("not supported", -0.02, -0.04, -0.01)}
    t = compare_draws(tables, claims)
    assert list(t.kind) == ["table3", "table3", "claim"]
    cell = t.iloc[0]
    assert cell.nominal_point == 0.99 and cell.draw1_high == 0.97
    assert not cell.overlap and not cell.points_inside
    c1 = t.iloc[2]
    assert c1.nominal_verdict == "supported" and c1.draw1_point == -0.02  # subset all only
    assert c1.contradiction and not c1.same_verdict
    s = summary(t)
    assert s["claims_contradicted"] == ["C1"] and s["cells_disjoint"] == [
        "dense_closure MAGAIL", "dense_closure IPPO"]
    # overlapping intervals, each point inside the other's: reproduced
    again = compare_draws({"nominal": _table3(0.95, 0.9, 1.0), "draw1": _table3(0.93, 0.88, 0.97)},
                          {"nominal": _claims("inconclusive", 0.0, -0.01, 0.02),
                           "draw1": _claims("inconclusive", 0.01, -0.02, 0.03)})
    assert again.points_inside.all() and again.overlap.all()
    assert bool(again.iloc[2].same_verdict) and not again.iloc[2].contradiction
    with pytest.raises(ValueError, match="at least two draws"):
        compare_draws({"nominal": tables["nominal"]}, {"nominal": claims["nominal"]})


@pytest.fixture(scope="module")
def ci():
    return load_config(CI_CONFIG)


@background("draws_run")
def run_draws(folder, procs: Processes, earlier: dict):
    """`snakemake draws draws_paper_sized` on a copy of the finished CI run (its nominal study
    reused, unchanged)."""
    return target_on_ci_copy(["draws", "draws_paper_sized"], folder, procs,
                             earlier["ci_run"].result())


@pytest.fixture(scope="session")
def draws_run(_background):
    return _background["draws_run"].result()


def test_the_ci_draw_trains_its_own_study_and_is_set_beside_the_nominal(draws_run):
    table = pd.read_csv(draws_run / "results/draws/table.csv")
    table3 = pd.read_csv(draws_run / "results/table3.csv")
    claims = pd.read_csv(draws_run / "results/claims.csv")
    assert (table.kind == "table3").sum() == len(table3)
    assert list(table[table.kind == "claim"].item) == list(claims.claim)
    draw = draws_run / "results/draws/1/results"
    assert pd.read_csv(draw / "table3.csv").seeds.iloc[0] == "101 102"
    assert (draw / "runs/ippo/seed101/final.pt").is_file()
    assert (draw / "experts/e100/selection.csv").is_file()
    assert not (draw / "runs/ippo/seed1").exists()  # nothing of the nominal study
    nominal = table[table.kind == "table3"].nominal_point.to_numpy()
    np.testing.assert_allclose(nominal, table3.success_rate.to_numpy(), rtol=1e-5)
    md = (draws_run / "results/draws/table.md").read_text()
    assert "Draws of the study on " in md and "`draw1` (seeds 101 102)" in md


def test_the_ci_draw_hosts_its_own_paper_sized_draw(draws_run, ci):
    """The mechanism's more seeds of the draw (seed 103 after its 101 102) learn from the draw's
    experts, play its own dense-closure episodes (mechanism.seed moved) and are set beside the
    nominal study's."""
    draw = draws_run / "results/draws/1/results/mechanism"
    seeds = pd.read_csv(draw / "more_seeds/seeds.csv")
    for method in (ci.roles.baseline, ci.roles.imitation_optimal):
        assert sorted(seeds[seeds.method == method].seed) == [101, 102, 103], method
    assert set(seeds.expert.dropna().astype(int)) == {100, 101}  # the draw's replicates
    assert not (draw / "more_seeds/results/experts").exists()  # it trained no expert of its own
    assert (draw / "more_seeds/levels/greedy.csv").exists()
    frame = pd.read_csv(draws_run / "results/draws/paper_sized.csv")
    assert {"nominal_paper_cells", "draw1_paper_cells"} <= set(frame.columns)
    assert list(frame.actions.unique()) == ["sampled", "greedy"]
    nominal = pd.read_csv(draws_run / "results/mechanism/more_seeds/paper_sized.csv")
    assert frame.nominal_studies.sum() == nominal.studies.sum()
    ours = pd.read_csv(draw / "levels/nominal.csv")
    theirs = pd.read_csv(draws_run / "results/mechanism/levels/nominal.csv")
    assert set(ours.seed) == {101, 102} and set(theirs.seed) == {1, 2}
    md = (draws_run / "results/draws/paper_sized.md").read_text()
    assert "| actions | seeds per method | nominal | draw1 |" in md


def _paper_sized(cells: float, magail: float, ippo: float, three_drawn: bool) -> pd.DataFrame:
    rows = []
    for actions in ("greedy", "sampled"):  # out of order: the table puts sampled first
        for n in (1, 3):
            drawn = n == 1 or three_drawn
            rows.append({"actions": actions, "seeds_per_method": n, "studies": 100 * drawn,
                         "paper_cells": cells if drawn else np.nan,
                         "magail_at_least_paper": magail if drawn else np.nan,
                         "ippo_at_most_paper": ippo if drawn else np.nan,
                         "episodes": 100, "magail_seeds": 30, "ippo_seeds": 40})
    return pd.DataFrame(rows)


def test_the_paper_sized_draws_are_set_side_by_side():
    tables = {"nominal": _paper_sized(0.402, 0.559, 0.726, True),
              "draw1": _paper_sized(0.25, 0.5, 0.5, False)}
    frame = side_by_side(tables)
    assert list(zip(frame.actions, frame.seeds_per_method, strict=True)) == [
        ("sampled", 1), ("sampled", 3), ("greedy", 1), ("greedy", 3)]
    assert frame.nominal_paper_cells.iloc[3] == 0.402 and frame.draw1_studies.iloc[3] == 0
    md = side_by_side_markdown(frame, ["nominal", "draw1"])
    assert "| greedy | 3 | **40.2 %** (55.9 %; 72.6 %) | not drawn |" in md
    assert "nominal 30 and 40; draw1 30 and 40" in md and "100 episodes each" in md
    with pytest.raises(ValueError, match="at least two draws"):
        side_by_side({"nominal": tables["nominal"]})
