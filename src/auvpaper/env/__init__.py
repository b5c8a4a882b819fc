"""The leader-follower formation environment: its batched core, the PettingZoo view, and a
digest of its episodes for comparing two checkouts (``auvpaper.env.digest``)."""

from auvpaper.env.batch import AGENTS, FormationBatch, StepOutput
from auvpaper.env.pettingzoo_env import FormationParallelEnv, aec_env, parallel_env

__all__ = ["AGENTS", "FormationBatch", "FormationParallelEnv", "StepOutput", "aec_env",
           "parallel_env"]
