"""The batched TorchRL environment (auvpaper.marl.torchrl_env): specs, seeds, resets, and the same
episodes as FormationBatch stepped directly. Skipped without the optional torchrl."""

import numpy as np
import pytest

torch = pytest.importorskip("torch")
pytest.importorskip("torchrl", reason="optional: pip install -e '.[benchmarl]'")

from tensordict import TensorDict  # noqa: E402
from torchrl.envs import EnvBase  # noqa: E402
from torchrl.envs.utils import check_env_specs  # noqa: E402

from auvpaper.config import load_config  # noqa: E402
from auvpaper.env import AGENTS, FormationBatch  # noqa: E402
from auvpaper.env import equations as eq  # noqa: E402
from auvpaper.marl import torchrl_env  # noqa: E402
from auvpaper.marl.torchrl_env import INFO_KEYS, FormationTorchEnv  # noqa: E402
from auvpaper.sim.current import episode_seed  # noqa: E402

TASKS = sorted(load_config().tasks)


@pytest.mark.parametrize("num_envs", [1, 64])
@pytest.mark.parametrize("task", TASKS)
def test_check_env_specs(task, num_envs):
    check_env_specs(FormationTorchEnv(num_envs, task=task), seed=0)


def test_check_env_specs_with_infos_and_partial_resets():
    env = FormationTorchEnv(64, task="dense_closure", infos=True)
    check_env_specs(env, seed=1, break_when_any_done="both")


def test_groups_and_specs_come_from_the_environment_and_config():
    config = load_config(overrides={"observation_scale": {"angle": float(np.pi / 3)},
                                    "world": {"time_limit_steps": 30}})
    env = FormationTorchEnv(4, config=config)
    assert env.agents == list(AGENTS) and env.group_map == {a: [a] for a in AGENTS}
    assert env.max_steps == 30
    for k, agent in enumerate(AGENTS):
        assert env.full_action_spec[agent, "action"].n == len(getattr(config.actions, agent))
        low, high = eq.observation_bounds(config, eq.observation_scale(config)[k])
        spec = env.full_observation_spec[agent, "observation"]
        assert spec.shape == (4, 1, len(low))
        np.testing.assert_array_equal(spec.space.high[0, 0].numpy(), high)
        np.testing.assert_array_equal(spec.space.low[0, 0].numpy(), low)
    assert float(high[1]) == pytest.approx(3.0)  # angle / (pi / 3)
    assert set(env.full_done_spec.keys()) == {"done", "terminated", "truncated"}


def _scripted_rollout(env, actions):
    """env.rollout with the (T, N) action indices of each agent, resetting finished envs."""
    step = {"t": 0}

    def policy(td):
        for agent in AGENTS:
            td.set((agent, "action"), torch.as_tensor(actions[agent][step["t"]]).unsqueeze(-1))
        step["t"] += 1
        return td

    return env.rollout(len(actions["leader"]), policy=policy, break_when_any_done=False)


