"""Batched formation environment: N independent episodes of a leader and a column of n
followers (``formation.followers``, 1 by default: the paper's setting), held in arrays.

One ``step`` advances every active row by one control period (``sim.control_period_s``) through
``sim.substeps`` physics steps, then computes the paper's observations, evaluation rewards and
terminating conditions (``auvpaper.env.equations``) in one compiled loop.

Finished rows: a row whose episode terminated or was truncated is frozen. Later ``step`` calls
leave it unchanged and report it with ``active = False``, reward 0 and no new termination, until
``reset_done()`` starts a new episode in it (with the row's next episode seed). ``reset(seed)``
restarts every row. Episode ``k`` of row ``i`` after ``reset(seed)`` has the episode seed
``episode_seed(seed, i, k)``; an episode is a pure function of that seed, of the actions and of
the config, so it can be replayed in any row of any batch (``reset(episode_seeds=...)``).
``reset(seed=[s_0, ..., s_{K-1}])`` splits the rows into K equal blocks, block j seeded as if it
were a batch of its own reset with ``s_j``: that is how independent training runs share a batch.

Column (SPEC §12): follower i's reference is its predecessor, vehicle i - 1 (the leader for
i = 1): its observation, reward and failures are the paper's follower's with the predecessor in
the leader's place. Two AUVs closer than ``termination.vehicle_distance_min`` both fail.

Communication delay (SPEC §6): each follower observes its predecessor's position ``delay_s``
earlier, interpolated linearly in a history kept at physics-step resolution; before t = 0 every
vehicle is taken to have cruised along its initial velocity. Rewards, terminations and the
tracking error use the true positions (the world's judgement); only the followers' observations
are delayed. In the 3-D task the predecessor's depth reaches the follower at once, or with its
position (delayed, lost with it) under ``three_d.delay_depth``; rewards and terminations judge
the true depth error either way (SPEC §14).

Perturbations (SPEC §12; each off at 0, the default): ``sensors.range_noise_sigma`` adds Gaussian
noise to each observed sector distance, ``sensors.ray_dropout`` drops rays, and
``world.packet_loss`` loses a follower's update of its predecessor's position at a control step
(it keeps the last position it received; with a delay, the delayed position is what arrives). They
change what the policies observe only: rewards and terminations use the clean sector distances
and the true positions. Their draws are hashes of the episode seed and the step
(``auvpaper.sim.noise``), so they never touch the current's random stream.
"""

from __future__ import annotations

import math
from collections import namedtuple
from dataclasses import dataclass

import numpy as np

from auvpaper._jit import kernel
from auvpaper.config import (
    AGENTS,  # noqa: F401 (re-exported: the agents of the one-follower setting)
    Config,
    agent_role,
    check_value,
    load_config,
)
from auvpaper.env import equations as eq
from auvpaper.env.equations import observation_scale
from auvpaper.sim import current as gm
from auvpaper.sim import dynamics as dyn
from auvpaper.sim import noise
from auvpaper.sim import prisms as pm
from auvpaper.sim import six_dof as six
from auvpaper.sim.scenarios import task_obstacles
from auvpaper.sim.sensors import add_range_noise, sector_distances, sector_distances_dropout

LEADER = 0  # agent 0 is the leader; agents 1 ... n are the followers, follower i behind i - 1

EnvParams = namedtuple(
    "EnvParams",
    [
        "dt",
        "substeps",
        "integrator",
        "fin1_sign",
        "n_rays",
        "span",
        "n_sectors",
        "max_range",
        "lookahead",
        "delay_steps",
        "range_noise",
        "ray_dropout",
        "packet_loss",
        "start_heading",
        "start_rotor",
        "start_speed",
        "model",  # MODELS[vehicle.model]
        "start_depth",  # m, six_dof only
    ],
)
MODELS = {"planar": 0, "six_dof": 1}  # vehicle.model -> the step kernel's code


