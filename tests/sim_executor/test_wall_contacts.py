"""Footprint-wall contacts of the motion layer: every static contact says where (time, step,
play, cell, wall, part, depth); the executor takes, of the action automaton's plays for a move,
one whose footprint stays clear of the walls and whose feet stand on the ground, looking two
moves ahead; the default campaign's seeds that touched the
wall r3c4 on main (1, 2, 3, 5: the straight plays past the stair cell at entry offset 11) are
clean; and the counter fires on a plan driven into a wall."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from sim.clearance import BODY_HALF_WIDTH, WALL_HALF_FRACTION, check_clearance
from sim.plan import Foothold, MotionPlan, Terrain
from synthesis import read_automaton

S = 2.7
SPEC = "specs/pickup.ltl"


@pytest.fixture(scope="module")
def game():
    from sim.motion import ActionGame

    return ActionGame.load("specs/action.ltl", read_automaton("automata/action.gka"))


def _closing_walk(gap0: float, gap1: float) -> MotionPlan:
    """The CoM walks north alongside the west face of the wall r1c1 of a 3 x 3 floor (y from
    1.1 S to 1.9 S, within the wall's box), ``gap0`` m from it at the start and ``gap1`` at
    the end (a straight line); the feet stand far off."""
    face = 1.5 * S - WALL_HALF_FRACTION * S
    t = np.linspace(0.0, 10.0, 201)
    x = face - (gap0 + (gap1 - gap0) * t / 10.0)
    com = np.column_stack([x, 1.1 * S + 0.8 * S * t / 10.0, np.full_like(t, 0.9)])
    feet = [Foothold((0.5, 0.5 * S, 0.0), math.pi / 2, "left", 0.0, 4.0),
            Foothold((0.5, 2.5 * S, 0.0), math.pi / 2, "left", 6.0, math.inf),
            Foothold((0.3, 0.5 * S, 0.0), math.pi / 2, "right", 0.0, math.inf)]
    return MotionPlan(times=t, com_pos=com, com_vel=np.zeros_like(com), footholds=tuple(feet),
                      heading=np.full_like(t, math.pi / 2))


def test_a_contact_names_its_step_play_part_wall_cell_and_deepest_depth():
    terrain = Terrain.flat(3, 3, cell_size=S, obstacles=frozenset({(1, 1)}))
    moves = [(0.0, "step 0: stop in r2c0"), (5.0, "step 1: r2c0 -> r1c0, play request=north from=north")]
    # the gap closes from 0.35 m to 0.20 m: the body (half-width 0.30 m) touches from gap 0.30
    # (t = 10/3 s) on, deepest at the end: 0.30 - 0.20 = 0.10 m, at t = 10 s, in step 1
    r = check_clearance(_closing_walk(0.35, 0.20), terrain, moves)
    assert r["static_contacts"] == 1
    (rec,) = r["static_contact_records"]
    assert rec["depth"] == pytest.approx(BODY_HALF_WIDTH - 0.20, abs=1e-4)
    assert rec["t_start"] == pytest.approx(10.0 / 3.0, abs=0.05) and rec["t_end"] == pytest.approx(10.0)
    assert rec["touches"] == "wall r1c1" and rec["part"].startswith("body (half-width 0.30 m)")
    assert rec["cell"] == "r1c0"  # at the end x = face - 0.2 = 2.64 m, y = 1.9 S: west of the wall
    assert rec["move"] == moves[1][1]
    line = r["static_contact_details"][0]
    for part in ("0.100 m into wall r1c1", "in r1c0", "step 1: r2c0 -> r1c0", "t=3.3"):
        assert part in line, line


def test_a_swinging_foot_and_a_standing_foot_are_told_apart():
    terrain = Terrain.flat(3, 3, cell_size=S, obstacles=frozenset({(1, 1)}))
    face = 1.5 * S - WALL_HALF_FRACTION * S
    t = np.linspace(0.0, 10.0, 201)
    com = np.column_stack([np.full_like(t, 0.9), 0.5 * S + 2.0 * S * t / 10.0, np.full_like(t, 0.9)])
    # the left foot stands 0.01 m from the wall's face (its radius is 0.03 m) and swings away
    feet = [Foothold((face - 0.01, 1.5 * S, 0.0), math.pi / 2, "left", 0.0, 4.0),
            Foothold((0.5, 2.5 * S, 0.0), math.pi / 2, "left", 6.0, math.inf),
            Foothold((0.3, 0.5 * S, 0.0), math.pi / 2, "right", 0.0, math.inf)]
    plan = MotionPlan(times=t, com_pos=com, com_vel=np.zeros_like(com), footholds=tuple(feet),
                      heading=np.full_like(t, math.pi / 2))
    r = check_clearance(plan, terrain)
    assert r["static_contacts"] == 1
    assert r["static_contact_records"][0]["part"] == "left foot (standing)"
    assert r["static_contact_records"][0]["depth"] == pytest.approx(0.02, abs=1e-6)
    # the same foot standing well off and swinging through the wall's face
    feet = [Foothold((0.5, 0.5 * S, 0.0), math.pi / 2, "left", 0.0, 4.0),
            Foothold((face + 0.5, 2.0 * S, 0.0), math.pi / 2, "left", 6.0, math.inf), feet[2]]
    plan = dataclasses.replace(plan, footholds=tuple(feet))
    parts = [rec["part"] for rec in check_clearance(plan, terrain)["static_contact_records"]]
    assert "left foot (swinging)" in parts


def _corridor(request: str) -> Terrain:
    """A 5 x 5 floor on which only the cell (2, 2) and its neighbour ``request`` are free."""
    from compiler.maps import CARDINAL

    dr, dc = CARDINAL[request]
    free = {(2, 2), (2 + dr, 2 + dc)}
    return Terrain.flat(5, 5, cell_size=S, obstacles=frozenset(
        (r, c) for r in range(5) for c in range(5) if (r, c) not in free))


def test_the_executor_takes_a_clear_play_where_the_shortest_touches(game):
    from sim.motion import choose_play, move_segment, segment_plan

    # a straight move west between walls, entered 11 fine cells (1.14 m) left of the travel
    # line on the left foot: main's play (the automaton's first shortest one) puts the body
    # into the wall south of the line; another of the automaton's plays for these inputs, as
    # short, sways less and stays clear
    terrain = _corridor("west")
    centre = terrain.cell_center((2, 2))
    args = (game, centre, S, 0.0, "west", "west", "flat", 0.0, 11, "left")
    shortest, first = move_segment(*args)
    assert first == game.keyframes("west", "west", "flat", 11, "left")
    touching = check_clearance(segment_plan(shortest), terrain)
    assert touching["static_contacts"] > 0 and "into wall r3c" in touching["static_contact_details"][0]
    seg, play = choose_play(game, terrain, *args[1:])
    assert play in game.plays("west", "west", "flat", 11, "left") and play != first
    assert len(play.actions) == len(first.actions) and play.end == first.end
    clear = check_clearance(segment_plan(seg), terrain)
    assert clear["static_contacts"] == 0 and clear["min_static_clearance"] > 0.0
    # with no wall about, the shortest play is kept
    open_floor = Terrain.flat(5, 5, cell_size=S)
    assert choose_play(game, open_floor, *args[1:])[1] == first


def test_when_no_play_is_clear_the_shortest_is_taken_and_its_contact_counted(game):
    from sim.motion import choose_play, segment_plan

    # entered on the right foot at offset 11, every play of the automaton touches the corridor's
    # wall: the executor does not hide it
    terrain = _corridor("west")
    seg, play = choose_play(game, terrain, terrain.cell_center((2, 2)), S, 0.0, "west", "west", "flat", 0.0,
                            11, "right")
    assert play == game.keyframes("west", "west", "flat", 11, "right")
    assert check_clearance(segment_plan(seg), terrain)["static_contacts"] > 0


def _corner() -> Terrain:
    """A 5 x 5 floor on which only a corridor south down column 2 and then west along row 2 is
    free: the corner cell (2, 2) has walls south and east of it."""
    free = {(0, 2), (1, 2), (2, 2), (2, 1), (2, 0)}
    return Terrain.flat(5, 5, cell_size=S, obstacles=frozenset(
        (r, c) for r in range(5) for c in range(5) if (r, c) not in free))


def test_before_a_turn_towards_a_wall_the_executor_ends_the_move_on_the_other_foot(game):
    """South from (1, 2) to the corner (2, 2), entered 10 fine cells left of the line on the left
    foot, then west: a right turn.  The shortest plays of the first move end on the right foot,
    the turn's own side, so the turn first takes two straight steps south towards the wall
    south of the corner, and every play of the automaton for it touches that wall.  The
    automaton also has plays of the first move, one keyframe longer, that end on the left foot
    (specs/action.ltl's end_foot); after one of those the turn has a clear play.  Told the next
    move, the executor takes such a play; not told, the shortest."""
    from sim.motion import choose_play, lateral_offset, move_segment, segment_plan

    terrain = _corner()
    args = (terrain.cell_center((1, 2)), S, 0.0, "south", "south", "flat", 0.0, 10, "left")
    turn_at = (terrain.cell_center((2, 2)), 0.0, "west", "south", "flat")

    def turn_plays(seg, play):
        offset = lateral_offset("south", play.end[0] - 39, play.end[1] - 39 + 26)
        for q in game.plays("west", "south", "flat", offset, play.foot):
            yield move_segment(game, turn_at[0], S, 0.0, "west", "south", "flat", 0.0, offset, play.foot,
                               seg.rest_foot[:2], q)[0]

    shortest = game.keyframes("south", "south", "flat", 10, "left")
    assert shortest.foot == "right"
    seg, play = choose_play(game, terrain, *args)  # the next move not told: the shortest
    assert play == shortest and check_clearance(segment_plan(seg), terrain)["static_contacts"] == 0
    assert all(check_clearance(segment_plan(t), terrain)["static_contacts"] > 0 for t in turn_plays(seg, play))
    seg, play = choose_play(game, terrain, *args, then=(turn_at,))
    assert play in game.plays("south", "south", "flat", 10, "left")
    assert play.foot == "left" and len(play.actions) == len(shortest.actions) + 1
    assert check_clearance(segment_plan(seg), terrain)["static_contacts"] == 0
    assert any(check_clearance(segment_plan(t), terrain)["static_contacts"] == 0 for t in turn_plays(seg, play))
    # with no wall about, the shortest play is kept even when the next move is told
    open_floor = Terrain.flat(5, 5, cell_size=S)
    assert choose_play(game, open_floor, *args, then=(turn_at,))[1] == shortest


def _patrol_corner() -> Terrain:
    """patrol's north-west room by its wall (tests/missions/specs/patrol.ltl), flat: a 4 x 5
    floor whose column 4 is a wall but for (2, 4) (patrol's stair, a free cell here)."""
    return Terrain.flat(4, 5, cell_size=S, obstacles=frozenset({(0, 4), (1, 4), (3, 4)}))


def _walk(game, terrain, moves, lookahead: int, offset: int = 9, foot: str = "right"):
    """The moves ``moves`` ((cell, request, entered[, terrain input]) each, the first entered at
    ``offset`` on ``foot``; by default 9 on the right foot, as patrol's robot reached r1c1)
    chosen one after another as build_motion chooses them, each told the next ``lookahead``
    moves: [(play, segment)]."""
    from sim.motion import choose_play, end_offset

    moves = [(*m, "flat")[:4] for m in moves]
    then = [(terrain.cell_center(cell), terrain.ground_height(cell), request, entered, ground)
            for cell, request, entered, ground in moves]
    start, out = None, []
    for k, (cell, request, entered, ground) in enumerate(moves):
        seg, play = choose_play(game, terrain, terrain.cell_center(cell), S, terrain.ground_height(cell), request,
                                entered, ground, 0.0, offset, foot, start, then=tuple(then[k + 1:k + 1 + lookahead]))
        out.append((play, seg))
        offset, foot, start = end_offset(play, request), play.foot, seg.rest_foot[:2]
    return out


def test_a_turn_two_moves_ahead_is_looked_at(game):
    """patrol's contact, in small: r1c1 -> r1c2 (a left turn east, entered heading north), r1c2
    -> r1c3 (straight) and south to r2c3 (a right turn towards the wall r1c4).  The shortest
    play of the first move ends 11 fine cells off the line, and the straight move from there has
    plays ending only on the right foot: the turn's own side, so the turn walks two straight
    steps east first and every play of it touches r1c4 (0.018 m in patrol's campaign).  Told
    only the next move (the look-ahead before this test), the executor walks into the wall;
    told the next two (sim.motion.LOOKAHEAD), it takes a first play one keyframe longer that
    ends on the right foot 9 off, the straight move then ends on the left foot and the turn is
    clear."""
    from sim.motion import LOOKAHEAD, segment_plan

    terrain = _patrol_corner()
    moves = [((1, 1), "east", "north"), ((1, 2), "east", "east"), ((1, 3), "south", "east")]
    shortest = game.keyframes("east", "north", "flat", 9, "right")
    near = _walk(game, terrain, moves, 1)
    assert near[0][0] == shortest and near[1][0].foot == "right"
    contacts = [check_clearance(segment_plan(seg), terrain)["static_contacts"] for _, seg in near]
    assert contacts[:2] == [0, 0] and contacts[2] > 0
    assert "into wall r1c4" in check_clearance(segment_plan(near[2][1]), terrain)["static_contact_details"][0]
    assert LOOKAHEAD >= 2
    far = _walk(game, terrain, moves, LOOKAHEAD)
    assert all(check_clearance(segment_plan(seg), terrain)["static_contacts"] == 0 for _, seg in far)
    first = far[0][0]
    assert first in game.plays("east", "north", "flat", 9, "right") and first != shortest
    assert len(first.actions) == len(shortest.actions) + 1
    assert far[1][0].foot == "left"  # the turn south, a right turn, is entered on the other foot
    # on an open floor the shortest plays are kept
    open_floor = Terrain.flat(4, 5, cell_size=S)
    assert _walk(game, open_floor, moves, LOOKAHEAD)[0][0] == shortest


def test_the_executor_takes_plays_whose_feet_stand_on_the_treads(game):
    """The footing check is part of a clear play.  patrol's seed 4, once the executor looked two
    moves ahead for walls alone: south from r1c3 into r2c3 (a right turn, entered heading east
    10 fine cells left of the line on the left foot), then east onto the stair r2c4, which
    descends east (a left turn onto a flight).  The action game places keyframes on the CoM's
    line, psp the feet beside it: in the automaton's first three plays of the turn onto the
    flight entered 10 off on the left foot the right foot lands 0.08 m past the first riser, its
    heel on the upper tread (sim/footing.py fires: a violation).  After the shortest plays of the
    turn south (12 keyframes, ending on the left foot 9 or 10 off) no play of the turn onto the
    flight is clear; after one a keyframe longer, ending on the right foot 7 off, every one is.
    Told the next move, the executor takes it, and both moves are clear; not told, the shortest,
    and the move onto the flight is not."""
    from sim.footing import check_footing
    from sim.mission import load_mission
    from sim.motion import move_segment, segment_plan

    terrain = load_mission("tests/missions/specs/patrol.ltl").terrain()
    centre, z0 = terrain.cell_center((2, 3)), terrain.ground_height((2, 3))
    onto = ("east", "south", "down_ahead", 10, "left")
    for q in game.plays(*onto)[:3]:
        plan = segment_plan(move_segment(game, centre, S, z0, *onto[:3], 0.0, *onto[3:], None, q)[0])
        f = check_footing(plan, terrain)
        assert f["footing_errors"] > 0 and "into the ground (ground 0.20/0.10/0.10" in f["footing_details"][0]

    def unsound(seg):
        plan = segment_plan(seg)
        return check_footing(plan, terrain)["footing_errors"] + check_clearance(plan, terrain)["static_contacts"]

    moves = [((1, 3), "south", "east"), ((2, 3), "east", "south", "down_ahead")]
    shortest = game.keyframes("south", "east", "flat", 10, "left")
    near = _walk(game, terrain, moves, 0, offset=10, foot="left")
    assert near[0][0] == shortest and unsound(near[0][1]) == 0 and unsound(near[1][1]) > 0
    far = _walk(game, terrain, moves, 1, offset=10, foot="left")
    assert [unsound(seg) for _, seg in far] == [0, 0]
    assert far[0][0].foot == "right" and len(far[0][0].actions) == len(shortest.actions) + 1


def _episode(seed: int, steps: int) -> dict:
    from sim.automata_io import automaton_path
    from sim.episode import run_episode

    return run_episode(seed, spec=SPEC, automaton=str(automaton_path(SPEC)), obstacle="adversarial",
                       steps=steps, action_spec="specs/action.ltl")


def test_the_default_campaigns_seeds_that_touched_r3c4_are_clean():
    # on main these seeds' robots walked the stair cell r2c4 at 11 fine cells south of its
    # centre line (a turn south -> west ended there; straight plays keep the offset) and the
    # body touched the wall r3c4 twice (2.6-3.6 cm deep) at steps 141, 185, 165 and 139
    for seed, steps in ((1, 146), (2, 190), (3, 170), (5, 144)):
        e = _episode(seed, steps)
        assert e["static_contacts"] == 0, e.get("static_contact_details")
        assert e["collisions"] == 0 and e["violations"] == 0, e
        assert e["min_static_clearance"] > 0.0


def test_a_plan_driven_into_a_wall_fires_the_counter_and_says_where():
    from sim.automata_io import automaton_path
    from sim.campaign import summarise
    from sim.episode import _loaded, _motion

    mission = _loaded(SPEC, str(automaton_path(SPEC)))[0]
    layer = _motion("specs/action.ltl", None)
    terrain = mission.terrain()
    # the first move of seed 0 goes east from the pick-up cell r1c1 into r1c2: make r1c2 a wall
    # the navigation game does not know of
    walled = dataclasses.replace(terrain, obstacles=terrain.obstacles | {(1, 2)})
    layer._terrain[mission.path] = walled
    try:
        e = _episode(0, 3)
    finally:
        layer._terrain.pop(mission.path)
    assert e["static_contacts"] > 0 and e["collisions"] >= e["static_contacts"]
    assert e["collision_details"] and all(d.startswith("static contact t=") for d in e["collision_details"])
    rec = e["static_contact_records"][0]
    assert rec["touches"] == "wall r1c2" and rec["depth"] > 0.0
    assert rec["move"].startswith("step ") and "play request=east" in rec["move"]
    summary = summarise([e])
    assert summary["static_contacts"] == e["static_contacts"]
    assert summary["static_contact_details"][0].startswith("seed 0: t=")
    # and without the extra wall the same episode is clean
    assert _episode(0, 3)["static_contacts"] == 0
