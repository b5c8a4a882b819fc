"""The PettingZoo ParallelEnv view: conformance and the documented infos."""

import numpy as np
import pytest
from pettingzoo.test import parallel_api_test, parallel_seed_test

from auvpaper.config import load_config
from auvpaper.env import FormationBatch, parallel_env
from auvpaper.env import equations as eq


@pytest.mark.parametrize("task", ["original", "dense_closure"])
def test_parallel_api(task):
    parallel_api_test(parallel_env(task=task), num_cycles=1000)


def test_parallel_api_for_wrappers():
    """The options wrappers use (a frame renderer, minimal infos) keep the API."""
    parallel_api_test(parallel_env(render_mode="rgb_array", minimal_infos=True), num_cycles=200)


def test_parallel_seed():
    parallel_seed_test(lambda: parallel_env(task="original", delay_s=0.6), num_cycles=500)


def test_spaces_infos_and_obstacles():
    env = parallel_env(task="original")
    assert env.possible_agents == ["leader", "follower"]
    assert env.action_space("leader").n == 5 and env.action_space("follower").n == 10
    assert env.observation_space("leader") is env.observation_space("leader")
    np.testing.assert_allclose(env.obstacles[:, 2], 1.5)
    assert env.obstacles.shape == (4, 3)
    obs, infos = env.reset(seed=3)
    assert obs["follower"].shape == (8,) and obs["follower"].dtype == np.float32
    for key in ("position", "heading", "g", "a", "d", "success"):
        assert key in infos["leader"] and key in infos["follower"]
    assert infos["follower"]["g"] == pytest.approx(14.0)
    assert infos["follower"]["d"].shape == (6,)
    np.testing.assert_allclose(infos["leader"]["position"], [15.0, 0.0])


def test_view_matches_the_batched_core():
    """One row of FormationBatch and the PettingZoo view give the same episode."""
    env = parallel_env()
    core = FormationBatch(1)
    env.reset(seed=9)
    core.reset(seed=9)
    rng = np.random.default_rng(0)
    while env.agents:
        a = {"leader": int(rng.integers(5)), "follower": int(rng.integers(10))}
        obs, rewards, term, trunc, infos = env.step(a)
        out = core.step([a["leader"]], [a["follower"]])
        np.testing.assert_array_equal(obs["leader"], out.obs_norm[0, 0].astype(np.float32))
        assert rewards["follower"] == out.reward[0, 1]
        assert term["leader"] == out.terminated[0] and trunc["leader"] == out.truncated[0]


def test_errors():
    env = parallel_env()
    env.reset(seed=0)
    with pytest.raises(ValueError, match="missing \\['follower'\\]"):
        env.step({"leader": 0})
    with pytest.raises(ValueError, match="follower action 12 is out of range"):
        env.step({"leader": 0, "follower": 12})
    with pytest.raises(ValueError, match="render_mode 'human' is not supported; accepted: "
                       "None, 'rgb_array'"):
        parallel_env(render_mode="human")


@pytest.mark.parametrize("angle_scale", [np.pi, np.pi / 3])
def test_observations_stay_inside_the_declared_box(angle_scale):
    """The Box follows observation_scale: with angles / (pi/3) the angle bound is 3, not 1."""
    config = load_config(overrides={"observation_scale": {"angle": float(angle_scale)}})
    env = parallel_env(config=config)
    box = env.observation_space("follower")
    assert box.high[1] == pytest.approx(np.pi / angle_scale)
    rng = np.random.default_rng(0)
    seen = np.zeros(2)  # largest |angle| in rad of leader, follower
    for episode in range(20):
        obs, _ = env.reset(seed=episode)
        while env.agents:
            assert all(env.observation_space(a).contains(o) for a, o in obs.items())
            seen = np.maximum(seen, [abs(float(obs[a][1])) * angle_scale for a in obs])
            obs, *_ = env.step({a: int(rng.integers(env.action_space(a).n)) for a in env.agents})
    # random steering swings the leader's angle past pi/3 (outside a [-1, 1] box when scaled by
    # pi/3) and the follower's to its failure bound pi/3
    assert seen[0] > np.pi / 3 and seen[1] > 1.0


