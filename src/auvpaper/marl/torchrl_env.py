"""The formation task as a natively batched TorchRL environment over ``FormationBatch``.

``batch_size = [num_envs]``; by default one group per agent of the environment
(``FormationBatch.agents``: "leader", "follower" with one follower, "leader", "follower_1" ...
"follower_n" for a column of n, ``followers=`` or the config's ``formation.followers``), each
holding its one agent, so a group's entries have shape ``(num_envs, 1, ...)``; ``group_map`` may
put agents with the same action table together (``(num_envs, agents in the group, ...)``, e.g.
``{"leader": ["leader"], "followers": ["follower_1", ...]}`` for one shared follower policy).
``(group, "observation")`` is the normalised [g, a, d_1..d_q] (bounds from
``equations.observation_bounds``), ``(group, "action")`` an index into the agent's action table
(config ``actions.<agent's role>``), ``(group, "reward")`` the evaluation
reward (Eq. 14-21). ``done``, ``terminated`` (failure or goal) and ``truncated``
(``world.time_limit_steps``, exposed as ``max_steps``) are shared by the agents and sit at the
root, shape ``(num_envs, 1)``, as in TorchRL's VMAS environments.

Episodes and seeds: ``set_seed(s)`` makes the next reset restart every env, env i's episode k
then having ``FormationBatch``'s seed ``episode_seed(s, i, k)``; a reset with a ``"_reset"``
mask restarts only those envs, each with its next episode seed, leaving the others in place.
Without ``set_seed`` the first reset draws a fresh seed (as the PettingZoo view does).

With ``infos=True`` each group also gets ``(group, "info")``: ``success`` (0/1), ``reason`` (the
episode's bits of ``equations.REASON_NAMES``, exact in float32), ``tracking_error`` (Eq. 22, m; a
follower's own, the leader's the column's mean: ``agent_tracking_error``), the agent's
``clearance`` (m) and ``agent_reason`` (the bits it met itself), all float32 so loggers can
average them.

``_step`` is one ``FormationBatch.step`` plus one NumPy -> torch conversion per output array; no
loop over envs.
"""

from __future__ import annotations

import numpy as np
import torch
from tensordict import TensorDict, TensorDictBase
from torchrl.data import Bounded, Categorical, Composite, Unbounded
from torchrl.envs import EnvBase

from auvpaper.config import Config, load_config, with_followers, with_three_d
from auvpaper.env import FormationBatch, StepOutput
from auvpaper.env import equations as eq
from auvpaper.env import render as drawing
from auvpaper.env.pettingzoo_env import agent_tracking_error

INFO_KEYS = ("success", "reason", "tracking_error", "clearance", "agent_reason")
DONE_KEYS = ("done", "terminated", "truncated")  # shared by the agents, at the root


