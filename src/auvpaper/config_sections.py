"""The dataclasses of the configuration, one per section of config.yaml (same names, same nesting).

``auvpaper.config`` builds them from the validated YAML; see its docstring for the rules.
"""

from __future__ import annotations

import hashlib
import json
import math
from collections.abc import Mapping
from dataclasses import dataclass, field, fields
from typing import Any

# the method kinds, declared once, re-exported with the config
from auvpaper.kinds import (
    BUILTIN_KINDS,
    EXPERT_KIND,
    IMITATION_KINDS,
    KINDS,
    PPO_KINDS,
    is_plugin,
    kind_of,
    role_kinds,
)


class ConfigError(ValueError):
    """A configuration value is missing, of the wrong type, out of range or unknown."""


class Named(dict):
    """A config section of named entries; an unknown name is an error listing the known ones."""

    def __init__(self, items: dict, key: str, source: str) -> None:
        super().__init__(items)
        self.key, self.source = key, source

    def __missing__(self, name: str):
        raise ConfigError(f"unknown name {name!r} under config key {self.key} (in {self.source});"
                          f" known: {', '.join(sorted(self))}")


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
class AddedMass:
    surge: float
    sway: float
    yaw: float


@dataclass(frozen=True)
class LowSpeedDamping:
    surge_time_s: float
    sway_time_s: float
    yaw_time_s: float
    fade: float


@dataclass(frozen=True)
class HullLift:
    coefficient: float
    x: float


@dataclass(frozen=True)
class Rudder:
    count: int
    area: float
    lift_slope: float
    x: float
    stall_angle: float
    limit: float
    time_constant_s: float
    fin1_sign: float


@dataclass(frozen=True)
class Thruster:
    k_t: float
    time_constant_s: float
    max_rotor: float


@dataclass(frozen=True)
class SixDofAddedMass:
    heave: float
    roll: float
    pitch: float


@dataclass(frozen=True)
class Elevator:
    count: int
    area: float
    lift_slope: float
    x: float


@dataclass(frozen=True)
class Autopilot:
    depth_gain: float
    max_pitch: float
    pitch_gain: float
    rate_gain: float


@dataclass(frozen=True)
class SixDof:
    """The 6-DOF model's keys beyond the planar ones (``vehicle.model: six_dof``)."""

    ixx: float
    iyy: float
    added_mass: SixDofAddedMass
    metacentric_height: float
    roll_damping_ratio: float
    heave_time_s: float
    pitch_time_s: float
    elevator: Elevator
    depth: float
    vertical_current: float
    autopilot: Autopilot


@dataclass(frozen=True)
class VehicleConfig:
    model: str
    rho: float
    mass: float
    length: float
    diameter: float
    izz: float
    added_mass: AddedMass
    munk_factor: float
    surge_drag: float
    low_speed_damping: LowSpeedDamping
    crossflow_cd: float
    hull_lift: HullLift
    rudder: Rudder
    thruster: Thruster
    six_dof: SixDof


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
    range_noise_sigma: float  # m, 0: off (SPEC §12)
    ray_dropout: float  # probability per ray and step, 0: off


@dataclass(frozen=True)
class Area:
    x: tuple[float, float]
    y: tuple[float, float]


@dataclass(frozen=True)
class Start:
    leader: tuple[float, float]
    follower: tuple[float, float]
    heading: float
    rotor: float


@dataclass(frozen=True)
class WorldConfig:
    x_goal: float
    area: Area
    lookahead: float
    start: Start
    time_limit_steps: int
    delay_s: float
    packet_loss: float  # probability per control step, 0: off (SPEC §12)


@dataclass(frozen=True)
class Ring:
    centre: tuple[float, float]
    radius: float
    slots: int
    cylinder_radius: float
    open_slots: tuple[int, ...]


@dataclass(frozen=True)
class TaskConfig:
    name: str
    obstacles: tuple[tuple[float, float, float], ...] = ()  # [x, y, radius] in m
    rings: tuple[Ring, ...] = ()


