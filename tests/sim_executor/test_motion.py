"""The motion layer: keyframe re-checks against psp's criteria, waypoint tracking of a move,
and the assembled MotionPlan of a navigation run (continuous collision distance, timing)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from psp.keyframe import ApexState, DiscreteAction, Foot, KeyframeAction
from psp.trajectory import plan
from sim.motion import YAW_OF, check_transitions, move_segment


def _straight(n=8):
    return [DiscreteAction(Foot.LEFT if i % 2 == 0 else Foot.RIGHT, "none", "large", "flat", i == n - 1)
            for i in range(n)]


def test_planned_walks_pass_the_recheck_and_a_forged_fast_step_does_not():
    traj = plan(_straight(), yaw=0.0)
    assert check_transitions(traj) == []
    # forge the second step: the next apex velocity 1.5 m/s after 0.3 m/s over 0.4 m breaks
    # Prop. 2.2 (v_n^2 - v_c^2 = 2.16 > omega^2 d^2 = 1.96)
    states = list(traj.states)
    states[2] = dataclasses.replace(states[2], v_apex=1.5)
    forged = dataclasses.replace(traj, states=tuple(states))
    bad = check_transitions(forged)
    assert bad and bad[0].startswith("keyframe 1:") and "velocity" in bad[0]


class _FixedGame:
    """A stand-in for ActionGame: a fixed keyframe list whatever the inputs."""

    terrain_values = ("flat",)

    def __init__(self, actions):
        self.actions = actions

    def local_plan(self, request, entered, terrain):
        traj = plan(self.actions, yaw=YAW_OF[entered])
        return traj, len(self.actions), tuple(check_transitions(traj))


def test_a_move_ends_exactly_on_the_next_cell_centre_and_reports_the_gap():
    game = _FixedGame(_straight(8))
    start, end = (1.35, 1.35), (4.05, 1.35)
    seg = move_segment(game, start, end, 0.4, "east", "east", "flat", t0=10.0)
    raw = plan(game.actions, yaw=0.0)
    gap = math.dist((raw.com[-1, 0] + start[0], raw.com[-1, 1] + start[1]), end)
    assert seg.tracking_error == pytest.approx(gap)
    assert np.allclose(seg.com[-1, :2], end)
    # a start from standing leaves the foot from psp.constants.STOP_OFFSET (1 cm) away
    assert np.allclose(seg.com[0, :2], start, atol=0.02)
    assert seg.t[0] == pytest.approx(10.0) and seg.duration == pytest.approx(raw.t[-1])
    # the CoM height follows the start cell's ground plus psp's apex height
    assert seg.com[0, 2] == pytest.approx(0.4 + raw.com[0, 2])
    assert seg.violations == ()
