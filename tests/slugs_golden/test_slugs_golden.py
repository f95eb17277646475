"""Golden tests of the C++ synthesizer (slugs/build/slugs), docs/slugs-testing.md.

- ``cases/*.slugsin``: small hand-made specifications, one or more per section and flag. The
  expected outputs in ``expected/`` were derived by hand (the reasoning is in each case's
  comment) and agree byte for byte with a real SLUGS (VerifiableRobotics/slugs a188d83)
  except where docs/slugs.md says how we differ (the counterstrategy of
  ``sys_init_unsat.slugsin``, which SLUGS leaves empty; state order of deadlock states in
  ``robotics.counter.txt``, which SLUGS prints out of order).
- ``flawed/*.slugsin``: bad inputs whose first line ``# error: LINE: TEXT`` names the line and
  message the synthesizer must report, as one ``file:line: error: ...`` line with exit status 1;
  they are also run under the AddressSanitizer/UBSan build (``make -C slugs asan``).
"""

from __future__ import annotations

import fcntl
import json
import os
import re
import subprocess
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent
REPO = HERE.parent.parent
SLUGS = REPO / "slugs" / "build" / "slugs"
SLUGS_ASAN = REPO / "slugs" / "build" / "slugs-asan"
CASES = HERE / "cases"
EXPECTED = HERE / "expected"
FLAWED = HERE / "flawed"

REALIZABLE = "RESULT: Specification is realizable."
UNREALIZABLE = "RESULT: Specification is unrealizable."


def run(args, binary=SLUGS, **kw):
    """Runs the synthesizer; returns (exit status, stdout, stderr) as text."""
    proc = subprocess.run([str(binary), *map(str, args)], capture_output=True, timeout=60, **kw)
    return proc.returncode, proc.stdout.decode("utf-8", "replace"), proc.stderr.decode("utf-8", "replace")


@pytest.fixture(scope="session", autouse=True)
def built():
    if not SLUGS.exists():
        subprocess.run(["make", "-C", str(REPO / "slugs")], check=True, capture_output=True)


# (case, flags, verdict, expected stdout file or None for "no output")
GOLDEN = [
    ("copy", ["--explicitStrategy"], REALIZABLE, "copy.strategy.txt"),
    ("copy", ["--explicitStrategy", "--jsonOutput"], REALIZABLE, "copy.strategy.json"),
    ("copy", [], REALIZABLE, None),
    ("copy", ["--counterStrategy"], REALIZABLE, None),
    ("memo", ["--explicitStrategy"], REALIZABLE, "copy.strategy.txt"),
    ("toggle", ["--explicitStrategy"], REALIZABLE, "toggle.strategy.txt"),
    ("env_liveness", ["--explicitStrategy"], REALIZABLE, "copy.strategy.txt"),
    ("no_env_liveness", ["--counterStrategy"], UNREALIZABLE, "no_env_liveness.counter.txt"),
    ("no_env_liveness", ["--explicitStrategy"], UNREALIZABLE, None),
    ("inits", ["--explicitStrategy"], REALIZABLE, "inits.strategy.txt"),
    ("repeated_sections", ["--explicitStrategy"], REALIZABLE, "inits.strategy.txt"),
    ("env_trans", ["--explicitStrategy"], REALIZABLE, "env_trans.strategy.txt"),
    ("no_env_trans", ["--counterStrategy"], UNREALIZABLE, "no_env_trans.counter.txt"),
    ("robotics", ["--explicitStrategy"], REALIZABLE, "robotics.strategy.txt"),
    ("robotics", ["--sysInitRoboticsSemantics"], UNREALIZABLE, None),
    ("robotics", ["--counterStrategy", "--sysInitRoboticsSemantics"], UNREALIZABLE, "robotics.counter.txt"),
    ("env_init_unsat", ["--explicitStrategy", "--jsonOutput"], REALIZABLE, "env_init_unsat.strategy.json"),
    ("sys_init_unsat", ["--counterStrategy"], UNREALIZABLE, "sys_init_unsat.counter.txt"),
    ("live_counter", ["--counterStrategy"], UNREALIZABLE, "live_counter.counter.txt"),
]

# Flags that must not change any output (only how fast it is computed).
NEUTRAL_FLAGS = [["--fixedPointRecycling"], ["--noRecycling"], ["--noReordering"]]


@pytest.mark.parametrize("case,flags,verdict,expected", GOLDEN,
                         ids=[f"{c}{''.join(f)}" for c, f, _, _ in GOLDEN])
def test_golden(case, flags, verdict, expected):
    rc, out, err = run([*flags, CASES / f"{case}.slugsin"])
    assert rc == 0, err
    assert verdict in err.splitlines()
    if expected is None:
        assert out == ""
    else:
        assert out == (EXPECTED / expected).read_text()
        for extra in NEUTRAL_FLAGS:
            rc2, out2, _ = run([*flags, *extra, CASES / f"{case}.slugsin"])
            assert rc2 == 0 and out2 == out, extra