@dataclass(frozen=True)
class Prism:
    """An obstacle with height (``three_d.tasks``): a vertical cylinder (``size``: its radius) or
    box (``size``: its half length along x and half width along y) between two depths."""

    shape: str  # "cylinder" or "box"
    centre: tuple[float, float]  # x, y in m
    size: tuple[float, ...]
    depth: tuple[float, float] | None = None  # top, bottom (m, down); None: surface to seabed


@dataclass(frozen=True)
class DepthRing(Ring):
    """A ring of cylinders standing from the surface to the seabed whose open slots are open only
    between the depths ``open_depth`` (cylinders fill them above and below)."""

    open_depth: tuple[float, float] = (0.0, 0.0)


@dataclass(frozen=True)
class Task3D:
    """A task of the 3-D formation (``three_d.tasks``): the leader's route at ``route_depth``,
    the obstacles of a planar task (``like``) standing from the surface to the seabed, and
    obstacles with height."""

    name: str
    route_depth: float
    like: str | None = None  # a key of tasks
    prisms: tuple[Prism, ...] = ()
    rings: tuple[DepthRing, ...] = ()


@dataclass(frozen=True)
class ObstacleRise:
    """Config ``three_d.obstacle_rise`` (SPEC §14): in training, the task's obstacles grow from
    their base to their place, at full height after ``fraction`` of the episode budget at
    ``episode_steps`` env steps each (the run's own env steps: a group's runs step together)."""

    fraction: float = 0.5
    episode_steps: int = 250


@dataclass(frozen=True)
class ThreeDConfig:
    """Depth as a decision (SPEC §14; ``vehicle.model: six_dof`` only): each agent's actions also
    choose a rate of its depth set-point, which the 6-DOF depth autopilot follows."""

    enabled: bool = False
    depth_rates: tuple[float, ...] = (-0.3, 0.0, 0.3)  # m/s of the set-point (down positive)
    set_point: tuple[float, float] = (2.0, 23.0)  # m, the set-point's limits
    follower_offset: float = 0.0  # m, follower i's target depth minus its predecessor's
    bottom: float = 25.0  # m, the flat seabed
    surface_min: float = 0.5  # m, shallower fails (surfaced)
    bottom_min: float = 1.0  # m, closer to the seabed fails (grounded)
    depth_error_max: float = 10.0  # m, |e_z| at or above it fails
    depth_divisor: float = 10.0  # m, the reward's depth term -|e_z| / depth_divisor
    depth_scale: float = 10.0  # m, observation scale of e_z
    elevations: tuple[float, ...] = (-90.0, -45.0, -15.0, 15.0, 45.0, 90.0)  # deg, up positive
    delay_depth: bool = False  # the predecessor's depth arrives with its (delayed) position
    tasks: dict[str, Task3D] = field(default_factory=dict)
    obstacle_rise: ObstacleRise | None = None  # off: training plays the task as it stands


@dataclass(frozen=True)
class Action:
    name: str
    fin1: float
    rotor: float


@dataclass(frozen=True)
class Actions:
    leader: tuple[Action, ...]
    follower: tuple[Action, ...]


AGENTS = ("leader", "follower")  # the agents of the paper's setting (one follower)
PAPER_TASKS = ("original", "continuous", "dense_closure")  # the paper's tasks, in its order


def agent_names(followers: int) -> tuple[str, ...]:
    """The agents in the order of every per-agent axis: ``leader``, then ``follower`` when there
    is one follower (the paper's setting, existing files keep their names), else ``follower_1``
    ... ``follower_n`` (follower i behind vehicle i - 1)."""
    if followers == 1:
        return AGENTS
    return ("leader", *(f"follower_{i}" for i in range(1, followers + 1)))


def agent_role(agent: str) -> str:
    """``leader`` or ``follower``: the action table, reward and observation an agent has."""
    return "leader" if agent == "leader" else "follower"


