"""The batched environment: signs, every termination in play, row handling, seeding, delay."""

import math

import numpy as np
import pytest

from auvpaper.config import deep_merge, load_config
from auvpaper.env import FormationBatch
from auvpaper.env import equations as eq
from conftest import CALM

LEFT1, LEFT2, STRAIGHT, RIGHT1, RIGHT2 = range(5)  # leader, Table 1
F_LEFT4, F_SLOW, F_FAST, F_RIGHT4 = 3, 4, 5, 9  # follower, Table 2


def make_config(**extra):
    over = deep_merge(CALM, {"tasks": {"empty": {"obstacles": []}}})
    return load_config(overrides=deep_merge(over, extra), study=False)  # a world only


def rollout(env, lead, follow, steps):
    """Step with fixed (or per-step callable) actions until every row is done or ``steps``."""
    outs = []
    for k in range(steps):
        a_l = lead(k, outs) if callable(lead) else np.full(env.num_envs, lead)
        a_f = follow(k, outs) if callable(follow) else np.full(env.num_envs, follow)
        outs.append(env.step(a_l, a_f))
        if env.done.all():
            break
    return outs


def test_initial_observation(calm_config):
    env = FormationBatch(3, config=calm_config)
    out = env.reset(seed=0)
    np.testing.assert_allclose(out.obs[:, 0], [[0, 0] + [25] * 6] * 3)
    np.testing.assert_allclose(out.obs[:, 1], [[14, 0] + [25] * 6] * 3)
    np.testing.assert_allclose(out.obs_norm[0, 1, :2], [14 / 25, 0])
    np.testing.assert_allclose(out.speed, 1.5077, atol=1e-3)  # steady speed at rotor 300
    assert not out.done.any() and (out.steps == 0).all()


def test_turn_left_increases_heading_and_a_L_sign(calm_config):
    env = FormationBatch(1, config=calm_config)
    env.reset(seed=0)
    outs = rollout(env, LEFT1, 0, 5)  # follower: turn left 1
    assert outs[-1].heading[0, 0] > 0.05 and outs[-1].heading[0, 1] > 0.05
    env.reset(seed=0)
    outs = rollout(env, RIGHT2, 4, 6)
    o = outs[-1]
    assert o.heading[0, 0] < 0
    assert o.obs[0, 0, 1] > 0  # heading right of c: the look-ahead point is to the left


def test_time_limit_is_a_truncation():
    cfg = make_config(world={"time_limit_steps": 5})
    env = FormationBatch(2, task="empty", config=cfg)
    env.reset(seed=0)
    outs = rollout(env, STRAIGHT, F_SLOW, 10)
    assert len(outs) == 5
    last = outs[-1]
    assert last.truncated.all() and not last.terminated.any() and not last.success.any()
    assert (last.reason == eq.TIME_LIMIT).all()
    assert (last.reward > 0).all()  # no failure penalty on a truncation


def test_goal_is_success_with_paper_scale_return():
    cfg = make_config()
    env = FormationBatch(1, task="empty", config=cfg)
    env.reset(seed=0)

    def keep_15m(k, outs):  # the follower's simplest speed controller
        g = outs[-1].obs[0, 1, 0] if outs else 14.0
        return np.array([F_FAST if g > 15.0 else F_SLOW])

    outs = rollout(env, STRAIGHT, keep_15m, 450)
    last = outs[-1]
    assert last.success[0] and last.terminated[0] and last.reason[0] == eq.GOAL
    assert last.position[0, 0, 0] >= 150.0
    returns = np.sum([o.reward[0] for o in outs], axis=0)
    # ~225 control steps at ~1 per step: the scale of the paper's expert returns (SPEC §3)
    assert 215 < len(outs) < 235
    assert 200 < returns[0] < 235 and 150 < returns[1] < 235


def test_follower_too_far_and_too_near():
    cfg = make_config()
    env = FormationBatch(1, task="empty", config=cfg)
    env.reset(seed=0)
    far = rollout(env, STRAIGHT, F_SLOW, 450)[-1]
    assert far.reason[0] == eq.FOLLOWER_FAR and far.terminated[0] and not far.success[0]
    assert far.obs[0, 1, 0] > 25.0
    assert far.reward[0, 1] < -150 and far.reward[0, 0] > 0  # only the follower is penalised
    assert far.failed[0].tolist() == [False, True]
    env.reset(seed=0)
    near = rollout(env, STRAIGHT, F_FAST, 450)[-1]
    assert near.reason[0] == eq.FOLLOWER_NEAR and near.obs[0, 1, 0] < 5.0
    assert near.reward[0, 1] < -150


