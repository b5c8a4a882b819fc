"""Demonstration files (HDF5, Minari-shaped, one group per agent): write, validate, read,
inspect.

Layout (``FORMAT`` version ``FORMAT_VERSION``):

    /                      attrs: format, format_version, agents, observation_spaces,
                           action_spaces (JSON), total_episodes, total_steps, mean_returns,
                           std_returns, success_rate, config_sha256, seed, git_commit,
                           package_version, plus caller metadata (e.g. selection, checkpoints)
    /config                the resolved configuration (JSON text)
    /episode_{i}           attrs: id, seed, total_steps, success, returns (one per agent)
        observations/{agent}       (T+1, 2+q) raw [g, a, d_1..d_q]; in the 3-D task (SPEC §14)
                                   (T+1, 2+q+1+m) with e_z, v_1..v_m after them
        actions/{agent}            (T,) int, index into the agent's action table
        rewards/{agent}            (T,) evaluation rewards
        terminations/{agent}       (T,) bool
        truncations/{agent}        (T,) bool
        positions/{agent}          (T+1, 2) x, y in m
        headings/{agent}           (T+1,) rad
        obstacle_detected/{agent}  (T,) bool: some sector d_k of o_t reads < range (in the
                                   3-D task, or a ray of the vertical fan hits an obstacle)
        attitudes/{agent}          (T+1, 3) depth (m, down), roll (rad, starboard down),
                                   pitch (rad, nose up): vehicle.model six_dof only

``agents`` names the formation's agents in order (``leader``, then ``follower`` or
``follower_1`` ... ``follower_n``, as ``Config.agents``); readers take the names from it.
Per-step arrays are gzip-compressed with the shuffle filter, one chunk each. A file is written
to a temporary name and renamed when complete.
"""

from __future__ import annotations

import json
import os
import subprocess
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import h5py
import numpy as np

from auvpaper import __version__
from auvpaper.config import AGENTS, Config, agent_role  # noqa: F401 (AGENTS re-exported)
from auvpaper.env.batch import agent_actions
from auvpaper.env.equations import observation_fields
from auvpaper.io import atomic_path

FORMAT = "auvpaper-demonstrations"
FORMAT_VERSION = 1
# The HDF5 file format of every file written here: that of HDF5 1.10 (2016; h5py, HDFView,
# MATLAB and netCDF-4 read it). Its compact object headers and chunk indexes make a file of
# 1,600 small per-episode datasets about 2.5 times smaller than the 1.8 format's, with the same
# data (measured on an evaluation trace: 5.4 -> 2.1 MB; the data themselves are 1.4 MB).
HDF5_FORMAT = ("v110", "v110")
PER_STEP = ("observations", "actions", "rewards", "terminations", "truncations", "positions",
            "headings", "obstacle_detected")


class DemoFileError(ValueError):
    """A demonstration file is missing, corrupt, of another format or lacks a dataset."""


def git_commit() -> str:
    try:
        return subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True,
                              timeout=10, cwd=Path(__file__).parent).stdout.strip() or "unknown"
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def write_demos(path: str | os.PathLike, episodes: list, config: Config, seed: int,
                metadata: dict[str, Any] | None = None, float_dtype: str = "float64") -> None:
    """Write rolled-out episodes (``auvpaper.rl.rollout.Episode`` with traces) to ``path``.

    ``float_dtype`` is the type of the float datasets (observations, rewards, positions,
    headings): float64 for demonstrations, which training reads; evaluation traces, read only
    by the figures, may be float32 (``evaluation.trace_dtype``).

    Long because it writes the file's whole layout (docs/data.md) in one place, dataset by
    dataset, as a reader of the file would look for it."""
    floats = np.dtype(float_dtype)
    rng, agents = config.sensors.range, config.agents
    for e in episodes:
        if len(e.returns) != len(agents):
            raise ValueError(f"episode {e.index} has {len(e.returns)} agents, but the config's "
                             f"formation has {len(agents)} {agents} (config key formation)")
    returns = np.array([e.returns for e in episodes]).reshape(-1, len(agents))
    with atomic_path(path) as tmp, h5py.File(tmp, "w", track_order=True,
                                             libver=HDF5_FORMAT) as f:
        f.attrs["format"] = FORMAT
        f.attrs["format_version"] = FORMAT_VERSION
        f.attrs["agents"] = list(agents)
        fields = observation_fields(config)  # the 3-D task's e_z and vertical rays after d_q
        f.attrs["observation_spaces"] = json.dumps(
            {a: {"type": "Box", "shape": [len(fields)], "fields": fields, "raw": True}
             for a in agents})
        f.attrs["action_spaces"] = json.dumps(
            {a: {"type": "Discrete", "n": len(agent_actions(config, a)),
                 "names": [x[0] for x in agent_actions(config, a)]}
             for a in agents})
        f.attrs["total_episodes"] = len(episodes)
        f.attrs["total_steps"] = int(sum(e.length for e in episodes))
        f.attrs["mean_returns"] = returns.mean(axis=0)
        f.attrs["std_returns"] = returns.std(axis=0)
        f.attrs["success_rate"] = float(np.mean([e.success for e in episodes]))
        f.attrs["config_sha256"] = config.sha256()
        f.attrs["seed"] = int(seed)
        f.attrs["git_commit"] = git_commit()
        f.attrs["package_version"] = __version__
        f.attrs["float_dtype"] = floats.name
        for key, value in (metadata or {}).items():
            f.attrs[key] = value
        f.create_dataset("config", data=config.to_json())
        sectors = slice(2, 2 + config.sensors.sectors)  # the paper's fan (not e_z, not v_k)
        for e in episodes:
            g = f.create_group(f"episode_{e.index}")
            g.attrs["id"] = e.index
            g.attrs["seed"] = np.uint64(e.seed)
            g.attrs["total_steps"] = e.length
            g.attrs["success"] = e.success
            g.attrs["returns"] = e.returns
            g.attrs["reasons"] = ",".join(e.reasons)
            t = e.trace
            for k, agent in enumerate(agents):
                obs = t["obs"][k]
                data = {
                    "observations": obs.astype(floats, copy=False),
                    "actions": t["actions"][k],
                    "rewards": t["rewards"][k].astype(floats, copy=False),
                    "terminations": t["terminations"],
                    "truncations": t["truncations"],
                    "positions": t["position"][k].astype(floats, copy=False),
                    "headings": t["heading"][k].astype(floats, copy=False),
                    "obstacle_detected": (obs[:-1, sectors] < rng).any(axis=1),
                }
                if "sensed" in t:  # the 3-D task: the vertical fan's obstacle hits too
                    data["obstacle_detected"] |= t["sensed"][k][:-1] < rng
                if "attitude" in t:
                    data["attitudes"] = t["attitude"][k].astype(floats, copy=False)
                for name, arr in data.items():
                    folder = g[name] if k else g.create_group(name)
                    _write_dataset(folder, agent, arr)


