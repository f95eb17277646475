"""Plays of the action game (specs/action.ltl): monotone turns, none on straight moves, and as
few keyframes as the game allows, checked against an independent breadth-first search over the
spec (sim.action_bfs, which never reads the automaton)."""

from __future__ import annotations

import contextlib
import io
import json
import os

import pytest

from sim.motion import ActionGame
from synthesis import read_automaton

SPEC = "specs/action.ltl"


@pytest.fixture(scope="module")
def game():
    return ActionGame.load(SPEC, read_automaton("automata/action.gka"))


@pytest.fixture(scope="module")
def plays_json():
    """``gaitkeeper plays specs/action.ltl --json`` (sim.plays.plays_main), run once for the
    module: its exit status and standard output. Its rows are sim.plays.plays_table of the
    committed automaton, which takes a fresh game about 8 s of CPU to fill."""
    from sim.plays import plays_main

    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        status = plays_main([SPEC, "--json"])
    return status, out.getvalue()


@pytest.fixture(scope="module")
def rows(plays_json):
    """Every play of the action game, one row per input valuation (the JSON rows of plays_table)."""
    status, text = plays_json
    assert status == 0
    return json.loads(text)["plays"]


def test_every_turn_is_four_heading_changes_its_own_way_and_straight_moves_none(rows):
    turns = {("north", "east"): "left", ("west", "north"): "left", ("south", "west"): "left",
             ("east", "south"): "left", ("east", "north"): "right", ("north", "west"): "right",
             ("west", "south"): "right", ("south", "east"): "right"}
    # x 13 offsets x 2 feet: flat (4 straight + 8 turns); on a stair cell 4 straight x (down, up);
    # onto one (4 straight + 8 turns) x (down, up)
    assert len(rows) == (12 + 8 + 24) * 13 * 2
    assert all(r["keyframes"] is not None for r in rows), [r for r in rows if r["keyframes"] is None][:3]
    for r in rows:
        changes = r["heading_changes"]
        if r["request"] == r["from"]:
            assert set(changes) == {"none"}, r
        else:
            way = turns[(r["request"], r["from"])]
            assert changes.count(way) == 4 and changes.count("none") == len(changes) - 4, r
        # the row's shape; whether its play is as short as the game allows is checked against
        # the breadth-first search below (without --bfs, "shortest" is the row's own keyframes)
        assert r["keyframes"] == len(changes) == len(r["step_lengths"]) and r["shortest_by"] == "strategy"
        assert r["end_offset"] in OFFSETS  # closed under chaining plays
        assert r["end_offset"] - r["offset"] == (1 if r["end_foot"] == "left" else -1) or r["request"] != r["from"]


#: The entry offsets the game assumes (specs/action.ltl): every play ends at one of them.
OFFSETS = (-11, -10, -9, -8, -7, -1, 0, 1, 7, 8, 9, 10, 11)


def test_a_play_walks_exactly_its_fine_displacements_and_lands_standing(game):
    """Hand-check of east from east, entry offset 0, standing on the left foot: a small start
    (2 fine cells), six large steps (4 each) with the stop last: 2 + 6 * 4 = 26 = one cell; the
    stop steps onto the right foot, so the CoM comes to rest one fine cell right of the line."""
    play = game.keyframes("east", "east", "flat", 0, "left")
    assert [a.step_length.value for a in play.actions] == ["small"] + ["large"] * 6
    assert [a.c_stop for a in play.actions] == [False] * 6 + [True]
    assert play.displacements() == [(2, 0)] + [(4, 0)] * 5 + [(4, -1)]
    assert play.start == (39, 39) and play.end == (65, 38)
    # stances alternate from the entry foot; the stop lands on the seventh step's next foot
    assert [a.i_st.value for a in play.actions] == ["left", "right"] * 3 + ["left"]
    assert play.foot == "right"
    # ... and the next straight move, standing over the right foot, comes back to the line
    back = game.keyframes("east", "east", "flat", -1, "right")
    assert back.displacements()[-1] == (4, 1) and back.end == (65, 39) and back.foot == "left"


def test_a_left_turn_drifts_as_the_keyframe_policy_makes_it(game):
    """North from east on the right foot: one small straight step, the turn small, large,
    small, large (Eqs. 9-10) through headings 1-4, then straight: 2 + 6 = 8 fine cells east."""
    play = game.keyframes("north", "east", "flat", 8, "right")
    hc = [a.heading_change.value for a in play.actions]
    assert hc[:5] == ["none", "left", "left", "left", "left"]
    assert [a.step_length.value for a in play.actions[1:5]] == ["small", "large", "small", "large"]
    assert play.displacements()[:5] == [(2, 0), (2, 1), (3, 3), (1, 2), (0, 4)]
    # the walk ends 8 fine cells east of the start, the CoM at rest one cell to the stop foot's side
    side = -1 if play.foot == "left" else 1  # left of north is west (-x)
    assert play.end[0] - play.start[0] == 8 + side and play.end[1] == 65