@pytest.mark.parametrize("task,time_limit", [("dense_closure", 450), ("original", 25)])
def test_rollout_equals_the_batch_stepped_directly(task, time_limit):
    """Same seeds and actions: same observations, rewards, terminations and truncations, through
    TorchRL's resets of finished envs (in place, each env its next episode seed)."""
    config = load_config(overrides={"world": {"time_limit_steps": time_limit}})
    n, steps, seed = 8, 90, 7
    rng = np.random.default_rng(0)
    actions = {a: rng.integers(0, k, size=(steps, n)) for a, k in
               zip(AGENTS, (len(config.actions.leader), len(config.actions.follower)), strict=True)}
    env = FormationTorchEnv(n, task=task, config=config, infos=True)
    env.set_seed(seed)
    td = _scripted_rollout(env, actions)

    core = FormationBatch(n, task=task, config=config)
    out = core.reset(seed=seed)
    for k, agent in enumerate(AGENTS):
        np.testing.assert_array_equal(td[agent, "observation"][:, 0, 0].numpy(),
                                      out.obs_norm[:, k].astype(np.float32))
    terminated = truncated = 0
    for t in range(steps):
        out = core.step(actions["leader"][t], actions["follower"][t])
        nxt = td["next"][:, t]
        for k, agent in enumerate(AGENTS):
            np.testing.assert_array_equal(nxt[agent, "observation"][:, 0].numpy(),
                                          out.obs_norm[:, k].astype(np.float32))
            np.testing.assert_array_equal(nxt[agent, "reward"][:, 0, 0].numpy(),
                                          out.reward[:, k].astype(np.float32))
            np.testing.assert_array_equal(nxt[agent, "info", "reason"][:, 0, 0].numpy(),
                                          out.reason.astype(np.float32))
        np.testing.assert_array_equal(nxt["terminated"][:, 0].numpy(), out.terminated)
        np.testing.assert_array_equal(nxt["truncated"][:, 0].numpy(), out.truncated)
        np.testing.assert_array_equal(nxt["done"][:, 0].numpy(), out.done)
        terminated += int(out.terminated.sum())
        truncated += int(out.truncated.sum())
        if out.done.any():
            out = core.reset_done()
            if t + 1 < steps:  # the next step starts from the restarted envs' first observation
                for k, agent in enumerate(AGENTS):
                    np.testing.assert_array_equal(
                        td[agent, "observation"][:, t + 1, 0].numpy(),
                        out.obs_norm[:, k].astype(np.float32))
    assert terminated > 0  # the test saw failures and restarts
    assert (truncated > 0) == (time_limit < steps)


def test_every_env_has_its_own_episode_seed_and_restarts_in_place():
    n, seed = 6, 11
    env = FormationTorchEnv(n)
    env.set_seed(seed)
    first = env.reset()
    assert list(env.batch.reset_done(rows=np.zeros(n, bool)).episode_seed) == [
        episode_seed(seed, i, 0) for i in range(n)]
    for _ in range(5):
        first = env.rand_action(first)
        first = env.step(first)["next"]
    before = first["follower", "observation"].clone()
    mask = torch.zeros(n, 1, dtype=torch.bool)
    mask[[1, 4]] = True
    first.set("_reset", mask)
    after = env.reset(first)
    seeds = env.batch.reset_done(rows=np.zeros(n, bool)).episode_seed
    assert [int(s) for s in seeds] == [episode_seed(seed, i, int(i in (1, 4))) for i in range(n)]
    keep = ~mask[:, 0]
    torch.testing.assert_close(after["follower", "observation"][keep], before[keep])
    replay = FormationBatch(n).reset(episode_seeds=seeds)
    np.testing.assert_array_equal(after["follower", "observation"][~keep, 0].numpy(),
                                  replay.obs_norm[~keep.numpy(), 1].astype(np.float32))
    assert not after["done"].any()


class _GenericReset(FormationTorchEnv):
    """The environment with TorchRL's own ``step_and_maybe_reset`` (``step``, ``step_mdp``,
    ``maybe_reset``), ``maybe_reset`` (its generic ``where`` merge) and step processing
    (``_step_proc_data``: rewards reshaped, missing done keys completed)."""

    step_and_maybe_reset = EnvBase.step_and_maybe_reset
    maybe_reset = EnvBase.maybe_reset
    _step_proc_data = EnvBase._step_proc_data


@pytest.mark.parametrize("group_map", [
    None, {"leader": ["leader"], "followers": ["follower_2", "follower_1"]}])
