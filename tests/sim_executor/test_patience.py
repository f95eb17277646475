"""The default patience derived from the mission's map (sim/patience.py): the shortest tour
through the goals' cells and the blockable passages on it.  On the paper's map the derivation
reproduces the values the simulator used before (20 moves, 8 blockings: checked by hand on
specs/common/navigation.ltl's layout), and on the warehouse the tour and passages are the ones
read off its layout by hand."""

from __future__ import annotations

import pytest

from compiler.belief import BeliefModel
from compiler.maps import GridMap
from gaitkeeper.errors import SimulationError
from sim.mission import load_mission
from sim.obstacle import BLOCKINGS_PER_ROUND_TRIP, ROUND_TRIP, default_patience
from sim.patience import PICKUP_BLOCKINGS, PICKUP_ROUND_TRIP, mission_tour_plan, tour_plan


def _goals(mission):
    names = mission.grid.names
    return {"GT1": {names["pickup"]}, "GT2": {names["dropoff"]}}


def test_the_paper_maps_values_are_derived_from_it():
    plan = mission_tour_plan(load_mission("specs/pickup.ltl"), goal_cells=_goals(load_mission("specs/pickup.ltl")))
    assert (plan.round_trip, plan.blockings) == (PICKUP_ROUND_TRIP, PICKUP_BLOCKINGS) == (ROUND_TRIP, BLOCKINGS_PER_ROUND_TRIP) == (20, 8)
    # two passages, each crossed on both legs: the stairs with the cells either side, the nook's entrance
    assert plan.crossings == 4 and plan.open_moves == 0 and len(plan.passages) == 2
    assert {(2, 3), (2, 4), (2, 5)} <= plan.passages[0] and {(2, 9), (2, 10)} <= plan.passages[1]
    assert plan.path[0] == plan.path[-1] == (1, 1) and (1, 9) in plan.path
    assert plan.patience(200) == default_patience(200) == 22


def test_two_obstacles_block_twice_as_often():
    mission = load_mission("specs/pickup_two_obstacles_joint.ltl")
    plan = mission_tour_plan(mission, goal_cells=_goals(mission))
    assert (plan.obstacles, plan.round_trip, plan.blockings) == (2, 20, 16)
    assert plan.patience(200) == (200 - 20) // 16 == 11


def test_the_warehouse_tour_and_its_hall():
    """A (r1c1) to B (r1c20): 25 moves each way; passages: the stairs r4c5-r4c7 and the doors in
    column 12 (rows 3-5, three wide); open stretches A -> r4c5 (7 moves) and the doors -> B (past
    the hall), each move beyond the first K + 1 = 4 a blocking."""
    mission = load_mission("specs/warehouse.ltl")
    plan = mission_tour_plan(mission, goal_cells=_goals(mission))
    assert plan.round_trip == 50 and plan.crossings == 4 and len(plan.passages) == 2
    assert any({(4, 5), (4, 6), (4, 7)} <= p for p in plan.passages)
    assert any({(3, 12), (4, 12), (5, 12)} <= p for p in plan.passages)
    assert plan.open_moves > 0 and plan.blockings == 2 * 4 + plan.open_moves
    assert plan.patience(200) == (200 - 50) // plan.blockings < default_patience(200)


def test_an_open_corridor_has_no_passage_but_its_long_stretch_counts():
    """A 5 x 12 open floor, goals at the two ends of the middle row: no cut one obstacle can shut
    (five wide); the 11 moves each way are one stretch from a goal to a goal, on which an
    adversary coming back head-on leaves the robot K // 2 = 1 move per yield (K = 3): 11 - 1 =
    10 blockings each way.
    Three wide, every column would be a passage (one obstacle in its middle reaches all three)."""
    grid = GridMap.from_ascii(["." * 12] * 5).with_regions(["a" * 12] * 5)
    model = BeliefModel(grid=grid, range=4.0, robot_start=(2, 0), obstacle_start=(0, 11))
    plan = tour_plan(model, [frozenset({(2, 0)}), frozenset({(2, 11)})], yield_distance=3)
    assert plan.round_trip == 22 and plan.passages == () and plan.open_moves == 20 and plan.blockings == 20
    three = GridMap.from_ascii(["." * 12] * 3).with_regions(["a" * 12] * 3)
    wide3 = tour_plan(BeliefModel(grid=three, range=4.0, robot_start=(1, 0), obstacle_start=(0, 11)),
                      [frozenset({(1, 0)}), frozenset({(1, 11)})], yield_distance=3)
    assert len(wide3.passages) == 1 and {(r, c) for r in range(3) for c in range(1, 11)} == wide3.passages[0]
    # a one-cell-wide corridor: every inner cell is a cut, one passage crossed on both legs; its
    # span (3 moves) is within K + 1 and the stretches to the goals are one move each
    line = GridMap.from_ascii(["." * 6]).with_regions(["a" * 6])
    narrow = tour_plan(BeliefModel(grid=line, range=4.0, robot_start=(0, 0), obstacle_start=(0, 5)),
                       [frozenset({(0, 0)}), frozenset({(0, 5)})], yield_distance=3)
    assert narrow.passages == (frozenset((0, c) for c in range(1, 5)),) and narrow.blockings == 4


