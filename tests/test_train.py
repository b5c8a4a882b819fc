"""The IPPO training loop: curve format, outputs, threads and exact resume."""

import numpy as np
import pandas as pd
import pytest
import torch

from auvpaper.config import load_config
from auvpaper.rl import checkpoint as ckpt
from auvpaper.rl.policy import load_policy
from auvpaper.rl.train import CURVE_COLUMNS, RunSpec, train, train_group
from conftest import CI_CONFIG


@pytest.fixture(scope="module")
def ci_config():
    return load_config(CI_CONFIG)


def spec(config, episodes=30, every=10, seed=3):
    return RunSpec(run="t", seed=seed, ppo=config.ppo["expert"], episodes=episodes,
                   checkpoint_every=every)


def stop_after(checkpoints):
    """An ``on_checkpoint`` callback that interrupts the group at its n-th resume state, as a
    crash right after that write would."""
    written = []

    def callback(spec):
        written.append(spec)
        if len(written) >= checkpoints:
            raise KeyboardInterrupt(f"stopped after {len(written)} checkpoints")
    return callback


def assert_same_run(a_dir, b_dir):
    """The same curve (wall_s aside), diagnostics and final policy, bit for bit."""
    cols = [c for c in CURVE_COLUMNS if c != "wall_s"]
    pd.testing.assert_frame_equal(pd.read_csv(a_dir / "curve.csv")[cols],
                                  pd.read_csv(b_dir / "curve.csv")[cols])
    pd.testing.assert_frame_equal(pd.read_csv(a_dir / "diagnostics.csv"),
                                  pd.read_csv(b_dir / "diagnostics.csv"))
    a = ckpt.load(a_dir / "final.pt")["model"]
    b = ckpt.load(b_dir / "final.pt")["model"]
    for key in a:
        assert torch.equal(a[key], b[key]), key


@pytest.fixture(scope="module")
def group_config():
    """16 envs x 32 steps (the paper-sized rollout) but small networks: fast, and every
    tensor has the shapes the default study has."""
    return load_config(CI_CONFIG, overrides={"training": {"num_envs": 16, "rollout_steps": 32},
                                             "networks": {"hidden": [16, 16]}})


def test_a_run_is_the_same_alone_and_in_any_group(group_config, tmp_path):
    def group(seeds, name):
        dirs = [tmp_path / name / f"seed{s}" for s in seeds]
        train_group(group_config, [spec(group_config, 120, 60, seed=s) for s in seeds], dirs)
        return dirs[seeds.index(2)]

    alone = group([2], "alone")
    assert_same_run(alone, group([1, 2, 3], "g123"))
    assert_same_run(alone, group([2, 5], "g25"))


def test_an_interrupted_group_resumes_to_the_same_runs(group_config, tmp_path):
    seeds = [1, 2]
    specs = [spec(group_config, 90, 30, seed=s) for s in seeds]
    whole = [tmp_path / "a" / f"seed{s}" for s in seeds]
    train_group(group_config, specs, whole)
    cut = [tmp_path / "b" / f"seed{s}" for s in seeds]
    with pytest.raises(KeyboardInterrupt):
        train_group(group_config, specs, cut, on_checkpoint=stop_after(3))
    assert any((d / "resume.pt").exists() for d in cut)
    train_group(group_config, specs, cut)
    for a, b in zip(whole, cut, strict=True):
        assert_same_run(a, b)
        assert not (b / "resume.pt").exists()


def test_a_group_needs_one_method_and_distinct_seeds(ci_config, tmp_path):
    with pytest.raises(ValueError, match="seeds of one group must differ"):
        train_group(ci_config, [spec(ci_config), spec(ci_config)], [tmp_path / "a", tmp_path / "b"])
    other = RunSpec(run="u", seed=4, ppo=ci_config.ppo["expert"], episodes=30,
                    checkpoint_every=10)
    with pytest.raises(ValueError, match="must share method"):
        train_group(ci_config, [spec(ci_config), other], [tmp_path / "a", tmp_path / "b"])


