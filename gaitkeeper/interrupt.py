"""Signals and child processes: a stopped run stops everything it started.

The contract (README, "Exit statuses"; docs/bench.md, "Fault injection"):

* SIGINT and SIGTERM both end a subcommand within a second: :func:`install` turns SIGTERM into
  the ``KeyboardInterrupt`` Python already raises for SIGINT, so one code path (``finally``
  blocks, :func:`gaitkeeper.fileio.replacing` removing its temporary file) cleans up after
  both, and the dispatcher prints ``interrupted`` and exits 130.
* Children die with their parent, even when the parent is killed with SIGKILL and runs no
  cleanup at all: :func:`die_with_parent` asks the kernel (Linux ``prctl(PR_SET_PDEATHSIG)``)
  to send the child SIGKILL when the process that started it ends. The synthesizer child and
  every pool worker install it, so no orphan keeps a core busy.
* Pool workers ignore SIGINT (a Ctrl-C reaches the whole foreground process group): the
  parent alone decides, and :func:`stop_pool` terminates them. Without that, every worker
  would print its own ``KeyboardInterrupt`` traceback.

Like ``gaitkeeper.errors``, this module imports nothing of ours; every package may use it.
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import resource
import signal
import subprocess
import sys
import threading
import time

_PR_SET_PDEATHSIG = 1


#: The signal that asked this process to stop, once one has arrived (see :func:`check`).
_pending: int | None = None


def _raise_interrupt(signum, frame):  # noqa: ARG001 - the signal module's signature
    global _pending
    _pending = signum
    raise KeyboardInterrupt(signal.Signals(signum).name)


def _unraisable(unraisable) -> None:
    """``sys.unraisablehook`` while :func:`install` is in force: our handler's
    ``KeyboardInterrupt``, raised where Python cannot propagate it (an at-fork hook, a
    ``__del__``, a weakref callback such as importlib's module-lock one), is not printed as
    "Exception ignored in ... Traceback": the signal is remembered and :func:`check` (called by
    :func:`spawn` and :func:`wait`) raises it again where it can propagate. Anything else goes
    to the hook that was there before."""
    if isinstance(unraisable.exc_value, KeyboardInterrupt) and _pending is not None:
        return
    _previous_unraisable(unraisable)


_previous_unraisable = sys.unraisablehook


def install() -> None:
    """In the main thread: SIGINT and SIGTERM raise ``KeyboardInterrupt`` (SIGINT's handler is
    ours where it was Python's own, or where a parent left it ignored) and remember the signal
    for :func:`check`; such an interrupt raised where Python must ignore it is not printed
    (:func:`_unraisable`)."""
    global _previous_unraisable
    if threading.current_thread() is not threading.main_thread():
        return
    if sys.unraisablehook is not _unraisable:
        _previous_unraisable = sys.unraisablehook
        sys.unraisablehook = _unraisable
    signal.signal(signal.SIGTERM, _raise_interrupt)
    if signal.getsignal(signal.SIGINT) in (signal.SIG_IGN, signal.SIG_DFL, signal.default_int_handler):
        signal.signal(signal.SIGINT, _raise_interrupt)


def check() -> None:
    """Raise ``KeyboardInterrupt`` if a SIGINT or SIGTERM has arrived. The handler's own
    exception can be lost: Python ignores (and only prints) an exception raised inside an
    at-fork hook, such as the one ``logging`` registers, so a signal that lands while
    ``subprocess`` forks would otherwise be forgotten and the run would wait for its child."""
    if _pending is not None:
        raise KeyboardInterrupt(signal.Signals(_pending).name)


def spawn(args, **kwargs) -> subprocess.Popen:
    """``subprocess.Popen(args, **kwargs)``, then :func:`check`: a signal whose exception was
    lost during the fork stops the new child and raises here."""
    proc = subprocess.Popen(args, **kwargs)
    if _pending is not None:
        terminate(proc, grace=0.3)
        check()
    return proc


def wait(proc: subprocess.Popen, poll: float = 0.1) -> int:
    """``proc.wait()`` that still stops for a signal whose exception was lost: it waits in
    ``poll``-second slices and calls :func:`check` between them. Besides an at-fork hook, Python
    also ignores an exception raised in a ``__del__`` method, a weakref callback or the garbage
    collector, any of which may run when a signal lands; a plain ``wait()`` would then block until
    the child ends on its own. A signal remembered before or during the wait is raised even when
    the child has ended by then. Returns the child's exit status."""
    while True:
        try:
            rc = proc.wait(timeout=poll)
        except subprocess.TimeoutExpired:
            check()
        else:
            check()
            return rc


def die_with_parent(sig: int = signal.SIGKILL) -> None:
    """Ask the kernel to send ``sig`` to this process when its parent ends (Linux only; a
    no-op elsewhere). When the parent is already gone, exit at once."""
    if not sys.platform.startswith("linux"):
        return
    parent = os.getppid()
    with contextlib.suppress(OSError, AttributeError):
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(_PR_SET_PDEATHSIG, int(sig), 0, 0, 0)
    if os.getppid() != parent or parent == 1:  # it died before prctl took effect
        os._exit(1)


def child_preexec(max_memory_bytes: int | None = None):
    """A ``preexec_fn`` for ``subprocess.Popen``: the child dies with its parent and, when
    ``max_memory_bytes`` is given, its address space is limited to it (``RLIMIT_AS``, what
    ``ulimit -v`` sets), so an allocation beyond it fails inside the child."""

    def preexec():
        if sys.platform.startswith("linux"):
            with contextlib.suppress(OSError, AttributeError):
                ctypes.CDLL(None, use_errno=True).prctl(_PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0)
        if max_memory_bytes is not None:
            soft, hard = resource.getrlimit(resource.RLIMIT_AS)
            limit = max_memory_bytes if hard == resource.RLIM_INFINITY else min(max_memory_bytes, hard)
            resource.setrlimit(resource.RLIMIT_AS, (limit, hard))

    return preexec


def worker_init() -> None:
    """Initializer of pool workers: ignore SIGINT (the parent stops the pool), keep SIGTERM's
    default action (so :func:`stop_pool` ends the worker at once), die with the parent."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    die_with_parent()


@contextlib.contextmanager
def children_ignore_sigint():
    """While the block runs SIGINT is ignored, so processes *started* in it (spawned pool
    workers, which import for seconds before their initializer runs) inherit SIG_IGN across
    ``exec`` and a Ctrl-C cannot print a traceback from inside their imports. Keep the block
    short: a SIGINT arriving during it is lost (the workers are started in milliseconds)."""
    in_main = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN) if in_main else None
    try:
        yield
    finally:
        if in_main:
            signal.signal(signal.SIGINT, previous)


def terminate(proc: subprocess.Popen, grace: float = 0.5) -> None:
    """SIGTERM ``proc``, then SIGKILL it if it has not ended after ``grace`` seconds; reap it."""
    if proc.poll() is not None:
        return
    with contextlib.suppress(ProcessLookupError):
        proc.terminate()
    try:
        proc.wait(timeout=grace)
    except subprocess.TimeoutExpired:
        with contextlib.suppress(ProcessLookupError):
            proc.kill()
        proc.wait()


def stop_pool(pool, grace: float = 0.5) -> None:
    """Stop a ``concurrent.futures.ProcessPoolExecutor`` now: SIGTERM every worker (SIGKILL
    after ``grace`` s), reap them, and let the pool's manager thread see the broken pool and
    fail what had not run (futures are not cancelled first: CPython 3.11's manager thread
    then raises InvalidStateError on them). Safe to call twice."""
    processes = list((getattr(pool, "_processes", None) or {}).values())
    for p in processes:
        with contextlib.suppress(Exception):
            p.terminate()
    deadline = time.monotonic() + grace
    for p in processes:
        with contextlib.suppress(Exception):
            p.join(max(0.0, deadline - time.monotonic()))
            if p.is_alive():
                p.kill()
                p.join(1.0)
    with contextlib.suppress(Exception):
        pool.shutdown(wait=True)
