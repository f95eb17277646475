"""``gaitkeeper synth``, ``verify`` and ``diff`` end to end: with our slugs/ when it is built,
and with stand-in backends (the explicit synthesizer of automata_support, possibly
corrupted) that speak SLUGS's command line (contract C1)."""

from __future__ import annotations

import os
import stat
import sys
from pathlib import Path

import pytest
from automata_support import ARBITER, COUNTER

from synthesis.canonical import read_automaton
from synthesis.cli import diff_main, verify_main
from synthesis.synth import OUR_SLUGS, synth_main

HERE = Path(__file__).resolve().parent

UNREALIZABLE = """[INPUT]
a
[OUTPUT]
x
[SYS_TRANS]
! ^ x' a'
| ! a' ! x'
"""

FAKE = """#!{python}
# A stand-in for SLUGS: the explicit synthesizer of the automata tests, optionally corrupted.
import json, sys
sys.path.insert(0, {here!r})
sys.path.insert(0, {repo!r})
from automata_support import synthesize
from synthesis.slugsin_reader import read_slugsin
args = [a for a in sys.argv[1:] if not a.startswith("--")]
strategy = synthesize(read_slugsin(args[0]))
if strategy is None:
    sys.stderr.write("RESULT: Specification is unrealizable.\\n")
    sys.exit(0)
data = json.loads(strategy)
if {corrupt}:
    node = next(n for n in data["nodes"].values() if len(n["trans"]) > 1)
    node["trans"] = node["trans"][1:]
open(args[1], "w").write(json.dumps(data))
sys.stderr.write("RESULT: Specification is realizable.\\n")
"""


def fake_backend(tmp_path: Path, corrupt: bool = False) -> str:
    path = tmp_path / ("fake_slugs_bad" if corrupt else "fake_slugs")
    path.write_text(FAKE.format(python=sys.executable, here=str(HERE), repo=str(HERE.parent.parent),
                                corrupt=corrupt))
    path.chmod(path.stat().st_mode | stat.S_IXUSR)
    return str(path)


def write_spec(tmp_path: Path, name: str, text: str) -> str:
    p = tmp_path / f"{name}.slugsin"
    p.write_text(text)
    return str(p)


def run(argv, capsys):
    code = synth_main(argv + ["--quiet"], "gaitkeeper synth")
    out = capsys.readouterr()
    return code, out.out, out.err


def test_fake_backend_realizable_then_up_to_date_then_redone(tmp_path, capsys):
    spec = write_spec(tmp_path, "arbiter", ARBITER)
    out = tmp_path / "arbiter.gka"
    base = [spec, "-o", str(out), "--build-dir", str(tmp_path / "build"), "--backend", "slugs",
            "--slugs", fake_backend(tmp_path)]
    code, stdout, _ = run(base, capsys)
    assert code == 0 and "realizable" in stdout and out.is_file()
    first = out.read_bytes()
    assert (tmp_path / "build" / "arbiter.slugsin").read_text() == ARBITER
    assert (tmp_path / "build" / "arbiter.symbols.json").is_file()
    code, stdout, _ = run(base, capsys)
    assert code == 0 and "up to date" in stdout
    code, stdout, _ = run(base + ["--force"], capsys)
    assert code == 0 and "up to date" not in stdout and out.read_bytes() == first
    Path(spec).write_text(ARBITER.replace("! g2\n[SYS_TRANS]", "[SYS_TRANS]"))  # the spec changed
    code, stdout, _ = run(base, capsys)
    assert code == 0 and "up to date" not in stdout
    assert read_automaton(out).slugsin_sha256 != read_automaton_from_bytes(tmp_path, first).slugsin_sha256


def read_automaton_from_bytes(tmp_path: Path, data: bytes):
    p = tmp_path / "old.gka"
    p.write_bytes(data)
    return read_automaton(p)


