"""The claims rules on synthetic tables whose verdicts are known (tests/synthetic.py: 10 seeds,
3 expert replicates): every verdict path (supported, not supported, inconclusive, unstable,
expert-dependent) and the replication columns."""

import numpy as np
import pandas as pd
import pytest
import scipy.stats
import synthetic as syn

from auvpaper.config import Thresholds, load_config
from auvpaper.eval.claims import CLAIMS
from auvpaper.eval.stats import Bootstrap, iqm
from auvpaper.eval.verdicts import (
    CLAIM_COLUMNS,
    INCONCLUSIVE,
    NOT_SUPPORTED,
    SUPPORTED,
    Study,
    claims_tables,
    halves,
)
from auvpaper.plots.markdown import claims_markdown

FAST = Thresholds(0.95, 2.0, 0.10, 0.05, 0.05, bootstrap=Bootstrap(resamples=1000))


def study(tables, thresholds=FAST) -> Study:
    training, evaluation, delays, selections = tables
    return Study(training, evaluation, delays, selections, syn.ROLES, syn.DEMOS,
                 "magail_optimal", thresholds)


def verdicts(table: pd.DataFrame) -> dict[str, str]:
    return dict(zip(table.claim, table.verdict, strict=True))


@pytest.fixture(scope="module")
def paper_like():
    return claims_tables(CLAIMS, study(syn.scenario(paper_like=True)))


def test_paper_like_results_support_every_claim_stably(paper_like):
    table, parts = paper_like
    assert table.columns.tolist() == CLAIM_COLUMNS
    assert table.claim.tolist() == [f"C{i}" for i in range(1, 12)]
    assert (table.verdict == SUPPORTED).all(), table[["claim", "verdict"]]
    assert table.stable.all() and table.replicates_agree.all()
    assert (table.mde_80 == "").all()  # nothing open
    assert table.replication.iloc[0] == "without e0; without e1; without e2"
    assert table.verdicts_replication.iloc[0] == ("without e0: supported; without e1: "
                                                  "supported; without e2: supported")
    assert set(parts.subset) == {"all", "without_e0", "without_e1", "without_e2",
                                 "e0", "e1", "e2"}
    # leaving out e1 leaves out its imitation seeds 1, 4, 7, 10 and keeps every IPPO seed
    w1 = parts[(parts.subset == "without_e1") & (parts.claim == "C1")].iloc[0]
    assert w1.n_a == 6 and w1.n_b == 10
    # replicate e1 holds the seeds s with s % 3 == 1 of the imitation methods
    e1 = parts[(parts.subset == "e1") & (parts.claim == "C1")].iloc[0]
    assert e1.n_a == 4 and e1.n_b == 10  # seeds 1, 4, 7, 10 vs every IPPO seed


def test_parts_carry_the_per_seed_values_estimates_and_ci(paper_like):
    _, parts = paper_like
    p = parts[(parts.subset == "all") & (parts.claim == "C1")].iloc[0]  # leader AUC
    a = np.array(p.values_a.split(), dtype=float)
    b = np.array(p.values_b.split(), dtype=float)
    assert len(a) == len(b) == 10
    assert p.point == pytest.approx(iqm(a) - iqm(b)) == pytest.approx(0.3)
    assert p.mean_a == pytest.approx(a.mean())
    assert p.low < p.point < p.high and p.low > 0
    assert p.p_improvement == 1.0 and p.result == 1  # every MAGAIL seed above every IPPO seed


def test_contrary_results_are_not_supported():
    table, _ = claims_tables(CLAIMS, study(syn.scenario(paper_like=False)))
    v = verdicts(table)
    for claim in ("C1", "C2", "C5", "C6", "C7", "C8", "C9", "C10"):
        assert v[claim] == NOT_SUPPORTED, claim
    assert v["C11"] == INCONCLUSIVE  # equal AUCs: no difference either way
    c11 = table.set_index("claim").loc["C11"]
    assert "normalised AUC, balanced vs uniform sampling: " in c11.mde_80 and c11.stable


