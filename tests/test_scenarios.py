"""Task layouts from config data (SPEC §2)."""

import numpy as np

from auvpaper.sim.scenarios import task_obstacles


def test_layouts(config):
    original = task_obstacles(config, "original")
    np.testing.assert_allclose(original[:, :2], [[66, -2.5], [80, 20], [118, -20], [132, 2.5]])
    continuous = task_obstacles(config, "continuous")
    np.testing.assert_allclose(continuous[:, 0], [40, 60, 80, 100, 120, 140])
    np.testing.assert_allclose(continuous[:, 1], [-2.5, 2.5] * 3)
    dense = task_obstacles(config, "dense_closure")
    assert len(dense) == 26
    np.testing.assert_allclose(np.hypot(dense[:, 0] - 85, dense[:, 1]), 20.0)


def test_dense_closure_openings_on_the_route(config):
    dense = task_obstacles(config, "dense_closure")
    for x_cross in (65.0, 105.0):
        near = dense[np.abs(dense[:, 0] - x_cross) < 6]
        gap = near[:, 1].max() - near[:, 1].min() if len(near) > 1 else None
        above = near[near[:, 1] > 0][:, 1].min()
        below = near[near[:, 1] < 0][:, 1].max()
        assert above - below > 14.0  # an opening of ~15 m between centres straddles the route
        assert gap is not None
