"""The continuous motion check on steps where the obstacle breaks assumption (b) (issue 19).

``gaitkeeper sim --strategy recovery --obstacle sparse`` counted 2 continuous collisions
(seeds 4 and 6 of 40 steps each count one) that the navigation layer does not see. Both are on
step 24, the sparse obstacle's jump from the upper room (r0c1 / r1c1) to r3c7 while the robot
stands on r2c5: the check drew the jump as a straight line over the dividing wall, at six cells
per step, and that line passes the standing robot. No obstacle takes that path. The
navigation layer has no path for a jump at all, only its two ends. A jump is therefore checked
as a jump: the obstacle stays on its cell during the step and is on the new cell at the step's
end, which is when the robot sees it. A jump that lands on the robot, and every move of one
cell, are still checked along the whole step.

Independent truth: runs of robots that stand still, built by hand, whose centre of mass is the
cell's centre (hand geometry: cells of 2.7 m, SAFETY_RADIUS 1 m).
"""

from __future__ import annotations

import pytest

from sim.motion import SAFETY_RADIUS, build_motion
from sim.navigation import NavRun, NavStep

SPEC = "specs/pickup.ltl"


@pytest.fixture(scope="module")
def mission():
    from sim.mission import load_mission

    return load_mission(SPEC)


def _standing_run(robot, obstacles) -> NavRun:
    """A robot standing on ``robot`` while the obstacle is on ``obstacles[k]`` at step k."""
    return NavRun(steps=[NavStep(k, robot, "east", "stop", o, "x", True, frozenset(), "s")
                         for k, o in enumerate(obstacles)])


def _collisions(mission, run) -> tuple[int, float]:
    _, metrics = build_motion(mission, None, run, mission.terrain())  # standing only: no psp needed
    return metrics["continuous_collisions"], metrics["min_obstacle_distance"]


def test_the_sparse_jump_over_the_wall_past_a_standing_robot_is_not_drawn_as_a_line(mission):
    # seed 6's step 24: from r1c1 (upper room) to r3c7 (lower room), the robot on r2c5. The
    # straight line between the two cell centres passes 0.07 m from the robot's centre of mass.
    assert (1, 1) in mission.belief.cells_o and (3, 7) not in mission.belief.moves((1, 1))
    count, closest = _collisions(mission, _standing_run((2, 5), [(1, 1), (3, 7), (3, 7)]))
    assert count == 0
    # the two ends: r1c1 is sqrt(1 + 16) cells away, r3c7 sqrt(1 + 4) cells
    assert closest == pytest.approx(2.7 * 5 ** 0.5, abs=1e-6)


def test_a_jump_that_lands_on_the_robot_is_a_collision(mission):
    count, closest = _collisions(mission, _standing_run((2, 5), [(1, 1), (2, 5), (2, 5)]))
    assert count == 1 and closest == pytest.approx(0.0)


def test_a_move_of_one_cell_is_still_checked_along_the_step(mission):
    # one cell into the standing robot (it breaks assumption (a), not (b)): a collision
    count, closest = _collisions(mission, _standing_run((2, 5), [(2, 6), (2, 5), (2, 6)]))
    assert count == 1 and closest < SAFETY_RADIUS
    # one cell along row 0, out of reach: no collision; closest on r0c6, sqrt(4 + 1) cells away
    count, closest = _collisions(mission, _standing_run((2, 5), [(0, 6), (0, 7), (0, 6)]))
    assert count == 0 and closest == pytest.approx(2.7 * 5 ** 0.5, abs=1e-6)
