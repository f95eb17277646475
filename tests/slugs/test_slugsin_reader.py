"""Tests of synthesis/slugsin_reader.py (contract C2) against hand-derived truth."""

from __future__ import annotations

import itertools
import pickle
import random

import pytest

from compiler.diagnostics import SpecError
from synthesis.slugsin_reader import (
    FALSE,
    TRUE,
    conj,
    disj,
    evaluate,
    format_formula,
    format_slugsin,
    neg,
    parse_slugsin,
    read_slugsin,
    var,
    variables_of,
    xor,
)

HEADER = "[INPUT]\na\nb\n[OUTPUT]\nc\n"


def one(section: str, line: str):
    """The single formula of ``section`` in a spec over inputs a, b and output c."""
    spec = parse_slugsin(f"{HEADER}[{section}]\n{line}\n")
    return spec.section(section)[0]


def errors(text: str, path: str = "t.slugsin") -> list[tuple[int, int, str]]:
    with pytest.raises(SpecError) as info:
        parse_slugsin(text, path)
    for d in info.value.diagnostics:
        assert d.path == path
    return [(d.line, d.column, d.message) for d in info.value.diagnostics]


def assignments(names):
    for bits in itertools.product([False, True], repeat=len(names)):
        yield dict(zip(names, bits))


def test_sections_repeated_comments_and_blank_lines():
    text = """# a comment
[INPUT]
a

   # indented comment
[OUTPUT]
c
[INPUT]
b
[SYS_TRANS]
c'
[ENV_LIVENESS]
a
[SYS_TRANS]
! c
[SYS_LIVENESS]
[ENV_LIVENESS]
b'
"""
    spec = parse_slugsin(text)
    assert spec.inputs == ("a", "b")
    assert spec.outputs == ("c",)
    assert spec.variables == ("a", "b", "c")
    assert spec.sys_trans == (var("c'"), neg(var("c")))
    assert spec.env_liveness == (var("a"), var("b'"))
    assert spec.sys_liveness == ()  # empty: the single goal TRUE, by convention
    assert spec.env_init == spec.sys_init == spec.env_trans == ()


@pytest.mark.parametrize(
    "line, truth",
    [
        ("1", lambda a, b, c: True),
        ("0", lambda a, b, c: False),
        ("! a", lambda a, b, c: not a),
        ("| a & b c", lambda a, b, c: a or (b and c)),
        ("& | a b c", lambda a, b, c: (a or b) and c),
        ("^ a ^ b c", lambda a, b, c: a ^ b ^ c),
        ("! ^ a c", lambda a, b, c: a == c),
        # memo buffer: ?0 = a&b, ?1 = ?0 | c, value ^ ?1 ?0 = c & !(a&b)
        ("$ 3 & a b | ? 0 c ^ ? 1 ? 0", lambda a, b, c: c and not (a and b)),
        # nested buffers: the inner '? 0' is the inner buffer's entry (c), the outer's is a
        ("$ 2 a & ? 0 $ 2 c ! ? 0", lambda a, b, c: a and not c),
        ("$ 1 b", lambda a, b, c: b),
    ],
)
def test_evaluate_matches_hand_truth_table(line, truth):
    f = one("SYS_INIT", line)
    for asg in assignments(["a", "b", "c"]):
        assert evaluate(f, asg) == truth(asg["a"], asg["b"], asg["c"]), asg


def test_primed_bits_are_separate_keys():
    f = one("SYS_TRANS", "& a' ! c")
    assert variables_of(f) == {"a'", "c"}
    assert evaluate(f, {"a'": True, "c": False, "a": False}) is True
    assert evaluate(f, {"a'": False, "c": False, "a": True}) is False
    with pytest.raises(KeyError):
        evaluate(f, {"a": True, "c": False})


def test_formulas_are_hash_consed_and_immutable():
    f = one("SYS_TRANS", "& a | b' c")
    g = conj(var("a"), disj(var("b'"), var("c")))
    assert f is g and f == g and hash(f) == hash(g)
    assert {f: 1}[g] == 1
    assert neg(f) != f
    with pytest.raises(AttributeError):
        f.op = "or"
    assert pickle.loads(pickle.dumps(f)) is f


def test_memo_buffer_dag_is_cheap():
    # 60 doublings: the tree would have 2**60 leaves; the DAG has about 60 nodes.
    parts = " ".join(f"^ ? {i} ? {i}" if i % 2 else f"& ? {i} ? {i}" for i in range(60))
    f = one("SYS_INIT", f"$ 61 a {parts}")
    # ?1 = a & a = a, ?2 = a ^ a = 0, then 0 forever
    assert evaluate(f, {"a": True}) is False
    assert variables_of(f) == {"a"}


def test_deep_formula_does_not_overflow_the_stack():
    depth = 20000
    f = one("SYS_INIT", "& a " * depth + "b")
    assert evaluate(f, {"a": True, "b": True}) is True
    assert evaluate(f, {"a": True, "b": False}) is False
    assert format_formula(f).count("&") == depth


def test_section_variable_rules():
    allowed = {
        "ENV_INIT": {"a"},
        "SYS_INIT": {"a", "c"},
        "ENV_TRANS": {"a", "c", "a'"},
        "SYS_TRANS": {"a", "c", "a'", "c'"},
        "ENV_LIVENESS": {"a", "c", "a'", "c'"},
        "SYS_LIVENESS": {"a", "c", "a'", "c'"},
    }
    for section, ok in allowed.items():
        for name in ("a", "c", "a'", "c'"):
            text = f"{HEADER}[{section}]\n! {name}\n"
            if name in ok:
                assert parse_slugsin(text).section(section) == (neg(var(name)),)
            else:
                [(line, col, msg)] = errors(text)
                assert (line, col) == (7, 3)
                assert "not allowed" in msg and name in msg and section in msg


