"""Many seeded episodes, on both cores or a Ray cluster, with a progress bar, a results file
that survives a kill, and a JSON summary (docs/sim.md).

``run_campaign`` maps an episode function over seeds with a process pool; ``run_recorded``
does it through an executor (``sim/executors.py``: local processes or Ray), appending each
finished episode to the results file (``sim/results.py``) and skipping seeds a resumed file
already has. Each episode returns a JSON-able dict with at least ``collisions``,
``violations``, ``assumption_breaks`` (counts) and ``goal_visits`` (a dict goal -> count); an
episode that raised is ``{"seed", "error"}``. The summary adds the totals and the last line
printed is ``episodes=N collisions=C violations=V assumption_breaks=A min_goal_visits=G
checked=K errors=E`` (K keyframe transitions re-checked by sim.recheck; ``not checked`` when an
episode ran without the motion layer: its ``checked`` is None).
"""

from __future__ import annotations

import json
import os
import sys
from typing import Callable
from gaitkeeper import fileio

REQUIRED_KEYS = ("collisions", "violations", "assumption_breaks", "goal_visits")
#: Static contacts the summary names (the records of each episode have its own first five).
STATIC_CONTACT_LINES = 10


def summarise(episodes: list[dict]) -> dict:
    """Totals over episode dicts (see the module docstring); episodes that raised count in
    ``errors`` (and ``episodes``) and nowhere else."""
    failed = [e for e in episodes if e.get("error")]
    episodes_all, episodes = episodes, [e for e in episodes if not e.get("error")]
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
        "footing_errors": sum(e.get("footing_errors", 0) for e in episodes),
        # where the first ones are (sim/clearance.py: time, part, wall, depth, step and play)
        "static_contact_details": [f"seed {e.get('seed')}: {d}" for e in episodes
                                   for d in e.get("static_contact_details", [])][:STATIC_CONTACT_LINES],
        "min_static_clearance": min(clearances) if clearances else None,
        "min_obstacle_distance": min(distances) if distances else None,
        "episodes": len(episodes_all),
        "errors": len(failed),
        "collisions": sum(e["collisions"] for e in episodes),
        "violations": sum(e["violations"] for e in episodes),
        "assumption_breaks": sum(e["assumption_breaks"] for e in episodes),
        "min_goal_visits": min_visits,
        "goals": goals,
        "checked": None if any(e.get("checked") is None for e in episodes) else sum(e["checked"] for e in episodes),
        **_recovery_totals(episodes),
        **_obstacle_totals(episodes),
    }


def _obstacle_totals(episodes: list[dict]) -> dict:
    """Per obstacle (episodes with several, ``obstacles`` of sim.navigation.NavRun.summary):
    its collisions, its closest approach [cells] and the CoM's least distance to it [m] over
    the campaign; nothing for one-obstacle episodes."""
    per = [e["obstacles"] for e in episodes if "obstacles" in e]
    if not per:
        return {}
    names = list(per[0])
    out = {}
    for n in names:
        rows = [p[n] for p in per if n in p]
        close = [r["closest_approach_cells"] for r in rows if r.get("closest_approach_cells") is not None]
        dist = [r["min_obstacle_distance"] for r in rows if r.get("min_obstacle_distance") is not None]
        out[n] = {"collisions": sum(r["collisions"] for r in rows),
                  "closest_approach_cells": min(close) if close else None,
                  "min_obstacle_distance": min(dist) if dist else None}
    return {"obstacles": out}


def _recovery_totals(episodes: list[dict]) -> dict:
    """``recovered`` and ``collisions_recovering`` totals, when the episodes followed a
    recovery strategy (sim/recovery.py); nothing otherwise."""
    if not any("recovered" in e for e in episodes):
        return {}
    return {"recovered": sum(e.get("recovered", 0) for e in episodes),
            "collisions_recovering": sum(e.get("collisions_recovering", 0) for e in episodes),
            "cannot_recover": sum(1 for e in episodes if e.get("cannot_recover"))}


def summary_line(summary: dict) -> str:
    """The campaign's last stdout line."""
    return (f"episodes={summary['episodes']} collisions={summary['collisions']} "
            f"violations={summary['violations']} assumption_breaks={summary['assumption_breaks']} "
            + (f"recovered={summary['recovered']} collisions_recovering={summary['collisions_recovering']} "
               f"cannot_recover={summary.get('cannot_recover', 0)} " if "recovered" in summary else "")
            + f"min_goal_visits={summary['min_goal_visits']} "
            + ("not checked" if summary.get("checked") is None else f"checked={summary['checked']}")
            + f" errors={summary.get('errors', 0)}")


def run_campaign(episode: Callable[[int], dict], seeds: list[int], workers: int | None = None,
                 progress: bool = True) -> list[dict]:
    """``[episode(seed) for seed in seeds]``, in seed order, on ``workers`` processes (default:
    the CPU count), with a progress bar on stderr; an episode that raised is
    ``{"seed": seed, "error": "Type: message"}``. ``episode`` must be picklable (a module-level
    function or a functools.partial of one). Workers ignore Ctrl-C and die with this process;
    an interrupt stops them at once (``sim.workers``)."""
    from sim.executors import run_local

    workers = workers or os.cpu_count() or 1
    found: dict[int, dict] = {}
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(seeds), unit="episode", file=sys.stderr, dynamic_ncols=True)
    try:
        for seed, metrics, error, _wall in run_local(episode, list(seeds), workers):
            found[seed] = {"seed": seed, "error": error} if error else metrics
            if bar:
                bar.update(1)
    finally:
        if bar:
            bar.close()
    return [found[s] for s in seeds]


def run_recorded(episode: Callable[[int], dict], seeds: list[int], results, *, executor: str = "local",
                 workers: int = 1, address: str | None = None, spec_hashes: dict | None = None,
                 progress: bool = True, batch: int | None = None) -> list[dict]:
    """Run the seeds of ``seeds`` that the :class:`sim.results.ResultsFile` ``results`` does
    not have yet on ``executor`` (``local`` or ``ray``), appending each outcome to it the moment
    it arrives; return the episode dicts of all of ``seeds`` in seed order, read back as the
    file holds them (so a resumed campaign summarises exactly like an uninterrupted one).
    A tqdm bar with the ETA counts the episodes (those already in the file included)."""
    from sim.executors import run_local, run_ray
    from sim.results import make_record

    todo = [s for s in seeds if s not in results.done]
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(seeds), initial=len(seeds) - len(todo), unit="episode", file=sys.stderr,
                   dynamic_ncols=True, desc=executor)
    try:
        if executor == "ray":
            outcomes = run_ray(episode, todo, workers, address=address, batch=batch)
        else:
            outcomes = run_local(episode, todo, workers)
        for seed, metrics, error, wall in outcomes:
            results.append(make_record(seed, results.config, spec_hashes or {}, metrics, error, wall))
            if bar:
                bar.update(1)
    finally:
        if bar:
            bar.close()
    out = []
    for s in seeds:
        rec = results.done[s]
        out.append({"seed": s, "error": rec["error"]} if rec.get("error") else rec["metrics"])
    return out


def write_summary(path, episodes: list[dict], summary: dict, config: dict) -> None:
    """Write the campaign JSON (config, summary, per-episode results), deterministic."""
    fileio.write_text(path, json.dumps({"config": config, "summary": summary, "episodes": episodes},
                                       indent=1, sort_keys=True) + "\n")
