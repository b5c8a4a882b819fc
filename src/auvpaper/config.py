"""Load, merge and validate the YAML configuration into frozen dataclasses.

The default configuration is the repository's ``config.yaml``; a user file is deep-merged over it
(the same rule Snakemake applies to ``--configfile``), then the result is validated against
``workflow/schemas/config.schema.yaml``. Errors name the file, the key and the bad value.
"""

from __future__ import annotations

import copy
import hashlib
import json
import math
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

import jsonschema
import yaml


class ConfigError(ValueError):
    """A configuration value is missing, of the wrong type, out of range or unknown."""


def _resource(name: str) -> Path:
    return Path(str(resources.files("auvpaper") / "resources" / name))


DEFAULT_CONFIG_PATH = _resource("config.yaml")
SCHEMA_PATH = _resource("config.schema.yaml")


# --------------------------------------------------------------------------- dataclasses


@dataclass(frozen=True)
class SimConfig:
    control_period_s: float
    physics_step_s: float
    integrator: str

    @property
    def substeps(self) -> int:
        """Physics steps per control period (the physics step is shortened to divide it)."""
        return max(1, math.ceil(self.control_period_s / self.physics_step_s - 1e-9))

    @property
    def dt(self) -> float:
        """The physics step actually used: control period / substeps (<= physics_step_s)."""
        return self.control_period_s / self.substeps


@dataclass(frozen=True)
class VehicleConfig:
    rho: float
    mass: float
    length: float
    diameter: float
    izz: float
    added_mass_surge: float
    added_mass_sway: float
    added_mass_yaw: float
    munk_factor: float
    surge_drag: float
    low_speed_surge_time_s: float
    low_speed_sway_time_s: float
    low_speed_yaw_time_s: float
    low_speed_fade: float
    crossflow_cd: float
    hull_lift_coefficient: float
    hull_lift_x: float
    rudder_count: int
    rudder_area: float
    rudder_lift_slope: float
    rudder_x: float
    rudder_stall_angle: float
    rudder_limit: float
    rudder_time_constant_s: float
    fin1_sign: float
    thrust_k: float
    rotor_time_constant_s: float
    max_rotor: float


@dataclass(frozen=True)
class CurrentConfig:
    speed_min: float
    speed_max: float
    initial_speed: tuple[float, float]
    mu: float
    noise_amp: float
    noise_reference_step_s: float


@dataclass(frozen=True)
class SensorConfig:
    rays: int
    span: float
    sectors: int
    range: float


@dataclass(frozen=True)
class WorldConfig:
    x_goal: float
    area_x: tuple[float, float]
    area_y: tuple[float, float]
    lookahead: float
    start_leader: tuple[float, float]
    start_follower: tuple[float, float]
    start_heading: float
    start_rotor: float
    time_limit_steps: int
    delay_s: float


@dataclass(frozen=True)
class Action:
    name: str
    fin1: float
    rotor: float


@dataclass(frozen=True)
class RewardConfig:
    leader_heading_divisor: float
    leader_route_scale: float
    follower_heading_weight: float
    follower_heading_divisor: float
    follower_distance_target: float
    follower_distance_scale: float
    obstacle_bands: tuple[tuple[float, float, float], ...]  # (lower, upper, reward)
    failure: float


@dataclass(frozen=True)
class TerminationConfig:
    leader_route_max: float
    leader_heading_max: float
    follower_distance_min: float
    follower_distance_max: float
    follower_heading_max: float
    obstacle_min: float


@dataclass(frozen=True)
class TrackingErrorConfig:
    distance_target: float
    distance_scale: float
    heading_scale: float


@dataclass(frozen=True)
class ObservationScale:
    leader_distance: float
    follower_distance: float
    angle: float
    sector: float


@dataclass(frozen=True)
class PPOSettings:
    """One named set of PPO settings (config key ppo.<name>); Eq. 13 and the update schedule."""

    name: str
    gamma: float
    gae_lambda: float
    clip: float
    updates_per_episode: int
    minibatch_size: int
    learning_rate: float
    adam_eps: float
    value_coef: float
    entropy_coef: float
    max_grad_norm: float
    normalize_advantages: bool
    anneal_lr: bool


@dataclass(frozen=True)
class NetworkConfig:
    hidden: tuple[int, ...]
    activation: str


