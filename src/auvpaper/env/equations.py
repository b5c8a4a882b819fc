"""The paper's task equations, each written once (paper §4.2-4.4; SPEC §4-6).

Observation geometry (o_1, o_2), evaluation rewards (Eq. 14-21), the terminating conditions
(§4.2 and Eq. 17/21: the agents' failures, collisions between AUVs, the task area, the goal
and the time limit, judged by ``leader_failure``, ``follower_failure``, ``vehicles_collide``,
``left_area`` and ``episode_end``) and the tracking error (Eq. 22). They are numba kernels on
scalars, fused into the batched environment's step and callable from Python (tests, evaluation,
plots).
"""

from __future__ import annotations

import math
from collections import namedtuple

import numpy as np

from auvpaper._jit import kernel
from auvpaper.config import Config
from auvpaper.sim.fastmath import atan2

# Terminating conditions as bits of a reason code (an episode may end for several at once). With n
# followers, a FOLLOWER_* bit says that some follower met it (``StepOutput.agent_reason`` says
# which); each follower's conditions are taken with respect to its predecessor (SPEC §12).
LEADER_ROUTE = 1 << 0  # |g_L| >= 30
LEADER_HEADING = 1 << 1  # |a_L| >= pi
LEADER_OBSTACLE = 1 << 2  # d_L <= 2
FOLLOWER_NEAR = 1 << 3  # g_F < 5
FOLLOWER_FAR = 1 << 4  # g_F > 25
FOLLOWER_HEADING = 1 << 5  # |a_F| >= pi/3
FOLLOWER_OBSTACLE = 1 << 6  # d_F <= 2
LEADER_LEFT_AREA = 1 << 7  # leader outside Omega (no extra penalty)
FOLLOWER_LEFT_AREA = 1 << 8  # follower outside Omega (no extra penalty)
TIME_LIMIT = 1 << 9  # truncation
GOAL = 1 << 10  # success: the leader reached x_goal with no failure
VEHICLE_COLLISION = 1 << 11  # two AUVs closer than termination.vehicle_distance_min (both fail)
# the 3-D task's (three_d, SPEC §14): never set in the planar task
SURFACED = 1 << 12  # depth <= three_d.surface_min
GROUNDED = 1 << 13  # depth >= three_d.bottom - three_d.bottom_min
LEADER_DEPTH = 1 << 14  # |e_z| >= three_d.depth_error_max from the route's depth
FOLLOWER_DEPTH = 1 << 15  # |e_z| >= three_d.depth_error_max from the predecessor's + offset
DEPTH_FAILURES = SURFACED | GROUNDED | LEADER_DEPTH | FOLLOWER_DEPTH
LEADER_FAILURES = LEADER_ROUTE | LEADER_HEADING | LEADER_OBSTACLE
FOLLOWER_FAILURES = FOLLOWER_NEAR | FOLLOWER_FAR | FOLLOWER_HEADING | FOLLOWER_OBSTACLE
OWN_FAILURES = (LEADER_FAILURES | FOLLOWER_FAILURES | VEHICLE_COLLISION
                | DEPTH_FAILURES)  # get the failure reward
FAILURES = OWN_FAILURES | LEADER_LEFT_AREA | FOLLOWER_LEFT_AREA
REASON_NAMES = {
    LEADER_ROUTE: "leader_route",
    LEADER_HEADING: "leader_heading",
    LEADER_OBSTACLE: "leader_obstacle",
    FOLLOWER_NEAR: "follower_near",
    FOLLOWER_FAR: "follower_far",
    FOLLOWER_HEADING: "follower_heading",
    FOLLOWER_OBSTACLE: "follower_obstacle",
    LEADER_LEFT_AREA: "leader_left_area",
    FOLLOWER_LEFT_AREA: "follower_left_area",
    TIME_LIMIT: "time_limit",
    GOAL: "goal",
    VEHICLE_COLLISION: "vehicle_collision",
}
DEPTH_REASON_NAMES = {SURFACED: "surfaced", GROUNDED: "grounded", LEADER_DEPTH: "leader_depth",
                      FOLLOWER_DEPTH: "follower_depth"}
ALL_REASON_NAMES = REASON_NAMES | DEPTH_REASON_NAMES  # what a 3-D episode may end for

