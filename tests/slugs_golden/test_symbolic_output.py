"""The symbolic strategy dump (--symbolicStrategy, --simpleSymbolicStrategy) is written like
every other output (docs/slugs.md, "The output file"): into OUTPUT.part-PID beside OUTPUT,
fsynced and renamed onto OUTPUT only when the run succeeded, removed on a write error and on
SIGTERM, with the cause named in the error.

The specifications are multipliers, built here: the system's output y must equal bit k-1 of
a' * b' for the next k-bit inputs a, b. That bit's BDD is exponential in k under every
variable order (Bryant, "On the complexity of VLSI implementations and graph representations
of Boolean functions with application to integer multiplication", IEEE Trans. Computers
40(2), 1991), so k sets the size of the dump: 19 KB at k = 8, 0.34 MB at k = 11, 2.3 MB at
k = 13. The dump read back must denote exactly that relation (an independent truth: the
integer product).
"""

from __future__ import annotations

import random
import re
import resource
import signal
import subprocess
import time
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent
REPO = HERE.parent.parent
SLUGS = REPO / "slugs" / "build" / "slugs"
EXPECTED = HERE / "expected"
OLD = b"an earlier run's output\n"


@pytest.fixture(scope="module", autouse=True)
def built():
    if not SLUGS.exists():
        subprocess.run(["make", "-C", str(REPO / "slugs")], check=True, capture_output=True)


def multiplier_spec(k: int) -> str:
    """A .slugsin whose SYS_TRANS is y' <-> bit k-1 of a' * b' (inputs a0..a{k-1}, b0..b{k-1},
    a0 least significant), as an array multiplier with ripple-carry rows in one memo buffer."""
    entries: list[str] = []

    def add(formula: str) -> str:
        entries.append(formula)
        return f"? {len(entries) - 1}"

    a = [f"a{i}'" for i in range(k)]
    b = [f"b{i}'" for i in range(k)]
    acc = [add(f"& {a[0]} {b[j]}") for j in range(k)]  # a0 * b, bits 0..k-1
    for i in range(1, k):
        new, carry = acc[:i], None
        for j in range(i, k):
            x, y = acc[j], add(f"& {a[i]} {b[j - i]}")
            if carry is None:
                s, c = add(f"^ {x} {y}"), add(f"& {x} {y}")
            else:
                s, c = add(f"^ ^ {x} {y} {carry}"), add(f"| & {x} {y} & {carry} ^ {x} {y}")
            new.append(s)
            carry = c
        acc = new
    add(f"! ^ y' {acc[k - 1]}")
    inputs = [f"a{i}" for i in range(k)] + [f"b{i}" for i in range(k)]
    return ("[INPUT]\n" + "\n".join(inputs) + "\n\n[OUTPUT]\ny\n\n[SYS_TRANS]\n"
            f"$ {len(entries)} {' '.join(entries)}\n")


def read_dump(text: str):
    """(names by variable number, evaluate) of a DDDMP text dump: ``evaluate(values)`` with
    ``values`` a dict name -> 0/1 follows the nodes (`id var position then [-]else`, the
    then-arc regular, a `-` else-arc and a `-` root complemented) down to the 1 terminal."""
    names = {int(m[1]): m[2] for m in re.finditer(r"^#\t(\d+): (\S+)$", text, re.M)}
    root = int(re.search(r"^\.rootids (-?\d+)$", text, re.M)[1])
    nodes = {}
    body = text[text.index(".nodes\n") + len(".nodes\n"):text.index(".end\n")]
    for line in body.splitlines():
        f = line.split()
        nodes[int(f[0])] = None if f[1] == "T" else (names[int(f[1])], int(f[3]), int(f[4]))

    def evaluate(values: dict[str, int]) -> bool:
        ref, negated = abs(root), root < 0
        while nodes[ref] is not None:
            name, then_ref, else_ref = nodes[ref]
            if values[name]:
                ref = then_ref
            else:
                negated ^= else_ref < 0
                ref = abs(else_ref)
        return not negated

    return [names[v] for v in sorted(names)], evaluate