@pytest.mark.parametrize("task", ["original", "continuous", "dense_closure"])
def test_every_info_value_becomes_a_tensor(task):
    """Standard clients (TorchRL, BenchMARL) turn every info value into a tensor."""
    torch = pytest.importorskip("torch")
    env = parallel_env(task=task, delay_s=0.6)
    rng = np.random.default_rng(1)
    reasons = set()
    for episode in range(3):
        _, infos = env.reset(seed=episode)
        shapes = {a: {k: torch.as_tensor(v).shape for k, v in i.items()} for a, i in infos.items()}
        while env.agents:
            actions = {a: int(rng.integers(env.action_space(a).n)) for a in env.agents}
            *_, infos = env.step(actions)
            for agent, info in infos.items():
                for key, value in info.items():
                    t = torch.as_tensor(value)  # raises for strings, lists, ints >= 2**63
                    assert t.shape == shapes[agent][key], (agent, key)  # fixed shape
        reasons.add(infos["leader"]["reason"])
        assert infos["leader"]["reason"] != 0  # the last step says why the episode ended
        assert eq.reason_names(infos["leader"]["reason"])
    assert all(set(eq.reason_names(r)) <= set(env.reason_names.values()) for r in reasons)
    assert isinstance(env.episode_seed, int) and env.episode_seed >= 0


def test_episode_seed_attribute_replays_the_episode():
    env = parallel_env()
    env.reset(seed=5)
    env.reset()  # the next episode of the row: its seed is only an attribute
    core = FormationBatch(1)
    out = core.reset(episode_seeds=np.array([env.episode_seed], dtype=np.uint64))
    np.testing.assert_array_equal(env.state(), out.obs_norm[0].reshape(-1).astype(np.float32))


def test_action_for_an_unknown_agent_is_named():
    env = parallel_env()
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"agents that do not exist: \['follower2'\]"):
        env.step({"leader": 0, "follower": 0, "follower2": 1})


def test_config_delay_is_used_unless_delay_s_is_passed():
    config = load_config(overrides={"world": {"delay_s": 0.6}})
    assert parallel_env(config=config).delay_s == 0.6
    assert parallel_env(config=config, delay_s=0.0).delay_s == 0.0
    assert parallel_env().delay_s == 0.0
    with pytest.raises(ValueError, match="world.delay_s: bad value 11"):
        parallel_env(delay_s=11)


def test_torchrl_pettingzoo_wrapper_runs_a_few_steps():
    """TorchRL's wrapper (what BenchMARL users use) resets and steps our env (optional)."""
    pytest.importorskip("torchrl")
    from torchrl.envs.libs.pettingzoo import PettingZooWrapper

    env = PettingZooWrapper(env=parallel_env(), categorical_actions=True, seed=0)
    td = env.rollout(5)
    assert td.batch_size[0] == 5
    assert td["leader", "info", "reason"].shape == (5, 1)  # (steps, agents in the group)
    assert td["follower", "info", "position"].shape == (5, 1, 2)


def test_rgb_array_frame_shows_the_vehicles_where_they_are():
    from auvpaper.env import render

    env = parallel_env(task="original", render_mode="rgb_array")
    with pytest.raises(RuntimeError, match="call reset"):
        env.render()
    env.reset(seed=0)
    first = env.render()
    assert first.dtype == np.uint8 and first.ndim == 3 and first.shape[2] == 3
    assert first.shape[:2] == (210, 480)  # (60 + 10) m x (150 + 10) m at 3 px/m
    canvas = render.Canvas(env.config)
    for agent, colour in (("leader", render.LEADER), ("follower", render.FOLLOWER)):
        x, y = env._last.position[0, env.possible_agents.index(agent)]
        assert tuple(first[canvas.pixel(x, y)]) == colour, agent
    x, y, _ = env.obstacles[0]
    assert tuple(first[canvas.pixel(x, y)]) == render.OBSTACLE
    for _ in range(10):
        env.step({"leader": 2, "follower": 5})
    moved = env.render()
    assert moved.shape == first.shape and (moved != first).any()
    assert parallel_env().render() is None  # render_mode None draws nothing


def test_time_limit_is_exposed_for_wrappers():
    config = load_config(overrides={"world": {"time_limit_steps": 7}})
    env = parallel_env(config=config)
    assert env.max_steps == env.metadata["max_steps"] == 7
    assert type(env).metadata.get("max_steps") is None  # per instance, not per class
    env.reset(seed=0)
    steps = 0
    while env.agents:
        *_, trunc, _ = env.step({"leader": 2, "follower": 5})
        steps += 1
    assert steps == 7 and trunc["leader"]


def test_minimal_infos_keep_only_the_reason_and_the_same_episode():
    full, minimal = parallel_env(), parallel_env(minimal_infos=True)
    _, infos = minimal.reset(seed=4)
    full.reset(seed=4)
    assert infos == {"leader": {"reason": 0}, "follower": {"reason": 0}}
    rng = np.random.default_rng(2)
    while full.agents:
        a = {"leader": int(rng.integers(5)), "follower": int(rng.integers(10))}
        o_full, r_full, *_, i_full = full.step(a)
        o_min, r_min, *_, i_min = minimal.step(a)
        np.testing.assert_array_equal(o_full["follower"], o_min["follower"])
        assert r_full == r_min
        assert i_min["leader"] == {"reason": i_full["leader"]["reason"]}
    assert not minimal.agents and i_min["leader"]["reason"] != 0