@dataclass
class StepOutput:
    """What one ``reset`` or ``step`` reports, per row (N) and agent (A = 1 + n: the leader,
    then followers 1 ... n; ``FormationBatch.agents``). Arrays are fresh copies the caller may
    keep."""

    obs: np.ndarray  # (N, A, 2+q) raw [g, a, d_1..d_q] (m, rad, m)
    obs_norm: np.ndarray  # (N, A, 2+q) obs / observation_scale, what policies see
    reward: np.ndarray  # (N, A) evaluation rewards, Eq. 14-21
    terminated: np.ndarray  # (N,) failure or success this step (for every agent)
    truncated: np.ndarray  # (N,) time limit this step
    success: np.ndarray  # (N,) the leader reached x_goal with no failure this step
    reason: np.ndarray  # (N,) int32 bits of auvpaper.env.equations (why the episode ended)
    agent_reason: np.ndarray  # (N, A) int32: the bits each agent met itself (reason = their OR)
    position: np.ndarray  # (N, A, 2) x, y in m
    heading: np.ndarray  # (N, A) psi in rad
    speed: np.ndarray  # (N, A) speed through the water in m/s
    clearance: np.ndarray  # (N, A) true distance to the nearest obstacle surface, m
    tracking_error: np.ndarray  # (N, n) Eq. 22 of each follower from the true positions
    received: np.ndarray  # (N, n, 2) predecessor position each follower observed (delayed);
    # (N, n, 3) in the 3-D task, the depth third (received with ``three_d.delay_depth``, else 0)
    steps: np.ndarray  # (N,) control steps taken in the current episode
    active: np.ndarray  # (N,) the row was advanced by this call
    episode_seed: np.ndarray  # (N,) uint64 seed of the row's current episode
    attitude: np.ndarray | None = None  # (N, A, 3) depth (m, down), roll (rad, starboard
    # down), pitch (rad, nose up): the six_dof model only (None for the planar one)
    sensed: np.ndarray | None = None  # (N, A) the clean d the obstacle term judges (the
    # sectors' least and the vertical fan's obstacle hits): the 3-D task only

    @property
    def done(self) -> np.ndarray:
        return self.terminated | self.truncated

    @property
    def failed(self) -> np.ndarray:
        """(N, A) the agent's own terminating condition holds (it received the failure reward)."""
        return (self.agent_reason & eq.OWN_FAILURES) != 0


@kernel
def _delayed_slots(head, i, length, delay_steps):
    """Where ``delay_steps`` physics steps ago sits in row i's history ring of ``length``
    slots: the slot at or after it, the one before, and the weight of the one before (0 when
    the delay is a whole number of steps, and only the first slot is read)."""
    k0 = int(math.floor(delay_steps))
    return (head[i] - k0) % length, (head[i] - k0 - 1) % length, delay_steps - k0


@kernel
def _received_position(hist, head, i, p, delay_steps):
    """Vehicle p's position ``delay_steps`` physics steps ago (linear interpolation in its
    history)."""
    a, b, frac = _delayed_slots(head, i, hist.shape[2], delay_steps)
    if frac == 0.0:
        return hist[i, p, a, 0], hist[i, p, a, 1]
    return (
        (1.0 - frac) * hist[i, p, a, 0] + frac * hist[i, p, b, 0],
        (1.0 - frac) * hist[i, p, a, 1] + frac * hist[i, p, b, 1],
    )


@kernel
def _received_depth(hist, head, i, p, delay_steps):
    """Vehicle p's depth ``delay_steps`` physics steps ago, interpolated as its position (the
    3-D task's history channel 2). A kernel of its own, not ``_received_position`` made
    per-channel: that one's compiled form, under fast math, is what keeps the 6-DOF episodes
    bit for bit (a per-channel version moved the 6-DOF digest)."""
    a, b, frac = _delayed_slots(head, i, hist.shape[2], delay_steps)
    if frac == 0.0:
        return hist[i, p, a, 2]
    return (1.0 - frac) * hist[i, p, a, 2] + frac * hist[i, p, b, 2]