def test_follower_heading_failure():
    cfg = make_config()
    env = FormationBatch(1, task="empty", config=cfg)
    env.reset(seed=0)
    last = rollout(env, STRAIGHT, F_LEFT4, 100)[-1]
    assert last.reason[0] & eq.FOLLOWER_HEADING
    assert abs(last.obs[0, 1, 1]) >= math.pi / 3


def test_leader_obstacle_failure_in_the_original_task(calm_config):
    env = FormationBatch(1, task="original", config=calm_config)
    env.reset(seed=0)
    outs = rollout(env, STRAIGHT, F_SLOW, 450)
    last = outs[-1]
    assert last.reason[0] & eq.LEADER_OBSTACLE
    assert min(last.obs[0, 0, 2:]) <= 2.0
    assert last.reward[0, 0] < -150
    assert 55 < last.position[0, 0, 0] < 66  # it saw the cylinder at (66, -2.5) in front
    before = outs[-2]
    assert 2.0 < min(before.obs[0, 0, 2:]) <= 5.0 and before.reward[0, 0] < -2.5  # Eq. 16 band


def test_leaving_the_area_has_no_penalty():
    cfg = make_config(world={"area": {"y": [-3.0, 3.0]}})
    env = FormationBatch(1, task="empty", config=cfg)
    env.reset(seed=0)
    last = rollout(env, LEFT1, 4, 200)[-1]
    assert last.reason[0] & eq.LEADER_LEFT_AREA and last.terminated[0]
    assert not last.reason[0] & eq.LEADER_FAILURES
    assert last.reward[0, 0] > -5


def test_finished_rows_are_frozen_until_reset_done():
    cfg = make_config(world={"time_limit_steps": 3})
    env = FormationBatch(2, task="empty", config=cfg)
    env.reset(seed=0)
    rollout(env, STRAIGHT, F_SLOW, 3)
    assert env.done.all()
    frozen = env.step([STRAIGHT, STRAIGHT], [F_SLOW, F_SLOW])
    again = env.step([LEFT2, LEFT2], [F_FAST, F_FAST])
    assert not again.active.any() and not again.done.any()
    np.testing.assert_array_equal(again.position, frozen.position)
    np.testing.assert_array_equal(again.reward, 0.0)
    fresh = env.reset_done()
    assert fresh.active.all() and (fresh.steps == 0).all()
    np.testing.assert_allclose(fresh.position[:, 0], [[15.0, 0.0]] * 2)


def test_rewards_and_terminations_come_from_the_equations(config):
    """The env's numbers equal the equation kernels applied to its own observations."""
    env = FormationBatch(64, config=config)
    env.reset(seed=3)
    rng = np.random.default_rng(0)
    rp, bands = eq.reward_params(config)
    tp = eq.termination_params(config)
    for _ in range(60):
        out = env.step(rng.integers(0, 5, 64), rng.integers(0, 10, 64))
        for i in np.flatnonzero(out.active):
            (g_l, a_l, *d_l), (g_f, a_f, *d_f) = out.obs[i]
            code_l = eq.leader_failure(g_l, a_l, min(d_l), tp)
            code_f = eq.follower_failure(g_f, a_f, min(d_f), tp)
            # (equal up to fused multiply-adds in the inlined copy)
            r_l = eq.leader_reward(g_l, a_l, min(d_l), code_l != 0, rp, bands)
            r_f = eq.follower_reward(g_f, a_f, min(d_f), code_f != 0, rp, bands)
            assert out.reward[i, 0] == pytest.approx(r_l, rel=1e-12, abs=1e-12)
            assert out.reward[i, 1] == pytest.approx(r_f, rel=1e-12, abs=1e-12)
            assert (out.reason[i] & eq.LEADER_FAILURES) == code_l
            assert (out.reason[i] & eq.FOLLOWER_FAILURES) == code_f
        env.reset_done()


def _random_rollout(env, seed, steps=80):
    rng = np.random.default_rng(seed)
    outs = []
    for _ in range(steps):
        outs.append(env.step(rng.integers(0, 5, env.num_envs), rng.integers(0, 10, env.num_envs)))
        env.reset_done()
    return outs