def test_the_fast_reset_path_equals_torchrls_own(group_map):
    """Same seeds and actions: our ``step_and_maybe_reset`` (its direct path, ``maybe_reset``,
    ``_step_proc_data``) and EnvBase's give the same data, step for step, infos and a policy's
    extra entries (zeroed where an env restarts: a root tensor, a group's, a nested
    TensorDict) included; some steps restart a few envs, some none; a step's data is never
    written afterwards (a rollout keeps it)."""
    config = load_config(overrides={"world": {"time_limit_steps": 40}})
    n, steps = 16, 70
    envs = [cls(n, task="dense_closure", config=config, infos=True, group_map=group_map,
                followers=2 if group_map else None) for cls in (FormationTorchEnv, _GenericReset)]
    direct = []  # the steps that took the direct path
    roots = envs[0]._next_root
    envs[0].__dict__["_next_root"] = lambda *args: direct.append(1) or roots(*args)
    restarts, kept = [], None
    for (data, fast), (ref_data, ref) in _side_by_side(envs, steps):
        assert (data == ref_data).all() and (fast == ref).all()
        assert set(fast.keys(True, True)) == set(ref.keys(True, True))
        if kept is not None:
            assert (kept[0] == kept[1]).all()
        kept = (data, data.clone())
        restarts.append(int(data["next", "done"].sum()))
    assert any(0 < r < n for r in restarts) and 0 in restarts
    assert len(direct) == sum(r < n for r in restarts)  # every step but a full restart


class _OurResetOnly(FormationTorchEnv):
    """TorchRL's ``step_and_maybe_reset`` over this environment's ``maybe_reset``."""

    step_and_maybe_reset = EnvBase.step_and_maybe_reset


def test_our_maybe_reset_under_torchrls_step_equals_torchrls_own():
    """The path a caller of ``step``/``step_mdp``/``maybe_reset`` takes: the same data as
    TorchRL's own, step for step, a policy's extra entries (``_side_by_side``) included."""
    config = load_config(overrides={"world": {"time_limit_steps": 40}})
    n = 16
    envs = [cls(n, task="dense_closure", config=config, infos=True)
            for cls in (_OurResetOnly, _GenericReset)]
    restarts = []
    for (data, ours), (ref_data, ref) in _side_by_side(envs, 70):
        assert (data == ref_data).all() and (ours == ref).all()
        assert set(ours.keys(True, True)) == set(ref.keys(True, True))
        restarts.append(int(data["next", "done"].sum()))
    assert any(0 < r < n for r in restarts)


def _side_by_side(envs, steps: int):
    """``steps`` collector steps of each env (seed 5) from its own root, with the same random
    actions and a policy's extra entries (a root tensor, a group's, a nested TensorDict);
    yields each step's ``step_and_maybe_reset`` outputs, env by env."""
    n = envs[0].batch.num_envs
    rng = np.random.default_rng(3)
    tds = []
    for env in envs:
        env.set_seed(5)
        tds.append(env.reset())
    for _ in range(steps):
        actions = {g: torch.from_numpy(rng.integers(0, spec["action"].n, (n, *spec.shape[1:])))
                   for g, spec in envs[0].full_action_spec.items()}
        hidden = torch.from_numpy(rng.normal(size=(n, 3)).astype(np.float32))
        outs = []
        for env, td in zip(envs, tds, strict=True):
            for g, a in actions.items():
                td.set((g, "action"), a)
            td.set("hidden", hidden.clone())
            for g in actions:
                td.set((g, "logits"), hidden[:, None, :2].expand(n, td[g].shape[1], 2).clone())
            td.set(("collector", "traj_ids"), torch.arange(n) + 1)
            outs.append(env.step_and_maybe_reset(td))
        yield outs
        tds = [root for _, root in outs]


def test_a_step_that_finishes_every_env_restarts_them_as_torchrl_does():
    """Every env reaching the time limit together: TorchRL's path (a full reset keeps the
    caller's entries), on both environments alike."""
    config = load_config(overrides={"world": {"time_limit_steps": 3}})
    envs = [cls(4, config=config) for cls in (FormationTorchEnv, _GenericReset)]
    tds = []
    for env in envs:
        env.set_seed(1)
        tds.append(env.reset())
    for _ in range(3):
        outs = []
        for env, td in zip(envs, tds, strict=True):
            td.set("hidden", torch.ones(4, 2))
            outs.append(env.step_and_maybe_reset(_zero(td)))
        (data, fast), (ref_data, ref) = outs
        assert (data == ref_data).all() and (fast == ref).all()
        tds = [fast, ref]
    assert data["next", "truncated"].all() and (fast["hidden"] == 1).all()


