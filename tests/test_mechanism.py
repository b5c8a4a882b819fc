"""The hypothesis study of the dense-closure gap (auvpaper.eval.mechanism): levels, the rule
'reproduces', the tables and the figure on random policies of the CI config."""

import copy

import pandas as pd
import pytest
import torch

from auvpaper.config import ConfigError, from_dict, load_config
from auvpaper.eval import mechanism as mech
from auvpaper.eval.routes import ROUTE_COLUMNS
from auvpaper.rl.policy import build_policy
from conftest import CI_CONFIG, Processes, background, target_on_ci_copy


@pytest.fixture(scope="module")
def ci():
    return load_config(CI_CONFIG)


def test_the_rule_needs_all_three_parts(ci):
    rule = ci.mechanism.reproduces
    assert (rule.magail_min, rule.ippo_max, rule.gap_low_min) == (0.90, 0.55, 0.30)
    assert mech.reproduces(0.96, 0.43, 0.40, ci)
    assert not mech.reproduces(0.89, 0.43, 0.40, ci)  # MAGAIL too low
    assert not mech.reproduces(0.96, 0.56, 0.35, ci)  # IPPO too high
    assert not mech.reproduces(0.96, 0.43, 0.30, ci)  # the gap's lower bound not above 30


def test_levels_overlay_the_world_and_refuse_the_training(ci):
    assert mech.level_config(ci, "nominal") is ci
    assert mech.level_config(ci, "greedy").evaluation.greedy is True
    ring = mech.level_config(ci, "openings_1").tasks["dense_closure"].rings[0]
    assert ring.open_slots == (0, 16) and ring.radius == 20.0
    assert mech.level_config(ci, "time_limit_120s").world.time_limit_steps == 300
    bad = load_config(CI_CONFIG, overrides={"mechanism": {"levels": {
        "faster": {"what": "more PPO", "changes": {"ppo": {"paper": {"clip": 0.2}}}}}}})
    with pytest.raises(ConfigError, match=r"mechanism.levels.faster.changes.*\['ppo'\]"):
        mech.level_config(bad, "faster")


def test_levels_tables_and_figure_on_random_policies(ci, tmp_path):
    roles = ci.roles
    policies = {(m, s): build_policy(ci, generator=torch.Generator().manual_seed(10 * s + k))
                for k, m in enumerate((roles.imitation_optimal, roles.baseline))
                for s in ci.runs.seeds}
    rows = mech.run_levels(ci, policies, tmp_path / "rows.csv",
                           ["nominal", "openings_1", "reward_negative"])
    assert set(rows.level) == {"nominal", "openings_1", "reward_negative"}
    assert len(rows) == 3 * len(policies)
    assert pd.read_csv(tmp_path / "rows.csv").shape == rows.shape
    routes = rows[list(ROUTE_COLUMNS)].sum(axis=1)
    assert (routes.round(9) == 1.0).all()  # every episode has exactly one route
    assert (rows.route_failed == 1 - rows.success_rate).all()
    with pytest.raises(ValueError, match="no rows of mechanism levels"):
        mech.gap_table(ci, rows)  # the other levels have no rows
    data = copy.deepcopy(ci.merged)
    data["mechanism"]["levels"] = {k: v for k, v in data["mechanism"]["levels"].items()
                                   if k in ("nominal", "openings_1")}
    data["mechanism"]["retrained"] = {k: v for k, v in data["mechanism"]["retrained"].items()
                                      if k == "reward_negative"}
    ci_two = from_dict(data)
    table = mech.write_tables(ci_two, rows, tmp_path / "t.csv", tmp_path / "t.md",
                              tmp_path / "m.csv")
    assert table.level.tolist() == ["nominal", "openings_1", "reward_negative"]
    assert table.retrained.tolist() == [False, False, True]
    assert table.reproduces.dtype == bool
    nominal = rows[(rows.level == "nominal") & (rows.method == roles.baseline)]
    assert table.ippo.iloc[0] == pytest.approx(nominal.success_rate.mean())
    text = (tmp_path / "t.md").read_text()
    assert "| nominal | the world as configured |" in text and "53 points" in text
    assert "| reward_negative (retrained) |" in text
    from auvpaper.plots.mechanism import plot_mechanism

    plot_mechanism(ci_two, table, tmp_path / "mechanism.png")
    assert (tmp_path / "mechanism.png").stat().st_size > 10_000


