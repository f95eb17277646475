"""Property tests: the lowering to slugsin preserves the integer semantics of structuredslugs.

Random well-typed formulas over small integer domains are generated here as trees, written
as structuredslugs text (operator aliases, minimal or full parentheses), evaluated
directly on the trees (the test's own evaluator: exact integers), and compared, for every
assignment of the variables they mention, with the lowered slugsin evaluated by the
independent C2 reader (synthesis.slugsin_reader.evaluate) on the encoded bits.
"""

from __future__ import annotations

import itertools

from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st

from compiler.lowering import lower
from synthesis.slugsin_reader import evaluate as eval_slugsin
from synthesis.slugsin_reader import parse_slugsin
from compiler.structured import Clause, Scope, StructuredSpec, Variable, evaluate, parse_formula
from compiler.symbols import encode

# Inputs and outputs; the domains cover a non-power-of-two range, a negative lower bound,
# a one-value range (no bits at all) and an odd offset.
INPUTS = [Variable("a"), Variable("x", "int", 0, 2), Variable("y", "int", -2, 1)]
OUTPUTS = [Variable("b"), Variable("z", "int", 3, 3), Variable("w", "int", 1, 5)]
VARS = {v.name: v for v in INPUTS + OUTPUTS}
INTS = [(v.name, p) for v in INPUTS + OUTPUTS if v.kind == "int" for p in (False, True)]
BOOLS = [(v.name, p) for v in INPUTS + OUTPUTS if v.kind == "bool" for p in (False, True)]

# Binding strength (higher binds tighter), from SLUGS's documented grammar.
PREC = {"<->": 1, "->": 2, "^": 3, "|": 4, "&": 5, "!": 6, "cmp": 7, "+": 8, "-": 8, "neg": 9, "atom": 10}
ALIASES = {"&": ["&", "&&", "/\\"], "|": ["|", "||", "\\/"], "!": ["!", "~"], "->": ["->", "-->"],
           "<->": ["<->", "<-->"], "^": ["^"]}


def int_exprs(atoms):
    leaves = st.one_of(st.sampled_from(atoms).map(lambda a: ("var",) + a),
                       st.integers(-3, 9).map(lambda k: ("num", k)))
    return st.recursive(
        leaves,
        lambda sub: st.one_of(
            st.tuples(st.sampled_from(["+", "-"]), sub, sub),
            st.tuples(st.just("neg"), sub),
        ),
        max_leaves=4,
    )


@st.composite
def formulas(draw):
    ints = draw(st.lists(st.sampled_from(INTS), min_size=1, max_size=2, unique=True))
    bools = draw(st.lists(st.sampled_from(BOOLS), min_size=0, max_size=1, unique=True))
    iexp = int_exprs(ints)
    leaves = [st.tuples(st.sampled_from(["=", "!=", "<", "<=", ">", ">="]), iexp, iexp).map(lambda t: ("cmp",) + t),
              st.booleans().map(lambda v: ("const", v))]
    if bools:
        leaves.append(st.sampled_from(bools).map(lambda a: ("var",) + a))
    tree = draw(st.recursive(
        st.one_of(leaves),
        lambda sub: st.one_of(
            st.tuples(st.just("!"), sub),
            st.tuples(st.sampled_from(["&", "|", "^", "->", "<->"]), sub, sub),
        ),
        max_leaves=4,
    ))
    return tree


def value(tree, env):
    """The test's own evaluator: exact integers, Booleans."""
    tag = tree[0]
    if tag == "var":
        return env[(tree[1], tree[2])]
    if tag == "num":
        return tree[1]
    if tag == "const":
        return tree[1]
    if tag == "neg":
        return -value(tree[1], env)
    if tag == "!":
        return not value(tree[1], env)
    if tag == "cmp":
        a, b = value(tree[2], env), value(tree[3], env)
        return {"=": a == b, "!=": a != b, "<": a < b, "<=": a <= b, ">": a > b, ">=": a >= b}[tree[1]]
    a, b = value(tree[1], env), value(tree[2], env)
    return {"+": lambda: a + b, "-": lambda: a - b, "&": lambda: a and b, "|": lambda: a or b,
            "^": lambda: a != b, "->": lambda: (not a) or b, "<->": lambda: a == b}[tag]()