RewardParams = namedtuple(
    "RewardParams",
    [
        "leader_heading_divisor",
        "leader_route_scale",
        "follower_heading_weight",
        "follower_heading_divisor",
        "follower_distance_target",
        "follower_distance_scale",
        "failure",
    ],
)
TerminationParams = namedtuple(
    "TerminationParams",
    [
        "leader_route_max",
        "leader_heading_max",
        "follower_distance_min",
        "follower_distance_max",
        "follower_heading_max",
        "obstacle_min",
        "vehicle_distance_min",
        "goal_x",  # world.x_goal
        "area_x_min",  # world.area: the task area Omega
        "area_x_max",
        "area_y_min",
        "area_y_max",
        "time_limit_steps",  # world.time_limit_steps
    ],
)
DepthParams = namedtuple(
    "DepthParams",
    [
        "route_depth",  # m, the leader's target depth (the task's three_d route_depth)
        "follower_offset",  # m, follower i's target: its predecessor's depth + this
        "set_low",  # m, the depth set-point's limits
        "set_high",
        "control_period",  # s, the set-point moves by rate x this per control step
        "surface_min",
        "bottom",
        "bottom_min",
        "depth_error_max",
        "depth_divisor",
        "start_depths",  # (A,) m, each vehicle's start depth and set-point (``start_depths``)
        "elevation_cos",  # (m,) cos and sin of the vertical fan's elevations (up positive)
        "elevation_sin",
        "delay_depth",  # the predecessor's depth arrives with its position (three_d.delay_depth)
    ],
)
TrackingParams = namedtuple(
    "TrackingParams", ["distance_target", "distance_scale", "heading_scale"]
)

# Upper bound of the observed distances g_L, g_F in m (the observation space's Box): the task area
# (150 m x 60 m by default, diagonal 162 m) plus the one control step an AUV may travel outside it
# before the episode ends, plus the leader's extrapolated history before t = 0 under a delay.
OBSERVED_DISTANCE_MAX = 250.0


def observation_size(config: Config) -> int:
    """One agent's observation: [g, a, d_1..d_q] (SPEC §4), and in the 3-D task (SPEC §14) its
    depth error e_z and the m rays of the vertical fan after them."""
    extra = 1 + len(config.three_d.elevations) if config.three_d.enabled else 0
    return 2 + config.sensors.sectors + extra


def observation_fields(config: Config) -> list[str]:
    """The names of an observation's entries (``observation_size`` of them)."""
    names = ["g", "a"] + [f"d{k + 1}" for k in range(config.sensors.sectors)]
    if config.three_d.enabled:
        names += ["e_z"] + [f"v{k + 1}" for k in range(len(config.three_d.elevations))]
    return names


def observation_scale(config: Config) -> np.ndarray:
    """(A, observation_size) divisors of the raw observations [g, a, d_1..d_q (, e_z,
    v_1..v_m)]: the leader's row, then one follower row per follower (``config.agents``)."""
    o, q = config.observation_scale, config.sensors.sectors
    extra = []
    if config.three_d.enabled:
        extra = [config.three_d.depth_scale] + [o.sector] * len(config.three_d.elevations)
    leader = [o.leader_distance, o.angle] + [o.sector] * q + extra
    follower = [o.follower_distance, o.angle] + [o.sector] * q + extra
    return np.array([leader] + [follower] * config.formation.followers)


