"""Config loading, merging and the errors a user sees for bad input."""

import copy
import math
import re

import pytest
import yaml

from auvpaper.config import ConfigError, check_value, load_config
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
    assert len(cfg.actions.leader) == 5 and len(cfg.actions.follower) == 10
    ci = load_config(CI_CONFIG)
    assert ci.vehicle == cfg.vehicle  # the CI config changes sizes only
    assert ci.calibration.duration_s < cfg.calibration.duration_s


@pytest.mark.parametrize("roles, match", [
    ({"baseline": "ipo"}, r"config key roles\.baseline: bad value 'ipo' \(not a key of methods"),
    ({"baseline": "bc"}, r"roles\.baseline: bad value 'bc' \(a method of kind bc; the role "
                         r"needs ippo\)"),
    ({"cloning": "magail_optimal"}, r"roles\.cloning: .* of kind magail; the role needs bc"),
    ({"ablation": None}, r"config key roles\.ablation: bad value None"),
])
def test_a_role_names_a_method_of_its_kind(roles, match):
    with pytest.raises(ConfigError, match=match):
        load_config(overrides={"roles": roles})
    assert load_config(overrides={"roles": {"cloning": None}}).roles.cloning is None


def test_training_device_is_cpu_unless_chosen(tmp_path):
    """The CPU kernels give the pipeline's numbers; auto and cuda are explicit choices."""
    assert load_config().training.device == "cpu"
    for device in ("auto", "cuda", "cuda:1", "cpu"):
        assert load_config(overrides={"training": {"device": device}}).training.device == device
    path = write(tmp_path, {"training": {"device": "gpu"}})
    with pytest.raises(ConfigError, match=r"training\.device.*gpu"):
        load_config(path)


def test_override_file_is_deep_merged(tmp_path):
    cfg = load_config(write(tmp_path, {"vehicle": {"rudder": {"area": 0.012}}}))
    assert cfg.vehicle.rudder.area == 0.012
    assert cfg.vehicle.rudder.lift_slope == 3.0  # the sibling keys survive


def test_an_overlay_drops_a_named_entry_by_setting_it_to_null(tmp_path):
    """A method, sweep or level set to null in an overlay is left out (config.drop_removed), in
    the typed config and in the merged dict that variants and Snakemake's rules read; a method
    a role still names is an error naming the role."""
    cfg = load_config(write(tmp_path, {"mechanism": {"retrained": {"reward_logit": None}},
                                       "robustness": {"sweeps": {"packet_loss": None}}}))
    assert list(cfg.mechanism.retrained) == ["reward_negative"]
    assert "packet_loss" not in cfg.robustness.sweeps and "current_speed" in cfg.robustness.sweeps
    assert "reward_logit" not in cfg.merged["mechanism"]["retrained"]
    assert "packet_loss" not in cfg.merged["robustness"]["sweeps"]
    with pytest.raises(ConfigError, match=r"roles.strong_baseline: bad value 'ippo_tuned'"):
        load_config(overrides={"methods": {"ippo_tuned": None}})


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
    with pytest.raises(ConfigError, match="unknown name 'maze' under config key tasks.*"
                                          "continuous, dense_closure"):
        FormationBatch(2, task="maze", config=config)
    with pytest.raises(ConfigError, match="unknown name 'maze' under config key tasks"):
        parallel_env(task="maze")
    with pytest.raises(ConfigError, match="unknown name 'fast' under config key ppo.*expert"):
        config.ppo["fast"]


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


def _leaf_paths(data, path=()):
    """Every (path, value) of a scalar in a nested config dict."""
    if isinstance(data, dict):
        for k, v in data.items():
            yield from _leaf_paths(v, (*path, k))
    elif isinstance(data, list):
        for i, v in enumerate(data):
            yield from _leaf_paths(v, (*path, i))
    else:
        yield path, data


def _first_number(section):
    """The first numeric key of a section (or its first key, for sections of names only)."""
    raw = yaml.safe_load((ROOT / "config.yaml").read_text())
    leaves = list(_leaf_paths(raw[section], (section,)))
    numbers = [p for p, v in leaves if isinstance(v, int | float) and not isinstance(v, bool)]
    return (numbers or [leaves[0][0]])[0]


