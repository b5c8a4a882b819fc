"""The paper's equations on hand-computed states (Eq. 14-22 and the terminating conditions)."""

import math

import numpy as np
import pytest

from auvpaper.env import equations as eq


@pytest.fixture(scope="module")
def params(config):
    rp, bands = eq.reward_params(config)
    return rp, bands, eq.termination_params(config), eq.tracking_params(config)


def test_wrap_angle_is_half_open():
    assert eq.wrap_angle(math.pi) == pytest.approx(math.pi)
    assert eq.wrap_angle(-math.pi) == pytest.approx(math.pi)
    assert eq.wrap_angle(3 * math.pi / 2) == pytest.approx(-math.pi / 2)
    assert eq.wrap_angle(0.3 + 4 * math.pi) == pytest.approx(0.3)


def test_leader_observation_signs():
    # on the route, heading along it: no deviation
    assert eq.leader_observation(0.0, 0.0, 15.0) == (0.0, 0.0)
    # right of the route (y < 0) heading +x: c is to the left, so a_L > 0; g_L is a distance (E4)
    g, a = eq.leader_observation(-3.0, 0.0, 15.0)
    assert g == 3.0 and a == pytest.approx(math.atan2(3.0, 15.0)) and a > 0
    g, a = eq.leader_observation(3.0, 0.2, 15.0)
    assert g == 3.0 and a == pytest.approx(-math.atan2(3.0, 15.0) - 0.2)


def test_follower_observation():
    g, a = eq.follower_observation(0.0, 0.0, 0.0, 12.0, 9.0)
    assert g == pytest.approx(15.0) and a == pytest.approx(math.atan2(9.0, 12.0))
    g, a = eq.follower_observation(0.0, 0.0, math.pi / 2, 0.0, -10.0)  # leader behind-right
    assert g == pytest.approx(10.0) and a == pytest.approx(math.pi)


@pytest.mark.parametrize("d, expected", [(25.0, 0.0), (8.0001, 0.0), (8.0, -2.0), (5.0001, -2.0),
                                         (5.0, -4.0), (2.0001, -4.0), (2.0, 0.0), (0.0, 0.0)])
def test_obstacle_reward_eq16_eq20(params, d, expected):
    _, bands, _, _ = params
    assert eq.obstacle_reward(d, bands) == expected


def test_leader_reward_eq15_to_17(params):
    rp, bands, _, _ = params
    # Eq. 15 alone: -|a|/3.14 + |1 - g/30|
    assert eq.leader_reward(6.0, -0.314, 25.0, False, rp, bands) == pytest.approx(-0.1 + 0.8)
    assert eq.leader_reward(0.0, 0.0, 25.0, False, rp, bands) == pytest.approx(1.0)
    # + Eq. 16
    assert eq.leader_reward(0.0, 0.0, 6.0, False, rp, bands) == pytest.approx(1.0 - 2.0)
    assert eq.leader_reward(0.0, 0.0, 3.0, False, rp, bands) == pytest.approx(1.0 - 4.0)
    # + Eq. 17 (each terminating condition of the leader earns -200)
    assert eq.leader_reward(30.0, 0.0, 25.0, True, rp, bands) == pytest.approx(0.0 - 200.0)
    assert eq.leader_reward(0.0, 0.0, 1.0, True, rp, bands) == pytest.approx(1.0 - 200.0)


def test_follower_reward_eq19_to_21(params):
    rp, bands, _, _ = params
    # Eq. 19: -3|a|/3.14 + |1 - |g - 15|/10|
    assert eq.follower_reward(15.0, 0.0, 25.0, False, rp, bands) == pytest.approx(1.0)
    assert eq.follower_reward(20.0, 0.314, 25.0, False, rp, bands) == pytest.approx(-0.3 + 0.5)
    assert eq.follower_reward(12.0, -0.157, 25.0, False, rp, bands) == pytest.approx(-0.15 + 0.7)
    assert eq.follower_reward(15.0, 0.0, 7.0, False, rp, bands) == pytest.approx(1.0 - 2.0)
    assert eq.follower_reward(15.0, 0.0, 4.0, False, rp, bands) == pytest.approx(1.0 - 4.0)
    assert eq.follower_reward(26.0, 0.0, 25.0, True, rp, bands) == pytest.approx(0.1 - 200.0)


