"""Hypothesis tests of the .ltl frontend.

1. Random well-typed formulas over small domains: the source semantics (an evaluator built
   here alongside each generated formula, independent of the compiler) agrees with the lowered
   .slugsin, evaluated with synthesis/slugsin_reader.py, on every assignment of current and
   next values.
2. Fuzzing: random text and random mutations of a good spec never produce anything but a
   SpecError (no traceback, whatever the input).
"""

from __future__ import annotations

import itertools
from pathlib import Path

from hypothesis import HealthCheck, assume, given, settings, strategies as st

from compiler.api import compile_spec
from compiler.diagnostics import SpecError
from synthesis.slugsin_reader import evaluate, parse_slugsin
from compiler.symbols import encode

REPO = Path(__file__).resolve().parents[2]
HEADER = """env x : -1..1
sys y : 0..2
sys b : bool
sys e : {p, q, r}
"""
ENUM = ("p", "q", "r")

# ---- generators of (text, evaluator) pairs; env maps "x", "x'", ... to source values
def _var(name):
    return st.sampled_from([(name, lambda v, n=name: v[n]), (name + "'", lambda v, n=name + "'": v[n])])


ints = st.recursive(
    st.one_of(st.integers(-2, 3).map(lambda k: (str(k) if k >= 0 else f"({k})", lambda v, k=k: k)),
              _var("x"), _var("y")),
    lambda sub: st.one_of(
        st.tuples(sub, sub).map(lambda ab: (f"({ab[0][0]} + {ab[1][0]})", lambda v, a=ab[0][1], b=ab[1][1]: a(v) + b(v))),
        st.tuples(sub, sub).map(lambda ab: (f"({ab[0][0]} - {ab[1][0]})", lambda v, a=ab[0][1], b=ab[1][1]: a(v) - b(v))),
        st.tuples(sub, st.integers(-2, 3)).map(
            lambda ak: (f"({ak[0][0]} * {ak[1] if ak[1] >= 0 else f'({ak[1]})'})", lambda v, a=ak[0][1], k=ak[1]: a(v) * k)),
        st.tuples(sub, st.integers(1, 3), st.booleans()).map(
            lambda akm: (f"({akm[0][0]} {'mod' if akm[2] else '/'} {akm[1]})",
                         lambda v, a=akm[0][1], k=akm[1], m=akm[2]: a(v) % k if m else a(v) // k)),
    ),
    max_leaves=3,
)

CMPS = {"=": lambda a, b: a == b, "!=": lambda a, b: a != b, "<": lambda a, b: a < b,
        "<=": lambda a, b: a <= b, ">": lambda a, b: a > b, ">=": lambda a, b: a >= b}


def _atoms():
    cmp_ = st.tuples(ints, st.sampled_from(sorted(CMPS)), ints).map(
        lambda t: (f"{t[0][0]} {t[1]} {t[2][0]}", lambda v, a=t[0][1], op=CMPS[t[1]], b=t[2][1]: op(a(v), b(v))))
    enum_eq = st.tuples(st.sampled_from(["e", "e'"]), st.sampled_from(["=", "!="]), st.sampled_from(ENUM)).map(
        lambda t: (f"{t[0]} {t[1]} {t[2]}", lambda v, n=t[0], op=t[1], k=ENUM.index(t[2]): (v[n] == k) == (op == "=")))
    enum_in = st.tuples(st.sampled_from(["e", "e'"]), st.sets(st.sampled_from(ENUM), min_size=1)).map(
        lambda t: (f"{t[0]} in {{{', '.join(sorted(t[1]))}}}",
                   lambda v, n=t[0], s=frozenset(ENUM.index(k) for k in t[1]): v[n] in s))
    ite = st.tuples(_var("b"), ints, ints, ints).map(
        lambda t: (f"(if {t[0][0]} then {t[1][0]} else {t[2][0]}) <= {t[3][0]}",
                   lambda v, c=t[0][1], a=t[1][1], b=t[2][1], d=t[3][1]: (a(v) if c(v) else b(v)) <= d(v)))
    quant = ints.map(lambda t: (f"(exists k in 0..2: {t[0]} = k + y)",
                                lambda v, a=t[1]: any(a(v) == k + v["y"] for k in range(3))))
    consts = st.sampled_from([("true", lambda v: True), ("false", lambda v: False)])
    return st.one_of(cmp_, enum_eq, enum_in, ite, quant, _var("b"), consts)


BINOPS = {"&": lambda a, b: a and b, "|": lambda a, b: a or b, "->": lambda a, b: (not a) or b,
          "<->": lambda a, b: a == b, "^": lambda a, b: a != b}

formulas = st.recursive(
    _atoms(),
    lambda sub: st.one_of(
        sub.map(lambda f: (f"!({f[0]})", lambda v, g=f[1]: not g(v))),
        st.tuples(sub, st.sampled_from(sorted(BINOPS)), sub).map(
            lambda t: (f"({t[0][0]}) {t[1]} ({t[2][0]})",
                       lambda v, a=t[0][1], op=BINOPS[t[1]], b=t[2][1]: op(a(v), b(v)))),
    ),
    max_leaves=4,
)

DOMAINS = {"x": range(-1, 2), "y": range(0, 3), "b": (False, True), "e": range(3)}


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(formulas)
def test_source_semantics_equals_lowered_slugsin(tmp_path_factory, case):
    text, truth = case
    path = tmp_path_factory.mktemp("prop") / "p.ltl"
    path.write_text(HEADER + f"guarantee always {text}\n")
    try:
        compiled = compile_spec(path)
    except SpecError as exc:
        # comparing a variable with a literal outside its range is rejected by design
        assume(not all("is not a value of" in d.message for d in exc.diagnostics))
        raise
    slugsin = parse_slugsin(compiled.slugsin_text)
    symbols = compiled.symbols
    clauses = slugsin.sys_trans
    names = sorted(DOMAINS)
    for now in itertools.product(*(DOMAINS[n] for n in names)):
        cur = dict(zip(names, now))
        bits_now = encode(symbols, cur)
        for nxt in itertools.product(*(DOMAINS[n] for n in names)):
            after = dict(zip(names, nxt))
            env = {**cur, **{n + "'": v for n, v in after.items()}}
            bits = {**bits_now, **encode(symbols, after, primed=True)}
            lowered = all(evaluate(c, bits) for c in clauses)
            assert lowered == bool(truth(env)), (text, env)


GOOD = [(REPO / "tests" / "specs" / f"{stem}.ltl").read_text() for stem in ("corridor", "belief_small", "features")]
ALPHABET = st.sampled_from(list("abxyz019 \n\t(){}[]<>=!&|^-+'.,:#\"") +
                           ["always ", "eventually ", "next(", "forall c in free: ", "->", "..", "guarantee ",
                            "env ", "sys ", "map m {", "}", "define f(a) = ", "import \"p.ltl\"\n", "r0c0",
                            "mod ", "if ", " then ", " else ", "where ", "neighbours(", "may_reach(obstacle, ",
                            "belief ", "cell in ", "region ", "height ", "exists n in free: "])


def _compile_never_crashes(tmp_path_factory, text: str) -> None:
    folder = tmp_path_factory.mktemp("fuzz")
    (folder / "fragments").mkdir()
    (folder / "fragments" / "turns.ltl").write_text((REPO / "tests" / "specs" / "fragments" / "turns.ltl").read_text())
    path = folder / "p.ltl"
    path.write_text(text)
    try:
        compile_spec(path)
    except SpecError as exc:
        assert exc.diagnostics
        for d in exc.diagnostics:
            assert d.line >= 1 and d.column >= 1
        exc.render()


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.lists(ALPHABET, max_size=40).map("".join))
def test_random_text_never_crashes(tmp_path_factory, text):
    _compile_never_crashes(tmp_path_factory, text)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.sampled_from(GOOD), st.lists(st.tuples(st.integers(0, 4000), st.integers(0, 6), ALPHABET),
                                      min_size=1, max_size=4))
