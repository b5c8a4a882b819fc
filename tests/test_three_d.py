"""The 3-D formation task (config three_d, SPEC §14): depth as a decision, obstacles with height,
the tasks that need depth, and the planar task untouched by it."""

import math

import numpy as np
import pytest

from auvpaper.config import ConfigError, from_dict, load_config, with_three_d
from auvpaper.config_schema import deep_merge
from auvpaper.env import equations as eq
from auvpaper.env.batch import FormationBatch, action_counts, agent_actions
from auvpaper.env.pettingzoo_env import parallel_env
from auvpaper.sim import prisms as pm
from auvpaper.sim import six_dof as six

ELEVATIONS = np.radians([-90.0, -45.0, -15.0, 15.0, 45.0, 90.0])
SOLIDS = np.array([[pm.BOX, 20.0, 3.0, 2.0, 8.0, 3.0, 20.0],
                   [pm.CYLINDER, 15.0, -6.0, 1.5, 0.0, 0.0, 4.0],
                   [pm.CYLINDER, 10.0, 0.0, 3.0, 0.0, 10.0, 14.0]])


@pytest.fixture(scope="module")
def cfg():
    return with_three_d(load_config(), True)


def overlay(cfg, changes):
    return from_dict(deep_merge(cfg.merged, changes), study=False)


def rate_index(cfg, agent, action, rate):
    """The index of (Table action ``action``, depth rate ``rate``) in the agent's 3-D table."""
    rates = list(cfg.three_d.depth_rates)
    return action * len(rates) + rates.index(rate)


def run(cfg, task, leader, follower, steps, envs=2):
    env = FormationBatch(envs, task, cfg)
    env.reset(0)
    outs = [env.step(np.full(envs, leader), np.full(envs, follower)) for _ in range(steps)]
    return env, outs


# ------------------------------------------------------------------ config


def test_three_d_is_off_by_default_and_needs_the_six_dof_model():
    assert not load_config().three_d.enabled
    with pytest.raises(ConfigError, match="three_d.enabled.*six_dof"):
        load_config(overrides={"three_d": {"enabled": True}})


@pytest.mark.parametrize("changes, message", [
    ({"three_d": {"set_point": [2.0, 30.0]}}, "three_d.set_point"),
    ({"three_d": {"tasks": {"ridge": {"like": "nowhere"}}}}, "three_d.tasks.ridge.like"),
    ({"three_d": {"tasks": {"ridge": {"prisms": [{"shape": "box", "centre": [1, 2],
                                                  "size": [1.0]}]}}}}, "prisms.0.size"),
    ({"three_d": {"tasks": {"ridge": {"prisms": [{"shape": "cylinder", "centre": [1, 2],
                                                  "size": [1.0], "depth": [9.0, 4.0]}]}}}},
     "prisms.0"),
    ({"sensors": {"ray_dropout": 0.1}}, "sensors.ray_dropout"),
])
def test_a_bad_three_d_value_is_an_error_naming_its_key(cfg, changes, message):
    with pytest.raises(ConfigError, match=message):
        overlay(cfg, changes)


def test_a_3d_task_in_a_planar_config_is_an_error_that_says_how(cfg):
    with pytest.raises(ValueError, match="3-D task.*three_d.enabled"):
        FormationBatch(1, "ridge", load_config())


STUDY_TASKS = {"training": {"task": "ridge"},
               "evaluation": {"tasks": ["ridge", "surface", "closure_3d"]},
               "claims": {"tasks": {"original": "ridge", "continuous": "surface",
                                    "dense_closure": "closure_3d"}}}


@pytest.mark.parametrize(("changes", "message"), [
    ({"training": {"task": "reef"}}, "training.task: bad value 'reef'"),
    ({**STUDY_TASKS, "claims": {"tasks": {**STUDY_TASKS["claims"]["tasks"],
                                          "continuous": "reef"}}},
     "claims.tasks.continuous: bad value 'reef' .not a key of tasks or three_d.tasks"),
    ({**STUDY_TASKS, "training": {"task": "surface"}},
     "claims.tasks.original: bad value 'ridge' .the paper's original task is the one trained"),
])
def test_the_study_tasks_are_checked_naming_their_key(cfg, changes, message):
    with pytest.raises(ConfigError, match=message):
        overlay(cfg, changes)


