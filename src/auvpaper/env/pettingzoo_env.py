"""PettingZoo ParallelEnv view of one row of the batched formation environment.

Agents: ``FormationBatch.agents``, i.e. "leader" and "follower" with one follower (the paper's
setting), "leader", "follower_1" ... "follower_n" for a column of n (``followers=``, default the
config's ``formation.followers``). Actions are indices into the paper's Table 1 / Table 2
(``config.actions``, by the agent's role); observations are the normalised vectors
[g, a, d_1..d_6] / scale that the policies see (follower i's g, a to its predecessor).
``infos[agent]`` holds the raw values and the vehicle's pose, every value a number or a
fixed-shape float array (so standard clients, e.g. TorchRL's PettingZooWrapper, can turn them
into tensors): ``reason`` is the bit mask of why the episode ended (0 while it runs; the bits'
names are ``FormationParallelEnv.reason_names``, i.e. ``equations.REASON_NAMES``),
``agent_reason`` the bits this agent met itself, ``tracking_error`` a follower's own (Eq. 22, to
its predecessor) and the leader's the column's mean (``agent_tracking_error``). The episode's
64-bit seed, which may exceed a signed 64-bit integer, is the attribute ``episode_seed``. All
dynamics, observations and rewards come from ``FormationBatch``; this class only reshapes them.
``aec_env`` is the same environment as a PettingZoo AEC env.

For wrappers (TorchRL's PettingZooWrapper, BenchMARL): the time limit is ``env.max_steps`` and
``env.metadata["max_steps"]``; ``minimal_infos=True`` keeps only ``reason`` in the infos (the
wrapper converts every info key every step); ``render_mode="rgb_array"`` makes ``render()``
return a small RGB frame of the current state (``auvpaper.env.render``).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv
from pettingzoo.utils.conversions import parallel_to_aec

from auvpaper.config import Config, load_config, with_followers, with_three_d
from auvpaper.env import equations as eq
from auvpaper.env import render
from auvpaper.env.batch import FormationBatch, StepOutput

RENDER_MODES = (None, "rgb_array")


def _observation_box(config: Config, scale: np.ndarray) -> spaces.Box:
    """One agent's normalised observation space (``equations.observation_bounds``)."""
    low, high = eq.observation_bounds(config, scale)
    return spaces.Box(low=low, high=high, dtype=np.float32)


def agent_tracking_error(out: StepOutput) -> np.ndarray:
    """(N, A) tracking error (Eq. 22, m) reported per agent: each follower's own, to its
    predecessor, and for the leader the mean over the column (the follower's, with one)."""
    return np.concatenate([out.tracking_error.mean(axis=1, keepdims=True), out.tracking_error],
                          axis=1)


