"""``gaitkeeper synth`` runs its vacuity and well-separation checks (``slugs --explain
--checksOnly``, synthesis/explain.py ``SynthChecks``) in a child process *while* it decodes and
verifies the strategy (issue 14: the two-obstacle spec under 60 s), and that child never
outlives the run: it is stopped when the verification fails, when the run is interrupted
(SIGINT, SIGTERM) and, through the kernel, when the run is killed outright (SIGKILL).

The checks' binary is replaced by a fake (a shell script) that writes its pid, then sleeps or
prints what ``slugs --explain --checksOnly`` prints; the synthesis itself is our real slugs on
tests/specs/corridor.ltl.
"""

from __future__ import annotations

import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from synthesis import explain, synth
from synthesis.verify import Report, Violation

REPO = Path(__file__).resolve().parents[2]
SPEC = REPO / "tests" / "specs" / "corridor.ltl"


def _fake_checks(tmp_path: Path, body: str) -> tuple[Path, Path]:
    """A fake ``slugs`` for the checks: records its pid in ``checks.pid``, then runs ``body``."""
    pidfile = tmp_path / "checks.pid"
    script = tmp_path / "fake_checks.sh"
    script.write_text(f"#!/bin/sh\necho $$ > {pidfile}.tmp && mv {pidfile}.tmp {pidfile}\n{body}")
    script.chmod(0o755)
    return script, pidfile


def _running(pid: int) -> bool:
    """Whether ``pid`` is a live process (a zombie counts as ended)."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return False
    return stat[stat.rindex(")") + 2] != "Z"


def _gone_within(pid: int, seconds: float) -> bool:
    deadline = time.monotonic() + seconds
    while _running(pid):
        if time.monotonic() > deadline:
            return False
        time.sleep(0.05)
    return True


@pytest.fixture(autouse=True)
def _needs_slugs():
    if not synth.OUR_SLUGS.is_file():
        pytest.fail("slugs/build/slugs is missing: run `make build`", pytrace=False)


def test_the_checks_run_while_the_strategy_is_verified(tmp_path, monkeypatch, capsys):
    """The checks' child is already running when verification starts (it is started before the
    decoding), and its answer is what synth prints."""
    fake, pidfile = _fake_checks(tmp_path, "sleep 1\necho 'vacuous: 0'\necho 'well_separated: 0'\n")
    monkeypatch.setattr(explain, "OUR_SLUGS", fake)
    real_verify, alive = synth.verify, []

    def verify(*args, **kw):
        deadline = time.monotonic() + 30
        while not pidfile.exists() and time.monotonic() < deadline:
            time.sleep(0.02)
        alive.append(pidfile.exists() and _running(int(pidfile.read_text())))
        return real_verify(*args, **kw)

    monkeypatch.setattr(synth, "verify", verify)
    rc = synth.synth_main([str(SPEC), "-o", str(tmp_path / "c.gka"), "--quiet", "--build-dir", str(tmp_path / "b")])
    assert rc == 0 and alive == [True]
    lines = capsys.readouterr().out.splitlines()
    assert any("warning: not well-separated" in ln for ln in lines), lines  # the fake's answer, not slugs'
    assert any(ln.endswith("assumptions: satisfiable (not vacuous)") for ln in lines), lines


def test_a_failed_verification_stops_the_checks(tmp_path, monkeypatch):
    fake, pidfile = _fake_checks(tmp_path, "exec sleep 60\n")
    monkeypatch.setattr(explain, "OUR_SLUGS", fake)

    def failing(*args, **kw):
        deadline = time.monotonic() + 30
        while not pidfile.exists() and time.monotonic() < deadline:
            time.sleep(0.02)
        return Report(violations=[Violation("safety", "s0", "planted by the test")])

    monkeypatch.setattr(synth, "verify", failing)
    started = time.monotonic()
    rc = synth.synth_main([str(SPEC), "-o", str(tmp_path / "c.gka"), "--quiet", "--build-dir", str(tmp_path / "b")])
    assert rc == 1 and time.monotonic() - started < 30  # not the fake's 60 s
    assert pidfile.exists() and _gone_within(int(pidfile.read_text()), 1.0)
    assert not (tmp_path / "c.gka").exists()


# The run in a child Python whose checks binary is the fake (argv[1]); the rest is `gaitkeeper ...`.
_RUNNER = ("import sys; from pathlib import Path; import synthesis.explain as e; e.OUR_SLUGS = Path(sys.argv[1]); "
           "from gaitkeeper.cli import main; sys.exit(main(sys.argv[2:]))")


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM, signal.SIGKILL])
def test_a_stopped_synth_leaves_no_checks_child(sig, tmp_path):
    """Stopped while the checks run (beside the decoding and verification, or while synth waits
    for them), synth ends and the checks' child with it: for SIGINT and SIGTERM without waiting
    for the checks (exit 130, "interrupted", no traceback); for SIGKILL, which runs no cleanup,
    the kernel's parent-death signal ends it."""
    fake, pidfile = _fake_checks(tmp_path, "exec sleep 60\n")
    argv = [sys.executable, "-c", _RUNNER, str(fake), "synth", str(SPEC), "-o", str(tmp_path / "c.gka"),
            "--quiet", "--build-dir", str(tmp_path / "b")]
    proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=REPO)
    deadline = time.monotonic() + 120
    while not pidfile.exists():
        assert time.monotonic() < deadline and proc.poll() is None, proc.communicate()
        time.sleep(0.05)
    child = int(pidfile.read_text())
    assert _running(child)
    sent = time.monotonic()
    proc.send_signal(sig)
    try:
        _out, err = proc.communicate(timeout=30)
    except subprocess.TimeoutExpired:  # show where it hung: its stderr (an ignored exception?)
        proc.kill()
        _out, err = proc.communicate()
        pytest.fail(f"synth did not end within 30 s of {sig.name}; its stderr: {err!r}")
    if sig == signal.SIGKILL:
        assert proc.returncode == -signal.SIGKILL
    else:
        assert proc.returncode == 130, err
        assert "interrupted" in err and "Traceback" not in err
        # it does not wait for the checks (the fake's 60 s); how soon it ends otherwise is the
        # interpreter's teardown, seconds on a loaded machine, so no tighter wall-clock bound
        assert time.monotonic() - sent < 20.0
    assert _gone_within(child, 2.0), subprocess.run(["ps", "-o", "pid,ppid,stat,cmd", "-p", str(child)],
                                                    capture_output=True, text=True).stdout
    assert not list(Path(tmp_path / "b").glob("*.synth.json"))  # no cache entry for a stopped run


def test_a_missing_checks_binary_is_reported_when_the_lines_are_collected(tmp_path):
    """As before the checks ran beside the verification: without our slugs the checks fail with
    one error, raised by ``lines()`` (which synth calls after writing the automaton), not when
    they start, so the work before it is not held up."""
    with explain.SynthChecks("", binary=tmp_path / "no-such-slugs") as checks:
        with pytest.raises(explain.ExplainError, match="no-such-slugs does not exist"):
            checks.lines()