def test_overlapping_methods_are_inconclusive_with_their_minimum_detectable_effect():
    training, evaluation, delays, sel = syn.scenario(paper_like=True)
    auc = {m: (0.5, 0.5) for m in syn.METHODS}
    final = {m: (0.9, 0.9) for m in syn.METHODS}
    # IPPO's seeds in the reverse order: the paired differences spread too
    reverse = {("ippo", s): -0.4 * o for s, o in syn.offsets(syn.SEEDS).items()}
    table, parts = claims_tables(CLAIMS, study((syn.training(final, auc, spread=0.2,
                                                             per_seed=reverse), evaluation,
                                                delays, sel)))
    c1 = table.set_index("claim").loc["C1"]
    assert c1.verdict == INCONCLUSIVE
    whole = parts[(parts.subset == "all") & (parts.claim == "C1")]
    half_width = (whole.high - whole.low) / 2
    assert (half_width > 0.05).all()  # spread 0.2 over 10 seeds cannot resolve small effects
    # the effect found with 80 % power: (t_0.975 + t_0.8) standard errors (three experts: 2 df)
    t = scipy.stats.t
    assert (whole.df == 2).all()
    np.testing.assert_allclose(whole.mde_80, (t.ppf(0.975, 2) + t.ppf(0.8, 2)) * whole.se)
    np.testing.assert_allclose(half_width, t.ppf(0.975, 2) * whole.se)
    assert f"leader normalised AUC: {whole.mde_80.iloc[0]:.3g}" in c1.mde_80


def test_a_claim_carried_by_one_expert_is_unstable():
    """The seeds of e0 far ahead, the others slightly behind: the study without e0 lies on the
    other side."""
    tables = list(syn.scenario(paper_like=True))
    final = {m: (0.8, 0.8) for m in syn.METHODS}
    auc = {m: (0.5, 0.5) for m in syn.METHODS}
    boost = {}
    for seed in syn.SEEDS:
        boost["magail_optimal", seed] = (0.3 if syn.replicate("magail_optimal", seed) == 0
                                         else -0.02)
    tables[0] = syn.training(final, auc, spread=0.001, per_seed=boost)
    mean_stat = Thresholds(0.95, 2.0, 0.10, 0.05, 0.05, statistic="mean",
                           bootstrap=Bootstrap(resamples=1000))
    table, _ = claims_tables(CLAIMS, study(tables, mean_stat))
    c1 = table.set_index("claim").loc["C1"]
    assert "without e0: not supported" in c1.verdicts_replication
    assert not c1.stable
    # one expert ahead is one draw: the two-level interval over three experts does not
    # support the claim (the flat one over ten seeds would, narrowly)
    assert c1.verdict == INCONCLUSIVE
    assert "**no**" in claims_markdown(table, mean_stat)


def test_with_one_expert_the_replication_check_splits_the_seeds():
    tables = list(syn.scenario(paper_like=True))
    one = Study(*tables, syn.ROLES, syn.DEMOS, "magail_optimal", FAST).subset(replicate=1)
    table, parts = claims_tables(CLAIMS, one)
    assert table.replication.iloc[0] == "seeds 1 2 3 4 5; seeds 6 7 8 9 10"
    assert {"first_half", "second_half", "e1"} <= set(parts.subset)


def test_the_claims_intervals_resample_experts_for_imitation_and_seeds_for_ippo():
    """A big spread between experts: MAGAIL's interval is wider than the flat bootstrap over
    its seeds would be, IPPO's (no expert) is the flat one."""
    from auvpaper.eval.stats import estimate

    tables = list(syn.scenario(paper_like=True))
    final = {m: (0.8, 0.8) for m in syn.METHODS}
    auc = {m: (0.5, 0.5) for m in syn.METHODS}
    boost = {("magail_optimal", s): 0.1 * syn.replicate("magail_optimal", s) for s in syn.SEEDS}
    tables[0] = syn.training(final, auc, spread=0.01, per_seed=boost)
    s = study(tables)
    _, parts = claims_tables(CLAIMS, s)
    c4 = parts[(parts.subset == "all") & (parts.claim == "C4")
               & (parts.part.str.startswith("leader magail_optimal final"))].iloc[0]
    values = np.array(c4.values_a.split(), dtype=float)
    flat = estimate(values, FAST.bootstrap, FAST.statistic)
    assert c4.high - c4.low > 1.5 * (flat.high - flat.low)
    ippo = s.replicate_of("ippo", syn.SEEDS)
    assert np.isnan(ippo).all()
    assert list(s.replicate_of("magail_optimal", [1, 2, 3])) == [1.0, 2.0, 0.0]


