"""The cadence walker (sim/physics/cadence.py): a psp walk under honest physics without a fall."""

from __future__ import annotations

import numpy as np
import pytest

from psp.trajectory import plan as psp_plan
from sim.motion_plan import motion_plan
from sim.physics.cadence import Cadence, smoothed_velocity
from sim.physics.scenarios import alternating_actions
from sim.physics.walker import simulate
from sim.plan import Terrain
from sim.world import build_world


def test_smoothed_velocity_of_a_uniform_motion_is_its_speed():
    times = np.linspace(0.0, 4.0, 41)
    com = np.stack([0.3 * times, -0.1 * times, np.full_like(times, 0.8)], axis=1)
    v = smoothed_velocity(times, com, np.array([1.0, 2.0, 3.0]), 1.2)
    assert v == pytest.approx(np.array([[0.3, -0.1]] * 3))
    # at the plan's end the window is clamped: the CoM stands still after it
    assert smoothed_velocity(times, com, np.array([4.6]), 1.2) == pytest.approx(np.zeros((1, 2)))


def test_cadence_walks_two_psp_steps_without_a_fall(cassie_xml):
    rows = [("none", "large", "flat", False)] * 2 + [("none", "small", "flat", True)]
    plan = motion_plan(psp_plan(alternating_actions(rows), x=1.0, y=1.35, yaw=0.0, z_foot=0.0))
    r = simulate(build_world(Terrain.flat(1, 2, 0.0), cassie_xml), plan, fps=5, gait="cadence")
    m = r.metrics
    assert m["falls"] == 0 and m["completed"], m["fall"]
    assert m["assist"] == "none" and m["qp_failures"] == 0 and m["collisions"] == 0
    # about three of its own steps per psp step, every one on MuJoCo's contact
    t_plan = float(plan.times[-1] - plan.times[0])
    assert m["steps_taken"] >= int(t_plan / (Cadence().T_ss + Cadence().T_ds + 0.1))
    assert m["late_touchdowns"] == 0
    # it went where psp's CoM went (measured, not a threshold of the issue: see docs)
    assert abs(r.com[-1][0] - plan.com_pos[-1][0]) < 0.3


def test_psp_footholds_go_to_the_own_step_nearest_in_time():
    """PspFootholds hands each psp foothold to the first own step of its foot landing within
    the window of its time, skips one whose time has passed, and is done when none is left."""
    from sim.physics.cadence import PspFootholds

    rows = [("none", "large", "flat", False)] * 2 + [("none", "small", "flat", True)]
    plan = motion_plan(psp_plan(alternating_actions(rows), x=1.0, y=1.35, yaw=0.0, z_foot=0.0))
    seq = {f: plan.foot_sequence(f) for f in ("left", "right")}
    pf = PspFootholds(plan, 0.4)
    r1 = seq["right"][1]
    assert pf.peek("right", r1.touchdown - 0.5) is None  # too early: a step on the way
    got = pf.claim("right", r1.touchdown + 0.3)
    assert got is not None and got.psp == ("right", 1) and got.position == pytest.approx(r1.position)
    assert pf.peek("right", r1.touchdown + 0.3) is None or pf.peek("right", r1.touchdown + 0.3).psp != ("right", 1)
    # the left's first foothold is missed by a step that lands long after it: skipped, the next taken
    l2 = seq["left"][2]
    got = pf.claim("left", l2.touchdown)
    assert got is not None and got.psp == ("left", 2)
    assert all(st.psp != ("left", 1) for st in pf.pending["left"])
    for f in ("left", "right"):
        while pf.pending[f]:
            assert pf.claim(f, pf.pending[f][0].time) is not None
    assert pf.done()