@pytest.mark.parametrize(
    "g, a, d, bits",
    [
        (0.0, 0.0, 25.0, 0),
        (29.99, 0.0, 25.0, 0),
        (30.0, 0.0, 25.0, eq.LEADER_ROUTE),
        (0.0, math.pi, 25.0, eq.LEADER_HEADING),  # E5: reachable only at exactly pi
        (0.0, 3.14, 25.0, 0),
        (0.0, 0.0, 2.0, eq.LEADER_OBSTACLE),
        (0.0, 0.0, 2.01, 0),
        (31.0, math.pi, 0.0, eq.LEADER_ROUTE | eq.LEADER_HEADING | eq.LEADER_OBSTACLE),
    ],
)
def test_leader_terminating_conditions(params, g, a, d, bits):
    _, _, tp, _ = params
    assert eq.leader_failure(g, a, d, tp) == bits


@pytest.mark.parametrize(
    "g, a, d, bits",
    [
        (15.0, 0.0, 25.0, 0),
        (5.0, 0.0, 25.0, 0),
        (4.99, 0.0, 25.0, eq.FOLLOWER_NEAR),
        (25.0, 0.0, 25.0, 0),
        (25.01, 0.0, 25.0, eq.FOLLOWER_FAR),
        (15.0, math.pi / 3, 25.0, eq.FOLLOWER_HEADING),
        (15.0, -math.pi / 3, 25.0, eq.FOLLOWER_HEADING),
        (15.0, 1.04, 25.0, 0),
        (15.0, 0.0, 2.0, eq.FOLLOWER_OBSTACLE),
    ],
)
def test_follower_terminating_conditions(params, g, a, d, bits):
    _, _, tp, _ = params
    assert eq.follower_failure(g, a, d, tp) == bits


def test_the_episode_ends_in_one_place(params, config):
    t = params[2]
    w = config.world
    inside, x0 = (w.area.x[0] + 1.0, 0.0), w.area.x[0] + 1.0
    limit = w.time_limit_steps

    def end(failures=0, leader=inside, follower=inside, steps=1):
        """The same composition as the environment's step: each vehicle's area bit joins the
        agents' failures, then ``episode_end`` decides."""
        failures |= eq.left_area(True, *leader, leader[0], t)
        failures |= eq.left_area(False, *follower, leader[0], t)
        return eq.episode_end(failures, leader[0], steps, t)

    assert end() == 0  # it goes on
    assert end(steps=limit) == eq.TIME_LIMIT  # a truncation, alone
    assert end(eq.LEADER_ROUTE, steps=limit) == eq.LEADER_ROUTE  # a failure is no truncation
    outside = (x0, w.area.y[1] + 1.0)
    assert end(leader=outside) == eq.LEADER_LEFT_AREA
    assert end(follower=outside, steps=limit) == eq.FOLLOWER_LEFT_AREA
    past_goal = (max(w.x_goal, w.area.x[1]) + 1.0, 0.0)  # the goal may lie at the area's edge
    assert end(leader=past_goal) == eq.GOAL
    assert end(eq.FOLLOWER_FAR, leader=past_goal) == eq.FOLLOWER_FAR  # no success with a failure
    assert end(leader=past_goal, follower=outside) == eq.FOLLOWER_LEFT_AREA
    assert end(eq.LEADER_HEADING, leader=outside) == eq.LEADER_HEADING | eq.LEADER_LEFT_AREA


def test_tracking_error_eq22(params):
    *_, te = params
    assert eq.tracking_error(15.0, 0.0, te) == 0.0
    assert eq.tracking_error(25.0, math.pi / 3, te) == pytest.approx(2.0)
    assert eq.tracking_error(10.0, -math.pi / 6, te) == pytest.approx(0.25 + 0.25)
    g = np.array([15.0, 20.0])
    a = np.array([0.0, 0.0])
    np.testing.assert_allclose(eq.tracking_error(g, a, te), [0.0, 0.25])


def test_reason_names():
    assert eq.reason_names(eq.GOAL) == ["goal"]
    assert eq.reason_names(eq.LEADER_ROUTE | eq.FOLLOWER_FAR) == ["leader_route", "follower_far"]


def test_two_vehicles_closer_than_the_bound_collide(params, config):
    t = params[2]
    bound = config.termination.vehicle_distance_min
    assert bound == 2.0  # the obstacle bound (SPEC §12)
    assert eq.vehicles_collide(0.0, 0.0, 1.2, 1.5, t)  # 1.92 m
    assert not eq.vehicles_collide(0.0, 0.0, 1.2, 1.6, t)  # exactly 2 m: not closer
    assert not eq.vehicles_collide(10.0, 0.0, 0.0, 0.0, t)
