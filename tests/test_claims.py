"""The claims rules on synthetic tables whose verdicts are known."""

import pandas as pd

from auvpaper.eval.claims import (
    INCONCLUSIVE,
    NOT_SUPPORTED,
    SUPPORTED,
    claims_markdown,
    claims_table,
    compare,
)

METHODS = ("magail_optimal", "magail_suboptimal", "magail_uniform", "ippo")


def training(final, speed):
    """final/speed: method -> (leader, follower) per-seed means; seeds jitter by ±1 / ±10."""
    rows = []
    for m in METHODS:
        for k, agent in enumerate(("leader", "follower")):
            for j, seed in enumerate((1, 2, 3)):
                rows.append({"method": m, "seed": seed, "agent": agent,
                             "final_return": final[m][k] + (j - 1),
                             "expert_return": 200.0,
                             "episodes_to_90pct": speed[m][k] + 10 * (j - 1),
                             "episodes": 3000})
    return pd.DataFrame(rows)


def evaluation(values):
    """values: (method, task) -> dict of metric means; seeds jitter slightly."""
    rows = []
    for (m, task), v in values.items():
        for j, seed in enumerate((1, 2, 3)):
            rows.append({"method": m, "seed": seed, "task": task, "episodes": 100,
                         **{k: x + 0.001 * (j - 1) for k, x in v.items()}})
    return pd.DataFrame(rows)


SELECTION = pd.DataFrame({"selection": ["optimal"] * 2 + ["suboptimal"] * 2,
                          "agent": ["leader", "follower"] * 2,
                          "mean_return": [200.0, 190.0, 180.0, 155.0]})


def metrics(success, path, dmin, route, gerr, spread):
    return {"success_rate": success, "path_length_leader": path,
            "min_obstacle_distance_leader": dmin, "mean_route_distance_leader": route,
            "mean_follower_distance_error": gerr, "heading_spread_follower": spread}


def scenario(paper_like: bool):
    good, bad = (190.0, 180.0), (170.0, 160.0)
    final = {"magail_optimal": good, "magail_suboptimal": (178.0, 150.0),
             "magail_uniform": good, "ippo": bad if paper_like else (195.0, 185.0)}
    speed = {"magail_optimal": (500, 500), "magail_suboptimal": (600, 900),
             "magail_uniform": (900, 900) if paper_like else (500, 500),
             "ippo": (1500, 1500) if paper_like else (400, 400)}
    if paper_like:
        final["magail_suboptimal"] = (178.0, 160.0)  # follower comparable to IPPO
    ev = {}
    for task in ("original", "continuous", "dense_closure"):
        ev["magail_optimal", task] = metrics(1.0, 140.0, 6.0, 2.0, 1.0, 0.20)
        ev["ippo", task] = metrics(1.0 if paper_like else 0.9, 150.0 if paper_like else 130.0,
                                   8.0, 4.0, 1.0, 0.10 if paper_like else 0.30)
    errors = [0.05, 0.06, 0.07, 0.08] if paper_like else [0.05, 0.04, 0.06, 0.05]
    delays = pd.DataFrame([{"delay_s": d, "seed": 1, "episode": e, "success": True,
                            "mean_tracking_error": err}
                           for d, err in zip((0, .2, .6, 1), errors, strict=True)
                           for e in range(3)])
    tasks = ["original"] * 2 + ["continuous"] * 2 + ["dense_closure"] * 2
    table3 = pd.DataFrame({"task": tasks,
                           "algorithm": ["MAGAIL", "IPPO"] * 3,
                           "success_rate": [1, 1, 1, 1, .95, .45] if paper_like
                           else [1, .9, 1, .9, .95, .85],
                           "paper_success_rate": [1, 1, 1, 1, .96, .43]})
    return training(final, speed), evaluation(ev), delays, SELECTION, table3


def test_paper_like_results_support_every_claim():
    table = claims_table(*scenario(paper_like=True))
    assert table.claim.tolist() == [f"C{i}" for i in range(1, 12)]
    assert (table.verdict == SUPPORTED).all(), table[["claim", "verdict"]]


def test_contrary_results_are_not_supported():
    v = dict(zip(*claims_table(*scenario(paper_like=False))[["claim", "verdict"]].T.values,
                 strict=True))
    for claim in ("C1", "C2", "C6", "C7", "C8", "C9", "C10"):
        assert v[claim] == NOT_SUPPORTED, claim
    assert v["C11"] == INCONCLUSIVE  # equal speeds: no clear difference either way


def test_compare_rule():
    assert compare([10, 11, 12], [1, 2, 3]).sign == 1
    assert compare([10, 11, 12], [1, 2, 3], larger_is_better=False).sign == -1
    assert compare([10, 20, 30], [12, 18, 31]).sign == 0
    assert compare([5.0], [4.0]).sign == 1


def test_markdown_has_every_claim():
    md = claims_markdown(claims_table(*scenario(paper_like=True)))
    for i in range(1, 12):
        assert f"| C{i} |" in md
    assert md.count("**supported**") == 11


def test_runs_that_never_reach_90_percent_are_named_not_shown_as_a_number():
    train, *rest = scenario(paper_like=True)
    sub = train.method == "magail_suboptimal"
    train.loc[sub, "episodes_to_90pct"] = float("nan")
    train.loc[sub & (train.agent == "leader") & (train.seed == 1), "episodes_to_90pct"] = 700.0
    c3 = claims_table(train, *rest).set_index("claim").loc["C3", "ours"]
    assert "follower: episodes to 90 %: never (> 3000)" in c3
    # seeds 2 and 3 count as 3001: mean (700 + 3001 + 3001) / 3
    assert "leader: episodes to 90 %: 2234 (2 of 3 seeds never; counted as budget + 1)" in c3
    assert "3001" not in c3