def test_a_planar_config_cannot_train_on_a_3d_task():
    with pytest.raises(ConfigError, match="training.task: bad value 'ridge'.*three_d.enabled"):
        load_config(overrides={"training": {"task": "ridge"}})


def test_the_training_chain_rolls_out_the_task_trained_on(cfg):
    """selection, demonstrations, BC's curve and the delay sweep play training.task: a
    rollout without a task is one of it, and differs from the original task's."""
    from auvpaper.rl.policy import build_policy
    from auvpaper.rl.rollout import rollout

    ridge = overlay(cfg, STUDY_TASKS)
    torch = pytest.importorskip("torch")
    torch.manual_seed(0)
    model = build_policy(ridge)

    def returns(**task):
        return [e.returns.tolist() for e in rollout(ridge, model, 2, 7, False, **task)]

    assert returns() == returns(task="ridge") != returns(task="original")


def test_a_route_depth_is_its_tasks_or_the_held_depth(cfg):
    assert pm.route_depth(cfg, "ridge") == cfg.three_d.tasks["ridge"].route_depth == 12.0
    assert pm.route_depth(cfg, "original") == cfg.vehicle.six_dof.depth


# ------------------------------------------------------------------ the planar task is untouched


def digest(config, task):
    env = FormationBatch(16, task, config)
    rng = np.random.default_rng(5)
    env.reset(1)
    parts = []
    for _ in range(60):
        out = env.step(*[rng.integers(0, n, 16) for n in env.num_actions])
        parts += [out.obs.copy(), out.reward.copy(), out.reason.copy()]
        env.reset_done()
    return np.concatenate([p.ravel().astype(float) for p in parts])


@pytest.mark.parametrize("model", ["planar", "six_dof"])
def test_the_three_d_section_is_inert_while_off(model):
    """Every three_d value changed, the task off: the planar and 6-DOF episodes are the same to
    the bit (the planar code path and the autopilot's depth are the ones they were)."""
    base = load_config(overrides={"vehicle": {"model": model}}, study=False)
    changed = overlay(base, {"three_d": {"depth_rates": [-1.0, 1.0], "bottom": 40.0,
                                         "follower_offset": 3.0, "elevations": [0.0]}})
    assert np.array_equal(digest(base, "dense_closure"), digest(changed, "dense_closure"))


def test_the_six_dof_autopilot_keeps_its_depth_without_three_d():
    config = load_config(overrides={"vehicle": {"model": "six_dof"}}, study=False)
    env = FormationBatch(1, "original", config)
    env.reset(0)
    for _ in range(40):
        out = env.step(np.array([2]), np.array([4]))
    assert env._veh.shape[-1] == six.STATE_SIZE
    assert out.attitude[0, :, 0] == pytest.approx([config.vehicle.six_dof.depth] * 2, abs=0.2)


# ------------------------------------------------------------------ actions and physics


def test_every_action_is_paired_with_every_depth_rate(cfg):
    planar = load_config()
    rates = cfg.three_d.depth_rates
    assert action_counts(cfg) == tuple(n * len(rates) for n in action_counts(planar))
    table = agent_actions(cfg, "leader")
    assert table[rate_index(cfg, "leader", 2, 0.3)][1:] == (0.0, -300.0, 0.3)
    assert agent_actions(planar, "leader")[2][1:] == (0.0, -300.0, 0.0)


@pytest.mark.parametrize("rate", [-0.3, 0.3])
def test_a_depth_rate_moves_the_vehicle_that_way(cfg, rate):
    leader, follower = rate_index(cfg, "leader", 2, rate), rate_index(cfg, "follower", 4, rate)
    env, outs = run(cfg, "original", leader, follower, 20)
    start = cfg.vehicle.six_dof.depth
    depth = outs[-1].attitude[0, :, 0]
    assert np.all(np.sign(depth - start) == np.sign(rate)) and np.all(abs(depth - start) > 1.0)
    # the set-point moved by the rate times the control period each step (within its limits)
    assert env._veh[0, :, six.ISETPOINT] == pytest.approx(
        start + 20 * rate * cfg.sim.control_period_s)


