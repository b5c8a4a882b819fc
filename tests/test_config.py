"""Config loading, merging and the errors a user sees for bad input."""

import pytest
import yaml

from auvpaper.config import ConfigError, load_config
from auvpaper.env import FormationBatch, parallel_env
from conftest import CI_CONFIG, ROOT


def write(tmp_path, data, name="c.yaml"):
    path = tmp_path / name
    path.write_text(yaml.safe_dump(data))
    return path


def test_default_and_ci_configs_load():
    cfg = load_config()
    assert cfg.sim.substeps == 8 and cfg.sim.dt == pytest.approx(0.05)
    assert set(cfg.tasks) == {"original", "continuous", "dense_closure"}
    assert len(cfg.leader_actions) == 5 and len(cfg.follower_actions) == 10
    ci = load_config(CI_CONFIG)
    assert ci.vehicle == cfg.vehicle  # the CI config changes sizes only
    assert ci.calibration["duration_s"] < cfg.calibration["duration_s"]


def test_override_file_is_deep_merged(tmp_path):
    cfg = load_config(write(tmp_path, {"vehicle": {"rudder": {"area": 0.012}}}))
    assert cfg.vehicle.rudder_area == 0.012
    assert cfg.vehicle.rudder_lift_slope == 3.0  # the sibling keys survive


@pytest.mark.parametrize(
    "override, key, value",
    [
        ({"vehicle": {"mass": "heavy"}}, "vehicle.mass", "heavy"),
        ({"vehicle": {"mass": -3}}, "vehicle.mass", "-3"),
        ({"sim": {"physics_step_s": 0.1}}, "sim.physics_step_s", "0.1"),
        ({"sim": {"integrator": "leapfrog"}}, "sim.integrator", "leapfrog"),
        ({"sensors": {"rays": 2.5}}, "sensors.rays", "2.5"),
        ({"world": {"time_limit_steps": 0}}, "world.time_limit_steps", "0"),
        ({"actions": {"leader": [{"name": "x", "fin1": 2.0, "rotor": -300}]}},
         "actions.leader.0.fin1", "2.0"),
        ({"current": {"initial_speed": [0.2, 0.1]}}, "current.initial_speed", "[0.2, 0.1]"),
        ({"world": {"area": {"x": [150, 0]}}}, "world.area.x", "[150, 0]"),
        ({"tasks": {"ring": {"rings": [{"centre": [0, 0], "radius": 5, "slots": 4,
                                        "cylinder_radius": 1, "open_slots": [7]}]}}},
         "tasks.ring.rings.0.open_slots", "[7]"),
    ],
)
def test_bad_values_name_key_and_value(tmp_path, override, key, value):
    path = write(tmp_path, override)
    with pytest.raises(ConfigError) as err:
        load_config(path)
    msg = str(err.value)
    assert key in msg and value in msg and str(path) in msg


def test_unknown_key_is_named(tmp_path):
    with pytest.raises(ConfigError, match=r"unknown key\(s\) 'massa' under vehicle"):
        load_config(write(tmp_path, {"vehicle": {"massa": 70}}))
    with pytest.raises(ConfigError, match="unknown key.*'seeds'"):
        load_config(write(tmp_path, {"seeds": [1]}))


def test_missing_and_malformed_files(tmp_path):
    with pytest.raises(ConfigError, match="cannot read config file"):
        load_config(tmp_path / "nope.yaml")
    bad = tmp_path / "bad.yaml"
    bad.write_text("vehicle: [unclosed")
    with pytest.raises(ConfigError, match="not valid YAML"):
        load_config(bad)


def test_unknown_task_name_lists_known_ones(config):
    with pytest.raises(ConfigError, match="unknown task 'maze'.*continuous, dense_closure"):
        FormationBatch(2, task="maze", config=config)
    with pytest.raises(ConfigError, match="unknown task 'maze'"):
        parallel_env(task="maze")


@pytest.mark.parametrize(
    "agent, actions, match",
    [
        ("leader", [5, 0], "leader action 5 is out of range.*5 actions"),
        ("leader", [-1, 0], "leader action -1 is out of range"),
        ("follower", [0, 10], "follower action 10 is out of range.*10 actions"),
        ("follower", [0.5, 1], "follower action must be an integer.*0.5"),
    ],
)
def test_bad_action_indices_name_agent_and_value(config, agent, actions, match):
    env = FormationBatch(2, config=config)
    env.reset(seed=0)
    good = [0, 0]
    with pytest.raises(ValueError, match=match):
        if agent == "leader":
            env.step(actions, good)
        else:
            env.step(good, actions)


def test_every_config_value_has_a_comment_or_section():
    """config.yaml documents each coefficient (a comment on its line or its section's line)."""
    lines = (ROOT / "config.yaml").read_text().splitlines()
    vehicle = lines[lines.index(next(ln for ln in lines if ln.startswith("vehicle:"))):]
    vehicle = vehicle[: next(i for i, ln in enumerate(vehicle[1:], 1) if not ln.startswith(" "))]
    for line in vehicle:
        if ":" in line and not line.rstrip().endswith(":"):
            assert "#" in line, f"undocumented vehicle coefficient: {line.strip()}"
