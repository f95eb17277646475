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
import time
from pathlib import Path
from typing import Callable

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
