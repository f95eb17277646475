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

Both runs must give the same summary; the module fails (exit 1) when they differ or when
Ray's overhead is above 10% of the local run's time.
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
            t0 = time.perf_counter()
            with ResultsFile(Path(tmp) / f"{name}.jsonl", config, resume=False) as res:
                episodes = run_recorded(episode, seeds, res, executor="local", workers=WORKERS, progress=False)
            return episodes, time.perf_counter() - t0

        local, before_s = local_run("local1")
        t0 = time.perf_counter()
        ray.init(num_cpus=WORKERS, include_dashboard=False, log_to_driver=False, configure_logging=False)
        startup_s = time.perf_counter() - t0
        try:
            t0 = time.perf_counter()
            with ResultsFile(Path(tmp) / "ray.jsonl", config, resume=False) as res:
                on_ray = run_recorded(episode, seeds, res, executor="ray", workers=WORKERS, progress=False)
            ray_s = time.perf_counter() - t0
        finally:
            ray.shutdown()
        local_again, after_s = local_run("local2")
    local_s = (before_s + after_s) / 2
    same = local == on_ray == local_again
    overhead = ray_s / local_s - 1.0
    print("| executor | wall s | episodes/s | vs local |")
    print("| --- | --- | --- | --- |")
    print(f"| local, before Ray | {before_s:.1f} | {n / before_s:.1f} | {before_s / local_s:.2f}x |")
    print(f"| local, after Ray | {after_s:.1f} | {n / after_s:.1f} | {after_s / local_s:.2f}x |")
    print(f"| ray, campaign | {ray_s:.1f} | {n / ray_s:.1f} | {ray_s / local_s:.2f}x |")
    print(f"| ray, with cluster start-up | {ray_s + startup_s:.1f} | {n / (ray_s + startup_s):.1f} | "
          f"{(ray_s + startup_s) / local_s:.2f}x |")
    print(f"Ray cluster start-up {startup_s:.1f} s; Ray overhead {100 * overhead:+.1f}% against the mean local run "
          f"(limit {100 * MAX_OVERHEAD:.0f}%); summaries identical: {same}")
    print(f"summary: {summary_line(summarise(local))}")
    print(f"load after: {load_text()}")
    return 0 if same and overhead <= MAX_OVERHEAD else 1