def render(tree, minimal: bool, alias: int) -> tuple[str, int]:
    """Text of ``tree`` and its precedence level. With ``minimal``, parentheses only where
    the documented precedence and left-associativity require them."""
    tag = tree[0]
    if tag == "var":
        return tree[1] + ("'" if tree[2] else ""), PREC["atom"]
    if tag == "num":
        return (str(tree[1]), PREC["atom"]) if tree[1] >= 0 else (f"-{-tree[1]}", PREC["neg"])
    if tag == "const":
        return ("TRUE" if tree[1] else "FALSE"), PREC["atom"]

    def wrap(sub, need):
        text, prec = render(sub, minimal, alias)
        return text if (minimal and prec >= need) else f"({text})"

    if tag == "neg":
        return "- " + wrap(tree[1], PREC["atom"]), PREC["neg"]
    if tag == "!":
        sym = ALIASES["!"][alias % 2]
        return f"{sym} {wrap(tree[1], PREC['!'])}", PREC["!"]
    if tag == "cmp":
        return f"{wrap(tree[2], PREC['+'])} {tree[1]} {wrap(tree[3], PREC['+'])}", PREC["cmp"]
    p = PREC[tag]
    sym = ALIASES.get(tag, [tag])
    sym = sym[alias % len(sym)]
    # Left-associative: the right operand needs a strictly tighter level.
    return f"{wrap(tree[1], p)} {sym} {wrap(tree[2], p + 1)}", p


def occurrences(tree, acc):
    if tree[0] == "var":
        acc.add((tree[1], tree[2]))
    for child in tree[1:]:
        if isinstance(child, tuple):
            occurrences(child, acc)
    return acc


def domain(name):
    v = VARS[name]
    return [False, True] if v.kind == "bool" else list(range(v.lo, v.hi + 1))


def spec_with(text):
    spec = StructuredSpec(name="prop", inputs=list(INPUTS), outputs=list(OUTPUTS))
    spec.sys_trans.append(Clause(text, None))
    return spec


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(formulas(), st.booleans(), st.integers(0, 2))
def test_lowering_matches_integer_semantics(tree, minimal, alias):
    text, _ = render(tree, minimal, alias)
    slugsin, symbols = lower(spec_with(text))
    lowered = parse_slugsin(slugsin, "prop.slugsin").sys_trans[0]
    scope = Scope(INPUTS, OUTPUTS)
    parsed = parse_formula(text, scope, "SYS_TRANS")
    occ = sorted(occurrences(tree, set()))
    all_bits = {b + p: False for v in symbols["variables"] for b in v["bits"] for p in ("", "'")}
    for combo in itertools.product(*(domain(n) for n, _ in occ)):
        env = dict(zip(occ, combo))
        expected = bool(value(tree, env))
        bits = dict(all_bits)
        values = {}
        for (name, primed), val in env.items():
            bits.update(encode(symbols, {name: val}, primed=primed))
            values[name + ("'" if primed else "")] = val
        assert bool(evaluate(parsed, values, scope)) == expected, (text, env)
        assert eval_slugsin(lowered, bits) == expected, (text, env, slugsin)


@settings(max_examples=60, deadline=None)
@given(st.integers(-5, 5), st.integers(0, 12))
def test_range_limits_admit_exactly_the_range(lo, span):
    """SLUGS's convention: a bound in the owner's INIT (unprimed) and TRANS (primed) iff
    the range is not a power of two; it admits exactly the bit patterns of lo..hi."""
    v = Variable("v", "int", lo, lo + span)
    spec = StructuredSpec(name="lim", inputs=[], outputs=[v])
    parsed = parse_slugsin(lower(spec)[0], "lim.slugsin")
    n = len(v.bits)
    power_of_two = span + 1 == 1 << n
    assert len(parsed.sys_init) == len(parsed.sys_trans) == (0 if power_of_two else 1)
    assert not parsed.env_init and not parsed.env_trans
    if power_of_two:
        return
    for pattern in range(1 << n):
        cur = {b: bool(pattern >> i & 1) for i, b in enumerate(v.bits)}
        nxt = {b + "'": val for b, val in cur.items()}
        assert eval_slugsin(parsed.sys_init[0], cur) == (pattern <= span)
        assert eval_slugsin(parsed.sys_trans[0], nxt) == (pattern <= span)


def test_lowering_is_deterministic():
    text = "x' = x + 1 | w' + y >= 3 & (b <-> a')"
    first = lower(spec_with(text))
    second = lower(spec_with(text))
    assert first == second


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(st.sampled_from([("x", False), ("w", True), ("y", False)]), min_size=1, max_size=9),
       st.lists(st.sampled_from([("x", False), ("w", True)]), max_size=3),
       st.integers(-4, 40), st.sampled_from(["=", "!=", "<", "<=", ">", ">="]))