def test_unreachable_goals_are_refused():
    """A user's error, not a crash: the CLIs print a GaitkeeperError in one line (sim/cli.py)."""
    grid = GridMap.from_ascii(["..#.."]).with_regions(["aa#bb"])
    model = BeliefModel(grid=grid, range=4.0, robot_start=(0, 0), obstacle_start=(0, 4))
    with pytest.raises(SimulationError, match="not all reachable.*give --patience N"):
        tour_plan(model, [frozenset({(0, 0)}), frozenset({(0, 4)})])


def test_the_tour_starts_at_the_robots_start_and_every_goal_may_be_guarded():
    """One goal 5 moves from the start on an open 5 x 8 floor: the tour is there and back (10
    moves), no passage, one stretch of 5 moves each way from goal to goal, 1 move per yield
    (K // 2 = 1 for K = 3) after the first: 4 each; and at least one blocking per leg.  With
    no goal away from the start, pickup's values."""
    grid = GridMap.from_ascii(["." * 8] * 5).with_regions(["a" * 8] * 5)
    model = BeliefModel(grid=grid, range=4.0, robot_start=(2, 1), obstacle_start=(0, 7))
    plan = tour_plan(model, [frozenset({(2, 6)})], yield_distance=3)
    assert plan.tour == ((2, 1), (2, 6)) and plan.round_trip == 10
    assert plan.passages == () and plan.open_moves == 8 and plan.blockings == 8
    near = tour_plan(model, [frozenset({(2, 3)})], yield_distance=3)  # 2 moves each way: 1 each
    assert near.open_moves == 2 and near.blockings == 2
    assert tour_plan(model, [frozenset({(2, 3)})], obstacles=2, yield_distance=3).blockings == 4
    nowhere = tour_plan(model, [frozenset({(2, 1)})], yield_distance=3)
    assert nowhere.round_trip == 0 and nowhere.patience(200) == default_patience(200) == 22


def test_goals_no_state_of_the_automaton_reaches_are_named():
    """lanes's strategy is winning only because it forces the environment to break assumption
    (c) (synth warns: not well-separated): it never visits y_mark or the cell (0, 9).  pickup's
    strategy visits both of its goals, and so does terrace's every one of its three since its
    map was made well-separated (before, it never visited the cafe or the garage)."""
    from sim.goals import unreached_goals
    from synthesis import read_automaton

    lanes = load_mission("tests/missions/specs/lanes.ltl")
    names = unreached_goals(lanes, read_automaton("tests/missions/automata/lanes.gka"))
    assert [n.split(" (")[0] for n in names] == ["robot = y_mark", "row(robot) = 0 & col(robot) = 9"]
    pickup = load_mission("specs/pickup.ltl")
    assert unreached_goals(pickup, read_automaton("automata/pickup.gka")) == []
    terrace = load_mission("tests/missions/specs/terrace.ltl")
    assert unreached_goals(terrace, read_automaton("tests/missions/automata/terrace.gka")) == []


