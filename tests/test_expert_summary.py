"""The expert replicates' spread (results/summary/experts.csv) on synthetic selections and
evaluations whose numbers are known (tests/synthetic.py: replicate k's optimal leader returns
200 + k, follower 190 + k; sub-optimal 180 + k and 150 + k)."""

import io

import pandas as pd
import pytest
import synthetic as syn

from auvpaper.config import AGENTS, Thresholds
from auvpaper.eval.claims import CLAIMS
from auvpaper.eval.expert_summary import (
    AGGREGATES,
    expert_table,
    experts_markdown,
    write_expert_table,
)
from auvpaper.eval.stats import Bootstrap
from auvpaper.eval.verdicts import Study, claims_tables
from auvpaper.plots.markdown import claims_markdown

FAST = Thresholds(0.95, 2.0, 0.10, 0.05, 0.05, bootstrap=Bootstrap(resamples=200))


def selections():
    out = {}
    for k in syn.EXPERT_SEEDS:
        sel = syn.selection(k)
        # snapshot episodes 1000 k + 10 (leader) / + 20 (follower), sub-optimal + 5
        sel["checkpoint_episode"] = [1000 * k + 10, 1000 * k + 20, 1000 * k + 15, 1000 * k + 25]
        sel.loc[sel.selection == "suboptimal", "success_rate"] = 0.9 + 0.05 * k
        out[k] = sel
    return out


def evaluations():
    return {k: syn.expert_evaluation(k) for k in syn.EXPERT_SEEDS}


@pytest.fixture(scope="module")
def table():
    return expert_table(selections(), evaluations(), agents=AGENTS)


def test_one_row_per_replicate_then_mean_min_max_std(table):
    assert table.replicate.tolist() == ["e0", "e1", "e2", *AGGREGATES]
    assert table.expert_seed.tolist()[:3] == [0, 1, 2] and table.expert_seed[3:].isna().all()
    r = table.set_index("replicate")
    assert r.loc["e1", "optimal_leader_episode"] == 1010
    assert r.loc["e2", "suboptimal_follower_episode"] == 2025
    assert r.loc["e1", "optimal_return_leader"] == 201.0
    assert r.loc["e2", "suboptimal_return_follower"] == 152.0
    assert r.loc["e2", "suboptimal_success_rate"] == pytest.approx(1.0)
    # the spread over the replicates 0, 1, 2: mean +1, min +0, max +2, sample s.d. 1
    assert r.loc["mean", "optimal_return_leader"] == pytest.approx(201.0)
    assert r.loc["min", "optimal_return_follower"] == pytest.approx(190.0)
    assert r.loc["max", "suboptimal_return_leader"] == pytest.approx(182.0)
    assert r.loc["std", "optimal_return_leader"] == pytest.approx(1.0)
    assert r.loc["std", "suboptimal_success_rate"] == pytest.approx(0.05)
    assert r.loc["mean", "suboptimal_success_rate"] == pytest.approx(0.95)
    # the optimal pair's evaluation: task j returns + k + j, success 1 - 0.1 j
    assert r.loc["e2", "eval_dense_closure_return_leader"] == 212.0
    assert r.loc["mean", "eval_continuous_return_follower"] == pytest.approx(200.0)
    assert r.loc["min", "eval_dense_closure_success_rate"] == pytest.approx(0.8)
    # snapshot episodes are identifiers: no spread
    assert r.loc[list(AGGREGATES), "optimal_leader_episode"].isna().all()


def test_written_table_reads_back_and_one_replicate_has_no_std(tmp_path):
    sel, ev = {}, {}
    for k in (0, 1):
        sel[k], ev[k] = tmp_path / f"sel{k}.csv", tmp_path / f"eval{k}.csv"
        selections()[k].to_csv(sel[k], index=False)
        evaluations()[k].to_csv(ev[k], index=False)
    write_expert_table(sel, ev, tmp_path / "experts.csv", AGENTS)
    back = pd.read_csv(tmp_path / "experts.csv").set_index("replicate")
    assert back.loc["mean", "optimal_return_follower"] == pytest.approx(190.5)
    assert back.loc["e1", "optimal_follower_episode"] == 1020
    one = expert_table({0: selections()[0]}, {0: evaluations()[0]},
                       agents=AGENTS).set_index("replicate")
    assert pd.isna(one.loc["std", "optimal_return_leader"])
    assert one.loc["mean", "optimal_return_leader"] == 200.0


def test_bad_inputs_name_the_file_and_the_value(tmp_path):
    sel = selections()
    sel[1] = sel[1][~((sel[1].selection == "suboptimal") & (sel[1].agent == "follower"))]
    with pytest.raises(ValueError, match="sel1.csv: expert replicate 1 needs one 'suboptimal' "
                                         "row per agent"):
        expert_table(sel, evaluations(), {1: ("sel1.csv", "ev1.csv")}, agents=AGENTS)
    ev = evaluations()
    ev[2] = syn.expert_evaluation(0)  # replicate 0's rows in replicate 2's file
    with pytest.raises(ValueError, match="ev2.csv: expected the rows of method 'expert', seed 2"):
        expert_table(selections(), ev, {2: ("sel2.csv", "ev2.csv")}, agents=AGENTS)
    with pytest.raises(ValueError, match=r"with a selection \[0, 1, 2\] differ from those with "
                                         r"an evaluation \[0, 1\]"):
        expert_table(selections(), {k: evaluations()[k] for k in (0, 1)}, agents=AGENTS)
    ev = evaluations()
    ev[1] = syn.expert_evaluation(1, tasks=("original",))
    with pytest.raises(ValueError, match="evaluated on different tasks"):
        expert_table(selections(), ev, agents=AGENTS)


def test_markdown_shows_each_replicate_and_the_spread(table):
    md = experts_markdown(table)
    lines = md.splitlines()
    assert len(lines) == 2 + 3 + 4
    assert ("| e1 | 1010 / 1020 | 201.0 / 191.0 | 100.0 % | 1015 / 1025 | 181.0 / 151.0 | "
            "95.0 % |") in md
    assert "| std |  | 1.0 / 1.0 | 0.0 % |  | 1.0 / 1.0 | 5.0 % |" in md
    assert "evaluation dense_closure: return L / F (success)" in lines[0]
    assert "212.0 / 202.0 (80.0 %)" in lines[4]  # e2, dense closure
    # read back from the CSV (episodes become floats beside the empty cells): still integers
    assert experts_markdown(pd.read_csv(io.StringIO(table.to_csv(index=False)))) == md


def test_claims_markdown_shows_the_experts_spread(table):
    study = Study(*syn.scenario(True), syn.ROLES, syn.DEMOS, "magail_optimal", FAST)
    claims = claims_tables(CLAIMS, study)[0]
    md = claims_markdown(claims, FAST, table)
    assert "Expert replicates (`results/summary/experts.csv`)" in md
    assert experts_markdown(table).rstrip() in md
    assert "Expert replicates" not in claims_markdown(claims, FAST)
