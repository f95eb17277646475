"""The structuredslugs reader: what it accepts, what it rejects (with located messages),
and the round trip through render_structuredslugs."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from compiler.diagnostics import SpecError
from compiler.structured import (
    SECTIONS,
    Clause,
    Scope,
    StructuredSpec,
    Variable,
    evaluate,
    parse_formula,
    parse_structuredslugs,
    render_structuredslugs,
)

SAMPLE = """\
# comment lines and blank lines are ignored
[INPUT]
door
x:0...9
 level: 3...107

[OUTPUT]
go

[SYS_TRANS]
x' <= x + 1
[ENV_TRANS]
door -> door'
[SYS_TRANS]
| ! go' door
"""


def test_sections_declarations_and_repeated_sections():
    spec = parse_structuredslugs(SAMPLE, "dir/sample.structuredslugs")
    assert spec.name == "sample"
    assert [(v.name, v.kind, v.lo, v.hi) for v in spec.inputs] == [
        ("door", "bool", 0, 1), ("x", "int", 0, 9), ("level", "int", 3, 107)]
    assert [v.name for v in spec.outputs] == ["go"]
    # A repeated section appends; clauses remember where they came from.
    assert [c.text for c in spec.sys_trans] == ["x' <= x + 1", "| ! go' door"]
    assert spec.sys_trans[1].origin == ("dir/sample.structuredslugs", 15, 1)
    assert spec.env_trans[0].origin == ("dir/sample.structuredslugs", 13, 1)
    assert spec.inputs[1].bits == ("x@0.0.9", "x@1", "x@2", "x@3")
    assert spec.inputs[2].bits[0] == "level@0.3.107" and len(spec.inputs[2].bits) == 7


def _tree(text, section="SYS_TRANS"):
    scope = Scope([Variable("a"), Variable("b"), Variable("x", "int", 0, 5)], [Variable("c")])
    return parse_formula(text, scope, section), scope


@pytest.mark.parametrize("text, values, expected", [
    # & binds tighter than |, | than ^, ^ than ->, -> than <-> (SLUGS's grammar.wi).
    ("a | b & c", {"a": True, "b": False, "c": False}, True),
    ("a & b | c", {"a": False, "b": True, "c": True}, True),
    ("a ^ b | c", {"a": True, "b": False, "c": True}, False),
    ("a -> b ^ c", {"a": True, "b": True, "c": True}, False),
    ("a <-> b -> c", {"a": False, "b": True, "c": False}, True),
    # Binary operators are left-associative: (a -> b) -> c.
    ("a -> b -> c", {"a": False, "b": False, "c": False}, False),
    # ! applies to a whole comparison, and + binds tighter than comparisons.
    ("! x + 1 = 3", {"x": 2}, False),
    ("! a & b", {"a": False, "b": True}, True),
    ("x' = x + 1", {"x": 5, "x'": 6}, True),
    ("next(x = 2) & X a", {"x'": 2, "a'": True}, True),
    ("x - 1 + 2 = 6", {"x": 5}, True),          # left-associative arithmetic
    ("x = -1 + 1", {"x": 0}, True),
    ("TRUE /\\ ~FALSE \\/ a", {"a": False}, True),
    ("x@0.0.5 & ! x@1 & x@2", {"x": 5}, True),  # SLUGS lets formulas use the bits of an int
    ("| ! a b", {"a": True, "b": False}, False),  # already prefix
])
def test_precedence_and_semantics(text, values, expected):
    tree, scope = _tree(text)
    assert evaluate(tree, values, scope) is expected


FLAWED = [
    # (name, text, line, column, message fragment)
    ("unknown variable", "[INPUT]\na\n[SYS_TRANS]\na & bb\n", 4, 5, "unknown variable 'bb'"),
    ("unknown section", "[INPUTS]\na\n", 1, 1, "unknown section header '[INPUTS]'"),
    ("before any section", "a\n[INPUT]\nb\n", 1, 1, "before any section header"),
    ("two dots", "[INPUT]\nx:0..3\n", 2, 3, "expected an integer range 'lo...hi'"),
    ("empty range", "[OUTPUT]\nx:5...3\n", 2, 3, "empty range 5...3"),
    ("declared twice", "[INPUT]\nx\n[OUTPUT]\nx:0...2\n", 4, 1, "already declared on line 2"),
    ("prime in a name", "[INPUT]\nx'\n", 2, 2, "must not contain"),
    ("reserved name", "[INPUT]\nX\n", 2, 1, "reserved word"),
    ("int where a formula is needed", "[INPUT]\nx:0...3\n[SYS_TRANS]\nx & TRUE\n", 4, 1,
     "operand of '&' is an integer expression"),
    ("bool in arithmetic", "[INPUT]\nb\n[SYS_TRANS]\nb + 1 = 2\n", 4, 1, "left operand of '+' is a formula"),
    ("output in ENV_INIT", "[INPUT]\na\n[OUTPUT]\nc\n[ENV_INIT]\na | c\n", 6, 5,
     "output variable 'c' cannot be used in [ENV_INIT]"),
    ("primed in SYS_INIT", "[INPUT]\na\n[SYS_INIT]\na'\n", 4, 1, "cannot be used in [SYS_INIT]"),
    ("primed output in ENV_TRANS", "[INPUT]\na\n[OUTPUT]\nc\n[ENV_TRANS]\na' -> c'\n", 6, 7,
     "primed output variable 'c'' cannot be used in [ENV_TRANS]"),
    ("unclosed parenthesis", "[INPUT]\na\n[SYS_TRANS]\n  (a & (a | a)\n", 4, 15, "expected ')' to close the '(' at column 3"),
    ("unmatched parenthesis", "[INPUT]\na\n[SYS_TRANS]\na & a)\n", 4, 6, "unmatched ')'"),
    ("dangling operator", "[INPUT]\na\n[SYS_TRANS]\na &\n", 4, 4, "formula ends too early"),
    ("chained comparison", "[INPUT]\nx:0...3\n[SYS_TRANS]\n0 < x < 3\n", 4, 7, "comparisons do not chain"),
    ("multiplication", "[INPUT]\nx:0...3\n[SYS_TRANS]\nx * 2 = 2\n", 4, 3, "'*' is not supported"),
    ("temporal operator", "[INPUT]\na\n[SYS_TRANS]\nG a\n", 4, 1, "temporal operator 'G'"),
    ("nested next", "[INPUT]\na\n[SYS_TRANS]\nnext(a')\n", 4, 6, "primed inside X/next"),
    ("integer line", "[INPUT]\nx:0...3\n[SYS_TRANS]\nx + 1\n", 4, 1, "integer expression, not a formula"),
    ("stray character", "[INPUT]\na\n[SYS_TRANS]\na $ a\n", 4, 3, "unexpected character '$'"),
    ("double prime", "[INPUT]\na\n[SYS_TRANS]\na''\n", 4, 3, "unexpected character"),
    ("bad prefix line", "[INPUT]\na\n[SYS_TRANS]\n| a\n", 4, 1, "not a valid prefix (slugsin) formula"),
    ("values of an unknown variable", "[OUTPUT]\nx:0...2\n## values y: 0=a\n", 3, 1, "'## values' names 'y'"),
]


@pytest.mark.parametrize("name, text, line, col, fragment", FLAWED, ids=[f[0] for f in FLAWED])
def test_flawed_inputs_have_located_messages(name, text, line, col, fragment):
    with pytest.raises(SpecError) as info:
        parse_structuredslugs(text, "bad.structuredslugs")
    diag = info.value.diagnostics[0]
    assert (diag.path, diag.line, diag.column) == ("bad.structuredslugs", line, col), diag.headline()
    assert fragment in diag.message
    rendered = info.value.render()
    assert rendered.splitlines()[0].startswith(f"bad.structuredslugs:{line}:{col}: error: ")
    assert "^" in rendered  # the line and a caret follow


def test_every_error_is_reported_not_only_the_first():
    text = "[INPUT]\na\n[SYS_TRANS]\na & zz\n! \na | (a\n[BOGUS]\n"
    with pytest.raises(SpecError) as info:
        parse_structuredslugs(text, "bad.structuredslugs")
    assert [d.line for d in info.value.diagnostics] == [4, 5, 6, 7]


@settings(max_examples=300, deadline=None)
@given(st.text(alphabet=st.sampled_from(list("[]abx:.0123'!&|^-<>=+() \n#@~/\\")), max_size=60))
def test_any_input_gives_a_spec_or_located_errors(text):
    """Never a traceback: either a spec, or SpecError with in-range locations."""
    source = "[INPUT]\na\nb\nx:0...3\n[OUTPUT]\nc\n[SYS_TRANS]\n" + text
    try:
        parse_structuredslugs(source, "fuzz.structuredslugs")
    except SpecError as err:
        lines = source.splitlines()
        for d in err.diagnostics:
            assert 1 <= d.line <= len(lines)
            assert 1 <= d.column <= len(lines[d.line - 1]) + 1


def test_render_round_trip():
    spec = StructuredSpec(
        name="trip",
        inputs=[Variable("a"), Variable("cell", "int", 0, 4, {0: "r0c0", 4: "goal"})],
        outputs=[Variable("m", "int", -2, 3)],
    )
    spec.env_init.append(Clause("cell = 0"))
    spec.sys_trans.append(Clause("m' <= m + 1 & (a -> m' = m)"))
    spec.sys_liveness.append(Clause("m = 3"))
    text = render_structuredslugs(spec, portable=False)
    again = parse_structuredslugs(text, "trip.structuredslugs")
    assert again.inputs == spec.inputs and again.outputs == spec.outputs
    for sec in SECTIONS:
        assert [c.text for c in again.section(sec)] == [c.text for c in spec.section(sec)]
    assert render_structuredslugs(again, portable=False) == text  # deterministic, a fixed point
    # The portable form moves m:-2...3 to m:0...5 and rewrites what uses it.
    portable = parse_structuredslugs(render_structuredslugs(spec, portable=True), "trip.structuredslugs")
    assert (portable.outputs[0].lo, portable.outputs[0].hi) == (0, 5)
    assert portable.inputs == spec.inputs and [c.text for c in portable.env_init] == ["cell = 0"]
    assert [c.text for c in portable.sys_trans] == ["(m' <= m + 1) & (a -> (m' = m))"]
    assert [c.text for c in portable.sys_liveness] == ["m = 5"]


def test_render_rejects_multi_line_clauses():
    spec = StructuredSpec(inputs=[Variable("a")])
    spec.sys_trans.append(Clause("a\n& a"))
    with pytest.raises(ValueError):
        render_structuredslugs(spec)


def test_slugs_compatibility_flags_only_our_extensions():
    from compiler.structured import slugs_compatibility

    portable = parse_structuredslugs(
        "[INPUT]\na\nx:0...5\n[SYS_TRANS]\nx' = x + 1 | a\n| ! a' a\n", "ok.structuredslugs")
    assert slugs_compatibility(portable) == []
    ours = parse_structuredslugs(
        "[INPUT]\na\nx:-1...5\n[SYS_TRANS]\nx' - x = 1\nx = -1\na ^ a'\na # note\n^ a a'\n", "ext.structuredslugs")
    warnings = slugs_compatibility(ours)
    assert all(w.severity == "warning" for w in warnings)
    assert sorted((w.line, w.message.split()[0]) for w in warnings) == [
        (1, "variable"), (5, "SLUGS's"), (6, "SLUGS's"), (7, "SLUGS's"), (8, "SLUGS")]
