"""The executor's belief tracker against the spec's belief construction (compiler/belief.py)
and against a brute-force set computation of where the hidden obstacle can be."""

from __future__ import annotations

import random

import pytest

from compiler.belief import BeliefModel
from compiler.maps import GridMap
from sim.belief_tracker import AssumptionBreak, BeliefTracker
from sim.obstacle import ObstaclePolicy

LAYOUT = ["......",
          ".##...",
          "......",
          "...#.."]
REGIONS = ["aaabbb",
           "a..bbb",
           "cccddd",
           "ccc.dd"]


def model(track: bool = True) -> BeliefModel:
    grid = GridMap.from_ascii(LAYOUT).with_regions(REGIONS)
    return BeliefModel(grid=grid, range=1.5, robot_start=(0, 0), obstacle_start=(3, 5), track=track)


def brute_force_possible(m: BeliefModel, history):
    """All cells the obstacle can truly be in after the observed history, by simulating every
    obstacle path consistent with what the robot saw (no abstraction at all)."""
    cells = {m.obstacle_start}
    for robot, robot_next, seen_cell in history:
        nxt = set()
        for o in cells:
            for o2 in m.moves(o):
                if robot_next == robot and o2 == robot:
                    continue
                visible = o2 in m.seen_from(robot_next)
                if (seen_cell is None and not visible) or (seen_cell == o2 and visible):
                    nxt.add(o2)
        cells = nxt
    return cells


@pytest.mark.parametrize("track", [True, False])
def test_tracked_belief_is_a_successor_and_over_approximates_the_truth(track):
    m = model(track)
    rng = random.Random(7)
    for episode in range(40):
        tracker = BeliefTracker(m)
        obstacle_policy = ObstaclePolicy(m, kind="random", seed=episode)
        robot, obstacle = m.robot_start, m.obstacle_start
        history = []
        for _ in range(25):
            robot_next = rng.choice([c for c in m.robot_moves(robot) if m.safe_move(tracker.belief, robot, c)])
            obstacle_next = obstacle_policy.choose(obstacle, robot, robot_next)
            before = tracker.belief
            b = tracker.step(robot, robot_next, obstacle_next)
            # exactly the construction's succ_b: the tracked belief is one of its values
            assert b in m.succ(before, robot, robot_next)
            visible = obstacle_next in m.seen_from(robot_next)
            assert (b == obstacle_next) == visible
            history.append((robot, robot_next, obstacle_next if visible else None))
            truth = brute_force_possible(m, history)
            # sound: every cell the obstacle can really be in is possible under the belief
            assert truth <= m.poss(b, robot_next)
            assert obstacle_next in m.poss(b, robot_next)
            assert obstacle_next != robot_next  # safe moves only: no collision
            robot, obstacle = robot_next, obstacle_next


def test_hidden_belief_forgets_without_tracking():
    m = model(track=False)
    tracker = BeliefTracker(m)
    b = tracker.step((0, 0), (0, 0), (3, 4))
    assert tracker.name() == "hidden" and b == frozenset({"all"})


def test_impossible_observations_are_named_assumption_breaks():
    m = model()
    tracker = BeliefTracker(m)
    with pytest.raises(AssumptionBreak) as jump:
        tracker.step((0, 0), (0, 1), (0, 5))  # three cells away from (3, 5) in one step
    assert jump.value.assumption == "assumption (b)"
    near = BeliefModel(grid=m.grid, range=1.5, robot_start=(0, 0), obstacle_start=(0, 1))
    with pytest.raises(AssumptionBreak) as bump:
        BeliefTracker(near).step((0, 0), (0, 0), (0, 0))  # walks into a robot standing still
    assert bump.value.assumption == "assumption (a)"