@kernel
def _observe_row(i, vehicles, history, head, obstacles, env, seeds, steps, obs, received,
                 clearance, sensed, truth, depth, prisms, scratch):
    """Fill row i's observations, ``sensed`` (each agent's clean d = min_k d_k, what rewards
    and terminations judge; in the 3-D task also over the vertical fan's hits on obstacles) and
    ``truth`` (each follower's true (g_F, a_F) to its predecessor). ``depth``: the 3-D task's
    ``DepthParams`` (``prisms`` its obstacles, ``scratch`` (P, 3)), None otherwise (numba prunes
    its branches)."""
    lead = vehicles[i, LEADER]
    g, a = eq.leader_observation(lead[dyn.IY], lead[dyn.IPSI], env.lookahead)
    obs[i, LEADER, 0] = g
    obs[i, LEADER, 1] = a
    for f in range(1, vehicles.shape[1]):
        pred = vehicles[i, f - 1]
        foll = vehicles[i, f]
        lost = False
        if env.packet_loss > 0.0 and steps[i] > 0:  # an episode's first position always arrives
            key = noise.draw_key(seeds[i], noise.PACKET_LOSS, steps[i], f)
            lost = noise.uniform_at(key, 0) < env.packet_loss
        if lost:
            rx, ry = received[i, f - 1, 0], received[i, f - 1, 1]
        else:
            rx, ry = _received_position(history, head, i, f - 1, env.delay_steps)
            if depth is not None:  # (nested: numba prunes a branch on ``is None`` alone)
                if depth.delay_depth:  # the depth comes with the position
                    received[i, f - 1, 2] = _received_depth(history, head, i, f - 1,
                                                            env.delay_steps)
        received[i, f - 1, 0] = rx
        received[i, f - 1, 1] = ry
        g, a = eq.follower_observation(foll[dyn.IX], foll[dyn.IY], foll[dyn.IPSI], rx, ry)
        obs[i, f, 0] = g
        obs[i, f, 1] = a
        if env.delay_steps != 0.0 or env.packet_loss != 0.0:
            g, a = eq.follower_observation(foll[dyn.IX], foll[dyn.IY], foll[dyn.IPSI],
                                           pred[dyn.IX], pred[dyn.IY])
        truth[i, f - 1, 0] = g
        truth[i, f - 1, 1] = a
    q = env.n_sectors
    for agent in range(vehicles.shape[1]):
        state = vehicles[i, agent]
        if depth is None:
            clearance[i, agent] = sector_distances(
                state[dyn.IX],
                state[dyn.IY],
                state[dyn.IPSI],
                obstacles,
                env.n_rays,
                env.span,
                env.n_sectors,
                env.max_range,
                obs[i, agent, 2:],
            )
        else:  # the 3-D task (SPEC §14): the fan at the vehicle's depth, e_z, the vertical fan
            z = state[six.IDEPTH]
            pm.horizontal_sectors(state[dyn.IX], state[dyn.IY], z, state[dyn.IPSI], prisms,
                                  scratch, env.n_rays, env.span, q, env.max_range,
                                  obs[i, agent, 2:2 + q])
            above = vehicles[i, agent - 1, six.IDEPTH] if agent > 0 else 0.0
            e_z = eq.target_depth(agent == LEADER, above, depth) - z  # the world's judgement
            if agent > LEADER:
                truth[i, agent - 1, 2] = e_z
                if depth.delay_depth:  # what the follower received of its predecessor's depth
                    e_z = eq.target_depth(False, received[i, agent - 1, 2], depth) - z
            obs[i, agent, 2 + q] = e_z
            clearance[i, agent] = pm.prism_clearance(state[dyn.IX], state[dyn.IY], z, prisms)
        d = obs[i, agent, 2]
        for k in range(3, 2 + q):
            d = min(d, obs[i, agent, k])
        if depth is not None:
            d = min(d, pm.vertical_fan(state[dyn.IX], state[dyn.IY], state[six.IDEPTH],
                                       state[dyn.IPSI], prisms, depth.elevation_cos,
                                       depth.elevation_sin, depth.bottom, env.max_range,
                                       obs[i, agent, 3 + q:]))
        sensed[i, agent] = d
        if env.ray_dropout > 0.0:
            key = noise.draw_key(seeds[i], noise.RAY_DROPOUT, steps[i], agent)
            sector_distances_dropout(state[dyn.IX], state[dyn.IY], state[dyn.IPSI], obstacles,
                                     env.n_rays, env.span, env.n_sectors, env.max_range, key,
                                     env.ray_dropout, obs[i, agent, 2:2 + q])
        if env.range_noise > 0.0:
            key = noise.draw_key(seeds[i], noise.RANGE_NOISE, steps[i], agent)
            add_range_noise(obs[i, agent, 2:2 + q], key, env.range_noise, env.max_range)


@kernel
def _true_depth_error(obs, truth, i, agent, q):
    """The agent's true e_z (SPEC §14), which rewards and terminations judge: the leader's is
    the one it observes, a follower's the one ``_observe_row`` kept in ``truth``."""
    return obs[i, agent, 2 + q] if agent == LEADER else truth[i, agent - 1, 2]


@kernel
def _reset_rows(
    mask, seeds, starts, vehicles, current, rng, history, head, steps, done, obstacles,
    current_params, env, tracking, obs, received, clearance, sensed, truth, tracking_err,
    depth, prisms, scratch,
):  # fmt: skip
    """Start a new episode in every row of ``mask`` (its seed in ``seeds``; agent k starts at
    ``starts[k]``)."""
    for i in range(vehicles.shape[0]):
        if not mask[i]:
            continue
        rng[i] = seeds[i]
        gm.reset_current(rng, i, current, current_params)
        for agent in range(vehicles.shape[1]):
            state = vehicles[i, agent]
            state[:] = 0.0
            state[dyn.IX] = starts[agent, 0]
            state[dyn.IY] = starts[agent, 1]
            state[dyn.IPSI] = env.start_heading
            state[dyn.IU] = env.start_speed
            state[dyn.IOMEGA] = env.start_rotor
            if env.model == 1:
                state[six.IDEPTH] = env.start_depth
            if depth is not None:  # each at its target depth, its set-point there
                state[six.IDEPTH] = depth.start_depths[agent]
                state[six.ISETPOINT] = depth.start_depths[agent]
        # history: every predecessor cruised along its initial ground velocity before t = 0
        vx = env.start_speed * math.cos(env.start_heading) + current[i, 0] * current[i, 1]
        vy = env.start_speed * math.sin(env.start_heading) + current[i, 0] * current[i, 2]
        length = history.shape[2]
        head[i] = length - 1
        for p in range(history.shape[1]):
            for k in range(length):
                back = (length - 1 - k) * env.dt
                history[i, p, k, 0] = starts[p, 0] - vx * back
                history[i, p, k, 1] = starts[p, 1] - vy * back
                if depth is not None:  # ... at its start depth
                    history[i, p, k, 2] = depth.start_depths[p]
        steps[i] = 0
        done[i] = False
        _observe_row(i, vehicles, history, head, obstacles, env, seeds, steps, obs, received,
                     clearance, sensed, truth, depth, prisms, scratch)
        for f in range(truth.shape[1]):
            tracking_err[i, f] = eq.tracking_error(truth[i, f, 0], truth[i, f, 1], tracking)


