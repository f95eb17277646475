"""Helpers shared by the benchmark modules and the runner (``python -m bench``).

Every benchmark module ``bench/bench_<area>.py`` defines ``main(args) -> int``. ``args`` is an
``argparse.Namespace`` with at least:

- ``slugs``: the path of a real SLUGS binary to compare against, or None;
- ``quick``: True for a short run (``make bench QUICK=1`` / ``python -m bench --quick``);
  a module that honours it runs a smaller workload and says so;
- ``shared``: the ``../shared`` folder (paper, corpus, menagerie) or None when it is absent
  or hidden with ``--no-shared``; see :func:`shared_dir`.

A module may raise :class:`Skipped` to report that it cannot run here (the runner lists it
as ``skipped``, not as a failure). The runner itself runs each module in a child process, so
wall time, CPU time and peak memory are the module's own.
"""

from __future__ import annotations

import os
import signal
import subprocess
import tempfile
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Sequence

REPO = Path(__file__).resolve().parent.parent
SHARED_ENV = "GK_SHARED"
"""Environment variable naming the shared folder; the empty string hides it (``--no-shared``)."""


class Skipped(Exception):
    """Raised by a benchmark's ``main`` when it cannot run here (missing binary, corpus, ...);
    the message says why."""


def shared_dir() -> Path | None:
    """The shared folder (``../shared`` beside the repository, DEVELOPERS.md), or None.

    Reads ``$GK_SHARED``: unset means ``REPO.parent / "shared"``; an empty value means
    "absent" (what ``python -m bench --no-shared`` sets, to check clean skipping without
    moving the folder); any other value is the folder's path. Returns the path only if it is
    a directory.
    """
    value = os.environ.get(SHARED_ENV)
    if value is None:
        path = REPO.parent / "shared"
    elif value == "":
        return None
    else:
        path = Path(value)
    return path if path.is_dir() else None


LIGHT_SECONDS = 5.0
"""A corpus file is light when SLUGS's time in ``expected.tsv`` is under this (seconds)."""


def light_corpus(tmp: Path) -> list[Path]:
    """The light files of the shared corpus (``expected.tsv`` time under LIGHT_SECONDS), as
    ``.slugsin`` paths: a ``.structuredslugs`` file is lowered by our compiler into ``tmp``.

    Reads ``shared_dir() / "corpus"``; returns [] when the corpus is absent.
    """
    shared = shared_dir()
    table = shared / "corpus" / "expected.tsv" if shared else None
    if table is None or not table.is_file():
        return []
    from compiler.lowering import lower
    from compiler.structured import parse_structuredslugs

    files = []
    for row in table.read_text().splitlines()[1:]:
        cols = row.split("\t")
        if len(cols) < 5 or not cols[4] or float(cols[4]) >= LIGHT_SECONDS:
            continue
        path = table.parent / cols[0]
        if path.suffix in (".structuredslugs", ".structureslugs"):
            text, _ = lower(parse_structuredslugs(path.read_text(), str(path)))
            path = tmp / (path.name + ".slugsin")
            path.write_text(text)
        files.append(path)
    return files


def best_of(fn: Callable[[], object], repeat: int = 3) -> tuple[float, float]:
    """Run ``fn()`` ``repeat`` times; return its best wall and best CPU seconds.

    The minimum is the usual estimator on a loaded machine: noise only ever adds time.
    """
    wall = cpu = float("inf")
    for _ in range(repeat):
        w, c = time.perf_counter(), time.process_time()
        fn()
        wall = min(wall, time.perf_counter() - w)
        cpu = min(cpu, time.process_time() - c)
    return wall, cpu


def ratio(value: float, baseline: float) -> str:
    """``value / baseline`` as text (``"1.23x"``), or ``"-"`` when the baseline is not positive."""
    if not baseline or baseline <= 0:
        return "-"
    return f"{value / baseline:.2f}x"


def load_text() -> str:
    """The 1-minute load average and the CPU count, e.g. ``"load 9.2 on 2 CPUs"``."""
    return f"load {os.getloadavg()[0]:.1f} on {os.cpu_count()} CPUs"


def format_table(header: tuple[str, ...], rows: list[tuple[str, ...]], align: str = "") -> str:
    """A plain-text table: columns padded to their widest cell, a dashed rule under the header.
    ``align`` has one letter per column, ``l`` or ``r``; by default the first column is
    left-aligned and the others right-aligned (numbers)."""
    align = align or "l" + "r" * (len(header) - 1)
    cells = [tuple(str(c) for c in header)] + [tuple(str(c) for c in r) for r in rows]
    widths = [max(len(r[i]) for r in cells) for i in range(len(header))]

    def line(r: tuple[str, ...]) -> str:
        return "  ".join(c.ljust(w) if a == "l" else c.rjust(w) for c, w, a in zip(r, widths, align)).rstrip()

    return "\n".join([line(cells[0]), "  ".join("-" * w for w in widths)] + [line(r) for r in cells[1:]])


