"""MAGAIL pieces: the discriminator, its reward, the balanced sampler; BC on a tiny demo set."""

import math
from pathlib import Path

import numpy as np
import pytest
import torch
import torch.nn.functional as F

from auvpaper.config import ConfigError, load_config
from auvpaper.data.demos import DemoFileError, Demonstrations
from auvpaper.rl.bc import accuracy, fit_epoch
from auvpaper.rl.discriminator import REWARD_FORMS, Discriminators, ExpertSampler, gail_reward
from auvpaper.rl.networks import ActorCritic
from auvpaper.rl.precision import bf16_features

SCALE = np.ones((2, 8))


def fake_demos(n=400, detected_share=0.2, seed=0):
    rng = np.random.default_rng(seed)
    obs, actions, det = {}, {}, {}
    for k, agent in enumerate(("leader", "follower")):
        o = rng.uniform(0, 1, (n, 8))
        o[:, 2] = rng.uniform(0.3, 1.0, n)  # sector 3: nothing near ...
        flag = np.arange(n) < int(detected_share * n)
        o[flag, 2] = 0.2  # a sector reads less than the range
        obs[agent], det[agent] = o, flag
        actions[agent] = (o[:, 0] * (5 if k == 0 else 10)).astype(np.int64)
    return Demonstrations(path=Path("fake.h5"), obs=obs, actions=actions,
                          rewards={a: np.zeros(n) for a in obs}, obstacle_detected=det,
                          episode=np.zeros(n, int), returns=np.zeros((1, 2)),
                          success=np.ones(1, bool), lengths=np.array([n]), attrs={})


def test_reward_is_finite_and_monotone_in_d():
    logits = torch.tensor([-1e4, -50.0, -1.0, 0.0, 1.0, 50.0, 1e4])
    r = gail_reward(logits)
    assert torch.isfinite(r).all() and (r >= 0).all()
    assert (r[1:] >= r[:-1]).all() and (r[2:] > r[1:-1]).all()
    d = torch.sigmoid(torch.tensor([-1.0, 0.0, 2.0]))
    torch.testing.assert_close(gail_reward(torch.tensor([-1.0, 0.0, 2.0])), -torch.log(1 - d))


@pytest.mark.parametrize("form, formula, sign", [
    ("positive", lambda d: -torch.log(1 - d), 1),
    ("negative", lambda d: torch.log(d), -1),
    ("logit", lambda d: torch.log(d) - torch.log(1 - d), 0),
])
def test_each_reward_form_gives_the_formula_it_names(form, formula, sign):
    logits = torch.tensor([-3.0, -1.0, 0.0, 0.5, 2.0], dtype=torch.float64)
    r = gail_reward(logits, form)
    torch.testing.assert_close(r, formula(torch.sigmoid(logits)))
    half = float(gail_reward(torch.zeros(1, dtype=torch.float64), form))  # D = 0.5
    assert half == pytest.approx({1: math.log(2), -1: -math.log(2), 0: 0.0}[sign])
    if sign:  # never below (positive) or above (negative) zero, however far the logit
        wide = gail_reward(torch.tensor([-1e4, -50.0, 50.0, 1e4]), form)
        assert torch.isfinite(wide).all() and (sign * wide >= 0).all()
    assert (r[1:] > r[:-1]).all()  # every form increases with D


def test_reward_epsilon_clips_d_for_every_form():
    eps = 1e-3
    logits = torch.tensor([-100.0, 0.3, 100.0], dtype=torch.float64)
    for form in REWARD_FORMS:
        d = torch.sigmoid(logits).clamp(eps, 1 - eps)
        expected = {"positive": -torch.log(1 - d), "negative": torch.log(d),
                    "logit": torch.log(d) - torch.log(1 - d)}[form]
        torch.testing.assert_close(gail_reward(logits, form, eps), expected)
    torch.testing.assert_close(gail_reward(logits), F.softplus(logits))  # default: no clip


def test_reward_form_is_checked_with_the_config():
    with pytest.raises(ConfigError, match="magail.reward_form"):
        load_config(overrides={"magail": {"reward_form": "exp"}})
    assert load_config().magail.reward_form == "positive"


def test_discriminator_separates_two_pair_sets():
    torch.manual_seed(0)
    disc = Discriminators(8, (5, 10), (64, 64))
    opt = torch.optim.Adam(disc.parameters(), lr=1e-3)
    gen = torch.Generator().manual_seed(0)

    def batch(expert):
        obs = torch.rand(2, 256, 8, generator=gen)
        obs[..., 0] += 0.5 if expert else -0.5  # distinguishable by one feature
        actions = torch.randint(0, 5, (2, 256), generator=gen)
        return obs, actions

    for _ in range(300):
        loss, acc_e, acc_p = disc.loss(*batch(True), *batch(False))
        opt.zero_grad()
        loss.sum().backward()
        opt.step()
    _, acc_e, acc_p = disc.loss(*batch(True), *batch(False))
    assert (acc_e > 0.95).all() and (acc_p > 0.95).all()
    with torch.no_grad():
        r_expert = gail_reward(disc(*batch(True))).mean()
        r_policy = gail_reward(disc(*batch(False))).mean()
    assert r_expert > 5 * r_policy


