"""Resource limits, signals, concurrency and full disks (docs/bench.md, "Fault injection").

Each backend outcome is produced for real -- a fake synthesizer (a shell script) that prints
what our slugs prints when BuDDy runs out of nodes, that kills itself with a signal, that hangs;
our own slugs under an address-space limit on a heavy spec -- and the test checks the one line
``gaitkeeper synth`` prints and its exit status, never a traceback.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from gaitkeeper import fileio

REPO = Path(__file__).resolve().parents[2]
GK = [sys.executable, "-m", "gaitkeeper"]
SPEC = REPO / "tests/specs/features.ltl"
HEAVY = REPO.parent / "shared/corpus/paper/Belief_Evasion_coarse_cdc_map.slugsin"


def _fake(tmp_path: Path, body: str) -> Path:
    script = tmp_path / "fake_slugs.sh"
    script.write_text("#!/bin/sh\n" + body)
    script.chmod(0o755)
    return script


def _synth(tmp_path, *extra, backend=None, timeout=120, env=None, preexec=None):
    argv = GK + ["synth", str(SPEC), "-o", str(tmp_path / "out.gka"), "--build-dir", str(tmp_path / "build"),
                 "--quiet", *extra]
    if backend is not None:
        argv += ["--backend", "slugs", "--slugs", str(backend)]
    return subprocess.run(argv, capture_output=True, text=True, cwd=tmp_path, timeout=timeout,
                          env=env, preexec_fn=preexec)


def _running(pid: int) -> bool:
    """Whether ``pid`` is a live process (a zombie waiting for a reaper that is not ours counts
    as ended)."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return False
    return stat[stat.rindex(")") + 2] != "Z"


def _no_partial(folder: Path) -> None:
    temps = [p for p in folder.rglob("*") if fileio.is_temporary(p)]
    assert not temps, temps


OUTCOMES = {
    "oom": ('echo "slugs: error: out of memory: 4194304 BDD nodes (96 MB) at the system fixpoint" >&2\n'
            'echo "slugs: hint: raise --max-memory" >&2\nexit 1\n',
            ["out of memory: 4194304 BDD nodes (96 MB) at the system fixpoint", "--max-memory"]),
    "sigfpe": ("kill -FPE $$\n", ["ran out of memory or crashed (killed by SIGFPE)", "core dump"]),
    "sigkill": ("kill -KILL $$\n", ["ran out of memory or crashed (killed by SIGKILL)"]),
    "bad_alloc": ("echo \"terminate called after throwing an instance of 'std::bad_alloc'\" >&2\nkill -ABRT $$\n",
                  ["ran out of memory or crashed (killed by SIGABRT)"]),
    "segv": ("kill -SEGV $$\n", ["killed by SIGSEGV", "core dump"]),
    "sighup": ("kill -HUP $$\n", ["was killed by SIGHUP"]),
    "sigill": ("kill -ILL $$\n", ["crashed (killed by SIGILL)", "core dump"]),
    "status": ("echo 'slugs: something odd' >&2\nexit 5\n", ["failed with exit status 5", "something odd"]),
}


def _default_signals() -> None:
    """In the child, before exec: the signals the fakes send themselves back to their default
    action. A shell cannot undo a signal ignored when it started, and a test run under
    ``nohup`` or as a background job inherits SIGHUP (or SIGINT, SIGQUIT) ignored, so the fake's
    ``kill -HUP $$`` would do nothing."""
    for sig in (signal.SIGHUP, signal.SIGINT, signal.SIGQUIT, signal.SIGTERM):
        signal.signal(sig, signal.SIG_DFL)


@pytest.mark.parametrize("outcome", sorted(OUTCOMES))
def test_each_backend_outcome_is_one_located_line(outcome, tmp_path):
    body, expected = OUTCOMES[outcome]
    proc = _synth(tmp_path, backend=_fake(tmp_path, body), preexec=_default_signals)
    assert proc.returncode == 1, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    assert lines[0].startswith(f"{SPEC}: error: fake_slugs.sh"), lines[0]
    for text in expected:
        assert text in lines[0]
    assert "Traceback" not in proc.stderr
    assert not (tmp_path / "out.gka").exists()
    assert not (tmp_path / "build" / "features.strategy.json").exists()
    _no_partial(tmp_path)


