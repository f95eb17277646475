"""The .ltl frontend: flawed specs (exact diagnostics), specs that must work, goldens, CLI.

Independent truths used here: the expected diagnostics written by hand in
``tests/flawed_specs/*.expected`` (one headline per error, every error of the file); the
GridMap relations of compiler/maps.py evaluated directly; our own synthesizer's verdict.
"""

from __future__ import annotations

import itertools
import os
import subprocess
from pathlib import Path

import pytest

from compiler.api import compile_spec
from compiler.cli import compile_main
from compiler.diagnostics import SpecError
from compiler.frontend import formula as fm
from compiler.frontend.checker import check_file
from synthesis.slugsin_reader import evaluate, parse_slugsin

REPO = Path(__file__).resolve().parents[2]
FLAWED = sorted((REPO / "tests" / "flawed_specs").glob("*.ltl"))
GOOD = sorted((REPO / "tests" / "specs").glob("*.ltl"))
GOLDEN = REPO / "tests" / "compiler" / "golden"
GOLDEN_SPECS = ("corridor", "belief_small", "features")


def rel(p: Path) -> str:
    return str(p.relative_to(REPO))


def test_there_are_at_least_30_flawed_specs():
    assert len(FLAWED) >= 30
    assert all(p.with_suffix(".expected").is_file() for p in FLAWED)


@pytest.mark.parametrize("path", FLAWED, ids=[p.stem for p in FLAWED])
def test_flawed_spec_reports_exactly_the_expected_errors(path: Path):
    expected = path.with_suffix(".expected").read_text().splitlines()
    with pytest.raises(SpecError) as info:
        compile_spec(path, rel(path))
    got = [d.headline() for d in info.value.diagnostics]
    assert got == expected
    rendered = info.value.render()
    # every diagnostic shows its line and a caret under the column
    for d in info.value.diagnostics:
        source = info.value.sources.get(d.path)
        if source is not None and d.line <= len(source.splitlines()):
            assert " " * (d.column - 1) + "^" in rendered


@pytest.mark.parametrize("path", GOOD, ids=[p.stem for p in GOOD])
def test_good_spec_compiles_and_lowers(path: Path):
    compiled = compile_spec(path, rel(path))
    slugsin = parse_slugsin(compiled.slugsin_text, "lowered")
    names = {v["name"] for v in compiled.symbols["variables"]}
    assert names == {v.name for v in compiled.structured.inputs + compiled.structured.outputs}
    assert slugsin.inputs or slugsin.outputs


def _same_meaning(a_text: str, b_text: str, samples: int = 400) -> None:
    """Two slugsin texts declare the same bits and agree on every section for many random
    assignments (a seeded sample of current and next bit values)."""
    import random

    a, b = parse_slugsin(a_text, "new"), parse_slugsin(b_text, "golden")
    assert (a.inputs, a.outputs) == (b.inputs, b.outputs)
    bits = list(a.inputs + a.outputs)
    rng = random.Random(4)
    for _ in range(samples):
        env = {n: rng.random() < 0.5 for n in bits}
        env.update({n + "'": rng.random() < 0.5 for n in bits})
        for field in ("env_init", "sys_init", "env_trans", "sys_trans"):
            assert all(evaluate(f, env) for f in getattr(a, field)) == all(evaluate(f, env) for f in getattr(b, field)), field
        for field in ("env_liveness", "sys_liveness"):
            assert [evaluate(f, env) for f in getattr(a, field)] == [evaluate(f, env) for f in getattr(b, field)], field