def test_balanced_sampler_gives_equal_group_counts():
    demos = fake_demos(detected_share=0.1)
    sampler = ExpertSampler(demos, SCALE, "balanced", torch.Generator().manual_seed(1))
    obs, actions, flags = sampler.sample(256)
    assert obs.shape == (2, 256, 8) and actions.shape == (2, 256)
    assert (flags.sum(1) == 128).all()  # half obstacle-detected although only 10 % are
    assert torch.equal(flags, obs[..., 2] < 0.25)
    obs, actions, flags = sampler.sample(256, steps=5)  # five batches in one draw
    assert obs.shape == (2, 5, 256, 8) and actions.shape == (2, 5, 256)
    assert (flags.sum(2) == 128).all() and torch.equal(flags, obs[..., 2] < 0.25)
    uniform = ExpertSampler(demos, SCALE, "uniform", torch.Generator().manual_seed(1))
    _, _, uflags = uniform.sample(2000)
    assert 0.05 < uflags.float().mean() < 0.15


def test_empty_group_names_the_file():
    with pytest.raises(DemoFileError, match="fake.h5.*no obstacle-detected pairs"):
        ExpertSampler(fake_demos(detected_share=0.0), SCALE, "balanced", torch.Generator())
    ExpertSampler(fake_demos(detected_share=0.0), SCALE, "uniform", torch.Generator())


def test_bc_reaches_near_perfect_accuracy_on_a_tiny_deterministic_set():
    torch.manual_seed(0)
    demos = fake_demos(n=300)
    obs = torch.stack([torch.as_tensor(demos.obs[a], dtype=torch.float32)
                       for a in ("leader", "follower")])
    actions = torch.stack([torch.as_tensor(demos.actions[a]) for a in ("leader", "follower")])
    model = ActorCritic(8, (5, 10), (64, 64), "relu")
    opt = torch.optim.Adam(model.parameters(), lr=3e-3)
    gen = torch.Generator().manual_seed(0)
    for _ in range(300):
        fit_epoch(model, opt, obs, actions, 64, gen)
    assert (accuracy(model, obs, actions) > 0.97).all()


def _magail_group(tmp_path, seeds, name, matmul="fp32"):
    """Train MAGAIL seeds ``seeds`` as one group on tiny networks (seed 2 learns from one fake
    demonstration set, seed 5 from another); seed 2's run folder."""
    from auvpaper.config import load_config
    from auvpaper.rl.magail import MagailHook
    from auvpaper.rl.train import RunSpec, train_group
    from conftest import CI_CONFIG

    cfg = load_config(CI_CONFIG, overrides={"training": {"num_envs": 8, "rollout_steps": 16,
                                                         "matmul": matmul},
                                            "networks": {"hidden": [16, 16]},
                                            "magail": {"discriminator": {"hidden": [16, 16]}}})
    demos = {2: fake_demos(seed=0), 5: fake_demos(seed=1)}
    dirs = [tmp_path / name / f"seed{s}" for s in seeds]
    hook = MagailHook(cfg, [demos[s] for s in seeds], "balanced", seeds, 8)
    assert hook.matmul == matmul
    specs = [RunSpec("magail", s, cfg.ppo["paper"], 40, 100) for s in seeds]
    train_group(cfg, specs, dirs, hook=hook)
    return dirs[seeds.index(2)]


def _same_runs(a, b) -> bool:
    """Two run folders hold the same curve, discriminator diagnostics, final policy and
    discriminators, bit for bit (the wall times aside)."""
    import pandas as pd

    for name in ("curve.csv", "discriminator.csv"):
        x, y = pd.read_csv(a / name), pd.read_csv(b / name)
        cols = [c for c in x.columns if c != "wall_s"]
        if not x[cols].equals(y[cols]):
            return False
    for name, key in (("final.pt", "model"), ("discriminator.pt", "discriminator")):
        x, y = torch.load(a / name)[key], torch.load(b / name)[key]
        if not all(torch.equal(x[k], y[k]) for k in x):
            return False
    return True


BF16 = pytest.param("bf16", marks=pytest.mark.skipif(
    not bf16_features(), reason="this CPU has no bf16 product hardware (training.matmul "
    "falls back to fp32)"))


@pytest.mark.parametrize("matmul", ["fp32", BF16])
def test_a_magail_run_is_the_same_alone_and_in_a_group(tmp_path, matmul):
    """Seed 2 alone and beside seed 5 (which learns from other demonstrations): the same curve,
    discriminator diagnostics and final policy, bit for bit, in either product precision."""
    assert _same_runs(_magail_group(tmp_path, [2], "alone", matmul),
                      _magail_group(tmp_path, [5, 2], "pair", matmul))


@BF16.marks[0]
def test_bf16_products_give_the_same_run_twice_and_another_than_fp32(tmp_path):
    """training.matmul: bf16 is deterministic (the same seed twice, bit for bit) and is a
    numerics of its own: its run differs from the fp32 kernel's."""
    once = _magail_group(tmp_path, [2], "once", "bf16")
    assert _same_runs(once, _magail_group(tmp_path, [2], "twice", "bf16"))
    assert not _same_runs(once, _magail_group(tmp_path, [2], "fp32", "fp32"))