class FormationTorchEnv(EnvBase):
    """``num_envs`` episodes of one formation task as a TorchRL ``EnvBase`` (module docstring)."""

    def __init__(
        self,
        num_envs: int = 1,
        task: str = "original",
        config: Config | None = None,
        delay_s: float | None = None,
        infos: bool = False,
        device: str | torch.device = "cpu",
        group_map: dict[str, list[str]] | None = None,
        followers: int | None = None,
        three_d: bool | None = None,
    ) -> None:
        config = with_followers(config if config is not None else load_config(), followers)
        config = with_three_d(config, three_d, task)  # None: on for a 3-D task (SPEC §14)
        batch = FormationBatch(num_envs, task=task, config=config, delay_s=delay_s)
        super().__init__(batch_size=torch.Size([batch.num_envs]), device=device)
        self.batch = batch
        self.config = batch.config
        self.task = task
        self.infos = bool(infos)
        self.agents = list(batch.agents)
        self.group_map = _checked_group_map(group_map, self.agents, batch.num_actions)
        # agent indices of each group, in the (N, A, ...) arrays of StepOutput
        self._members = {g: [self.agents.index(a) for a in m] for g, m in self.group_map.items()}
        self._picks = {g: _index(m) for g, m in self._members.items()}  # views where adjacent
        self.max_steps = self.config.world.time_limit_steps
        self._pending_seed: int | None = None
        self._started = False  # the batch has had its first reset(seed)
        self._last: StepOutput | None = None  # for render()
        self._painter: drawing.Painter | None = None  # made at the first render()
        self._make_specs()

    # ------------------------------------------------------------------ specs

    def _make_specs(self) -> None:
        n, dev = self.batch.num_envs, self.device
        observation = Composite(shape=(n,), device=dev)
        action = Composite(shape=(n,), device=dev)
        reward = Composite(shape=(n,), device=dev)
        for group, members in self._members.items():
            group_shape = (n, len(members))  # (envs, agents in the group)
            bounds = [eq.observation_bounds(self.config, self.batch.obs_scale[k])
                      for k in members]
            low, high = (torch.from_numpy(np.stack(b)) for b in zip(*bounds, strict=True))
            size = (*group_shape, low.shape[-1])
            group_obs = Composite(
                observation=Bounded(low=low.expand(size), high=high.expand(size),
                                    shape=size, dtype=torch.float32, device=dev),
                shape=group_shape, device=dev)
            if self.infos:
                group_obs["info"] = Composite(
                    {key: Unbounded(shape=(*group_shape, 1), dtype=torch.float32, device=dev)
                     for key in INFO_KEYS}, shape=group_shape, device=dev)
            observation[group] = group_obs
            action[group] = Composite(
                action=Categorical(n=self.batch.num_actions[members[0]], shape=group_shape,
                                   dtype=torch.int64, device=dev),
                shape=group_shape, device=dev)
            reward[group] = Composite(
                reward=Unbounded(shape=(*group_shape, 1), dtype=torch.float32, device=dev),
                shape=group_shape, device=dev)
        flag = Categorical(n=2, shape=(n, 1), dtype=torch.bool, device=dev)
        self.observation_spec = observation
        self.action_spec = action
        self.reward_spec = reward
        self.done_spec = Composite(done=flag, terminated=flag.clone(), truncated=flag.clone(),
                                   shape=(n,), device=dev)

    # ------------------------------------------------------------------ EnvBase

    def _set_seed(self, seed: int | None) -> None:
        if seed is None:
            return
        if int(seed) != seed or seed < 0:
            raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
        self._pending_seed = int(seed)

    def _reset(self, tensordict: TensorDictBase | None = None, **kwargs) -> TensorDictBase:
        reset = None if tensordict is None else tensordict.get("_reset", None)
        mask = None if reset is None else reset.reshape(self.batch.num_envs).cpu().numpy()
        partial = mask is not None and not mask.all()
        if self._pending_seed is None and not self._started:
            self._pending_seed = int(np.random.SeedSequence().entropy % (2**63))
        if self._pending_seed is not None:
            if partial:
                raise ValueError("set_seed() restarts every env: reset without a partial "
                                 "'_reset' mask after it")
            out = self.batch.reset(seed=self._pending_seed)
            self._pending_seed = None
            self._started = True
        else:
            rows = np.ones(self.batch.num_envs, dtype=bool) if mask is None else mask
            out = self.batch.reset_done(rows=rows)
        return self._pack(out, rewards=False)

    def _step(self, tensordict: TensorDictBase) -> TensorDictBase:
        partial = tensordict.get("_step", None)
        if partial is not None and not partial.all():
            raise ValueError("a partial '_step' mask is not supported: FormationBatch steps every "
                             "unfinished env at once")
        return self._pack(self.batch.step(*self._actions(tensordict)), rewards=True)

    def _actions(self, tensordict: TensorDictBase) -> list[np.ndarray]:
        """(N,) action indices per agent, in the batch's agent order, from the groups' entries."""
        actions: list = [None] * len(self.agents)
        for group, members in self._members.items():
            chosen = tensordict.get((group, "action")).cpu().numpy()  # (N, agents in group)
            for j, k in enumerate(members):
                actions[k] = chosen[:, j]
        return actions

    def _step_proc_data(self, next_tensordict_out: TensorDictBase) -> TensorDictBase:
        """TorchRL's processing of ``_step``'s output: reshaping each reward to its spec's shape
        and adding done keys that ``_step`` left out (~100 us a step at 64 envs). ``_pack``
        writes every reward and done key at its spec's shape and dtype (``check_env_specs``,
        ``tests/test_torchrl_env.py``), so there is nothing to do; with ``run_type_checks``
        on, TorchRL's own checks run."""
        if self.run_type_checks:
            return super()._step_proc_data(next_tensordict_out)
        return next_tensordict_out

    def step_and_maybe_reset(
        self, tensordict: TensorDictBase
    ) -> tuple[TensorDictBase, TensorDictBase]:
        """One batch step and a restart of the envs it finished, as TorchRL's collectors step an
        env: what ``EnvBase.step_and_maybe_reset`` (``step``, ``step_mdp``, ``maybe_reset``)
        returns, without its generic passes over every key (~150 us a step at 64 envs,
        docs/marl.md). ``tests/test_torchrl_env.py`` compares the two step for step. The next
        root holds the input's entries but ``"next"``, rewards and done flags, the step's
        observations and done flags, and, where an env restarts, the reset's observations
        and infos and zeros in every other entry (``where``'s ``pad=0``). Anything unusual (not
        a plain TensorDict of the env's batch on CPU, a ``"next"``, ``"_step"`` or ``"_reset"``
        entry, a pending seed, type checks on, every env finished) takes TorchRL's path."""
        if not self._plain_step(tensordict):
            return super().step_and_maybe_reset(tensordict)
        step = self.batch.step(*self._actions(tensordict))
        next_td = self._pack(step, rewards=True)
        tensordict._set_str("next", next_td, validated=True, inplace=False)
        rows = step.terminated | step.truncated
        if rows.all():  # TorchRL's full reset keeps other entries where a partial one zeroes them
            return tensordict, super().maybe_reset(self._step_mdp(tensordict))
        return tensordict, self._next_root(tensordict, next_td, rows)

    def _plain_step(self, tensordict: TensorDictBase) -> bool:
        """Whether ``step_and_maybe_reset`` may take the direct path (its docstring)."""
        if (type(tensordict) is not TensorDict or self.run_type_checks
                or self._pending_seed is not None or self.device.type != "cpu"
                or tensordict.device != self.device or tensordict.batch_size != self.batch_size):
            return False
        return not any(key in tensordict.keys() for key in ("next", "_step", "_reset"))

    def _next_root(self, tensordict: TensorDictBase, next_td: TensorDictBase,
                   rows: np.ndarray) -> TensorDict:
        """``maybe_reset(step_mdp(tensordict))`` after a step whose entries (groups'
        observations and infos, done flags) are ``next_td``'s and that finished the envs
        ``rows`` (not all of them): the root the next step starts from. The finished envs get
        the reset's observations and infos and zeros in every other entry (``where``'s
        ``pad=0``), the others keep theirs; new tensors throughout, never writes into the old
        ones (a rollout keeps them)."""
        n = self.batch.num_envs
        restart = bool(rows.any())
        if restart:
            out = self.batch.reset_done(rows=rows)  # reports every env; restarts the finished
            self.__dict__["_last"] = out
            obs = torch.from_numpy(out.obs_norm.astype(np.float32))
            info = self._info(out) if self.infos else None
            mask = torch.from_numpy(rows)
        source: dict = {}
        for key, value in tensordict.items():
            if key == "next" or key in DONE_KEYS:
                continue
            if key not in self._picks:  # an entry of the caller's (a policy's state, ...)
                source[key] = _padded(value, mask) if restart else value
                continue
            group, step_group = {}, next_td.get(key)
            for entry, v in value.items():  # step_mdp keeps actions, drops rewards
                if entry not in ("reward", "observation", "info"):
                    group[entry] = _padded(v, mask) if restart else v
            group["observation"] = obs[:, self._picks[key]] if restart \
                else step_group.get("observation")
            if self.infos:
                step_info = step_group.get("info")
                if restart:
                    merged = {}
                    for j, name in enumerate(INFO_KEYS):
                        kept = step_info.get(name)
                        merged[name] = torch.where(_column(mask, kept),
                                                   info[:, self._picks[key], j : j + 1], kept)
                    step_info = _tensordict(merged, step_info.batch_size)
                group["info"] = step_info
            source[key] = _tensordict(group, value.batch_size)
        for key in DONE_KEYS:  # restarted envs are not done; the others were not
            source[key] = torch.zeros((n, 1), dtype=torch.bool) if restart else next_td.get(key)
        return _tensordict(source, self.batch_size)

    def maybe_reset(self, tensordict: TensorDictBase) -> TensorDictBase:
        """Restart the finished envs of ``tensordict`` (a ``step_mdp`` output), as
        ``EnvBase.maybe_reset`` does, without its generic merge: TorchRL's ``where`` over every
        entry cost ~1 ms a call at 64 envs, more than a step of the batch itself, and at 64 envs
        under random actions an env finishes almost every step (docs/marl.md). The merge is
        ``_next_root``'s, the step's entries being the input's own. Anything unusual (another
        TensorDict kind or device, a pending ``set_seed``, no root ``done``, every env
        finished) takes TorchRL's own path."""
        done = tensordict.get("done", None)
        if (type(tensordict) is not TensorDict or self._pending_seed is not None
                or self.device.type != "cpu" or done is None
                or tuple(done.shape) != (self.batch.num_envs, 1)):
            return super().maybe_reset(tensordict)
        rows = done[:, 0].numpy().copy()
        if not rows.any():
            return tensordict
        if rows.all():
            return super().maybe_reset(tensordict)
        return self._next_root(tensordict, tensordict, rows)

    def render(self, mode: str = "rgb_array", env_index: int = 0) -> torch.Tensor:
        """(H, W, 3) uint8 frame of env ``env_index``'s current state (``auvpaper.env.render``),
        what BenchMARL's videos record."""
        if mode != "rgb_array":
            raise ValueError(f"render mode {mode!r} is not supported; accepted: 'rgb_array'")
        if self._last is None:
            raise RuntimeError("call reset() before render()")
        if self._painter is None:
            self._painter = drawing.Painter(self.config, self.batch.obstacles)
        return torch.from_numpy(self._painter.frame(self._last.position[env_index],
                                                    self._last.heading[env_index]))

    # ------------------------------------------------------------------ internals

    def _pack(self, out: StepOutput, rewards: bool) -> TensorDict:
        """One TensorDict of ``out``: every NumPy array converted once, groups as views."""
        self.__dict__["_last"] = out  # for render(); a plain attribute, past nn.Module's setattr
        n = self.batch.num_envs
        obs = torch.from_numpy(out.obs_norm.astype(np.float32))  # (N, A, 2+q)
        terminated = torch.from_numpy(out.terminated).unsqueeze(-1)  # (N, 1)
        truncated = torch.from_numpy(out.truncated).unsqueeze(-1)
        reward = torch.from_numpy(out.reward.astype(np.float32)) if rewards else None  # (N, A)
        info = self._info(out) if self.infos else None  # (N, A, keys)
        source: dict = {"done": terminated | truncated, "terminated": terminated,
                        "truncated": truncated}
        for name, pick in self._picks.items():
            shape = torch.Size((n, obs[:, pick].shape[1]))
            group = {"observation": obs[:, pick]}
            if rewards:
                group["reward"] = reward[:, pick, None]
            if info is not None:
                group["info"] = _tensordict(
                    {key: info[:, pick, j : j + 1] for j, key in enumerate(INFO_KEYS)}, shape)
            source[name] = _tensordict(group, shape)
        packed = _tensordict(source, torch.Size((n,)))
        return packed if self.device.type == "cpu" else packed.to(self.device)

    def _info(self, out: StepOutput) -> torch.Tensor:
        """(N, A, len(INFO_KEYS)) float32 numeric infos, in ``INFO_KEYS`` order."""
        shape = out.clearance.shape  # (N, A)
        values = np.stack([np.broadcast_to(out.success[:, None], shape),
                           np.broadcast_to(out.reason[:, None], shape),
                           agent_tracking_error(out), out.clearance, out.agent_reason], axis=-1)
        return torch.from_numpy(values.astype(np.float32))


