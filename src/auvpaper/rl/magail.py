"""MAGAIL (paper Algorithm 1): IPPO on the discriminators' rewards instead of the task's.

Per episode of experience (so per rollout: ``updates_per_episode`` x episodes finished in it),
each AUV's discriminator takes ``updates_per_episode`` Adam steps on ``batch_size`` policy pairs
from the rollout and ``batch_size`` expert pairs (balanced or uniform sampling); then the rollout's
pairs are scored with r = -log(1 - D) and the same PPO as the experts updates the policies. The
evaluation rewards are never used for training: they are only logged, beside the diagnostics
(``discriminator.csv``: loss, accuracy on expert and on policy pairs, mean reward, and the
correlation of discriminator-reward returns with evaluation-reward returns over the last 100
episodes, which shows whether D tracks the task).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
import torch

from auvpaper.config import Config
from auvpaper.data.demos import Demonstrations
from auvpaper.env.batch import observation_scale
from auvpaper.io import atomic_path
from auvpaper.rl import checkpoint as ckpt
from auvpaper.rl.discriminator import Discriminators, ExpertSampler, gail_reward
from auvpaper.rl.train import RewardHook, Rollout

DIAGNOSTIC_COLUMNS = ["update", "episodes", "agent", "loss", "accuracy_expert",
                      "accuracy_policy", "mean_reward", "return_correlation"]


@dataclass(frozen=True)
class DiscriminatorSettings:
    hidden: tuple[int, ...]
    learning_rate: float
    adam_betas: tuple[float, float]
    updates_per_episode: int
    batch_size: int


def discriminator_settings(config: Config) -> DiscriminatorSettings:
    d = config.magail.discriminator
    return DiscriminatorSettings(d.hidden, d.learning_rate, d.adam_betas, d.updates_per_episode,
                                 d.batch_size)


class MagailHook(RewardHook):
    """Trains the discriminators on each rollout and returns their rewards."""

    def __init__(self, config: Config, demos: Demonstrations, sampling: str, seed: int,
                 num_envs: int) -> None:
        self.settings = discriminator_settings(config)
        obs_size = 2 + config.sensors.sectors
        num_actions = (len(config.actions.leader), len(config.actions.follower))
        torch.manual_seed(seed + 7919)  # the discriminators' own initial weights
        self.disc = Discriminators(obs_size, num_actions, self.settings.hidden)
        self.opt = torch.optim.Adam(self.disc.parameters(), lr=self.settings.learning_rate,
                                    betas=self.settings.adam_betas)
        self.generator = torch.Generator().manual_seed(seed + 104729)
        scale = observation_scale(config)
        self.sampler = ExpertSampler(demos, scale, sampling, self.generator)
        self.running = np.zeros((num_envs, 2, 2))  # (N, agent, [D return, eval return])
        self.finished: list[list[float]] = []  # per episode [d_L, e_L, d_F, e_F]
        self.rows: list[list[float]] = []
        self.updates = 0

    def rewards(self, rollout: Rollout) -> torch.Tensor:
        s = self.settings
        a, m = rollout.actions.shape
        stats = torch.zeros(3, a)
        count = s.updates_per_episode * max(1, rollout.episodes)
        for _ in range(count):
            idx = torch.randint(m, (a, s.batch_size), generator=self.generator)
            rows = torch.arange(a).unsqueeze(1)
            expert_obs, expert_actions, _ = self.sampler.sample(s.batch_size)
            loss, acc_e, acc_p = self.disc.loss(expert_obs, expert_actions,
                                                rollout.obs[rows, idx], rollout.actions[rows, idx])
            self.opt.zero_grad(set_to_none=True)
            loss.sum().backward()
            self.opt.step()
            stats += torch.stack([loss.detach(), acc_e, acc_p])
        stats /= count
        self.updates += count
        with torch.no_grad():
            reward = gail_reward(self.disc(rollout.obs, rollout.actions))
        self._track_returns(reward, rollout)
        corr = self._correlation()
        for k, agent in enumerate(("leader", "follower")):
            self.rows.append([self.updates, len(self.finished), agent, float(stats[0, k]),
                              float(stats[1, k]), float(stats[2, k]), float(reward[k].mean()),
                              corr[k]])
        return reward

    def _track_returns(self, reward: torch.Tensor, rollout: Rollout) -> None:
        t_steps, n = rollout.steps, rollout.num_envs
        d = reward.reshape(2, t_steps, n).cpu().numpy()
        e = rollout.env_rewards.reshape(2, t_steps, n).cpu().numpy()
        for t in range(t_steps):
            self.running[:, :, 0] += d[:, t].T
            self.running[:, :, 1] += e[:, t].T
            for i in np.flatnonzero(rollout.ended[t]):
                self.finished.append(self.running[i].reshape(-1).tolist())
                self.running[i] = 0.0

    def _correlation(self) -> list[float]:
        recent = np.array(self.finished[-100:])
        if len(recent) < 3:
            return [float("nan"), float("nan")]
        out = []
        for k in range(2):
            x, y = recent[:, 2 * k], recent[:, 2 * k + 1]
            ok = x.std() > 0 and y.std() > 0
            out.append(float(np.corrcoef(x, y)[0, 1]) if ok else float("nan"))
        return out

    def state(self) -> dict:
        return {"disc": self.disc.state_dict(), "opt": self.opt.state_dict(),
                "generator": self.generator.get_state(),
                "running": torch.from_numpy(self.running.copy()),
                "finished": torch.tensor(self.finished, dtype=torch.float64).reshape(-1, 4),
                "rows": [r[:2] + [r[2] == "leader"] + r[3:] for r in self.rows],
                "updates": self.updates}

    def load_state(self, state: dict) -> None:
        if not state:
            return
        self.disc.load_state_dict(state["disc"])
        self.opt.load_state_dict(state["opt"])
        self.generator.set_state(state["generator"])
        self.running = state["running"].numpy().copy()
        self.finished = state["finished"].tolist()
        self.rows = [r[:2] + ["leader" if r[2] else "follower"] + r[3:] for r in state["rows"]]
        self.updates = int(state["updates"])

    def write(self, out_dir: Path) -> None:
        with atomic_path(Path(out_dir) / "discriminator.csv") as tmp:
            pd.DataFrame(self.rows, columns=DIAGNOSTIC_COLUMNS).to_csv(
                tmp, index=False, float_format="%.6g")
        ckpt.save(Path(out_dir) / "discriminator.pt", {"discriminator": self.disc.state_dict()})

