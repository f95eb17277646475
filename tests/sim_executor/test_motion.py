"""The motion layer: keyframe re-checks against psp's criteria, waypoint tracking of a move,
and the assembled MotionPlan of a navigation run (continuous collision distance, timing)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from psp.keyframe import ApexState, DiscreteAction, Foot, KeyframeAction
from psp.trajectory import plan
from sim.motion import YAW_OF, Play, check_transitions, lateral_offset, move_segment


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

    def __init__(self, actions, start=(39, 39), end=(65, 39)):
        self.actions, self.start, self.end = actions, start, end

    def local_plan(self, request, entered, terrain, offset=0):
        traj = plan(self.actions, yaw=YAW_OF[entered])
        return traj, Play(tuple(self.actions), (self.start, self.end)), tuple(check_transitions(traj))


def test_a_move_ends_exactly_where_the_action_game_arrives_and_reports_the_gap():
    game = _FixedGame(_straight(8))
    start, end = (1.35, 1.35), (4.05, 1.35)  # fine (39, 39) -> (65, 39): the east neighbour's centre
    seg, play = move_segment(game, start, 2.7, 0.4, "east", "east", "flat", t0=10.0)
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


def test_an_off_centre_arrival_lands_off_centre_and_becomes_the_next_entry_offset():
    game = _FixedGame(_straight(8), start=(39, 39), end=(65, 42))  # 3 fine cells north of centre
    seg, play = move_segment(game, (1.35, 1.35), 2.7, 0.0, "east", "east", "flat", t0=0.0)
    assert np.allclose(seg.com[-1, :2], (4.05, 1.35 + 3 * 2.7 / 26))
    # left of east is north; of north, west; the offset is measured from the next cell's centre
    assert lateral_offset("east", 0, 3) == 3 and lateral_offset("north", 0, 3) == 0
    assert lateral_offset("north", -2, 0) == 2 and lateral_offset("south", -2, 0) == -2


def test_concrete_actions_walk_the_fine_displacements():
    acts = _straight(3)
    play = Play(tuple(acts), ((39, 39), (41, 39), (45, 41), (45, 41)))
    concrete = play.concrete_actions(2.6)
    assert isinstance(concrete[0], KeyframeAction) and concrete[0].d == pytest.approx(0.2)
    assert concrete[1].d == pytest.approx(math.hypot(4, 2) * 0.1)
    assert concrete[2] is acts[2]  # the stop keeps its discrete form
