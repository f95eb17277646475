"""The summary play of a counterstrategy (synthesis/counterplay.py): a real play of
the counterstrategy (every step a listed transition), a cycle that repeats and never meets
the goal of its rank, or a finite play into a deadlock; deterministic and short."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from synthesis.counterplay import frontier_deadlock, lasso, summary, trap_step
from synthesis.loading import from_slugsin_text
from synthesis.strategy import parse_counterstrategy
from synthesis.slugsin_reader import evaluate
from synthesis.synth import OUR_SLUGS, synth_main

HERE = Path(__file__).resolve().parent
TOGGLE = HERE / "toggle_unrealizable.slugsin"  # a toggles, x' = a' & b', goals !x and x

# A hand-written counterstrategy of TOGGLE's kind (not from any backend): from state 0
# (x=1, goal 1 met) the play goes 0 -> 1 -> 2 -> 3 -> 1; state 2 also offers 4, which is
# trapped (its only answer 5 is followed by the deadlock 6).
HAND = """State 0 with rank (0,1) -> <a:0, b:1, x:1>
\tWith successors : 1
State 1 with rank (0,1) -> <a:1, b:0, x:0>
\tWith successors : 2
State 2 with rank (0,1) -> <a:0, b:0, x:0>
\tWith successors : 3, 4
State 3 with rank (0,1) -> <a:1, b:0, x:0>
\tWith successors : 1
State 4 with rank (0,1) -> <a:1, b:1, x:1>
\tWith successors : 5
State 5 with rank (0,1) -> <a:0, b:1, x:1>
\tWith successors : 6
State 6 with rank (0,1) -> <a:1, b:1>
\tWith no successors.
"""
HAND_SPEC = """[INPUT]
a
b

[OUTPUT]
x

[ENV_INIT]
b

[SYS_LIVENESS]
! x
x
"""

needs_slugs = pytest.mark.skipif(not (OUR_SLUGS.is_file() and os.access(OUR_SLUGS, os.X_OK)),
                                 reason="slugs/build/slugs is not built")


def _check_real_play(play, states, spec):
    """Each step is a listed transition; the cycle closes; no state of the cycle meets the
    goal of its rank (evaluated here on the source formula with the reader's evaluate)."""
    ids = [states[s].ident for s in play.path]
    for here, nxt in zip(play.path, play.path[1:]):
        assert states[nxt].ident in states[here].successors
    if play.cycle_start is None:
        assert states[play.path[-1]].successors == []
        return
    assert states[play.path[play.cycle_start]].ident in states[play.path[-1]].successors
    goal = spec.slugsin.sys_liveness[play.goal]
    for s in play.path[play.cycle_start:]:
        assert not evaluate(goal, states[s].bits), ids
        assert states[s].rank.endswith(f",{play.goal})")


def test_hand_written_counterstrategy_gives_the_hand_derived_lasso():
    spec = from_slugsin_text(HAND_SPEC, "hand.slugsin", "hand", None)
    states = parse_counterstrategy(HAND, spec.variables)
    play = lasso(states, spec.slugsin)
    # By hand: state 0 meets goal 1 (x) so it cannot be on the cycle; the shortest stem is
    # 0 -> 1 and the shortest goal-free cycle through 1 is 1 -> 2 -> 3 -> 1.
    assert [states[s].ident for s in play.path] == ["0", "1", "2", "3"]
    assert play.cycle_start == 1 and play.goal == 1
    _check_real_play(play, states, spec)
    dead = frontier_deadlock(states, spec.slugsin, spec.variables)
    assert [states[s].ident for s in dead.path] == ["0", "1", "2", "4", "5", "6"]
    _check_real_play(dead, states, spec)
    assert trap_step(dead, states) == 4  # the answers at 4 (only 5) all end in a deadlock
    text = summary(states, spec.slugsin, spec.variables)
    assert "cycle>" in text and "back to step 1 (state 1), forever" in text
    assert "SYS_LIVENESS line 2" in text and "from step 2 on" in text and "no legal move" in text
    # The lasso anchored on the deadlock play is the same play here (its stem meets the cycle).
    anchored = lasso(states, spec.slugsin, dead.path)
    assert anchored == play
    assert len(text.splitlines()) <= 30


def test_long_plays_are_cut_to_the_line_cap():
    n = 60  # a chain 0 -> 1 -> ... -> 59 -> 59 (x=0 throughout)
    text = "".join(f"State {k} with rank (0,1) -> <a:{k % 2}, b:{int(k == 0)}, x:0>\n"
                   f"\tWith successors : {min(k + 1, n - 1)}\n" for k in range(n))
    spec = from_slugsin_text(HAND_SPEC, "hand.slugsin", "hand", None)  # only state 0 is initial
    states = parse_counterstrategy(text, spec.variables)
    play = lasso(states, spec.slugsin)
    assert len(play.path) == n and play.cycle_start == n - 1
    _check_real_play(play, states, spec)
    out = summary(states, spec.slugsin, spec.variables, max_lines=12)
    assert len(out.splitlines()) <= 12 and "steps ..." in out and "state 59" in out


def _synth(tmp_path, capsys, build):
    code = synth_main([str(TOGGLE), "--build-dir", str(tmp_path / build), "-o", str(tmp_path / "t.gka"),
                       "--quiet"], "gaitkeeper synth")
    return code, capsys.readouterr().out


@needs_slugs
def test_our_slugs_counterstrategy_lasso_is_a_real_play(tmp_path, capsys):
    code, out = _synth(tmp_path, capsys, "b1")
    assert code == 3 and "counterstrategy of 8 states" in out
    assert str(tmp_path / "b1" / "toggle_unrealizable.counterstrategy.txt") in out
    spec = from_slugsin_text(TOGGLE.read_text(), str(TOGGLE), "toggle", None)
    raw = (tmp_path / "b1" / "toggle_unrealizable.counterstrategy.raw").read_text()
    states = parse_counterstrategy(raw, spec.variables)
    play = lasso(states, spec.slugsin)
    _check_real_play(play, states, spec)
    # x = a & b is never true: the environment keeps b false while a toggles.
    assert {states[s].values["b"] for s in play.path[play.cycle_start:]} == {"false"}
    assert all(f"state {states[s].ident}: " in out for s in play.path)
    # Deterministic, and the up-to-date run prints the same summary.
    assert _synth(tmp_path, capsys, "b2")[1] == out.replace("/b1/", "/b2/")
    code, again = _synth(tmp_path, capsys, "b1")
    assert code == 3 and "up to date" in again and again.split("; ", 1)[1] == out.split("; ", 1)[1]
    assert len(out.splitlines()) <= 31