@pytest.mark.parametrize("stem", GOLDEN_SPECS)
def test_golden_outputs_are_byte_identical(stem: str, tmp_path: Path):
    """Both back ends, through the CLI, byte for byte; regenerate with GAITKEEPER_UPDATE_GOLDEN=1
    after reviewing the diff.  A .slugsin that differs fails even when it means the same (the
    failure says whether it does: a random-assignment comparison of every section)."""
    spec = REPO / "tests" / "specs" / f"{stem}.ltl"
    for suffix in (".structuredslugs", ".slugsin"):
        out = tmp_path / f"{stem}{suffix}"
        cwd = os.getcwd()
        os.chdir(REPO)
        try:
            assert compile_main([rel(spec), "-o", str(out)], "gaitkeeper compile") == 0
        finally:
            os.chdir(cwd)
        golden = GOLDEN / f"{stem}{suffix}"
        if os.environ.get("GAITKEEPER_UPDATE_GOLDEN"):
            golden.write_bytes(out.read_bytes())
        if out.read_bytes() == golden.read_bytes():
            continue
        meaning = "the same meaning"
        if suffix == ".slugsin":
            try:
                _same_meaning(out.read_text(), golden.read_text())
            except AssertionError as exc:
                meaning = f"a different meaning ({exc})"
        pytest.fail(f"{golden} differs from the compiler's output ({meaning}); review the diff and "
                    f"regenerate with GAITKEEPER_UPDATE_GOLDEN=1")
    # the symbol table lies beside the slugsin and names the slugsin it belongs to
    symbols = (tmp_path / f"{stem}.symbols.json").read_text()
    assert '"format": "gaitkeeper-symbols/1"' in symbols


def test_compilation_is_deterministic(tmp_path: Path):
    spec = REPO / "tests" / "specs" / "corridor.ltl"
    a = compile_spec(spec, rel(spec)).slugsin_text
    b = compile_spec(spec, rel(spec)).slugsin_text
    assert a == b


def test_cli_exit_status_and_stderr(tmp_path: Path, capsys):
    bad = REPO / "tests" / "flawed_specs" / "multiple_errors.ltl"
    assert compile_main([str(bad), "-o", str(tmp_path / "x.slugsin")], "gk") == 1
    err = capsys.readouterr().err
    assert err.count(": error: ") == 3 and "^" in err and "Traceback" not in err
    assert compile_main([str(bad)], "gk") == 2                       # no -o
    assert compile_main([str(bad), "-o", str(tmp_path / "x.txt")], "gk") == 2
    assert compile_main([str(tmp_path / "missing.ltl"), "-o", str(tmp_path / "x.slugsin")], "gk") == 2
    good = REPO / "tests" / "specs" / "corridor.ltl"
    assert compile_main([str(good), "-o", str(tmp_path / "c.slugsin")], "gk") == 0
    assert (tmp_path / "c.symbols.json").is_file()


def test_structuredslugs_input_round_trip(tmp_path: Path):
    """`compile X.structuredslugs -o Y.slugsin` goes through the backend's reader and gives the
    same slugsin as compiling the .ltl directly."""
    spec = REPO / "tests" / "specs" / "corridor.ltl"
    ss = tmp_path / "corridor.structuredslugs"
    assert compile_main([str(spec), "-o", str(ss)], "gk") == 0
    assert compile_main([str(ss), "-o", str(tmp_path / "via.slugsin")], "gk") == 0
    direct = compile_spec(spec).slugsin_text
    assert (tmp_path / "via.slugsin").read_text() == direct


def test_corpus_structuredslugs_compile(shared: Path, tmp_path: Path):
    files = sorted((shared / "corpus").rglob("*.structure*slugs"))
    assert files
    for f in files:
        out = tmp_path / (f.stem + ".slugsin")
        assert compile_main([str(f), "-o", str(out)], "gk") == 0, f


# ---------------------------------------------------------------------------- semantics
def _compile_text(tmp_path: Path, text: str, name: str = "t.ltl"):
    p = tmp_path / name
    p.write_text(text)
    return check_file(p)


def test_adjacency_expansion_matches_gridmap(tmp_path: Path):
    """``adjacent(robot, robot')`` expands to exactly GridMap.adjacent over all cell pairs."""
    ck, spec = _compile_text(tmp_path, """
map m {
    layout = "..#."
             "...."
             ".#.."
}
sys robot : cell in free
guarantee always adjacent(robot, robot')
""")
    node = ck.clauses[0].node
    info = ck.variables[0]
    grid = info.type.grid.grid
    for a, b in itertools.product(info.values, repeat=2):
        got = fm.evaluate(node, {("robot", False): info.encode(a), ("robot", True): info.encode(b)})
        assert got == grid.adjacent(a, b), (a, b)


