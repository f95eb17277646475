"""Cassie along psp's own trajectories (docs/psp.md's trajectories -> docs/sim-mujoco.md's inputs, through sim/motion_plan.py): a
steering walk and a walk down two 0.1 m stair treads pass every check."""

from __future__ import annotations

import pytest

from psp.trajectory import plan as psp_plan
from sim.cassie import animate
from sim.motion_plan import motion_plan
from sim.physics.scenarios import alternating_actions
from sim.plan import StairStep, Terrain
from sim.world import build_world


def test_psp_steering_walk(cassie_xml):
    rows = ([("none", "large", "flat", False)] * 5 + [("right", "large", "flat", False)] * 4
            + [("none", "large", "flat", False)] * 3 + [("none", "small", "flat", True)])
    plan = motion_plan(psp_plan(alternating_actions(rows), x=1.35, y=4.05, yaw=0.0, z_foot=0.0))
    world = build_world(Terrain.flat(2, 3, 0.0), cassie_xml)
    rep = animate(world, plan).report
    assert rep["ok"], rep["first_violations"]
    assert rep["max_com_error"] < 0.05 and rep["max_stance_foot_error"] < 0.003
    assert rep["max_loop_residual"] < 1e-5


def test_psp_walk_down_stairs(cassie_xml):
    rows = ([("none", "large", "flat", False)] * 4 + [("none", "large", "down1", False)] * 2
            + [("none", "large", "flat", False)] * 3 + [("none", "small", "flat", True)])
    plan = motion_plan(psp_plan(alternating_actions(rows), x=1.0, y=1.35, yaw=0.0, z_foot=0.2))
    # treads under the footholds: the height changes half-way between footholds of different
    # heights (the walk is straight east, so x orders the footholds)
    feet = sorted(plan.footholds, key=lambda f: f.position[0])
    edges = [(a.position[0] + b.position[0]) / 2 for a, b in zip(feet, feet[1:])
             if abs(a.position[2] - b.position[2]) > 1e-9]
    assert len(edges) == 2
    terrain = Terrain.flat(1, 3, 0.0, stairs=(StairStep(0.0, edges[0], 0.0, 2.7, 0.2),
                                              StairStep(edges[0], edges[1], 0.0, 2.7, 0.1)))
    for f in plan.footholds:  # the terrain agrees with psp's foot heights
        assert terrain.height_at(*f.position[:2]) == pytest.approx(f.position[2])
    world = build_world(terrain, cassie_xml)
    rep = animate(world, plan).report
    assert rep["ok"], rep["first_violations"]
    assert rep["max_stance_foot_error"] < 0.003