@kernel
def _step_rows(
    actions, tables, vehicles, current, rng, seeds, history, head, steps, done, obstacles,
    vehicle_params, six_dof_params, current_params, env, reward_params, obstacle_bands,
    termination, tracking, obs, reward, terminated, truncated, success, reason, agent_reason,
    received, clearance, sensed, truth, tracking_err, active, rudder, rotor, depth, prisms,
    scratch,
):  # fmt: skip
    """Advance every row not done by one control step: its actions, the physics substeps, the
    observations, why the episode ends (``equations``: each agent's failures, collisions, the
    area, ``episode_end``) and the rewards. ``rudder``, ``rotor`` (A,) are scratch.
    ``six_dof_params`` is None for the planar model and ``depth`` None outside the 3-D task:
    numba then prunes those branches, so a planar job runs the same planar code (a fresh
    cache's first planar compile: 76 s with the 6-DOF step a separate function, 86 s inlined;
    CHANGELOG.md, 2026-12-24).

    Flat arguments, not named tuples of them: numba dispatches a tuple of arrays more slowly
    (one row, ``_reset_rows``: 7.1 us a call flat, 15.2 us with plain tuples, 18.6 us with
    named ones; measured 2026-12-20 on a 2-core AMD EPYC under load), a quarter of a one-row
    step; the names are ``StepOutput``'s where the kernel fills a field of it.

    Long because it is the environment's one compiled step (numba): splitting it would pass
    the same arrays to each piece in the innermost loop."""
    length = history.shape[2]
    agents = vehicles.shape[1]
    for i in range(vehicles.shape[0]):
        for agent in range(agents):
            reward[i, agent] = 0.0
        terminated[i] = False
        truncated[i] = False
        success[i] = False
        if done[i]:
            active[i] = False
            continue
        active[i] = True
        for agent in range(agents):
            rudder[agent] = env.fin1_sign * tables[agent, actions[i, agent], 0]
            rotor[agent] = tables[agent, actions[i, agent], 1]
            if depth is not None:  # the set-point moves at the chosen rate, within its limits
                state = vehicles[i, agent]
                state[six.ISETPOINT] = min(max(
                    state[six.ISETPOINT] + tables[agent, actions[i, agent], 2]
                    * depth.control_period, depth.set_low), depth.set_high)
        for _ in range(env.substeps):
            current_x, current_y = gm.step_current(rng, i, current, current_params)
            for agent in range(agents):
                if six_dof_params is None:
                    dyn.advance(vehicles[i, agent], rudder[agent], rotor[agent], current_x,
                                current_y, vehicle_params, env.integrator)
                else:
                    six.advance(vehicles[i, agent], rudder[agent], rotor[agent], current_x,
                                current_y, six_dof_params, env.integrator)
            newest = (head[i] + 1) % length
            head[i] = newest
            for p in range(history.shape[1]):
                history[i, p, newest, 0] = vehicles[i, p, dyn.IX]
                history[i, p, newest, 1] = vehicles[i, p, dyn.IY]
                if depth is not None:
                    history[i, p, newest, 2] = vehicles[i, p, six.IDEPTH]
        steps[i] += 1
        _observe_row(i, vehicles, history, head, obstacles, env, seeds, steps, obs, received,
                     clearance, sensed, truth, depth, prisms, scratch)
        agent_reason[i, LEADER] = eq.leader_failure(obs[i, LEADER, 0], obs[i, LEADER, 1],
                                                    sensed[i, LEADER], termination)
        for f in range(1, agents):
            agent_reason[i, f] = eq.follower_failure(truth[i, f - 1, 0], truth[i, f - 1, 1],
                                                     sensed[i, f], termination)
        if depth is not None:
            for agent in range(agents):
                agent_reason[i, agent] |= eq.depth_failure(
                    agent == LEADER, vehicles[i, agent, six.IDEPTH],
                    _true_depth_error(obs, truth, i, agent, env.n_sectors), depth)
        for a in range(agents):
            for b in range(a + 1, agents):
                if eq.vehicles_collide(vehicles[i, a, dyn.IX], vehicles[i, a, dyn.IY],
                                       vehicles[i, b, dyn.IX], vehicles[i, b, dyn.IY],
                                       termination):
                    agent_reason[i, a] |= eq.VEHICLE_COLLISION
                    agent_reason[i, b] |= eq.VEHICLE_COLLISION
        leader_x = vehicles[i, LEADER, dyn.IX]
        failures = 0
        for agent in range(agents):
            own = agent_reason[i, agent]
            if agent == LEADER:
                reward[i, agent] = eq.leader_reward(obs[i, LEADER, 0], obs[i, LEADER, 1],
                                                    sensed[i, LEADER], own != 0,
                                                    reward_params, obstacle_bands)
            else:
                reward[i, agent] = eq.follower_reward(truth[i, agent - 1, 0],
                                                      truth[i, agent - 1, 1], sensed[i, agent],
                                                      own != 0, reward_params, obstacle_bands)
            if depth is not None:
                reward[i, agent] += eq.depth_reward(
                    _true_depth_error(obs, truth, i, agent, env.n_sectors), depth)
            own |= eq.left_area(agent == LEADER, vehicles[i, agent, dyn.IX],
                                vehicles[i, agent, dyn.IY], leader_x, termination)
            agent_reason[i, agent] = own
            failures |= own
        code = eq.episode_end(failures, leader_x, steps[i], termination)
        success[i] = code == eq.GOAL
        truncated[i] = code == eq.TIME_LIMIT
        terminated[i] = code != 0 and code != eq.TIME_LIMIT
        reason[i] = code
        done[i] = code != 0
        for f in range(truth.shape[1]):
            tracking_err[i, f] = eq.tracking_error(truth[i, f, 0], truth[i, f, 1], tracking)