def test_mutated_spec_never_crashes(tmp_path_factory, text, edits):
    for at, cut, insert in edits:
        at = min(at, len(text))
        text = text[:at] + insert + text[at + cut:]
    _compile_never_crashes(tmp_path_factory, text)


# ---- cells: built-ins over a small map, against compiler/maps.py evaluated directly
from compiler.maps import GridMap  # noqa: E402

MAP_ROWS = ("..#", "...")
GRID = GridMap.from_ascii(list(MAP_ROWS))
CELL_HEADER = """map m {
    layout = "..#"
             "..."
    visibility_range = 2
}
env s : cell
sys r : cell in free
"""
FREE = GRID.free_cells
ALL = GRID.cells


def _cell_term():
    consts = st.sampled_from(FREE).map(lambda c: (f"r{c[0]}c{c[1]}", lambda v, c=c: c))
    names = st.sampled_from(["r", "r'", "s", "s'"]).map(lambda n: (n, lambda v, n=n: v[n]))
    return st.one_of(consts, names)


def _cell_atoms():
    t = _cell_term()
    k = st.integers(0, 3)
    return st.one_of(
        st.tuples(t, t).map(lambda ab: (f"adjacent({ab[0][0]}, {ab[1][0]})",
                                        lambda v, a=ab[0][1], b=ab[1][1]: GRID.adjacent(a(v), b(v)))),
        st.tuples(t, t, k).map(lambda abk: (f"distance({abk[0][0]}, {abk[1][0]}) <= {abk[2]}",
                                            lambda v, a=abk[0][1], b=abk[1][1], k=abk[2]: GRID.distance(a(v), b(v)) <= k)),
        st.tuples(t, t).map(lambda ab: (f"row({ab[0][0]}) < col({ab[1][0]})",
                                        lambda v, a=ab[0][1], b=ab[1][1]: a(v)[0] < b(v)[1])),
        st.tuples(t, t).map(lambda ab: (f"{ab[0][0]} = {ab[1][0]}", lambda v, a=ab[0][1], b=ab[1][1]: a(v) == b(v))),
        st.tuples(t, t, st.integers(1, 2)).map(lambda abk: (
            f"visible({abk[0][0]}, {abk[1][0]}, {abk[2]})",
            lambda v, a=abk[0][1], b=abk[1][1], k=abk[2]: GRID.visible(a(v), b(v), k))),
        t.map(lambda a: (f"{a[0]} in rows(1, 1)", lambda v, a=a[1]: a(v)[0] == 1)),
    )