@dataclass(frozen=True)
class FormationConfig:
    followers: int  # n, the column's length behind the leader (1: the paper's setting)
    shape: str  # "column": follower i's predecessor is vehicle i - 1


@dataclass(frozen=True)
class LeaderRewards:
    heading_divisor: float
    route_scale: float


@dataclass(frozen=True)
class FollowerRewards:
    heading_weight: float
    heading_divisor: float
    distance_target: float
    distance_scale: float


@dataclass(frozen=True)
class ObstacleBand:
    lower: float
    upper: float
    reward: float


@dataclass(frozen=True)
class RewardConfig:
    leader: LeaderRewards
    follower: FollowerRewards
    obstacle_bands: tuple[ObstacleBand, ...]
    failure: float


@dataclass(frozen=True)
class TerminationConfig:
    leader_route_max: float
    leader_heading_max: float
    follower_distance: tuple[float, float]  # (min, max)
    follower_heading_max: float
    obstacle_min: float
    vehicle_distance_min: float  # two AUVs closer than this both fail (SPEC §12)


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
class CalibrationConfig:
    duration_s: float
    fit_window_s: float


@dataclass(frozen=True)
class BenchConfig:
    num_envs: tuple[int, ...]
    steps: int
    repeats: int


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
    device: str  # cpu (config.yaml's default), or explicitly auto or cuda[:N]
    matmul: str  # the discriminators' update products: fp32 (default) or bf16 (rl.precision)
    log_every_s: float
    task: str = "original"  # the task experts, selection, demonstrations and runs train on


@dataclass(frozen=True)
class Targets:
    optimal: tuple[float, float]  # (leader, follower) mean returns
    suboptimal: tuple[float, float]


@dataclass(frozen=True)
class ExpertConfig:
    ppo: str
    seeds: tuple[int, ...]
    seeds_per_job: int | str  # 0: every replicate in one job; "auto": by the cores
    episodes: int
    checkpoint_every: int
    select_episodes: int
    select_seed: int
    pair_candidates: int
    greedy: bool
    targets: Targets


@dataclass(frozen=True)
class DemoConfig:
    episodes: int
    seed: int


@dataclass(frozen=True)
class DiscriminatorConfig:
    hidden: tuple[int, ...]
    learning_rate: float
    adam_betas: tuple[float, float]
    updates_per_episode: int
    batch_size: int


@dataclass(frozen=True)
class MagailConfig:
    discriminator: DiscriminatorConfig
    # the policy's reward from D = P(expert | pair) (auvpaper.rl.discriminator.REWARD_FORMS):
    # positive -log(1-D) (the paper's, >= 0), negative log D (<= 0), logit log D - log(1-D)
    reward_form: str = "positive"
    reward_epsilon: float = 0.0  # D clipped to [eps, 1 - eps] for every form; 0: no clip




@dataclass(frozen=True)
class MethodConfig:
    name: str
    kind: str  # ippo | magail | bc | a plug-in 'module:function' (auvpaper.rl.methods)
    ppo: str | None = None
    demos: str | None = None
    sampling: str | None = None
    options: Mapping[str, Any] | None = None  # a plug-in's own settings, passed as they are
    init: str | None = None  # a method whose final policy of the same seed starts the actors


AUTO = "auto"  # seeds_per_job: split by the jobs that run at once (auvpaper.pipeline.jobs)


def split_seeds(seeds, per_job: int | str, jobs: int = 1) -> tuple[tuple[int, ...], ...]:
    """``seeds`` in consecutive groups of ``per_job`` (0: one group): the training jobs. With
    ``per_job`` "auto", ``jobs`` consecutive groups of near-equal size (the larger first; at
    most one per seed)."""
    seeds = tuple(seeds)
    if per_job == AUTO:
        count = max(1, min(len(seeds), jobs))
        small, larger = divmod(len(seeds), count)
        bounds = [0]
        for k in range(count):
            bounds.append(bounds[-1] + small + (k < larger))
        return tuple(seeds[a:b] for a, b in zip(bounds[:-1], bounds[1:], strict=True))
    n = per_job or len(seeds)
    return tuple(seeds[i:i + n] for i in range(0, len(seeds), n))


