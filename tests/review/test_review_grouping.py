"""Diffs in spec terms (synthesis/review.py): the grouping of changes per robot cell, per belief
value and per goal, checked on hand-made automata pairs whose differences are known by
construction, and the spec lines named on a real one-line spec change."""

from __future__ import annotations

import json

from review_support import CORRIDOR, GOAL_LINE, moved_goal, synth

from synthesis.canonical import canonicalize, read_automaton
from synthesis.diff import diff
from synthesis.model import Automaton, VarInfo
from synthesis.review import load_context, render_markdown, render_text, review, to_json

ROBOT = VarInfo("robot", "input", "int", 0, 2, (), {0: "r0c0", 1: "r0c1", 2: "r0c2"})
OBST = VarInfo("obstacle", "input", "int", 0, 1, (), {0: "r0c2", 1: "hidden_x"})
NAV = VarInfo("nav", "output", "int", 0, 2, (), {0: "stop", 1: "east", 2: "west"})
STOP, EAST, WEST = 0, 1, 2

# A robot walking r0c0 -> r0c1 -> r0c2 and back, the obstacle seen at r0c2 or hidden.
OLD_VALUES = [(0, 0, EAST), (1, 0, EAST), (1, 1, EAST), (2, 0, WEST), (2, 1, WEST), (1, 0, WEST),
              (1, 1, WEST), (0, 1, EAST)]
OLD_SUCC = [(1, 2), (3, 4), (3, 4), (5, 6), (5, 6), (0, 7), (0, 7), (1, 2)]


def _aut(values, succ):
    return canonicalize(Automaton((ROBOT, OBST, NAV), list(values), [tuple(s) for s in succ], (0, 7)))


def test_one_changed_answer_is_one_cell_one_belief_value():
    old = _aut(OLD_VALUES, OLD_SUCC)
    # new: at r0c2 with the obstacle hidden the robot waits (and keeps waiting until it is seen)
    values = list(OLD_VALUES)
    succ = list(OLD_SUCC)
    values[4] = (2, 1, STOP)
    succ[4] = (3, 4)
    new = _aut(values, succ)
    rv = review(old, new, diff(old, new))
    # By construction: the answer to "robot=r0c2 obstacle=hidden_x" changed, reached from the two
    # states at r0c1 heading east (obstacle r0c2 or hidden): two decisions, both taken at r0c2.
    assert rv.by == "cell" and rv.group_var == "robot" and rv.belief_var == "obstacle"
    assert [(g.key, len(g.decisions), len(g.added), len(g.removed)) for g in rv.groups] == [("r0c2", 2, 1, 1)]
    assert rv.groups[0].added == ["robot=r0c2 obstacle=hidden_x | nav=stop"]
    assert rv.groups[0].removed == ["robot=r0c2 obstacle=hidden_x | nav=west"]
    assert dict(rv.beliefs) == {"hidden_x": 2}
    text = render_text(rv)
    # the same decision at two states is one example with its count
    assert "on robot=r0c2 obstacle=hidden_x: nav=stop (old: nav=west) (at 2 states)" in text
    assert "decisions changed per belief value (obstacle): hidden_x 2" in text


def test_changes_at_two_cells_are_counted_per_cell_most_first():
    old = _aut(OLD_VALUES, OLD_SUCC)
    values = list(OLD_VALUES)
    values[4] = (2, 1, STOP)          # r0c2, hidden: waits (2 decisions, as above)
    values[7] = (0, 1, STOP)          # r0c0, hidden: waits instead of walking east
    succ = list(OLD_SUCC)
    succ[4] = (3, 4)
    succ[7] = (0, 7)
    new = _aut(values, succ)
    rv = review(old, new, diff(old, new))
    got = [(g.key, len(g.decisions)) for g in rv.groups]
    # r0c2: the two states at r0c1 walking east; r0c0: the two states at r0c1 walking west,
    # and the start (the state r0c0 hidden_x is initial): most changes first
    assert got == [("r0c0", 3), ("r0c2", 2)]
    assert [c.at_values for c in rv.groups[0].decisions].count(()) == 1  # one of them at the start
    assert dict(rv.beliefs) == {"hidden_x": 5}
    data = to_json(rv, examples=1)
    assert data["counts"] == {"decisions": 5, "added": 2, "removed": 2}
    assert [(g["key"], g["decisions"], len(g["examples"])) for g in data["groups"]] == [("r0c0", 3, 1), ("r0c2", 2, 1)]
    json.dumps(data)  # JSON-ready


