"""Memory limits of the C++ synthesizer (docs/slugs.md, "Memory limits and running out of memory"): ``--max-memory MB``,
``GAITKEEPER_MAX_MEMORY`` and the address-space limit of the process all end an exhausted
run with one message and exit status 1, never a signal; a limit that suffices changes
nothing in the output.

The message (docs/slugs.md, "Memory limits"):

    slugs: error: out of memory: N BDD nodes (M MB) at PHASE
    slugs: note: the limit that hit: ...
    slugs: hint: ...

The specifications are the benchmark's evasion games on 128 x 128 and 256 x 256 grids
(generated, so the tests need nothing from ../shared): the first needs more than the 18,724
nodes that 1 MB allows, the second, without reordering (`--noReordering`), more than 20 MB of
address space. (They were the 32 x 32 and 64 x 64 games until the grid coordinates started
interleaved, docs/slugs.md's tenth round: those now fit, evasion-32's fixpoint in 1 MB and
evasion-64 in 11 MB without reordering.)
"""

from __future__ import annotations

import importlib.util
import os
import re
import resource
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
SLUGS = REPO / "slugs" / "build" / "slugs"
CORPUS = REPO.parent / "shared" / "corpus"

# bench/ is not an installed package: load the module from its file (as tests/slugs does).
_spec = importlib.util.spec_from_file_location("bench_slugs", REPO / "bench" / "bench_slugs.py")
bench_slugs = sys.modules.setdefault("bench_slugs", importlib.util.module_from_spec(_spec))
_spec.loader.exec_module(bench_slugs)

OOM = re.compile(r"^slugs: error: out of memory: (\d+) BDD nodes \((\d+) MB\) at (.+)$")
BYTES_PER_NODE = 20 + 6 * 24 / 4  # node + its share of six caches (resources.hpp)


