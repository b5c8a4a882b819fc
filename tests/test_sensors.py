"""Rangefinder sectors: the analytic form equals casting all 600 rays (SPEC §4)."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from auvpaper.sim.sensors import sector_distances, sector_distances_bruteforce

RAYS, SPAN, SECTORS, RANGE = 600, 2 * math.pi / 3, 6, 25.0


def analytic(px, py, psi, obstacles):
    out = np.empty(SECTORS)
    clearance = sector_distances(px, py, psi, np.asarray(obstacles, float).reshape(-1, 3),
                                 RAYS, SPAN, SECTORS, RANGE, out)
    return out, clearance


coord = st.floats(-40, 40, allow_nan=False)
obstacle = st.tuples(coord, coord, st.floats(0.2, 6.0))


@settings(max_examples=400, deadline=None)
@given(px=st.floats(-10, 10), py=st.floats(-10, 10), psi=st.floats(-7, 7),
       obstacles=st.lists(obstacle, min_size=0, max_size=8))
def test_analytic_equals_bruteforce(px, py, psi, obstacles):
    got, _ = analytic(px, py, psi, obstacles)
    ref = sector_distances_bruteforce(px, py, psi, np.array(obstacles).reshape(-1, 3), RAYS,
                                      SPAN, SECTORS, RANGE)
    np.testing.assert_allclose(got, ref, rtol=0, atol=1e-9)


@settings(max_examples=200, deadline=None)
@given(psi=st.floats(-math.pi, math.pi), bearing=st.floats(-1.2, 1.2), dist=st.floats(2.0, 27.0))
def test_analytic_equals_bruteforce_near_the_edges(psi, bearing, dist):
    """Obstacles at the span's edges, at sector borders and at the edge of the range."""
    obs = [(dist * math.cos(psi + bearing), dist * math.sin(psi + bearing), 1.5)]
    got, _ = analytic(0.0, 0.0, psi, obs)
    ref = sector_distances_bruteforce(0.0, 0.0, psi, np.array(obs), RAYS, SPAN, SECTORS, RANGE)
    np.testing.assert_allclose(got, ref, rtol=0, atol=1e-9)


def test_inside_an_obstacle_reads_zero():
    got, clearance = analytic(0.0, 0.0, 0.3, [(0.5, 0.2, 1.5), (10.0, 0.0, 1.0)])
    assert np.all(got == 0.0) and clearance < 0
    assert np.all(sector_distances_bruteforce(0, 0, 0.3, np.array([[0.5, 0.2, 1.5]]), RAYS, SPAN,
                                              SECTORS, RANGE) == 0.0)


def test_nothing_in_range_reads_the_range():
    got, clearance = analytic(0.0, 0.0, 0.0, [(40.0, 0.0, 1.5), (-5.0, 0.0, 1.0)])
    assert np.all(got == RANGE)
    assert clearance == 4.0  # the one behind is not seen but is the nearest


def test_sector_order_right_to_left():
    """Sector 1 (index 0) is the right-most: an obstacle to the right shows there only."""
    right, _ = analytic(0.0, 0.0, 0.0, [(10.0 * math.cos(-0.9), 10.0 * math.sin(-0.9), 1.0)])
    left, _ = analytic(0.0, 0.0, 0.0, [(10.0 * math.cos(0.9), 10.0 * math.sin(0.9), 1.0)])
    assert right[0] < RANGE and np.all(right[1:] == RANGE)
    assert left[-1] < RANGE and np.all(left[:-1] == RANGE)
    ahead, _ = analytic(0.0, 0.0, 0.0, [(10.0, 0.0, 1.0)])
    assert ahead[2] == pytest.approx(9.0, abs=1e-3)  # straddles sectors 3 and 4 (rays 299, 300)
    assert ahead[3] == pytest.approx(ahead[2], abs=1e-12)
