"""The leader-follower formation environment: batched core and PettingZoo view."""

from auvpaper.env.batch import AGENTS, FormationBatch, StepOutput
from auvpaper.env.pettingzoo_env import FormationParallelEnv, aec_env, parallel_env

__all__ = ["AGENTS", "FormationBatch", "FormationParallelEnv", "StepOutput", "aec_env",
           "parallel_env"]
