"""Expert selection: ranking snapshots and choosing the (leader, follower) pair jointly."""

import numpy as np
import pandas as pd
import pytest

from auvpaper.rl.expert_selection import choose_pair, miss, rank_candidates

TABLE = pd.DataFrame({"checkpoint_episode": [250, 500, 750, 1000],
                      "mean_return": [150.0, 181.0, 195.0, 190.0]})


def test_rank_optimal_is_highest_return_first():
    assert rank_candidates(TABLE, "optimal", 200.0) == [750, 1000, 500, 250]


def test_rank_suboptimal_is_nearest_to_target_first():
    assert rank_candidates(TABLE, "suboptimal", 180.0) == [500, 1000, 750, 250]


def test_miss_ignores_beating_the_optimal_target_but_not_the_suboptimal_one():
    assert miss(np.array([210.0, 190.0]), (200.0, 200.0), "optimal") == pytest.approx(0.05)
    assert miss(np.array([190.0, 165.0]), (180.0, 150.0), "suboptimal") == pytest.approx(
        10 / 180 + 15 / 150)


def test_choose_pair_uses_the_joint_rollout_not_the_single_agent_ranks():
    # The best follower alone (20) does poorly with every leader; follower 30 pairs well with
    # leader 2, which is only the second-ranked leader.
    joint = {(1, 20): (200, 170), (1, 30): (200, 180), (2, 20): (198, 175), (2, 30): (199, 194)}
    seen = []

    def evaluate(pair):
        seen.append(pair)
        return np.array(joint[pair], dtype=float)

    ranked = {"leader": [1, 2, 3], "follower": [20, 30, 40]}
    assert choose_pair(ranked, evaluate, (200.0, 200.0), "optimal", 2) == (2, 30)
    assert sorted(seen) == sorted(joint)  # exactly the top 2 x top 2 pairs were rolled out


def test_stacked_policies_rolled_out_together_play_what_each_plays_alone(config):
    """rollout_runs (expert selection's and evaluation's one batch of policies): arg-max or
    sampled, each stacked run's episodes are those of its policy rolled out alone (each run
    draws its actions from its own generator)."""
    import torch

    from auvpaper.rl.policy import build_policy, policy_from_state
    from auvpaper.rl.rollout import rollout, rollout_runs
    from auvpaper.rl.stacking import stack_runs

    states = [build_policy(config, generator=torch.Generator().manual_seed(s)).state_dict()
              for s in (1, 2, 3)]
    stacked = policy_from_state(config, stack_runs(states), "test", runs=3)
    for greedy in (True, False):
        together = rollout_runs(config, stacked, 3, 5, seed=7, greedy=greedy, num_envs=2)
        for state, eps in zip(states, together, strict=True):
            alone = rollout(config, policy_from_state(config, state, "test"), 5, seed=7,
                            greedy=greedy, num_envs=2)
            assert [e.seed for e in eps] == [e.seed for e in alone]
            assert [e.length for e in eps] == [e.length for e in alone]
            np.testing.assert_array_equal([e.returns for e in eps], [e.returns for e in alone])
