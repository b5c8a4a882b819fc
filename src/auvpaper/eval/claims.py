"""The paper's claims C1-C11 (SPEC §11) as parts to judge: per-seed values from the study's
tables and, per claim, the comparisons and thresholds it holds or fails on. How parts become
verdicts, and the replication check, is :mod:`auvpaper.eval.verdicts`'s."""

from __future__ import annotations

import numpy as np
import pandas as pd
import scipy.stats

from auvpaper.config import AGENTS  # the paper's claims are about its leader and its follower
from auvpaper.eval.stats import estimate
from auvpaper.eval.summary import normalised_units, of_expert
from auvpaper.eval.table3 import paper_rate, success_values
from auvpaper.eval.verdicts import Claim, Part, Study, comparable, compare, threshold

# ---------------------------------------------------------------- per-seed values of a study


def _runs(s: Study, method: str, agent: str) -> pd.DataFrame:
    t = s.training
    return t[(t.method == method) & (t.agent == agent)].sort_values("seed")


def _training(s: Study, method: str, agent: str, column: str) -> pd.DataFrame:
    """A normalised score per seed, with its unit: the replicate that normalises it."""
    r = _runs(s, method, agent)
    return pd.DataFrame({"seed": r.seed, "value": r[column].astype(float),
                         "unit": pd.to_numeric(normalised_units(r), errors="coerce")})


def _to_demos(s: Study, method: str, agent: str) -> pd.DataFrame:
    """Final return / the return of the expert whose demonstrations the run learned from."""
    r = _runs(s, method, agent)
    which = s.demos[method]
    ref = [float(sel[(sel.selection == which) & (sel.agent == agent)].mean_return.iloc[0])
           for sel in (s.selections[int(k)] for k in r.expert)]
    value = [float(of_expert(f, x)) for f, x in zip(r.final_return.astype(float), ref,
                                                      strict=True)]
    return pd.DataFrame({"seed": r.seed, "value": value})


def _to_90(s: Study, method: str, agent: str) -> pd.DataFrame:
    """Episodes to 90 %; a run that never got there counts as its budget + 1."""
    r = _runs(s, method, agent)
    v = np.where(r.episodes_to_90pct.isna(), r.episodes + 1, r.episodes_to_90pct)
    v = np.where(r.expert_return > 0, v, np.nan)  # no 90 % of a return that is not positive
    return pd.DataFrame({"seed": r.seed, "value": v.astype(float),  # 90 % of the normaliser's
                         "unit": pd.to_numeric(normalised_units(r), errors="coerce")})


def _eval(s: Study, method: str, task: str, column: str) -> pd.DataFrame:
    e = s.evaluation
    e = e[(e.method == method) & (e.task == task)].sort_values("seed")
    out = pd.DataFrame({"seed": e.seed, "value": e[column].astype(float)})
    if column == "success_rate":  # a rate of e.episodes Bernoulli episodes per run
        out["episodes"] = e.episodes.astype(float)
    return out


def delay_slopes(delays: pd.DataFrame) -> pd.DataFrame:
    """C10's statistic, per seed (columns ``seed``, ``value``): the least-squares slope of the
    mean tracking error e_t (Eq. 22, dimensionless) against the delay (s), so in 1/s; NaN for a
    seed swept at one delay only. ``delays``: results/delay/episodes.csv (``seed``,
    ``delay_s``, ``mean_tracking_error`` per episode). Fig 14 (c) draws these values."""
    d = delays.groupby(["seed", "delay_s"]).mean_tracking_error.mean().reset_index()
    rows = []
    for seed, g in d.groupby("seed"):
        slope = (scipy.stats.linregress(g.delay_s, g.mean_tracking_error).slope
                 if g.delay_s.nunique() > 1 else np.nan)
        rows.append({"seed": seed, "value": slope})
    return pd.DataFrame(rows, columns=["seed", "value"])


def _delay_success(s: Study, delay: float) -> pd.DataFrame:
    d = s.delays[s.delays.delay_s == delay]
    g = d.groupby("seed").success.agg(["mean", "size"]).reset_index()
    return pd.DataFrame({"seed": g.seed, "value": g["mean"].astype(float),
                         "episodes": g["size"].astype(float)})


# ---------------------------------------------------------------- what each claim checks


def learns_faster_and_ends_higher(s: Study, a: str, agent: str) -> list[Part]:
    """C1-C3: ``a``'s ``agent`` above the baseline's in normalised AUC and final return."""
    b = s.roles.baseline
    return [
        compare(s, f"{agent} normalised AUC", "", a, b,
                lambda m: _training(s, m, agent, "auc_normalised")),
        compare(s, f"{agent} normalised final return", "", a, b,
                lambda m: _training(s, m, agent, "normalised_final")),
    ]


def suboptimal_leader_faster_follower_comparable(s: Study) -> list[Part]:
    """C3: with sub-optimal demonstrations the leader learns faster and better than the
    baseline's, the follower's final return is within the margin of the baseline's."""
    m = s.roles.imitation_suboptimal
    return learns_faster_and_ends_higher(s, m, "leader") + [comparable(
        s, "follower normalised final return (comparable)", "", m, s.roles.baseline,
        lambda x: _training(s, x, "follower", "normalised_final"),
        s.thresholds.comparable_margin)]