@dataclass(frozen=True)
class ChildRun:
    """One measured child process: exit code (negative: killed by that signal), wall and CPU
    seconds (user + system, the child and the processes it waited for), peak resident memory
    in MiB, its output as bytes (``out``, ``err``; as text: :attr:`stdout`, :attr:`stderr`), and
    whether it was stopped by the timeout.

    ``peak_is_floor``: Linux charges a child, at its ``exec``, the peak RSS of the process that
    started it (the parent's address space is the one being replaced, ``fs/exec.c``), so a
    peak no larger than the parent's own peak is only an upper bound of the child's (a
    ``/bin/true`` started from a 100 MB Python reports 100 MB). Print such values as ``<= N``."""

    returncode: int
    wall: float
    cpu: float
    peak_mib: float
    out: bytes
    err: bytes
    timed_out: bool
    peak_is_floor: bool = False

    @property
    def stdout(self) -> str:
        """The standard output as text (UTF-8; an undecodable byte becomes U+FFFD)."""
        return self.out.decode("utf-8", "replace")

    @property
    def stderr(self) -> str:
        """The standard error as text (UTF-8; an undecodable byte becomes U+FFFD)."""
        return self.err.decode("utf-8", "replace")

    @property
    def peak_text(self) -> str:
        """The peak as text: ``"45 MiB"``, or ``"<= 106 MiB"`` when it is only the floor."""
        return f"{'<= ' if self.peak_is_floor else ''}{self.peak_mib:.0f} MiB"


def slugs_verdict(stderr: str, width: int = 80) -> str:
    """The verdict a SLUGS-compatible synthesizer printed on ``stderr`` ("RESULT: Specification is
    realizable." / "... unrealizable."), else ``error: `` and the last line (at most ``width``
    characters)."""
    if "RESULT: Specification is realizable." in stderr:
        return "realizable"
    if "RESULT: Specification is unrealizable." in stderr:
        return "unrealizable"
    return "error: " + (stderr.strip().splitlines() or ["no output"])[-1][:width]


def run_measured(argv: Sequence[str], timeout: float | None = None, *, own_group: bool = True,
                 **popen) -> ChildRun:
    """Run ``argv`` and measure it with ``os.wait4`` (whose rusage covers the child and its
    waited-for descendants; ``ru_maxrss`` is in KiB on Linux; see :class:`ChildRun` for when the
    peak is only an upper bound). The one way the benchmarks time a child (bench_slugs,
    bench_analyses, bench_explain, bench_worlds): the parent blocks in ``wait4`` instead of
    polling, so it takes no CPU from the child it measures.

    ``own_group``: the child runs in its own process group (a new session), and after
    ``timeout`` seconds of wall time the whole group is killed, whatever the child started;
    False keeps the child in this process's group, so that whoever kills this process's group
    (``python -m bench`` at a module's timeout or Ctrl-C) kills the child too, and the timeout
    kills the child alone. ``timed_out`` is then True and the CPU time is what the child had
    used. An exception while waiting (Ctrl-C's KeyboardInterrupt; SIGTERM too where
    ``gaitkeeper.interrupt.install`` made it one) kills the child (its group) before it
    propagates. ``popen`` is passed to ``subprocess.Popen`` (``cwd``, ``env``, ...); stdout and
    stderr are captured as bytes (via temporary files, so a chatty child cannot fill a pipe).
    """
    with tempfile.TemporaryFile() as out, tempfile.TemporaryFile() as err:
        start = time.perf_counter()
        proc = subprocess.Popen(list(argv), stdout=out, stderr=err, start_new_session=own_group, **popen)
        fired = threading.Event()

        def stop() -> None:
            try:
                if own_group:
                    os.killpg(proc.pid, signal.SIGKILL)
                else:
                    os.kill(proc.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass

        def stop_by_timer() -> None:
            fired.set()
            stop()

        timer = threading.Timer(timeout, stop_by_timer) if timeout else None
        if timer:
            timer.start()
        try:
            _, status, usage = os.wait4(proc.pid, 0)
        except BaseException:
            stop()
            os.wait4(proc.pid, 0)
            proc.returncode = -signal.SIGKILL  # reaped here; keeps Popen from waiting again
            raise
        finally:
            if timer:
                timer.cancel()
        wall = time.perf_counter() - start
        proc.returncode = os.waitstatus_to_exitcode(status)
        out.seek(0)
        err.seek(0)
        peak = usage.ru_maxrss / 1024
        return ChildRun(proc.returncode, wall, usage.ru_utime + usage.ru_stime, peak, out.read(), err.read(),
                        fired.is_set(), peak <= own_peak_mib())


def own_peak_mib() -> float:
    """This process's peak resident memory in MiB (``getrusage``; KiB on Linux)."""
    import resource

    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
