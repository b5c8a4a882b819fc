"""IPPO training on the batched environment, with a learning curve, snapshots and resume.

The update schedule is stated per episode of experience, so it means the same for any number of
parallel environments: after each rollout of ``rollout_steps`` x ``num_envs`` pairs, PPO makes
``updates_per_episode`` x (episodes finished in the rollout, at least 1) minibatch updates.

Outputs in ``out_dir``: ``curve.csv`` (one row per finished training episode, evaluation-reward
returns), ``final.pt`` (the final actor-critic), ``snapshots.pt`` (the policy every
``checkpoint_every`` episodes). ``resume.pt`` holds the whole training state at the last
snapshot; a run that finds it continues from there and ends with the same curve as an
uninterrupted run (wall_s aside); it is deleted when the run completes.
"""

from __future__ import annotations

import logging
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
import torch

from auvpaper import __version__
from auvpaper.config import Config, PPOSettings
from auvpaper.env.batch import FormationBatch
from auvpaper.io import atomic_path
from auvpaper.rl import checkpoint as ckpt
from auvpaper.rl import ppo
from auvpaper.rl.networks import ActorCritic, resolve_device

log = logging.getLogger(__name__)

CURVE_COLUMNS = ["run", "seed", "episode", "env_steps", "wall_s", "return_leader",
                 "return_follower", "length", "success"]


@dataclass(frozen=True)
class RunSpec:
    """What one training run is: its name, seed, task, PPO settings and budget."""

    run: str
    seed: int
    ppo: PPOSettings
    episodes: int
    checkpoint_every: int
    task: str = "original"


@dataclass
class Rollout:
    """One rollout as a reward hook sees it: both agents' pairs flattened over (T, N)."""

    obs: torch.Tensor  # (A, T*N, obs) normalised observations o_t
    actions: torch.Tensor  # (A, T*N) actions a_t
    env_rewards: torch.Tensor  # (A, T*N) evaluation rewards
    ended: np.ndarray  # (T, N) the episode ended at step t
    episodes: int  # episodes that finished in this rollout
    steps: int  # T
    num_envs: int  # N


class RewardHook:
    """Where the training rewards come from. The default: the environment's evaluation rewards.

    MAGAIL overrides ``rewards`` with the discriminator's (and trains the discriminator there);
    ``state``/``load_state`` let a hook take part in resume; ``write`` saves its outputs.
    """

    def rewards(self, rollout: Rollout) -> torch.Tensor:
        return rollout.env_rewards

    def state(self) -> dict:
        return {}

    def load_state(self, state: dict) -> None:
        return None

    def write(self, out_dir: Path) -> None:
        return None


class _Progress:
    """A self-overwriting line on a terminal; plain periodic lines in a log file."""

    def __init__(self, total: int, every_s: float, name: str) -> None:
        self.total, self.every_s, self.name = total, every_s, name
        self.tty = sys.stderr.isatty()
        self.last = -1e9

    def __call__(self, done: int, wall: float, recent: np.ndarray, force: bool = False) -> None:
        if done == 0 or (not force and wall - self.last < (0.5 if self.tty else self.every_s)):
            return
        self.last = wall
        mean = recent.mean(axis=0) if len(recent) else np.full(3, np.nan)
        line = (f"{self.name}: {done}/{self.total} episodes, {done / max(wall, 1e-9):.1f} ep/s, "
                f"last 100: leader {mean[0]:.1f}, follower {mean[1]:.1f}, success {mean[2]:.2f}")
        if self.tty:
            print("\r" + line, end="\n" if force else "", file=sys.stderr, flush=True)
        else:
            print(line, file=sys.stderr, flush=True)


def _paths(out_dir: Path) -> dict[str, Path]:
    return {k: out_dir / f for k, f in (("curve", "curve.csv"), ("final", "final.pt"),
                                          ("snapshots", "snapshots.pt"), ("resume", "resume.pt"))}