def episodes_to_90_note(s: Study, methods: list[str], agents: tuple[str, ...]) -> str:
    """Episodes to 90 % of the expert's return per method and agent (shown, not judged)."""
    parts = []
    for agent in agents:
        for m in methods:
            r = _runs(s, m, agent)
            never = int(r.episodes_to_90pct.isna().sum())
            if len(r) == 0:
                continue
            if never == len(r):
                text = f"never (> {int(r.episodes.max())})"
            else:
                e = estimate(_to_90(s, m, agent).value, s.thresholds.bootstrap,
                             s.thresholds.statistic)
                text = f"{s.thresholds.statistic} {e.point:.0f}"
                if never:
                    text += f" ({never} of {len(r)} seeds never; counted as budget + 1)"
            parts.append(f"{agent} {m} {text}")
    return "episodes to 90 % (not judged): " + "; ".join(parts)


def bounded_by_demonstrations(s: Study) -> list[Part]:
    """C4: optimal demonstrations end above sub-optimal ones, and neither imitator ends far
    above the expert it learned from."""
    o, u, th = s.roles.imitation_optimal, s.roles.imitation_suboptimal, s.thresholds
    parts = []
    for agent in AGENTS:
        parts.append(compare(s, f"{agent} normalised final return, optimal vs sub-optimal "
                             "demos", "", o, u,
                             lambda m, agent=agent: _training(s, m, agent, "normalised_final")))
    for m in (o, u):
        for agent in AGENTS:
            parts.append(threshold(s, f"{agent} {m} final / its demonstrating expert's return",
                                   "", m, _to_demos(s, m, agent), upper=1 + th.above_expert))
    return parts


def completes_original_task_at_15m(s: Study) -> list[Part]:
    """C5: both methods' success rates above the threshold on the original task, and the
    follower's mean distance error from 15 m below its threshold."""
    th, task, parts = s.thresholds, s.task("original"), []
    for m in (s.roles.imitation_optimal, s.roles.baseline):
        parts.append(threshold(s, f"{m} success rate, {task}", "", m,
                               _eval(s, m, task, "success_rate"), lower=th.success_rate))
    for m in (s.roles.imitation_optimal, s.roles.baseline):
        parts.append(threshold(s, f"{m} mean |g_F - 15|, {task}", "m", m,
                               _eval(s, m, task, "mean_follower_distance_error"),
                               upper=th.follower_distance_error_m))
    return parts


def smaller_in_evaluation(s: Study, task: str, column: str, label: str, a: str,
                          b: str) -> Part:
    """``a``'s evaluation statistic ``column`` on ``task`` below ``b``'s."""
    return compare(s, f"{label}, {task}", "m", a, b, lambda m: _eval(s, m, task, column),
                   larger_is_better=False)


def passes_closer_on_a_shorter_path(s: Study) -> list[Part]:
    """C6: the imitator's leader passes obstacles closer and on a shorter path (original)."""
    o, b = s.roles.imitation_optimal, s.roles.baseline
    task = s.task("original")
    return [smaller_in_evaluation(s, task, "min_obstacle_distance_leader",
                                  "leader closest obstacle", o, b),
            smaller_in_evaluation(s, task, "path_length_leader", "leader path length", o, b)]


def baseline_follower_heading_steadier(s: Study) -> list[Part]:
    """C7: the baseline's follower heading deviation spreads less within an episode."""
    task = s.task("original")
    return [compare(s, f"follower heading spread, {task}", "rad", s.roles.baseline,
                    s.roles.imitation_optimal,
                    lambda m: _eval(s, m, task, "heading_spread_follower"),
                    larger_is_better=False)]


def table3_success_rates(s: Study) -> list[Part]:
    """C8: each Table 3 cell's mean success rate within the margin of the paper's; no part
    (not applicable) on a task the paper did not run (a 3-D study's)."""
    th, parts = s.thresholds, []
    for task in s.tasks:
        for role in ("imitation_optimal", "baseline"):
            m = getattr(s.roles, role)
            paper = paper_rate(task, role)
            if not np.isfinite(paper):
                continue
            values = success_values(s.evaluation, m, task)
            parts.append(threshold(s, f"{m} success rate, {task} (paper {100 * paper:.0f} %)", "",
                                   m, pd.DataFrame({"seed": values.seed,
                                                    "value": values.success_rate,
                                                    "episodes": values.episodes}),
                                   paper - th.table3_points, paper + th.table3_points,
                                   statistic="mean"))
    return parts


def shorter_and_closer_to_route_in_new_tasks(s: Study) -> list[Part]:
    """C9: in the continuous and dense-closure tasks the imitator's leader path is shorter and
    its mean distance from the route smaller."""
    return [smaller_in_evaluation(s, task, col, label, s.roles.imitation_optimal,
                                  s.roles.baseline)
            for task in (s.task("continuous"), s.task("dense_closure"))
            for col, label in (("path_length_leader", "leader path length"),
                               ("mean_route_distance_leader", "leader route distance"))]