def _zero(td: TensorDict) -> TensorDict:
    """``td`` with action 0 for every agent."""
    for group in ("leader", "follower"):
        td.set((group, "action"), torch.zeros(td.shape[0], 1, dtype=torch.int64))
    return td


def test_data_built_without_validation_equals_validated_tensordicts(monkeypatch):
    """``_tensordict`` skips the constructor's checks where tensordict offers that; a step's
    and a restart's data equal what the public, validated constructor builds, batch sizes of
    every level included."""
    assert torchrl_env._NEW_UNSAFE is not None  # the pinned tensordict has it
    runs = []
    for unsafe in (torchrl_env._NEW_UNSAFE, None):
        monkeypatch.setattr(torchrl_env, "_NEW_UNSAFE", unsafe)
        env = FormationTorchEnv(5, task="dense_closure", infos=True)
        env.set_seed(4)
        td, steps = env.reset(), []
        for t in range(30):
            for group, spec in env.full_action_spec.items():
                td.set((group, "action"), torch.full(spec.shape, t % spec["action"].n))
            data, td = env.step_and_maybe_reset(td)
            steps.append((data, td))
        runs.append(steps)
    for (data, td), (ref_data, ref) in zip(*runs, strict=True):
        assert (data == ref_data).all() and (td == ref).all()
        for a, b in ((data, ref_data), (td, ref)):
            assert {k: v.batch_size for k, v in a.items(True) if isinstance(v, TensorDict)} == {
                k: v.batch_size for k, v in b.items(True) if isinstance(v, TensorDict)}


def test_infos_are_numeric_and_only_there_when_asked():
    assert "info" not in FormationTorchEnv(2).full_observation_spec["leader"].keys()
    env = FormationTorchEnv(2, infos=True)
    env.set_seed(0)
    td = env.rollout(60, break_when_any_done=False)
    info = td["next", "follower", "info"]
    assert set(info.keys()) == set(INFO_KEYS)
    assert all(v.dtype == torch.float32 and v.shape == (2, 60, 1, 1) for v in info.values())
    done = td["next", "done"][..., 0]
    reasons = info["reason"][..., 0, 0]
    assert (reasons[done] != 0).all() and (reasons[~done] == 0).all()
    assert set(info["success"].unique().tolist()) <= {0.0, 1.0}


def test_bad_seeds_and_a_partial_reset_after_set_seed_are_refused():
    env = FormationTorchEnv(2)
    with pytest.raises(ValueError, match="seed must be a non-negative integer, got -1"):
        env.set_seed(-1)
    env.set_seed(3)
    td = TensorDict({"_reset": torch.tensor([[True], [False]])}, batch_size=[2])
    with pytest.raises(ValueError, match="set_seed\\(\\) restarts every env"):
        env.reset(td)
    td = env.rand_action(env.reset())
    td.set("_step", torch.tensor([True, False]))
    with pytest.raises(ValueError, match="partial '_step' mask is not supported"):
        env.step(td)


def test_render_draws_the_chosen_env():
    from auvpaper.env import render

    env = FormationTorchEnv(3)
    with pytest.raises(RuntimeError, match="call reset"):
        env.render()
    env.set_seed(0)
    td = env.reset()
    for _ in range(8):
        td = env.step(env.rand_action(td))["next"]
    frames = [env.render(env_index=i).numpy() for i in range(3)]
    assert frames[0].shape == (210, 480, 3) and frames[0].dtype == np.uint8
    canvas = render.Canvas(env.config)
    x, y = env.batch.reset_done(rows=np.zeros(3, bool)).position[2, 0]  # reports, restarts none
    assert tuple(frames[2][canvas.pixel(x, y)]) == render.LEADER
    assert not np.array_equal(frames[0], frames[2])  # different random actions, different poses
    with pytest.raises(ValueError, match="accepted: 'rgb_array'"):
        env.render(mode="human")


