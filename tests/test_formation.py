"""A leader and a column of n followers (SPEC §12): names, starts, the predecessor as each
follower's reference, collisions between AUVs, and the one-follower setting kept as it was."""

import numpy as np
import pytest

from auvpaper.config import ConfigError, agent_names, deep_merge, load_config
from auvpaper.env import FormationBatch
from auvpaper.env import equations as eq

STRAIGHT, F_SLOW = 2, 4  # leader Table 1, follower Table 2


def column(followers: int, **extra):
    return load_config(overrides=deep_merge({"formation": {"followers": followers}}, extra))


def random_steps(env, steps, seed=0):
    """Random actions for every agent until every row is done or ``steps``; the outputs."""
    rng = np.random.default_rng(seed)
    outs = []
    for _ in range(steps):
        outs.append(env.step(*[rng.integers(0, k, env.num_envs) for k in env.num_actions]))
        if env.done.all():
            break
    return outs


def each(kernel, *columns):
    """A scalar kernel over the rows of equal-length columns; results stacked per output."""
    return np.array([kernel(*row) for row in zip(*columns, strict=True)]).T


def test_agent_names_keep_follower_for_one_and_number_a_column():
    assert agent_names(1) == ("leader", "follower")
    assert agent_names(3) == ("leader", "follower_1", "follower_2", "follower_3")
    env = FormationBatch(2, config=column(3))
    assert env.agents == agent_names(3) and env.num_agents == 4
    assert env.num_actions == (5, 10, 10, 10)
    with pytest.raises(ConfigError, match="formation.followers"):
        column(0)


def test_the_column_starts_one_spacing_behind_its_predecessor_inside_the_area(config):
    cfg = column(3)
    np.testing.assert_allclose(eq.start_positions(cfg), [[15, 0], [1, 0], [-13, 0], [-27, 0]])
    np.testing.assert_array_equal(eq.start_positions(config), [[15, 0], [1, 0]])
    assert eq.area_x_min(config) == config.world.area.x[0]  # the paper's area for n = 1
    assert eq.area_x_min(cfg) == config.world.area.x[0] - 2 * 14.0
    out = FormationBatch(1, config=cfg).reset(seed=0)
    np.testing.assert_allclose(out.obs[0, 1:, :2], [[14, 0]] * 3)  # each to its predecessor
    np.testing.assert_allclose(out.received[0], [[15, 0], [1, 0], [-13, 0]])


@pytest.mark.parametrize("delay_s", [0.0, 0.6])
def test_each_follower_observes_and_is_judged_by_its_predecessor(delay_s):
    """Follower i's g, a come from vehicle i - 1's (received) position; its failures and its
    tracking error (Eq. 22) from vehicle i - 1's true position."""
    cfg = column(3, world={"delay_s": delay_s})
    env = FormationBatch(8, task="original", config=cfg)
    env.reset(seed=4)
    outs = random_steps(env, 60)
    te, tp = eq.tracking_params(cfg), eq.termination_params(cfg)
    for out in outs:
        rows = out.active
        for f in range(1, 4):
            x, y = out.position[rows, f].T
            psi = out.heading[rows, f]
            rx, ry = out.received[rows, f - 1].T
            g, a = each(eq.follower_observation, x, y, psi, rx, ry)
            np.testing.assert_allclose(out.obs[rows, f, 0], g, atol=1e-9)
            np.testing.assert_allclose(out.obs[rows, f, 1], a, atol=1e-9)
            px, py = out.position[rows, f - 1].T
            g_t, a_t = each(eq.follower_observation, x, y, psi, px, py)
            np.testing.assert_allclose(out.tracking_error[rows, f - 1],
                                       eq.tracking_error(g_t, a_t, te), atol=1e-9)
            d = out.obs[rows, f, 2:].min(axis=1)
            own = np.array([eq.follower_failure(*z, tp) for z in zip(g_t, a_t, d, strict=True)])
            assert ((out.agent_reason[rows, f] & eq.FOLLOWER_FAILURES) == own).all()
        union = np.bitwise_or.reduce(out.agent_reason[rows], axis=1)
        assert ((out.reason[rows] & eq.FAILURES) == (union & eq.FAILURES)).all()
    if delay_s == 0.0:
        np.testing.assert_allclose(outs[5].received, outs[5].position[:, :3], atol=1e-12)


def test_the_first_pair_of_a_column_moves_as_the_pair_alone():
    """Adding followers changes nothing for the leader and follower 1 (same current, same
    actions) until the episode ends."""
    pair = FormationBatch(4, config=column(1))
    col = FormationBatch(4, config=column(2))
    a, b = pair.reset(seed=9), col.reset(seed=9)
    rng = np.random.default_rng(1)
    for _ in range(80):
        lead, follow = rng.integers(0, 5, 4), rng.integers(0, 10, 4)
        a, b = pair.step(lead, follow), col.step(lead, follow, np.full(4, F_SLOW))
        going = a.active & b.active  # rows both advanced (a finished row is frozen)
        for name in ("obs", "reward", "position", "heading"):
            np.testing.assert_array_equal(getattr(a, name)[going, :2],
                                          getattr(b, name)[going, :2], err_msg=name)
        np.testing.assert_array_equal(a.tracking_error[going, 0], b.tracking_error[going, 0])
        assert going.any()