def test_a_strategy_that_fails_verification_is_an_error_and_not_written(tmp_path, capsys):
    spec = write_spec(tmp_path, "counter", COUNTER)
    out = tmp_path / "counter.gka"
    code, _, stderr = run([spec, "-o", str(out), "--build-dir", str(tmp_path / "b"), "--backend", "slugs",
                           "--slugs", fake_backend(tmp_path, corrupt=True)], capsys)
    assert code == 1 and "failed verification" in stderr and "coverage: state" in stderr
    assert not out.exists()


def test_minimise_prints_both_sizes_and_verifies(tmp_path, capsys):
    spec = write_spec(tmp_path, "arbiter", ARBITER)
    code, stdout, _ = run([spec, "-o", str(tmp_path / "m.gka"), "--build-dir", str(tmp_path / "b"),
                           "--backend", "slugs", "--slugs", fake_backend(tmp_path), "--minimise"], capsys)
    assert code == 0 and "minimised from" in stdout
    assert verify_main([spec, str(tmp_path / "m.gka")], "gaitkeeper verify") == 0


def test_usage_and_input_errors(tmp_path, capsys):
    assert synth_main(["--backend", "nope", "x.slugsin"], "gaitkeeper synth") == 2
    assert "invalid choice" in capsys.readouterr().err
    code, _, stderr = run([str(tmp_path / "missing.slugsin"), "--backend", "slugs", "--slugs",
                           fake_backend(tmp_path)], capsys)
    assert code == 2 and stderr.count("\n") == 1 and "missing.slugsin" in stderr  # a missing input: 2
    code, _, stderr = run([write_spec(tmp_path, "x", ARBITER), "--backend", "slugs"], capsys)
    assert code == 1 and "--slugs PATH" in stderr
    bad = write_spec(tmp_path, "bad", "[INPUT]\na\n[SYS_TRANS]\n& a\n")
    code, _, stderr = run([bad, "--backend", "slugs", "--slugs", fake_backend(tmp_path)], capsys)
    assert code == 1 and "bad.slugsin:4:" in stderr and "Traceback" not in stderr


needs_slugs = pytest.mark.skipif(not (OUR_SLUGS.is_file() and os.access(OUR_SLUGS, os.X_OK)),
                                 reason="slugs/build/slugs is not built")


@needs_slugs
def test_our_slugs_end_to_end_and_deterministic(tmp_path, capsys):
    spec = write_spec(tmp_path, "arbiter", ARBITER)
    outs = []
    for k in range(2):
        out = tmp_path / f"a{k}.gka"
        code, stdout, _ = run([spec, "-o", str(out), "--build-dir", str(tmp_path / f"b{k}")], capsys)
        assert code == 0, stdout
        outs.append(out.read_bytes())
    assert outs[0] == outs[1]
    assert verify_main([spec, str(tmp_path / "a0.gka")], "gaitkeeper verify") == 0
    assert "winning strategy" in capsys.readouterr().out


@needs_slugs
def test_our_slugs_unrealizable_prints_counterstrategy_in_source_terms(tmp_path, capsys):
    spec = write_spec(tmp_path, "unreal", UNREALIZABLE)
    code, stdout, _ = run([spec, "--build-dir", str(tmp_path / "b"), "-o", str(tmp_path / "u.gka")], capsys)
    assert code == 3 and "unrealizable" in stdout and "a=true" in stdout
    assert not (tmp_path / "u.gka").exists()
    code, stdout, _ = run([spec, "--build-dir", str(tmp_path / "b"), "-o", str(tmp_path / "u.gka")], capsys)
    assert code == 3 and "up to date" in stdout