def test_same_seed_same_episodes_different_seed_different_currents(config):
    a, b, c = (FormationBatch(8, config=config) for _ in range(3))
    a.reset(seed=11)
    b.reset(seed=11)
    c.reset(seed=12)
    assert not np.allclose(a.current(), c.current())
    assert len({tuple(v) for v in a.current().round(12)}) == 8  # every row its own current
    ra, rb, rc = _random_rollout(a, 0), _random_rollout(b, 0), _random_rollout(c, 0)
    for x, y in zip(ra, rb, strict=True):
        np.testing.assert_array_equal(x.obs, y.obs)
        np.testing.assert_array_equal(x.reward, y.reward)
        np.testing.assert_array_equal(x.reason, y.reason)
    assert not np.allclose(ra[-1].position, rc[-1].position)


def test_an_episode_replays_from_its_seed_in_any_batch(config):
    big = FormationBatch(6, config=config)
    first = big.reset(seed=5)
    actions = [(np.full(6, k % 5), np.full(6, (3 * k) % 10)) for k in range(40)]
    big_outs = [big.step(*a) for a in actions]
    small = FormationBatch(1, config=config)
    small.reset(episode_seeds=first.episode_seed[[4]])
    for (a_l, a_f), ref in zip(actions, big_outs, strict=True):
        out = small.step(a_l[:1], a_f[:1])
        np.testing.assert_array_equal(out.obs[0], ref.obs[4])
        np.testing.assert_array_equal(out.position[0], ref.position[4])


def _delay_config(period, delay):
    return make_config(sim={"control_period_s": period}, world={"delay_s": delay})


def test_delay_uses_the_leader_position_of_delay_s_earlier():
    """SPEC §6: with delay 1.0 s the follower's g_F/a_F use the leader position 1.0 s ago."""
    cfg = _delay_config(0.2, 1.0)  # 4 physics steps per control step; 1.0 s = 5 control steps
    env = FormationBatch(1, task="empty", config=cfg)
    start = env.reset(seed=0)
    rng = np.random.default_rng(1)
    outs = [start] + [env.step(rng.integers(0, 5, 1), [4]) for _ in range(40)]
    lead = np.array([o.position[0, 0] for o in outs])
    foll = np.array([o.position[0, 1] for o in outs])
    recv = np.array([o.received[0, 0] for o in outs])
    np.testing.assert_allclose(recv[5:], lead[:-5], atol=1e-12)
    g = np.hypot(*(recv - foll).T)
    np.testing.assert_allclose([o.obs[0, 1, 0] for o in outs], g, atol=1e-12)
    # before t = 0 the leader cruised along its initial velocity
    np.testing.assert_allclose(recv[0], [15.0 - 1.0 * outs[0].speed[0, 0], 0.0], atol=1e-9)
    # the tracking error (Eq. 22) uses the true positions
    true_g = np.hypot(*(lead - foll).T)
    te = eq.tracking_params(cfg)
    a_true = [eq.follower_observation(*foll[k], o.heading[0, 1], *lead[k])[1]
              for k, o in enumerate(outs)]
    np.testing.assert_allclose([o.tracking_error[0, 0] for o in outs],
                               eq.tracking_error(true_g, np.array(a_true), te), atol=1e-12)


def test_fractional_delay_interpolates_in_the_physics_history():
    cfg = _delay_config(0.05, 0.125)  # one physics step per control step; 2.5 steps of delay
    env = FormationBatch(1, task="empty", config=cfg)
    outs = [env.reset(seed=0)] + [env.step([LEFT1], [4]) for _ in range(12)]
    lead = np.array([o.position[0, 0] for o in outs])
    recv = np.array([o.received[0, 0] for o in outs])
    np.testing.assert_allclose(recv[3:], 0.5 * (lead[1:-2] + lead[:-3]), atol=1e-12)


def test_no_delay_observes_the_true_leader(config):
    env = FormationBatch(4, config=config)
    env.reset(seed=0)
    for out in _random_rollout(env, 2, 30):
        np.testing.assert_array_equal(out.received[out.active, 0],
                                      out.position[out.active, 0])


def test_bad_delay_and_num_envs(config):
    with pytest.raises(ValueError, match="delay_s"):
        FormationBatch(1, config=config, delay_s=-1.0)
    with pytest.raises(ValueError, match="num_envs"):
        FormationBatch(0, config=config)
    env = FormationBatch(2, config=config)
    with pytest.raises(RuntimeError, match="reset"):
        env.step([0, 0], [0, 0])