def error_grows_with_delay_task_still_done(s: Study) -> list[Part]:
    """C10: the slope of the tracking error against the delay is positive, and the success
    rate at every delay is above the threshold."""
    m, th = s.delay_method, s.thresholds
    parts = [threshold(s, "slope of mean e_t against delay", "1/s", m, delay_slopes(s.delays),
                       lower=0.0)]
    for delay in s.delay_values:
        parts.append(threshold(s, f"success rate at {delay:g} s delay", "", m,
                               _delay_success(s, delay), lower=th.success_rate))
    return parts


def balanced_sampling_learns_faster(s: Study) -> list[Part]:
    """C11: balanced expert sampling's normalised AUC above uniform sampling's (the ablation)."""
    o, a = s.roles.imitation_optimal, s.roles.ablation
    return [compare(s, f"{agent} normalised AUC, balanced vs uniform sampling", "", o, a,
                    lambda m, agent=agent: _training(s, m, agent, "auc_normalised"))
            for agent in AGENTS]


LEARNING_STAT = ("normalised AUC (mean over the budget of return / expert return) and "
                 "normalised final return (last 10 % of training / expert return), per seed")
CLAIMS = [
    Claim("C1", "With optimal demonstrations, MAGAIL's leader learns faster and ends higher than "
          "IPPO's (Fig 8).", LEARNING_STAT, "MAGAIL above IPPO throughout (Fig 8a)",
          lambda s: learns_faster_and_ends_higher(s, s.roles.imitation_optimal, "leader"),
          lambda s: episodes_to_90_note(s, [s.roles.imitation_optimal, s.roles.baseline],
                                        ["leader"])),
    Claim("C2", "The same for the follower (Fig 8).", LEARNING_STAT,
          "MAGAIL above IPPO throughout (Fig 8b)",
          lambda s: learns_faster_and_ends_higher(s, s.roles.imitation_optimal, "follower"),
          lambda s: episodes_to_90_note(s, [s.roles.imitation_optimal, s.roles.baseline],
                                        ["follower"])),
    Claim("C3", "With sub-optimal demonstrations MAGAIL's leader learns faster and better than "
          "IPPO; its follower is comparable to IPPO (Fig 8).",
          LEARNING_STAT + "; follower comparable = normalised final returns within the margin",
          "sub-optimal MAGAIL leader above IPPO; follower similar (Fig 8)",
          suboptimal_leader_faster_follower_comparable,
          lambda s: episodes_to_90_note(s, [s.roles.imitation_suboptimal, s.roles.baseline],
                                        ["leader"])),
    Claim("C4", "MAGAIL is bounded by its demonstrations: MAGAIL-optimal ends above "
          "MAGAIL-suboptimal, and neither ends far above its expert's return.",
          "normalised final returns; final return / the demonstrating expert's return (its own "
          "replicate's optimal or sub-optimal pair)",
          "optimal above sub-optimal, both below their experts (Fig 8)",
          bounded_by_demonstrations),
    Claim("C5", "Both methods complete the original task; the follower keeps about 15 m from the "
          "leader (Fig 9/10).", "success rate (evaluation episodes per seed); mean |g_F - 15| "
          "(m), per seed", "both complete; ~15 m kept", completes_original_task_at_15m),
    Claim("C6", "MAGAIL passes obstacles closer than IPPO and its trajectories are shorter "
          "(Fig 9/10, original task).", "leader's closest sensed obstacle (m) and path length "
          "(m), episode means per seed", "closer and shorter (Fig 9c, 10)",
          passes_closer_on_a_shorter_path),
    Claim("C7", "IPPO's follower heading deviation fluctuates less than MAGAIL's (Fig 9).",
          "standard deviation of a_F within an episode (rad), episode mean per seed",
          "IPPO smoother (Fig 9e)", baseline_follower_heading_steadier),
    Claim("C8", "Success rates 100/100, 100/100, 96/43 % (MAGAIL/IPPO) in the original, "
          "continuous and dense-closure tasks (Table 3).",
          "success rate, mean over seeds (Table 3); a cell agrees when its CI lies within the "
          "paper's rate +- claims.table3_points", "see Table 3", table3_success_rates),
    Claim("C9", "In the new tasks MAGAIL's trajectories are shorter and its leader stays closer "
          "to the route (Fig 11-13).", "leader path length and mean g_L (m), per seed",
          "shorter, closer (Fig 11-13)", shorter_and_closer_to_route_in_new_tasks),
    Claim("C10", "The tracking error grows with the communication delay, and the task is still "
          "completed at every delay (Fig 14).", "per seed: least-squares slope of the mean e_t "
          "(Eq. 22) against the delay, and the success rate at each delay",
          "larger error with longer delay; always completed",
          error_grows_with_delay_task_still_done),
    Claim("C11", "Balanced expert sampling learns faster than uniform sampling (original MAGAIL) "
          "(§3.2).", "normalised AUC per seed", "faster (§3.2, no numbers given)",
          balanced_sampling_learns_faster,
          lambda s: episodes_to_90_note(s, [s.roles.imitation_optimal, s.roles.ablation],
                                        AGENTS)),
]