SECTIONS = [s for s in yaml.safe_load((ROOT / "config.yaml").read_text())]


def _nested(path, value):
    """An override dict that sets ``path`` (list indices replace the whole list)."""
    raw = yaml.safe_load((ROOT / "config.yaml").read_text())
    top = path[0]
    if len(path) == 1:  # a top-level value (more_methods)
        return {top: value}
    section = copy.deepcopy(raw[top])
    node = section
    for p in path[1:-1]:
        node = node[p]
    node[path[-1]] = value
    return {top: section}


@pytest.mark.parametrize("section", SECTIONS)
@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf])
def test_non_finite_number_in_every_section_is_named(tmp_path, section, value):
    """NaN / inf anywhere (even where the schema has no bound) is an error naming the key."""
    path = _first_number(section)
    cfg_path = tmp_path / "c.yaml"
    cfg_path.write_text(yaml.safe_dump(_nested(path, value)))
    key = ".".join(map(str, path))
    with pytest.raises(ConfigError, match=rf"{re.escape(str(cfg_path))}: config key "
                                          rf"{re.escape(key)}: bad value .*not a finite number"):
        load_config(cfg_path)


@pytest.mark.parametrize("text, key", [
    ("sim:\n  physics_step_s: .nan\n", "sim.physics_step_s"),  # was: cannot convert NaN to int
    ("vehicle:\n  mass: .inf\n", "vehicle.mass"),  # was: NaN radii from auvpaper calibrate
    ("rewards:\n  failure: .nan\n", "rewards.failure"),  # was: a torch error in sampling
    ("rewards:\n  obstacle_bands: [{lower: 5.0, upper: .inf, reward: -2.0}]\n",
     "rewards.obstacle_bands.0.upper"),
])
def test_user_found_non_finite_values(tmp_path, text, key):
    path = tmp_path / "user.yaml"
    path.write_text(text)
    with pytest.raises(ConfigError, match=rf"config key {re.escape(key)}: bad value "
                                          r"(nan|inf).*not a finite number"):
        load_config(path)


def test_typed_sections_mirror_the_yaml(config):
    """Every key of config.yaml is the same attribute path of the Config (one to one)."""
    raw = yaml.safe_load((ROOT / "config.yaml").read_text())

    def walk(node, obj, path):
        if path.endswith(".changes"):  # a mechanism level's overlay: raw config, kept as given
            assert obj == node, path
        elif isinstance(node, dict):
            for k, v in node.items():
                child = obj[k] if isinstance(obj, dict) else getattr(obj, k)
                walk(v, child, f"{path}.{k}")
        elif isinstance(node, list):
            assert isinstance(obj, tuple) and len(obj) == len(node), path
            for i, (v, o) in enumerate(zip(node, obj, strict=True)):
                walk(v, o, f"{path}.{i}")
        else:
            assert obj == node, path

    walk(raw, config, "config")
    assert config.vehicle.thruster.k_t == raw["vehicle"]["thruster"]["k_t"]
    assert config.methods["bc"].name == "bc" and config.methods["bc"].ppo is None
    assert config.ppo["expert"].name == "expert"


def test_seed_groups_follow_seeds_per_job():
    cfg = load_config(overrides={"runs": {"seeds": [1, 2, 3, 4, 5], "seeds_per_job": 2}})
    assert cfg.runs.seed_groups() == ((1, 2), (3, 4), (5,))
    assert load_config().runs.seed_groups() == (tuple(range(1, 11)),)  # 0: one job


def test_one_value_checked_against_its_schema_entry():
    check_value("world.delay_s", 0.6, "test")
    with pytest.raises(ConfigError, match=r"delay_s argument: config key world.delay_s: "
                                          r"bad value 11.0"):
        check_value("world.delay_s", 11.0, "delay_s argument")
    with pytest.raises(ConfigError, match="world.delay_s: bad value nan"):
        check_value("world.delay_s", math.nan, "delay_s argument")
