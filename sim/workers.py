"""A small process pool that can be stopped at once and notices a worker that dies.

Used by campaigns (``sim/campaign.py``, the ``local`` executor) and by the video renderer
(``sim/render.py``). ``concurrent.futures.ProcessPoolExecutor`` does neither well: stopping it
waits for queued work (or, with its futures cancelled, makes its manager thread print an
``InvalidStateError`` traceback on CPython 3.11), and ``multiprocessing.Pool`` respawns a dead
worker and waits forever for the task it lost.

Protocol: each worker owns one pipe. The parent sends a *job* ``(job_id, [args, ...])``; the
worker calls ``fn(args)`` for each element and sends ``("item", job_id, k, result)`` as soon as
element ``k`` is done (or ``("error", job_id, k, "Type: message")`` when it raised), then
``("done", job_id)``. Results therefore stream back one by one, even from a batch. A worker
that ends without finishing its job (killed, crashed, out of memory) is seen through its
sentinel; its unfinished elements are reported as ``("lost", job_id, k, exitcode)`` and a new
worker takes its place. Workers ignore SIGINT and die with the parent
(``gaitkeeper.interrupt.worker_init``); :meth:`WorkerPool.close` on any exit kills them.
"""

from __future__ import annotations

import multiprocessing as mp
import traceback
from collections import deque
from multiprocessing.connection import wait
from typing import Any, Callable, Iterable, Iterator

from gaitkeeper import interrupt


def _worker_main(conn, fn, initializer, initargs) -> None:
    interrupt.worker_init()
    if initializer is not None:
        initializer(*initargs)
    while True:
        try:
            job = conn.recv()
        except EOFError:
            return
        if job is None:
            return
        job_id, items = job
        for k, args in enumerate(items):
            try:
                result = fn(args)
            except Exception as exc:  # noqa: BLE001 - reported to the parent, the worker goes on
                first = (str(exc).strip().splitlines() or [""])[0]
                conn.send(("error", job_id, k, f"{type(exc).__name__}: {first}".rstrip(": "),
                           traceback.format_exc(limit=6)))
            else:
                conn.send(("item", job_id, k, result))
        conn.send(("done", job_id))


class WorkerPool:
    """``workers`` processes running ``fn`` (picklable for the ``spawn`` context).

    ``context``: the multiprocessing start method (``fork`` is fast; ``spawn`` gives each
    worker a fresh interpreter, which a GL context needs); ``initializer(*initargs)`` runs once
    in each worker. Use as a context manager, or call :meth:`close`."""

    def __init__(self, fn: Callable[[Any], Any], workers: int, *, context: str = "fork",
                 initializer: Callable | None = None, initargs: tuple = ()):
        self.fn, self.n = fn, max(1, int(workers))
        self.ctx = mp.get_context(context)
        self.initializer, self.initargs = initializer, initargs
        self.procs: list = []  # [process, connection, current job or None]

    def _start_worker(self) -> list:
        parent, child = self.ctx.Pipe()
        with interrupt.children_ignore_sigint():  # a spawned worker starts with SIGINT ignored
            p = self.ctx.Process(target=_worker_main, args=(child, self.fn, self.initializer, self.initargs),
                                 daemon=True)
            p.start()
        child.close()
        return [p, parent, None]

    def run(self, jobs: Iterable[list]) -> Iterator[tuple]:
        """Send each job (a list of arguments) to a free worker; yield the events of the module
        docstring (``item``, ``error``, ``lost``; ``done`` is consumed here) as they arrive.
        Job ids are the jobs' positions in ``jobs``."""
        pending = deque(enumerate(jobs))
        jobs_of: dict[int, list] = {}
        remaining: dict[int, set[int]] = {}
        while len(self.procs) < min(self.n, len(pending)):
            self.procs.append(self._start_worker())
        for slot in self.procs:
            self._feed(slot, pending, jobs_of, remaining)
        while any(slot[2] is not None for slot in self.procs):
            busy = [s for s in self.procs if s[2] is not None]
            ready = wait([s[1] for s in busy] + [s[0].sentinel for s in busy])
            for slot in busy:
                proc, conn, job_id = slot
                drained = False  # every message the worker sent before it died has been read
                if conn in ready:
                    try:
                        while conn.poll():
                            msg = conn.recv()
                            if msg[0] == "done":
                                slot[2] = None
                                self._feed(slot, pending, jobs_of, remaining)
                                break
                            remaining[msg[1]].discard(msg[2])
                            yield msg
                    except (EOFError, OSError):
                        drained = True  # the worker died; its sentinel says so below
                # A dead worker's pipe stays readable (at end of file), so poll() alone cannot
                # say that nothing is left to read: the end of file read above can.
                if slot[2] is not None and proc.sentinel in ready and (drained or not conn.poll()):
                    proc.join()
                    for k in sorted(remaining.get(slot[2], ())):
                        yield ("lost", slot[2], k, proc.exitcode)
                    remaining.pop(slot[2], None)
                    conn.close()
                    fresh = self._start_worker()
                    slot[:] = fresh
                    self._feed(slot, pending, jobs_of, remaining)

    def _feed(self, slot, pending, jobs_of, remaining) -> None:
        if not pending:
            return
        job_id, items = pending.popleft()
        items = list(items)
        jobs_of[job_id] = items
        remaining[job_id] = set(range(len(items)))
        slot[1].send((job_id, items))
        slot[2] = job_id

    def close(self, kill: bool = True) -> None:
        """End every worker: at once (SIGKILL) with ``kill``, else ask them to exit."""
        for proc, conn, _ in self.procs:
            try:
                if kill:
                    proc.kill()
                else:
                    conn.send(None)
            except (OSError, ValueError):
                pass
        for proc, conn, _ in self.procs:
            proc.join(2.0)
            if proc.is_alive():
                proc.kill()
                proc.join()
            conn.close()
        self.procs = []

    def __enter__(self) -> "WorkerPool":
        return self

    def __exit__(self, exc_type, exc, tb) -> bool:
        self.close(kill=exc_type is not None)
        return False


def ordered(events: Iterator[tuple], sizes: list[int]) -> Iterator[Any]:
    """The results of :meth:`WorkerPool.run` in job order (element order within a job), for
    callers that need them in sequence (the video). An ``error`` or ``lost`` event raises
    ``RuntimeError`` naming it."""
    buffered: dict[tuple[int, int], Any] = {}
    want = [(j, k) for j, n in enumerate(sizes) for k in range(n)]
    i = 0
    for ev in events:
        if ev[0] == "error":
            raise RuntimeError(f"a worker raised {ev[3]}")
        if ev[0] == "lost":
            raise RuntimeError(f"a worker process died (exit status {ev[3]})")
        buffered[(ev[1], ev[2])] = ev[3]
        while i < len(want) and want[i] in buffered:
            yield buffered.pop(want[i])
            i += 1
