"""A SIGINT or SIGTERM that lands while ``subprocess`` forks still stops the run.

Python ignores (prints "Exception ignored in ...") an exception raised inside an at-fork hook,
such as the one ``logging`` registers. A signal handled there used to be lost: ``gaitkeeper
synth`` then waited for its child (the CI run of session 12 saw it once, at load 13).
``gaitkeeper.interrupt.spawn`` checks after the fork. The hook below delivers the signal at
exactly that moment, so the test is deterministic."""

from __future__ import annotations

import subprocess
import sys

import pytest

CHILD = r"""
import os, signal, subprocess, sys, time
from gaitkeeper import interrupt
interrupt.install()
def hook():
    os.kill(os.getpid(), signal.{sig})
    time.sleep(0.05)  # the handler runs here, inside the hook, and its exception is ignored
os.register_at_fork(after_in_parent=hook)
try:
    proc = {spawn}(["sleep", "30"], preexec_fn=lambda: None)  # a preexec_fn makes Popen fork
except KeyboardInterrupt:
    print("interrupted")
    sys.exit(130)
print("not interrupted, child", proc.pid)
proc.kill()
sys.exit(0)
"""


@pytest.mark.parametrize("sig", ["SIGINT", "SIGTERM"])
def test_a_signal_during_the_fork_is_not_lost(sig):
    code = CHILD.format(sig=sig, spawn="interrupt.spawn")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 130 and proc.stdout.strip() == "interrupted", (proc.stdout, proc.stderr)


def test_the_hook_does_lose_the_exception_of_a_plain_popen():
    """The negative control: without the check, the same hook loses the interrupt."""
    code = CHILD.format(sig="SIGINT", spawn="subprocess.Popen")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0 and proc.stdout.startswith("not interrupted"), (proc.stdout, proc.stderr)
    assert "KeyboardInterrupt" in proc.stderr  # printed as "Exception ignored in ..."