def test_timeout_stops_the_backend(tmp_path):
    pidfile = tmp_path / "child.pid"
    fake = _fake(tmp_path, f"echo $$ > {pidfile}\nexec sleep 60\n")
    started = time.monotonic()
    proc = _synth(tmp_path, "--timeout", "1", backend=fake)
    took = time.monotonic() - started
    assert proc.returncode == 1
    assert "synthesis timed out after 1 s (--timeout)" in proc.stderr
    assert took < 30  # the 60 s child did not run to its end
    assert not _running(int(pidfile.read_text()))
    _no_partial(tmp_path)


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_a_signal_stops_synth_and_its_child_within_a_second(sig, tmp_path):
    pidfile = tmp_path / "child.pid"
    fake = _fake(tmp_path, f"echo $$ > {pidfile}\n: > $3\nexec sleep 60\n")  # $3: the strategy file
    argv = GK + ["synth", str(SPEC), "-o", str(tmp_path / "out.gka"), "--build-dir", str(tmp_path / "build"),
                 "--quiet", "--backend", "slugs", "--slugs", str(fake)]
    proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=tmp_path)
    deadline = time.monotonic() + 120
    while not pidfile.exists() or not pidfile.read_text().strip():
        assert time.monotonic() < deadline and proc.poll() is None, proc.communicate()
        time.sleep(0.05)
    child = int(pidfile.read_text())
    sent = time.monotonic()
    proc.send_signal(sig)
    _out, err = proc.communicate(timeout=30)
    took = time.monotonic() - sent
    assert proc.returncode == 130, err
    assert "interrupted" in err and "Traceback" not in err
    assert took < 1.0 + 1.0  # within a second (+1 s for a loaded test machine)
    time.sleep(0.1)
    assert not _running(child), subprocess.run(["ps", "-o", "pid,ppid,stat,cmd", "-p", str(child)],
                                               capture_output=True, text=True).stdout
    assert not (tmp_path / "build" / "features.strategy.json").exists()
    _no_partial(tmp_path)


def test_max_memory_on_a_heavy_spec_is_out_of_memory_not_a_signal(tmp_path):
    if not HEAVY.is_file():
        pytest.skip("../shared/corpus is not present")
    argv = GK + ["synth", str(HEAVY), "-o", str(tmp_path / "out.gka"), "--build-dir", str(tmp_path / "build"),
                 "--quiet", "--max-memory", "6"]
    # 6 MB (about 112,000 nodes): since the node table starts small (docs/slugs.md), this spec fits
    # in about 29 MB, so 40 MB no longer runs out. Its fixpoint's peak now sits near 8 MB and
    # depends on when reordering runs, so 8 MB ran out on some runs only; 6 MB runs out every time,
    # while the specification's BDDs are built, within seconds.
    proc = subprocess.run(argv, capture_output=True, text=True, cwd=tmp_path, timeout=600)
    assert proc.returncode == 1, proc.stderr
    line = proc.stderr.strip().splitlines()[-1]
    assert line.startswith(f"{HEAVY}: error: slugs"), line
    assert "out of memory" in line.lower() and "Traceback" not in proc.stderr
    _no_partial(tmp_path)


def test_max_memory_from_the_environment_and_bad_values(tmp_path):
    fake = _fake(tmp_path, 'echo "slugs: error: out of memory: 10 BDD nodes (1 MB) at parsing" >&2\nexit 1\n')
    proc = _synth(tmp_path, backend=fake, env=dict(os.environ, GAITKEEPER_MAX_MEMORY="12"))
    assert proc.returncode == 1 and "out of memory: 10 BDD nodes" in proc.stderr
    bad = _synth(tmp_path, backend=fake, env=dict(os.environ, GAITKEEPER_MAX_MEMORY="lots"))
    assert bad.returncode == 2 and "GAITKEEPER_MAX_MEMORY='lots'" in bad.stderr
    assert _synth(tmp_path, "--timeout", "0").returncode == 2


