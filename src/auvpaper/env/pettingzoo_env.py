"""PettingZoo ParallelEnv view of one row of the batched formation environment.

Agents "leader" and "follower"; actions are indices into the paper's Table 1 / Table 2
(``config.actions``); observations are the normalised vectors [g, a, d_1..d_6] / scale that the
policies see. ``infos[agent]`` holds the raw values and the vehicle's pose, every value a number
or a fixed-shape float array (so standard clients, e.g. TorchRL's PettingZooWrapper, can turn
them into tensors): ``reason`` is the bit mask of why the episode ended (0 while it runs; the
bits' names are ``FormationParallelEnv.reason_names``, i.e. ``equations.REASON_NAMES``). The
episode's 64-bit seed, which may exceed a signed 64-bit integer, is the attribute
``episode_seed``. All dynamics, observations and rewards come from ``FormationBatch``; this
class only reshapes them.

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

from auvpaper.config import Config
from auvpaper.env import equations as eq
from auvpaper.env import render
from auvpaper.env.batch import AGENTS, FormationBatch, StepOutput

RENDER_MODES = (None, "rgb_array")


def _observation_box(config: Config, scale: np.ndarray) -> spaces.Box:
    """One agent's normalised observation space (``equations.observation_bounds``)."""
    low, high = eq.observation_bounds(config, scale)
    return spaces.Box(low=low, high=high, dtype=np.float32)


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
    ) -> None:
        if render_mode not in RENDER_MODES:
            raise ValueError(
                f"render_mode {render_mode!r} is not supported; accepted: "
                f"{', '.join(map(repr, RENDER_MODES))}"
            )
        self.render_mode = render_mode
        self.minimal_infos = bool(minimal_infos)
        self._batch = FormationBatch(1, task=task, config=config, delay_s=delay_s)
        self.config = self._batch.config
        self.max_steps = self.config.world.time_limit_steps  # truncation after this many steps
        self.metadata = {**type(self).metadata, "max_steps": self.max_steps,
                         "render_fps": 1.0 / self.config.sim.control_period_s}
        self._painter: render.Painter | None = None  # made at the first render()
        self.task = task
        self.delay_s = self._batch.delay_s
        self.obstacles = self._batch.obstacles.copy()  # (K, 3): x, y, radius in m
        self.possible_agents = list(AGENTS)
        self.agents: list[str] = []
        self._observation_spaces = {
            a: _observation_box(self.config, self._batch.obs_scale[k])
            for k, a in enumerate(AGENTS)
        }
        self._action_spaces = {
            a: spaces.Discrete(n) for a, n in zip(AGENTS, self._batch.num_actions, strict=True)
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
        self.agents = list(AGENTS)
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
        out = self._batch.step(
            np.array([actions["leader"]]).reshape(1), np.array([actions["follower"]]).reshape(1)
        )
        self._last = out
        obs = self._observations(out)
        rewards = {a: float(out.reward[0, k]) for k, a in enumerate(AGENTS)}
        terminations = {a: bool(out.terminated[0]) for a in AGENTS}
        truncations = {a: bool(out.truncated[0]) for a in AGENTS}
        infos = self._infos(out)
        if out.done[0]:
            self.agents = []
        return obs, rewards, terminations, truncations, infos

    def state(self) -> np.ndarray:
        """Both agents' normalised observations, concatenated (leader first)."""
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
        return {a: out.obs_norm[0, k].astype(np.float32) for k, a in enumerate(AGENTS)}

    def _infos(self, out: StepOutput) -> dict[str, dict[str, Any]]:
        if self.minimal_infos:
            return {a: {"reason": int(out.reason[0])} for a in AGENTS}
        infos = {}
        for k, a in enumerate(AGENTS):
            infos[a] = {
                "position": out.position[0, k].copy(),
                "heading": float(out.heading[0, k]),
                "g": float(out.obs[0, k, 0]),
                "a": float(out.obs[0, k, 1]),
                "d": out.obs[0, k, 2:].copy(),
                "clearance": float(out.clearance[0, k]),
                "success": bool(out.success[0]),
                "reason": int(out.reason[0]),  # bits of reason_names
                "tracking_error": float(out.tracking_error[0, 0]),
                "step": int(out.steps[0]),
            }
        return infos


def parallel_env(
    task: str = "original",
    delay_s: float | None = None,
    config: Config | None = None,
    render_mode: str | None = None,
    minimal_infos: bool = False,
) -> FormationParallelEnv:
    """The formation task as a PettingZoo ParallelEnv (see FormationParallelEnv); ``delay_s``
    defaults to the config's ``world.delay_s``."""
    return FormationParallelEnv(task=task, delay_s=delay_s, config=config, render_mode=render_mode,
                                minimal_infos=minimal_infos)
