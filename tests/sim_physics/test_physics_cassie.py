"""Cassie under MuJoCo physics (issue 12): honest physics, the fall detector, and the scenarios.

The short scenario tests assert no fall and a completed plan.  Scenarios 2-5 are expected to
fail today (strict xfail, so a fix shows up as XPASS): the controller stands and recovers from
the 60 N push, but falls at the first or second touch-down of a psp walk (docs/sim-mujoco.md,
"Physics")."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sim.physics import scenarios
from sim.physics.gains import Gains
from sim.physics.walker import simulate
from sim.plan import Terrain
from sim.world import build_world


def test_the_world_is_the_model_as_shipped(cassie_xml):
    world = build_world(Terrain.flat(1, 2, 0.0), cassie_xml)
    m = world.model
    assert m.opt.timestep == pytest.approx(0.0005)
    assert m.opt.gravity == pytest.approx([0.0, 0.0, -9.81])
    assert m.neq == 4 and all(m.eq_type[k] == 0 for k in range(m.neq))  # the four connect loops only
    assert m.nu == 10 and m.nmocap == 1  # the mobile obstacle is the only mocap body
    assert all(m.geom_condim[g] == 1 for g in world.cassie_geoms)
    assert all(m.geom_condim[g] == 3 for g in world.terrain_geoms)
    assert {m.jnt_stiffness[m.joint("cassie/" + n).id] for n in ("left-shin", "right-shin")} == {1500.0}


@pytest.mark.parametrize("gait", ["psp", "cadence"])
def test_fall_detector_fires_without_control(cassie_xml, monkeypatch, gait):
    """With zero motor commands Cassie collapses; either walker reports the fall (a zero that
    can fire; both loops share walker.safety_tick)."""
    import sim.physics.walker as walker

    monkeypatch.setattr(walker.OSC, "solve", lambda self, d, ref: np.zeros(self.nu))
    terrain = Terrain.flat(2, 2, 0.0)
    r = simulate(build_world(terrain, cassie_xml), scenarios.standing_plan(2.7, 2.7, 2.0), fps=5, gait=gait)
    assert r.metrics["falls"] == 1 and not r.metrics["completed"]
    assert r.metrics["fall"]["time"] < 2.0
    assert "pelvis" in r.metrics["fall"]["reason"] or "non-foot" in r.metrics["fall"]["reason"]


def test_safety_tick_classifies_contacts(cassie_xml):
    """Cassie laid on its side: the non-foot geoms on the ground are a fall and counted; the
    mobile obstacle moved onto the pelvis is a collision; standing, neither fires."""
    import mujoco

    from sim.cassie import initial_qpos
    from sim.physics.osc import OSC
    from sim.physics.walker import TickLog, safety_tick

    world = build_world(Terrain.flat(2, 2, 0.0), cassie_xml)
    m = world.model
    d = mujoco.MjData(m)
    feet = frozenset(OSC(m, world.home_qpos, Gains()).foot_geom.values())
    # standing in the home pose: no fall, no collision
    d.qpos[:] = initial_qpos(world, np.array([2.7, 2.7, 0.0]), 0.0)
    d.mocap_pos[world.obstacle_mocap] = [-100.0, -100.0, 0.0]
    mujoco.mj_forward(m, d)
    log = TickLog(world, feet, 0.1, 0.0)
    assert safety_tick(log, d, 0.0, d.subtree_com[world.pelvis_body], np.zeros(3)) is None
    assert log.non_foot == 0 and not log.collisions and len(log.fr_t) == 1
    # on its side, the pelvis 0.2 m up: a fall, with non-foot contacts counted
    q = d.qpos.copy()
    q[2] = 0.2
    q[3:7] = [math.cos(math.pi / 4), math.sin(math.pi / 4), 0.0, 0.0]
    d.qpos[:] = q
    mujoco.mj_forward(m, d)
    log = TickLog(world, feet, 0.1, 0.0)
    fall = safety_tick(log, d, 1.25, d.subtree_com[world.pelvis_body], np.zeros(3))
    assert fall is not None and fall["time"] == 1.25 and log.non_foot > 0
    # the mobile obstacle on the standing robot's pelvis: a collision
    d.qpos[:] = initial_qpos(world, np.array([2.7, 2.7, 0.0]), 0.0)
    mujoco.mj_forward(m, d)
    d.mocap_pos[world.obstacle_mocap] = [d.xpos[world.pelvis_body][0], d.xpos[world.pelvis_body][1], 0.0]
    mujoco.mj_forward(m, d)
    log = TickLog(world, feet, 0.1, 0.0)
    safety_tick(log, d, 2.0, d.subtree_com[world.pelvis_body], np.zeros(3))
    assert log.collisions and set(log.collisions) == {2.0} and log.non_foot == 0  # one entry per contact


def test_stand_then_a_60_newton_push(cassie_xml):
    terrain, plan, push = scenarios.build("stand", short=True)
    assert push.force == (0.0, 60.0, 0.0) and push.duration == pytest.approx(0.2)
    r = simulate(build_world(terrain, cassie_xml), plan, push=push, fps=20)
    m = r.metrics
    assert m["falls"] == 0 and m["completed"], m["fall"]
    assert m["assist"] == "none" and m["collisions"] == 0 and m["qp_failures"] == 0
    before, after = r.frames_t < push.start, r.frames_t >= push.start
    lateral = np.abs(r.com[:, 1] - r.com_plan[:, 1])
    assert np.max(lateral[before]) < 0.01  # standing still until the push (the push is the only input)...
    assert np.max(lateral[after]) > 0.02  # ...which really moves the CoM...
    assert lateral[-1] < 0.01  # ...and Cassie recovers
    assert m["com_rms_error"] < 0.05


@pytest.mark.xfail(strict=True, reason="the controller falls at the first or second touch-down of a psp walk "
                                        "(docs/sim-mujoco.md, Physics: status)")
@pytest.mark.parametrize("name", ["straight", "turns", "stop_restart", "stairs"])
def test_walking_scenarios_short(cassie_xml, name):
    terrain, plan, push = scenarios.build(name, short=True)
    r = simulate(build_world(terrain, cassie_xml), plan, push=push, fps=5)
    m = r.metrics
    assert m["falls"] == 0 and m["completed"], m["fall"]
    assert m["foothold_error_mean"] <= 0.03 and m["foothold_error_max"] <= 0.08
    assert m["com_rms_error"] <= 0.05