def test_holding_keeps_the_route_depth(cfg):
    _, outs = run(cfg, "ridge", rate_index(cfg, "leader", 2, 0.0),
                  rate_index(cfg, "follower", 4, 0.0), 15)
    assert outs[-1].attitude[0, 0, 0] == pytest.approx(cfg.three_d.tasks["ridge"].route_depth,
                                                       abs=0.1)


@pytest.mark.parametrize("start, bit", [(0.4, eq.SURFACED), (24.5, eq.GROUNDED)])
def test_the_surface_and_the_seabed_end_the_episode(cfg, start, bit):
    """A planar task's route at six_dof.depth: started above surface_min (0.5 m) or within
    bottom_min (1 m) of the seabed (25 m), every vehicle fails at its first step."""
    config = overlay(cfg, {"vehicle": {"six_dof": {"depth": start}}})
    _, outs = run(config, "original", rate_index(cfg, "leader", 2, 0.0),
                  rate_index(cfg, "follower", 4, 0.0), 1)
    assert outs[0].terminated[0] and np.all(outs[0].agent_reason[0] & bit)
    assert np.all(outs[0].reward[0] < config.rewards.failure / 2)  # the failure reward
    assert eq.depth_failure(True, 3.0, 0.0, eq.depth_params(config, 3.0)) == 0


def test_a_depth_error_beyond_the_bound_ends_the_episode(cfg):
    tight = overlay(cfg, {"three_d": {"depth_error_max": 2.0}})
    _, outs = run(tight, "original", rate_index(tight, "leader", 2, 0.3),
                  rate_index(tight, "follower", 4, 0.3), 40)
    ended = [o for o in outs if o.terminated[0]]
    assert ended and ended[0].agent_reason[0, 0] & eq.LEADER_DEPTH
    assert eq.reason_names(eq.LEADER_DEPTH | eq.GROUNDED) == ["grounded", "leader_depth"]


# ------------------------------------------------------------------ observations and rewards


def test_the_observation_is_the_planar_one_then_e_z_and_the_vertical_fan(cfg):
    env = FormationBatch(1, "ridge", cfg)
    out = env.reset(0)
    q, route = cfg.sensors.sectors, cfg.three_d.tasks["ridge"].route_depth
    assert env.obs_size == eq.observation_size(cfg) == 2 + q + 1 + len(ELEVATIONS)
    assert eq.observation_fields(cfg)[2 + q:] == ["e_z", "v1", "v2", "v3", "v4", "v5", "v6"]
    leader = out.obs[0, 0]
    assert leader[2 + q] == 0.0  # at the route's depth
    bottom, reach = cfg.three_d.bottom, cfg.sensors.range
    expected = [min((bottom - route) / math.sin(-e), reach) if e < 0 else min(route / math.sin(e),
                reach) for e in ELEVATIONS]  # nothing above or below the start but water
    assert leader[3 + q:] == pytest.approx(expected)
    low, high = eq.observation_bounds(cfg, env.obs_scale[0])
    norm = out.obs_norm[0, 0]
    assert np.all(norm >= low) and np.all(norm <= high)


def test_the_horizontal_fan_sees_the_prisms_at_its_depth_as_every_ray_would():
    rng = np.random.default_rng(0)
    scratch, out = np.empty((len(SOLIDS), 3)), np.empty(6)
    for _ in range(60):
        px, py, pz = rng.uniform(-5, 40), rng.uniform(-20, 20), rng.uniform(0, 25)
        psi = rng.uniform(-np.pi, np.pi)
        pm.horizontal_sectors(px, py, pz, psi, SOLIDS, scratch, 600, 2 * np.pi / 3, 6, 25.0, out)
        reference = pm.sectors_bruteforce(px, py, pz, psi, SOLIDS, 600, 2 * np.pi / 3, 6, 25.0)
        assert out == pytest.approx(reference, abs=1e-9)


