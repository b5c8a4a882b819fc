"""The 6-DOF vehicle (``vehicle.model: six_dof``): that it is a vehicle (speed, turns, depth
hold, stability, symmetry, convergence of the step) and that the environment, its views and
the demonstrations run with it while the planar model stays as it was."""

import math

import numpy as np
import pytest

from auvpaper.config import from_dict, load_config, with_model
from auvpaper.config_schema import deep_merge
from auvpaper.env.batch import FormationBatch
from auvpaper.sim import dynamics as dyn
from auvpaper.sim import six_dof as six
from auvpaper.sim.calibration import compare_models

ROTOR = -300.0


@pytest.fixture(scope="module")
def config():
    return load_config()


def _runs(config, rudder, seconds=120.0, dt=None, integrator=dyn.MIDPOINT, rotor=ROTOR,
          s0=None):
    dt = dt or config.sim.dt
    p, sp = dyn.vehicle_params(config.vehicle, dt), six.six_dof_params(config.vehicle, dt)
    n = int(round(seconds / dt))
    u0 = dyn.steady_speed(p, ROTOR)
    cmd, rot = np.full(n, rudder), np.full(n, rotor)
    start = six.initial_state(0, 0, 0, u0, ROTOR, config.vehicle.six_dof.depth) \
        if s0 is None else s0
    planar = dyn.simulate(dyn.initial_state(0, 0, 0, u0, ROTOR), cmd, rot, 1, p, integrator,
                          0.0, 0.0)
    return planar, six.simulate(start, cmd, rot, 1, sp, integrator, 0.0, 0.0)


@pytest.fixture(scope="module")
def compared(config):
    rows, _ = compare_models(config)
    return {r["rudder"]: r for r in rows}


def test_straight_speed_and_turning_radius_beside_the_planar_models(compared):
    straight = compared[0.0]
    assert straight["speed_six_dof"] == pytest.approx(straight["speed_planar"], rel=0.10)
    full = compared[math.pi / 4]
    assert full["radius_m_six_dof"] == pytest.approx(full["radius_m_planar"], rel=0.25)
    for rudder in (0.25, 0.364):  # and at the tables' angles
        assert compared[rudder]["radius_m_six_dof"] == pytest.approx(
            compared[rudder]["radius_m_planar"], rel=0.25)


def test_the_autopilot_holds_depth_and_roll_stays_small_in_a_full_rudder_turn(compared):
    full = compared[math.pi / 4]
    assert full["depth_excursion_m"] < 0.5
    assert full["max_roll_deg"] < 15.0
    assert full["max_roll_deg"] > 0.1  # it does roll: the turn heels the hull


def test_with_no_thrust_and_no_current_the_speed_decays_monotonically(config):
    depth = config.vehicle.six_dof.depth
    p = dyn.vehicle_params(config.vehicle, config.sim.dt)
    s0 = six.initial_state(0, 0, 0, dyn.steady_speed(p, ROTOR), 0.0, depth)
    _, states = _runs(config, 0.0, seconds=60.0, rotor=0.0, s0=s0)
    speed = np.sqrt(states[:, dyn.IU] ** 2 + states[:, dyn.IV] ** 2 + states[:, six.IW] ** 2)
    assert np.all(np.diff(speed) <= 0)
    assert speed[-1] < 0.1 * speed[0]


def test_a_mirrored_rudder_gives_a_mirrored_turn(config):
    _, left = _runs(config, 0.364, seconds=60.0)
    _, right = _runs(config, -0.364, seconds=60.0)
    np.testing.assert_allclose(left[:, dyn.IX], right[:, dyn.IX], atol=1e-9)
    np.testing.assert_allclose(left[:, dyn.IY], -right[:, dyn.IY], atol=1e-9)
    np.testing.assert_allclose(left[:, six.IPHI], -right[:, six.IPHI], atol=1e-9)
    np.testing.assert_allclose(left[:, six.IDEPTH], right[:, six.IDEPTH], atol=1e-9)
    assert left[-1, dyn.IPSI] > 1.0 > -1.0 > right[-1, dyn.IPSI]  # left turns counter-clockwise


@pytest.mark.parametrize("moving", [True, False])
def test_a_roll_or_pitch_offset_returns(config, moving):
    # passive stability (the centre of buoyancy above the CG), at cruise and at rest
    p = dyn.vehicle_params(config.vehicle, config.sim.dt)
    speed, rotor = (dyn.steady_speed(p, ROTOR), ROTOR) if moving else (0.0, 0.0)
    s0 = six.initial_state(0, 0, 0, speed, rotor, config.vehicle.six_dof.depth)
    s0[six.IPHI], s0[six.ITHETA] = 0.3, 0.2
    _, states = _runs(config, 0.0, seconds=120.0, rotor=rotor, s0=s0)
    assert abs(states[-1, six.IPHI]) < 0.01 * 0.3
    assert abs(states[-1, six.ITHETA]) < 0.01 * 0.2