@dataclass(frozen=True)
class RunsConfig:
    seeds: tuple[int, ...]
    episodes: int
    checkpoint_every: int
    seeds_per_job: int | str  # 0: every seed in one job; "auto": by the cores (pipeline.jobs)

    def seed_groups(self, jobs: int = 1) -> tuple[tuple[int, ...], ...]:
        """``seeds`` split into jobs of ``seeds_per_job`` (one job when it is 0; ``jobs``
        groups when it is "auto")."""
        return split_seeds(self.seeds, self.seeds_per_job, jobs)


@dataclass(frozen=True)
class BCConfig:
    epochs: int
    minibatch_size: int
    learning_rate: float
    eval_episodes: int


@dataclass(frozen=True)
class EvaluationConfig:
    episodes: int
    seed: int
    greedy: bool
    tasks: tuple[str, ...]
    # floats of the evaluation traces (observations, rewards, positions, headings): the metrics
    # are computed before writing, so this sets only the files' size (demonstrations: float64)
    trace_dtype: str = "float32"


@dataclass(frozen=True)
class Roles:
    """Which methods the claims, Table 3 and the figures compare (config ``roles``).

    The paper's comparisons are written in terms of roles (MAGAIL with optimal demonstrations
    against the IPPO baseline, ...); each role names the method (a key of ``methods``) that plays
    it, of a kind in ``ROLE_KINDS`` (checked with the config), so the claims code and the figures
    never spell a method name."""

    imitation_optimal: str     # MAGAIL with optimal demonstrations (Fig 8, Table 3, Fig 9-13)
    imitation_suboptimal: str  # MAGAIL with sub-optimal demonstrations (Fig 8, C3, C4)
    baseline: str              # the paper's IPPO (Fig 8, Table 3, Fig 9-13)
    ablation: str              # original MAGAIL with uniform expert sampling (C11)
    strong_baseline: str | None = None  # IPPO with the experts' settings (extra Fig 8 panel)
    cloning: str | None = None          # behaviour cloning (extra Fig 8 panel)

    def paper_methods(self) -> list[str]:
        """Fig 8's paper panels."""
        return [self.imitation_optimal, self.imitation_suboptimal, self.baseline]

    def extra_methods(self) -> list[str]:
        """Fig 8's extra figure: the ablation and the baselines beyond the paper."""
        return [m for m in (self.imitation_optimal, self.ablation, self.strong_baseline)
                if m is not None]


# role -> the method kinds that may play it (config roles; the cross-field checks): the registry's
ROLE_KINDS = {role: role_kinds(role) for role in (f.name for f in fields(Roles))}


@dataclass(frozen=True)
class Bootstrap:
    """Settings of every bootstrap (config ``claims.bootstrap``)."""

    resamples: int = 10_000
    seed: int = 0
    confidence: float = 0.95


@dataclass(frozen=True)
class PaperTasks:
    """Config ``claims.tasks``: the study's task in each of the paper's task roles. The claims
    judge these; the paper's own numbers (C8) apply only where a role is the paper's task."""

    original: str = "original"  # the task trained on (training.task)
    continuous: str = "continuous"
    dense_closure: str = "dense_closure"

    def of(self, paper_task: str) -> str:
        return getattr(self, paper_task)


@dataclass(frozen=True)
class Thresholds:
    """Config ``claims``: the thresholds of the claims and how the intervals are computed."""

    success_rate: float              # C5, C10: "completes the task"
    follower_distance_error_m: float  # C5: "keeps about 15 m" (mean |g_F - 15|)
    table3_points: float              # C8: a cell agrees with the paper within this many points
    above_expert: float               # C4: "not far above its expert" (fraction of its return)
    comparable_margin: float          # C3: "comparable" normalised final returns
    statistic: str = "iqm"
    bootstrap: Bootstrap = field(default_factory=Bootstrap)
    tasks: PaperTasks = field(default_factory=lambda: PaperTasks())