def test_the_vertical_fan_matches_a_ray_marched_through_the_solids():
    rng = np.random.default_rng(1)
    out, checked = np.empty(len(ELEVATIONS)), 0
    while checked < 25:
        px, py, pz = rng.uniform(0, 30), rng.uniform(-12, 12), rng.uniform(0.5, 24)
        if pm.prism_clearance(px, py, pz, SOLIDS) <= 0:
            continue
        psi = rng.uniform(-np.pi, np.pi)
        least = pm.vertical_fan(px, py, pz, psi, SOLIDS, np.cos(ELEVATIONS), np.sin(ELEVATIONS),
                                25.0, 25.0, out)
        obstacles_only = []
        for e, elevation in enumerate(ELEVATIONS):
            d = (math.cos(elevation) * math.cos(psi), math.cos(elevation) * math.sin(psi),
                 -math.sin(elevation))
            assert out[e] == pytest.approx(pm.cast_bruteforce((px, py, pz), d, SOLIDS, 25.0,
                                                              bottom=25.0), abs=2e-3)
            obstacles_only.append(pm.cast_bruteforce((px, py, pz), d, SOLIDS, 25.0))
        assert least == pytest.approx(min(obstacles_only), abs=2e-3)
        checked += 1


def test_the_vertical_fans_skips_change_no_ray():
    """The prisms ``vertical_fan`` skips (beyond the range, clear of the rays' plane) are ones
    every ray misses: each ray as ``ray_prism`` casts it against every prism, headings grazing
    each prism's side by 1e-7 m included."""
    rng = np.random.default_rng(4)
    out, ce, se = np.empty(len(ELEVATIONS)), np.cos(ELEVATIONS), np.sin(ELEVATIONS)
    poses = [(rng.uniform(0, 30), rng.uniform(-12, 12), rng.uniform(0.5, 24),
              rng.uniform(-np.pi, np.pi)) for _ in range(200)]
    for shape, cx, cy, a, b, _, _ in SOLIDS:  # grazing: the side's tangent
        half = a if shape == pm.CYLINDER else b
        for side in (-1e-7, 1e-7):
            px, py = cx - 12.0, cy + half + side
            poses.append((px, py, 5.0, 0.0))
    skipped = 0
    for px, py, pz, psi in poses:
        pm.vertical_fan(px, py, pz, psi, SOLIDS, ce, se, 25.0, 25.0, out)
        for e in range(len(ELEVATIONS)):
            d = (ce[e] * math.cos(psi), ce[e] * math.sin(psi), -se[e])
            hits = [pm.ray_prism(px, py, pz, *d, SOLIDS, j) for j in range(len(SOLIDS))]
            skipped += sum(h == math.inf for h in hits)
            reference = min([25.0, *hits, pz / se[e] if se[e] > 1e-12 else math.inf,
                             (25.0 - pz) / -se[e] if se[e] < -1e-12 else math.inf])
            assert out[e] == pytest.approx(max(reference, 0.0), abs=1e-12)
    assert skipped > 0


def test_the_clearances_skips_change_nothing():
    """``prism_clearance`` skips a prism whose lower bound is above the nearest so far: the
    same as the least over each prism alone."""
    rng = np.random.default_rng(5)
    for _ in range(300):
        p = (rng.uniform(0, 30), rng.uniform(-12, 12), rng.uniform(0, 25))
        alone = [pm.prism_clearance(*p, SOLIDS[j:j + 1]) for j in range(len(SOLIDS))]
        assert pm.prism_clearance(*p, SOLIDS) == min(alone)
        assert pm.prism_clearance(*p, SOLIDS[::-1].copy()) == min(alone)


def test_the_clearance_is_the_distance_to_the_nearest_solid():
    points = np.array([[20.0, 3.0, 1.0], [24.0, 3.0, 10.0], [15.0, -6.0, 6.0], [10.0, 0.0, 12.0]])
    expected = [2.0, 2.0, 2.0, -2.0]  # above the box, beside it, below a cylinder, inside one
    assert [pm.prism_clearance(*p, SOLIDS) for p in points] == pytest.approx(expected)
    assert pm.clearance_grid(points, SOLIDS) == pytest.approx(expected)


