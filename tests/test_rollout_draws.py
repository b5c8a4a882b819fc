"""The action draws of a rollout (rl.rollout.TorchRand) are torch.rand's, draw for draw, without
torch: the evaluation's episodes stay those of the torch generator they were drawn from."""

import numpy as np
import pytest
import torch

from auvpaper.rl.rollout import ACTIONS, TorchRand
from auvpaper.sim.current import episode_seed


@pytest.mark.parametrize("seed", [0, 1, 5489, 2**31 - 1, 2**32 - 1, 2**32, 2**40 + 7,
                                  int(episode_seed(4000, 3, ACTIONS))])
def test_torch_rand_is_drawn_the_same_without_torch(seed):
    mine = TorchRand(seed)
    g = torch.Generator().manual_seed(seed)
    for shape in [(1,), (64, 2, 16), (3, 4, 1), (64, 4, 128), (7,)]:  # consecutive blocks
        expected = torch.rand(shape, generator=g).numpy()
        drawn = mine.rand(shape)
        assert drawn.dtype == np.float32 and drawn.shape == shape
        np.testing.assert_array_equal(drawn, expected)
