"""The output file of the C++ synthesizer is written as it is produced, atomically
(docs/slugs.md, "The output file"): a run that fails or is interrupted part-way leaves no
OUTPUT and no temporary OUTPUT.part-PID, an existing OUTPUT is unchanged until the run has
succeeded, and memory does not grow with the output's size.

The large output is SLUGS's permissive strategy of ../shared/corpus's networks.slugsin
(63,774,388 bytes, about 1 s of CPU); those tests skip without the corpus.
"""

from __future__ import annotations

import os
import resource
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent
REPO = HERE.parent.parent
SLUGS = REPO / "slugs" / "build" / "slugs"
CASES = HERE / "cases"
NETWORKS = REPO.parent / "shared" / "corpus" / "slugs-examples" / "networks.slugsin"
PERMISSIVE = "--extractExplicitPermissiveStrategy"
OLD = b"an earlier run's output\n"

needs_corpus = pytest.mark.skipif(not NETWORKS.is_file(), reason="../shared/corpus is absent")


@pytest.fixture(scope="module", autouse=True)
def built():
    if not SLUGS.exists():
        subprocess.run(["make", "-C", str(REPO / "slugs")], check=True, capture_output=True)


def run(args, address_space_kb=None, **kw):
    def limit():
        if address_space_kb:
            resource.setrlimit(resource.RLIMIT_AS, (address_space_kb * 1024, address_space_kb * 1024))

    return subprocess.run([str(SLUGS), *map(str, args)], capture_output=True, timeout=300,
                          preexec_fn=limit, **kw)


def leftovers(directory: Path) -> list[str]:
    return sorted(p.name for p in directory.iterdir() if ".part-" in p.name)


def test_small_output_to_a_file_equals_standard_output(tmp_path):
    target = tmp_path / "strategy.txt"
    to_file = run(["--explicitStrategy", CASES / "copy.slugsin", target])
    to_stdout = run(["--explicitStrategy", CASES / "copy.slugsin"])
    assert to_file.returncode == to_stdout.returncode == 0
    assert to_file.stdout == b"" and to_file.stderr == to_stdout.stderr
    assert target.read_bytes() == to_stdout.stdout == (HERE / "expected" / "copy.strategy.txt").read_bytes()
    assert leftovers(tmp_path) == []


def test_nothing_to_write_keeps_an_existing_output(tmp_path):
    """--explicitStrategy on an unrealizable spec writes nothing: OUTPUT is not touched."""
    target = tmp_path / "strategy.txt"
    target.write_bytes(OLD)
    proc = run(["--explicitStrategy", CASES / "no_env_liveness.slugsin", target])
    assert proc.returncode == 0 and b"unrealizable" in proc.stderr
    assert target.read_bytes() == OLD and leftovers(tmp_path) == []


def test_rename_onto_a_directory_fails_cleanly(tmp_path):
    """OUTPUT is an existing directory: the strategy is written to OUTPUT.part-PID, the rename
    fails (EISDIR), the temporary file is removed and the directory is unchanged."""
    target = tmp_path / "out"
    target.mkdir()
    (target / "inside.txt").write_bytes(OLD)
    proc = run(["--explicitStrategy", CASES / "copy.slugsin", target])
    assert proc.returncode == 1
    assert proc.stderr.decode().splitlines() == [
        "RESULT: Specification is realizable.",
        f"{target}: error: cannot write the output file: Is a directory"]
    assert sorted(p.name for p in target.iterdir()) == ["inside.txt"]
    assert (target / "inside.txt").read_bytes() == OLD
    assert leftovers(tmp_path) == []


@pytest.mark.skipif(not Path("/dev/full").exists(), reason="no /dev/full")
def test_full_disk_is_reported_with_its_cause():
    """A device is written in place (not replaced by a rename); its write error is named."""
    for args in (["/dev/full"], []):
        with open("/dev/full", "wb") as full:
            proc = subprocess.run([str(SLUGS), "--explicitStrategy", str(CASES / "copy.slugsin"), *args],
                                  stdout=full, stderr=subprocess.PIPE, timeout=60)
        name = args[0] if args else "<stdout>"
        assert proc.returncode == 1
        assert proc.stderr.decode().splitlines()[-1] == f"{name}: error: cannot write the output file: No space left on device"
    assert Path("/dev/full").is_char_device()