def _write_dataset(group: h5py.Group, name: str, arr: np.ndarray) -> None:
    """``group[name] = arr``: gzip with the shuffle filter in one chunk (the whole array, read
    whole) above 64 elements, contiguous below. Through h5py's low-level calls: its high-level
    ``create_dataset`` spends more time in Python (chunk guess, filter checks) than HDF5 spends
    writing, and a trace file holds thousands of small datasets (measured: the writes of an
    evaluation 1.8x faster, the same data)."""
    arr = np.ascontiguousarray(arr)
    dcpl = h5py.h5p.create(h5py.h5p.DATASET_CREATE)
    if arr.size > 64:
        dcpl.set_chunk(arr.shape)
        dcpl.set_shuffle()
        dcpl.set_deflate(4)  # h5py's gzip default
    dataset = h5py.h5d.create(group.id, name.encode(), h5py.h5t.py_create(arr.dtype, logical=True),
                              h5py.h5s.create_simple(arr.shape), dcpl=dcpl)
    dataset.write(h5py.h5s.ALL, h5py.h5s.ALL, arr)


def write_examples(path: str | os.PathLike, shown: list[tuple[dict, Any]], config: Config,
                   seed: int, kind: str) -> None:
    """A few example episodes (traced ``Episode``s) with a label each, in the demonstration
    layout: renumbered 0..k-1, the labels as the JSON list of attribute ``examples`` in episode
    order (``plots.episodes.read_examples`` reads them back), ``kind`` as attribute."""
    from dataclasses import replace

    episodes = [replace(e, index=k) for k, (_, e) in enumerate(shown)]
    write_demos(path, episodes, config, seed=seed,
                metadata={"kind": kind, "examples": json.dumps([label for label, _ in shown])})


@dataclass
class Demonstrations:
    """Demonstration pairs per agent, flattened over episodes (raw observations); the dicts
    hold the agents in the file's order."""

    path: Path
    obs: dict[str, np.ndarray]  # agent -> (M, 2+q), the o_t of each (o_t, a_t) pair
    actions: dict[str, np.ndarray]  # agent -> (M,)
    rewards: dict[str, np.ndarray]  # agent -> (M,)
    obstacle_detected: dict[str, np.ndarray]  # agent -> (M,) bool
    episode: np.ndarray  # (M,) episode id of each pair
    returns: np.ndarray  # (E, A)
    success: np.ndarray  # (E,)
    lengths: np.ndarray  # (E,)
    attrs: dict[str, Any]

    @property
    def agents(self) -> tuple[str, ...]:
        """The agents, leader first (the file's ``agents`` attribute)."""
        return tuple(self.obs)


def _plain(value: Any) -> Any:
    """HDF5 attribute values as plain Python (lists, ints, floats, str)."""
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, bytes):
        return value.decode()
    return value


def _open(path: Path) -> h5py.File:
    if not path.exists():
        raise DemoFileError(f"demonstration file {path} does not exist")
    try:
        return h5py.File(path, "r")
    except OSError as exc:
        raise DemoFileError(f"demonstration file {path} is not a readable HDF5 file "
                            f"(truncated or corrupt?): {exc}") from None


