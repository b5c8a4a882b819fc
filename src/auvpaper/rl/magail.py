"""MAGAIL (paper Algorithm 1): IPPO on the discriminators' rewards instead of the task's.

Per episode of experience (so per rollout: ``updates_per_episode`` x episodes finished in it),
for each run of a group (stacked like the policies, see ``auvpaper.rl.train``), each AUV's
discriminator (one per agent of the formation) takes ``updates_per_episode`` Adam steps on
``batch_size`` policy pairs from the rollout and ``batch_size`` expert pairs (balanced or uniform
sampling); then the rollout's pairs are scored with r = -log(1 - D) (or the other
``magail.reward_form``) and the same PPO as the experts updates the policies. The
evaluation rewards are never used for training: they are only logged, beside the diagnostics
(``discriminator.csv``: loss, accuracy on expert and on policy pairs, mean reward, and the
correlation of discriminator-reward returns with evaluation-reward returns over the last 100
episodes, which shows whether D tracks the task).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import torch

from auvpaper.config import Config
from auvpaper.data.demos import Demonstrations
from auvpaper.env.equations import observation_scale
from auvpaper.io import write_csv
from auvpaper.rl import checkpoint as ckpt
from auvpaper.rl import discriminator
from auvpaper.rl.discriminator import Discriminators, ExpertSampler, gail_reward
from auvpaper.rl.networks import resolve_device
from auvpaper.rl.optim import StackedAdam
from auvpaper.rl.policy import num_actions as policy_num_actions
from auvpaper.rl.policy import obs_size as policy_obs_size
from auvpaper.rl.precision import resolve_matmul
from auvpaper.rl.stacking import run_state, stack_runs
from auvpaper.rl.train import RewardHook, Rollout

DIAGNOSTIC_COLUMNS = ["update", "episodes", "agent", "loss", "accuracy_expert",
                      "accuracy_policy", "mean_reward", "return_correlation"]


DISCRIMINATOR_SEED_OFFSET = 7919  # a run's discriminators draw from Generator(seed + this): a
# stream of their own, apart from the policy's Generator(seed) (any fixed offset would do)


class MagailHook(RewardHook):
    """Trains each run's discriminators on its rollout pairs and returns their rewards.

    The discriminators of the K runs of a group are stacked like their policies; run j samples
    its expert pairs from its own demonstrations ``demos[j]`` with its own generator.
    """

    def __init__(self, config: Config, demos: list[Demonstrations], sampling: str,
                 seeds: list[int], num_envs: int) -> None:
        if len(demos) != len(seeds):
            raise ValueError(f"{len(seeds)} MAGAIL runs but {len(demos)} demonstration sets")
        self.agents = config.agents
        for d in demos:
            if d.agents != self.agents:
                raise ValueError(f"{d.path} demonstrates agents {d.agents}, but the config's "
                                 f"formation has {self.agents} (config key formation)")
        self.settings = config.magail.discriminator  # config key magail.discriminator
        self.matmul = resolve_matmul(config.training.matmul,
                                     resolve_device(config.training.device).type)
        self.reward_args = config.magail.reward_form, config.magail.reward_epsilon
        self.runs = len(seeds)
        self.seeds = list(seeds)
        obs_size = policy_obs_size(config)
        num_actions, a_n = policy_num_actions(config), len(self.agents)
        self.generators = [torch.Generator().manual_seed(s + DISCRIMINATOR_SEED_OFFSET)
                           for s in seeds]
        singles = [Discriminators(obs_size, num_actions, self.settings.hidden,
                                  generator=g).state_dict() for g in self.generators]
        self.disc = Discriminators(obs_size, num_actions * self.runs, self.settings.hidden)
        self.disc.load_state_dict(stack_runs(singles, a_n))
        self.opt = StackedAdam(self.disc.parameters(), self.runs, self.settings.learning_rate,
                               betas=self.settings.adam_betas, eps=1e-8,  # torch's Adam default
                               agents=a_n)
        scale = observation_scale(config)
        self.samplers = [ExpertSampler(d, scale, sampling, g)
                         for d, g in zip(demos, self.generators, strict=True)]
        self.num_envs = num_envs
        self.running = np.zeros((self.runs, num_envs, a_n, 2))  # (K, N, A, [D, eval return])
        # per run, one row per finished episode: [d_0, e_0, d_1, e_1, ...] (agent 0 the leader)
        self.finished: list[list[list[float]]] = [[] for _ in seeds]
        self.rows: list[list[list]] = [[] for _ in seeds]
        self.updates = [0] * self.runs

    def rewards(self, rollout: Rollout) -> torch.Tensor:
        s = self.settings
        a_n = rollout.actions.shape[0] // self.runs
        counts = [s.updates_per_episode * max(1, e) if t else 0
                  for e, t in zip(rollout.episodes, rollout.training, strict=True)]
        stats = discriminator.update(self.disc, self.opt, rollout.obs, rollout.actions, counts,
                                     self.generators, self.samplers, s.batch_size,
                                     self.matmul)
        reward = gail_reward(self.disc.logits(rollout.obs, rollout.actions), *self.reward_args)
        for j in range(self.runs):
            if not rollout.training[j]:
                continue
            self.updates[j] += counts[j]
            self._track_returns(j, reward[j * a_n:(j + 1) * a_n],
                                rollout.env_rewards[j * a_n:(j + 1) * a_n],
                                rollout.ended[:, j * self.num_envs:(j + 1) * self.num_envs],
                                rollout.steps)
            corr = self._correlation(j)
            for k, agent in enumerate(self.agents):
                r = j * a_n + k
                self.rows[j].append([self.updates[j], len(self.finished[j]), agent,
                                     float(stats[r, 0]), float(stats[r, 1]), float(stats[r, 2]),
                                     float(reward[r].mean()), corr[k]])
        return reward

    def _track_returns(self, j: int, reward, env_rewards, ended: np.ndarray,
                       t_steps: int) -> None:
        n, a_n = self.num_envs, len(self.agents)
        d = reward.reshape(a_n, t_steps, n).cpu().numpy()
        e = env_rewards.reshape(a_n, t_steps, n).cpu().numpy()
        running = self.running[j]
        for t in range(t_steps):
            running[:, :, 0] += d[:, t].T
            running[:, :, 1] += e[:, t].T
            for i in np.flatnonzero(ended[t]):
                self.finished[j].append(running[i].reshape(-1).tolist())
                running[i] = 0.0

    def _correlation(self, j: int) -> list[float]:
        recent = np.array(self.finished[j][-100:])
        if len(recent) < 3:
            return [float("nan")] * len(self.agents)
        out = []
        for k in range(len(self.agents)):
            x, y = recent[:, 2 * k], recent[:, 2 * k + 1]
            ok = x.std() > 0 and y.std() > 0
            out.append(float(np.corrcoef(x, y)[0, 1]) if ok else float("nan"))
        return out

    def run_state(self, run: int) -> dict:
        return {"disc": run_state(self.disc.state_dict(), self.runs, run, len(self.agents)),
                "opt": self.opt.run_state(run),
                "generator": self.generators[run].get_state(),
                "running": torch.from_numpy(self.running[run].copy()),
                "finished": torch.tensor(self.finished[run], dtype=torch.float64).reshape(
                    -1, 2 * len(self.agents)),
                "rows": [r[:2] + [self.agents.index(r[2])] + r[3:] for r in self.rows[run]],
                "updates": self.updates[run]}

    def load_run_state(self, run: int, state: dict) -> None:
        if not state:
            return
        group, a_n = self.disc.state_dict(), len(self.agents)
        self.disc.load_state_dict(stack_runs([state["disc"] if i == run else
                                              run_state(group, self.runs, i, a_n)
                                              for i in range(self.runs)], a_n))
        self.opt.load_run_state(run, state["opt"])
        self.generators[run].set_state(state["generator"])
        self.running[run] = state["running"].numpy()
        self.finished[run] = state["finished"].tolist()
        self.rows[run] = [r[:2] + [self.agents[r[2]]] + r[3:] for r in state["rows"]]
        self.updates[run] = int(state["updates"])

    def write(self, run: int, out_dir: Path) -> None:
        write_csv(pd.DataFrame(self.rows[run], columns=DIAGNOSTIC_COLUMNS),
                  Path(out_dir) / "discriminator.csv")
        ckpt.save(Path(out_dir) / "discriminator.pt",
                  {"discriminator": run_state(self.disc.state_dict(), self.runs, run,
                                              len(self.agents))})
