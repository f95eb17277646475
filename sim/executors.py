"""Where a campaign's episodes run: processes on this machine, or tasks on a Ray cluster.

Both executors take an episode function (``seed -> dict``, picklable) and the seeds to run, and
yield one *outcome* per seed as soon as it is known: ``(seed, metrics or None, error or None,
wall seconds)``. An episode that raises is an outcome with its error (``Type: message``), and
the campaign goes on. The order of outcomes depends on timing; campaigns sort by seed, so the
summary is the same whatever the executor (docs/sim.md, "Campaigns on a cluster").

* ``local`` (:func:`run_local`): :class:`sim.workers.WorkerPool` processes, seeds sent in
  batches and results streamed back one by one. A worker that dies (killed, out of memory) ends
  its unfinished episodes with an error naming its exit status.
* ``ray`` (:func:`run_ray`): each batch of seeds is one Ray task (short kinematic episodes
  would otherwise spend more time in Ray's scheduling than in the episode: docs/bench.md,
  "Campaigns: local against Ray"). A task whose worker dies is run again by Ray
  (``max_retries``); one that still fails ends its episodes with the error. Without an
  address Ray starts a local cluster of ``workers`` CPUs and stops it at the end; with one
  (``auto``, ``ray://host:port``) it joins that cluster.
"""

from __future__ import annotations

import math
import time
from typing import Callable, Iterator

#: Ray re-runs a task whose worker process died this many times before giving up.
RAY_TASK_RETRIES = 3


def _one(episode: Callable[[int], dict], seed: int) -> tuple:
    """Run one episode; ``(seed, metrics, error, wall seconds)``, never raising."""
    start = time.perf_counter()
    try:
        metrics = episode(seed)
    except Exception as exc:  # noqa: BLE001 - an episode that raises is recorded, not fatal
        first = (str(exc).strip().splitlines() or [""])[0]
        return seed, None, f"{type(exc).__name__}: {first}".rstrip(": "), time.perf_counter() - start
    return seed, metrics, None, time.perf_counter() - start


def batches(seeds: list[int], workers: int, per_worker: int = 50, largest: int | None = None) -> list[list[int]]:
    """``seeds`` cut into about ``workers * per_worker`` consecutive batches (at most
    ``largest`` seeds each), so the last batches are short and every worker finishes at about
    the same time."""
    if not seeds:
        return []
    size = max(1, math.ceil(len(seeds) / (max(1, workers) * per_worker)))
    if largest is not None:
        size = min(size, largest)
    return [seeds[i:i + size] for i in range(0, len(seeds), size)]


class _Episode:
    """Picklable ``seed -> outcome`` wrapper of an episode function (for the workers)."""

    def __init__(self, episode):
        self.episode = episode

    def __call__(self, seed):
        return _one(self.episode, seed)


def run_local(episode: Callable[[int], dict], seeds: list[int], workers: int) -> Iterator[tuple]:
    """The outcomes of ``seeds`` on ``workers`` processes (in this process when 1)."""
    if workers <= 1:
        for s in seeds:
            yield _one(episode, s)
        return
    from sim.workers import WorkerPool

    jobs = batches(seeds, workers)
    with WorkerPool(_Episode(episode), workers) as pool:
        for event in pool.run(jobs):
            kind, job, k = event[0], event[1], event[2]
            if kind == "item":
                yield event[3]
            elif kind == "error":  # _Episode does not raise; a failure of the wrapper itself
                yield jobs[job][k], None, event[3], 0.0
            else:  # "lost": the worker process died
                yield jobs[job][k], None, f"WorkerDied: the worker process ended with status {event[3]}", 0.0


def _ray_batch(episode, seeds):
    return [_one(episode, s) for s in seeds]


def ray_available() -> bool:
    try:
        import ray  # noqa: F401
    except ImportError:
        return False
    return True


def run_ray(episode: Callable[[int], dict], seeds: list[int], workers: int, address: str | None = None,
            batch: int | None = None) -> Iterator[tuple]:
    """The outcomes of ``seeds`` as Ray tasks of ``batch`` seeds (default: about 50 tasks per
    CPU of the cluster). Uses the Ray session already initialised in this process if there is
    one; otherwise joins ``address`` or starts a local cluster of ``workers`` CPUs, and shuts
    down what it started when done or interrupted."""
    import ray

    started = False
    if not ray.is_initialized():
        kwargs = {"address": address} if address else {"num_cpus": max(1, workers)}
        ray.init(include_dashboard=False, log_to_driver=False, configure_logging=False, **kwargs)
        started = True
    pending = []
    try:
        cpus = int(ray.cluster_resources().get("CPU", workers) or workers)
        jobs = [seeds[i:i + batch] for i in range(0, len(seeds), batch)] if batch else batches(seeds, cpus, 50)
        task = ray.remote(max_retries=RAY_TASK_RETRIES, retry_exceptions=False)(_ray_batch)
        episode_ref = ray.put(episode)
        owner = {}
        for job in jobs:
            ref = task.remote(episode_ref, job)
            owner[ref] = job
            pending.append(ref)
        while pending:
            done, pending = ray.wait(pending, num_returns=1)
            ref = done[0]
            try:
                outcomes = ray.get(ref)
            except Exception as exc:  # noqa: BLE001 - the task failed after its retries
                first = (str(exc).strip().splitlines() or [""])[0]
                outcomes = [(s, None, f"{type(exc).__name__}: {first}", 0.0) for s in owner[ref]]
            yield from (tuple(o) for o in outcomes)
    finally:
        for ref in pending:
            try:
                ray.cancel(ref, force=True)
            except Exception:  # noqa: BLE001 - best effort on the way out
                pass
        if started:
            ray.shutdown()
