"""The route classifier (SPEC §13) on constructed paths past the dense closure's ring."""

import math

import numpy as np
import pytest

from auvpaper.config import load_config
from auvpaper.eval.routes import classify_route, crossings, in_opening


@pytest.fixture(scope="module")
def ring():
    return load_config().tasks["dense_closure"].rings[0]  # r = 20 m at (85, 0), open at 0 and pi


def _line(y0, y1, x0=40.0, x1=130.0, n=200):
    return np.column_stack([np.linspace(x0, x1, n), np.linspace(y0, y1, n)])


def test_a_straight_path_along_the_route_goes_through_both_openings(ring):
    path = _line(0.0, 0.0)
    # in at x = 65, out at x = 105
    assert [d for d, _ in crossings(path, ring.centre, ring.radius)] == [1, -1]
    assert classify_route(path, ring, success=True) == "through"


def test_a_path_wide_of_the_ring_goes_around(ring):
    path = _line(30.0, 30.0)  # 30 m to the side of the centre: never inside r = 20 m
    assert crossings(path, ring.centre, ring.radius) == []
    assert classify_route(path, ring, success=True) == "around"
    # a path that stops short of the ring's far side has not passed it
    assert classify_route(_line(30.0, 30.0, x1=90.0), ring, success=True) == "other"


def test_crossing_where_a_cylinder_stands_is_not_through(ring):
    # enter at angle pi (open), leave at angle pi/2 (slot 8, closed): a collision course
    t = np.linspace(0, 1, 100)[:, None]
    a, b = np.array([60.0, 0.0]), np.array([85.0, 25.0])
    path = a + t * (b - a)
    angles = [ang for _, ang in crossings(path, ring.centre, ring.radius)]
    assert len(angles) == 2 and not in_opening(angles[1], ring)
    assert classify_route(path, ring, success=True) == "other"


def test_a_failed_episode_is_failed_whatever_its_path(ring):
    assert classify_route(_line(0.0, 0.0), ring, success=False) == "failed"


def test_openings_are_the_open_slots(ring):
    step = 2 * math.pi / ring.slots
    assert in_opening(0.0, ring) and in_opening(math.pi, ring) and in_opening(-step, ring)
    assert not in_opening(2 * step, ring) and not in_opening(math.pi / 2, ring)


def test_a_rotated_ring_classifies_by_its_own_slots(ring):
    """A generated ring with an even number open turns slot 0 by half a slot: a path through
    the centre at 3 pi / 32 crosses in its open slots 1 and 17, which without the rotation
    would be slots 2 and 18 (closed)."""
    from dataclasses import replace
    turned = replace(ring, open_slots=(1, 17))
    direction = np.array([math.cos(3 * math.pi / 32), math.sin(3 * math.pi / 32)])
    far = np.asarray(ring.centre) + np.outer(np.linspace(-30, 30, 400), direction)
    path = far[::-1]  # from the +direction side to the other: in at 3 pi / 32, out opposite
    assert classify_route(path, turned, True, rotation=math.pi / 32) == "through"
    assert classify_route(path, turned, True) == "other"