def test_json_is_valid_and_matches_text():
    """The JSON strategy parses and says the same as the text strategy (docs/slugs.md, *Explicit strategy*)."""
    _, text, _ = run(["--explicitStrategy", CASES / "toggle.slugsin"])
    _, js, _ = run(["--explicitStrategy", "--jsonOutput", CASES / "toggle.slugsin"])
    data = json.loads(js)
    assert data["version"] == 0 and data["slugs"] == "0.0.1" and data["variables"] == ["c"]
    pattern = re.compile(r"State (\d+) with rank (\d+) -> <c:(\d)>\n\tWith successors : ([\d, ]*)\n")
    parsed = {m[0]: (int(m[1]), [int(m[2])], [int(t) for t in m[3].split(", ") if t])
              for m in pattern.findall(text)}
    assert len(parsed) == 3
    assert {k: (v["rank"], v["state"], v["trans"]) for k, v in data["nodes"].items()} == parsed


def test_env_init_unsat_is_reported():
    rc, out, err = run(["--explicitStrategy", CASES / "env_init_unsat.slugsin"])
    assert rc == 0 and REALIZABLE in err
    assert "ENV_INIT is unsatisfiable" in err
    assert out == ""


def test_output_file(tmp_path):
    target = tmp_path / "strategy.txt"
    rc, out, err = run(["--explicitStrategy", CASES / "copy.slugsin", target])
    assert rc == 0 and out == ""
    assert target.read_text() == (EXPECTED / "copy.strategy.txt").read_text()


def test_deterministic_on_corpus(shared):
    """Byte-identical output across runs and with or without reordering, on a corpus spec
    with hundreds of states."""
    spec = shared / "corpus" / "slugs-examples" / "fastslow_fastslow_ICRA.slugsin"
    outs = {run(["--explicitStrategy", *f, spec])[1] for f in ([], [], ["--noReordering"])}
    assert len(outs) == 1 and next(iter(outs)).count("State ") > 500


@pytest.mark.parametrize("flags,message", [
    (["--bogus"], "unknown option '--bogus'"),
    (["--IROSfastslow"], "option '--IROSfastslow' of SLUGS is not implemented"),
    (["--jsonOutput"], "--jsonOutput needs --explicitStrategy"),
    (["--counterStrategy", "--explicitStrategy"], "cannot be combined"),
    ([], "no input file given"),
])
def test_bad_command_line(flags, message):
    rc, out, err = run([*flags] + ([CASES / "copy.slugsin"] if flags else []))
    assert rc == 1 and out == ""
    assert message in err and "RESULT" not in err


def test_missing_file(tmp_path):
    missing = tmp_path / "missing.slugsin"
    rc, _, err = run([missing])
    assert rc == 1 and err.strip() == f"{missing}: error: cannot open the input file"


FLAWED_CASES = sorted(p.name for p in FLAWED.glob("*.slugsin"))


def check_flawed(name, binary, env=None):
    path = FLAWED / name
    header = path.read_bytes().split(b"\n", 1)[0].decode()
    m = re.fullmatch(r"# error: (\d+): (.*)", header)
    assert m, f"{name}: bad header {header!r}"
    line, text = int(m[1]), m[2]
    rc, out, err = run([path], binary=binary, env=env)
    assert rc == 1, err
    lines = err.splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith(f"{path}:{line}: error: "), lines[0]
    assert text in lines[0]
    assert out == ""


@pytest.mark.parametrize("name", FLAWED_CASES)
def test_flawed(name):
    check_flawed(name, SLUGS)


@pytest.fixture(scope="session")
def asan_binary():
    # Each pytest-xdist worker runs this fixture: one make at a time (an flock on a file in
    # slugs/build), or a worker runs the binary while another one is still linking it.
    lock_path = REPO / "slugs" / "build" / ".asan-build.lock"
    lock_path.parent.mkdir(parents=True, exist_ok=True)
    with open(lock_path, "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        proc = subprocess.run(["make", "-C", str(REPO / "slugs"), "asan"], capture_output=True, text=True)
    if proc.returncode != 0:
        pytest.fail("make -C slugs asan failed:\n" + proc.stdout + proc.stderr)
    return SLUGS_ASAN


@pytest.mark.parametrize("name", FLAWED_CASES)
def test_flawed_under_sanitizers(name, asan_binary):
    env = dict(os.environ, ASAN_OPTIONS="detect_leaks=1:abort_on_error=0:exitcode=99",
               UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:exitcode=98")
    check_flawed(name, asan_binary, env=env)


@pytest.mark.parametrize("case,flags", [("toggle", ["--explicitStrategy", "--jsonOutput"]),
                                        ("robotics", ["--counterStrategy", "--sysInitRoboticsSemantics"]),
                                        ("sys_init_unsat", ["--counterStrategy"])])
def test_solving_under_sanitizers(case, flags, asan_binary):
    """The whole pipeline (BuDDy, fixpoints, extraction) runs clean under ASan/UBSan."""
    env = dict(os.environ, ASAN_OPTIONS="detect_leaks=1:exitcode=99", UBSAN_OPTIONS="halt_on_error=1:exitcode=98")
    rc, out, err = run([*flags, CASES / f"{case}.slugsin"], binary=asan_binary, env=env)
    assert rc == 0, err
    assert out == run([*flags, CASES / f"{case}.slugsin"])[1]