def test_a_retrained_level_is_a_study_that_changes_the_training_only(ci, config):
    """A retrained level trains what its overlay changes (MAGAIL's reward form: the MAGAIL
    runs) and shares the nominal experts, the other runs and their evaluation; it may not
    change the world, the evaluation or the seeds, nor take an evaluation-only level's name."""
    from auvpaper.pipeline.derived import retrained_variants, shared_training

    both = retrained_variants(config.merged)
    assert [v.name for v in both] == ["reward_negative", "reward_logit"]
    assert [v.config["magail"]["reward_form"] for v in both] == ["negative", "logit"]
    studies = retrained_variants(ci.merged)  # the CI config drops reward_logit (set to null)
    assert [v.name for v in studies] == ["reward_negative"]
    shared = shared_training(studies[0].config, ci.merged)
    assert shared.experts and shared.evaluation
    assert set(shared.methods) == {"ippo", "ippo_tuned", "bc", "bc_quarter"}  # + the plug-in
    assert mech.level_config(ci, "reward_negative") is ci  # it plays the nominal world
    for name, changes, message in [
            ("bad", {"world": {"x_goal": 100.0}}, r"bad.changes: \['world'\] may not change"),
            ("bad", {"runs": {"seeds": [1]}}, r"bad.changes: \['runs.seeds'\] may not change"),
            ("greedy", {"bc": {"epochs": 3}}, r"mechanism.retrained.greedy: the name")]:
        data = copy.deepcopy(ci.merged)
        data["mechanism"]["retrained"] = {name: {"what": "x", "changes": changes}}
        with pytest.raises(ConfigError, match=message):
            retrained_variants(data)


@background("mechanism_run")
def run_mechanism(folder, procs: Processes, earlier: dict):
    """`snakemake mechanism` on a copy of the finished CI run (its nominal study unchanged)."""
    return target_on_ci_copy("mechanism", folder, procs, earlier["ci_run"].result())


@pytest.fixture(scope="session")
def mechanism_run(_background):
    return _background["mechanism_run"].result()


def test_the_mechanism_target_runs_every_level_and_retrains_only_magail(mechanism_run, ci):
    table = pd.read_csv(mechanism_run / "results/mechanism/table.csv")
    assert table.level.tolist() == [*ci.mechanism.levels, *ci.mechanism.retrained]
    assert table.retrained.tolist() == [False] * len(ci.mechanism.levels) + [True]
    study = mechanism_run / "results/mechanism/studies/reward_negative"
    assert sorted(p.name for p in (study / "results/runs").iterdir()) == [
        "magail_optimal", "magail_suboptimal", "magail_uniform"]
    for shared in ("results/experts", "results/demos", "results/eval/ippo"):
        assert not (study / shared).exists(), shared
    matrix = pd.read_csv(mechanism_run / "results/mechanism/claims_matrix.csv")
    assert list(matrix.claim) == [f"C{i}" for i in range(1, 12)]
    assert {"nominal_verdict", "reward_negative_verdict"} <= set(matrix.columns)
    assert "reward_logit_verdict" not in matrix.columns  # dropped by the CI config
    assert not (mechanism_run / "results/mechanism/studies/reward_logit").exists()
    text = (mechanism_run / "results/mechanism/claims_matrix.md").read_text()
    assert ("Shares the nominal experts and demonstrations and runs of bc_quarter, ippo, "
            "ippo_tuned, bc") in text  # bc_quarter: the CI's plug-in method
    assert (mechanism_run / "figures/mechanism.png").stat().st_size > 10_000


