"""Many seeded episodes, on both cores, with a progress bar and a JSON summary (docs/sim.md).

``run_campaign`` maps an episode function over seeds with a process pool. Each episode
returns a JSON-able dict with at least ``collisions``, ``violations``, ``assumption_breaks``
(counts) and ``goal_visits`` (a dict goal -> count); the summary adds the totals and the last
line printed is ``episodes=N collisions=C violations=V assumption_breaks=A min_goal_visits=G
checked=K`` (K keyframe transitions re-checked by sim.recheck; ``not checked`` when an episode
ran without the motion layer: its ``checked`` is None).
"""

from __future__ import annotations

import json
import os
import sys
from concurrent.futures import ProcessPoolExecutor
from typing import Callable
from gaitkeeper import fileio

REQUIRED_KEYS = ("collisions", "violations", "assumption_breaks", "goal_visits")


def summarise(episodes: list[dict]) -> dict:
    """Totals over episode dicts (see the module docstring)."""
    for i, e in enumerate(episodes):
        missing = [k for k in REQUIRED_KEYS if k not in e]
        if missing:
            raise ValueError(f"episode {i} lacks {', '.join(missing)}")
    goals = sorted({g for e in episodes for g in e["goal_visits"]})
    min_visits = min((e["goal_visits"].get(g, 0) for e in episodes for g in goals), default=0)
    distances = [e["min_obstacle_distance"] for e in episodes if "min_obstacle_distance" in e]
    clearances = [e["min_static_clearance"] for e in episodes if "min_static_clearance" in e]
    return {
        # per goal (its source text and line, sim/goals.py): the fewest visits in an episode
        # and in how many episodes it was reached
        "goal_min_visits": {g: min(e["goal_visits"].get(g, 0) for e in episodes) for g in goals},
        "goal_reached_episodes": {g: sum(e["goal_visits"].get(g, 0) > 0 for e in episodes) for g in goals},
        "static_contacts": sum(e.get("static_contacts", 0) for e in episodes),
        "min_static_clearance": min(clearances) if clearances else None,
        "min_obstacle_distance": min(distances) if distances else None,
        "episodes": len(episodes),
        "collisions": sum(e["collisions"] for e in episodes),
        "violations": sum(e["violations"] for e in episodes),
        "assumption_breaks": sum(e["assumption_breaks"] for e in episodes),
        "min_goal_visits": min_visits,
        "goals": goals,
        "checked": None if any(e.get("checked") is None for e in episodes) else sum(e["checked"] for e in episodes),
    }


def summary_line(summary: dict) -> str:
    """The campaign's last stdout line."""
    return (f"episodes={summary['episodes']} collisions={summary['collisions']} "
            f"violations={summary['violations']} assumption_breaks={summary['assumption_breaks']} "
            f"min_goal_visits={summary['min_goal_visits']} "
            + ("not checked" if summary.get("checked") is None else f"checked={summary['checked']}"))


def run_campaign(episode: Callable[[int], dict], seeds: list[int], workers: int | None = None,
                 progress: bool = True) -> list[dict]:
    """``[episode(seed) for seed in seeds]``, in seed order, on ``workers`` processes (default:
    the CPU count), with a progress bar on stderr. ``episode`` must be picklable (a module-level
    function or a functools.partial of one)."""
    workers = workers or os.cpu_count() or 1
    results: list[dict] = []
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(seeds), unit="episode", file=sys.stderr, dynamic_ncols=True)
    try:
        if workers == 1:
            for s in seeds:
                results.append(episode(s))
                if bar:
                    bar.update(1)
        else:
            with ProcessPoolExecutor(max_workers=workers) as pool:
                chunk = max(1, len(seeds) // (workers * 8))
                for r in pool.map(episode, seeds, chunksize=chunk):
                    results.append(r)
                    if bar:
                        bar.update(1)
    finally:
        if bar:
            bar.close()
    return results


def write_summary(path, episodes: list[dict], summary: dict, config: dict) -> None:
    """Write the campaign JSON (config, summary, per-episode results), deterministic."""
    fileio.write_text(path, json.dumps({"config": config, "summary": summary, "episodes": episodes},
                                       indent=1, sort_keys=True) + "\n")