@dataclass(frozen=True)
class DelaySweepConfig:
    delays: tuple[float, ...]
    episodes: int
    seed: int
    method: str


@dataclass(frozen=True)
class Sweep:
    """One robustness sweep (config key robustness.sweeps.<name>; ``auvpaper.pipeline.sweeps``)."""

    name: str
    values: tuple[float, ...]
    key: str | None = None  # a numeric config key of the world, dotted
    # or a named perturbation (auvpaper.pipeline.sweeps.PERTURBATIONS)
    perturbation: str | None = None
    trained: tuple[float, float] | None = None  # values training saw; None: the nominal only


@dataclass(frozen=True)
class RobustnessConfig:
    episodes: int  # per value, task and run
    seed: int
    sweeps: dict[str, Sweep]


@dataclass(frozen=True)
class ColumnsConfig:
    followers: tuple[int, ...]  # column lengths of the zero-shot evaluation
    episodes: int  # per length, task and run
    seed: int


@dataclass(frozen=True)
class LayoutFamily:
    """One family of generated layouts (config key layouts.families.<name>; ``sim.layouts``):
    the values of its difficulty parameter and the settings its kind reads."""

    name: str
    values: tuple[float, ...]  # the levels of the difficulty parameter
    radius: tuple[float, float] | None = None  # forest: cylinder radii drawn in this range, m
    walls: int | None = None  # slalom: walls along the route
    shift: float | None = None  # wall, dense_closure: the opening's centre drawn within +-shift
    open_per_side: int | None = None  # dense_closure: open slots where the route enters, leaves
    task: str | None = None  # dense_closure: the task whose first ring is the template


@dataclass(frozen=True)
class LayoutsConfig:
    per_level: int  # layouts per family and level
    episodes: int  # per layout and run
    seed: int
    region_x: tuple[float, float]  # m, where obstacles are placed
    corridor: float  # m, half-width of the route region that must hold a channel
    margin: float  # m, the channel is vehicle.length + margin wide
    start_clearance: float  # m, free space around every start
    cylinder_radius: float  # m, of the walls' and slaloms' cylinders
    wall_spacing: float  # m, between a wall's cylinder centres
    max_draws: int  # draws per layout before an impassable level is an error
    families: dict[str, LayoutFamily]


@dataclass(frozen=True)
class DrawsConfig:
    """Config ``draws``: second draws of the study (``auvpaper.pipeline.derived.draw_config``)."""

    count: int = 0  # draws beside the nominal study
    seed_step: int = 100  # run seeds and expert replicates move by k x this in draw k
    rollout_seed_step: int = 1_000_000  # every rollout seed moves by k x this in draw k


@dataclass(frozen=True)
class DocsConfig:
    """Config ``docs``: the runs `snakemake docs` compares this folder's with (docs/numerics.md),
    each the folder of another finished default run on the same machine kind; None: the
    comparison's block keeps what it shows."""

    before: str | None = None  # an earlier commit's run: the numerics block
    bf16: str | None = None  # the study with training.matmul: bf16: the matmul block


@dataclass(frozen=True)
class ReproducesRule:
    """The paper's dense-closure pattern (config ``mechanism.reproduces``, docs/mechanism.md),
    fixed before any hypothesis level ran."""

    magail_min: float  # MAGAIL-optimal's success rate at least this
    ippo_max: float  # IPPO's at most this
    gap_low_min: float  # the lower 95 % bound of MAGAIL - IPPO above this


@dataclass(frozen=True)
class MechanismLevel:
    """One hypothesis level: ``changes``, a config overlay of the world or the evaluation."""

    name: str
    what: str  # what the level changes, in words (the table's column)
    changes: Any  # deep-merged over the study's config (auvpaper.eval.mechanism.level_config)
    budget: float = 1.0  # the share of training the policies had: 1 the final ones, else a snapshot