def test_two_vehicles_closer_than_the_bound_both_fail():
    """Follower 1 starts 1.5 m behind the leader (the near bound lowered below that): the
    first step ends the episode with the collision bit for both and the failure reward."""
    cfg = load_config(overrides={
        "world": {"start": {"follower": [13.5, 0.0]}},
        "termination": {"follower_distance": [0.5, 25.0]},
        "current": {"speed_min": 0.0, "speed_max": 0.0, "initial_speed": [0.0, 0.0]},
        "tasks": {"empty": {"obstacles": []}}})
    env = FormationBatch(1, task="empty", config=cfg)
    env.reset(seed=0)
    out = env.step([STRAIGHT], [F_SLOW])
    assert out.terminated[0] and not out.success[0]
    assert out.reason[0] == eq.VEHICLE_COLLISION
    assert eq.reason_names(int(out.reason[0])) == ["vehicle_collision"]
    assert out.agent_reason[0].tolist() == [eq.VEHICLE_COLLISION] * 2
    assert out.failed[0].tolist() == [True, True]
    apart = load_config(overrides={**cfg.merged, "termination": {
        **cfg.merged["termination"], "vehicle_distance_min": 1.0}})
    env = FormationBatch(1, task="empty", config=apart)
    env.reset(seed=0)
    calm = env.step([STRAIGHT], [F_SLOW])
    assert not calm.done[0]  # 1.5 m apart is no collision under a 1 m bound
    assert out.reward[0, 0] - calm.reward[0, 0] == pytest.approx(cfg.rewards.failure)


def test_a_collision_inside_the_column_fails_only_that_pair():
    """Follower 2 starts 1.5 m behind follower 1: they collide, the leader does not."""
    cfg = column(2, termination={"follower_distance": [0.5, 25.0]},
                 tasks={"empty": {"obstacles": []}})
    env = FormationBatch(1, task="empty", config=cfg)
    env.reset(seed=0)
    env._veh[0, 2, 0] = env._veh[0, 1, 0] - 1.5  # noqa: SLF001 (place follower 2 by hand)
    out = env.step([STRAIGHT], [F_SLOW], [F_SLOW])
    assert out.agent_reason[0].tolist() == [0, eq.VEHICLE_COLLISION, eq.VEHICLE_COLLISION]
    assert out.failed[0].tolist() == [False, True, True] and out.terminated[0]


def test_step_takes_one_action_array_per_agent():
    env = FormationBatch(2, config=column(2))
    env.reset(seed=0)
    with pytest.raises(ValueError, match="one action array per agent"):
        env.step([0, 0], [0, 0])
    with pytest.raises(ValueError, match="follower_2 action 10 is out of range.*actions.follower"):
        env.step([0, 0], [0, 0], [0, 10])


def test_the_trained_formation_is_grouped_by_its_own_experts():
    """compare_trained resamples each side by its own study's expert replicates: the trained
    formation of one expert has no expert level (its interval is the flat one over seeds),
    while the same rows read as a study of three replicates would get one."""
    import pandas as pd

    from auvpaper.config import load_config
    from auvpaper.eval.columns import METRICS, compare_trained
    from auvpaper.eval.stats import estimate

    nominal = load_config()
    one_expert = load_config(overrides={"experts": {"seeds": [0]}})
    rng = np.random.default_rng(0)
    rows = []
    for side, shift in (("zero", 0.0), ("trained", 0.1)):
        for seed in range(1, 11):
            for position in (1, 2):
                values = dict.fromkeys(METRICS, 0.5)
                values["success_rate"] = shift + 0.3 * (seed % 3) + rng.normal(0, 0.01)
                rows.append({"side": side, "method": "magail_optimal", "seed": seed,
                             "followers": 2, "position": position, "task": "original",
                             **values})
    frame = pd.DataFrame(rows)
    zero = frame[frame.side == "zero"].drop(columns="side")
    trained = frame[frame.side == "trained"].drop(columns="side")
    ours = compare_trained(nominal, zero, trained, one_expert).iloc[0]
    three = load_config(overrides={"experts": {"seeds": [0, 1, 2]}})
    wrong = compare_trained(three, zero, trained).iloc[0]
    flat = estimate(trained[trained.position == 1].success_rate, nominal.claims.bootstrap, "mean")
    assert (ours.trained_low, ours.trained_high) == (flat.low, flat.high)
    assert wrong.trained_high - wrong.trained_low > ours.trained_high - ours.trained_low


def test_the_formations_success_intervals_stay_inside_0_and_100_percent():
    """A success rate near 100 % carries its episodes' binomial noise: the interval stays at
    most 1 and keeps a width where every seed succeeds (a t-interval printed 99.4 % [98.6,
    100.3] in a real run)."""
    import pandas as pd

    from auvpaper.config import load_config
    from auvpaper.eval.columns import METRICS, compare_trained

    nominal = load_config()
    one_expert = load_config(overrides={"experts": {"seeds": [0]}})
    rows = []
    for side, rates in (("zero", [1.0, 0.98, 1.0, 0.96, 1.0]), ("trained", [1.0] * 5)):
        for seed, rate in enumerate(rates, start=1):
            for position in (1, 2):
                rows.append({"side": side, "method": "magail_optimal", "seed": seed,
                             "followers": 2, "position": position, "task": "original",
                             "episodes": 50, **dict.fromkeys(METRICS, 0.5),
                             "success_rate": rate})
    frame = pd.DataFrame(rows)
    zero = frame[frame.side == "zero"].drop(columns="side")
    trained = frame[frame.side == "trained"].drop(columns="side")
    row = compare_trained(nominal, zero, trained, one_expert).iloc[0]
    assert row.quantity == "success_rate"
    assert 0 <= row.zero_shot_low < row.zero_shot_high <= 1, row
    assert 0 <= row.trained_low < row.trained_high <= 1, row  # 250/250: not certain
    assert -1 <= row.low < row.high <= 1
