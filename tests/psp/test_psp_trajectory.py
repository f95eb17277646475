"""World-frame trajectories (psp.trajectory): straight, steering, stopping and stairs."""

from __future__ import annotations

import math

import numpy as np
import pytest

from psp.constants import H_APEX, OMEGA, STEP_RISE
from psp.keyframe import DiscreteAction, Foot
from psp.policy import steady_state
from psp.trajectory import InfeasibleStep, plan


def _walk(seq, first=Foot.RIGHT, stop=True, **kw):
    st, acts = first, []
    for item in seq:
        hc, length = item[:2]
        height = item[2] if len(item) > 2 else "flat"
        acts.append(DiscreteAction(st, hc, length, height))
        st = st.other
    if stop:
        acts.append(DiscreteAction(st, "none", "medium", c_stop=True))
    return plan(acts, **kw)


def _check_physics(tr):
    # time increases, the CoM moves continuously, velocities match finite differences
    assert np.all(np.diff(tr.t) >= -1e-12)
    same = np.diff(tr.t) > 1e-9
    jumps = np.linalg.norm(np.diff(tr.com, axis=0), axis=1)
    assert np.max(jumps) < 0.05
    dt = np.diff(tr.t)[same]
    fd = np.diff(tr.com, axis=0)[same] / dt[:, None]
    mid = 0.5 * (tr.com_vel[:-1] + tr.com_vel[1:])[same]
    assert np.max(np.abs(fd - mid)) < 0.05
    # on every sample, the local coordinates obey the pendulum: a = omega^2 u is not sampled, but
    # the orbital energy v^2 - omega^2 u^2 is constant within each phase of each step
    for k in np.unique(tr.step_index):
        for phase in (False, True):
            m = (tr.step_index == k) & (tr.on_next_foot == phase)
            if m.sum() < 2 or not np.any(tr.local[m, 1]):
                continue
            for col in (0, 2):
                e = tr.local[m, col + 1] ** 2 - (OMEGA * tr.local[m, col]) ** 2
                assert np.ptp(e) < 1e-9 * max(1.0, np.max(np.abs(e)))


def test_straight_walk_from_standing_to_standing():
    tr = _walk([("none", "large")] * 6, x=1.0, y=2.0, yaw=math.pi / 2)
    _check_physics(tr)
    assert np.allclose(np.degrees(tr.headings), 90.0)
    # walking north: x stays near the start line, y grows by the step lengths
    steps = [a.d for a in tr.actions]
    assert tr.apex_positions[-1][1] - 2.0 == pytest.approx(sum(steps), abs=0.05)
    assert np.all(np.abs(tr.com[:, 0] - 1.0) < 0.3)
    # feet alternate, touch down in time order, and end side by side at rest
    assert tr.foot_sides[-1] != tr.foot_sides[-2]
    assert np.all(np.diff(tr.foot_times) >= 0)
    assert np.linalg.norm(tr.com_vel[-1]) < 0.05
    assert tr.states[-1].standing


def test_steering_changes_the_local_frame_at_each_keyframe():
    # a right turn starts on the right foot (steering towards the stance foot first)
    seq = [("none", "large")] * 6 + [("right", "small"), ("right", "large")] * 2 + [("none", "large")] * 2
    tr = _walk(seq)
    _check_physics(tr)
    assert math.degrees(tr.headings[-1]) == pytest.approx(-90.0)
    turn = [i for i, a in enumerate(tr.actions) if a.dtheta]
    assert len(turn) == 4
    # at the first turn step the CoM is no longer at an apex of the new frame: its lateral
    # velocity at the start of the step is -v sin(dtheta) (Sec. II-B)
    k = turn[0]
    m = tr.step_index == k
    v = tr.states[k].v_apex
    assert tr.local[m][0, 3] == pytest.approx(v * math.sin(math.radians(22.5)), rel=1e-9)
    # each next foot lies d ahead along the new heading from the apex it starts at
    for i in range(len(tr.actions)):
        a = tr.actions[i]
        if a.c_stop or tr.states[i].standing:
            continue  # starts and stops begin/end STOP_OFFSET from their foot
        yaw = tr.headings[i + 1]
        rel = tr.apex_positions[i + 1][:2] - tr.apex_positions[i][:2]
        along = rel[0] * math.cos(yaw) + rel[1] * math.sin(yaw)
        assert along == pytest.approx(a.d, abs=1e-9)


def test_stairs_raise_the_feet_and_the_com():
    seq = [("none", "large")] * 4 + [("none", "large", "up1")] * 3 + [("none", "large")] * 2
    tr = _walk(seq)
    _check_physics(tr)
    assert tr.footholds[-1][2] == pytest.approx(3 * STEP_RISE)
    assert tr.apex_positions[-1][2] == pytest.approx(3 * STEP_RISE + H_APEX)
    assert np.all(np.diff(tr.com[:, 2]) >= -1e-12)  # only climbs
    assert np.all(np.diff(tr.footholds[:, 2]) >= -1e-12)


def test_infeasible_plans_are_reported_not_planned():
    with pytest.raises(InfeasibleStep) as err:
        _walk([("right", "small")], stop=False)  # turning straight out of standing
    assert err.value.index == 0 and err.value.reason
    with pytest.raises(ValueError):
        plan([DiscreteAction(Foot.LEFT, "none", "large"), DiscreteAction(Foot.LEFT, "none", "large")])


def test_walk_from_a_moving_state():
    tr = plan([DiscreteAction(Foot.LEFT, "none", "large"), DiscreteAction(Foot.RIGHT, "none", "large")],
              start=steady_state(0.3, Foot.LEFT))
    _check_physics(tr)
    assert tr.states[-1].v_apex == pytest.approx(0.3)
    assert tr.t[-1] == pytest.approx(tr.apex_times[-1])