def test_a_retrained_level_trains_only_the_jobs_whose_reads_differ(mechanism_run):
    """reward_negative changes MAGAIL's reward form: its study trains and evaluates its own
    MAGAIL runs from the nominal demonstrations and reads the nominal experts, IPPO and BC runs
    and their evaluation in place (the variants' sharing, auvpaper.pipeline.derived)."""
    variant = mechanism_run / "results/mechanism/studies/reward_negative"
    for shared in ("results/experts", "results/demos", "results/runs/ippo", "results/runs/bc"):
        assert not (variant / shared).exists(), shared
    for method in ("magail_optimal", "magail_suboptimal", "magail_uniform"):
        assert (variant / f"results/runs/{method}/seed1/final.pt").exists(), method
    assert not (variant / "benchmarks/train_expert").exists()
    ours = pd.read_csv(variant / "results/runs/magail_optimal/seed1/discriminator.csv")
    nominal = pd.read_csv(mechanism_run / "results/runs/magail_optimal/seed1/discriminator.csv")
    assert not ours.equals(nominal)  # another reward, another run
    log = (variant / "logs/train/magail_optimal_seeds1-2.log").read_text()
    assert "config reads checked" in log
    # its evaluation is the nominal one: the shared runs' evaluation is read in place too
    for shared in ("results/eval/ippo", "results/eval/bc", "results/eval/expert"):
        assert not (variant / shared).exists(), shared
    ours = pd.read_csv(variant / "results/eval/summary.csv")
    nominal = pd.read_csv(mechanism_run / "results/eval/summary.csv")
    for method in ("ippo", "bc", "expert"):
        pd.testing.assert_frame_equal(ours[ours.method == method].reset_index(drop=True),
                                      nominal[nominal.method == method].reset_index(drop=True),
                                      check_exact=True)




def test_an_edit_of_the_nominal_bc_reaches_a_level_that_shares_it(mechanism_run, tmp_path):
    """The nominal BC runs retrain; the retrained level that shares them and their evaluation
    retrains and re-evaluates none of them, but summarises them again."""
    from test_workflow import snakemake

    override = tmp_path / "override.yaml"
    override.write_text("bc: {epochs: 3}\n")
    proc = snakemake("-n", "--cores", "2", "mechanism", "--configfile", "tests/config-ci.yaml",
                     str(override), cwd=mechanism_run)
    assert proc.returncode == 0, proc.stderr[-2000:]
    rules = {line.split()[1].rstrip(":") for line in proc.stdout.splitlines()
             if line.startswith(("rule ", "localrule "))}
    assert {"train_bc_seeds1-2", "mechanism_reward_negative_evaluation_summary"} <= rules
    assert not {r for r in rules if r.startswith(("mechanism_reward_negative_train_",
                                                  "mechanism_reward_negative_evaluate_"))}


def test_a_budget_level_plays_the_snapshot_at_that_share_of_training():
    from auvpaper.rl.policy import snapshot_at

    saved = [1003, 2001, 3004, 4000]  # the first update past each boundary, then the final one
    assert [snapshot_at(saved, s, 4000) for s in (0.25, 0.5, 0.75, 1.0)] == saved
    assert snapshot_at(saved, 0.5, 4000) == 2001  # the one saved at half the budget
    assert snapshot_at(saved, 0.1, 4000) == 1003
    with pytest.raises(ValueError, match="no snapshot at or past episode 4000"):
        snapshot_at([1003, 2001], 1.0, 4000)


def test_the_budget_levels_play_each_runs_own_snapshot(mechanism_run, ci):
    from auvpaper.rl.expert_selection import load_snapshots

    rows = pd.read_csv(mechanism_run / "results/mechanism/levels/budget_50.csv")
    assert "bc" not in set(rows.method)  # BC keeps no snapshots
    for r in rows.itertuples():
        path = mechanism_run / f"results/runs/{r.method}/seed{r.seed}/snapshots.pt"
        saved = sorted(load_snapshots(path))
        assert r.policy_episode == min(e for e in saved if e >= ci.runs.episodes / 2)
        assert r.policy_episode < saved[-1]  # not the final policy