def _tensordict(source: dict, batch_size: torch.Size) -> TensorDict:
    """A CPU TensorDict of ``source`` (moved to the env's device, if another, once at the root),
    built without the constructor's per-entry validation where tensordict offers it
    (``TensorDict._new_unsafe``): every entry here has the batch's leading shape by
    construction (``check_env_specs`` in ``tests/test_torchrl_env.py``), and the six
    TensorDicts of a step cost a fifth of it validated (docs/marl.md)."""
    if _NEW_UNSAFE is None:
        return TensorDict(source, batch_size=batch_size, device=_CPU)
    return _NEW_UNSAFE(source, batch_size=batch_size, device=_CPU)


def _column(mask: torch.Tensor, value: torch.Tensor) -> torch.Tensor:
    """The (N,) env mask shaped to broadcast over ``value``'s (N, ...) entries."""
    return mask.reshape(mask.shape[0], *[1] * (value.ndim - 1))


def _padded(value, mask: torch.Tensor):
    """A copy of an (N, ...) tensor or TensorDict with zeros in the envs of ``mask``."""
    if isinstance(value, torch.Tensor):
        return value.masked_fill(_column(mask, value), 0)
    return value.apply(lambda v: v.masked_fill(_column(mask, v), 0))


_CPU = torch.device("cpu")
_NEW_UNSAFE = getattr(TensorDict, "_new_unsafe", None)  # a private constructor; public if gone


def _index(members: list[int]) -> slice | list[int]:
    """A slice (a view, no copy) when a group's agents are adjacent, else their indices."""
    if members == list(range(members[0], members[-1] + 1)):
        return slice(members[0], members[-1] + 1)
    return members


def _checked_group_map(group_map: dict[str, list[str]] | None, agents: list[str],
                       num_actions) -> dict[str, list[str]]:
    """One group per agent by default; a given map must hold every agent once, and a group
    only agents with the same number of actions (one action spec per group)."""
    if group_map is None:
        return {agent: [agent] for agent in agents}
    listed = [a for members in group_map.values() for a in members]
    if sorted(listed) != sorted(agents):
        raise ValueError(f"group_map must hold every agent of {agents} exactly once, got "
                         f"{group_map}")
    for group, members in group_map.items():
        counts = {num_actions[agents.index(a)] for a in members}
        if len(counts) > 1:
            raise ValueError(f"group {group!r} mixes agents with different action tables "
                             f"({members}: {sorted(counts)} actions)")
    return {group: list(members) for group, members in group_map.items()}