def test_a_claim_that_rests_on_one_expert_replicate_is_flagged():
    tables = list(syn.scenario(paper_like=True))
    final = {m: (0.8, 0.8) for m in syn.METHODS}
    auc = {m: (0.5, 0.5) for m in syn.METHODS}
    boost = {("magail_optimal", s): 0.2 for s in syn.SEEDS
             if syn.replicate("magail_optimal", s) != 2}
    tables[0] = syn.training(final, auc, spread=0.001, per_seed=boost)
    table, _ = claims_tables(CLAIMS, study(tables))
    c1 = table.set_index("claim").loc["C1"]
    assert not c1.replicates_agree
    assert c1.replicates.startswith("e0: +0.2 (supported); e1: +0.2 (supported); e2: -")


def test_thresholds_fail_when_their_ci_lies_beyond_them():
    training, evaluation, delays, sel = syn.scenario(paper_like=True)
    low = evaluation.copy()
    low.loc[(low.method == "ippo") & (low.task == "original"), "success_rate"] = 0.80
    v = verdicts(claims_tables(CLAIMS, study((training, low, delays, sel)))[0])
    assert v["C5"] == NOT_SUPPORTED and v["C8"] == NOT_SUPPORTED
    strict = Thresholds(0.999, 2.0, 0.10, 0.05, 0.05, bootstrap=Bootstrap(resamples=1000))
    v = verdicts(claims_tables(CLAIMS, study((training, evaluation, delays, sel), strict))[0])
    assert v["C5"] == NOT_SUPPORTED  # 99 % of 1,000 episodes is below 99.9 %
    close = Thresholds(0.995, 2.0, 0.10, 0.05, 0.05, bootstrap=Bootstrap(resamples=1000))
    v = verdicts(claims_tables(CLAIMS, study((training, evaluation, delays, sel), close))[0])
    assert v["C5"] == INCONCLUSIVE  # but 1,000 episodes cannot tell 99 % from 99.5 %


def test_delay_claim_uses_the_slope_over_seeds():
    training, evaluation, delays, sel = syn.scenario(paper_like=True)
    _, parts = claims_tables(CLAIMS, study((training, evaluation, delays, sel)))
    slope = parts[(parts.subset == "all") & (parts.claim == "C10")].iloc[0]
    assert slope.point == pytest.approx(0.03 / 1.0 * (1.0 / 1.0), rel=0.35)  # 0.05->0.08 in 1 s
    flat = delays.copy()
    flat["mean_tracking_error"] = 0.05 + 0.01 * (flat.seed % 2 - 0.5)  # no trend, seed noise
    v = verdicts(claims_tables(CLAIMS, study((training, evaluation, flat, sel)))[0])
    assert v["C10"] == INCONCLUSIVE


def test_one_seed_gives_no_interval_and_no_verdict():
    table, _ = claims_tables(CLAIMS, study(syn.scenario(paper_like=True, seeds=[1])))
    assert (table.verdict == INCONCLUSIVE).all()
    assert not table.stable.any()  # the second half has no seed: nothing replicates


def test_parts_do_not_depend_on_what_a_subset_holds():
    """A half without delay episodes or evaluation rows still has every part (as NaN)."""
    training, evaluation, delays, sel = syn.scenario(paper_like=True, seeds=[1, 2])
    evaluation.loc[evaluation.method == "expert", "seed"] = np.nan  # today's expert rows
    delays = delays[delays.seed == 1]
    table, parts = claims_tables(CLAIMS, study((training, evaluation, delays, sel)))
    c10 = parts[parts.claim == "C10"]
    assert c10.groupby("subset").size().nunique() == 1  # 1 slope + 4 delays in every subset
    assert not table.set_index("claim").loc["C10", "stable"]


def test_halves_split_the_sorted_seeds():
    assert halves([3, 1, 2]) == ([1, 2], [3])
    assert halves(list(range(10, 0, -1))) == ([1, 2, 3, 4, 5], [6, 7, 8, 9, 10])


def test_expert_column_of_the_evaluation_must_match_the_training_summary():
    training, evaluation, delays, sel = syn.scenario(paper_like=True)
    bad = evaluation.copy()
    bad.loc[bad.method == "magail_optimal", "expert"] = 9
    with pytest.raises(ValueError, match="magail_optimal seed 1 names expert replicate 9"):
        study((training, bad, delays, sel))
    # today's evaluation summary has no expert column: it is taken from the training summary
    s = study((training, evaluation.drop(columns=["expert"]), delays, sel))
    assert s.subset(replicate=1).evaluation.query("method == 'magail_optimal'").seed.nunique() == 4