def test_the_rewards_add_the_depth_term_to_eq_14_to_21(cfg):
    env = FormationBatch(1, "original", cfg)
    env.reset(0)
    lead, foll = rate_index(cfg, "leader", 2, 0.3), rate_index(cfg, "follower", 4, 0.0)
    for _ in range(20):
        out = env.step(np.array([lead]), np.array([foll]))
    q = cfg.sensors.sectors
    rp, bands = eq.reward_params(cfg)
    dp = eq.depth_params(cfg, cfg.vehicle.six_dof.depth)
    g, a, e_z = out.obs[0, 0, 0], out.obs[0, 0, 1], out.obs[0, 0, 2 + q]
    d = min(out.obs[0, 0, 2:2 + q].min(), 25.0)
    hand = -abs(a) / 3.14 + abs(1 - g / 30.0) + eq.obstacle_reward(d, bands) - abs(e_z) / 10.0
    assert e_z < -0.3 and out.reward[0, 0] == pytest.approx(hand)
    assert eq.depth_reward(e_z, dp) == pytest.approx(-abs(e_z) / cfg.three_d.depth_divisor)
    # the follower's e_z is to its predecessor's depth plus the offset
    depths = out.attitude[0, :, 0]
    assert out.obs[0, 1, 2 + q] == pytest.approx(depths[0] + cfg.three_d.follower_offset
                                                 - depths[1])


def test_a_delayed_depth_is_what_the_follower_sees_and_the_true_one_what_is_judged(cfg):
    """three_d.delay_depth: the predecessor's depth arrives with its position, world.delay_s
    (2 s: five control steps) late; the follower observes e_z to that depth, while its rewards
    and failures are those of the undelayed run (the true e_z), step for step."""
    lead, foll = rate_index(cfg, "leader", 2, 0.3), rate_index(cfg, "follower", 4, 0.0)
    q, late = cfg.sensors.sectors, round(2.0 / cfg.sim.control_period_s)
    runs = {}
    for delayed in (False, True):
        config = overlay(cfg, {"world": {"delay_s": 2.0}, "three_d": {"delay_depth": delayed}})
        runs[delayed] = run(config, "original", lead, foll, 20, envs=1)[1]
    leader_depth = [o.attitude[0, 0, 0] for o in runs[True]]
    for k, (now, late_run) in enumerate(zip(runs[False], runs[True], strict=True)):
        follower_depth = now.attitude[0, 1, 0]
        assert now.obs[0, 1, 2 + q] == pytest.approx(leader_depth[k] - follower_depth)
        seen = leader_depth[k - late] if k >= late else cfg.vehicle.six_dof.depth
        assert late_run.received[0, 0, 2] == pytest.approx(seen, abs=1e-9)
        assert late_run.obs[0, 1, 2 + q] == pytest.approx(seen - follower_depth, abs=1e-9)
        assert np.array_equal(late_run.reward, now.reward)
        assert np.array_equal(late_run.agent_reason, now.agent_reason)
    assert leader_depth[-1] - leader_depth[-1 - late] > 0.5  # the delay was visible


def test_the_depth_is_delayed_only_in_a_world_that_delays(cfg):
    """At neither a delay nor a packet loss nothing is delayed: delay_depth is not read, and
    the follower's e_z is the same (to its predecessor's depth now) either way."""
    assert not eq.depth_params(overlay(cfg, {"three_d": {"delay_depth": True}}), 12.0).delay_depth
    for world in ({"delay_s": 0.4}, {"packet_loss": 0.1}):
        on = overlay(cfg, {"world": world, "three_d": {"delay_depth": True}})
        assert eq.depth_params(on, 12.0).delay_depth, world
    lead, foll = rate_index(cfg, "leader", 2, 0.3), rate_index(cfg, "follower", 4, 0.0)
    off = run(cfg, "original", lead, foll, 10, envs=1)[1]
    on = run(overlay(cfg, {"three_d": {"delay_depth": True}}), "original", lead, foll, 10,
             envs=1)[1]
    for a, b in zip(off, on, strict=True):
        assert np.array_equal(a.obs, b.obs) and np.array_equal(a.reward, b.reward)


# ------------------------------------------------------------------ the tasks