def test_long_sums_stay_exact(left, right, k, op):
    """Sums of many terms (partial sums are cut to the width their bound needs) against
    other sums and constants, checked for every assignment."""
    lhs = " + ".join(n + ("'" if p else "") for n, p in left)
    rhs = " + ".join([n + ("'" if p else "") for n, p in right] + [str(k) if k >= 0 else f"-{-k}"])
    text = f"{lhs} {op} {rhs}"
    slugsin, symbols = lower(spec_with(text))
    lowered = parse_slugsin(slugsin, "sum.slugsin").sys_trans[0]
    occ = sorted(set(left) | set(right))
    all_bits = {b + p: False for v in symbols["variables"] for b in v["bits"] for p in ("", "'")}
    for combo in itertools.product(*(domain(n) for n, _ in occ)):
        env = dict(zip(occ, combo))
        a = sum(env[t] for t in left)
        b = sum(env[t] for t in right) + k
        expected = {"=": a == b, "!=": a != b, "<": a < b, "<=": a <= b, ">": a > b, ">=": a >= b}[op]
        bits = dict(all_bits)
        for (name, primed), val in env.items():
            bits.update(encode(symbols, {name: val}, primed=primed))
        assert eval_slugsin(lowered, bits) == expected, (text, env)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(st.tuples(st.sampled_from(["SYS_TRANS", "SYS_LIVENESS", "ENV_LIVENESS"]), formulas(),
                          st.booleans(), st.integers(0, 2)), max_size=5))
def test_render_then_parse_lowers_identically(clauses):
    """render_structuredslugs writes text that reads back to the same spec: lowering the
    re-read spec gives byte-identical slugsin and the same symbol table."""
    from compiler.structured import parse_structuredslugs, render_structuredslugs

    spec = StructuredSpec(name="trip", inputs=list(INPUTS),
                          outputs=[OUTPUTS[0], OUTPUTS[1], Variable("w", "int", 1, 5, {1: "low", 5: "high"})])
    for section, tree, minimal, alias in clauses:
        spec.section(section).append(Clause(render(tree, minimal, alias)[0]))
    again = parse_structuredslugs(render_structuredslugs(spec, portable=False), "trip.structuredslugs")
    assert lower(again) == lower(spec)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(formulas(), st.booleans(), st.integers(0, 2))
def test_portable_rendering_keeps_the_meaning(tree, minimal, alias):
    """The default (portable) rendering shifts negative ranges to start at 0 and rewrites
    clauses into SLUGS's fragment; read back, each clause holds exactly when the original
    does, on the shifted values, and nothing non-portable is left."""
    from compiler.structured import parse_structuredslugs, render_structuredslugs, slugs_compatibility

    text = render(tree, minimal, alias)[0]
    spec = spec_with(text)
    again = parse_structuredslugs(render_structuredslugs(spec, portable=True), "portable.structuredslugs")
    assert slugs_compatibility(again) == []
    assert [v.lo for v in again.inputs + again.outputs if v.kind == "int"] == [0, 0, 3, 1]
    shift = {v.name: v.lo for v in INPUTS + OUTPUTS if v.kind == "int" and v.lo < 0}
    new_tree = parse_formula(again.sys_trans[0].text, Scope(again.inputs, again.outputs), "SYS_TRANS")
    occ = sorted(occurrences(tree, set()))
    for combo in itertools.product(*(domain(n) for n, _ in occ)):
        env = dict(zip(occ, combo))
        moved = {n + ("'" if p else ""): v - shift.get(n, 0) for (n, p), v in env.items()}
        assert bool(evaluate(new_tree, moved)) == bool(value(tree, env)), (text, again.sys_trans[0].text, env)


# -- differential: our lowering vs SLUGS's own structuredslugs compiler -----------------

SLUGS_INPUTS = [Variable("a"), Variable("x", "int", 0, 2), Variable("y", "int", 1, 4)]
SLUGS_OUTPUTS = [Variable("b"), Variable("z", "int", 3, 3), Variable("w", "int", 1, 5)]
SLUGS_INTS = [(v.name, p) for v in SLUGS_INPUTS + SLUGS_OUTPUTS if v.kind == "int" for p in (False, True)]
SLUGS_BOOLS = [(v.name, p) for v in SLUGS_INPUTS + SLUGS_OUTPUTS if v.kind == "bool" for p in (False, True)]