# ------------------------------------------------------------------------- a column of followers
COLUMN = ["leader", "follower_1", "follower_2", "follower_3"]


def test_column_parallel_api_and_seed():
    parallel_api_test(parallel_env(task="dense_closure", followers=3), num_cycles=500)
    parallel_seed_test(lambda: parallel_env(followers=3, delay_s=0.6), num_cycles=300)


@pytest.mark.parametrize("followers", [1, 3])
def test_aec_api(followers):
    from pettingzoo.test import api_test

    from auvpaper.env import aec_env

    api_test(aec_env(followers=followers), num_cycles=300)


def test_followers_come_from_the_argument_or_the_config():
    env = parallel_env(followers=3)
    assert env.possible_agents == COLUMN and env.config.agents == tuple(COLUMN)
    assert [env.action_space(a).n for a in COLUMN] == [5, 10, 10, 10]
    config = load_config(overrides={"formation": {"followers": 2}})
    assert parallel_env(config=config).possible_agents == COLUMN[:3]
    assert parallel_env(config=config, followers=1).possible_agents == ["leader", "follower"]
    with pytest.raises(ValueError, match="followers argument: config key formation.followers: "
                       "bad value 0"):
        parallel_env(followers=0)


def test_column_view_matches_the_batched_core_agent_by_agent():
    """Each follower's observation, reward, own reason bits and tracking error are row 0 of
    FormationBatch's arrays at its index; the leader's tracking error is the column's mean."""
    env = parallel_env(task="dense_closure", followers=3, delay_s=0.6)
    core = FormationBatch(1, task="dense_closure", config=env.config, delay_s=0.6)
    _, infos = env.reset(seed=9)
    out = core.reset(seed=9)
    rng = np.random.default_rng(0)
    while True:
        for k, agent in enumerate(COLUMN):
            assert infos[agent]["agent_reason"] == out.agent_reason[0, k]
            assert infos[agent]["clearance"] == out.clearance[0, k]
            np.testing.assert_array_equal(infos[agent]["position"], out.position[0, k])
        for i in (1, 2, 3):
            assert infos[COLUMN[i]]["tracking_error"] == out.tracking_error[0, i - 1]
        assert infos["leader"]["tracking_error"] == pytest.approx(out.tracking_error[0].mean())
        if not env.agents:
            break
        a = {agent: int(rng.integers(env.action_space(agent).n)) for agent in COLUMN}
        obs, rewards, *_, infos = env.step(a)
        out = core.step(*([a[agent]] for agent in COLUMN))
        for k, agent in enumerate(COLUMN):
            np.testing.assert_array_equal(obs[agent], out.obs_norm[0, k].astype(np.float32))
            assert rewards[agent] == out.reward[0, k]
    own = 0
    for info in infos.values():
        own |= info["agent_reason"]
    assert own != 0 and own == infos["leader"]["reason"] & eq.FAILURES


def test_column_frame_draws_each_follower_in_its_shade():
    from auvpaper.env import render

    env = parallel_env(render_mode="rgb_array", followers=3)
    env.reset(seed=0)
    image = env.render()
    canvas = render.Canvas(env.config)
    assert image.shape[1] == canvas.width > 480  # the area's back edge moved back for the column
    colours = [render.LEADER, *render.follower_colours(3)]
    assert colours[1] == render.FOLLOWER and len(set(colours)) == 4
    for k, colour in enumerate(colours):
        x, y = env._last.position[0, k]
        assert tuple(image[canvas.pixel(x, y)]) == colour, COLUMN[k]


def test_torchrl_pettingzoo_wrapper_passes_check_env_specs_with_three_followers():
    pytest.importorskip("torchrl")
    from torchrl.envs.libs.pettingzoo import PettingZooWrapper
    from torchrl.envs.utils import check_env_specs

    env = PettingZooWrapper(env=parallel_env(followers=3), categorical_actions=True, seed=0)
    # TorchRL groups agents by the name before "_": the followers form one group
    assert env.group_map == {"leader": ["leader"], "follower": COLUMN[1:]}
    check_env_specs(env, seed=0)
    td = env.rollout(5)
    assert td["follower", "info", "tracking_error"].shape == (5, 3)
    assert td["follower", "observation"].shape == (5, 3, 8)