@pytest.fixture(scope="module")
def evasion128(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("memory") / "evasion-128.slugsin"
    path.write_text(bench_slugs.evasion_slugsin(128))
    return path


@pytest.fixture(scope="module", autouse=True)
def built():
    if not SLUGS.exists():
        subprocess.run(["make", "-C", str(REPO / "slugs")], check=True, capture_output=True)


def run(args, env_extra=None, address_space_kb=None):
    env = {k: v for k, v in os.environ.items() if k != "GAITKEEPER_MAX_MEMORY"}
    env.update(env_extra or {})

    def limit():
        if address_space_kb:
            resource.setrlimit(resource.RLIMIT_AS, (address_space_kb * 1024, address_space_kb * 1024))

    proc = subprocess.run([str(SLUGS), *map(str, args)], capture_output=True, timeout=120, env=env,
                          preexec_fn=limit)
    return proc.returncode, proc.stdout.decode(), proc.stderr.decode()


def check_oom(rc, out, err, phase_start):
    """Exit 1 (not a signal), no verdict, no output, and the three lines of the message."""
    assert rc == 1, (rc, err)
    assert out == ""
    assert "RESULT:" not in err
    lines = err.strip().splitlines()
    assert len(lines) == 3, err
    m = OOM.match(lines[0])
    assert m, lines[0]
    nodes, mb, phase = int(m.group(1)), int(m.group(2)), m.group(3)
    assert mb == round(nodes * BYTES_PER_NODE / 2**20)
    assert phase.startswith(phase_start), phase
    assert lines[1].startswith("slugs: note: the limit that hit: ")
    assert lines[2].startswith("slugs: hint: ")
    return nodes, lines


def test_max_memory_flag(evasion128, tmp_path):
    target = tmp_path / "strategy.txt"
    rc, out, err = run(["--max-memory", "1", "--explicitStrategy", evasion128, target])
    nodes, lines = check_oom(rc, out, err, "the realizability fixpoint (Z iteration 1, system goal 0)")
    # 1 MB holds floor(2^20 / 56) = 18724 nodes; BuDDy rounds the table to a prime above it.
    cap = 2**20 // 56
    assert cap <= nodes <= cap + 100
    assert lines[1] == f"slugs: note: the limit that hit: --max-memory 1 MB (a node table of at most {cap} nodes)"
    assert "--max-memory" in lines[2]
    assert not target.exists()  # nothing half-written


def test_environment_variable(evasion128):
    rc, out, err = run([evasion128], {"GAITKEEPER_MAX_MEMORY": "1"})
    _, lines = check_oom(rc, out, err, "the realizability fixpoint")
    assert "GAITKEEPER_MAX_MEMORY 1 MB" in lines[1]


def test_flag_wins_over_environment(evasion128):
    rc, out, err = run(["--max-memory", "200", evasion128], {"GAITKEEPER_MAX_MEMORY": "1"})
    assert (rc, out, err) == (0, "", "RESULT: Specification is realizable.\n")


def test_sufficient_limit_changes_nothing(tmp_path):
    """A limit below the default initial table (65,536 nodes) is no error when the game fits
    in it, and the strategy is byte-identical to the unbounded run's."""
    path = tmp_path / "evasion-8.slugsin"
    path.write_text(bench_slugs.evasion_slugsin(8))
    rc0, out0, _ = run(["--explicitStrategy", path])
    rc1, out1, err1 = run(["--max-memory", "1", "--explicitStrategy", path])
    assert rc0 == rc1 == 0 and out1 == out0 and out0.startswith("State 0 with rank 0 -> <"), err1


def test_address_space_limit(evasion128):
    """ulimit -v: the operating system refuses the node table's growth (a failed realloc in
    BuDDy, which used to end in SIGFPE)."""
    big = evasion128.parent / "evasion-256.slugsin"
    big.write_text(bench_slugs.evasion_slugsin(256))
    rc, out, err = run(["--noReordering", big], address_space_kb=20000)
    nodes, lines = check_oom(rc, out, err, "")
    assert nodes > 0
    assert lines[1] == "slugs: note: the limit that hit: the operating system refused more memory (ulimit -v 20000 KB)"


@pytest.mark.parametrize("value", ["0", "-3", "abc", "1.5", "99999999"])
def test_bad_values(evasion128, value):
    rc, out, err = run(["--max-memory", value, evasion128])
    assert rc == 1 and out == ""
    assert err == (f"slugs: error: --max-memory needs a positive whole number of megabytes (1 to 4194304), "
                   f"got '{value}'\n")
    rc, out, err = run([evasion128], {"GAITKEEPER_MAX_MEMORY": value})
    assert rc == 1
    assert err.startswith("slugs: error: GAITKEEPER_MAX_MEMORY needs a positive whole number")


def test_missing_value():
    rc, _, err = run(["--max-memory"])
    assert rc == 1 and "--max-memory needs a positive whole number of megabytes" in err


@pytest.mark.skipif(not (CORPUS / "paper").is_dir(), reason="../shared/corpus is absent")
def test_issue_case_authors_two_obstacle_spec():
    """Issue 20's case, the authors' 3.6 MB belief spec, which used to die with SIGFPE under
    ulimit -v 200000 (the refused first node table went unnoticed). The spec now needs only
    about 54 MB resident, so the test squeezes harder: 60 MB of address space do not even
    hold its parsed formula (a C++ allocation fails before any BDD exists)."""
    spec = CORPUS / "paper" / "Belief_Evasion_coarse_multi_obs_no_colis_spec.slugsin"
    rc, out, err = run([spec], address_space_kb=60000)
    nodes, lines = check_oom(rc, out, err, "reading the specification")
    assert nodes == 0
    assert lines[1] == "slugs: note: the limit that hit: the operating system refused more memory (ulimit -v 60000 KB)"
    assert lines[2].endswith("the specification did not fit before any BDD was built")


def _standstill_slugsin(bits: int) -> str:
    """A realizable game whose every state is initial and winning and keeps its values
    (x' = x, y' = y): the explicit strategies with every winning state initial (permissive,
    recovery) have 2^(2 bits) states, one move each, while its BDDs stay a few nodes."""
    ins = [f"a{i}" for i in range(bits)]
    outs = [f"b{i}" for i in range(bits)]
    return ("[INPUT]\n" + "\n".join(ins) + "\n\n[OUTPUT]\n" + "\n".join(outs) + "\n\n[ENV_TRANS]\n"
            + "\n".join(f"! ^ {a} {a}'" for a in ins) + "\n\n[SYS_TRANS]\n"
            + "\n".join(f"! ^ {b} {b}'" for b in outs) + "\n\n[SYS_LIVENESS]\n1\n")


@pytest.mark.parametrize("flags, phase", [
    (["--extractExplicitPermissiveStrategy"], "permissive strategy extraction"),
    (["--explicitStrategy", "--simpleRecovery"], "explicit strategy extraction (with recovery)"),
])
def test_out_of_memory_in_an_explicit_strategy_names_its_phase(tmp_path, flags, phase):
    """Memory that runs out after the fixpoint, in an explicit strategy's state table (4M
    states of about 72 bytes under 150 MB of address space): the verdict was printed, the
    message names the extraction (it used to name the fixpoint, set last) and the BDD table
    as it was then (it used to say 0 nodes, read after unwinding had freed the table), and the
    hint does not blame the BDDs."""
    spec = tmp_path / "standstill.slugsin"
    spec.write_text(_standstill_slugsin(11))
    rc, out, err = run([*flags, spec], address_space_kb=150000)
    assert rc == 1, (rc, err)
    assert out == ""
    lines = err.strip().splitlines()
    assert lines[0] == "RESULT: Specification is realizable.", err
    m = OOM.match(lines[1])
    assert m and m.group(3) == phase, err
    assert int(m.group(1)) > 0
    assert lines[2] == "slugs: note: the limit that hit: the operating system refused more memory (ulimit -v 150000 KB)"
    assert lines[3].endswith(f"the BDD node table held {m.group(2)} MB when it ran out"), lines[3]
    assert len(lines) == 4, err