@dataclass(frozen=True)
class TrainingConfig:
    num_envs: int
    rollout_steps: int
    device: str
    log_every_s: float


@dataclass(frozen=True)
class ExpertConfig:
    ppo: str
    seed: int
    episodes: int
    checkpoint_every: int
    select_episodes: int
    select_seed: int
    pair_candidates: int
    greedy: bool
    optimal: tuple[float, float]
    suboptimal: tuple[float, float]


@dataclass(frozen=True)
class DemoConfig:
    episodes: int
    seed: int


@dataclass(frozen=True)
class Config:
    """The whole validated configuration; ``raw`` keeps the merged dict (for provenance)."""

    sim: SimConfig
    vehicle: VehicleConfig
    current: CurrentConfig
    sensors: SensorConfig
    world: WorldConfig
    tasks: dict[str, dict[str, Any]]
    leader_actions: tuple[Action, ...]
    follower_actions: tuple[Action, ...]
    rewards: RewardConfig
    termination: TerminationConfig
    tracking_error: TrackingErrorConfig
    observation_scale: ObservationScale
    calibration: dict[str, float]
    bench: dict[str, Any]
    ppo: dict[str, PPOSettings]
    networks: NetworkConfig
    training: TrainingConfig
    experts: ExpertConfig
    demos: DemoConfig
    raw: dict[str, Any]
    source: str

    def ppo_settings(self, name: str) -> PPOSettings:
        if name not in self.ppo:
            raise ConfigError(
                f"unknown PPO settings {name!r} (config key ppo in {self.source}); "
                f"known: {', '.join(sorted(self.ppo))}"
            )
        return self.ppo[name]

    def actions(self, agent: str) -> tuple[Action, ...]:
        if agent == "leader":
            return self.leader_actions
        if agent == "follower":
            return self.follower_actions
        raise ConfigError(f"unknown agent {agent!r}; expected 'leader' or 'follower'")

    def task(self, name: str) -> dict[str, Any]:
        if name not in self.tasks:
            raise ConfigError(
                f"unknown task {name!r} (config key tasks in {self.source}); "
                f"known tasks: {', '.join(sorted(self.tasks))}"
            )
        return self.tasks[name]

    def sha256(self) -> str:
        """Hash of the merged configuration, for provenance in output files."""
        text = json.dumps(self.raw, sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(text.encode()).hexdigest()


# --------------------------------------------------------------------------- loading


def _read_yaml(path: Path) -> dict[str, Any]:
    try:
        text = Path(path).read_text()
    except OSError as exc:
        raise ConfigError(f"cannot read config file {path}: {exc.strerror}") from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise ConfigError(f"config file {path} is not valid YAML: {exc}") from None
    if data is None:
        return {}
    if not isinstance(data, dict):
        raise ConfigError(f"config file {path} must hold a mapping, got {type(data).__name__}")
    return data


def deep_merge(base: dict[str, Any], override: dict[str, Any]) -> dict[str, Any]:
    """Merge ``override`` into a copy of ``base``: mappings merge, everything else replaces."""
    out = copy.deepcopy(base)
    for key, value in override.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = deep_merge(out[key], value)
        else:
            out[key] = copy.deepcopy(value)
    return out


def _schema() -> dict[str, Any]:
    return yaml.safe_load(SCHEMA_PATH.read_text())


def _key(path: Any) -> str:
    parts = [str(p) for p in path]
    return ".".join(parts) if parts else "(top level)"


def validate_dict(data: dict[str, Any], source: str = "config") -> None:
    """Validate a merged config dict against the schema and the cross-field rules."""
    validator = jsonschema.Draft202012Validator(_schema())
    errors = sorted(validator.iter_errors(data), key=lambda e: list(map(str, e.path)))
    if errors:
        err = errors[0]
        if err.validator == "additionalProperties":
            extra = sorted(set(err.instance) - set(err.schema.get("properties", {})))
            msg = f"unknown key(s) {', '.join(map(repr, extra))}"
            if err.path:
                msg += f" under {_key(err.path)}"
            raise ConfigError(f"{source}: {msg}")
        raise ConfigError(
            f"{source}: config key {_key(err.path)}: bad value {err.instance!r} ({err.message})"
        )
    _check_cross_fields(data, source)


def _check_cross_fields(d: dict[str, Any], source: str) -> None:
    def fail(key: str, value: Any, why: str) -> None:
        raise ConfigError(f"{source}: config key {key}: bad value {value!r} ({why})")

    for axis in ("x", "y"):
        lo, hi = d["world"]["area"][axis]
        if not lo < hi:
            fail(f"world.area.{axis}", [lo, hi], "the first bound must be below the second")
    lo, hi = d["termination"]["follower_distance"]
    if not lo < hi:
        fail("termination.follower_distance", [lo, hi], "min must be below max")
    c = d["current"]
    if c["speed_min"] > c["speed_max"]:
        fail("current.speed_min", c["speed_min"], "above current.speed_max")
    a, b = c["initial_speed"]
    if not (c["speed_min"] <= a <= b <= c["speed_max"]):
        fail("current.initial_speed", [a, b],
             "must be an ordered range inside speed_min..speed_max")
    for i, band in enumerate(d["rewards"]["obstacle_bands"]):
        if not band["lower"] < band["upper"]:
            fail(f"rewards.obstacle_bands.{i}", band, "lower must be below upper")
    if d["sensors"]["rays"] % d["sensors"]["sectors"]:
        fail("sensors.rays", d["sensors"]["rays"], "must be a multiple of sensors.sectors")
    for name, task in d["tasks"].items():
        for j, ring in enumerate(task.get("rings", [])):
            bad = [s for s in ring["open_slots"] if s >= ring["slots"]]
            if bad:
                fail(f"tasks.{name}.rings.{j}.open_slots", bad, f"slots are 0..{ring['slots'] - 1}")
        for j, obs in enumerate(task.get("obstacles", [])):
            if obs[2] <= 0:
                fail(f"tasks.{name}.obstacles.{j}", obs, "radius must be positive")
    if d["delay_sweep"]["method"] not in d["methods"]:
        fail("delay_sweep.method", d["delay_sweep"]["method"], "not a key of methods")
    for task in d["evaluation"]["tasks"]:
        if task not in d["tasks"]:
            fail("evaluation.tasks", task, f"not a key of tasks ({', '.join(d['tasks'])})")
    for name, method in d["methods"].items():
        kind = method["kind"]
        need = {"ippo": ("ppo",), "magail": ("ppo", "demos", "sampling"), "bc": ("demos",)}[kind]
        for key in need:
            if key not in method:
                fail(f"methods.{name}", method, f"a {kind} method needs '{key}'")
        if "ppo" in method and method["ppo"] not in d["ppo"]:
            fail(f"methods.{name}.ppo", method["ppo"], f"not a key of ppo ({', '.join(d['ppo'])})")
    if d["experts"]["ppo"] not in d["ppo"]:
        fail("experts.ppo", d["experts"]["ppo"], f"not a key of ppo ({', '.join(d['ppo'])})")
    if d["world"]["x_goal"] <= d["world"]["start"]["leader"][0]:
        fail("world.x_goal", d["world"]["x_goal"], "must lie ahead of the leader's start")


def load_config(path: str | Path | None = None, overrides: dict[str, Any] | None = None) -> Config:
    """Load the default config, merge the file at ``path`` and ``overrides`` over it, validate."""
    data = _read_yaml(DEFAULT_CONFIG_PATH)
    source = str(DEFAULT_CONFIG_PATH.name)
    if path is not None:
        data = deep_merge(data, _read_yaml(Path(path)))
        source = str(path)
    if overrides:
        data = deep_merge(data, overrides)
    return from_dict(data, source=source)


def from_dict(data: dict[str, Any], source: str = "config") -> Config:
    """Validate an already-merged config dict (e.g. Snakemake's ``config``) and build a Config."""
    data = copy.deepcopy(dict(data))
    validate_dict(data, source)
    s, v, c = data["sim"], data["vehicle"], data["current"]
    w, r, t = data["world"], data["rewards"], data["termination"]
    return Config(
        sim=SimConfig(
            control_period_s=float(s["control_period_s"]),
            physics_step_s=float(s["physics_step_s"]),
            integrator=s["integrator"],
        ),
        vehicle=VehicleConfig(
            rho=v["rho"],
            mass=v["mass"],
            length=v["length"],
            diameter=v["diameter"],
            izz=v["izz"],
            added_mass_surge=v["added_mass"]["surge"],
            added_mass_sway=v["added_mass"]["sway"],
            added_mass_yaw=v["added_mass"]["yaw"],
            munk_factor=v["munk_factor"],
            surge_drag=v["surge_drag"],
            low_speed_surge_time_s=v["low_speed_damping"]["surge_time_s"],
            low_speed_sway_time_s=v["low_speed_damping"]["sway_time_s"],
            low_speed_yaw_time_s=v["low_speed_damping"]["yaw_time_s"],
            low_speed_fade=v["low_speed_damping"]["fade"],
            crossflow_cd=v["crossflow_cd"],
            hull_lift_coefficient=v["hull_lift"]["coefficient"],
            hull_lift_x=v["hull_lift"]["x"],
            rudder_count=v["rudder"]["count"],
            rudder_area=v["rudder"]["area"],
            rudder_lift_slope=v["rudder"]["lift_slope"],
            rudder_x=v["rudder"]["x"],
            rudder_stall_angle=v["rudder"]["stall_angle"],
            rudder_limit=v["rudder"]["limit"],
            rudder_time_constant_s=v["rudder"]["time_constant_s"],
            fin1_sign=float(v["rudder"]["fin1_sign"]),
            thrust_k=v["thruster"]["k_t"],
            rotor_time_constant_s=v["thruster"]["time_constant_s"],
            max_rotor=v["thruster"]["max_rotor"],
        ),
        current=CurrentConfig(
            speed_min=c["speed_min"],
            speed_max=c["speed_max"],
            initial_speed=tuple(c["initial_speed"]),
            mu=c["mu"],
            noise_amp=c["noise_amp"],
            noise_reference_step_s=c["noise_reference_step_s"],
        ),
        sensors=SensorConfig(**data["sensors"]),
        world=WorldConfig(
            x_goal=w["x_goal"],
            area_x=tuple(w["area"]["x"]),
            area_y=tuple(w["area"]["y"]),
            lookahead=w["lookahead"],
            start_leader=tuple(w["start"]["leader"]),
            start_follower=tuple(w["start"]["follower"]),
            start_heading=w["start"]["heading"],
            start_rotor=w["start"]["rotor"],
            time_limit_steps=w["time_limit_steps"],
            delay_s=float(w["delay_s"]),
        ),
        tasks=data["tasks"],
        leader_actions=tuple(Action(**a) for a in data["actions"]["leader"]),
        follower_actions=tuple(Action(**a) for a in data["actions"]["follower"]),
        rewards=RewardConfig(
            leader_heading_divisor=r["leader"]["heading_divisor"],
            leader_route_scale=r["leader"]["route_scale"],
            follower_heading_weight=r["follower"]["heading_weight"],
            follower_heading_divisor=r["follower"]["heading_divisor"],
            follower_distance_target=r["follower"]["distance_target"],
            follower_distance_scale=r["follower"]["distance_scale"],
            obstacle_bands=tuple(
                (b["lower"], b["upper"], b["reward"]) for b in r["obstacle_bands"]
            ),
            failure=r["failure"],
        ),
        termination=TerminationConfig(
            leader_route_max=t["leader_route_max"],
            leader_heading_max=t["leader_heading_max"],
            follower_distance_min=t["follower_distance"][0],
            follower_distance_max=t["follower_distance"][1],
            follower_heading_max=t["follower_heading_max"],
            obstacle_min=t["obstacle_min"],
        ),
        tracking_error=TrackingErrorConfig(**data["tracking_error"]),
        observation_scale=ObservationScale(**data["observation_scale"]),
        calibration=dict(data["calibration"]),
        bench=dict(data["bench"]),
        ppo={name: PPOSettings(name=name, **p) for name, p in data["ppo"].items()},
        networks=NetworkConfig(tuple(data["networks"]["hidden"]), data["networks"]["activation"]),
        training=TrainingConfig(**data["training"]),
        experts=ExpertConfig(
            ppo=data["experts"]["ppo"],
            seed=data["experts"]["seed"],
            episodes=data["experts"]["episodes"],
            checkpoint_every=data["experts"]["checkpoint_every"],
            select_episodes=data["experts"]["select_episodes"],
            select_seed=data["experts"]["select_seed"],
            pair_candidates=data["experts"]["pair_candidates"],
            greedy=data["experts"]["greedy"],
            optimal=tuple(data["experts"]["targets"]["optimal"]),
            suboptimal=tuple(data["experts"]["targets"]["suboptimal"]),
        ),
        demos=DemoConfig(**data["demos"]),
        raw=data,
        source=source,
    )