def test_goals_the_automaton_never_reaches_are_toured_where_the_map_puts_them():
    """lanes's automaton never visits y_mark or (0, 9) (not well-separated), so their cells
    come from the map (sim.patience.map_goal_cells), not specs/pickup.ltl's fallback.  By hand
    on its 3 x 10 corridor: x_mark r0c0 -> y_mark r2c9 (2 down, 9 east: 11 moves), -> r0c9 (2
    north), -> back west along row 0 (9): 22 moves."""
    from sim.patience import map_goal_cells
    from synthesis import read_automaton

    lanes = load_mission("tests/missions/specs/lanes.ltl")
    automaton = read_automaton("tests/missions/automata/lanes.gka")
    plan = mission_tour_plan(lanes, automaton=automaton)
    assert plan.tour[1:] == ((0, 0), (2, 9), (0, 9)) and plan.round_trip == 11 + 2 + 9
    assert plan.patience(60) == (60 - 22) // plan.blockings != (60 - PICKUP_ROUND_TRIP) // PICKUP_BLOCKINGS
    # a goal that is a formula on the robot's row and column gets the cell it names
    cells = map_goal_cells(lanes, automaton,
                           [g.label for g in lanes.goals])
    assert sorted(cells.values(), key=sorted) == sorted([frozenset({lanes.grid.names[n]}) for n in ("x_mark", "y_mark")]
                                                        + [frozenset({(0, 9)})], key=sorted)


def test_the_head_on_return_leaves_one_move_per_yield_for_k_2_and_3():
    """After a yield the obstacle stands K + 1 off; walking towards each other the gap closes by
    2 per step and the robot may not step 1 off the obstacle, so it moves while the gap is >= 3."""
    from sim.patience import head_on_moves

    for k in range(1, 8):
        gap, moves = k + 1, 0
        while gap >= 3:  # the robot's next cell is then >= 2 off: out of the obstacle's reach
            gap, moves = gap - 2, moves + 1
        assert head_on_moves(k) == max(1, moves)
    assert head_on_moves(2) == head_on_moves(3) == 1


def test_ferry_counts_the_head_on_blockings_on_its_lower_floor():
    """ferry (K = 2): upper_desk r1c0 -> lower_desk r2c7 and back, 8 moves each way through the
    passage r2c2-r2c4 (the stair r2c3 and the cells either side).  By hand, each leg: its
    crossing 2, the span r2c2 -> r2c4 (2 moves) within K + 1, the stretch r1c0 -> r2c2 (3 moves)
    and r2c4 -> r2c7 (3 moves) from or to a goal 3 - 1 = 2 each: 6 a leg, 12 a tour.  The old
    count (4: the 3-move stretches "walked in one go") gave patience 11 at 60 steps, where every
    campaign episode failed to climb back; the campaign test runs at 5 (PATIENCE in
    tests/missions/test_missions.py), and the derived default must not exceed it."""
    from synthesis import read_automaton

    ferry = load_mission("tests/missions/specs/ferry.ltl")
    plan = mission_tour_plan(ferry, automaton=read_automaton("tests/missions/automata/ferry.gka"))
    assert plan.round_trip == 16 and plan.passages == (frozenset({(2, 2), (2, 3), (2, 4)}),)
    assert (plan.crossings, plan.open_moves, plan.blockings) == (2, 8, 12)
    assert plan.patience(60) == (60 - 16) // 12 == 3 <= 5


def test_terrace_counts_the_moves_through_its_chain_of_doorways():
    """terrace (K = 2): its two-row floors are chains of doorways (every column's pair of cells is
    a cut), which join into one 19-cell passage crossed on all three legs.  By hand, moves of each
    leg's span through it beyond K + 1 = 3, and of its stretches to and from the goals beyond
    the first: lookout r0c0 -> cafe r3c0 (span r0c1 -> r3c1, 5 moves: 2; stretches 1 and 1: 0),
    cafe -> garage r7c0 (span r3c1 -> r6c1, 9: 6; stretch r6c1 -> r7c0, 2: 1), garage ->
    lookout (span r6c1 -> r0c1, 12: 9; stretch r7c0 -> r6c1: 1): 19, plus 2 x 3 crossings.  The
    old count (6: one crossing a leg) gave patience 27 at 200 steps, and no 200-step episode
    reached the garage; 4 and 10 reached every goal."""
    from synthesis import read_automaton

    terrace = load_mission("tests/missions/specs/terrace.ltl")
    plan = mission_tour_plan(terrace, automaton=read_automaton("tests/missions/automata/terrace.gka"))
    assert plan.round_trip == 34 and len(plan.passages) == 1 and len(plan.passages[0]) == 19
    assert (plan.crossings, plan.open_moves, plan.blockings) == (3, 19, 25)
    assert plan.patience(200) == (200 - 34) // 25 == 6 <= 10
