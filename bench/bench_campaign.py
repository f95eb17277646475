"""campaigns: the default kinematic campaign on local processes against Ray tasks (local Ray).

Workload: ``N`` episodes (1,000; ``--quick``: 200) of the default campaign -- ``specs/pickup.ltl``
with the motion layer (``specs/action.ltl``), adversarial obstacle, 200 navigation steps --
recorded through ``sim.campaign.run_recorded`` into a scratch results file, on 2 workers:

* baseline, measured in the same run: ``--executor local`` (``sim.workers`` processes), run
  before and after Ray (the machine is shared: the mean of the two is the baseline, and their
  difference shows how much the load drifted);
* ``--executor ray`` on a local Ray cluster of 2 CPUs started here; the cluster's start-up
  is timed apart and the campaign is timed from its first task to its last result, so the
  ratio is Ray's per-task overhead (batched seeds, ``sim.executors.batches``).

Besides wall time, each run's CPU seconds are counted: this process and every process it
started (local: the workers, reaped at the end; Ray: its workers and daemons, read from
``/proc`` before the cluster stops). On a shared machine the wall times of two runs depend on
what else runs (docs/bench.md, "Campaigns: local against Ray"); the CPU seconds an executor
spends on the same episodes do not, so the CPU ratio is Ray's overhead whatever the load.

Both runs must give the same summary; the module fails (exit 1) when they differ, when Ray's
CPU overhead is above 10%, or, on an idle machine (load average below 1 when the bench starts),
when its wall-time overhead is.
"""

from __future__ import annotations

import functools
import os
import tempfile
import time
from pathlib import Path

N = 1_000
QUICK_N = 200
WORKERS = 2
MAX_OVERHEAD = 0.10


def _tree_cpu_s(root: int) -> float:
    """CPU seconds (user + system) used so far by the live descendants of process ``root``
    (not ``root`` itself), from ``/proc/<pid>/stat`` (fields 14-15, utime and stime in clock
    ticks; field 4 the parent)."""
    tick = os.sysconf("SC_CLK_TCK")
    parent, cpu = {}, {}
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            text = stat.read_text()
        except OSError:  # the process ended while we read
            continue
        fields = text[text.rindex(")") + 2:].split()
        pid = int(stat.parent.name)
        parent[pid] = int(fields[1])
        cpu[pid] = (int(fields[11]) + int(fields[12])) / tick
    total = 0.0
    for pid in cpu:
        p = parent.get(pid)
        while p is not None and p != root and p > 1:
            p = parent.get(p)
        if p == root and pid != root:
            total += cpu[pid]
    return total


def _own_cpu_s() -> float:
    """CPU seconds of this process and of its reaped children so far."""
    t = os.times()
    return t.user + t.system + t.children_user + t.children_system


def main(args) -> int:
    from bench.common import Skipped, load_text
    from sim.automata_io import automaton_path, ensure_automaton
    from sim.campaign import run_recorded, summarise, summary_line
    from sim.episode import run_episode
    from sim.executors import ray_available
    from sim.results import ResultsFile

    if not ray_available():
        raise Skipped("Ray is not installed (pip install 'gaitkeeper[cluster]')")
    import ray

    start_load = os.getloadavg()[0]
    n = QUICK_N if args.quick else N
    spec, action = "specs/pickup.ltl", "specs/action.ltl"
    ensure_automaton(spec, quiet=True)
    ensure_automaton(action, quiet=True)
    episode = functools.partial(run_episode, spec=os.path.abspath(spec),
                                automaton=os.path.abspath(automaton_path(spec)), obstacle="adversarial",
                                steps=200, action_spec=os.path.abspath(action))
    seeds = list(range(n))
    config = {"bench": "campaign", "n": n}
    print(f"{n} episodes (pickup + action, adversarial, 200 steps), {WORKERS} workers; {load_text()}")
    with tempfile.TemporaryDirectory() as tmp:
        def local_run(name):
            t0, c0 = time.perf_counter(), _own_cpu_s()
            with ResultsFile(Path(tmp) / f"{name}.jsonl", config, resume=False) as res:
                episodes = run_recorded(episode, seeds, res, executor="local", workers=WORKERS, progress=False)
            return episodes, time.perf_counter() - t0, _own_cpu_s() - c0

        local, before_s, before_cpu = local_run("local1")
        me = os.getpid()
        t0, c0 = time.perf_counter(), _own_cpu_s()
        ray.init(num_cpus=WORKERS, include_dashboard=False, log_to_driver=False, configure_logging=False)
        startup_s = time.perf_counter() - t0
        try:
            t0, c1 = time.perf_counter(), _own_cpu_s() + _tree_cpu_s(me)
            with ResultsFile(Path(tmp) / "ray.jsonl", config, resume=False) as res:
                on_ray = run_recorded(episode, seeds, res, executor="ray", workers=WORKERS, progress=False)
            ray_s = time.perf_counter() - t0
            c2 = _own_cpu_s() + _tree_cpu_s(me)
        finally:
            ray.shutdown()
        ray_cpu, startup_cpu = c2 - c1, c1 - c0
        local_again, after_s, after_cpu = local_run("local2")
    local_s = (before_s + after_s) / 2
    local_cpu = (before_cpu + after_cpu) / 2
    same = local == on_ray == local_again
    overhead = ray_s / local_s - 1.0
    cpu_overhead = ray_cpu / local_cpu - 1.0
    idle = start_load < 1.0
    print("| executor | wall s | episodes/s | wall vs local | CPU s | CPU vs local |")
    print("| --- | --- | --- | --- | --- | --- |")
    print(f"| local, before Ray | {before_s:.1f} | {n / before_s:.1f} | {before_s / local_s:.2f}x | "
          f"{before_cpu:.1f} | {before_cpu / local_cpu:.2f}x |")
    print(f"| local, after Ray | {after_s:.1f} | {n / after_s:.1f} | {after_s / local_s:.2f}x | "
          f"{after_cpu:.1f} | {after_cpu / local_cpu:.2f}x |")
    print(f"| ray, campaign | {ray_s:.1f} | {n / ray_s:.1f} | {ray_s / local_s:.2f}x | "
          f"{ray_cpu:.1f} | {ray_cpu / local_cpu:.2f}x |")
    print(f"| ray, with cluster start-up | {ray_s + startup_s:.1f} | {n / (ray_s + startup_s):.1f} | "
          f"{(ray_s + startup_s) / local_s:.2f}x | {ray_cpu + startup_cpu:.1f} | "
          f"{(ray_cpu + startup_cpu) / local_cpu:.2f}x |")
    print(f"Ray cluster start-up {startup_s:.1f} s ({startup_cpu:.1f} s CPU); Ray overhead against the mean local "
          f"run: CPU {100 * cpu_overhead:+.1f}%, wall {100 * overhead:+.1f}% (limit {100 * MAX_OVERHEAD:.0f}%; "
          f"the wall limit applies {'here, the machine was idle' if idle else 'only on an idle machine: it was not'})"
          f"; summaries identical: {same}")
    print(f"summary: {summary_line(summarise(local))}")
    print(f"load after: {load_text()}")
    return 0 if same and cpu_overhead <= MAX_OVERHEAD and (overhead <= MAX_OVERHEAD or not idle) else 1