def test_a_group_map_renames_and_regroups_agents():
    env = FormationTorchEnv(3, group_map={"second": ["follower"], "first": ["leader"]})
    plain = FormationTorchEnv(3)
    for e in (env, plain):
        e.set_seed(2)
    td, ref = env.reset(), plain.reset()
    torch.testing.assert_close(td["second", "observation"], ref["follower", "observation"])
    td.set(("first", "action"), torch.full((3, 1), 4))
    td.set(("second", "action"), torch.full((3, 1), 9))
    ref.set(("leader", "action"), torch.full((3, 1), 4))
    ref.set(("follower", "action"), torch.full((3, 1), 9))
    torch.testing.assert_close(env.step(td)["next", "first", "reward"],
                               plain.step(ref)["next", "leader", "reward"])
    with pytest.raises(ValueError, match="exactly once"):
        FormationTorchEnv(2, group_map={"all": ["leader"]})
    with pytest.raises(ValueError, match=r"mixes agents with different action tables .*\[5, 10\]"):
        FormationTorchEnv(2, group_map={"auvs": ["leader", "follower"]})


# ------------------------------------------------------------------------- a column of followers
COLUMN = ["leader", "follower_1", "follower_2", "follower_3"]


@pytest.mark.parametrize("num_envs", [1, 16])
def test_check_env_specs_with_three_followers(num_envs):
    env = FormationTorchEnv(num_envs, task="dense_closure", followers=3, infos=True)
    assert env.agents == COLUMN and env.group_map == {a: [a] for a in COLUMN}
    check_env_specs(env, seed=0, break_when_any_done="both")


def test_column_rollout_reports_each_follower_as_the_batch_does():
    """One shared group for the followers: its entries are the batch's agents 1..3 in order,
    each follower's info its own tracking error and reason bits."""
    config = load_config(overrides={"formation": {"followers": 3}})
    groups = {"leader": ["leader"], "followers": COLUMN[1:]}
    env = FormationTorchEnv(4, config=config, infos=True, group_map=groups)
    check_env_specs(env, seed=3)
    env.set_seed(3)
    td = env.reset()
    core = FormationBatch(4, config=config)
    out = core.reset(seed=3)
    rng = np.random.default_rng(0)
    for _ in range(30):
        lead, follow = rng.integers(0, 5, 4), rng.integers(0, 10, (4, 3))
        td.set(("leader", "action"), torch.from_numpy(lead[:, None]))
        td.set(("followers", "action"), torch.from_numpy(follow))
        nxt = env.step(td)["next"]
        out = core.step(lead, *follow.T)
        np.testing.assert_array_equal(nxt["followers", "observation"].numpy(),
                                      out.obs_norm[:, 1:].astype(np.float32))
        info = nxt["followers", "info"]
        np.testing.assert_array_equal(info["tracking_error"][..., 0].numpy(),
                                      out.tracking_error.astype(np.float32))
        np.testing.assert_array_equal(info["agent_reason"][..., 0].numpy(),
                                      out.agent_reason[:, 1:].astype(np.float32))
        if out.done.any():
            break
        td = nxt


def test_followers_argument_is_checked():
    with pytest.raises(ValueError, match="followers argument: config key formation.followers"):
        FormationTorchEnv(2, followers=17)


@pytest.mark.parametrize("task", ["ridge", "closure_3d"])
def test_the_3d_tasks_pass_the_spec_check_with_their_larger_spaces(task):
    """A 3-D task (SPEC §14) turns three_d on: 15 observation entries, and each Table action
    paired with each depth rate (15 leader, 30 follower actions)."""
    env = FormationTorchEnv(8, task=task, infos=True)
    check_env_specs(env, seed=0)
    rates = len(env.config.three_d.depth_rates)
    assert env.full_observation_spec["leader", "observation"].shape == (8, 1, 15)
    assert env.full_action_spec["leader", "action"].n == 5 * rates
    assert env.full_action_spec["follower", "action"].n == 10 * rates
    env.set_seed(3)
    rollout = env.rollout(40)  # random actions of the larger tables
    assert torch.isfinite(rollout["next", "follower", "observation"]).all()