@st.composite
def slugs_formulas(draw):
    """Formulas in the fragment SLUGS's compiler translates: + only, numerals >= 0, no
    infix ^ (its grammar has it, its translator does not)."""
    atoms = st.sampled_from(SLUGS_INTS).map(lambda a: ("var",) + a)
    iexp = st.recursive(st.one_of(atoms, st.integers(0, 12).map(lambda k: ("num", k))),
                        lambda sub: st.tuples(st.just("+"), sub, sub), max_leaves=3)
    leaf = st.one_of(
        st.tuples(st.sampled_from(["=", "!=", "<", "<=", ">", ">="]), iexp, iexp).map(lambda t: ("cmp",) + t),
        st.sampled_from(SLUGS_BOOLS).map(lambda a: ("var",) + a),
        st.booleans().map(lambda v: ("const", v)),
    )
    return draw(st.recursive(leaf, lambda sub: st.one_of(
        st.tuples(st.just("!"), sub),
        st.tuples(st.sampled_from(["&", "|", "->", "<->"]), sub, sub)), max_leaves=5))


def _bench():
    import importlib.util
    from pathlib import Path

    path = Path(__file__).resolve().parents[2] / "bench" / "bench_compiler.py"
    spec = importlib.util.spec_from_file_location("bench_compiler_for_properties", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@settings(max_examples=4, deadline=None, suppress_health_check=[HealthCheck.too_slow],
          phases=[Phase.explicit, Phase.reuse, Phase.generate])  # no shrinking: each try runs SLUGS
@given(st.lists(st.tuples(slugs_formulas(), st.booleans(), st.integers(0, 2)), min_size=20, max_size=30))
def test_lowering_equals_slugs_compiler_on_random_specs(tmp_path_factory, items):
    """Random specs (many formulas per file, one SLUGS run each) lowered by us and by SLUGS's
    own compiler are BDD-equivalent formula by formula. Skipped without that compiler."""
    import pytest

    pytest.importorskip("dd")
    bench = _bench()
    command = bench.slugs_compiler()
    if command is None:
        pytest.skip("no SLUGS structuredslugs compiler ($SLUGS_COMPILER or ../refslugs)")
    from compiler.structured import render_structuredslugs

    spec = StructuredSpec(name="random", inputs=list(SLUGS_INPUTS), outputs=list(SLUGS_OUTPUTS))
    for i, (tree, minimal, alias) in enumerate(items):
        spec.section("SYS_LIVENESS" if i % 7 == 6 else "SYS_TRANS").append(Clause(render(tree, minimal, alias)[0]))
    path = tmp_path_factory.mktemp("differential") / "random.structuredslugs"
    path.write_text(render_structuredslugs(spec), encoding="utf-8")
    ref = bench.run_slugs_compiler(command, path, timeout=120)
    assert ref is not None, path.read_text()
    compared, bad, notes = bench.bdd_mismatches(ref[0], lower(spec)[0])
    assert compared >= len(items) and bad == 0, (notes[:5], path.read_text())


@settings(max_examples=3, deadline=None, suppress_health_check=[HealthCheck.too_slow],
          phases=[Phase.explicit, Phase.reuse, Phase.generate])  # no shrinking: each try runs SLUGS
@given(st.lists(st.tuples(formulas(), st.booleans(), st.integers(0, 2)), min_size=20, max_size=30))
def test_portable_rendering_is_read_by_slugs_compiler(tmp_path_factory, items):
    """With our extensions (negative bounds, -, ^): SLUGS's compiler reads the portable
    rendering and means what our lowering of it means. Skipped without that compiler."""
    import pytest

    pytest.importorskip("dd")
    bench = _bench()
    command = bench.slugs_compiler()
    if command is None:
        pytest.skip("no SLUGS structuredslugs compiler ($SLUGS_COMPILER or ../refslugs)")
    from compiler.structured import parse_structuredslugs, render_structuredslugs

    spec = StructuredSpec(name="ext", inputs=list(INPUTS), outputs=list(OUTPUTS))
    for tree, minimal, alias in items:
        spec.sys_trans.append(Clause(render(tree, minimal, alias)[0]))
    path = tmp_path_factory.mktemp("portable") / "ext.structuredslugs"
    path.write_text(render_structuredslugs(spec, portable=True), encoding="utf-8")
    ref = bench.run_slugs_compiler(command, path, timeout=120)
    assert ref is not None, path.read_text()
    ours = lower(parse_structuredslugs(path.read_text(), str(path)))[0]
    compared, bad, notes = bench.bdd_mismatches(ref[0], ours)
    assert compared >= len(items) and bad == 0, (notes[:5], path.read_text())
