"""Building and loading the policy networks: the one place that turns a config and a checkpoint
into an ActorCritic (training; torch) or into its Actors (the jobs that only play episodes; no
torch), and checks that the checkpoint was trained on what the config describes."""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING

from auvpaper.config import AGENTS, Config, agent_role
from auvpaper.env.batch import action_counts, agent_actions
from auvpaper.env.equations import observation_size
from auvpaper.rl import checkpoint as ckpt
from auvpaper.rl.actors import Actors
from auvpaper.rl.stacking import map_agents

if TYPE_CHECKING:
    import torch

    from auvpaper.rl.networks import ActorCritic


def obs_size(config: Config) -> int:
    """Local observation size: g, a and the q sector distances (SPEC §4; and in the 3-D task,
    e_z and the vertical fan: ``equations.observation_size``)."""
    return observation_size(config)


num_actions = action_counts  # the size of each agent's action table (the environment's)


def build_policy(config: Config, runs: int = 1, generator: torch.Generator | None = None,
                 centralised: bool = False) -> ActorCritic:
    """The actor-critics of ``runs`` stacked runs (every AUV of the formation each), freshly
    initialised; ``centralised``: MAPPO's, whose critics see every agent's observation
    (``networks.joint_observations``; initialise them with ``networks.centralised_state``)."""
    from auvpaper.rl.networks import ActorCritic

    q = obs_size(config)
    if centralised:
        return ActorCritic.from_config(config, q * len(config.agents),
                                        num_actions(config) * runs, generator, actor_inputs=q)
    return ActorCritic.from_config(config, q, num_actions(config) * runs, generator)


def policy_meta(config: Config) -> dict:
    """What a policy network saw and chose from, recorded in every checkpoint's ``meta``: the
    action table of each agent of the formation (so also how many agents it has)."""
    scale = config.observation_scale
    three_d = config.three_d.enabled  # the 3-D task adds e_z's scale and each action's rate
    return {"obs_size": obs_size(config),
            "observation_scale": [scale.leader_distance, scale.follower_distance, scale.angle,
                                  scale.sector] + ([config.three_d.depth_scale] if three_d
                                                   else []),
            "actions": {agent: [[fin1, rotor, *([rate] if three_d else [])]
                                for _, fin1, rotor, rate in agent_actions(config, agent)]
                        for agent in config.agents}}


def check_policy_meta(config: Config, meta: dict, path: str | Path) -> None:
    """A checkpoint trained on another observation scale, size or action table is an error
    naming both values (the policy would otherwise run silently on the wrong inputs)."""
    recorded = (meta or {}).get("policy")
    if recorded is None:
        return  # checkpoints written before policies were recorded
    expected = policy_meta(config)
    for name in ("obs_size", "observation_scale", "actions"):
        if recorded[name] != expected[name]:
            raise ckpt.CheckpointError(
                f"checkpoint {path} was trained with {name} = {recorded[name]!r}, but the "
                f"config gives {expected[name]!r} (config keys observation_scale, sensors, "
                "actions, formation): the policy would see or act on something else")


def state_shapes(config: Config, runs: int = 1) -> dict[str, tuple[int, ...]]:
    """The shape of each entry of the state dict of ``build_policy(config, runs)`` (actors and
    critics of every agent of every run stacked; see ``networks.BatchedMLP``), for checking a
    checkpoint without building the network."""
    agents = len(config.agents) * runs
    sizes = [obs_size(config), *config.networks.hidden, max(num_actions(config))]
    shapes = {}
    for k, (fan_in, fan_out) in enumerate(zip(sizes[:-1], sizes[1:], strict=True)):
        shapes[f"nets.weights.{k}"] = (2 * agents, fan_in, fan_out)
        shapes[f"nets.biases.{k}"] = (2 * agents, 1, fan_out)
    return shapes | {"logit_mask": (agents, 1, sizes[-1])}


