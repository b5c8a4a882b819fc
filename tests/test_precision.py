"""training.matmul: the CPU's bf16 features, the fallback to fp32 without them, and the bf16
discriminator update against the fp32 kernel's."""

import logging

import numpy as np
import pytest
import torch

from auvpaper.rl import discriminator
from auvpaper.rl.discriminator import Discriminators, Minibatches
from auvpaper.rl.optim import StackedAdam
from auvpaper.rl.precision import BF16_FEATURES, bf16_features, resolve_matmul


def _cpuinfo(tmp_path, flags: str):
    path = tmp_path / "cpuinfo"
    path.write_text(f"processor : 0\nflags : {flags}\n")
    return path


@pytest.mark.parametrize("flags, found", [("fpu avx512f avx512_bf16 amx_bf16", ["amx_bf16",
                                                                             "avx512_bf16"]),
                                          ("fpu avx2", [])])
def test_bf16_features_are_read_from_the_cpus_flags(tmp_path, flags, found):
    assert bf16_features(_cpuinfo(tmp_path, flags)) == found
    assert bf16_features(tmp_path / "missing") == []  # no such file (not Linux): none found


def test_bf16_falls_back_to_fp32_without_the_hardware_and_says_what_it_looked_for(
        tmp_path, caplog):
    """A CPU without amx_bf16 or avx512_bf16 (an AVX2-only AMD EPYC) never gets bf16: torch
    would emulate it, 25-50x slower. The log line names the features it looked for."""
    with caplog.at_level(logging.INFO, logger="auvpaper.rl.precision"):
        assert resolve_matmul("bf16", "cpu", _cpuinfo(tmp_path, "fpu avx2 fma")) == "fp32"
    assert all(f in caplog.text for f in BF16_FEATURES) and "fp32" in caplog.text
    caplog.clear()
    with caplog.at_level(logging.INFO, logger="auvpaper.rl.precision"):
        assert resolve_matmul("bf16", "cpu", _cpuinfo(tmp_path, "avx2 avx512_bf16")) == "bf16"
    assert "avx512_bf16" in caplog.text and "amx_bf16" not in caplog.text
    assert resolve_matmul("fp32", "cpu", _cpuinfo(tmp_path, "amx_bf16")) == "fp32"
    assert resolve_matmul("bf16", "cuda", tmp_path / "missing") == "bf16"
    with pytest.raises(ValueError, match="training.matmul.*'fp16'"):
        resolve_matmul("fp16")


def test_bad_matmul_is_a_config_error_naming_the_key():
    from auvpaper.config import ConfigError, load_config

    with pytest.raises(ConfigError, match="training.matmul.*'fp16'"):
        load_config(overrides={"training": {"matmul": "fp16"}})


def _one_update(matmul: str, runs: int = 2, agents: int = 2, pairs: int = 64, batch: int = 32,
                steps: tuple[int, ...] = (3, 2)):
    """One rollout's discriminator steps on random pairs (runs making different numbers of
    steps); the stacked discriminators' parameters after them and the diagnostics."""
    g = torch.Generator().manual_seed(0)
    disc = Discriminators(6, (3, 5) * runs, (32, 32), generator=g)
    opt = StackedAdam(disc.parameters(), runs, 1e-3, agents=agents)
    obs = torch.randn(runs * agents, pairs, 6, generator=g)
    actions = torch.randint(0, 3, (runs * agents, pairs), generator=g)
    u = max(steps)
    batches = Minibatches(torch.randint(pairs, (runs * agents, u, batch), generator=g),
                          torch.randn(runs * agents, u, batch, 6, generator=g),
                          torch.randint(0, 3, (runs * agents, u, batch), generator=g))
    real = discriminator.minibatch_pairs
    discriminator.minibatch_pairs = lambda *args: batches  # the same pairs for both precisions
    try:
        stats = discriminator.update(disc, opt, obs, actions, list(steps), [], [], batch, matmul)
    finally:
        discriminator.minibatch_pairs = real
    return [p.detach().clone() for p in disc.parameters()], stats


def test_bf16_update_is_mixed_precision_of_the_fp32_one():
    """bf16 products (any CPU: torch emulates them where the hardware lacks bf16; this test is
    small) change the update by bf16's rounding, not by another algorithm: after the same steps
    each parameter moved the same way as with the fp32 kernel (cosine > 0.95; Adam's normalised
    steps turn the rounding of tiny gradients into whole steps, so not element by element),
    not bit for bit; the parameters stay fp32, and a run making no step is left as it was."""
    fp32, stats32 = _one_update("fp32")
    bf16, stats16 = _one_update("bf16")
    start, _ = _one_update("fp32", steps=(0, 0))  # the initial parameters
    for a, b, p0 in zip(fp32, bf16, start, strict=True):
        assert b.dtype == torch.float32
        da, db = (a - p0).flatten(), (b - p0).flatten()
        assert float(da @ db / (da.norm() * db.norm())) > 0.95
    assert any(not torch.equal(a, b) for a, b in zip(fp32, bf16, strict=True))
    # the loss to 2 %; an accuracy may differ by a pair or two whose logit is near 0
    np.testing.assert_allclose(stats16.numpy(), stats32.numpy(), rtol=0.02, atol=0.07)
    idle, _ = _one_update("bf16", steps=(3, 0))
    for p, p0 in zip(idle, start, strict=True):  # rows (run, agent): run 1 is rows 2 and 3
        assert torch.equal(p[2:], p0[2:]) and not torch.equal(p[:2], p0[:2])