def train(
    config: Config,
    spec: RunSpec,
    out_dir: str | Path,
    threads: int = 1,
    hook: RewardHook | None = None,
    interrupt_after_snapshots: int | None = None,
) -> pd.DataFrame:
    """Train both AUVs with IPPO; return the learning curve (also written to ``curve.csv``).

    ``interrupt_after_snapshots`` stops the run (raising KeyboardInterrupt) after that many
    snapshots in this call: the resume test uses it.
    """
    torch.set_num_threads(threads)
    hook = hook or RewardHook()
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = _paths(out_dir)
    settings = spec.ppo
    tr = config.training
    device = resolve_device(tr.device)
    n, steps = tr.num_envs, tr.rollout_steps

    torch.manual_seed(spec.seed)
    generator = torch.Generator().manual_seed(spec.seed)
    env = FormationBatch(n, task=spec.task, config=config)
    model = ActorCritic.from_config(config, env.obs_size, env.num_actions).to(device)
    optimizer = ppo.make_optimizer(model, settings)
    out = env.reset(seed=spec.seed)
    obs_now = out.obs_norm
    running = np.zeros((n, 2))
    curve: list[list[float]] = []
    snapshots: list[dict] = []
    env_steps = 0
    elapsed_before = 0.0
    if paths["resume"].exists():
        state = ckpt.load(paths["resume"], required=("model", "optimizer", "env", "run"))
        if state["run"] != spec.run or state["seed"] != spec.seed:
            raise ckpt.CheckpointError(f"{paths['resume']} belongs to run {state['run']!r} "
                                       f"seed {state['seed']}, not {spec.run!r} seed {spec.seed}")
        model.load_state_dict(state["model"])
        optimizer.load_state_dict(state["optimizer"])
        generator.set_state(state["generator"])
        torch.set_rng_state(state["torch_rng"])
        env.set_state(ckpt.from_storable(state["env"]))
        obs_now = state["obs_now"].numpy().copy()
        running = state["running"].numpy().copy()
        curve = state["curve"].tolist()
        snapshots = state["snapshots"]
        env_steps = int(state["env_steps"])
        elapsed_before = float(state["elapsed"])
        hook.load_state(state.get("hook", {}))
        log.info("%s: resumed at %d episodes from %s", spec.run, len(curve), paths["resume"])

    progress = _Progress(spec.episodes, tr.log_every_s, spec.run)
    start = time.perf_counter() - elapsed_before
    snapshots_this_call = 0
    obs_buf = np.zeros((steps, n, 2, env.obs_size), dtype=np.float32)
    next_buf = np.zeros_like(obs_buf)
    act_buf = np.zeros((steps, n, 2), dtype=np.int64)
    logp_buf = np.zeros((steps, n, 2), dtype=np.float32)
    rew_buf = np.zeros((steps, n, 2))
    term_buf = np.zeros((steps, n))
    end_buf = np.zeros((steps, n))

    while len(curve) < spec.episodes:
        finished = 0
        for t in range(steps):
            obs_t = torch.as_tensor(obs_now, dtype=torch.float32, device=device).transpose(0, 1)
            actions, logp = model.act(obs_t, generator=None)
            actions_np = actions.cpu().numpy()
            out = env.step(actions_np[0], actions_np[1])
            obs_buf[t] = obs_now
            next_buf[t] = out.obs_norm  # final observation for rows that just ended
            act_buf[t] = actions_np.T
            logp_buf[t] = logp.cpu().numpy().T
            rew_buf[t] = out.reward
            term_buf[t] = out.terminated
            end_buf[t] = out.done
            running += out.reward
            env_steps += n
            if out.done.any():
                wall = time.perf_counter() - start
                for i in np.flatnonzero(out.done):
                    curve.append([len(curve) + 1, env_steps, wall, running[i, 0], running[i, 1],
                                  int(out.steps[i]), bool(out.success[i])])
                    running[i] = 0.0
                    finished += 1
                obs_now = env.reset_done().obs_norm
            else:
                obs_now = out.obs_norm
        # ---- advantages (both agents at once: tensors (A, T*N, ...))
        with torch.no_grad():
            flat = torch.as_tensor(obs_buf, device=device).permute(2, 0, 1, 3).reshape(
                2, steps * n, -1)
            flat_next = torch.as_tensor(next_buf, device=device).permute(2, 0, 1, 3).reshape(
                2, steps * n, -1)
            values = model.value(flat).reshape(2, steps, n).cpu().numpy()
            next_values = model.value(flat_next).reshape(2, steps, n).cpu().numpy()
        acts = torch.as_tensor(act_buf, device=device).permute(2, 0, 1).reshape(2, -1)
        env_rewards = torch.as_tensor(rew_buf, dtype=torch.float32).permute(2, 0, 1)
        rewards = hook.rewards(Rollout(flat, acts, env_rewards.reshape(2, -1).to(device),
                                       end_buf.copy(), finished, steps, n))
        rewards = rewards.reshape(2, steps, n).cpu().numpy()
        adv = ppo.gae(rewards.transpose(1, 0, 2), values.transpose(1, 0, 2),
                      next_values.transpose(1, 0, 2), term_buf[:, None, :], end_buf[:, None, :],
                      settings.gamma, settings.gae_lambda).transpose(1, 0, 2)  # (A, T, N)
        batch = ppo.Batch(
            obs=flat,
            actions=acts,
            logp=torch.as_tensor(logp_buf, device=device).permute(2, 0, 1).reshape(2, -1),
            advantages=torch.as_tensor(adv.reshape(2, -1), dtype=torch.float32, device=device),
            returns=torch.as_tensor((adv + values).reshape(2, -1), dtype=torch.float32,
                                    device=device),
        )
        if settings.anneal_lr:
            for group in optimizer.param_groups:
                group["lr"] = settings.learning_rate * max(0.0, 1.0 - len(curve) / spec.episodes)
        ppo.update(model, optimizer, batch, settings,
                   settings.updates_per_episode * max(1, finished), generator)
        wall = time.perf_counter() - start
        recent = np.array([row[3:5] + [row[6]] for row in curve[-100:]], dtype=float)
        progress(min(len(curve), spec.episodes), wall, recent)
        # ---- snapshots and the resume state at every checkpoint_every boundary
        due = min(len(curve), spec.episodes) // spec.checkpoint_every
        if due > len(snapshots) and len(curve) < spec.episodes:
            snapshots.append({"episode": len(curve), "env_steps": env_steps,
                              "model": {k: v.detach().cpu().clone()
                                        for k, v in model.state_dict().items()}})
            ckpt.save(paths["resume"], {
                "run": spec.run, "seed": spec.seed, "model": model.state_dict(),
                "optimizer": optimizer.state_dict(), "generator": generator.get_state(),
                "torch_rng": torch.get_rng_state(), "env": ckpt.to_storable(env.get_state()),
                "obs_now": torch.from_numpy(obs_now.copy()),
                "running": torch.from_numpy(running.copy()),
                "curve": torch.tensor(curve, dtype=torch.float64), "snapshots": snapshots,
                "env_steps": env_steps, "elapsed": wall, "hook": hook.state(),
            })
            snapshots_this_call += 1
            if interrupt_after_snapshots is not None and \
                    snapshots_this_call >= interrupt_after_snapshots:
                raise KeyboardInterrupt(f"{spec.run}: stopped after {snapshots_this_call} "
                                        "snapshots (test hook)")

    curve = curve[: spec.episodes]
    wall = time.perf_counter() - start
    progress(len(curve), wall, np.array([r[3:5] + [r[6]] for r in curve[-100:]]), force=True)
    frame = pd.DataFrame(curve, columns=CURVE_COLUMNS[2:])
    frame.insert(0, "seed", spec.seed)
    frame.insert(0, "run", spec.run)
    frame["episode"] = frame["episode"].astype(int)
    frame["env_steps"] = frame["env_steps"].astype(int)
    frame["length"] = frame["length"].astype(int)
    frame["success"] = frame["success"].astype(bool)
    meta = {"run": spec.run, "seed": spec.seed, "task": spec.task, "ppo": spec.ppo.name,
            "episodes": len(frame), "env_steps": env_steps, "wall_s": wall,
            "package_version": __version__, "config_sha256": config.sha256()}
    final_state = {k: v.detach().cpu() for k, v in model.state_dict().items()}
    snapshots = snapshots + [{"episode": len(frame), "env_steps": env_steps,
                              "model": final_state}]
    ckpt.save(paths["snapshots"], {"meta": meta, "snapshots": snapshots})
    ckpt.save(paths["final"], {"meta": meta, "model": final_state})
    hook.write(out_dir)
    with atomic_path(paths["curve"]) as tmp:
        frame.to_csv(tmp, index=False, float_format="%.6g")
    paths["resume"].unlink(missing_ok=True)
    return frame


def load_model(config: Config, path: str | Path, key: str = "model",
               device: str = "cpu") -> ActorCritic:
    """An ActorCritic from a checkpoint's state dict (``final.pt``)."""
    data = ckpt.load(path, required=(key,))
    env_obs = 2 + config.sensors.sectors
    num_actions = (len(config.actions.leader), len(config.actions.follower))
    model = ActorCritic.from_config(config, env_obs, num_actions)
    try:
        model.load_state_dict(data[key])
    except RuntimeError as exc:
        raise ckpt.CheckpointError(f"checkpoint {path} does not fit the configured networks "
                                   f"(config key networks): {exc}") from None
    return model.to(device)

