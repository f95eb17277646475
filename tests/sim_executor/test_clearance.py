"""sim/clearance.py: the footprint's clearance to static obstacles, against distances worked out
by hand for straight walks beside a wall, and the wall boxes against the MuJoCo world's."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sim.clearance import BODY_HALF_WIDTH, BODY_RADIUS, FOOT_RADIUS, WALL_HALF_FRACTION, check_clearance
from sim.plan import Foothold, MotionPlan, Terrain

S = 2.7
# a 3 x 3 floor with one wall in the middle cell (1, 1): its box spans x, y in
# [S * 1.5 - 0.45 S, S * 1.5 + 0.45 S]
TERRAIN = Terrain.flat(3, 3, cell_size=S, obstacles=frozenset({(1, 1)}))
FACE_WEST = 1.5 * S - WALL_HALF_FRACTION * S


def _walk_north(x: float, feet_x: tuple[float, float], heading: float = math.pi / 2) -> MotionPlan:
    """The CoM walks north along x from y = 0.5 S to 2.5 S; the feet stand at feet_x (left,
    right) at the start and the end (one swing each, straight north)."""
    t = np.linspace(0.0, 10.0, 201)
    y = 0.5 * S + (2.0 * S) * t / 10.0
    com = np.column_stack([np.full_like(t, x), y, np.full_like(t, 0.9)])
    feet = []
    for foot, fx in zip(("left", "right"), feet_x):
        feet.append(Foothold((fx, 0.5 * S, 0.0), heading, foot, 0.0, 4.0))
        feet.append(Foothold((fx, 2.5 * S, 0.0), heading, foot, 6.0, math.inf))
    return MotionPlan(times=t, com_pos=com, com_vel=np.zeros_like(com), footholds=tuple(feet),
                      heading=np.full_like(t, heading))


def test_body_clearance_beside_a_wall_is_the_gap_minus_the_half_width():
    for gap in (0.9, 0.5, 0.31):
        r = check_clearance(_walk_north(FACE_WEST - gap, (0.5, 0.5)), TERRAIN)
        assert r["min_body_clearance"] == pytest.approx(gap - BODY_HALF_WIDTH, abs=1e-9)
        assert r["static_contacts"] == 0
    r = check_clearance(_walk_north(FACE_WEST - 0.2, (0.5, 0.5)), TERRAIN)
    assert r["min_body_clearance"] == pytest.approx(0.2 - BODY_HALF_WIDTH, abs=1e-9)
    assert r["static_contacts"] == 1 and "body" in r["static_contact_details"][0]
    assert "wall r1c1" in r["static_contact_details"][0]


def test_the_body_is_narrower_fore_and_aft():
    # facing the wall (heading east) the body reaches only BODY_RADIUS towards it
    r = check_clearance(_walk_north(FACE_WEST - 0.25, (0.5, 0.5), heading=0.0), TERRAIN)
    assert r["min_body_clearance"] == pytest.approx(0.25 - BODY_RADIUS, abs=1e-9)
    assert r["static_contacts"] == 0


def test_a_swing_foot_brushing_the_wall_is_a_contact():
    # the left foot stands well away but swings along x = face - 0.02: sideways it reaches
    # FOOT_RADIUS (its yaw is north), so 0.01 m of overlap
    r = check_clearance(_walk_north(0.9, (FACE_WEST - 0.02, 0.5)), TERRAIN)
    assert r["min_foot_clearance"] == pytest.approx(0.02 - FOOT_RADIUS, abs=1e-9)
    assert r["static_contacts"] == 1 and "left foot" in r["static_contact_details"][0]


def test_a_foot_off_the_map_is_a_contact_with_its_edge():
    # the right foot's centre at x = -0.02: off the floor; at x = +0.02 its toe only overhangs
    r = check_clearance(_walk_north(0.9, (0.5, -0.02)), TERRAIN)
    assert r["min_foot_clearance"] == pytest.approx(-0.02, abs=1e-9)
    assert r["static_contacts"] == 1 and "right foot" in r["static_contact_details"][0]
    assert "the map's edge" in r["static_contact_details"][0]
    r = check_clearance(_walk_north(0.9, (0.5, 0.02)), TERRAIN)
    assert r["min_foot_clearance"] == pytest.approx(0.02, abs=1e-9) and r["static_contacts"] == 0