# a turn (the straight plays are hand-checked above) and a straight move onto a rising flight;
# about 1-2 minutes each on the shared machine
BFS_CASES = [("north", "east", "flat", 8, "right"), ("south", "south", "up_ahead", 1, "left")]
if os.environ.get("GAITKEEPER_FULL_BFS"):
    BFS_CASES = None  # every play (about a minute each)


@pytest.fixture(scope="module")
def bfs():
    from sim.action_bfs import ActionGameBFS

    return ActionGameBFS(SPEC)


def _cases(game):
    if BFS_CASES is not None:
        return BFS_CASES
    return [(c["request"], c["from"], c["terrain"], c["offset"], c["foot"]) for c in game.input_combinations()]


class _Only:
    """``game`` restricted to the input valuations ``cases`` (the part of an ActionGame that
    sim.plays.plays_table reads), so that its --bfs path runs on a few plays only."""

    def __init__(self, game, cases):
        self.game, self.cases = game, set(cases)

    def input_combinations(self):
        return [c for c in self.game.input_combinations() if _key(c) in self.cases]

    def keyframes(self, *args):
        return self.game.keyframes(*args)


class _Searched:
    """The search's depths found by the test itself, served as ActionGameBFS.shortest (so that
    plays_table's --bfs path is checked without searching every play twice)."""

    def __init__(self, depths):
        self.depths = depths

    def shortest(self, inputs):
        return self.depths[_key(inputs)]


def _key(inputs):
    return (str(inputs["request"]), str(inputs["from"]), str(inputs["terrain"]), int(inputs["offset"]),
            str(inputs["foot"]))


def test_plays_are_as_short_as_a_breadth_first_search_over_the_spec_allows(game, bfs, rows):
    """The table's plays (``gaitkeeper plays --json``, the module's rows) have as many keyframes
    as the breadth-first search over the spec finds (it never reads the automaton), and
    plays_table's --bfs path puts that search's depth in ``shortest``."""
    table = {_key(r): r for r in rows}
    depths = {}
    for request, entered, terrain, offset, foot in _cases(game):
        case = (request, entered, terrain, offset, foot)
        found = bfs.search({"request": request, "from": entered, "terrain": terrain, "offset": offset, "foot": foot})
        assert found.witness_ok, "the search's shortest play breaks a SYS_TRANS clause"
        assert table[case]["keyframes"] == found.depth, case
        depths[case] = found.depth
    from sim.plays import plays_table

    checked = plays_table(_Only(game, depths), _Searched(depths))
    assert len(checked) == len(depths)
    for r in checked:
        assert r["shortest_by"] == "bfs" and r["keyframes"] == r["shortest"] == depths[_key(r)], r
    # negative control: a search that allowed one keyframe fewer shows every play as too long
    fewer = plays_table(_Only(game, depths), _Searched({k: d - 1 for k, d in depths.items()}))
    assert all(r["keyframes"] == r["shortest"] + 1 for r in fewer), fewer


#: Moves whose plays end on either foot (specs/action.ltl's end_foot; the executor's choice before a
#: turn, docs/sim.md): a straight move (7 or 8 steps) and a turn.
END_FOOT_CASES = [("south", "south", "flat", 10, "left"), ("north", "east", "flat", 8, "right")]


def test_plays_ending_on_each_foot_are_as_short_as_the_search_allows_for_that_foot(game, bfs):
    """For each end foot the automaton's shortest play ending on it has as many keyframes as
    the breadth-first search with that end foot fixed finds (the search never reads the
    automaton), and the two feet differ by one keyframe (one more step flips the stance)."""
    for request, entered, terrain, offset, foot in END_FOOT_CASES:
        plays = game.plays(request, entered, terrain, offset, foot)
        depth = {}
        for end in ("left", "right"):
            ours = [p for p in plays if p.foot == end]
            found = bfs.search({"request": request, "from": entered, "terrain": terrain, "offset": offset,
                                "foot": foot, "end_foot": end})
            assert ours and found.witness_ok, (request, entered, offset, foot, end)
            assert min(len(p.actions) for p in ours) == found.depth, (request, entered, offset, foot, end)
            depth[end] = found.depth
        assert abs(depth["left"] - depth["right"]) == 1
        assert min(depth.values()) == len(game.keyframes(request, entered, terrain, offset, foot).actions)


def test_the_search_finds_nothing_shorter_when_the_goal_is_unreachable(bfs):
    # entry offset 4 is not one the game assumes (OFFSETS): no initial state
    assert bfs.search({"request": "east", "from": "east", "terrain": "flat", "offset": 4, "foot": "left"}).depth is None


def test_plays_cli_json(plays_json):
    from sim.plays import plays_main

    status, text = plays_json
    assert status == 0
    data = json.loads(text)
    row = data["plays"][0]
    assert {"request", "from", "terrain", "offset", "keyframes", "shortest", "heading_changes"} <= set(row)
    assert set(row["heading_changes"]) <= {"left", "none", "right"}
    assert plays_main(["no/such.ltl"]) != 0
