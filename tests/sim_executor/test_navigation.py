"""The navigation executor on a small hand-checkable game synthesized by our slugs/."""

from __future__ import annotations

from pathlib import Path

import pytest

from synthesis import read_automaton
from sim.mission import load_mission
from sim.navigation import NavigationExecutor
from sim.obstacle import ObstaclePolicy

SPEC = Path(__file__).parent / "specs" / "tiny_nav.ltl"


@pytest.fixture(scope="module")
def game(synthesize):
    return load_mission(SPEC), read_automaton(synthesize(SPEC) / "tiny_nav.gka")


def test_mission_vocabulary_is_read_from_the_spec(game):
    mission, _ = game
    assert (mission.robot_var, mission.heading_var, mission.action_var, mission.belief_var) == \
        ("robot", "heading", "nav", "obstacle")
    # the goals are the spec's own `always eventually` lines, labelled by text and line
    lines = [i + 1 for i, text in enumerate(SPEC.read_text().splitlines()) if "always eventually robot" in text]
    assert mission.goal_labels == (f"robot = pickup (tests/sim_executor/specs/tiny_nav.ltl:{lines[0]})",
                                   f"robot = dropoff (tests/sim_executor/specs/tiny_nav.ltl:{lines[1]})")
    assert mission.next_cell((0, 1), "east") == (0, 2) and mission.next_cell((0, 1), "stop") == (0, 1)


def test_goal_cells_are_where_the_automaton_meets_each_goal(game):
    from sim.goals import goal_cells

    mission, automaton = game
    assert goal_cells(mission, automaton) == {mission.goal_labels[0]: {(0, 0)}, mission.goal_labels[1]: {(0, 3)}}


def test_goal_visits_are_the_entries_into_the_goal_cells(game):
    mission, automaton = game
    run = NavigationExecutor(mission, automaton, ObstaclePolicy(mission.belief, "random", 3, clearance=2)).run(80)
    cells = [s.robot for s in run.steps] + [mission.next_cell(run.steps[-1].robot, run.steps[-1].action)]
    for label, goal in zip(mission.goal_labels, ((0, 0), (0, 3))):  # counted here from the cells walked
        entries = (cells[0] == goal) + sum(b == goal and a != goal for a, b in zip(cells, cells[1:]))
        assert run.goal_visits[label] == entries


@pytest.mark.parametrize("kind", ["random", "adversarial"])
def test_runs_are_collision_free_and_reach_both_goals(game, kind):
    mission, automaton = game
    for seed in range(20):
        run = NavigationExecutor(mission, automaton, ObstaclePolicy(mission.belief, kind, seed, clearance=2)).run(80)
        assert run.collisions == [] and run.assumption_breaks == []
        assert min(run.goal_visits.values()) >= 1
        for a, b in zip(run.steps, run.steps[1:]):
            # the robot moves exactly as the action of the previous step says (succ_r)
            assert b.robot == mission.next_cell(a.robot, a.action)
            # and never into a cell the obstacle could reach (the spec's collision rule)
            if b.robot != a.robot:
                assert b.robot not in mission.belief.next_cells(_belief_of(mission, a), a.robot, b.robot)


def _belief_of(mission, step):
    model = mission.belief
    for b in model.reachable.values:
        if model.value_name(b) == step.belief:
            return b
    raise AssertionError(step.belief)


class _Teleporting(ObstaclePolicy):
    """Breaks assumption (b): jumps across the map."""

    def choose(self, obstacle, robot, robot_next):
        return (1, 0) if obstacle[1] >= 2 else (1, 3)


def test_an_impossible_obstacle_move_stops_the_run_and_names_the_assumption(game):
    mission, automaton = game
    run = NavigationExecutor(mission, automaton, _Teleporting(mission.belief, "random", 0)).run(10)
    assert len(run.assumption_breaks) == 1 and "assumption (b)" in run.assumption_breaks[0]
    assert len(run.steps) == 1  # stopped at the first bad move, safely