@pytest.mark.parametrize(
    "body, line, col, words",
    [
        ("[SYS_TRANS]\n& a d\n", 7, 5, "unknown variable 'd'"),
        ("[SYS_TRANS]\n& a\n", 7, 4, "premature end"),
        ("[SYS_TRANS]\na b\n", 7, 3, "stray token 'b'"),
        ("[SYS_TRANS]\n  | a b c'\n", 7, 9, "stray token 'c''"),
        ("[SYS_TRANS]\n? 0\n", 7, 1, "outside any memo buffer"),
        ("[SYS_TRANS]\n$ 2 a ? 1\n", 7, 9, "not been stored"),
        ("[SYS_TRANS]\n$ x a\n", 7, 3, "number of memo-buffer entries"),
        ("[SYS_TRANS]\n$ 0\n", 7, 3, "at least one entry"),
        ("[SYS_TRANS]\n$ 2 a ? -1\n", 7, 9, "entry number"),
        ("[SYS_TRANS]\n$ 3 a b\n", 7, 8, "premature end"),
        ("[SYS_TRANS]\na''\n", 7, 1, "unknown variable"),
        ("[FOO]\nx\n", 6, 1, "unknown section '[FOO]'"),
        ("[INPUT]\na\n", 7, 1, "declared twice"),
        ("[OUTPUT]\nd e\n", 7, 3, "stray token 'e'"),
        ("[OUTPUT]\nd'\n", 7, 1, "not a valid variable name"),
        ("[OUTPUT]\n1\n", 7, 1, "not a valid variable name"),
    ],
)
def test_located_errors(body, line, col, words):
    [(l, c, msg)] = errors(HEADER + body)
    assert (l, c) == (line, col)
    assert words in msg


def test_line_outside_any_section_and_use_before_declaration():
    assert errors("a\n[INPUT]\na\n")[0][:2] == (1, 1)
    # As in SLUGS, a formula may only use bits declared on earlier lines.
    [(l, c, msg)] = errors("[SYS_INIT]\nz\n[OUTPUT]\nz\n")
    assert (l, c) == (2, 1) and "unknown variable 'z'" in msg


def test_all_errors_reported_and_rendered_with_caret():
    text = HEADER + "[SYS_TRANS]\n& a d\n[ENV_INIT]\nc\n"
    with pytest.raises(SpecError) as info:
        parse_slugsin(text, "x.slugsin")
    err = info.value
    assert [d.line for d in err.diagnostics] == [7, 9]
    rendered = err.render().splitlines()
    assert rendered[0].startswith("x.slugsin:7:5: error: unknown variable 'd'")
    assert rendered[1] == "    & a d" and rendered[2] == "        ^"


def _random_formula(rng: random.Random, names, depth: int):
    if depth == 0 or rng.random() < 0.2:
        pick = rng.randrange(len(names) + 2)
        return TRUE if pick == len(names) else FALSE if pick > len(names) else var(names[pick])
    op = rng.choice([neg, conj, disj, xor])
    if op is neg:
        return neg(_random_formula(rng, names, depth - 1))
    return op(_random_formula(rng, names, depth - 1), _random_formula(rng, names, depth - 1))


def _python_value(f, asg):
    """An independent recursive evaluator used only to cross-check evaluate()."""
    if f.op == "const":
        return f.value
    if f.op == "var":
        return asg[f.name]
    vals = [_python_value(a, asg) for a in f.args]
    return {"not": lambda: not vals[0], "and": lambda: vals[0] and vals[1],
            "or": lambda: vals[0] or vals[1], "xor": lambda: vals[0] != vals[1]}[f.op]()


def test_round_trip_of_random_specs():
    rng = random.Random(7)
    names = ["a", "b", "c", "a'", "b'", "c'"]
    for _ in range(200):
        trans = tuple(_random_formula(rng, names, 5) for _ in range(rng.randrange(4)))
        goals = tuple(_random_formula(rng, names, 3) for _ in range(rng.randrange(3)))
        text = HEADER + "[SYS_TRANS]\n" + "\n".join(map(format_formula, trans)) + \
            "\n[SYS_LIVENESS]\n" + "\n".join(map(format_formula, goals)) + "\n"
        spec = parse_slugsin(text)
        assert spec.sys_trans == trans and spec.sys_liveness == goals
        again = parse_slugsin(format_slugsin(spec))
        assert again.sys_trans == trans and again.inputs == spec.inputs
        for f in trans:
            for asg in assignments(names):
                assert evaluate(f, asg) == _python_value(f, asg)


def test_corpus_slugsin_files_parse(shared):
    files = sorted((shared / "corpus").glob("**/*.slugsin")) + \
        sorted((shared / "corpus" / "slugs-examples").glob("*.txt"))
    assert files
    for path in files:
        spec = read_slugsin(path)
        assert spec.inputs or spec.outputs, path
        declared = set(spec.variables) | {v + "'" for v in spec.variables}
        for section in ("env_init", "sys_init", "env_trans", "sys_trans", "env_liveness", "sys_liveness"):
            for f in getattr(spec, section):
                assert variables_of(f) <= declared