def leftovers(directory: Path) -> list[str]:
    return sorted(p.name for p in directory.iterdir() if ".part-" in p.name)


def run(args, limits=None, xfsz=signal.SIG_IGN, **kw):
    def preexec():
        for which, value in (limits or {}).items():
            resource.setrlimit(which, (value, value))
        # Ignored (the default here), a write beyond RLIMIT_FSIZE fails with EFBIG; with
        # SIG_DFL the kernel's SIGXFSZ ends the process.
        signal.signal(signal.SIGXFSZ, xfsz)

    return subprocess.run([str(SLUGS), *map(str, args)], capture_output=True, timeout=300, preexec_fn=preexec, **kw)


@pytest.mark.parametrize("flag", ["--symbolicStrategy", "--simpleSymbolicStrategy"])
def test_dump_denotes_the_multiplier_bit_and_is_unchanged(flag, tmp_path):
    """k = 8: the dump read back is y' <-> bit 7 of a' * b' on 3000 random assignments of all
    its variables (the goal counter at 0 and, for --symbolicStrategy, either strat_type: there
    is one goal, TRUE, so every move fulfils it), and its bytes are those the binary before the
    atomic output (a4fc93d) wrote, kept in expected/."""
    k = 8
    spec = tmp_path / "mult8.slugsin"
    spec.write_text(multiplier_spec(k))
    target = tmp_path / "mult8.dddmp"
    proc = run([flag, spec, target])
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout == b"" and leftovers(tmp_path) == []
    text = target.read_text()
    kind = "symbolic" if flag == "--symbolicStrategy" else "simple"
    assert text == (EXPECTED / f"mult8.{kind}.dddmp").read_text()
    names, evaluate = read_dump(text)
    prefix = "in_" if kind == "simple" else ""
    rng = random.Random(8)
    seen = set()
    for _ in range(3000):
        values = {n: rng.randrange(2) for n in names}
        for c in [n for n in names if n.startswith("_jx_b")]:
            values[c] = 0
        a = sum(values[f"{prefix}a{i}'"] << i for i in range(k))
        b = sum(values[f"{prefix}b{i}'"] << i for i in range(k))
        want = values["y'"] == (a * b >> (k - 1)) & 1
        assert evaluate(values) == want, (a, b, values["y'"])
        seen.add(want)
    assert seen == {True, False}


@pytest.mark.parametrize("where,cause", [("missing/out.dddmp", "No such file or directory"),
                                         ("a_directory", "Is a directory"),
                                         ("/dev/full", "No space left on device")])
def test_unwritable_output_is_named_with_its_cause(where, cause, tmp_path):
    """OUTPUT in a missing directory, OUTPUT an existing directory, OUTPUT a full device: exit
    1, `OUTPUT: error: cannot write the output file: CAUSE`, nothing left behind."""
    spec = tmp_path / "mult8.slugsin"
    spec.write_text(multiplier_spec(8))
    (tmp_path / "a_directory").mkdir()
    target = Path(where) if where.startswith("/") else tmp_path / where
    proc = run(["--symbolicStrategy", spec, target])
    assert proc.returncode == 1
    assert proc.stderr.decode().splitlines()[-1] == f"{target}: error: cannot write the output file: {cause}"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a_directory", "mult8.slugsin"]
    assert list((tmp_path / "a_directory").iterdir()) == []