def test_visibility_and_distance_expansion(tmp_path: Path):
    ck, spec = _compile_text(tmp_path, """
map m {
    layout = "....."
             ".##.."
             "....."
    visibility_range = 2
}
env o : cell in free
sys r : cell in free
guarantee always visible(r, o) -> distance(r, o) <= 2
guarantee always visible(r, o, 3)
""")
    f1, f2 = (c.node for c in ck.clauses)
    o, r = ck.variables
    grid = r.type.grid.grid
    for a, b in itertools.product(r.values, o.values):
        env = {("r", False): r.encode(a), ("o", False): o.encode(b)}
        assert fm.evaluate(f1, env) == (not grid.visible(a, b, 2) or grid.distance(a, b) <= 2)
        assert fm.evaluate(f2, env) == grid.visible(a, b, 3)


def test_quantifiers_defines_and_sections(tmp_path: Path):
    ck, spec = _compile_text(tmp_path, """
env req : 0..3
sys grant : 0..3
sys busy : bool
define served(k) = grant = k
assume initially req = 0
guarantee forall k in 1..3: always eventually served(k)
guarantee always busy' <-> (exists k in 1..3 where k != 2: req = k)
""")
    assert [c.text for c in spec.sys_liveness] == ["grant = 1", "grant = 2", "grant = 3"]
    assert [c.text for c in spec.env_init] == ["req = 0"]
    node = next(c.node for c in ck.clauses if c.section == "SYS_TRANS")
    for req, busy in itertools.product(range(4), (False, True)):
        env = {("req", False): req, ("busy", True): busy}
        assert fm.evaluate(node, env) == (busy == (req in (1, 3)))


def test_shared_enum_value_names_resolve_by_context(tmp_path: Path):
    ck, spec = _compile_text(tmp_path, """
sys stance : {left, right}
sys change : {left, none, right}
guarantee always stance = left -> change' != left
guarantee always change in {none, right}
""")
    assert [c.text for c in spec.sys_trans] == ["stance = 0 -> change' != 0", "change >= 1"]


def test_import_of_define_fragment(tmp_path: Path):
    (tmp_path / "gen").mkdir()
    (tmp_path / "gen" / "frag.ltl").write_text("define policy_ok = step' != big | !fast\n")
    ck, spec = _compile_text(tmp_path, """
import "gen/frag.ltl"
env fast : bool
sys step : {small, big}
guarantee always policy_ok
""")
    assert [c.text for c in spec.sys_trans] == ["step' != 1 | !fast"]


@pytest.mark.parametrize("stem,verdict", [("corridor", "realizable"), ("features", "realizable"),
                                          ("belief_small", "unrealizable")])
def test_lowered_spec_verdict_with_our_synthesizer(tmp_path: Path, stem: str, verdict: str):
    """Verdicts derived by hand: the corridor robot can always walk around the wall (features
    likewise has a free path and no hostile input); in belief_small the environment wins by
    leaving the obstacle on the goal cell where it starts (staying is a move of M(o), and no
    assumption forces it away), since the robot may never enter a cell the obstacle may reach."""
    slugs = REPO / "slugs" / "build" / "slugs"
    if not slugs.is_file():
        pytest.skip("slugs/build/slugs is not built")
    spec = REPO / "tests" / "specs" / f"{stem}.ltl"
    out = tmp_path / f"{stem}.slugsin"
    out.write_text(compile_spec(spec).slugsin_text)
    run = subprocess.run([str(slugs), str(out)], capture_output=True, text=True, timeout=60)
    assert f"Specification is {verdict}." in run.stderr