def _misfit(path: str | Path, detail: str) -> ckpt.CheckpointError:
    return ckpt.CheckpointError(f"checkpoint {path} does not fit the configured networks "
                                f"(config key networks): {detail}")


def policy_from_state(config: Config, state: dict, path: str | Path,
                      runs: int = 1) -> ActorCritic:
    """An ActorCritic holding ``state`` (a state dict of ``runs`` stacked runs, from ``path``)."""
    model = build_policy(config, runs)
    try:
        model.load_state_dict(state)
    except RuntimeError as exc:
        raise _misfit(path, str(exc)) from None
    return model


def actors_from_state(config: Config, state: dict, path: str | Path, runs: int = 1) -> Actors:
    """The Actors of ``state`` (arrays; ``runs`` stacked runs, from ``path``), checked like
    ``policy_from_state``: the same entries, each of the configured shape."""
    expected = state_shapes(config, runs)
    if set(state) != set(expected):
        raise _misfit(path, f"entries {sorted(state)}, expected {sorted(expected)}")
    for key, shape in expected.items():
        if tuple(state[key].shape) != shape:
            raise _misfit(path, f"{key} has shape {tuple(state[key].shape)}, expected {shape}")
    return Actors(state, config.networks.activation)


def load_policy(config: Config, path: str | Path, key: str = "model",
                device: str = "cpu") -> ActorCritic:
    """The policy saved in a checkpoint (``final.pt``), checked against the config."""
    data = ckpt.load(path, required=(key,))
    check_policy_meta(config, data.get("meta", {}), path)
    return policy_from_state(config, data[key], path).to(device)


def load_actors(config: Config, path: str | Path, key: str = "model") -> Actors:
    """``load_policy``'s actors, read without torch (``checkpoint.load_arrays``)."""
    data = ckpt.load_arrays(path, required=(key,))
    check_policy_meta(config, data.get("meta", {}), path)
    return actors_from_state(config, data[key], path)


def snapshot_at(episodes: list[int], share: float, budget: int) -> int:
    """The episode of the first snapshot at or past ``share`` of a run's ``budget`` episodes
    (``episodes``: those its snapshots were saved at, the final one last)."""
    due = math.ceil(share * budget - 1e-9)
    later = sorted(e for e in episodes if e >= due)
    if not later:
        raise ValueError(f"no snapshot at or past episode {due} ({share:.0%} of {budget}); "
                         f"saved at {sorted(episodes)}")
    return later[0]


def load_actors_at(config: Config, path: str | Path, share: float) -> tuple[Actors, int]:
    """The actors a run had at ``share`` of its training, from its ``snapshots.pt`` (one every
    ``checkpoint_every`` episodes and the final one), and that snapshot's episode."""
    data = ckpt.load_arrays(path, required=("snapshots", "meta"))
    check_policy_meta(config, data["meta"], path)
    by_episode = {int(s["episode"]): s["model"] for s in data["snapshots"]}
    episode = snapshot_at(list(by_episode), share, int(data["meta"]["episodes"]))
    return actors_from_state(config, by_episode[episode], path), episode


def column_policy(config: Config, actors: Actors) -> Actors:
    """The zero-shot column (docs/formations.md): from a policy trained with one follower
    (2 agents), the policy of ``config``'s formation with the leader's networks unchanged and
    the follower's actor and critic copied to every follower position. A policy trained in
    ``config``'s formation itself (a trained column) is returned as it is."""
    if actors.num_agents == len(config.agents):
        return actors
    if actors.num_agents != len(AGENTS):
        raise ValueError(f"column_policy needs a one-follower policy ({len(AGENTS)} agents), "
                         f"got one of {actors.num_agents} agents")
    source = {agent_role(a): k for k, a in enumerate(AGENTS)}
    state = map_agents(actors.state_dict(), actors.num_agents,
                       [source[agent_role(a)] for a in config.agents])
    return actors_from_state(config, state, "column_policy")