@kernel
def _next_episode_seeds(mask, row_base, row_local, episode, seeds):
    for i in range(mask.shape[0]):
        if mask[i]:
            episode[i] += 1
            seeds[i] = gm.episode_seed(row_base[i], row_local[i], episode[i])


@kernel
def _first_episode_seeds(row_base, row_local, seeds):
    for i in range(seeds.shape[0]):
        seeds[i] = gm.episode_seed(row_base[i], row_local[i], 0)


def agent_actions(config: Config, agent: str) -> list[tuple[str, float, float, float]]:
    """An agent's action table (its role's, Tables 1-2) as (name, fin1, rotor, depth rate): in
    the 3-D task (SPEC §14) every action once per ``three_d.depth_rates`` entry (index
    k * rates + j: action k at rate j), else the rate 0."""
    table = getattr(config.actions, agent_role(agent))
    if not config.three_d.enabled:
        return [(a.name, a.fin1, a.rotor, 0.0) for a in table]
    return [(f"{a.name}, depth {rate:+g} m/s", a.fin1, a.rotor, rate)
            for a in table for rate in config.three_d.depth_rates]


def action_counts(config: Config) -> tuple[int, ...]:
    """The size of each agent's action table (``config.agents`` order), by its role."""
    return tuple(len(agent_actions(config, a)) for a in config.agents)


def _action_tables(config: Config) -> np.ndarray:
    """(A, K, 3) [Fin1, rotor, depth rate] of every agent's action table, zero-padded to the
    longest (K actions)."""
    rows = [[a[1:] for a in agent_actions(config, agent)] for agent in config.agents]
    tables = np.zeros((len(rows), max(len(r) for r in rows), 3))
    for k, row in enumerate(rows):
        tables[k, :len(row)] = row
    return tables


def _checked_obstacles(obstacles) -> np.ndarray:
    """The ``obstacles`` argument as a float (K, 3) array of finite [x, y, radius > 0]."""
    a = np.asarray(obstacles, dtype=float)
    if a.ndim != 2 or a.shape[1] != 3:
        raise ValueError(f"obstacles argument: expected a (K, 3) array of [x, y, radius], got "
                         f"shape {a.shape}")
    if not np.isfinite(a).all() or (a[:, 2] <= 0).any():
        raise ValueError("obstacles argument: every [x, y, radius] must be finite with "
                         f"radius > 0, got {a.tolist()!r}")
    return np.ascontiguousarray(a)