def test_belief_predicates_match_the_belief_model(tmp_path: Path):
    """may_reach / may_be_at / closest_within / seen, evaluated on every (belief, robot, cell)
    combination, against the BeliefModel's own set functions (compiler/belief.py)."""
    text = (REPO / "tests" / "specs" / "belief_small.ltl").read_text()
    text += """
guarantee always may_reach(obstacle, move)
guarantee always may_be_at(obstacle, r1c0)
guarantee always closest_within(obstacle, 1)
guarantee always seen(obstacle)
"""
    ck, spec = _compile_text(tmp_path, text)
    reach_f, at_f, close_f, seen_f = (c.node for c in ck.clauses[-4:])
    robot, move = ck.variables[0], ck.variables[1]
    belief = ck.variables[-1]
    model = belief.type.model
    pairs = belief.type.emission._reach.pairs
    for b in belief.values:
        for r in robot.values:
            reachable = (b, r) in pairs
            env = {("obstacle", False): belief.encode(b), ("robot", False): robot.encode(r)}
            assert fm.evaluate(at_f, env) == (reachable and (1, 0) in model.poss(b, r))
            closest = model.closest(b, r)
            assert fm.evaluate(close_f, env) == (reachable and closest is not None and closest <= 1)
            assert fm.evaluate(seen_f, env) == isinstance(b, tuple)
            nxt = model.next_cells(b, r, None) if reachable else set()
            for m in move.values:
                env[("move", False)] = move.encode(m)
                assert fm.evaluate(reach_f, env) == (m in nxt), (b, r, m)


def test_early_where_filters_equal_a_final_filter(tmp_path: Path):
    body = """
map m {
    layout = "...."
             ".#.."
}
sys r : cell in free
"""
    early = body + "guarantee always forall c in free where row(c) = 0, n in free where adjacent(c, n): r = c -> r' != n\n"
    late = body + "guarantee always forall c in free, n in free where row(c) = 0 & adjacent(c, n): r = c -> r' != n\n"
    a = _compile_text(tmp_path, early, "a.ltl")[1].sys_trans
    b = _compile_text(tmp_path, late, "b.ltl")[1].sys_trans
    assert [c.text for c in a] == [c.text for c in b] and a[0].text != "TRUE"


def test_neighbours_equals_adjacent_free_cells(tmp_path: Path):
    body = """
map m {
    layout = "..#."
             "...."
}
sys r : cell in free
"""
    a = _compile_text(tmp_path, body + "guarantee always forall c in free, n in neighbours(c): r = c -> r' != n\n", "a.ltl")
    b = _compile_text(tmp_path, body + "guarantee always forall c in free, n in free where adjacent(c, n): r = c -> r' != n\n", "b.ltl")
    assert [c.text for c in a[1].sys_trans] == [c.text for c in b[1].sys_trans]


def test_belief_predicates_take_quantified_and_conditional_cells(tmp_path: Path):
    text = (REPO / "tests" / "specs" / "belief_small.ltl").read_text()
    ck, spec = _compile_text(tmp_path, text + """
guarantee always forall n in {r1c0}: may_be_at(obstacle, n)
guarantee always may_be_at(obstacle, r1c0)
guarantee always may_reach(obstacle, (if robot = start then r1c0 else goal))
guarantee always (robot = start & may_reach(obstacle, r1c0)) | (robot != start & may_reach(obstacle, goal))
""")
    texts = [c.text for c in spec.sys_trans[-4:]]
    assert texts[0] == texts[1]
    a, b = (c.node for c in ck.clauses[-2:])
    belief, robot = ck.variables[-1], ck.variables[0]
    for bv in belief.values:
        for r in robot.values:
            env = {("obstacle", False): belief.encode(bv), ("robot", False): robot.encode(r)}
            assert fm.evaluate(a, env) == fm.evaluate(b, env)


def test_compiled_spec_exposes_maps_and_beliefs():
    spec = REPO / "tests" / "specs" / "belief_small.ltl"
    compiled = compile_spec(spec, lower_now=False)
    assert set(compiled.maps) == {"room"} and compiled.maps["room"].rows == 3
    assert set(compiled.maps["room"].regions) >= {"west", "east"}
    model, emission = compiled.beliefs["obstacle"]
    assert emission.belief == "obstacle" and emission.robot == "robot"
    assert model.grid is compiled.maps["room"] or model.grid.rows == 3