def test_curve_and_outputs(ci_config, tmp_path):
    curve = train(ci_config, spec(ci_config), tmp_path, threads=1)
    assert list(curve.columns) == CURVE_COLUMNS
    assert curve.episode.tolist() == list(range(1, 31))
    assert (curve.env_steps.diff().dropna() >= 0).all()
    assert pd.read_csv(tmp_path / "curve.csv").shape == curve.shape
    assert torch.get_num_threads() == 1
    snaps = ckpt.load(tmp_path / "snapshots.pt", required=("snapshots", "meta"))
    # a snapshot at the end of the first rollout that reaches each multiple of checkpoint_every
    assert [s["episode"] // 10 for s in snaps["snapshots"]] == [1, 2, 3]
    model = load_policy(ci_config, tmp_path / "final.pt")
    assert model.num_actions == (5, 10)
    assert not (tmp_path / "resume.pt").exists()


def test_interrupted_run_resumes_to_the_same_curve(ci_config, tmp_path):
    whole = train(ci_config, spec(ci_config, 40), tmp_path / "a", threads=1)
    with pytest.raises(KeyboardInterrupt):
        train(ci_config, spec(ci_config, 40), tmp_path / "b", threads=1,
              on_checkpoint=stop_after(2))
    assert (tmp_path / "b" / "resume.pt").exists()
    resumed = train(ci_config, spec(ci_config, 40), tmp_path / "b", threads=1)
    cols = [c for c in CURVE_COLUMNS if c != "wall_s"]
    pd.testing.assert_frame_equal(whole[cols], resumed[cols])
    a = ckpt.load(tmp_path / "a" / "final.pt")["model"]
    b = ckpt.load(tmp_path / "b" / "final.pt")["model"]
    for key in a:
        torch.testing.assert_close(a[key], b[key], rtol=0, atol=0)


def test_resume_state_of_another_run_is_refused(ci_config, tmp_path):
    with pytest.raises(KeyboardInterrupt):
        train(ci_config, spec(ci_config, 30), tmp_path, on_checkpoint=stop_after(1))
    other = RunSpec(run="other", seed=3, ppo=ci_config.ppo["expert"], episodes=30,
                    checkpoint_every=10)
    with pytest.raises(ckpt.CheckpointError, match="belongs to run 't'"):
        train(ci_config, other, tmp_path)


@pytest.mark.skipif(not torch.cuda.is_available(), reason="no CUDA device on this machine")
def test_a_run_trains_on_cuda_when_chosen(tmp_path):
    """training.device: cuda runs the torch reference paths on the GPU; the outputs are the
    same files, their tensors on the CPU."""
    cuda = load_config(CI_CONFIG, overrides={"training": {"device": "cuda"}})
    curve = train(cuda, spec(cuda, 12, 6), tmp_path)
    assert curve.episode.tolist() == list(range(1, 13))
    final = ckpt.load(tmp_path / "final.pt")["model"]
    assert all(v.device.type == "cpu" for v in final.values())
    assert load_policy(cuda, tmp_path / "final.pt").num_actions == (5, 10)


def test_bad_checkpoints_are_named(ci_config, tmp_path):
    with pytest.raises(ckpt.CheckpointError, match="does not exist"):
        load_policy(ci_config, tmp_path / "none.pt")
    bad = tmp_path / "bad.pt"
    bad.write_bytes(b"not a checkpoint")
    with pytest.raises(ckpt.CheckpointError, match="cannot be read"):
        load_policy(ci_config, bad)
    ckpt.save(tmp_path / "empty.pt", {"meta": {}})
    with pytest.raises(ckpt.CheckpointError, match="lacks model"):
        load_policy(ci_config, tmp_path / "empty.pt")


def test_checkpoints_read_without_torch_hold_the_same_arrays(ci_config, tmp_path):
    """ckpt.load_arrays (no torch) reads what torch.load reads, every tensor as a NumPy array of
    its dtype and shape: a trained run's final policy, snapshots and resume state, and a file
    of every storage kind; what is not a checkpoint, or holds another object, is refused."""
    train(ci_config, spec(ci_config, episodes=6, every=3), tmp_path / "run")
    payload = {"f": torch.randn(3, 4), "d": torch.arange(5, dtype=torch.float64),
               "i": torch.arange(6).reshape(2, 3).T, "b": torch.tensor([True, False]),
               "u": ckpt.to_storable({"x": np.array([2**63 + 5], dtype=np.uint64)}),
               "view": torch.arange(10.0)[2:8:2], "n": [1, 2.5, "s", None],
               "h": torch.ones(2).half()}
    ckpt.save(tmp_path / "kinds.pt", payload)
    files = [*sorted((tmp_path / "run").glob("*.pt")), tmp_path / "kinds.pt"]
    assert len(files) >= 3

    def same(a, b):
        if isinstance(a, dict):
            assert list(a) == list(b)
            for k in a:
                same(a[k], b[k])
        elif isinstance(a, (list, tuple)):
            assert type(a) is type(b) and len(a) == len(b)
            for x, y in zip(a, b, strict=True):
                same(x, y)
        elif isinstance(a, torch.Tensor):
            assert isinstance(b, np.ndarray) and b.dtype == a.numpy().dtype
            np.testing.assert_array_equal(b, a.numpy())
        else:
            assert a == b
    for path in files:
        same(ckpt.load(path), ckpt.load_arrays(path))
    assert ckpt.from_storable(ckpt.load_arrays(tmp_path / "kinds.pt"))["u"]["x"][0] == 2**63 + 5
    bad = tmp_path / "bad.pt"
    bad.write_bytes(b"not a checkpoint")
    with pytest.raises(ckpt.CheckpointError, match="bad.pt cannot be read"):
        ckpt.load_arrays(bad)
    torch.save({"m": torch.nn.Linear(2, 2)}, tmp_path / "module.pt")  # not a plain dict
    with pytest.raises(ckpt.CheckpointError, match="module.pt cannot be read.*not allowed"):
        ckpt.load_arrays(tmp_path / "module.pt")
    with pytest.raises(ckpt.CheckpointError, match="lacks model"):
        ckpt.load_arrays(tmp_path / "kinds.pt", required=("model",))


def test_a_checkpoint_under_another_observation_scale_is_refused(ci_config, tmp_path):
    """final.pt records what the policy saw; another observation_scale or action table in the
    config is an error naming both values, for final policies and expert snapshots alike."""
    from auvpaper.config import load_config
    from auvpaper.rl.expert_selection import load_snapshots
    from conftest import CI_CONFIG

    train(ci_config, spec(ci_config, 12, 6), tmp_path)
    assert load_policy(ci_config, tmp_path / "final.pt").num_actions == (5, 10)
    wider = load_config(CI_CONFIG, overrides={"observation_scale": {"angle": 1.0}})
    with pytest.raises(ckpt.CheckpointError, match=r"observation_scale = \[30\.0, 25\.0, 3\.14"):
        load_policy(wider, tmp_path / "final.pt")
    with pytest.raises(ckpt.CheckpointError, match="observation_scale"):
        load_snapshots(tmp_path / "snapshots.pt", wider)
    turned = load_config(CI_CONFIG, overrides={"actions": {"leader": [
        {"name": f"a{i}", "fin1": 0.1 * i, "rotor": -300.0} for i in range(5)]}})
    with pytest.raises(ckpt.CheckpointError, match="actions"):
        load_policy(turned, tmp_path / "final.pt")


def test_next_values_reuse_the_next_steps_values(group_config, tmp_path):
    """GAE's V(o_{t+1}): where an episode went on, the next observation is the next step's
    observation (so its value is reused), and the values computed only for the final and
    last observations agree with the critics run on every next observation."""
    from auvpaper.rl.train import _next_values, _rollout, _start

    specs = [spec(group_config, 50, 50, seed=s) for s in (1, 2)]
    group = _start(group_config, specs, [tmp_path / "a", tmp_path / "b"])
    ended_any = False
    for _ in range(6):  # episodes end early in training: some rows end inside a rollout
        _rollout(group)
        buf = group.buffers
        went_on = buf.ended[:-1] == 0  # (T-1, K*N)
        np.testing.assert_array_equal(buf.next_obs[:-1][went_on], buf.obs[1:][went_on])
        ended_any |= bool(buf.ended[:-1].any())
        with torch.no_grad():
            values = group.model.value(group.stacked(buf.obs)).numpy()
            every = group.model.value(group.stacked(buf.next_obs)).numpy()
        np.testing.assert_allclose(_next_values(group, values), every, rtol=1e-5, atol=1e-5)
    assert ended_any
