"""``diff``: behavioural differences between automata, checked on hand-made changes."""

from __future__ import annotations

import dataclasses

from automata_support import ARBITER, REQ_GRANT, good_automaton

from synthesis.canonical import canonicalize, minimise
from synthesis.diff import diff
from synthesis.model import Automaton, VarInfo


def test_identical_and_renumbered_automata_have_no_difference():
    _, a = good_automaton(ARBITER)
    assert diff(a, a).same
    assert diff(a, minimise(a)).same  # the quotient behaves the same


def test_a_changed_answer_is_reported_where_it_happens():
    _, a = good_automaton(REQ_GRANT)
    b = dataclasses.replace(a, values=list(a.values), successors=list(a.successors))
    for s in range(len(b)):
        if b.values[s] == (True, True):
            b.values[s] = (True, False)  # the system no longer grants
    b = canonicalize(b)
    rep = diff(a, b)
    assert not rep.same
    # the explicit strategy already visits req=true | grant=false
    assert rep.added == [] and rep.removed == ["req=true | grant=true"]
    texts = [str(c) for c in rep.changes]
    assert any("req=false | grant=false" in t and "on req=true new answers grant=false (old: grant=true)" in t
               for t in texts), texts


def test_moves_handled_by_only_one_side_and_other_variables():
    v = (VarInfo("x", "input", "bool", 0, 1, ("x",)), VarInfo("y", "output", "bool", 0, 1, ("y",)))
    old = canonicalize(Automaton(v, [(False, False), (True, True)], [(0, 1), (0, 1)], (0,)))
    new = canonicalize(Automaton(v, [(False, False), (True, True)], [(0,), (0, 1)], (0,)))
    rep = diff(old, new)
    assert [str(c) for c in rep.changes] == [
        "at x=false | y=false (old 0, new 0): on x=true old answered y=true; new has no move"]
    other = canonicalize(Automaton(v[:1], [(False,)], [(0,)], (0,)))
    rep = diff(old, other)
    assert not rep.comparable and not rep.same and "removed: y" in rep.render()


def test_a_grown_enumeration_is_compared_by_value_names():
    x = VarInfo("x", "input", "bool", 0, 1, ("x",))
    small = VarInfo("mode", "output", "int", 0, 1, (), {0: "idle", 1: "run"})
    big = VarInfo("mode", "output", "int", 0, 2, (), {0: "halt", 1: "idle", 2: "run"})
    old = canonicalize(Automaton((x, small), [(False, 0), (True, 1)], [(0, 1), (0, 1)], (0,)))
    new = canonicalize(Automaton((x, big), [(False, 1), (True, 2)], [(0, 1), (0, 1)], (0,)))
    rep = diff(old, new)
    assert rep.comparable and rep.same and "domains changed: mode" in rep.render()
    newer = canonicalize(Automaton((x, big), [(False, 1), (True, 0)], [(0, 1), (0, 1)], (0,)))
    rep = diff(old, newer)
    assert [str(c) for c in rep.changes] == [
        "at x=false | mode=idle (old 0, new 1): on x=true new answers mode=halt (old: mode=run)"]


def test_renamed_values_are_compared_by_number():
    x = VarInfo("x", "input", "bool", 0, 1, ("x",))
    old_v = VarInfo("move", "output", "int", 0, 1, (), {0: "go_stop", 1: "go_east"})
    new_v = VarInfo("move", "output", "int", 0, 1, (), {0: "stop", 1: "east"})
    old = canonicalize(Automaton((x, old_v), [(False, 0), (True, 1)], [(0, 1), (0, 1)], (0,)))
    new = canonicalize(Automaton((x, new_v), [(False, 0), (True, 1)], [(0, 1), (0, 1)], (0,)))
    rep = diff(old, new)
    assert rep.same and "value names changed: move" in rep.render()
