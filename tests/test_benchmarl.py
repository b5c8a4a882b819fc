"""The BenchMARL tasks (auvpaper.marl.benchmarl_task): wiring, seeds, and short IPPO / MAPPO runs
that log returns per group. Skipped without the optional benchmarl extra."""

import numpy as np
import pytest

pytest.importorskip("benchmarl", reason="optional: pip install -e '.[benchmarl]'")
import torch  # noqa: E402
from benchmarl.algorithms import IppoConfig, MappoConfig  # noqa: E402
from benchmarl.experiment import Experiment, ExperimentConfig  # noqa: E402
from benchmarl.models.mlp import MlpConfig  # noqa: E402

from auvpaper.config import load_config  # noqa: E402
from auvpaper.env import AGENTS, FormationBatch  # noqa: E402
from auvpaper.marl.benchmarl_task import FormationTask, FormationTaskClass  # noqa: E402


def test_one_member_per_config_task():
    config = load_config()  # the planar tasks and the 3-D ones (SPEC §14)
    assert {t.name.lower() for t in FormationTask} == set(config.tasks) | set(config.three_d.tasks)
    task = FormationTask.DENSE_CLOSURE.get_task()
    assert isinstance(task, FormationTaskClass) and task.config["infos"] is True


def test_env_seeds_max_steps_and_groups_come_from_benchmarl_and_the_config(tmp_path):
    override = tmp_path / "short.yaml"
    override.write_text("world: {time_limit_steps: 40}\n")
    task = FormationTask.ORIGINAL.get_task(config={"config": str(override), "infos": False})
    env = task.get_env_fun(num_envs=4, continuous_actions=False, seed=5, device="cpu")()
    assert task.max_steps(env) == 40
    assert task.group_map(env) == {a: [a] for a in AGENTS}
    assert task.info_spec(env) is None
    assert set(task.observation_spec(env)[AGENTS[0]].keys()) == {"observation"}
    td = env.reset()
    core = FormationBatch(4).reset(seed=5)
    np.testing.assert_array_equal(td[AGENTS[1], "observation"][:, 0].numpy(),
                                  core.obs_norm[:, 1].astype(np.float32))


def test_bad_task_settings_are_named():
    with pytest.raises(ValueError, match=r"unknown keys \['delay'\]"):
        FormationTask.ORIGINAL.get_task(config={"delay": 0.6}).get_env_fun(2, False, 0, "cpu")
    with pytest.raises(ValueError, match="discrete actions only"):
        FormationTask.ORIGINAL.get_task().get_env_fun(2, True, 0, "cpu")


def two_iterations(tmp_path, frames: int, envs: int):
    """A BenchMARL experiment config of two on-policy iterations of ``frames`` frames on
    ``envs`` environments, csv logs in ``tmp_path``, no evaluation, render or checkpoint."""
    config = ExperimentConfig.get_from_yaml()
    config.max_n_iters = 2
    config.on_policy_collected_frames_per_batch = frames
    config.on_policy_n_envs_per_worker = envs
    config.on_policy_n_minibatch_iters = 1
    config.on_policy_minibatch_size = frames // 2
    config.evaluation = False
    config.render = False
    config.loggers = ["csv"]
    config.save_folder = str(tmp_path)
    config.checkpoint_at_end = False
    return config


@pytest.mark.parametrize("algorithm", [IppoConfig, MappoConfig])
def test_two_iterations_log_returns_per_group(algorithm, tmp_path):
    config = two_iterations(tmp_path, frames=256, envs=8)
    threads = torch.get_num_threads()
    torch.set_num_threads(1)  # small softmaxes are ~20x slower with 2 threads on this build
    try:
        experiment = Experiment(task=FormationTask.ORIGINAL.get_task(),
                                algorithm_config=algorithm.get_from_yaml(),
                                model_config=MlpConfig.get_from_yaml(),
                                critic_model_config=MlpConfig.get_from_yaml(), seed=0,
                                config=config)
        experiment.run()
    finally:
        torch.set_num_threads(threads)
    scalars = next(tmp_path.glob("*/*/scalars"))
    for agent in AGENTS:
        rows = (scalars / f"collection_{agent}_reward_episode_reward_mean.csv").read_text()
        values = [float(line.split(",")[1]) for line in rows.split()]
        assert len(values) == 2 and all(np.isfinite(values))  # one per iteration
        success = (scalars / f"collection_{agent}_info_success.csv").read_text().split()
        assert len(success) == 2


def test_followers_setting_gives_one_group_per_agent_of_the_column(tmp_path):
    """A three-follower task: four groups, and two IPPO iterations log each follower's return."""
    column = ["leader", "follower_1", "follower_2", "follower_3"]
    task = FormationTask.ORIGINAL.get_task(config={"followers": 3, "infos": True})
    env = task.get_env_fun(num_envs=2, continuous_actions=False, seed=0, device="cpu")()
    assert task.group_map(env) == {a: [a] for a in column}
    assert set(task.info_spec(env)["follower_3", "info"].keys()) >= {"tracking_error"}
    config = two_iterations(tmp_path, frames=128, envs=4)
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        Experiment(task=task, algorithm_config=IppoConfig.get_from_yaml(),
                   model_config=MlpConfig.get_from_yaml(),
                   critic_model_config=MlpConfig.get_from_yaml(), seed=0, config=config).run()
    finally:
        torch.set_num_threads(threads)
    scalars = next(tmp_path.glob("*/*/scalars"))
    for agent in column:
        rows = (scalars / f"collection_{agent}_reward_episode_reward_mean.csv").read_text()
        assert len(rows.split()) == 2


def test_a_3d_task_builds_its_environment_with_the_larger_spaces():
    task = FormationTask.RIDGE.get_task()
    env = task.get_env_fun(num_envs=4, continuous_actions=False, seed=2, device="cpu")()
    rates = len(env.config.three_d.depth_rates)
    assert env.config.three_d.enabled and env.task == "ridge"
    assert task.observation_spec(env)["follower", "observation"].shape[-1] == 15
    assert task.action_spec(env)["follower", "action"].n == 10 * rates
    assert torch.isfinite(env.rollout(5)["next", "leader", "observation"]).all()