def observation_bounds(config: Config, scale: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """float32 (low, high) of one agent's normalised observation: raw bounds / ``scale`` (that
    agent's row of ``observation_scale``).

    Distances are bounded by ``OBSERVED_DISTANCE_MAX`` (see its reason), angles by pi (wrapped),
    sectors by the sensor range. The PettingZoo Box and the TorchRL spec are built from these.
    """
    q = config.sensors.sectors
    raw_low = [0.0, -np.pi] + [0.0] * q
    raw_high = [OBSERVED_DISTANCE_MAX, np.pi] + [config.sensors.range] * q
    if config.three_d.enabled:  # e_z within the water column, the vertical rays within range
        m, bottom = len(config.three_d.elevations), config.three_d.bottom
        raw_low += [-bottom] + [0.0] * m
        raw_high += [bottom] + [config.sensors.range] * m
    raw_low, raw_high = np.array(raw_low), np.array(raw_high)
    return (normalise(raw_low, scale).astype(np.float32),
            normalise(raw_high, scale).astype(np.float32))


def normalise(obs: np.ndarray, scale: np.ndarray) -> np.ndarray:
    """What the policies see (SPEC §4): raw observations / ``observation_scale``.

    ``obs`` (..., A, 2+q) with ``scale`` from ``observation_scale``, or one agent's (..., 2+q)
    with that agent's row of it. The environment, the discriminators' expert pairs and BC's
    demonstrations all normalise here.
    """
    return obs / scale


def reward_params(config: Config) -> tuple[RewardParams, np.ndarray]:
    """Reward coefficients and the (B, 3) obstacle bands [lower, upper, reward]."""
    r = config.rewards
    params = RewardParams(
        r.leader.heading_divisor,
        r.leader.route_scale,
        r.follower.heading_weight,
        r.follower.heading_divisor,
        r.follower.distance_target,
        r.follower.distance_scale,
        r.failure,
    )
    bands = [(b.lower, b.upper, b.reward) for b in r.obstacle_bands]
    return params, np.asarray(bands, dtype=float).reshape(-1, 3)


def area_x_min(config: Config) -> float:
    """The task area's back edge: world.area.x[0], moved back by (n - 1) start spacings for a
    column of n > 1 followers so that every vehicle starts inside it (SPEC §12, config key
    formation.shape)."""
    w, n = config.world, config.formation.followers
    if n == 1:
        return w.area.x[0]
    spacing = abs(w.start.leader[0] - w.start.follower[0])
    return w.area.x[0] - (n - 1) * spacing


def start_positions(config: Config) -> np.ndarray:
    """(A, 2) start positions: the leader's and the follower's of world.start, follower i > 1
    one more spacing (follower - leader) behind follower i - 1."""
    s, n = config.world.start, config.formation.followers
    leader, follower = np.array(s.leader, float), np.array(s.follower, float)
    return np.array([leader] + [follower + k * (follower - leader) for k in range(n)])


def termination_params(config: Config) -> TerminationParams:
    """Every bound that ends an episode: config ``termination`` and the world's goal, area and
    time limit."""
    t, w = config.termination, config.world
    return TerminationParams(
        t.leader_route_max,
        t.leader_heading_max,
        t.follower_distance[0],
        t.follower_distance[1],
        t.follower_heading_max,
        t.obstacle_min,
        t.vehicle_distance_min,
        w.x_goal,
        area_x_min(config),
        w.area.x[1],
        w.area.y[0],
        w.area.y[1],
        w.time_limit_steps,
    )


def start_depths(config: Config, route_depth: float) -> np.ndarray:
    """(A,) each vehicle's start depth in the 3-D task: the route's, plus i follower offsets for
    follower i (each starts at its target)."""
    return route_depth + np.arange(len(config.agents)) * config.three_d.follower_offset


def depth_params(config: Config, route_depth: float) -> DepthParams:
    """The 3-D task's coefficients (config ``three_d``) for a route at ``route_depth``. The
    predecessor's depth is delayed (``delay_depth``) only in a world that delays or loses its
    position: in one that does neither, nothing is, and the key is not read (its edit reruns
    only the jobs whose worlds delay, auvpaper.pipeline.reads)."""
    t, w = config.three_d, config.world
    return DepthParams(float(route_depth), t.follower_offset, t.set_point[0], t.set_point[1],
                       config.sim.control_period_s, t.surface_min, t.bottom, t.bottom_min,
                       t.depth_error_max, t.depth_divisor, start_depths(config, route_depth),
                       np.cos(np.radians(t.elevations)), np.sin(np.radians(t.elevations)),
                       bool((w.delay_s > 0 or w.packet_loss > 0) and t.delay_depth))


def tracking_params(config: Config) -> TrackingParams:
    t = config.tracking_error
    return TrackingParams(t.distance_target, t.distance_scale, t.heading_scale)


@kernel
def wrap_angle(a):
    """Wrap an angle to (-pi, pi]."""
    w = a - 2.0 * math.pi * math.ceil((a - math.pi) / (2.0 * math.pi))
    if w <= -math.pi:  # the division may round just above -1 at odd multiples of pi
        w += 2.0 * math.pi
    elif w > math.pi:
        w -= 2.0 * math.pi
    return w


@kernel
def leader_observation(y, psi, lookahead):
    """(g_L, a_L) of o_1 (§3.3): distance from the route y = 0 (E4: g_L >= 0) and the angle from
    the heading to the look-ahead point c, ``lookahead`` m ahead of the projection on the route
    (positive when c is to the left)."""
    return abs(y), wrap_angle(atan2(-y, lookahead) - psi)


@kernel
def follower_observation(x, y, psi, leader_x, leader_y):
    """(g_F, a_F) of o_2 (§3.3): distance to the leader and the angle from the follower's heading
    to the line towards the leader (positive when the leader is to the left). In a column the
    predecessor's position is passed as the leader's (SPEC §12)."""
    dx = leader_x - x
    dy = leader_y - y
    return math.sqrt(dx * dx + dy * dy), wrap_angle(atan2(dy, dx) - psi)


@kernel
def obstacle_reward(d, bands):
    """Eq. 16 / Eq. 20: the reward of the band lower < d <= upper that holds d (0 if none)."""
    for b in range(bands.shape[0]):
        if bands[b, 0] < d <= bands[b, 1]:
            return bands[b, 2]
    return 0.0


@kernel
def leader_failure(g, a, d, t):
    """The leader's own terminating conditions (§4.2 (1), (2), (5); Eq. 17) as reason bits."""
    code = 0
    if abs(g) >= t.leader_route_max:
        code |= LEADER_ROUTE
    if abs(a) >= t.leader_heading_max:
        code |= LEADER_HEADING
    if d <= t.obstacle_min:
        code |= LEADER_OBSTACLE
    return code


@kernel
def follower_failure(g, a, d, t):
    """The follower's own terminating conditions (§4.2 (3), (4), (5); Eq. 21) as reason bits."""
    code = 0
    if g < t.follower_distance_min:
        code |= FOLLOWER_NEAR
    if g > t.follower_distance_max:
        code |= FOLLOWER_FAR
    if abs(a) >= t.follower_heading_max:
        code |= FOLLOWER_HEADING
    if d <= t.obstacle_min:
        code |= FOLLOWER_OBSTACLE
    return code


@kernel
def outside_area(x, y, t):
    """The vehicle at (x, y) is outside the task area Omega (no extra penalty)."""
    return x < t.area_x_min or x > t.area_x_max or y < t.area_y_min or y > t.area_y_max


@kernel
def left_area(is_leader, x, y, leader_x, t):
    """The area bit of the vehicle at (x, y): the leader's only before it reached the goal (it
    may run past the goal line), a follower's whenever it is outside Omega; 0 if inside."""
    if is_leader:
        if leader_x < t.goal_x and outside_area(x, y, t):
            return LEADER_LEFT_AREA
        return 0
    if outside_area(x, y, t):
        return FOLLOWER_LEFT_AREA
    return 0


@kernel
def vehicles_collide(x1, y1, x2, y2, t):
    """Two AUVs closer than ``vehicle_distance_min`` (SPEC §12): a failure for both."""
    dx = x2 - x1
    dy = y2 - y1
    return math.sqrt(dx * dx + dy * dy) < t.vehicle_distance_min


@kernel
def episode_end(failures, leader_x, steps, t):
    """Why the episode ends after a control step, as reason bits (0: it goes on): the union of
    every agent's ``failures`` (its own conditions, ``vehicles_collide`` and ``left_area``),
    else the goal (success), else the time limit after ``steps`` control steps (a truncation,
    the only code ``TIME_LIMIT`` is part of)."""
    code = failures
    if code == 0 and leader_x >= t.goal_x:
        code = GOAL
    if code == 0 and steps >= t.time_limit_steps:
        code = TIME_LIMIT
    return code


@kernel
def leader_reward(g, a, d, failed, p, bands):
    """r_L = r_L^c + r_L^a (Eq. 14): Eq. 15 + Eq. 16, plus Eq. 17's penalty if ``failed``."""
    r = -abs(a) / p.leader_heading_divisor + abs(1.0 - g / p.leader_route_scale)  # Eq. 15
    r += obstacle_reward(d, bands)  # Eq. 16
    if failed:
        r += p.failure  # Eq. 17
    return r


@kernel
def follower_reward(g, a, d, failed, p, bands):
    """r_F = r_F^c + r_F^a (Eq. 18): Eq. 19 + Eq. 20, plus Eq. 21's penalty if ``failed``."""
    r = -abs(a) * p.follower_heading_weight / p.follower_heading_divisor + abs(
        1.0 - abs(g - p.follower_distance_target) / p.follower_distance_scale
    )  # Eq. 19
    r += obstacle_reward(d, bands)  # Eq. 20
    if failed:
        r += p.failure  # Eq. 21
    return r


@kernel
def target_depth(is_leader, predecessor_depth, p):
    """The depth an agent keeps (SPEC §14): the route's for the leader, its predecessor's plus
    ``follower_offset`` for a follower."""
    if is_leader:
        return p.route_depth
    return predecessor_depth + p.follower_offset


@kernel
def depth_failure(is_leader, depth, e_z, p):
    """The 3-D task's terminating conditions of one agent (SPEC §14) as reason bits: the surface,
    the seabed, and a depth error at or above ``depth_error_max``."""
    code = 0
    if depth <= p.surface_min:
        code |= SURFACED
    if depth >= p.bottom - p.bottom_min:
        code |= GROUNDED
    if abs(e_z) >= p.depth_error_max:
        code |= LEADER_DEPTH if is_leader else FOLLOWER_DEPTH
    return code


@kernel
def depth_reward(e_z, p):
    """The depth term added to r_L and r_F in the 3-D task (SPEC §14), in Eq. 15/19's heading
    term's form: -|e_z| / depth_divisor."""
    return -abs(e_z) / p.depth_divisor


@kernel
def tracking_error(g, a, p):
    """Eq. 22: e_t = ((g_F - 15) / 10)^2 + (a_F / (pi/3))^2 (scalars or arrays)."""
    return ((g - p.distance_target) / p.distance_scale) ** 2 + (a / p.heading_scale) ** 2


def reason_names(code: int) -> list[str]:
    """Human-readable names of the bits set in a reason code."""
    return [name for bit, name in ALL_REASON_NAMES.items() if code & bit]