def test_write_error_part_way_keeps_an_existing_output(tmp_path):
    """A file size limit of 100,000 bytes (ulimit -f) under the 0.34 MB dump of k = 11: the
    write that crosses it fails (EFBIG), the temporary file is removed, OUTPUT keeps its old
    contents and the error names the cause."""
    spec = tmp_path / "mult11.slugsin"
    spec.write_text(multiplier_spec(11))
    target = tmp_path / "out.dddmp"
    target.write_bytes(OLD)
    whole = run(["--symbolicStrategy", spec, tmp_path / "whole.dddmp"])
    assert whole.returncode == 0 and (tmp_path / "whole.dddmp").stat().st_size > 300_000
    proc = run(["--symbolicStrategy", spec, target], limits={resource.RLIMIT_FSIZE: 100_000})
    assert proc.returncode == 1
    assert proc.stderr.decode().splitlines()[-1] == f"{target}: error: cannot write the output file: File too large"
    assert target.read_bytes() == OLD and leftovers(tmp_path) == []


def test_file_size_signal_leaves_nothing(tmp_path):
    """The same limit with SIGXFSZ at its default action (a shell's `ulimit -f`): the signal
    ends the process (it used to leave OUTPUT.part-PID behind), OUTPUT keeps its contents."""
    spec = tmp_path / "mult11.slugsin"
    spec.write_text(multiplier_spec(11))
    target = tmp_path / "out.dddmp"
    target.write_bytes(OLD)
    proc = run(["--symbolicStrategy", spec, target], limits={resource.RLIMIT_FSIZE: 100_000}, xfsz=signal.SIG_DFL)
    assert proc.returncode == -signal.SIGXFSZ
    assert target.read_bytes() == OLD and leftovers(tmp_path) == []


def test_an_ignored_hangup_stays_ignored(tmp_path):
    """SIGHUP inherited as ignored (nohup) stays ignored once the temporary file exists: a
    hangup while the 2.3 MB dump of k = 13 is written does not stop the run (the handler that
    removes the temporary file used to replace SIG_IGN and end the process), and OUTPUT is
    the whole dump."""
    spec = tmp_path / "mult13.slugsin"
    spec.write_text(multiplier_spec(13))
    target = tmp_path / "out.dddmp"
    for _attempt in range(3):
        proc = subprocess.Popen([str(SLUGS), "--symbolicStrategy", str(spec), str(target)],
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                preexec_fn=lambda: signal.signal(signal.SIGHUP, signal.SIG_IGN))
        partial = tmp_path / f"out.dddmp.part-{proc.pid}"
        caught = False
        while proc.poll() is None:
            if partial.exists() and partial.stat().st_size > 0:
                proc.send_signal(signal.SIGHUP)
                caught = True
                break
            time.sleep(0.002)
        assert proc.wait(timeout=300) == 0
        if caught:
            break
    assert caught, "the run was never caught while it wrote"
    assert target.stat().st_size == 2_322_253 and leftovers(tmp_path) == []


def test_sigterm_while_the_dump_is_written_leaves_nothing(tmp_path):
    """SIGTERM once OUTPUT.part-PID holds part of the 2.3 MB dump of k = 13 (about 3 s of CPU,
    the last 0.1-0.2 s of it writing): the process ends by the signal, the temporary file is
    gone, and OUTPUT is unchanged. A run that ends before it is caught writing (a loaded
    machine) is tried again, at most three times."""
    spec = tmp_path / "mult13.slugsin"
    spec.write_text(multiplier_spec(13))
    target = tmp_path / "out.dddmp"
    target.write_bytes(OLD)
    for _attempt in range(3):
        proc = subprocess.Popen([str(SLUGS), "--symbolicStrategy", str(spec), str(target)],
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        partial = tmp_path / f"out.dddmp.part-{proc.pid}"
        written = 0
        while proc.poll() is None:
            if partial.exists() and (written := partial.stat().st_size) > 0:
                proc.send_signal(signal.SIGTERM)
                break
            time.sleep(0.002)
        rc = proc.wait(timeout=300)
        if written:
            break
        assert rc == 0
        target.write_bytes(OLD)  # it ran to the end: the dump was renamed onto OUTPUT
    assert 0 < written < 2_300_000, "the run was never caught while it wrote"
    assert rc == -signal.SIGTERM
    assert leftovers(tmp_path) == []
    assert target.read_bytes() == OLD