def test_thresholds_come_from_config():
    config = load_config()
    th = config.claims
    assert th.success_rate == 0.95 and th.follower_distance_error_m == 2.0
    assert th.table3_points == 0.10 and th.above_expert == 0.05
    assert th.bootstrap.resamples == config.merged["claims"]["bootstrap"]["resamples"]
    assert config.roles.baseline in config.methods


def test_markdown_has_every_claim_and_the_replication_table(paper_like):
    md = claims_markdown(paper_like[0], FAST)
    for i in range(1, 12):
        assert f"| C{i} |" in md
    assert md.count("**supported**") == 11
    assert "Replication check: seeds 1 2 3 4 5 6 7 8 9 10" in md
    assert "t-interval on the study's independent units" in md and "Bonferroni" in md


def test_runs_that_never_reach_90_percent_are_named_not_shown_as_a_number():
    training, *rest = syn.scenario(paper_like=True)
    sub = training.method == "magail_suboptimal"
    training.loc[sub, "episodes_to_90pct"] = float("nan")
    training.loc[sub & (training.agent == "leader") & (training.seed == 1),
                 "episodes_to_90pct"] = 700.0
    c3 = claims_tables(CLAIMS, study((training, *rest)))[0].set_index("claim").loc["C3", "ours"]
    assert "leader magail_suboptimal iqm 3001 (9 of 10 seeds never; counted as budget + 1)" in c3


def test_a_claim_of_many_parts_is_contradicted_only_at_the_adjusted_level():
    """C8 has six parts: a cell just outside the paper's margin at 95 % but not at
    1 - 0.05 / 6 leaves the claim open, not 'not supported'."""
    from dataclasses import replace

    from auvpaper.eval.stats import Estimate, Interval
    from auvpaper.eval.verdicts import Part, adjusted

    def at(confidence):  # a t-like interval whose half-width grows with the level
        half = {0.95: 1.0}.get(confidence, 1.6)
        return Interval(3.0, 3.0 - half, 3.0 + half)

    e = Estimate(point=3.0, low=2.0, high=4.0)
    part = Part("x", "", e, None, at(0.95), -np.inf, 1.5, at=at)
    assert part.result == -1  # alone: [2, 4] lies above 1.5
    six = adjusted([part] * 6)
    assert six[0].contra_confidence == pytest.approx(1 - 0.05 / 6)
    assert six[0].result == 0  # [1.4, 4.6] at 99.2 % touches the region
    holds = replace(part, upper=10.0)
    assert adjusted([holds] * 6)[0].result == 1  # holding needs no adjustment


def test_comparable_is_judged_on_the_90_percent_interval():
    training, evaluation, delays, sel = syn.scenario(paper_like=True)
    final = {m: (0.8, 0.8) for m in syn.METHODS}
    auc = {m: (0.5, 0.5) for m in syn.METHODS}
    reverse = {("ippo", s): -0.02 * o for s, o in syn.offsets(syn.SEEDS).items()}
    training = syn.training(final, auc, spread=0.01, per_seed=reverse)
    table, parts = claims_tables(CLAIMS, study((training, evaluation, delays, sel)))
    p = parts[(parts.subset == "all") & (parts.claim == "C3")
              & parts.part.str.contains("comparable")].iloc[0]
    assert p.low < p.hold_low and p.hold_high < p.high  # the 90 % CI inside the 95 %
    assert "(90% CI [" in table.set_index("claim").loc["C3", "ci"]


def test_comparisons_of_methods_on_the_same_seeds_are_paired():
    _, parts = claims_tables(CLAIMS, study(syn.scenario(paper_like=True)))
    whole = parts[parts.subset == "all"]
    compared = whole[whole.method_b != ""]
    assert compared.paired.all()


def test_with_one_seed_per_expert_no_replicate_is_judged_alone():
    """The default design (ten experts, one seed each): each expert left out is a subset, each
    expert alone is one run, with no interval: replicates_agree is empty, not 'no'."""
    training, evaluation, delays, _ = syn.scenario(paper_like=True)
    imitation = training.method != "ippo"
    training.loc[imitation & (training.method != "ippo_tuned"), "expert"] = (
        training.seed[imitation] - 1)
    training.loc[training.method.isin(["ippo", "ippo_tuned"]), "expert"] = pd.NA
    selections = {k: syn.selection(k) for k in range(10)}
    s = Study(training, evaluation.drop(columns=["expert"]), delays, selections, syn.ROLES,
              syn.DEMOS, "magail_optimal", FAST)
    assert s.seeds_per_replicate() == 1
    table, parts = claims_tables(CLAIMS, s)
    assert table.replicates_agree.isna().all() and (table.replicates == "").all()
    assert not any(name.startswith("e") for name in set(parts.subset))
    assert table.replication.iloc[0].startswith("without e0; without e1")
    md = claims_markdown(table, FAST)
    assert "| n/a |" in md and "one seed per expert" in md