def test_a_damaged_cache_entry_is_recomputed_not_trusted(tmp_path):
    first = _synth(tmp_path)
    assert first.returncode == 0, first.stderr
    gka = (tmp_path / "out.gka").read_bytes()
    stamp = tmp_path / "build" / "features.synth.json"
    text = stamp.read_text()
    # a stamp whose content was changed but not its hash: claims another automaton hash
    stamp.write_text(text.replace('"verdict": "realizable"', '"verdict": "unrealizable"'))
    again = _synth(tmp_path)
    assert again.returncode == 0, again.stderr
    assert "damaged cache entry" in again.stderr and "up to date" not in again.stdout
    assert (tmp_path / "out.gka").read_bytes() == gka
    stamp.write_text(text[: len(text) // 2])  # torn
    third = _synth(tmp_path)
    assert third.returncode == 0 and "damaged cache entry" in third.stderr
    fourth = _synth(tmp_path)
    assert "up to date" in fourth.stdout and fourth.stderr == ""


def test_two_concurrent_synths_agree_byte_for_byte(tmp_path):
    """The issue's check: two ``gaitkeeper synth`` of one spec at once into one build folder
    both exit 0, and the automaton equals the committed one (a single run's).  On the bundled
    navigation spec, a mid-size game; the same check on specs/action.ltl (about 6 min of CPU per
    synthesis since the four-direction stairs) is bench/bench_concurrent_synth.py."""
    spec = REPO / "specs/pickup.ltl"
    out = tmp_path / "pickup.gka"
    argv = GK + ["synth", str(spec), "-o", str(out), "--build-dir", str(tmp_path / "build"), "--quiet"]
    procs = [subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=REPO)
             for _ in range(2)]
    results = [p.communicate(timeout=900) for p in procs]
    assert [p.returncode for p in procs] == [0, 0], results
    assert out.read_bytes() == (REPO / "automata/pickup.gka").read_bytes()
    from synthesis.synth import read_cache_entry

    assert read_cache_entry(tmp_path / "build" / "pickup.synth.json", quiet=True) is not None
    _no_partial(tmp_path)


def _limit_file_size(nbytes):
    import resource

    def preexec():
        resource.setrlimit(resource.RLIMIT_FSIZE, (nbytes, nbytes))
    return preexec


def test_ulimit_f_fails_with_a_clear_message_and_no_partial_file(tmp_path):
    proc = _synth(tmp_path, preexec=_limit_file_size(2048))  # the slugsin is ~5 KB
    assert proc.returncode == 1, proc.stderr
    line = proc.stderr.strip().splitlines()[-1]
    assert "features.slugsin: error: cannot write: File too large" in line
    assert "ulimit -f" in line and "Traceback" not in proc.stderr
    assert not (tmp_path / "build" / "features.slugsin").exists()
    _no_partial(tmp_path)


def test_a_full_disk_keeps_the_old_file_and_leaves_no_partial(tmp_path):
    """fileio under ENOSPC (a 64 KiB tmpfs when this machine lets us mount one) and EFBIG
    (RLIMIT_FSIZE, everywhere): the target keeps its old content."""
    code = ("import sys; from gaitkeeper import fileio\n"
            "try:\n    fileio.write_text(sys.argv[1], 'x' * 200000)\n"
            "except OSError as e:\n    print(type(e).__name__, e); sys.exit(1)\n")
    target = tmp_path / "t.txt"
    target.write_text("old\n")
    proc = subprocess.run([sys.executable, "-c", code, str(target)], capture_output=True, text=True,
                          preexec_fn=_limit_file_size(65536))
    assert proc.returncode == 1 and "OutputFileError" in proc.stdout and "ulimit -f" in proc.stdout
    assert target.read_text() == "old\n"
    _no_partial(tmp_path)
    mnt = tmp_path / "small"
    mnt.mkdir()
    if os.geteuid() != 0 or subprocess.run(["mount", "-t", "tmpfs", "-o", "size=64k", "tmpfs", str(mnt)],
                                           capture_output=True).returncode != 0:
        return  # no small filesystem here; EFBIG above covered the same code path
    try:
        (mnt / "t.txt").write_text("old\n")
        proc = subprocess.run([sys.executable, "-c", code, str(mnt / "t.txt")], capture_output=True, text=True)
        assert proc.returncode == 1 and "No space left on device" in proc.stdout, proc.stdout + proc.stderr
        assert "the disk is full" in proc.stdout
        assert (mnt / "t.txt").read_text() == "old\n"
        assert sorted(p.name for p in mnt.iterdir()) == ["t.txt"]
    finally:
        subprocess.run(["umount", str(mnt)], capture_output=True)


def test_stale_temporaries_of_dead_writers_are_swept(tmp_path):
    target = tmp_path / "a.txt"
    dead = subprocess.Popen(["true"])
    dead.wait()
    stale = tmp_path / f".a.txt.{dead.pid}.abcd1234.tmp.txt"
    live = tmp_path / f".a.txt.{os.getpid()}.abcd1234.tmp.txt"
    stale.write_text("half")
    live.write_text("being written")
    fileio.write_text(target, "whole\n")
    assert not stale.exists() and live.exists()
    assert target.read_text() == "whole\n"