def test_verify_cli_rejects_a_corrupted_file_and_a_foreign_hash(tmp_path, capsys):
    spec = write_spec(tmp_path, "arbiter", ARBITER)
    out = tmp_path / "a.gka"
    assert run([spec, "-o", str(out), "--build-dir", str(tmp_path / "b"), "--backend", "slugs",
                "--slugs", fake_backend(tmp_path)], capsys)[0] == 0
    lines = out.read_text().splitlines()
    body = next(i for i, line in enumerate(lines) if "->" in line and line.split("->")[1].strip())
    lines[body] = lines[body].rsplit(" ", 1)[0]  # drop the last successor
    bad = tmp_path / "bad.gka"
    bad.write_text("\n".join(lines) + "\n")
    bad_text = bad.read_text()
    bad.write_text(bad_text.replace(bad_text.split("states ")[1].split("\n")[0],
                                    _recount(bad_text)))
    assert verify_main([spec, str(bad)], "gaitkeeper verify") == 1
    err = capsys.readouterr().err
    assert f"state {lines[body].split(':')[0]}" in err and "coverage" in err
    other = write_spec(tmp_path, "other", COUNTER)
    assert verify_main([other, str(out)], "gaitkeeper verify") == 1
    assert "another compilation" in capsys.readouterr().err


def _recount(text: str) -> str:
    rows = [line for line in text.splitlines() if "->" in line and ":" in line]
    trans = sum(len(line.split("->")[1].split()) for line in rows)
    return f"{len(rows)} transitions {trans}"


def test_diff_cli_reports_changed_decisions(tmp_path, capsys):
    spec = write_spec(tmp_path, "arbiter", ARBITER)
    a = tmp_path / "a.gka"
    assert run([spec, "-o", str(a), "--build-dir", str(tmp_path / "b"), "--backend", "slugs",
                "--slugs", fake_backend(tmp_path)], capsys)[0] == 0
    assert diff_main([str(a), str(a)], "gaitkeeper diff") == 0
    assert "no behavioural difference" in capsys.readouterr().out
    assert diff_main([str(a), str(tmp_path / "nope.gka")], "gaitkeeper diff") == 2
    capsys.readouterr()
    # a real difference: the initial line keeps one initial state of two (or drops it)
    lines = a.read_text().splitlines()
    i = next(k for k, line in enumerate(lines) if line.startswith("initial"))
    initial = lines[i].split()
    lines[i] = " ".join(initial[:-1]) if len(initial) > 2 else "initial"
    b = tmp_path / "b.gka"
    b.write_text("\n".join(lines) + "\n")
    assert diff_main([str(a), str(b)], "gaitkeeper diff") == 0  # computed: success (git's drivers need 0)
    assert "no behavioural difference" not in capsys.readouterr().out
    assert diff_main([str(a), str(b), "--exit-code"], "gaitkeeper diff") == 1
    assert diff_main([str(a), str(a), "--exit-code"], "gaitkeeper diff") == 0


REAL_SLUGS = os.environ.get("SLUGS")


@pytest.mark.skipif(not (REAL_SLUGS and os.access(REAL_SLUGS, os.X_OK) and OUR_SLUGS.is_file()),
                    reason="set SLUGS=/path/to/a/real/slugs (and build slugs/) to compare backends")
@pytest.mark.parametrize("text", [ARBITER, COUNTER])
def test_our_slugs_and_real_slugs_give_byte_identical_automata(text, tmp_path, capsys):
    spec = write_spec(tmp_path, "s", text)
    ours, theirs = tmp_path / "ours.gka", tmp_path / "theirs.gka"
    assert run([spec, "-o", str(ours), "--build-dir", str(tmp_path / "b1")], capsys)[0] == 0
    assert run([spec, "-o", str(theirs), "--build-dir", str(tmp_path / "b2"), "--backend", "slugs",
                "--slugs", REAL_SLUGS], capsys)[0] == 0
    assert ours.read_bytes() == theirs.read_bytes()


@pytest.mark.skipif(not (REAL_SLUGS and os.access(REAL_SLUGS, os.X_OK) and OUR_SLUGS.is_file()),
                    reason="set SLUGS=/path/to/a/real/slugs (and build slugs/) to compare backends")
