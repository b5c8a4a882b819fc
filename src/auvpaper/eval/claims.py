"""The claims table (SPEC §11): each paper claim, the statistic we measured, and a verdict from a
rule written here, applied to the pipeline's own tables.

Comparisons between two methods use the per-seed values: a difference counts as *clear* when the
means differ by more than twice their combined standard error (with 3 seeds, a rough screen,
stated as such). A claim is ``supported`` when every part of it holds clearly, ``not supported``
when some part is clearly contradicted (or a threshold fails), else ``inconclusive``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pandas as pd

SUPPORTED, NOT_SUPPORTED, INCONCLUSIVE = "supported", "not supported", "inconclusive"
CLAIM_COLUMNS = ["claim", "statement", "statistic", "ours", "spread", "paper", "verdict"]


@dataclass(frozen=True)
class Comparison:
    """a vs b where larger is better: +1 clearly better, -1 clearly worse, 0 unclear."""

    mean_a: float
    mean_b: float
    sd_a: float
    sd_b: float
    sign: int


def compare(a, b, larger_is_better: bool = True) -> Comparison:
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    ma, mb = np.nanmean(a), np.nanmean(b)
    sa = np.nanstd(a, ddof=1) if np.sum(~np.isnan(a)) > 1 else 0.0
    sb = np.nanstd(b, ddof=1) if np.sum(~np.isnan(b)) > 1 else 0.0
    se = math.sqrt(sa**2 / max(1, np.sum(~np.isnan(a))) + sb**2 / max(1, np.sum(~np.isnan(b))))
    diff = (ma - mb) if larger_is_better else (mb - ma)
    sign = 1 if diff > 2 * se else (-1 if diff < -2 * se else 0)
    if se == 0.0 and diff != 0.0:
        sign = 1 if diff > 0 else -1
    return Comparison(ma, mb, sa, sb, sign)


def combine(signs: list[int]) -> str:
    if any(s < 0 for s in signs):
        return NOT_SUPPORTED
    if all(s > 0 for s in signs):
        return SUPPORTED
    return INCONCLUSIVE


def _episodes_to_90(training: pd.DataFrame, method: str, agent: str) -> np.ndarray:
    """Episodes to 90 % per seed; a run that never got there counts as its budget + 1."""
    t = training[(training.method == method) & (training.agent == agent)]
    return np.where(t.episodes_to_90pct.isna(), t.episodes + 1, t.episodes_to_90pct).astype(float)


def _episodes_text(training: pd.DataFrame, method: str, agent: str) -> str:
    """Mean episodes to 90 % as text, naming the seeds that never got there (no bare budget+1)."""
    t = training[(training.method == method) & (training.agent == agent)]
    never = int(t.episodes_to_90pct.isna().sum())
    if never == len(t):
        return f"never (> {int(t.episodes.max())})"
    mean = f"{_episodes_to_90(training, method, agent).mean():.0f}"
    return mean + (f" ({never} of {len(t)} seeds never; counted as budget + 1)" if never else "")


def _final(training: pd.DataFrame, method: str, agent: str) -> np.ndarray:
    t = training[(training.method == method) & (training.agent == agent)]
    return t.final_return.to_numpy(dtype=float)


def _eval(evaluation: pd.DataFrame, method: str, task: str, column: str) -> np.ndarray:
    e = evaluation[(evaluation.method == method) & (evaluation.task == task)]
    return e[column].to_numpy(dtype=float)


def _fmt(c: Comparison, a: str, b: str, unit: str = "") -> tuple[str, str]:
    return (f"{a} {c.mean_a:.1f}{unit} vs {b} {c.mean_b:.1f}{unit}",
            f"s.d. {c.sd_a:.1f} / {c.sd_b:.1f}")


def learning_claim(training, claim, agent, statement, paper, demos="magail_optimal",
                   follower_comparable=False):
    speed = compare(_episodes_to_90(training, demos, agent),
                    _episodes_to_90(training, "ippo", agent), larger_is_better=False)
    final = compare(_final(training, demos, agent), _final(training, "ippo", agent))
    if follower_comparable:  # C3 follower: "comparable" = no clear difference in the final return
        verdict = SUPPORTED if final.sign == 0 else NOT_SUPPORTED
    else:
        verdict = combine([speed.sign, final.sign])
    ours = (f"episodes to 90 %: {_episodes_text(training, demos, agent)} vs IPPO "
            f"{_episodes_text(training, 'ippo', agent)}; final return: "
            f"{final.mean_a:.1f} vs IPPO {final.mean_b:.1f}")
    spread = (f"s.d. episodes {speed.sd_a:.0f} / {speed.sd_b:.0f}; final {final.sd_a:.1f} / "
              f"{final.sd_b:.1f}")
    stat = "episodes until the trailing 100-episode mean reaches 90 % of the optimal expert; " \
           "mean return over the last 10 % of training (per seed)"
    return [claim, statement, stat, ours, spread, paper, verdict]


def claims_table(training: pd.DataFrame, evaluation: pd.DataFrame, delays: pd.DataFrame,
                 selection: pd.DataFrame, table3: pd.DataFrame) -> pd.DataFrame:
    """Rows C1-C11 from the summary tables the pipeline writes."""
    rows = [
        learning_claim(training, "C1", "leader", "With optimal demonstrations, MAGAIL's leader "
                       "learns faster and ends higher than IPPO's (Fig 8).",
                       "MAGAIL above IPPO throughout (Fig 8a)"),
        learning_claim(training, "C2", "follower", "The same for the follower (Fig 8).",
                       "MAGAIL above IPPO throughout (Fig 8b)"),
    ]
    c3_leader = learning_claim(training, "C3", "leader", "", "", demos="magail_suboptimal")
    c3_follow = learning_claim(training, "C3", "follower", "", "", demos="magail_suboptimal",
                               follower_comparable=True)
    verdicts = {c3_leader[-1], c3_follow[-1]}
    c3_verdict = (SUPPORTED if verdicts == {SUPPORTED} else
                  NOT_SUPPORTED if NOT_SUPPORTED in verdicts else INCONCLUSIVE)
    rows.append(["C3", "With sub-optimal demonstrations MAGAIL's leader learns faster and better "
                 "than IPPO; its follower is comparable to IPPO (Fig 8).",
                 c3_leader[2] + "; follower comparable = final returns not clearly different",
                 "leader: " + c3_leader[3] + "; follower: " + c3_follow[3],
                 "leader: " + c3_leader[4] + "; follower: " + c3_follow[4],
                 "sub-optimal MAGAIL leader above IPPO; follower similar (Fig 8)", c3_verdict])
    # C4: bounded by the demonstrations
    signs, parts, spreads = [], [], []
    for agent in ("leader", "follower"):
        c = compare(_final(training, "magail_optimal", agent),
                    _final(training, "magail_suboptimal", agent))
        signs.append(c.sign)
        parts.append(f"{agent}: optimal {c.mean_a:.1f} vs sub-optimal {c.mean_b:.1f}")
        spreads.append(f"{agent} s.d. {c.sd_a:.1f} / {c.sd_b:.1f}")
        for name, method in (("optimal", "magail_optimal"), ("suboptimal", "magail_suboptimal")):
            expert = float(selection[(selection.selection == name)
                                     & (selection.agent == agent)].mean_return.iloc[0])
            above = np.nanmean(_final(training, method, agent)) / expert
            parts.append(f"{method} {agent} / its expert = {above:.2f}")
            if above > 1.05:
                signs.append(-1)
    rows.append(["C4", "MAGAIL is bounded by its demonstrations: MAGAIL-optimal ends above "
                 "MAGAIL-suboptimal, and neither ends far (> 5 %) above its expert's return.",
                 "final returns per seed; ratio of final return to the demonstrating expert's",
                 "; ".join(parts), "; ".join(spreads),
                 "optimal above sub-optimal, both below their experts (Fig 8)", combine(signs)])
    # C5: both complete the original task; the follower keeps about 15 m
    s_m = _eval(evaluation, "magail_optimal", "original", "success_rate")
    s_i = _eval(evaluation, "ippo", "original", "success_rate")
    g_m = _eval(evaluation, "magail_optimal", "original", "mean_follower_distance_error")
    g_i = _eval(evaluation, "ippo", "original", "mean_follower_distance_error")
    ok = min(s_m.mean(), s_i.mean()) >= 0.95 and max(g_m.mean(), g_i.mean()) <= 2.0
    rows.append(["C5", "Both methods complete the original task; the follower keeps about 15 m "
                 "from the leader (Fig 9/10).",
                 "success rate (100 episodes per seed); mean |g_F - 15| (m); thresholds 95 % and "
                 "2 m", f"success MAGAIL {s_m.mean():.3f}, IPPO {s_i.mean():.3f}; |g_F - 15| "
                 f"MAGAIL {g_m.mean():.2f} m, IPPO {g_i.mean():.2f} m",
                 f"success s.d. {s_m.std(ddof=1):.3f} / {s_i.std(ddof=1):.3f}",
                 "both complete; ~15 m kept", SUPPORTED if ok else NOT_SUPPORTED])
    # C6: MAGAIL passes obstacles closer and its trajectories are shorter (original)
    d = compare(_eval(evaluation, "magail_optimal", "original", "min_obstacle_distance_leader"),
                _eval(evaluation, "ippo", "original", "min_obstacle_distance_leader"),
                larger_is_better=False)
    p = compare(_eval(evaluation, "magail_optimal", "original", "path_length_leader"),
                _eval(evaluation, "ippo", "original", "path_length_leader"),
                larger_is_better=False)
    rows.append(["C6", "MAGAIL passes obstacles closer than IPPO and its trajectories are "
                 "shorter (Fig 9/10, original task).",
                 "leader's closest sensed obstacle (m) and path length (m), episode means per "
                 "seed", f"closest {d.mean_a:.2f} vs IPPO {d.mean_b:.2f} m; path {p.mean_a:.1f} "
                 f"vs IPPO {p.mean_b:.1f} m", f"s.d. {d.sd_a:.2f} / {d.sd_b:.2f}; "
                 f"{p.sd_a:.1f} / {p.sd_b:.1f}", "closer and shorter (Fig 9c, 10)",
                 combine([d.sign, p.sign])])
    # C7: IPPO's follower heading deviation fluctuates less than MAGAIL's
    h = compare(_eval(evaluation, "ippo", "original", "heading_spread_follower"),
                _eval(evaluation, "magail_optimal", "original", "heading_spread_follower"),
                larger_is_better=False)
    rows.append(["C7", "IPPO's follower heading deviation fluctuates less than MAGAIL's (Fig 9).",
                 "standard deviation of a_F within an episode (rad), mean per seed",
                 f"IPPO {h.mean_a:.3f} vs MAGAIL {h.mean_b:.3f} rad",
                 f"s.d. {h.sd_a:.3f} / {h.sd_b:.3f}", "IPPO smoother (Fig 9e)",
                 combine([h.sign])])
    # C8: Table 3 within 10 percentage points of the paper in every cell
    gaps = (table3.success_rate - table3.paper_success_rate).abs()
    cells = "; ".join(f"{r.task} {r.algorithm} {100 * r.success_rate:.0f} %"
                      for r in table3.itertuples())
    paper = "; ".join(f"{r.task} {r.algorithm} {100 * r.paper_success_rate:.0f} %"
                      for r in table3.itertuples())
    rows.append(["C8", "Success rates 100/100, 100/100, 96/43 % (MAGAIL/IPPO) in the original, "
                 "continuous and dense-closure tasks (Table 3).",
                 "success rate pooled over seeds; supported if every cell is within 10 "
                 "percentage points of the paper", cells,
                 "largest gap " + f"{100 * gaps.max():.0f} points", paper,
                 SUPPORTED if (gaps <= 0.10).all() else NOT_SUPPORTED])
    # C9: in the new tasks MAGAIL's paths are shorter and its leader stays closer to the route
    signs, parts = [], []
    for task in ("continuous", "dense_closure"):
        for col, label in (("path_length_leader", "path"), ("mean_route_distance_leader",
                                                            "route distance")):
            c = compare(_eval(evaluation, "magail_optimal", task, col),
                        _eval(evaluation, "ippo", task, col), larger_is_better=False)
            signs.append(c.sign)
            parts.append(f"{task} {label} {c.mean_a:.1f} vs IPPO {c.mean_b:.1f} m")
    rows.append(["C9", "In the new tasks MAGAIL's trajectories are shorter and its leader stays "
                 "closer to the route (Fig 11-13).",
                 "leader path length and mean g_L (m), per seed", "; ".join(parts),
                 "2 x s.e. rule per pair", "shorter, closer (Fig 11-13)", combine(signs)])
    # C10: tracking error grows with the delay; the task is completed at every delay
    by = delays.groupby("delay_s").agg(err=("mean_tracking_error", "mean"),
                                       success=("success", "mean")).sort_index()
    grows = bool(np.all(np.diff(by.err.to_numpy()) > 0))
    done = bool((by.success >= 0.95).all())
    rows.append(["C10", "The tracking error grows with the communication delay, and the task is "
                 "still completed at every delay (Fig 14).",
                 "mean e_t per episode (Eq. 22) and success rate per delay (all seeds); grows = "
                 "strictly increasing", "; ".join(f"{d:g} s: e {r.err:.4f}, success "
                                                  f"{r.success:.2f}" for d, r in by.iterrows()),
                 f"{len(delays)} episodes", "larger error with longer delay; always completed",
                 SUPPORTED if grows and done else NOT_SUPPORTED])
    # C11: balanced expert sampling learns faster than uniform
    signs, parts, spreads = [], [], []
    for agent in ("leader", "follower"):
        c = compare(_episodes_to_90(training, "magail_optimal", agent),
                    _episodes_to_90(training, "magail_uniform", agent), larger_is_better=False)
        signs.append(c.sign)
        parts.append(f"{agent}: balanced {_episodes_text(training, 'magail_optimal', agent)} vs "
                     f"uniform {_episodes_text(training, 'magail_uniform', agent)} episodes")
        spreads.append(f"{agent} s.d. {c.sd_a:.0f} / {c.sd_b:.0f}")
    rows.append(["C11", "Balanced expert sampling learns faster than uniform sampling (original "
                 "MAGAIL) (§3.2).", "episodes until 90 % of the optimal expert, per seed",
                 "; ".join(parts), "; ".join(spreads), "faster (§3.2, no numbers given)",
                 combine(signs)])
    return pd.DataFrame(rows, columns=CLAIM_COLUMNS)


def claims_markdown(table: pd.DataFrame) -> str:
    lines = ["| claim | statement | ours | spread | paper | verdict |",
             "|---|---|---|---|---|---|"]
    def cell(text) -> str:
        return str(text).replace("|", "\\|")

    for r in table.itertuples():
        lines.append(f"| {r.claim} | {cell(r.statement)} | {cell(r.ours)} | {cell(r.spread)} | "
                     f"{cell(r.paper)} | **{r.verdict}** |")
    lines.append("")
    lines.append("Verdict rule: a difference between two methods counts when the means over "
                 "seeds differ by more than twice their combined standard error; a claim is "
                 "supported when every part holds, not supported when a part is contradicted "
                 "or a threshold fails, inconclusive otherwise (auvpaper/eval/claims.py).")
    return "\n".join(lines) + "\n"