def test_a_game_without_cells_is_grouped_per_situation():
    req = VarInfo("request", "input", "int", 0, 1, (), {0: "north", 1: "east"})
    step = VarInfo("step", "output", "int", 0, 2)
    # the request stays constant during a play; the strategy counts 0 -> 1 -> 2 -> 2
    vals = [(0, 0), (0, 1), (0, 2), (1, 0), (1, 1), (1, 2)]
    succ = [(1,), (2,), (2,), (4,), (5,), (5,)]
    old = canonicalize(Automaton((req, step), vals, succ, (0, 3)))
    succ2 = [(1,), (2,), (2,), (4,), (4,), (5,)]  # east: stuck at step 1 (answers 1 instead of 2)
    new = canonicalize(Automaton((req, step), vals, succ2, (0, 3)))
    rv = review(old, new, diff(old, new))
    assert rv.by == "situation"
    assert [(g.key, len(g.decisions)) for g in rv.groups] == [("request=east", 1)]
    assert "per situation (the inputs)" in render_text(rv)


def test_spec_lines_are_named_next_to_the_goal_and_cells_they_changed(tmp_path):
    (tmp_path / "old").mkdir()
    (tmp_path / "new").mkdir()
    old_spec, new_spec = tmp_path / "old" / "corridor.ltl", tmp_path / "new" / "corridor.ltl"
    old_spec.write_text(CORRIDOR)
    new_spec.write_text(moved_goal())
    synth(old_spec, tmp_path / "old.gka", tmp_path / "build-old")
    synth(new_spec, tmp_path / "new.gka", tmp_path / "build-new")
    old, new = read_automaton(tmp_path / "old.gka"), read_automaton(tmp_path / "new.gka")
    rv = review(old, new, diff(old, new), load_context(old_spec), load_context(new_spec))
    assert [h.where for h in rv.hunks] == [f"{new_spec}:{GOAL_LINE}"]
    assert rv.hunks[0].kinds == ["goal 1"]
    g1, g2 = rv.goals
    # the goal 'robot = far' holds exactly at far, the new one exactly at r1c4
    assert set(g1.old) == {"far"} and set(g1.new) == {"r1c4"} and g1.changed
    assert set(g2.old) == set(g2.new) == {"home"} and not g2.changed
    keys = {g.key: g for g in rv.groups}
    assert f"{new_spec}:{GOAL_LINE}" in keys["r1c4"].hunks  # the line names r1c4 ...
    text = render_text(rv)
    assert f"goal 1 {new_spec}:{GOAL_LINE}:1 `guarantee always eventually robot = r1c4`: now at r1c4; no longer at far" in text
    md = render_markdown(rv)
    assert md.startswith("### ") and "| cell (`robot`) |" in md
    assert "<details><summary>Details</summary>" in md and md.rstrip().endswith("</details>")
    assert f"`{new_spec}:{GOAL_LINE}` (goal 1)" in md


def test_a_spec_of_another_compilation_is_not_used(tmp_path):
    spec = tmp_path / "corridor.ltl"
    spec.write_text(CORRIDOR)
    other = tmp_path / "other.ltl"
    other.write_text(moved_goal())
    synth(spec, tmp_path / "a.gka", tmp_path / "build")
    a = read_automaton(tmp_path / "a.gka")
    rv = review(a, a, diff(a, a), load_context(other), load_context(spec))
    assert any("does not compile to the old automaton's spec" in n for n in rv.notes)
    assert rv.hunks == [] and rv.same