@pytest.mark.parametrize("name", ["firefighting.slugsin", "networks.slugsin",
                                  "specification_debugging_examples_multi_robot_scenario.structuredslugs"])
def test_corpus_automata_are_byte_identical_across_backends(name, shared, tmp_path, capsys):
    """docs/automata.md's claim, on the corpus specs that take well under a second each."""
    spec = shared / "corpus" / "slugs-examples" / name
    if not spec.is_file():
        pytest.skip(f"{name} is not in the corpus")
    ours, theirs = tmp_path / "ours.gka", tmp_path / "theirs.gka"
    assert run([str(spec), "-o", str(ours), "--build-dir", str(tmp_path / "b1")], capsys)[0] == 0
    assert run([str(spec), "-o", str(theirs), "--build-dir", str(tmp_path / "b2"), "--backend", "slugs",
                "--slugs", REAL_SLUGS], capsys)[0] == 0
    assert ours.read_bytes() == theirs.read_bytes()


@pytest.mark.skipif(not (REAL_SLUGS and os.access(REAL_SLUGS, os.X_OK)), reason="set SLUGS=/path/to/slugs")
def test_real_slugs_counterstrategy_is_decoded(tmp_path, capsys):
    spec = write_spec(tmp_path, "unreal", UNREALIZABLE)
    code, stdout, _ = run([spec, "--build-dir", str(tmp_path / "b"), "-o", str(tmp_path / "u.gka"),
                           "--backend", "slugs", "--slugs", REAL_SLUGS], capsys)
    assert code == 3 and "a=true" in stdout and "state 0" in stdout


CORRIDOR = """spec corridor
map hall {
    cell_size = 1.0
    layout = "A..B"
    cell home = "A"
    cell far  = "B"
}
env door_open : bool
sys robot : cell in free
sys heading : {east, west}
guarantee initially robot = home
guarantee always robot' = robot | adjacent(robot, robot')
guarantee always eventually robot = far
guarantee always eventually robot = home
"""


def test_ltl_spec_through_the_compiler_with_cells_and_enums_by_name(tmp_path, capsys):
    spec = tmp_path / "corridor.ltl"
    spec.write_text(CORRIDOR)
    out = tmp_path / "corridor.gka"
    code, stdout, stderr = run([str(spec), "-o", str(out), "--build-dir", str(tmp_path / "b"),
                                "--backend", "slugs", "--slugs", fake_backend(tmp_path)], capsys)
    assert code == 0, stderr
    a = read_automaton(out)
    assert a.spec == "corridor" and a.inputs == ("door_open",) and a.outputs == ("robot", "heading")
    text = out.read_text()
    assert "robot=home" in text and "robot=far" in text and ("heading=east" in text or "heading=west" in text)
    assert verify_main([str(spec), str(out)], "gaitkeeper verify") == 0
    s = a.initial_state({"door_open": True})
    assert a.decoded(s)["robot"] == "home"


def test_verify_cli_reads_a_raw_slugs_json_strategy(tmp_path, capsys):
    from automata_support import synthesize

    from synthesis.slugsin_reader import parse_slugsin

    spec = write_spec(tmp_path, "arbiter", ARBITER)
    strategy = tmp_path / "arbiter.json"
    strategy.write_text(synthesize(parse_slugsin(ARBITER)))
    assert verify_main([spec, str(strategy)], "gaitkeeper verify") == 0
    assert "winning strategy" in capsys.readouterr().out


