"""Draws of the study (config key draws): the config of a draw, the side-by-side table, and
`snakemake draws` on the CI config."""

import numpy as np
import pandas as pd
import pytest

from auvpaper.config import ConfigError, load_config
from auvpaper.eval.draws import compare_draws, summary
from auvpaper.pipeline.derived import ROLLOUT_SEEDS, draw_config
from conftest import Processes, background, target_on_ci_copy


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


@background("draws_run")
def run_draws(folder, procs: Processes, earlier: dict):
    """`snakemake draws` on a copy of the finished CI run (its nominal study reused, unchanged)."""
    return target_on_ci_copy("draws", folder, procs, earlier["ci_run"].result())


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
