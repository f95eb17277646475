"""A SIGINT or SIGTERM that lands while ``subprocess`` forks still stops the run.

Python ignores (prints "Exception ignored in ...") an exception raised inside an at-fork hook,
such as the one ``logging`` registers. A signal handled there used to be lost: ``gaitkeeper
synth`` then waited for its child (the CI run of session 12 saw it once, at load 13).
``gaitkeeper.interrupt.spawn`` checks after the fork. The hook below delivers the signal at
exactly that moment, so the test is deterministic. The same holds for a signal handled inside a
finaliser (``__del__``, a weakref callback, the garbage collector): ``gaitkeeper.interrupt.wait``
checks while it waits for a child, where a plain ``wait()`` would block until the child ends; and
Python's "Exception ignored in ... Traceback" for such an interrupt is not printed (a SIGTERM that
landed in importlib's module-lock weakref callback printed one in session 13's CI)."""

from __future__ import annotations

import signal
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
print("not interrupted, child", proc.pid, "pending", interrupt._pending)
proc.kill()
sys.exit(0)
"""


@pytest.mark.parametrize("sig", ["SIGINT", "SIGTERM"])
def test_a_signal_during_the_fork_is_not_lost(sig):
    code = CHILD.format(sig=sig, spawn="interrupt.spawn")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 130 and proc.stdout.strip() == "interrupted", (proc.stdout, proc.stderr)
    assert "Exception ignored" not in proc.stderr and "Traceback" not in proc.stderr, proc.stderr


def test_the_hook_does_lose_the_exception_of_a_plain_popen():
    """The negative control: without the check, the same hook loses the interrupt."""
    code = CHILD.format(sig="SIGINT", spawn="subprocess.Popen")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0 and proc.stdout.startswith("not interrupted"), (proc.stdout, proc.stderr)
    # the signal did arrive (the handler remembered it), yet no exception reached the caller
    assert proc.stdout.split()[-1] == str(int(signal.SIGINT)), proc.stdout


# A signal handled inside a __del__ method (as the garbage collector may run one at any
# allocation): Python ignores the handler's exception there too, so only a wait that checks
# for the remembered signal stops. The object's __del__ delivers the signal at that moment.
WAITER = r"""
import os, signal, subprocess, sys, time
from gaitkeeper import interrupt
interrupt.install()
proc = subprocess.Popen(["sleep", "{sleep}"])
class Finalised:
    def __del__(self):
        os.kill(os.getpid(), signal.SIGTERM)
        time.sleep(0.05)  # the handler runs here, inside __del__, and its exception is ignored
Finalised()  # dropped at once: __del__ runs now
started = time.monotonic()
try:
    {wait}
except KeyboardInterrupt:
    print("interrupted after %.1f s" % (time.monotonic() - started))
    proc.kill()
    sys.exit(130)
print("not interrupted, waited %.1f s, pending %s" % (time.monotonic() - started, interrupt._pending))
"""


def test_a_signal_lost_in_a_finaliser_still_stops_the_wait():
    code = WAITER.format(sleep=30, wait="interrupt.wait(proc)")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 130 and proc.stdout.startswith("interrupted"), (proc.stdout, proc.stderr)
    assert float(proc.stdout.split()[2]) < 5.0  # not the child's 30 s
    # the ignored exception is not printed either (interrupt._unraisable): exit 130, no traceback
    assert "Exception ignored" not in proc.stderr and "Traceback" not in proc.stderr, proc.stderr


def test_a_signal_lost_before_the_child_ended_is_raised_by_the_wait():
    """The child has already ended when the wait begins (the signal was lost while its output was
    read, say): the remembered signal is still raised, not the exit status returned."""
    code = WAITER.format(sleep=0, wait="proc.communicate(); interrupt.wait(proc)")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 130 and proc.stdout.startswith("interrupted"), (proc.stdout, proc.stderr)


def test_a_plain_wait_does_lose_the_signal_of_a_finaliser():
    """The negative control: the same finaliser makes a plain ``wait()`` block until the child
    ends on its own (2 s here)."""
    code = WAITER.format(sleep=2, wait="proc.wait()")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0 and proc.stdout.startswith("not interrupted"), (proc.stdout, proc.stderr)
    assert float(proc.stdout.split()[3].rstrip(",")) >= 1.5
    assert proc.stdout.split()[-1] == str(int(signal.SIGTERM)), proc.stdout  # it did arrive


def test_other_ignored_exceptions_are_still_printed():
    """Only our handler's interrupt is kept quiet: any other exception Python must ignore (here a
    ``ValueError`` in a ``__del__``) still reaches the hook that was there before."""
    code = ("from gaitkeeper import interrupt\ninterrupt.install()\n"
            "class Broken:\n    def __del__(self):\n        raise ValueError('planted')\n"
            "Broken()\nprint('ran on')\n")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0 and proc.stdout.strip() == "ran on", (proc.stdout, proc.stderr)
    assert "Exception ignored in" in proc.stderr and "ValueError: planted" in proc.stderr, proc.stderr