class FormationBatch:
    """N parallel episodes of one task (see the module docstring for row handling)."""

    def __init__(
        self,
        num_envs: int,
        task: str = "original",
        config: Config | None = None,
        delay_s: float | None = None,
        obstacles: np.ndarray | None = None,
    ) -> None:
        """``obstacles``: a (K, 3) array of [x, y, radius] (m) that replaces ``task``'s layout,
        e.g. a generated one (``auvpaper.sim.layouts``).

        Long because it allocates every state, parameter and output array of the batch in
        one place, so that ``step`` and ``reset`` only fill them."""
        if int(num_envs) != num_envs or num_envs < 1:
            raise ValueError(f"num_envs must be a positive integer, got {num_envs!r}")
        self.config = config if config is not None else load_config()
        cfg = self.config
        self.task = task
        self.num_envs = int(num_envs)
        three_d = cfg.three_d.enabled
        if (not three_d and obstacles is None and task not in cfg.tasks
                and task in cfg.three_d.tasks):
            raise ValueError(f"task {task!r} is a 3-D task (config three_d.tasks): it needs "
                             "three_d.enabled and vehicle.model six_dof (or the views' "
                             "three_d=True; auvpaper.config.with_three_d)")
        if three_d:  # obstacles with height (SPEC §14); given circles stand surface to seabed
            self.obstacles = np.zeros((0, 3))
            self.prisms = (pm.task_prisms(cfg, task) if obstacles is None
                           else pm.full_height(_checked_obstacles(obstacles), cfg.three_d.bottom))
            self.depth = eq.depth_params(cfg, pm.route_depth(cfg, task) if obstacles is None
                                         else cfg.vehicle.six_dof.depth)
        else:
            self.obstacles = (task_obstacles(cfg, task) if obstacles is None
                              else _checked_obstacles(obstacles))
            self.prisms, self.depth = np.zeros((0, 7)), None
        self._standing = self.prisms.copy()  # as the task stands (raise_obstacles' full height)
        self._scratch = np.zeros((len(self.prisms), 3))
        if delay_s is not None:  # an argument overriding world.delay_s obeys its schema entry
            check_value("world.delay_s", delay_s, "delay_s argument")
        delay = float(cfg.world.delay_s if delay_s is None else delay_s)
        self.delay_s = delay
        sim = cfg.sim
        self.vehicle = dyn.vehicle_params(cfg.vehicle, sim.dt)
        self.model = cfg.vehicle.model
        # the 6-DOF model's parameters, None for the planar model (``_step_rows``)
        self.motion = (six.six_dof_params(cfg.vehicle, sim.dt, commanded=three_d)
                       if self.model == "six_dof" else None)
        self.current_params = gm.current_params(cfg.current, sim.dt)
        self.reward_params, self.bands = eq.reward_params(cfg)
        self.termination_params = eq.termination_params(cfg)
        self.tracking_params = eq.tracking_params(cfg)
        w, s = cfg.world, cfg.sensors
        self.params = EnvParams(
            dt=sim.dt,
            substeps=sim.substeps,
            integrator=dyn.INTEGRATORS[sim.integrator],
            fin1_sign=cfg.vehicle.rudder.fin1_sign,
            n_rays=s.rays,
            span=s.span,
            n_sectors=s.sectors,
            max_range=s.range,
            lookahead=w.lookahead,
            delay_steps=delay / sim.dt,
            range_noise=s.range_noise_sigma,
            ray_dropout=s.ray_dropout,
            packet_loss=w.packet_loss,
            start_heading=w.start.heading,
            start_rotor=w.start.rotor,
            start_speed=dyn.steady_speed(self.vehicle, w.start.rotor),
            model=MODELS[cfg.vehicle.model],
            start_depth=cfg.vehicle.six_dof.depth,
        )
        self.agents = cfg.agents
        self.num_agents = a_n = len(self.agents)
        self.starts = eq.start_positions(cfg)  # (A, 2)
        self.tables = _action_tables(cfg)  # (A, K, 2)
        self.num_actions = action_counts(cfg)
        self.obs_size = eq.observation_size(cfg)
        self.obs_scale = observation_scale(cfg)  # (A, 2+q)
        n = self.num_envs
        history = int(math.floor(self.params.delay_steps)) + 2
        state_size = (six.STATE_SIZE_3D if three_d else six.STATE_SIZE
                      if self.model == "six_dof" else dyn.STATE_SIZE)
        self._veh = np.zeros((n, a_n, state_size))
        self._cur = np.zeros((n, 3))
        self._rng = np.zeros(n, dtype=np.uint64)
        channels = 3 if three_d else 2  # x, y (and depth in the 3-D task)
        self._hist = np.zeros((n, a_n - 1, history, channels))  # predecessors' recent states
        self._head = np.zeros(n, dtype=np.int64)
        self._tstep = np.zeros(n, dtype=np.int64)
        self._done = np.ones(n, dtype=bool)
        self._obs = np.zeros((n, a_n, self.obs_size))
        self._recv = np.zeros((n, a_n - 1, channels))
        self._clear = np.zeros((n, a_n))
        self._sensed = np.zeros((n, a_n))  # clean d per agent, recomputed at every observation
        self._truth = np.zeros((n, a_n - 1, channels))  # each follower's true (g_F, a_F, e_z)
        self._terr = np.zeros((n, a_n - 1))
        self._reason = np.zeros(n, dtype=np.int32)
        self._agent_reason = np.zeros((n, a_n), dtype=np.int32)
        self._rudder = np.zeros(a_n)  # scratch of the step kernel
        self._rotor = np.zeros(a_n)
        self._row_base = np.zeros(n, dtype=np.uint64)  # base seed of each row's block
        self._row_local = np.arange(n, dtype=np.int64)  # index of the row within its block
        self._episode = np.zeros(n, dtype=np.int64)
        self._seeds = np.zeros(n, dtype=np.uint64)
        self._started = False

    # ------------------------------------------------------------------ API

    @property
    def done(self) -> np.ndarray:
        """(N,) rows whose episode has ended and waits for ``reset_done``."""
        return self._done.copy()

    def raise_obstacles(self, height: float) -> None:
        """Set the 3-D task's obstacles at ``height`` (0 flat, 1 as the task stands) of their
        extent from their base (``prisms.risen``), for every row from the next step on: the
        training curriculum of ``three_d.obstacle_rise``."""
        self.prisms[:] = pm.risen(self._standing, height, self.config.three_d.bottom)

    def reset(self, seed: int | list[int] | None = None, episode_seeds=None) -> StepOutput:
        """Start a new episode in every row.

        With ``seed`` (default 0), row i's episode k gets ``episode_seed(seed, i, k)``; with a
        list of K seeds, row i = j * (N / K) + r gets ``episode_seed(seed[j], r, k)``; with
        ``episode_seeds`` (N,) the rows replay exactly those episodes.
        """
        n = self.num_envs
        if episode_seeds is not None:
            seeds = np.asarray(episode_seeds)
            if seeds.shape != (n,) or not np.issubdtype(seeds.dtype, np.integer):
                raise ValueError(f"episode_seeds must be {n} integers, got shape {seeds.shape}")
            seeds = seeds.astype(np.uint64)
        else:
            bases = [0] if seed is None else (list(seed) if np.ndim(seed) else [seed])
            if any(int(b) != b or b < 0 for b in bases) or n % len(bases):
                raise ValueError(f"seed must be a non-negative integer or a list of them that "
                                 f"divides the {n} rows into equal blocks, got {seed!r}")
            block = n // len(bases)
            self._row_base[:] = np.repeat(np.array(bases, dtype=np.uint64), block)
            self._row_local[:] = np.tile(np.arange(block), len(bases))
            self._episode[:] = 0
            seeds = np.zeros(n, dtype=np.uint64)
            _first_episode_seeds(self._row_base, self._row_local, seeds)
        self._seeds[:] = seeds
        self._reset_mask(np.ones(n, dtype=bool))
        self._started = True
        return self._output(np.zeros((n, self.num_agents)), np.zeros(n, bool),
                            np.zeros(n, bool), np.zeros(n, bool), np.ones(n, bool))

    def reset_done(self, rows=None, episode_seeds=None) -> StepOutput:
        """Start the next episode in every finished row (or in the rows of the boolean ``rows``
        mask, finished or not); other rows are reported unchanged. With ``episode_seeds`` (N,)
        the restarted rows take those seeds instead of their next derived ones."""
        self._require_started()
        if rows is None:
            mask = self._done.copy()
        else:
            mask = np.asarray(rows, dtype=bool)
            if mask.shape != (self.num_envs,):
                raise ValueError(f"rows must be a ({self.num_envs},) mask, got {mask.shape}")
        if episode_seeds is None:
            _next_episode_seeds(mask, self._row_base, self._row_local, self._episode, self._seeds)
        else:
            seeds = np.asarray(episode_seeds)
            if seeds.shape != (self.num_envs,):
                raise ValueError(f"episode_seeds must have shape ({self.num_envs},)")
            self._seeds[mask] = seeds[mask].astype(np.uint64)
        self._reset_mask(mask)
        n = self.num_envs
        return self._output(np.zeros((n, self.num_agents)), np.zeros(n, bool),
                            np.zeros(n, bool), np.zeros(n, bool), mask)

    def step(self, *actions) -> StepOutput:
        """Advance every unfinished row by one control period: one array of N action indices
        per agent, in the order of ``agents`` (the leader's, then each follower's)."""
        self._require_started()
        if len(actions) != self.num_agents:
            raise ValueError(f"step takes one action array per agent {list(self.agents)}, "
                             f"got {len(actions)}")
        acts = np.stack([self._check_actions(agent, a, self.num_actions[k], agent_role(agent))
                         for k, (agent, a) in enumerate(zip(self.agents, actions, strict=True))],
                        axis=1)
        n = self.num_envs
        rew = np.zeros((n, self.num_agents))
        term = np.zeros(n, bool)
        trunc = np.zeros(n, bool)
        succ = np.zeros(n, bool)
        active = np.zeros(n, bool)
        _step_rows(
            acts, self.tables, self._veh, self._cur, self._rng, self._seeds, self._hist,
            self._head, self._tstep, self._done, self.obstacles, self.vehicle, self.motion,
            self.current_params, self.params, self.reward_params, self.bands,
            self.termination_params, self.tracking_params,
            self._obs, rew, term, trunc, succ, self._reason, self._agent_reason, self._recv,
            self._clear, self._sensed, self._truth, self._terr, active, self._rudder, self._rotor,
            self.depth, self.prisms, self._scratch,
        )  # fmt: skip
        return self._output(rew, term, trunc, succ, active)

    def current(self) -> np.ndarray:
        """(N, 2) current velocity (m/s) in the inertial frame."""
        return self._cur[:, :1] * self._cur[:, 1:]

    _STATE_ARRAYS = ("_veh", "_cur", "_rng", "_hist", "_head", "_tstep", "_done", "_obs",
                     "_recv", "_clear", "_terr", "_reason", "_agent_reason", "_episode",
                     "_seeds", "_row_base", "_row_local")

    def get_state(self, rows: slice | None = None) -> dict:
        """Everything needed to continue these episodes exactly (for resumable training); with
        ``rows``, only those rows (one training run's block of a shared batch)."""
        rows = slice(None) if rows is None else rows
        state = {name: getattr(self, name)[rows].copy() for name in self._STATE_ARRAYS}
        state["_started"] = self._started
        return state

    def set_state(self, state: dict, rows: slice | None = None) -> None:
        """Restore a ``get_state`` snapshot into the same rows of an environment of this kind."""
        rows = slice(None) if rows is None else rows
        for name in self._STATE_ARRAYS:
            current = getattr(self, name)[rows]
            value = np.asarray(state[name]).astype(current.dtype)
            if value.shape != current.shape:
                raise ValueError(f"environment state {name} has shape {value.shape}, "
                                 f"expected {current.shape}")
            current[...] = value
        self._started = bool(state["_started"])

    # ------------------------------------------------------------------ internals

    def _require_started(self) -> None:
        if not self._started:
            raise RuntimeError("call reset() before step()")

    def _check_actions(self, agent: str, actions, count: int, role: str) -> np.ndarray:
        arr = np.asarray(actions)
        if arr.shape == () and self.num_envs == 1:
            arr = arr.reshape(1)
        if arr.shape != (self.num_envs,):
            raise ValueError(
                f"{agent} actions must have shape ({self.num_envs},), got {arr.shape}"
            )
        if not np.issubdtype(arr.dtype, np.integer):
            if not (np.issubdtype(arr.dtype, np.floating) and np.all(np.mod(arr, 1) == 0)):
                bad = arr.flat[0] if arr.size else arr
                raise ValueError(
                    f"{agent} action must be an integer index into its table, got {bad!r}"
                )
        arr = arr.astype(np.int64)
        bad = (arr < 0) | (arr >= count)
        if bad.any():
            raise ValueError(
                f"{agent} action {int(arr[bad][0])} is out of range: the {agent} has {count} "
                f"actions (0..{count - 1}, config key actions.{role})"
            )
        return arr

    def _reset_mask(self, mask: np.ndarray) -> None:
        _reset_rows(
            mask, self._seeds, self.starts, self._veh, self._cur, self._rng, self._hist,
            self._head, self._tstep, self._done, self.obstacles, self.current_params,
            self.params, self.tracking_params, self._obs, self._recv, self._clear,
            self._sensed, self._truth, self._terr, self.depth, self.prisms, self._scratch,
        )  # fmt: skip
        self._reason[mask] = 0
        self._agent_reason[mask] = 0

    def _output(self, rew, term, trunc, succ, active) -> StepOutput:
        v = self._veh
        obs = self._obs.copy()
        return StepOutput(
            obs=obs,
            obs_norm=eq.normalise(obs, self.obs_scale),
            reward=rew,
            terminated=term,
            truncated=trunc,
            success=succ,
            reason=self._reason.copy(),
            agent_reason=self._agent_reason.copy(),
            position=v[:, :, dyn.IX : dyn.IY + 1].copy(),
            heading=v[:, :, dyn.IPSI].copy(),
            speed=np.hypot(v[:, :, dyn.IU], v[:, :, dyn.IV]),
            clearance=self._clear.copy(),
            tracking_error=self._terr.copy(),
            received=self._recv.copy(),
            steps=self._tstep.copy(),
            active=active,
            episode_seed=self._seeds.copy(),
            attitude=(np.stack(list(six.attitude(v).values()), axis=-1)
                      if self.model == "six_dof" else None),
            sensed=self._sensed.copy() if self.depth is not None else None,
        )