def test_liveness_violations_cite_the_goal_in_the_source(tmp_path, capsys):
    from synthesis.canonical import with_bits
    from synthesis.loading import load_spec
    from synthesis.verify import verify

    spec_path = tmp_path / "corridor.ltl"
    spec_path.write_text(CORRIDOR)
    out = tmp_path / "corridor.gka"
    assert run([str(spec_path), "-o", str(out), "--build-dir", str(tmp_path / "b"),
                "--backend", "slugs", "--slugs", fake_backend(tmp_path)], capsys)[0] == 0
    spec = load_spec(spec_path)
    assert [o.split(":")[-2] for o in spec.sys_goal_origins] == ["13", "14"]
    aut = with_bits(read_automaton(out), spec.variables)
    robot = [v.name for v in aut.variables].index("robot")
    home = next(n for n, name in aut.variables[robot].value_names.items() if name == "home")
    aut.values = [vals[:robot] + (home,) + vals[robot + 1:] for vals in aut.values]  # never leaves home
    report = verify(spec.slugsin, aut, sys_goal_origins=spec.sys_goal_origins)
    live = [v.message for v in report.violations if v.kind == "liveness"]
    assert live and all("system goal 1 of 2" in m and "corridor.ltl:13:" in m for m in live)


def test_binary_automaton_files_give_a_located_error_not_a_crash(tmp_path, capsys):
    """verify and diff on a file that is not UTF-8 (a binary, a mis-encoded file): one located
    line with the documented exit status (verify 1, diff 2), no internal error."""
    spec = write_spec(tmp_path, "arbiter", ARBITER)
    junk = tmp_path / "junk.gka"
    junk.write_bytes(b"# ok\nab\x8e\xff\x00\n")
    raw = tmp_path / "junk.json"
    raw.write_bytes(b"\xff\xfe{}")
    assert verify_main([spec, str(junk)], "gaitkeeper verify") == 1
    err = capsys.readouterr().err
    assert err.startswith(f"{junk}:2:3: error: not UTF-8") and err.count("\n") == 1
    assert verify_main([spec, str(raw)], "gaitkeeper verify") == 1
    err = capsys.readouterr().err
    assert err.startswith(f"{raw}:1:1: error: not UTF-8") and "internal error" not in err
    assert diff_main([str(junk), str(junk)], "gaitkeeper diff") == 1  # a bad automaton: 1, as everywhere
    err = capsys.readouterr().err
    assert err.startswith(f"{junk}:2:3: error:") and err.count("\n") == 1
    binary_spec = tmp_path / "junk.slugsin"
    binary_spec.write_bytes(b"[INPUT]\n\xff\n")
    assert verify_main([str(binary_spec), str(junk)], "gaitkeeper verify") == 1
    err = capsys.readouterr().err
    assert err.startswith(f"{binary_spec}:2:1: error: not UTF-8") and err.count("\n") == 1


@needs_slugs
def test_unsatisfiable_env_init_is_said_not_silently_an_empty_automaton(tmp_path, capsys):
    spec = write_spec(tmp_path, "noinit", "[INPUT]\na\n[OUTPUT]\nx\n[ENV_INIT]\n& a ! a\n")
    out = tmp_path / "noinit.gka"
    code, stdout, _ = run([spec, "-o", str(out), "--build-dir", str(tmp_path / "b")], capsys)
    assert code == 0 and "0 states" in stdout
    assert "no initial state: the environment's initial condition is unsatisfiable" in stdout
    assert read_automaton(out).initial == ()
    code, stdout, _ = run([spec, "-o", str(out), "--build-dir", str(tmp_path / "b")], capsys)
    assert code == 0 and "up to date" in stdout and "no initial state" in stdout


def test_a_relative_backend_path_is_run_as_a_path_not_looked_up_on_path(tmp_path, capsys, monkeypatch):
    """`--slugs ./slugs` must run that file: Path("./x") prints as "x", which Popen would
    search on PATH ("cannot run x: No such file or directory")."""
    fake = Path(fake_backend(tmp_path))
    monkeypatch.chdir(tmp_path)
    spec = write_spec(tmp_path, "arbiter", ARBITER)
    code, stdout, stderr = run([spec, "-o", "a.gka", "--build-dir", "b", "--backend", "slugs",
                                "--slugs", f"./{fake.name}"], capsys)
    assert code == 0, stderr
    assert "realizable" in stdout and (tmp_path / "a.gka").is_file()