@dataclass(frozen=True)
class MoreSeeds:
    """Hypothesis 1 (config ``mechanism.more_seeds``): seeds of the two methods trained beyond
    ``runs.seeds``, and the paper-sized studies drawn from all of them."""

    baseline: int  # more seeds of roles.baseline (IPPO), the next after runs.seeds
    imitation_optimal: int  # more seeds of roles.imitation_optimal (MAGAIL-optimal)
    studies: int  # paper-sized studies drawn
    episodes: int  # per method and study (the paper's 100)


@dataclass(frozen=True)
class MechanismConfig:
    """Config ``mechanism``: the hypothesis study of the dense-closure gap (target mechanism)."""

    reproduces: ReproducesRule
    episodes: int  # dense-closure episodes per run and level
    seed: int  # rollout seed: the same episodes at every level
    levels: dict[str, MechanismLevel]
    # retrained levels: an overlay of the training, a study of its own that shares the rest
    retrained: dict[str, MechanismLevel] = field(default_factory=dict)
    more_seeds: MoreSeeds | None = None


@dataclass(frozen=True)
class Config:
    """The whole validated configuration, one field per top-level section of config.yaml."""

    sim: SimConfig
    vehicle: VehicleConfig
    current: CurrentConfig
    sensors: SensorConfig
    world: WorldConfig
    formation: FormationConfig
    tasks: dict[str, TaskConfig]
    actions: Actions
    rewards: RewardConfig
    termination: TerminationConfig
    tracking_error: TrackingErrorConfig
    observation_scale: ObservationScale
    calibration: CalibrationConfig
    bench: BenchConfig
    ppo: dict[str, PPOSettings]
    networks: NetworkConfig
    training: TrainingConfig
    experts: ExpertConfig
    demos: DemoConfig
    magail: MagailConfig
    methods: dict[str, MethodConfig]
    runs: RunsConfig
    bc: BCConfig
    evaluation: EvaluationConfig
    delay_sweep: DelaySweepConfig
    robustness: RobustnessConfig
    columns: ColumnsConfig
    layouts: LayoutsConfig
    roles: Roles
    claims: Thresholds
    variants: tuple[str, ...] = ()  # study variant files (auvpaper.pipeline.derived)
    formations: tuple[str, ...] = ()  # trained formation study files (auvpaper.pipeline.derived)
    more_methods: str | None = None  # methods beyond the paper's (docs/methods.md)
    three_d_study: str | None = None  # the study on the 3-D tasks (docs/three_d.md)
    draws: DrawsConfig = DrawsConfig()
    docs: DocsConfig = DocsConfig()
    mechanism: MechanismConfig | None = None  # always set by the loader (config.yaml has it)
    three_d: ThreeDConfig = ThreeDConfig()  # off: the planar task (SPEC §14)
    source: str = "config"
    merged: dict[str, Any] = field(default_factory=dict, repr=False, compare=False)

    @property
    def agents(self) -> tuple[str, ...]:
        """The agents of the formation, leader first (``agent_names``)."""
        return agent_names(self.formation.followers)

    def to_json(self) -> str:
        """The merged configuration as JSON (sorted keys), for provenance in output files."""
        return json.dumps(self.merged, sort_keys=True)

    def sha256(self) -> str:
        """Hash of the merged configuration, for provenance in output files."""
        text = json.dumps(self.merged, sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(text.encode()).hexdigest()


__all__ = [name for name, obj in dict(globals()).items()
           if isinstance(obj, type) and obj.__module__ == __name__] + [
    "split_seeds", "AUTO", "AGENTS", "PAPER_TASKS", "agent_names", "agent_role", "ROLE_KINDS",
    "BUILTIN_KINDS", "PPO_KINDS", "IMITATION_KINDS", "KINDS", "EXPERT_KIND", "is_plugin", "kind_of"]
