"""Sensor and communication perturbations (SPEC §12): each does what it says and nothing else."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from auvpaper.config import ConfigError, deep_merge, from_dict, load_config
from auvpaper.env import FormationBatch
from auvpaper.sim import noise
from auvpaper.sim.sensors import (
    add_range_noise,
    sector_distances,
    sector_distances_bruteforce,
    sector_distances_dropout,
)
from conftest import CALM

RAYS, SPAN, SECTORS, RANGE = 600, 2 * math.pi / 3, 6, 25.0
# an obstacle 13.5 m ahead of the leader's start, on the route
AHEAD = {"tasks": {"ahead": {"obstacles": [[30.0, 0.0, 1.5], [40.0, 6.0, 1.5]]}}}


def env_config(**extra):
    """A perturbed world derived from the default study (checked as such: its perturbation
    need not be among the study's sweep values)."""
    return from_dict(deep_merge(load_config().merged, deep_merge(deep_merge(CALM, AHEAD), extra)),
                     source="perturbed world", study=False)


def key(seed, stream=noise.RAY_DROPOUT):
    """A step's key as numba wants it back (uint64, not a Python int)."""
    return np.uint64(noise.draw_key(seed, stream, 0, 0))


def dropped_mask(key, p):
    return np.array([noise.uniform_at(np.uint64(key), j) < p for j in range(RAYS)])


def test_draws_are_uniform_and_gaussian():
    keys = [key(s, noise.RANGE_NOISE) for s in range(200)]
    u = np.array([noise.uniform_at(k, j) for k in keys for j in range(50)])
    g = np.array([noise.gaussian_at(k, j) for k in keys for j in range(50)])
    assert 0 <= u.min() and u.max() < 1 and abs(u.mean() - 0.5) < 0.01
    assert abs(g.mean()) < 0.03 and abs(g.std() - 1.0) < 0.03
    # streams, steps and agents give different keys
    keys = {noise.draw_key(1, s, t, a) for s in (1, 2, 3) for t in (0, 1) for a in (0, 1)}
    assert len(keys) == 12


@settings(max_examples=200, deadline=None)
@given(px=st.floats(-10, 10), py=st.floats(-10, 10), psi=st.floats(-7, 7),
       obstacles=st.lists(st.tuples(st.floats(-40, 40), st.floats(-40, 40), st.floats(0.2, 6.0)),
                          max_size=6),
       seed=st.integers(0, 2**62), p=st.sampled_from([0.0, 0.1, 0.5, 0.9]))
def test_dropout_equals_casting_the_rays_that_were_not_dropped(px, py, psi, obstacles, seed, p):
    obstacles = np.array(obstacles, float).reshape(-1, 3)
    got = np.empty(SECTORS)
    sector_distances_dropout(px, py, psi, obstacles, RAYS, SPAN, SECTORS, RANGE, key(seed), p,
                             got)
    ref = sector_distances_bruteforce(px, py, psi, obstacles, RAYS, SPAN, SECTORS, RANGE,
                                      dropped=dropped_mask(key(seed), p))
    np.testing.assert_allclose(got, ref, rtol=0, atol=1e-9)
    if p == 0.0:
        clean = np.empty(SECTORS)
        sector_distances(px, py, psi, obstacles, RAYS, SPAN, SECTORS, RANGE, clean)
        np.testing.assert_allclose(got, clean, rtol=0, atol=1e-9)


def test_dropout_fraction_matches_the_configured_probability():
    for p in (0.05, 0.2):
        frac = np.mean([dropped_mask(key(s), p)
                        for s in range(100)])
        assert abs(frac - p) < 4 * math.sqrt(p * (1 - p) / (100 * RAYS)), (p, frac)
    # a small far obstacle hit by n rays goes unseen when all n are dropped: p ** n
    obstacle = np.array([[24.0, 0.0, 0.1]])
    n_hit = sum(sector_distances_bruteforce(0, 0, 0, obstacle, RAYS, SPAN, SECTORS, RANGE,
                                            dropped=np.arange(RAYS) != j).min() < RANGE
                for j in range(RAYS))
    assert n_hit == 2  # rays 299 and 300, either side of the bearing
    p, trials = 0.5, 4000
    out = np.empty(SECTORS)
    unseen = 0
    for s in range(trials):
        sector_distances_dropout(0, 0, 0, obstacle, RAYS, SPAN, SECTORS, RANGE,
                                 key(s), p, out)
        unseen += bool(np.all(out == RANGE))
    expect = p ** n_hit
    assert abs(unseen / trials - expect) < 4 * math.sqrt(expect * (1 - expect) / trials)


def test_range_noise_is_clipped_to_the_sensor_range():
    out = np.array([0.1, 24.9, 12.0, 0.0, 25.0, 5.0])
    add_range_noise(out, key(0, noise.RANGE_NOISE), 5.0, RANGE)
    assert out.min() >= 0.0 and out.max() <= RANGE


def _paired(over, steps=60, rows=400, task="ahead"):
    """Clean and perturbed environments on the same episodes and open-loop actions."""
    clean = FormationBatch(rows, task=task, config=env_config())
    pert = FormationBatch(rows, task=task, config=env_config(**over))
    rng = np.random.default_rng(0)
    outs = [(clean.reset(seed=3), pert.reset(seed=3))]
    for _ in range(steps):
        a_l, a_f = rng.integers(0, 5, rows), rng.integers(0, 10, rows)
        outs.append((clean.step(a_l, a_f), pert.step(a_l, a_f)))
    return outs


def _same_world(outs, exempt=()):
    """Everything but the observation (and the exempt fields) is unchanged."""
    for c, p in outs:
        for name in ("position", "heading", "reward", "terminated", "truncated", "success",
                     "reason", "tracking_error", "clearance", "active"):
            np.testing.assert_array_equal(getattr(c, name), getattr(p, name), err_msg=name)
        for name in ("received",):
            if name not in exempt:
                np.testing.assert_array_equal(getattr(c, name), getattr(p, name), err_msg=name)


def test_range_noise_sigma_is_measured_and_changes_only_the_sector_readings():
    sigma = 0.5
    outs = _paired({"sensors": {"range_noise_sigma": sigma}}, steps=5)
    c, p = outs[0]  # at the start: one sector sees the obstacle at 13.5 m in every row
    seen = (c.obs[..., 2:] > 4 * sigma) & (c.obs[..., 2:] < RANGE - 4 * sigma)
    assert seen.sum() >= 400
    err = (p.obs[..., 2:] - c.obs[..., 2:])[seen]
    assert abs(err.std() - sigma) < 0.05 * sigma and abs(err.mean()) < 0.05
    for c, p in outs:
        np.testing.assert_array_equal(c.obs[..., :2], p.obs[..., :2])
        assert p.obs[..., 2:].min() >= 0 and p.obs[..., 2:].max() <= RANGE
    _same_world(outs)


def test_ray_dropout_only_lengthens_readings_and_changes_nothing_else():
    outs = _paired({"sensors": {"ray_dropout": 0.9}}, steps=5)
    c, p = outs[0]
    assert np.all(p.obs[..., 2:] >= c.obs[..., 2:] - 1e-12)
    assert np.any(p.obs[..., 2:] > c.obs[..., 2:] + 0.01)  # at 90 % some hits come from far rays
    _same_world(outs)


@pytest.mark.parametrize("delay", [0.0, 0.6])
def test_packet_loss_keeps_the_last_received_position_in_about_p_of_the_steps(delay):
    p_loss = 0.3
    outs = _paired({"world": {"packet_loss": p_loss, "delay_s": delay}}, steps=40, rows=200)
    ref = _paired({"world": {"delay_s": delay}}, steps=40, rows=200)  # same delay, no loss
    stale = fresh = 0
    for k in range(1, len(outs)):
        (_, p), (_, prev), (_, r) = outs[k], outs[k - 1], ref[k]
        rows = p.active
        lost = np.all(p.received[:, 0] == prev.received[:, 0], axis=1) & rows
        got = np.all(p.received[:, 0] == r.received[:, 0], axis=1) & rows
        assert np.all(lost | got | ~rows)  # either the last one kept or the (delayed) new one
        stale += lost.sum()
        fresh += (got & ~lost).sum()
    rate = stale / (stale + fresh)
    assert abs(rate - p_loss) < 4 * math.sqrt(p_loss * (1 - p_loss) / (stale + fresh)), rate
    np.testing.assert_array_equal(outs[0][1].received, ref[0][1].received)
    _same_world(ref, exempt=("received",))  # a delay alone changes no judgement
    _same_world(outs, exempt=("received",))  # nor does the loss


def test_perturbation_keys_obey_their_schema():
    for over, key in [({"sensors": {"ray_dropout": 1.5}}, "sensors.ray_dropout"),
                      ({"sensors": {"range_noise_sigma": -0.1}}, "sensors.range_noise_sigma"),
                      ({"world": {"packet_loss": -0.2}}, "world.packet_loss")]:
        with pytest.raises(ConfigError, match=key):
            load_config(overrides=over)
