"""Several belief declarations in one spec (issue 14 item 1, docs/belief.md "Two obstacles"), and
a rule written once as a define over a belief parameter.  Independent truth: the define applied
to each belief lowers to exactly the slugsin of the rule written out by hand per belief; a
belief parameter used as a plain value is a located error; the bundled two-obstacle spec
compiles with one belief variable per obstacle of the size of pickup.ltl's."""

from __future__ import annotations

from pathlib import Path

import pytest

from compiler.api import compile_spec
from compiler.diagnostics import SpecError

REPO = Path(__file__).resolve().parents[2]

WORLD = """
map room {
    cell_size = 2.7
    layout  = "....."
              ".##.."
              "....."
    regions = "aaabb"
              "a..bb"
              "aaabb"
    region west = "a"
    region east = "b"
    cell start = r2c0
    cell goal  = r0c4
    visibility_range = 2
}
env robot : cell in free
sys move : cell in free
belief o1 { robot: robot  robot_start: start  obstacle_start: r0c4  partition: west, east }
belief o2 { robot: robot  robot_start: start  obstacle_start: r2c3  partition: west, east }
assume initially robot = start
assume always robot' = move
guarantee always move = robot | adjacent(robot, move)
guarantee always eventually robot = goal
"""

BY_DEFINE = WORLD + """
define clear_of(B) = move != robot -> (!may_reach(B, move) & !may_reach(B, robot))
define away(B) = move != robot | !closest_within(B, 1)
guarantee always clear_of(o1)
guarantee always clear_of(o2)
assume always eventually away(o1) & away(o2)
"""

BY_HAND = WORLD + """
guarantee always move != robot -> (!may_reach(o1, move) & !may_reach(o1, robot))
guarantee always move != robot -> (!may_reach(o2, move) & !may_reach(o2, robot))
assume always eventually (move != robot | !closest_within(o1, 1)) & (move != robot | !closest_within(o2, 1))
"""


def _compile(tmp_path: Path, text: str, name: str):
    path = tmp_path / f"{name}.ltl"
    path.write_text(text)
    return compile_spec(str(path))


def test_define_over_beliefs_lowers_like_the_rule_written_per_belief(tmp_path):
    by_define = _compile(tmp_path, BY_DEFINE, "same")
    (tmp_path / "hand").mkdir()
    by_hand = _compile(tmp_path / "hand", BY_HAND, "same")
    beliefs = [v.name for v in by_define.structured.inputs if v.name in ("o1", "o2")]
    assert beliefs == ["o1", "o2"]
    assert by_define.slugsin_text == by_hand.slugsin_text
    # the two beliefs differ (different starts), so a mix-up of o1 and o2 would show
    swapped = BY_HAND.replace("o1, move", "o9, move").replace("o2, move", "o1, move").replace("o9, move", "o2, move")
    (tmp_path / "swap").mkdir()
    assert _compile(tmp_path / "swap", swapped.replace("o1, robot", "o9, robot").replace(
        "o2, robot", "o1, robot").replace("o9, robot", "o2, robot"), "same").slugsin_text != by_hand.slugsin_text


def test_belief_parameter_used_as_a_value_is_a_located_error(tmp_path):
    bad = WORLD + "define bad(B) = B = robot\nguarantee always bad(o1)\n"
    with pytest.raises(SpecError) as exc:
        _compile(tmp_path, bad, "bad")
    text = str(exc.value)
    line = WORLD.count("\n") + 1          # the define's line; column 17 is its body's `B`
    assert f"bad.ltl:{line}:17" in text and "'B' is a belief ('o1')" in text, text


def test_two_obstacle_spec_has_one_belief_per_obstacle():
    spec = compile_spec(str(REPO / "specs" / "pickup_two_obstacles.ltl"))
    one = compile_spec(str(REPO / "specs" / "pickup.ltl"))
    sizes = {v.name: v for v in spec.structured.inputs}
    ref = next(v for v in one.structured.inputs if v.name == "obstacle")
    assert set(sizes) >= {"robot", "obstacle", "forklift"}
    # each obstacle has its own belief variable over pickup.ltl's partition: the same 61 values
    # (every cell of L_o, every non-empty set of the 4 regions) -- not one joint product
    assert sizes["obstacle"].value_names == ref.value_names
    assert sizes["forklift"].value_names == ref.value_names
    assert len(ref.value_names) == 61          # docs/belief.md, "Figures"