def _agents(f: h5py.File, path: Path) -> tuple[str, ...]:
    """The agent names of the file's ``agents`` attribute, leader first."""
    agents = tuple(str(a) for a in _plain(f.attrs.get("agents", [])))
    if not agents or agents[0] != "leader":
        raise DemoFileError(f"{path}: attribute /agents is {list(agents)!r}, expected the "
                            "leader first and then the followers")
    return agents


def load_demos(path: str | os.PathLike) -> Demonstrations:
    """Read and validate a demonstration file; errors name the file and the HDF5 path."""
    path = Path(path)
    with _open(path) as f:
        fmt = f.attrs.get("format")
        if fmt != FORMAT:
            raise DemoFileError(f"{path}: attribute /format is {fmt!r}, expected {FORMAT!r}")
        version = _plain(f.attrs.get("format_version"))
        if version != FORMAT_VERSION:
            raise DemoFileError(f"{path}: attribute /format_version is {version!r}; this "
                                f"package reads version {FORMAT_VERSION}")
        names = sorted((k for k in f if k.startswith("episode_")), key=lambda k: int(k[8:]))
        if not names:
            raise DemoFileError(f"{path}: no /episode_* groups")
        agents = _agents(f, path)
        cols: dict[str, dict[str, list]] = {n: {a: [] for a in agents}
                                            for n in ("obs", "actions", "rewards", "det")}
        ep_ids, returns, success, lengths = [], [], [], []
        for name in names:
            g = f[name]
            arrays = {}
            for key in PER_STEP:
                for agent in agents:
                    hpath = f"/{name}/{key}/{agent}"
                    if hpath not in f:
                        raise DemoFileError(f"{path}: missing dataset {hpath}")
                    try:
                        arrays[key, agent] = f[hpath][()]
                    except OSError as exc:
                        raise DemoFileError(f"{path}: dataset {hpath} cannot be read "
                                            f"(corrupt?): {exc}") from None
            steps = len(arrays["actions", "leader"])
            for agent in agents:
                obs = arrays["observations", agent]
                if obs.shape[0] != steps + 1:
                    raise DemoFileError(f"{path}: /{name}/observations/{agent} has "
                                        f"{obs.shape[0]} rows, expected {steps + 1} (T+1)")
                cols["obs"][agent].append(obs[:-1])
                cols["actions"][agent].append(arrays["actions", agent])
                cols["rewards"][agent].append(arrays["rewards", agent])
                cols["det"][agent].append(arrays["obstacle_detected", agent])
            ep_ids.append(np.full(steps, int(g.attrs["id"])))
            returns.append(np.asarray(g.attrs["returns"], dtype=float))
            success.append(bool(g.attrs["success"]))
            lengths.append(steps)
        attrs = {k: _plain(v) for k, v in f.attrs.items()}
    return Demonstrations(
        path=path,
        obs={a: np.concatenate(cols["obs"][a]) for a in agents},
        actions={a: np.concatenate(cols["actions"][a]).astype(np.int64) for a in agents},
        rewards={a: np.concatenate(cols["rewards"][a]) for a in agents},
        obstacle_detected={a: np.concatenate(cols["det"][a]).astype(bool) for a in agents},
        episode=np.concatenate(ep_ids),
        returns=np.array(returns),
        success=np.array(success),
        lengths=np.array(lengths),
        attrs=attrs,
    )


def _channels(d: Demonstrations) -> dict:
    """Each agent's observation fields, and the depth channels where the file has them: the
    3-D task's e_z (mean |e_z|, m) and the vehicles' depth range over every episode (the
    ``attitudes`` of the 6-DOF model)."""
    spaces = json.loads(d.attrs["observation_spaces"])
    out = {}
    with h5py.File(d.path, "r") as f:
        for agent in d.agents:
            fields = spaces[agent]["fields"]
            info = {"fields": fields}
            if "e_z" in fields:
                info["mean_abs_e_z"] = float(np.abs(d.obs[agent][:, fields.index("e_z")]).mean())
            depths = [f[name]["attitudes"][agent][:, 0] for name in f
                      if name.startswith("episode_") and "attitudes" in f[name]]
            if depths:
                depth = np.concatenate(depths)
                info["depth_m"] = [float(depth.min()), float(depth.max())]
            out[agent] = info
    return out


def inspect(path: str | os.PathLike) -> dict:
    """Summary of a demonstration file (what ``auvpaper demos inspect`` prints)."""
    d = load_demos(path)
    return {
        "file": str(d.path),
        "episodes": len(d.lengths),
        "steps": int(d.lengths.sum()),
        "agents": {
            a: {
                "mean_return": float(d.returns[:, k].mean()),
                "std_return": float(d.returns[:, k].std()),
                "obstacle_share": float(d.obstacle_detected[a].mean()),
            }
            for k, a in enumerate(d.agents)
        },
        "success_rate": float(d.success.mean()),
        "channels": _channels(d),
        "attrs": {k: v for k, v in d.attrs.items() if k in (
            "selection", "seed", "config_sha256", "git_commit", "package_version",
            "greedy", *(f"{a}_checkpoint_episode" for a in d.agents))},
    }