def test_paper_sized_studies_draw_one_expert_and_its_seeds(ci):
    """Constructed seeds: MAGAIL's seeds of one expert always succeed, of the other never;
    IPPO always fails. A paper-sized study prints the paper's cells exactly when it draws the
    first expert, about half of them."""
    from auvpaper.eval.paper_sized import paper_sized, per_seed

    a, b = ci.roles.imitation_optimal, ci.roles.baseline
    rows = pd.DataFrame({"method": [a] * 4 + [b] * 3, "seed": [1, 2, 3, 4, 1, 2, 3],
                         "success_rate": [0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 0.0],
                         "level": "nominal"})
    evaluation = pd.DataFrame({"method": "expert", "task": "dense_closure", "seed": [0, 1],
                               "success_rate": [0.5, 0.9]})
    seeds = per_seed(ci, rows, evaluation)
    magail = seeds[seeds.method == a]
    assert list(magail.expert) == [1, 0, 1, 0]  # seed % 2 of the CI's two replicates
    assert list(magail.expert_success) == [0.9, 0.5, 0.9, 0.5]
    assert seeds[seeds.method == b].expert.isna().all()
    table = paper_sized(ci, seeds, seed=0)
    assert list(table.seeds_per_method) == [1, 3]
    one = table.iloc[0]
    assert one.paper_cells == one.magail_at_least_paper == pytest.approx(0.5, abs=0.15)
    assert one.ippo_at_most_paper == 1.0
    assert one.gap_p05 == 0.0 and one.gap_p95 == 1.0
    three = table.iloc[1]  # two MAGAIL seeds per expert: three distinct ones cannot be drawn
    assert three.studies == 0 and three.fewest_per_expert == 2
    from auvpaper.eval.paper_sized import markdown
    assert "| 3 | 0 | not drawn: 2 MAGAIL-optimal seed(s) per expert, fewer than 3 |" in markdown(
        ci, table, seeds)


def test_the_more_seeds_are_trained_apart_and_drawn_from(mechanism_run, ci):
    """Hypothesis 1 on the CI config: one more seed of each method, trained under
    results/mechanism/more_seeds/ from the nominal demonstrations, played beside the study's."""
    more = mechanism_run / "results/mechanism/more_seeds"
    assert sorted(p.name for p in (more / "results/runs").iterdir()) == ["ippo", "magail_optimal"]
    assert not (more / "results/experts").exists()
    seeds = pd.read_csv(more / "seeds.csv")
    for method in (ci.roles.baseline, ci.roles.imitation_optimal):
        assert sorted(seeds[seeds.method == method].seed) == [1, 2, 3], method
    table = pd.read_csv(more / "paper_sized.csv")
    sampled = table[table.actions == "sampled"]
    assert list(sampled.seeds_per_method) == [1, 3]
    drawable = table.fewest_per_expert >= table.seeds_per_method  # distinct seeds only
    assert (table[drawable].studies == 200).all() and (table[~drawable].studies == 0).all()
    assert drawable.iloc[0]
    text = (more / "paper_sized.md").read_text()
    assert "the expert's own dense-closure success" in text
    if "greedy" in ci.mechanism.levels:  # the same draw under greedy actions, every seed
        greedy = table[table.actions == "greedy"]
        assert list(greedy.seeds_per_method) == [1, 3]
        assert (greedy.magail_seeds == 3).all() and (greedy.ippo_seeds == 3).all()
        assert (more / "levels/greedy.csv").exists()
        assert "Under greedy (arg-max) actions" in text
    assert (mechanism_run / "figures/mechanism_seeds.png").stat().st_size > 10_000
