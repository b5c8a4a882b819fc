"""Robustness sweeps in the config: what a user can add by YAML, and what is refused."""

import subprocess

import pytest
import yaml

from auvpaper.config import ConfigError, from_dict, load_config
from auvpaper.config_checks import check_sweeps
from auvpaper.pipeline import sweeps
from conftest import CI_CONFIG, ROOT, SNAKEMAKE


def load(path):
    """What the workflow, the command line and the environment do with a config file."""
    return load_config(path)


def with_sweep(tmp_path, sweep, name="mine"):
    path = tmp_path / "c.yaml"
    path.write_text(yaml.safe_dump({"robustness": {"sweeps": {name: sweep}}}))
    return path


@pytest.mark.parametrize("sweep, why", [
    ({"key": "current.top_speed", "values": [0.3]}, "unknown config key 'current.top_speed'"),
    ({"key": "sensors", "values": [1.0]}, "not a number"),
    ({"key": "sim.integrator", "values": [1.0]}, "not a number"),
    ({"key": "ppo.paper.clip", "values": [0.05]}, "not in a section of the world"),
    ({"key": "sensors.sectors", "values": [6]}, "cannot be swept"),
    ({"key": "sensors.range_noise_sigma", "values": [0.0, "loud"]}, "'loud'"),
    ({"key": "sensors.range_noise_sigma", "values": [0.0, True]}, "True"),
    ({"key": "sensors.ray_dropout", "values": [0.0, 0.5, 1.5]}, "at value 1.5: config key "
                                                                "sensors.ray_dropout"),
    ({"key": "world.packet_loss", "values": [0.1, 0.2]}, "do not include the nominal value 0.0"),
    ({"key": "world.packet_loss", "values": [0.0, 0.2, 0.1]}, "must increase"),
    ({"perturbation": "current_speed", "values": [0.3, 2.5]}, "at value 2.5: config key "
                                                               "current.speed_max"),
    ({"perturbation": "rudder_effectiveness", "values": [0.5]}, "nominal value 1.0"),
    ({"perturbation": "tide", "values": [1.0]}, "'tide'"),
    ({"key": "sim.control_period_s", "perturbation": "current_speed", "values": [0.4]},
     "exactly one of"),
    ({"values": [0.4]}, "exactly one of"),
    ({"key": "sensors.rays", "values": [300.5, 600]}, "at value 300.5"),
    ({"key": "world.delay_s", "values": [0.0, 1.0], "trained": [0.5, 1.0]},
     "does not hold the nominal"),
])
def test_a_bad_sweep_is_refused_naming_it(tmp_path, sweep, why):
    path = with_sweep(tmp_path, sweep)
    with pytest.raises(ConfigError) as err:
        load(path)
    msg = str(err.value)
    assert "robustness.sweeps.mine" in msg and why in msg, msg
    assert str(path) in msg


def test_a_sweep_named_like_another_output_is_refused(tmp_path):
    with pytest.raises(ConfigError, match="robustness.sweeps.nominal: the name 'nominal' is "
                                          "reserved"):
        load(with_sweep(tmp_path, {"key": "world.delay_s", "values": [0.0]}, "nominal"))


def test_a_sweep_added_by_yaml_loads(tmp_path):
    cfg = load(with_sweep(tmp_path, {"key": "vehicle.rudder.area",
                                            "values": [0.005, 0.01, 0.02]}))
    assert cfg.robustness.sweeps["mine"].values == (0.005, 0.01, 0.02)
    assert "current_speed" in cfg.robustness.sweeps  # the defaults stay


def test_the_default_and_ci_sweeps_pass(config):
    ci = load_config(CI_CONFIG)
    assert check_sweeps(config) is config and check_sweeps(ci) is ci


def test_perturbed_worlds():
    cfg = load_config()
    d = cfg.merged
    current = d["robustness"]["sweeps"]["current_speed"]
    assert sweeps.perturbed(d, current, 0.3) is d  # the nominal world is the config itself
    fast = from_dict(sweeps.perturbed(d, current, 0.6))
    assert fast.current.speed_max == 0.6 and fast.current.initial_speed == pytest.approx((0, 0.4))
    still = from_dict(sweeps.perturbed(d, current, 0.0))
    assert still.current.speed_max == 0.0 and still.current.initial_speed == (0.0, 0.0)
    rudder = from_dict(sweeps.perturbed(d, {"perturbation": "rudder_effectiveness"}, 0.6))
    assert rudder.vehicle.rudder.lift_slope == pytest.approx(0.6 * cfg.vehicle.rudder.lift_slope)
    assert rudder.vehicle.rudder.area == cfg.vehicle.rudder.area
    assert d["vehicle"]["rudder"]["lift_slope"] == cfg.vehicle.rudder.lift_slope  # not mutated
    period = from_dict(sweeps.perturbed(d, {"key": "sim.control_period_s"}, 0.3))
    assert period.sim.substeps == 6 and period.sim.dt == pytest.approx(0.05)
    assert sweeps.is_extrapolation(d, current, 0.45)
    assert not sweeps.is_extrapolation(d, current, 0.15)
    noise = d["robustness"]["sweeps"]["range_noise"]
    assert not sweeps.is_extrapolation(d, noise, 0.0) and sweeps.is_extrapolation(d, noise, 0.25)


def test_a_bad_sweep_stops_the_workflow_naming_it(tmp_path):
    path = with_sweep(tmp_path, {"key": "current.top_speed", "values": [0.3]})
    proc = subprocess.run([*SNAKEMAKE, "-n", "--cores", "1", "--configfile", str(path)],
                          cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert proc.returncode != 0
    assert "robustness.sweeps.mine: unknown config key 'current.top_speed'" in (
        proc.stdout + proc.stderr)
