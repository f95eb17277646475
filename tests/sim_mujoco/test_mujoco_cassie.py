"""sim/cassie.py: a short headless MuJoCo run (IK, no rendering), tracking accuracy, the
closed-loop constraints, and the checks catching deliberately bad plans."""

from __future__ import annotations

import dataclasses

import mujoco
import numpy as np
import pytest

from sim.cassie import IKOptions, animate, check_frame, swing_apex, swing_pose
from sim.plan import MotionPlan


def test_synthetic_walk_passes_every_check(animation, scenario):
    rep = animation.report
    plan = scenario[1]
    # one frame per 1/rate seconds of plan, both ends included
    assert rep["frames"] == len(animation.times) == round(plan.duration * IKOptions().rate) + 1
    assert rep["ok"], rep["first_violations"]
    assert rep["penetration_frames"] == 0 and rep["joint_limit_frames"] == 0
    assert rep["obstacle_contact_frames"] == 0 and rep["leg_contact_frames"] == 0


def test_ik_tracks_com_and_footholds(animation, scenario):
    """Cassie's CoM and soles, computed by MuJoCo from the solved configurations, follow the
    targets: the CoM within 2 cm, stance feet within 3 mm, swing feet within 1 cm."""
    rep = animation.report
    assert rep["max_com_error"] < 0.02
    assert rep["max_stance_foot_error"] < 0.003
    assert rep["max_swing_foot_error"] < 0.01
    # independently of the report: every planned foothold is reached at mid-stance
    plan = scenario[1]
    for i, foot in enumerate(("left", "right")):
        for f in plan.foot_sequence(foot):
            t = min(max(f.touchdown, 0.0) + 0.05, plan.times[-1])
            k = int(np.argmin(np.abs(animation.times - t)))
            assert animation.feet[k, i] == pytest.approx(np.array(f.position), abs=3e-3)


def test_closed_loops_hold(world, animation):
    """The four connect constraints: both anchor points coincide in every frame (computed by
    hand from eq_data and the body poses, not from MuJoCo's constraint rows)."""
    m = world.model
    data = mujoco.MjData(m)
    worst = 0.0
    for q in animation.qpos[::10]:
        data.qpos[:] = q
        mujoco.mj_kinematics(m, data)
        for e in range(m.neq):
            assert int(m.eq_type[e]) == int(mujoco.mjtEq.mjEQ_CONNECT)
            b1, b2 = m.eq_obj1id[e], m.eq_obj2id[e]
            a1, a2 = m.eq_data[e, 0:3], m.eq_data[e, 3:6]
            p1 = data.xpos[b1] + data.xmat[b1].reshape(3, 3) @ a1
            p2 = data.xpos[b2] + data.xmat[b2].reshape(3, 3) @ a2
            worst = max(worst, float(np.linalg.norm(p1 - p2)))
    assert worst < 1e-4
    assert animation.report["max_loop_residual"] < 1e-4


def test_swing_clears_the_terrain(scenario):
    """Along every swing of the plan, the sole stays above the terrain under it, except within
    the first and last 1% of its horizontal travel (lift-off and touch-down)."""
    terrain, plan = scenario
    for foot in ("left", "right"):
        seq = plan.foot_sequence(foot)
        for a, b in zip(seq, seq[1:]):
            apex = swing_apex(a, b, terrain, 0.05)
            for tau in np.linspace(0, 1, 101):
                pos, _ = swing_pose(a, b, tau, apex)
                travelled = np.linalg.norm(pos[:2] - np.array(a.position[:2]))
                remaining = np.linalg.norm(pos[:2] - np.array(b.position[:2]))
                step = np.linalg.norm(np.subtract(b.position[:2], a.position[:2]))
                if travelled > 0.01 * step and remaining > 0.01 * step:
                    assert pos[2] >= terrain.height_at(*pos[:2]) + 0.05 - 1e-9


def _replace_foothold(plan: MotionPlan, index: int, **changes) -> MotionPlan:
    feet = list(plan.footholds)
    feet[index] = dataclasses.replace(feet[index], **changes)
    return dataclasses.replace(plan, footholds=tuple(feet))


def test_penetration_check_catches_a_foothold_below_the_ground(world, scenario):
    plan = scenario[1]
    k = 4
    f = plan.footholds[k]
    bad = _replace_foothold(plan, k, position=(f.position[0], f.position[1], f.position[2] - 0.06))
    rep = animate(world, bad, IKOptions(rate=25.0)).report
    assert not rep["ok"]
    assert rep["penetration_frames"] > 0
    assert rep["max_penetration"] == pytest.approx(0.06, abs=0.01)
    kinds = {v[1] for v in rep["first_violations"]}
    assert "penetration" in kinds
    first_t = min(v[0] for v in rep["first_violations"] if v[1] == "penetration")
    assert first_t >= f.touchdown - 0.2  # caught where the bad foothold is used, not before
    # one episode, lasting at least the bad foothold's stance (touchdown to liftoff)
    episodes = [v for v in rep["first_violations"] if v[1] == "penetration"]
    assert len(episodes) == 1 and rep["violation_episodes"] == 1
    assert episodes[0][3] >= (f.liftoff - f.touchdown) - 0.05


def test_obstacle_contact_is_caught(world, scenario):
    """The mobile robot parked on Cassie's path: the check reports contacts with it."""
    plan = scenario[1]
    c = plan.com_at(2.0)
    bad = dataclasses.replace(plan, obstacle_times=np.array([0.0, 10.0]),
                              obstacle_xy=np.array([c[:2], c[:2]]))
    rep = animate(world, bad, IKOptions(rate=10.0)).report
    assert rep["obstacle_contact_frames"] > 0 and not rep["ok"]


def test_joint_limit_check(world):
    """A configuration with the left knee 0.1 rad beyond its range is flagged, and only it."""
    m = world.model
    data = mujoco.MjData(m)
    data.qpos[:] = world.home_qpos
    data.qpos[:2] = [-40.0, -40.0]  # away from the terrain
    mujoco.mj_forward(m, data)
    assert check_frame(world, data, 0.005)["limit_violations"] == []
    j = m.joint("cassie/left-knee").id
    data.qpos[m.jnt_qposadr[j]] = m.jnt_range[j][0] - 0.1
    mujoco.mj_forward(m, data)
    v = check_frame(world, data, 0.005)["limit_violations"]
    assert [name for name, _ in v] == ["cassie/left-knee"]
    assert v[0][1] == pytest.approx(0.1)


def test_ik_is_deterministic(world, scenario):
    short = scenario[1]
    a = animate(world, short, IKOptions(rate=10.0))
    b = animate(world, short, IKOptions(rate=10.0))
    assert np.array_equal(a.qpos, b.qpos)