cell_formulas = st.recursive(
    _cell_atoms(),
    lambda sub: st.one_of(
        sub.map(lambda f: (f"!({f[0]})", lambda v, g=f[1]: not g(v))),
        st.tuples(sub, st.sampled_from(sorted(BINOPS)), sub).map(
            lambda t: (f"({t[0][0]}) {t[1]} ({t[2][0]})",
                       lambda v, a=t[0][1], op=BINOPS[t[1]], b=t[2][1]: op(a(v), b(v)))),
    ),
    max_leaves=3,
)


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(cell_formulas)
def test_cell_builtins_agree_with_the_map_after_lowering(tmp_path_factory, case):
    text, truth = case
    path = tmp_path_factory.mktemp("cells") / "c.ltl"
    path.write_text(CELL_HEADER + f"guarantee always {text}\n")
    compiled = compile_spec(path)
    slugsin = parse_slugsin(compiled.slugsin_text)
    symbols = compiled.symbols
    name = GRID.value_name
    for r, s in itertools.product(FREE, ALL):
        now = encode(symbols, {"r": name(r), "s": name(s)})
        for r2, s2 in itertools.product(FREE, ALL):
            bits = {**now, **encode(symbols, {"r": name(r2), "s": name(s2)}, primed=True)}
            env = {"r": r, "s": s, "r'": r2, "s'": s2}
            lowered = all(evaluate(c, bits) for c in slugsin.sys_trans)
            assert lowered == bool(truth(env)), (text, env)