def starts_of(config, task):
    return np.column_stack([eq.start_positions(config),
                            eq.start_depths(config, pm.route_depth(config, task))])


@pytest.mark.parametrize("task", ["ridge", "surface", "closure_3d", "original"])
def test_every_3d_task_is_passable(cfg, task):
    assert pm.passable(cfg, pm.task_prisms(cfg, task), starts_of(cfg, task))


def test_the_ridge_is_passed_over_and_the_closure_below_not_through(cfg):
    ridge_top = cfg.three_d.tasks["ridge"].prisms[0].depth[0]
    below = overlay(cfg, {"three_d": {"set_point": [ridge_top + 1.0, 23.0]}})
    assert not pm.passable(below, pm.task_prisms(below, "ridge"), starts_of(below, "ridge"))
    opening_top = cfg.three_d.tasks["closure_3d"].rings[0].open_depth[0]
    shallow = overlay(cfg, {"three_d": {"set_point": [2.0, opening_top - 1.0]}})
    assert not pm.passable(shallow, pm.task_prisms(shallow, "closure_3d"),
                           starts_of(shallow, "closure_3d"))


def test_a_vehicle_that_holds_its_depth_hits_the_ridge(cfg):
    _, outs = run(cfg, "ridge", rate_index(cfg, "leader", 2, 0.0),
                  rate_index(cfg, "follower", 4, 0.0), 200, envs=1)
    ended = [o for o in outs if o.terminated[0]]
    assert ended and ended[0].agent_reason[0, 0] & eq.LEADER_OBSTACLE


def test_the_closure_3d_rings_open_slots_are_closed_above_the_opening(cfg):
    prisms = pm.task_prisms(cfg, "closure_3d")
    ring = cfg.three_d.tasks["closure_3d"].rings[0]
    assert len(prisms) == ring.slots  # an open slot: one cylinder above its opening (to 25 m)
    tops = prisms[(prisms[:, 5] == 0.0) & (prisms[:, 6] == ring.open_depth[0])]
    assert len(tops) == len(ring.open_slots)


# ------------------------------------------------------------------ the views


def test_pettingzoo_exposes_the_3d_task_with_its_larger_spaces():
    from pettingzoo.test import parallel_api_test

    env = parallel_env(task="surface")
    assert env.observation_space("leader").shape == (15,)
    assert env.action_space("follower").n == 30
    _, infos = env.reset(seed=0)
    assert infos["leader"]["d"].shape == (6,)  # the paper's sectors, not e_z and the v_k
    parallel_api_test(env, num_cycles=30)


def test_a_planar_job_reads_three_d_enabled_alone(cfg):
    """The environment's reads (its rerun triggers): the 3-D task's section only while it is on,
    so a 3-D study's edit reruns no planar job."""
    from auvpaper.pipeline.reads import declared

    planar = declared("train_expert", load_config().merged)
    assert planar["three_d.enabled"] is False and "three_d" not in planar
    section = {k: v for k, v in cfg.merged["three_d"].items() if k != "delay_depth"}
    assert declared("train_expert", cfg.merged)["three_d!delay_depth"] == section  # (its delayed
    # depth only where the world delays: test_reads.py)


def test_demonstrations_hold_and_inspect_shows_the_depth_channels(cfg, tmp_path, capsys):
    import torch

    from auvpaper.cli import main
    from auvpaper.data.demos import inspect, load_demos, write_demos
    from auvpaper.rl.policy import build_policy
    from auvpaper.rl.rollout import rollout

    model = build_policy(cfg, generator=torch.Generator().manual_seed(0))
    episodes = rollout(cfg, model, 2, 0, greedy=False, task="surface", record=True)
    path = tmp_path / "demos.h5"
    write_demos(path, episodes, cfg, seed=0)
    demos = load_demos(path)
    assert demos.obs["leader"].shape[1] == eq.observation_size(cfg)
    info = inspect(path)["channels"]["follower"]
    assert info["fields"][-7:] == ["e_z", "v1", "v2", "v3", "v4", "v5", "v6"]
    assert info["mean_abs_e_z"] >= 0 and 0 < info["depth_m"][0] <= info["depth_m"][1]
    assert main(["demos", "inspect", str(path)]) == 0
    assert "mean |e_z|" in capsys.readouterr().out
    from auvpaper.plots.episodes import episode_trace  # Fig 9-13's and the 3-D figure's reader

    trace, q = episode_trace(path), cfg.sensors.sectors
    obs = episodes[0].trace["obs"][0]
    np.testing.assert_allclose(trace["leader"]["d"], obs[:, 2:2 + q].min(axis=1))  # not e_z
    np.testing.assert_allclose(trace["leader"]["depth"], episodes[0].trace["attitude"][0, :, 0])