def test_always_false_clauses_are_warned_about(tmp_path: Path, capsys):
    spec = tmp_path / "w.ltl"
    spec.write_text("sys x : 0..3\nguarantee always x > 5\nassume always eventually false\n")
    compiled = compile_spec(spec, "w.ltl")
    assert [(w.line, w.severity) for w in compiled.warnings] == [(2, "warning"), (3, "warning")]
    # a false guarantee is not proof of unrealizability: the environment can make it vacuous
    assert "vacuous" in compiled.warnings[0].message and "unrealizable" not in compiled.warnings[0].message
    assert compile_main([str(spec), "-o", str(tmp_path / "w.slugsin")], "gk") == 0
    assert capsys.readouterr().err.count(": warning: ") == 2


def test_a_define_may_replace_a_builtin(tmp_path: Path):
    ck, spec = _compile_text(tmp_path, """
map m {
    layout = "..."
             "..."
}
sys r : cell
define adjacent(a, b) = a != b & distance(a, b) <= 2
guarantee always adjacent(r, r')
""")
    node = ck.clauses[0].node
    info = ck.variables[0]
    for a, b in itertools.product(info.values, repeat=2):
        env = {("r", False): info.encode(a), ("r", True): info.encode(b)}
        assert fm.evaluate(node, env) == (a != b and abs(a[0] - b[0]) + abs(a[1] - b[1]) <= 2)


def test_psp_generated_fragment_compiles_with_the_c7_vocabulary(tmp_path: Path):
    """specs/action.ltl's import: the committed keyframe-policy fragment (written by psp, defines only) is
    valid .ltl over the action vocabulary and defines both entry points."""
    fragment = REPO / "specs" / "generated" / "keyframe_policy.ltl"
    if not fragment.is_file():
        pytest.skip("specs/generated/keyframe_policy.ltl has not been generated")
    (tmp_path / "generated").mkdir()
    (tmp_path / "generated" / "keyframe_policy.ltl").write_text(fragment.read_text())
    ck, spec = _compile_text(tmp_path, """
env heading : 0..15
env stance : {left, right}
sys heading_change : {left, none, right}
sys step_length : {small, medium, large}
sys step_height : {down2, down1, flat, up1, up2}
sys stop : bool
import "generated/keyframe_policy.ltl"
guarantee initially keyframe_initial_ok
guarantee always keyframe_policy_ok
""")
    assert spec.sys_init and spec.sys_trans


def test_early_trial_of_later_filters_never_drops_a_combination(tmp_path: Path):
    """The filter of the last binder is tried as soon as the first is bound, with the others
    unknown; a filter whose domain needs the unknown name must not count as false."""
    ck, spec = _compile_text(tmp_path, """
sys x : 0..9
guarantee always forall a in 0..2, b in 0..2 where (exists k in 0..b: k = a) & a != 1: x' != a + 3 * b
""")
    expected = sorted(a + 3 * b for a in range(3) for b in range(3) if a <= b and a != 1)
    node = ck.clauses[0].node
    allowed = [v for v in range(10) if fm.evaluate(node, {("x", True): v})]
    assert sorted(set(range(10)) - set(allowed)) == expected


def test_errors_in_filters_are_reported_once(tmp_path: Path):
    with pytest.raises(SpecError) as info:
        _compile_text(tmp_path, "sys x : 0..3\nguarantee always forall a in 0..2, b in 0..2 where nope(a, b): x != a\n")
    assert [d.message for d in info.value.diagnostics] == ["unknown function 'nope'"]


def test_output_is_identical_across_hash_seeds(tmp_path: Path):
    """Byte-identical artefacts whatever Python's string-hash seed (set iteration order)."""
    import sys

    spec = REPO / "tests" / "specs" / "features.ltl"
    outputs = []
    for seed in ("1", "2"):
        out = tmp_path / f"f{seed}.slugsin"
        code = f"from compiler.cli import compile_main; raise SystemExit(compile_main([{str(spec)!r}, '-o', {str(out)!r}]))"
        run = subprocess.run([sys.executable, "-c", code], cwd=REPO, env={**os.environ, "PYTHONHASHSEED": seed},
                             capture_output=True, text=True, timeout=120)
        assert run.returncode == 0, run.stderr
        outputs.append((out.read_bytes(), (tmp_path / f"f{seed}.symbols.json").read_bytes()))
    assert outputs[0] == outputs[1]