class FormationParallelEnv(ParallelEnv):
    """Leader-follower formation task with obstacles (Fang et al. 2022, §4.2)."""

    metadata = {"name": "auvpaper_formation_v0", "render_modes": ["rgb_array"],
                "is_parallelizable": True}
    reason_names = eq.REASON_NAMES  # bit -> name of infos' "reason" (eq.reason_names decodes)

    def __init__(
        self,
        task: str = "original",
        delay_s: float | None = None,
        config: Config | None = None,
        render_mode: str | None = None,
        minimal_infos: bool = False,
        followers: int | None = None,
        three_d: bool | None = None,
    ) -> None:
        if render_mode not in RENDER_MODES:
            raise ValueError(
                f"render_mode {render_mode!r} is not supported; accepted: "
                f"{', '.join(map(repr, RENDER_MODES))}"
            )
        self.render_mode = render_mode
        self.minimal_infos = bool(minimal_infos)
        config = with_followers(config if config is not None else load_config(), followers)
        config = with_three_d(config, three_d, task)
        self._batch = FormationBatch(1, task=task, config=config, delay_s=delay_s)
        self.config = self._batch.config
        self.max_steps = self.config.world.time_limit_steps  # truncation after this many steps
        self.metadata = {**type(self).metadata, "max_steps": self.max_steps,
                         "render_fps": 1.0 / self.config.sim.control_period_s}
        self._painter: render.Painter | None = None  # made at the first render()
        self.task = task
        self.delay_s = self._batch.delay_s
        self.obstacles = self._batch.obstacles.copy()  # (K, 3): x, y, radius in m
        self.possible_agents = list(self._batch.agents)
        self.agents: list[str] = []
        self._observation_spaces = {
            a: _observation_box(self.config, self._batch.obs_scale[k])
            for k, a in enumerate(self.possible_agents)
        }
        self._action_spaces = {
            a: spaces.Discrete(n)
            for a, n in zip(self.possible_agents, self._batch.num_actions, strict=True)
        }
        self._seeded = False
        self._last: StepOutput | None = None
        self.episode_seed: int | None = None  # seed of the current episode (replayable)

    def observation_space(self, agent: str) -> spaces.Box:
        return self._observation_spaces[agent]

    def action_space(self, agent: str) -> spaces.Discrete:
        return self._action_spaces[agent]

    def reset(self, seed: int | None = None, options: dict | None = None):
        if seed is not None:
            out = self._batch.reset(seed=seed)
        elif not self._seeded:
            entropy = np.random.SeedSequence().entropy % (2**63)
            out = self._batch.reset(seed=int(entropy))
        else:
            out = self._batch.reset_done(rows=np.ones(1, dtype=bool))
        self._seeded = True
        self._last = out
        self.episode_seed = int(out.episode_seed[0])
        self.agents = list(self.possible_agents)
        return self._observations(out), self._infos(out)

    def step(self, actions: dict[str, Any]):
        if not self.agents:
            raise RuntimeError("the episode is over: call reset() before step()")
        missing = [a for a in self.agents if a not in actions]
        if missing:
            raise ValueError(f"step() needs an action for every agent; missing {missing}")
        unknown = [a for a in actions if a not in self.agents]
        if unknown:
            raise ValueError(f"step() got actions for agents that do not exist: {unknown} "
                             f"(agents: {self.agents})")
        out = self._batch.step(*(np.array([actions[a]]).reshape(1) for a in self.possible_agents))
        self._last = out
        obs = self._observations(out)
        agents = self.possible_agents
        rewards = {a: float(out.reward[0, k]) for k, a in enumerate(agents)}
        terminations = {a: bool(out.terminated[0]) for a in agents}
        truncations = {a: bool(out.truncated[0]) for a in agents}
        infos = self._infos(out)
        if out.done[0]:
            self.agents = []
        return obs, rewards, terminations, truncations, infos

    def state(self) -> np.ndarray:
        """Every agent's normalised observation, concatenated (in ``possible_agents`` order)."""
        if self._last is None:
            raise RuntimeError("call reset() first")
        return self._last.obs_norm[0].reshape(-1).astype(np.float32)

    def render(self) -> np.ndarray | None:
        """With ``render_mode="rgb_array"``, an (H, W, 3) uint8 frame of the current state
        (vehicles, obstacles, route); with None, nothing."""
        if self.render_mode is None:
            return None
        if self._last is None:
            raise RuntimeError("call reset() before render()")
        if self._painter is None:
            self._painter = render.Painter(self.config, self.obstacles)
        return self._painter.frame(self._last.position[0], self._last.heading[0])

    def close(self) -> None:
        return None

    def _observations(self, out: StepOutput) -> dict[str, np.ndarray]:
        return {a: out.obs_norm[0, k].astype(np.float32)
                for k, a in enumerate(self.possible_agents)}

    def _infos(self, out: StepOutput) -> dict[str, dict[str, Any]]:
        if self.minimal_infos:
            return {a: {"reason": int(out.reason[0])} for a in self.possible_agents}
        tracking = agent_tracking_error(out)
        infos = {}
        for k, a in enumerate(self.possible_agents):
            infos[a] = {
                "position": out.position[0, k].copy(),
                "heading": float(out.heading[0, k]),
                "g": float(out.obs[0, k, 0]),
                "a": float(out.obs[0, k, 1]),
                "d": out.obs[0, k, 2:2 + self.config.sensors.sectors].copy(),
                "clearance": float(out.clearance[0, k]),
                "success": bool(out.success[0]),
                "reason": int(out.reason[0]),  # bits of reason_names, the episode's
                "agent_reason": int(out.agent_reason[0, k]),  # the bits this agent met
                "tracking_error": float(tracking[0, k]),
                "step": int(out.steps[0]),
            }
        return infos


def parallel_env(
    task: str = "original",
    delay_s: float | None = None,
    config: Config | None = None,
    render_mode: str | None = None,
    minimal_infos: bool = False,
    followers: int | None = None,
    three_d: bool | None = None,
) -> FormationParallelEnv:
    """The formation task as a PettingZoo ParallelEnv (see FormationParallelEnv); ``delay_s``
    defaults to the config's ``world.delay_s``, ``followers`` to its ``formation.followers``;
    ``three_d`` turns the 3-D task on (SPEC §14; None: on for a task of ``three_d.tasks``)."""
    return FormationParallelEnv(task=task, delay_s=delay_s, config=config, render_mode=render_mode,
                                minimal_infos=minimal_infos, followers=followers, three_d=three_d)


def aec_env(**kwargs):
    """The same environment as a PettingZoo AEC env (``parallel_to_aec``; the agents act in
    ``possible_agents`` order, the step happens after the last); ``kwargs`` as ``parallel_env``."""
    return parallel_to_aec(parallel_env(**kwargs))