def test_an_obstacle_only_the_vertical_fan_sees_counts_as_detected(cfg, tmp_path):
    """Balanced sampling's obstacle_detected counts the obstacle term's d (the sectors and the
    vertical fan's obstacle hits): a shelf below the route, which the horizontal fan at the
    route's depth never sees, is detected from the start."""
    import torch

    from auvpaper.data.demos import load_demos, write_demos
    from auvpaper.rl.policy import build_policy
    from auvpaper.rl.rollout import rollout

    shelf = overlay(cfg, {"three_d": {"tasks": {"shelf": {"route_depth": 4.0, "prisms": [
        {"shape": "box", "centre": [30.0, 0.0], "size": [10.0, 40.0], "depth": [9.0, 25.0]}]}}}})
    model = build_policy(shelf, generator=torch.Generator().manual_seed(0))
    episodes = rollout(shelf, model, 1, 0, greedy=False, task="shelf", record=True)
    trace, q = episodes[0].trace, shelf.sensors.sectors
    assert (trace["obs"][0, 0, 2:2 + q] == shelf.sensors.range).all()  # no sector sees it
    assert trace["sensed"][0, 0] < shelf.sensors.range  # the vertical fan does
    path = tmp_path / "shelf.h5"
    write_demos(path, episodes, shelf, seed=0)
    assert load_demos(path).obstacle_detected["leader"][0]


def test_a_scripted_pair_that_climbs_over_the_ridge_reaches_the_goal(cfg):
    """The ridge is solvable with the 3-D action table: a leader that steers back to the
    route by a_L and climbs to 3.5 m from the start (back to its route depth after the
    ridge), and a follower that steers by a_F, speeds up beyond 15 m and follows e_z, reach
    the goal in every episode; holding the route depth instead hits the ridge (above)."""
    n, rates, q = 4, len(cfg.three_d.depth_rates), cfg.sensors.sectors
    env = FormationBatch(n, "ridge", cfg)
    out = env.reset(0)
    result = np.zeros(n, dtype=int)  # 1 goal, -1 failed
    for _ in range(cfg.world.time_limit_steps):
        o, x, depth = out.obs, out.position[:, 0, 0], out.attitude[:, 0, 0]
        turn = np.where(o[:, 0, 1] > 0.15, 0, np.where(o[:, 0, 1] < -0.15, 3, 2))
        want = np.where(x < 88.0, 3.5, cfg.three_d.tasks["ridge"].route_depth)
        rate = np.where(depth > want + 0.3, 0, np.where(depth < want - 0.3, 2, 1))
        follow = (np.where(o[:, 1, 1] > 0.1, 0, np.where(o[:, 1, 1] < -0.1, 6, 4))
                  + (o[:, 1, 0] > 15.0))
        e_z = o[:, 1, 2 + q]
        follow_rate = np.where(e_z < -0.3, 0, np.where(e_z > 0.3, 2, 1))
        out = env.step(turn * rates + rate, follow * rates + follow_rate)
        ended = (out.terminated | out.truncated) & (result == 0)
        result[ended] = np.where(out.success[ended], 1, -1)
        if (result != 0).all():
            break
    assert (result == 1).all(), result


# ------------------------------------------------------------------ obstacles rising in training


