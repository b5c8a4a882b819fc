"""The formation tasks as BenchMARL tasks, over the batched TorchRL environment.

Wired like BenchMARL's ``VmasTask``: the environment is natively batched (BenchMARL's
``num_envs`` becomes its ``batch_size``), one group per agent, discrete actions only,
``max_steps`` the config's ``world.time_limit_steps``, and every env seeded from BenchMARL's
experiment seed (``FormationTorchEnv.set_seed``). ``FormationTask`` has one member per task of
the default ``config.yaml`` (``FormationTask.ORIGINAL``, ...). A task's config (a dict, BenchMARL's
``task.config``) holds ``config``: a YAML file merged over the default config (or None),
``delay_s`` (None: the config's ``world.delay_s``), ``followers`` (None: the config's
``formation.followers``; groups ``leader``, ``follower_1`` ... for n > 1), ``infos`` (log
success, reason bits, tracking error and clearance per group) and ``three_d`` (None: the 3-D
task, SPEC §14, on for the members of ``three_d.tasks``: ``FormationTask.RIDGE``, ...).

    from auvpaper.marl.benchmarl_task import FormationTask
    task = FormationTask.ORIGINAL.get_task()   # or .get_task(config={"followers": 3, ...})
"""

from __future__ import annotations

from collections.abc import Callable

from benchmarl.environments.common import Task, TaskClass
from torchrl.data import Composite
from torchrl.envs import EnvBase

from auvpaper.config import Config, load_config
from auvpaper.marl.torchrl_env import FormationTorchEnv

DEFAULT_TASK_CONFIG = {"config": None, "delay_s": None, "followers": None, "infos": True,
                       "three_d": None}


class FormationTaskClass(TaskClass):
    """How BenchMARL builds and reads one formation task (see the module docstring)."""

    def get_env_fun_checks(self, continuous_actions: bool) -> None:
        """Refuse unknown task settings and continuous actions, naming them."""
        unknown = set(self.config) - set(DEFAULT_TASK_CONFIG)
        if unknown:
            raise ValueError(f"unknown keys {sorted(unknown)} in the config of BenchMARL task "
                             f"{self.name}; accepted: {sorted(DEFAULT_TASK_CONFIG)}")
        if continuous_actions:
            raise ValueError(f"task {self.name} has discrete actions only (tables in config "
                             "key actions); choose an algorithm with discrete actions")

    def get_env_fun(self, num_envs: int, continuous_actions: bool, seed: int | None,
                    device) -> Callable[[], EnvBase]:
        settings, config, task = self._settings(continuous_actions)

        def make() -> FormationTorchEnv:
            env = FormationTorchEnv(num_envs, task=task, config=config,
                                    delay_s=settings["delay_s"], infos=settings["infos"],
                                    device=device, followers=settings["followers"],
                                    three_d=settings["three_d"])
            if seed is not None:
                env.set_seed(seed)
            return env

        return make

    def _settings(self, continuous_actions: bool) -> tuple[dict, Config, str]:
        """The checked task settings, the config they name and the auvpaper task name."""
        self.get_env_fun_checks(continuous_actions)
        settings = {**DEFAULT_TASK_CONFIG, **self.config}
        return settings, load_config(settings["config"]), self.name.lower()

    def supports_continuous_actions(self) -> bool:
        return False

    def supports_discrete_actions(self) -> bool:
        return True

    def has_render(self, env: EnvBase) -> bool:
        return True

    def max_steps(self, env: EnvBase) -> int:
        return env.max_steps

    def group_map(self, env: EnvBase) -> dict[str, list[str]]:
        return env.group_map

    def state_spec(self, env: EnvBase) -> Composite | None:
        return None

    def action_mask_spec(self, env: EnvBase) -> Composite | None:
        return None

    def observation_spec(self, env: EnvBase) -> Composite:
        spec = env.full_observation_spec_unbatched.clone()
        for group in self.group_map(env):
            if "info" in spec[group].keys():
                del spec[(group, "info")]
        return spec

    def info_spec(self, env: EnvBase) -> Composite | None:
        spec = env.full_observation_spec_unbatched.clone()
        for group in self.group_map(env):
            del spec[(group, "observation")]
        if not any("info" in spec[group].keys() for group in self.group_map(env)):
            return None
        return spec

    def action_spec(self, env: EnvBase) -> Composite:
        return env.full_action_spec_unbatched

    @staticmethod
    def env_name() -> str:
        return "auvpaper"


class PettingZooViewTaskClass(FormationTaskClass):
    """The same task through TorchRL's ``PettingZooWrapper`` over ``parallel_env`` (one episode
    per env; BenchMARL steps ``num_envs`` of them in a ``SerialEnv``): the path a BenchMARL user
    had before the batched environment, kept to compare speeds (``auvpaper bench benchmarl``)."""

    def get_env_fun(self, num_envs: int, continuous_actions: bool, seed: int | None,
                    device) -> Callable[[], EnvBase]:
        from torchrl.envs.libs.pettingzoo import PettingZooWrapper
        from torchrl.envs.utils import MarlGroupMapType

        from auvpaper.env.pettingzoo_env import parallel_env

        settings, config, task = self._settings(continuous_actions)
        return lambda: PettingZooWrapper(
            env=parallel_env(task=task, config=config, delay_s=settings["delay_s"],
                             render_mode="rgb_array", minimal_infos=not settings["infos"],
                             followers=settings["followers"], three_d=settings["three_d"]),
            categorical_actions=True, seed=seed, device=device, use_mask=False,
            group_map=MarlGroupMapType.ONE_GROUP_PER_AGENT)

    def max_steps(self, env: EnvBase) -> int:
        return load_config({**DEFAULT_TASK_CONFIG, **self.config}["config"]).world.time_limit_steps

    def observation_spec(self, env: EnvBase) -> Composite:
        spec = env.observation_spec.clone()
        for group in self.group_map(env):
            for key in list(spec[group].keys()):
                if key != "observation":
                    del spec[(group, key)]
        return spec

    def info_spec(self, env: EnvBase) -> Composite | None:
        spec = env.observation_spec.clone()
        for group in self.group_map(env):
            for key in list(spec[group].keys()):
                if key != "info":
                    del spec[(group, key)]
        return spec

    def action_spec(self, env: EnvBase) -> Composite:
        return env.full_action_spec


class _FormationTasks(Task):
    """BenchMARL's task enum for the formation tasks (members: the config's tasks)."""

    @staticmethod
    def associated_class():
        return FormationTaskClass

    def get_from_yaml(self, path: str | None = None) -> TaskClass:
        """The task with ``DEFAULT_TASK_CONFIG`` (BenchMARL's own YAML folder has no entry for
        it), or with the YAML file at ``path``."""
        if path is None:
            return self.get_task(config=dict(DEFAULT_TASK_CONFIG))
        return super().get_from_yaml(path)


_DEFAULT = load_config()
FormationTask = _FormationTasks(  # the planar tasks, then the 3-D ones (three_d on for them)
    "FormationTask", [name.upper() for name in (*_DEFAULT.tasks, *_DEFAULT.three_d.tasks)],
    module=__name__)