def test_halving_the_step_moves_a_60_s_turn_by_less_than_5_cm(config):
    dt = config.sim.dt
    _, coarse = _runs(config, 0.364, seconds=60.0, dt=dt)
    _, fine = _runs(config, 0.364, seconds=60.0, dt=dt / 2)
    _, reference = _runs(config, 0.364, seconds=60.0, dt=dt / 10, integrator=dyn.RK4)
    for other in (fine, reference):
        assert np.hypot(*(coarse[-1, :2] - other[-1, :2])) < 0.05
        assert abs(coarse[-1, six.IDEPTH] - other[-1, six.IDEPTH]) < 0.05


def test_the_planar_model_ignores_the_six_dof_keys(config):
    # vehicle.model planar: the six_dof section changes nothing (the nominal study's numbers)
    other = from_dict(deep_merge(config.merged, {"vehicle": {"six_dof": {
        "metacentric_height": 0.1, "depth": 20.0, "ixx": 1.0}}}), study=False)
    outs = []
    for cfg in (config, other):
        env = FormationBatch(8, task="dense_closure", config=cfg)
        env.reset(seed=3)
        rng = np.random.default_rng(0)
        for _ in range(40):
            out = env.step(*[rng.integers(0, k, 8) for k in env.num_actions])
        outs.append(out)
        assert out.attitude is None
    np.testing.assert_array_equal(outs[0].obs, outs[1].obs)
    np.testing.assert_array_equal(outs[0].position, outs[1].position)


@pytest.mark.parametrize("task", ["original", "continuous", "dense_closure"])
def test_every_task_runs_with_three_followers(config, task):
    cfg = from_dict(deep_merge(config.merged, {"vehicle": {"model": "six_dof"},
                                               "formation": {"followers": 3}}), study=False)
    env = FormationBatch(6, task=task, config=cfg)
    out = env.reset(seed=1)
    assert out.attitude.shape == (6, 4, 3)
    rng = np.random.default_rng(1)
    for _ in range(60):
        out = env.step(*[rng.integers(0, k, 6) for k in env.num_actions])
        assert np.isfinite(out.obs).all()
        env.reset_done()
    depth = out.attitude[..., 0]
    assert np.abs(depth - cfg.vehicle.six_dof.depth).max() < 0.5
    assert np.degrees(np.abs(out.attitude[..., 1])).max() < 15.0


def test_six_dof_traces_and_demonstrations_carry_depth_roll_and_pitch(config, tmp_path):
    import h5py
    import torch

    from auvpaper.data import load_demos
    from auvpaper.data.demos import write_demos
    from auvpaper.rl.policy import build_policy
    from auvpaper.rl.rollout import rollout

    cfg = with_model(config, "six_dof")
    model = build_policy(cfg, generator=torch.Generator().manual_seed(0))
    episodes = rollout(cfg, model, 2, seed=5, greedy=False, record=True, num_envs=2)
    trace = episodes[0].trace
    assert trace["attitude"].shape == (2, episodes[0].length + 1, 3)
    path = tmp_path / "demos.h5"
    write_demos(path, episodes, cfg, seed=5)
    with h5py.File(path) as f:
        assert f["episode_0/attitudes/leader"].shape == (episodes[0].length + 1, 3)
    load_demos(path)  # a 6-DOF demonstration file reads like any other
    planar = rollout(config, model, 1, seed=5, greedy=False, record=True, num_envs=1)
    assert "attitude" not in planar[0].trace


def test_pettingzoo_view_runs_with_six_dof(config):
    from auvpaper.env.pettingzoo_env import parallel_env

    env = parallel_env(config=with_model(config, "six_dof"))
    obs, _ = env.reset(seed=0)
    for _ in range(10):
        obs, rewards, term, trunc, _ = env.step({a: 2 for a in env.agents})
    assert set(obs) == set(env.possible_agents)


def test_an_unknown_model_is_refused_by_its_key(config):
    from auvpaper.config import ConfigError

    with pytest.raises(ConfigError, match="vehicle.model"):
        from_dict(deep_merge(config.merged, {"vehicle": {"model": "nine_dof"}}), study=False)


def test_the_calibration_runs_the_configured_model(config):
    from auvpaper.sim.calibration import calibrate

    planar, full = calibrate(config), calibrate(with_model(config, "six_dof"))
    pairs = list(zip(planar.turns, full.turns, strict=True))
    assert all(b.radius_m == pytest.approx(a.radius_m, rel=0.01) for a, b in pairs)
    assert any(b.radius_m != a.radius_m for a, b in pairs)  # the 6-DOF model did run