def test_symbolic_link_target_is_replaced_and_the_link_kept(tmp_path):
    real = tmp_path / "real.txt"
    real.write_bytes(OLD)
    link = tmp_path / "link.txt"
    link.symlink_to(real.name)
    assert run(["--explicitStrategy", CASES / "copy.slugsin", link]).returncode == 0
    assert link.is_symlink() and os.readlink(link) == real.name
    assert real.read_bytes() == (HERE / "expected" / "copy.strategy.txt").read_bytes()
    assert leftovers(tmp_path) == []


@needs_corpus
def test_interrupted_part_way_leaves_no_partial_output(tmp_path):
    """SIGTERM while the 64 MB permissive strategy is being written (its temporary file holds
    part of it): the process ends by the signal, the temporary file is gone, OUTPUT is unchanged."""
    target = tmp_path / "strategy.txt"
    target.write_bytes(OLD)
    proc = subprocess.Popen([str(SLUGS), PERMISSIVE, str(NETWORKS), str(target)],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    partial = tmp_path / f"strategy.txt.part-{proc.pid}"
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and proc.poll() is None:
        if partial.exists() and partial.stat().st_size > 0:
            break
        time.sleep(0.005)
    written = partial.stat().st_size if partial.exists() else 0
    proc.send_signal(signal.SIGTERM)
    rc = proc.wait(timeout=60)
    assert 0 < written < 63_774_388, "the run was not caught while it wrote"
    assert rc == -signal.SIGTERM
    assert leftovers(tmp_path) == []
    assert target.read_bytes() == OLD


@needs_corpus
def test_out_of_memory_keeps_an_existing_output(tmp_path):
    """Out of memory in the permissive extraction (20 MB of address space): exit 1 with the
    message, no temporary file, OUTPUT unchanged."""
    target = tmp_path / "strategy.txt"
    target.write_bytes(OLD)
    proc = run([PERMISSIVE, NETWORKS, target], address_space_kb=20000)
    assert proc.returncode == 1
    assert "slugs: error: out of memory: " in proc.stderr.decode()
    assert "at permissive strategy extraction" in proc.stderr.decode()
    assert target.read_bytes() == OLD and leftovers(tmp_path) == []


def _peak_rss_kb(args) -> int:
    """Peak resident set of one run of the synthesizer, read in a fresh Python process whose
    only child it is (RUSAGE_CHILDREN's ru_maxrss, in KB on Linux)."""
    code = ("import resource, subprocess, sys; "
            "p = subprocess.run(sys.argv[1:], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL); "
            "print(p.returncode, resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)")
    out = subprocess.run([sys.executable, "-c", code, str(SLUGS), *map(str, args)], capture_output=True,
                         text=True, timeout=300, check=True).stdout.split()
    assert out[0] == "0"
    return int(out[1])


@needs_corpus
def test_memory_does_not_grow_with_the_output(tmp_path):
    """The 63.8 MB permissive strategy is written whole under 40 MB of address space (the
    output was gathered in memory before: 90 MB resident), and byte-identical on standard
    output; both runs' peak resident set is below half the output's size."""
    target = tmp_path / "strategy.txt"
    proc = run([PERMISSIVE, NETWORKS, target], address_space_kb=40000)
    assert proc.returncode == 0, proc.stderr
    size = target.stat().st_size
    assert size == 63_774_388 > 40000 * 1024
    to_stdout = run([PERMISSIVE, NETWORKS])
    assert to_stdout.stdout == target.read_bytes()
    for args in ([PERMISSIVE, NETWORKS, tmp_path / "again.txt"], [PERMISSIVE, NETWORKS]):
        rss_kb = _peak_rss_kb(args)
        assert rss_kb * 1024 < size / 2, (args, rss_kb)
    assert leftovers(tmp_path) == []
