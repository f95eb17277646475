"""The .ltl frontend: flawed specs (exact diagnostics), specs that must work, goldens, CLI.

Independent truths used here: the expected diagnostics written by hand in
``tests/flawed_specs/*.expected`` (one headline per error, every error of the file); the
GridMap relations of compiler/maps.py evaluated directly; our own synthesizer's verdict.
"""

from __future__ import annotations

import itertools
import os
import subprocess
import sys
from pathlib import Path

import pytest

from compiler.api import compile_spec
from compiler.cli import compile_main
from compiler.diagnostics import SpecError
from compiler.frontend import formula as fm
from compiler.frontend.checker import check_file
from compiler.slugsin_reader import parse_slugsin

REPO = Path(__file__).resolve().parents[2]
FLAWED = sorted((REPO / "tests" / "flawed_specs").glob("*.ltl"))
GOOD = sorted((REPO / "tests" / "specs").glob("*.ltl"))
GOLDEN = REPO / "tests" / "compiler" / "golden"
GOLDEN_SPECS = ("corridor", "belief_small")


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


@pytest.mark.parametrize("stem", GOLDEN_SPECS)
def test_golden_outputs_are_byte_identical(stem: str, tmp_path: Path):
    """Both back ends, through the CLI; regenerate with GAITKEEPER_UPDATE_GOLDEN=1 after
    reviewing the diff."""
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
        assert out.read_bytes() == golden.read_bytes(), f"{golden} differs"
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


def test_lowered_spec_is_realizable_with_our_synthesizer(tmp_path: Path):
    slugs = REPO / "slugs" / "build" / "slugs"
    if not slugs.is_file():
        pytest.skip("slugs/build/slugs is not built")
    spec = REPO / "tests" / "specs" / "corridor.ltl"
    out = tmp_path / "corridor.slugsin"
    out.write_text(compile_spec(spec).slugsin_text)
    run = subprocess.run([str(slugs), str(out)], capture_output=True, text=True, timeout=60)
    assert "Specification is realizable" in run.stderr