def test_an_obstacle_rises_from_its_base_and_a_full_height_one_stands():
    """prisms.risen: a ridge on the seabed grows up from it, a surface obstacle down from the
    surface, a cylinder surface to seabed and a floating one stay; 1 is the task as it stands."""
    solids = np.array([[pm.BOX, 80.0, 0.0, 1.0, 20.0, 7.0, 25.0],
                       [pm.CYLINDER, 80.0, 0.0, 3.0, 0.0, 0.0, 9.0],
                       [pm.CYLINDER, 40.0, 0.0, 2.0, 0.0, 0.0, 25.0],
                       [pm.CYLINDER, 10.0, 0.0, 3.0, 0.0, 10.0, 14.0]])
    np.testing.assert_array_equal(pm.risen(solids, 1.0, 25.0), solids)
    half = pm.risen(solids, 0.5, 25.0)
    assert half[0, 5] == 16.0 and half[0, 6] == 25.0  # the ridge's top halfway up
    assert half[1, 5] == 0.0 and half[1, 6] == 4.5  # the keel halfway down
    np.testing.assert_array_equal(half[2:], solids[2:])
    flat = pm.risen(solids, 0.0, 25.0)
    assert flat[0, 5] == flat[0, 6] == 25.0 and flat[1, 6] == 0.0
    np.testing.assert_array_equal(solids[0], [pm.BOX, 80.0, 0.0, 1.0, 20.0, 7.0, 25.0])


def test_a_risen_ridge_is_what_the_vehicles_meet(cfg):
    """FormationBatch.raise_obstacles: the leader that holds its depth hits the ridge as it
    stands, and not the flat one (it never ends on an obstacle there)."""
    leader, follower = rate_index(cfg, "leader", 2, 0.0), rate_index(cfg, "follower", 4, 0.0)

    def obstacle_ends(height):
        env = FormationBatch(1, "ridge", cfg)
        env.raise_obstacles(height)
        env.reset(0)
        outs = [env.step(np.full(1, leader), np.full(1, follower)) for _ in range(200)]
        return [bool(o.agent_reason[0, 0] & eq.LEADER_OBSTACLE) for o in outs if o.terminated[0]]

    assert obstacle_ends(1.0)[:1] == [True]
    assert not any(obstacle_ends(0.0))
    env = FormationBatch(1, "ridge", cfg)
    env.raise_obstacles(0.3)
    env.raise_obstacles(1.0)
    np.testing.assert_array_equal(env.prisms, pm.task_prisms(cfg, "ridge"))


def test_training_with_rising_obstacles_is_the_same_alone_and_in_a_group(cfg, tmp_path,
                                                                         monkeypatch):
    """three_d.obstacle_rise: before each rollout the obstacles stand at the runs' own env
    steps over fraction x budget x episode_steps (0, 0.08, 0.16, ... here), the same alone as
    beside another run, so the split into jobs does not change a run."""
    from auvpaper.rl.train import RunSpec, train_group

    heights = []
    raise_obstacles = FormationBatch.raise_obstacles

    def recorded(env, height):
        heights.append(height)
        raise_obstacles(env, height)
        np.testing.assert_array_equal(env.prisms, pm.risen(env._standing, height, 25.0))

    monkeypatch.setattr(FormationBatch, "raise_obstacles", recorded)
    small = deep_merge(STUDY_TASKS, {"training": {"num_envs": 4, "rollout_steps": 16}})
    rising = overlay(cfg, deep_merge(small, {"three_d": {"obstacle_rise": {
        "fraction": 0.5, "episode_steps": 100}}}))
    specs = [RunSpec(run="ippo", seed=s, ppo=rising.ppo["paper"], episodes=16,
                     checkpoint_every=8) for s in (1, 2)]
    group = train_group(rising, specs, [tmp_path / "g1", tmp_path / "g2"])
    in_group, heights[:] = list(heights), []
    alone = train_group(rising, specs[1:], [tmp_path / "a2"])[0]
    assert alone.drop(columns="wall_s").equals(group[1].drop(columns="wall_s"))
    assert heights == in_group[:len(heights)] and heights[0] == 0.0
    want = np.minimum(np.arange(len(heights)) * 64 / 800, 1.0)  # 4 envs x 16 steps a rollout
    np.testing.assert_allclose(heights, want)
    train_group(overlay(cfg, small), specs[1:], [tmp_path / "p2"])
    assert len(heights) == len(in_group[:len(heights)])  # off: raise_obstacles is never called
