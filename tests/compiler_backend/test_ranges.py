"""compiler/ranges.py: comparisons with a constant outside a variable's range in
.structuredslugs get a located warning saying what they reduce to (values worked out by hand
from the declared ranges)."""

from __future__ import annotations

from compiler.api import compile_spec
from compiler.ranges import out_of_range_constants
from compiler.structured import parse_structuredslugs

SPEC = """[INPUT]
x:0...5

[OUTPUT]
y
z:2...3

[ENV_TRANS]
x' = 9 | x' = 5

[SYS_TRANS]
y' <-> (7 = x')
z' != 1
z < 4 -> y

[SYS_LIVENESS]
x >= 6 | z <= 3
"""


def test_each_out_of_range_constant_is_located_and_explained():
    spec = parse_structuredslugs(SPEC, "s.structuredslugs")
    got = [d.headline() for d in out_of_range_constants(spec)]
    assert got == [
        "s.structuredslugs:9:6: warning: 9 is outside the range 0...5 of x', so `x' = 9` is always false "
        "(SLUGS compiles it so without a word)",
        "s.structuredslugs:12:9: warning: 7 is outside the range 0...5 of x', so `x' = 7` is always false "
        "(SLUGS compiles it so without a word)",
        "s.structuredslugs:13:7: warning: 1 is outside the range 2...3 of z', so `z' != 1` is always true "
        "(SLUGS compiles it so without a word)",
        "s.structuredslugs:14:5: warning: 4 is outside the range 2...3 of z, so `z < 4` is always true "
        "(SLUGS compiles it so without a word)",
        "s.structuredslugs:17:6: warning: 6 is outside the range 0...5 of x, so `x >= 6` is always false "
        "(SLUGS compiles it so without a word)",
    ]


def test_compile_spec_reports_them_and_in_range_constants_are_quiet(tmp_path):
    path = tmp_path / "r.structuredslugs"
    path.write_text(SPEC, encoding="utf-8")
    assert len(compile_spec(str(path)).warnings) == 5
    quiet = tmp_path / "q.structuredslugs"
    quiet.write_text("[INPUT]\nx:0...5\n\n[SYS_LIVENESS]\nx = 5 | x >= 0\n", encoding="utf-8")
    assert compile_spec(str(quiet)).warnings == []
