"""sim/plan.py: grid <-> world geometry, fine heights, plan validation, JSON round trip."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from sim.plan import (CoarseState, Foothold, MotionPlan, Terrain, plan_from_dict, plan_to_dict,
                      stair_flight, terrain_from_dict, terrain_to_dict)


def _terrain() -> Terrain:
    ground = ((0.0, 0.0, 0.0), (-0.3, -0.3, -0.3))
    steps = stair_flight((2.7, 1.35), yaw=0.0, width=1.0, depth=0.4, tops=(-0.2, -0.1))
    return Terrain(rows=2, cols=3, ground=ground, obstacles={(0, 2)}, stairs=steps,
                   goals=((0, 0), (1, 2)), names={"pickup": (0, 0)})


def test_cell_geometry_row0_is_north():
    t = _terrain()
    # row 1 (south row) starts at y = 0; row 0 is above it
    assert t.cell_center((1, 0)) == pytest.approx((1.35, 1.35))
    assert t.cell_center((0, 2)) == pytest.approx((6.75, 4.05))
    for cell in [(r, c) for r in range(2) for c in range(3)]:
        assert t.cell_of(*t.cell_center(cell)) == cell
        x0, x1, y0, y1 = t.cell_bounds(cell)
        assert (x1 - x0, y1 - y0) == pytest.approx((2.7, 2.7))
    assert t.cell_of(-0.1, 1.0) is None and t.cell_of(1.0, 5.5) is None


def test_height_at_cells_and_stairs():
    t = _terrain()
    assert t.height_at(1.0, 4.0) == 0.0          # north room
    assert t.height_at(1.0, 1.0) == -0.3         # south room, lower
    # the flight starts at x = 2.7 in the south row and rises in +x: two steps 0.4 m deep
    assert t.height_at(2.9, 1.35) == -0.2
    assert t.height_at(3.3, 1.35) == -0.1
    assert t.height_at(3.6, 1.35) == -0.3        # past the flight
    assert t.height_at(2.9, 0.5) == -0.3         # beside the flight (width 1 m)


def test_stair_flight_other_direction():
    steps = stair_flight((0.0, 0.0), yaw=-math.pi / 2, width=2.0, depth=0.5, tops=(1.0, 2.0))
    assert (steps[1].y_min, steps[1].y_max) == pytest.approx((-1.0, -0.5))
    assert (steps[1].x_min, steps[1].x_max) == pytest.approx((-1.0, 1.0))
    with pytest.raises(ValueError):
        stair_flight((0, 0), yaw=0.3, width=1, depth=1, tops=(1,))


def test_terrain_validation():
    with pytest.raises(ValueError):
        Terrain(rows=1, cols=2, ground=((0.0,),))
    with pytest.raises(ValueError):
        Terrain.flat(1, 2, obstacles={(3, 3)})


def _plan() -> MotionPlan:
    times = np.linspace(0, 1, 5)
    com = np.stack([times, np.zeros(5), np.ones(5)], axis=1)
    feet = (Foothold((0, 0.1, 0), 0.0, "left", -math.inf, 0.5),
            Foothold((0, -0.1, 0), 0.0, "right", -math.inf, math.inf),
            Foothold((0.5, 0.1, 0), math.pi / 2, "left", 0.8, math.inf))
    coarse = (CoarseState(0.0, (1, 0), 0, (0, 2), True, {(1, 0), (1, 1)}, {(0, 2)}),)
    return MotionPlan(times, com, np.tile([1.0, 0, 0], (5, 1)), feet,
                      obstacle_times=np.array([0.0, 1.0]), obstacle_xy=[[5.0, 4.0], [5.0, 1.0]],
                      coarse=coarse, info={"seed": 3})


def test_plan_queries():
    p = _plan()
    assert p.com_at(0.5) == pytest.approx([0.5, 0, 1])
    assert p.obstacle_at(0.25) == pytest.approx([5.0, 3.25])
    assert p.stance_feet(0.25) == ("left", "right")
    assert p.stance_feet(0.6) == ("right",)
    assert p.torso_yaw(0.9) == pytest.approx(math.pi / 4)


def test_plan_validation():
    p = _plan()
    with pytest.raises(ValueError):
        MotionPlan(p.times[::-1], p.com_pos, p.com_vel, p.footholds)
    with pytest.raises(ValueError):   # the left foot lands again before it lifted off
        MotionPlan(p.times, p.com_pos, p.com_vel,
                   p.footholds + (Foothold((1, 0, 0), 0, "left", 0.4, 0.45),))


def test_json_round_trip():
    t, p = _terrain(), _plan()
    t2 = terrain_from_dict(json.loads(json.dumps(terrain_to_dict(t))))
    assert t2 == t
    d = plan_to_dict(p)
    p2 = plan_from_dict(json.loads(json.dumps(d, sort_keys=True)))
    assert json.dumps(plan_to_dict(p2), sort_keys=True) == json.dumps(d, sort_keys=True)
    assert p2.footholds == p.footholds and p2.coarse == p.coarse
    assert "Infinity" not in json.dumps(d)  # -inf touchdowns are written as strings, valid JSON