def test_ippo_normalised_scores_are_over_the_replicates_that_normalise_them():
    """IPPO seed s is normalised by replicate experts.seeds[s % K] (training.csv's
    normaliser): its normalised scores' interval is over those K units, not the seeds as if
    the normaliser were a fixed number (an older summary without the column: the seeds)."""
    from auvpaper.eval import claims
    from auvpaper.eval.verdicts import compare
    from auvpaper.pipeline.study import expert_of

    tables = list(syn.scenario(paper_like=True))
    tables[0] = tables[0].assign(normaliser=[expert_of(int(s), syn.EXPERT_SEEDS)
                                             for s in tables[0].seed])
    s = study(tables)
    values = claims._training(s, "ippo", "leader", "normalised_final")
    assert values.unit.tolist() == [float(expert_of(k, syn.EXPERT_SEEDS)) for k in syn.SEEDS]

    def score(m):
        return claims._training(s, m, "leader", "normalised_final")

    part = compare(s, "x", "", "magail_optimal", "ippo", score)
    assert part.b.df == len(syn.EXPERT_SEEDS) - 1 and part.paired
    old = study(list(syn.scenario(paper_like=True)))
    part = compare(old, "x", "", "magail_optimal", "ippo",
                   lambda m: claims._training(old, m, "leader", "normalised_final"))
    assert part.b.df > len(syn.EXPERT_SEEDS) - 1  # the IQM's over ten seeds: h - 1 = 5


def test_a_study_of_other_tasks_is_judged_on_them_and_c8_does_not_apply(paper_like):
    """claims.tasks maps the paper's task roles to a study's own tasks (the 3-D study's): the
    claims judge the mapped tasks with the same verdicts, and C8, which compares with the
    paper's numbers for its tasks, has no part and is not applicable."""
    from dataclasses import replace

    from auvpaper.config import PaperTasks
    from auvpaper.eval.verdicts import NOT_APPLICABLE

    names = {"original": "ridge", "continuous": "surface", "dense_closure": "closure_3d"}
    training, evaluation, delays, selections = syn.scenario(paper_like=True)
    renamed = evaluation.assign(task=evaluation.task.map(names))
    mapped = replace(FAST, tasks=PaperTasks(**names))
    table, parts = claims_tables(CLAIMS, study((training, renamed, delays, selections), mapped))
    expected = {c: v for c, v in verdicts(paper_like[0]).items()}
    expected["C8"] = NOT_APPLICABLE
    assert verdicts(table) == expected
    assert parts[parts.claim == "C8"].empty
    c5 = parts[(parts.claim == "C5") & (parts.subset == "all")].part.tolist()
    assert all("ridge" in p for p in c5), c5
    c9 = " ".join(parts[parts.claim == "C9"].part)
    assert "surface" in c9 and "closure_3d" in c9 and "continuous" not in c9
    # unmapped, the renamed tasks are no tasks of the claims: C5 has nothing to judge
    unmapped, _ = claims_tables(CLAIMS, study((training, renamed, delays, selections)))
    assert verdicts(unmapped)["C5"] != SUPPORTED


def test_scores_relative_to_an_expert_are_empty_where_its_return_is_not_positive():
    """A fraction of an expert's return is defined for a positive return only: the 3-D study's
    failing experts (negative returns) would flip the sign of every normalised score."""
    from auvpaper.eval.summary import of_expert, summarise_run

    curve = pd.DataFrame({"seed": 3, "return_leader": np.linspace(-50.0, 150.0, 200),
                          "return_follower": np.linspace(-150.0, -50.0, 200)})
    rows = {r["agent"]: r for r in summarise_run(curve, "ippo", {"leader": 100.0,
                                                                "follower": -93.0}, None)}
    assert rows["leader"]["normalised_final"] == pytest.approx(
        rows["leader"]["final_return"] / 100.0)
    assert rows["leader"]["episodes_to_90pct"] > 0
    follower = rows["follower"]
    assert np.isnan([follower["normalised_final"], follower["auc_normalised"],
                     follower["episodes_to_90pct"]]).all()
    assert np.isnan(of_expert([1.0, 2.0], 0.0)).all()
