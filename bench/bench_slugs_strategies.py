"""Campaigns of the navigation strategies made from SLUGS's options (issue 19, sim/strategies.py).

Run by ``make bench`` (``python -m bench --only slugs_strategies``). On ``specs/pickup.ltl``,
navigation layer only, the same seeds for every strategy of a comparison, all in this run:

- ``--biasForAction`` against the default strategy: steps until both goals were entered after
  the start (``steps_to_goals``; episodes that never get there are counted apart) and goal
  visits per episode, against the random and the adversarial obstacle;
- the permissive strategy with the most-clearance choice against the default: the closest
  approach of robot and obstacle (cell centres, in cells of 2.7 m), the mean distance, and
  how often the obstacle is on a cell next to the robot (per 100 steps);
- recovery against the default, against the sparse obstacle (a jump breaking assumption (b)
  every 25 steps) and the reckless one: breaks, ``recovered``, collisions (all, and
  ``collisions_recovering``: on steps where the environment kept its assumptions after a
  recovery), steps played and goal visits.

Writes ``build/bench/slugs_strategies.json`` and prints one table per comparison.
``GK_BENCH_QUICK=1``: 8 episodes per campaign instead of 40; ``GK_BENCH_COMPARE=permissive``
runs only the comparisons whose title contains that text.
"""

from __future__ import annotations

import functools
import json
import os
import statistics
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
SPEC = "specs/pickup.ltl"
STEPS = 200


def _campaign(kind: str, obstacle: str, episodes: int, files: dict) -> list[dict]:
    from sim.campaign import run_campaign
    from sim.episode import run_episode

    episode = functools.partial(run_episode, spec=SPEC, automaton=files[kind]["automaton"], obstacle=obstacle,
                                steps=STEPS, recovery=files[kind]["recovery"],
                                choose="clearance" if kind == "permissive" else None)
    return run_campaign(episode, list(range(episodes)), workers=2, progress=False)


def _mean(xs):
    return round(statistics.fmean(xs), 2) if xs else None


def _row(kind: str, obstacle: str, eps: list[dict]) -> dict:
    reached = [e["steps_to_goals"] for e in eps if e["steps_to_goals"] is not None]
    approach = [e["closest_approach_cells"] for e in eps if e["closest_approach_cells"] is not None]
    return {
        "strategy": kind, "obstacle": obstacle, "episodes": len(eps),
        "steps_to_goals_mean": _mean(reached), "steps_to_goals_median": statistics.median(reached) if reached else None,
        "never_both_goals": len(eps) - len(reached),
        "goal_visits_mean": _mean([min(e["goal_visits"].values()) for e in eps]),
        "closest_approach_min": min(approach) if approach else None,
        "closest_approach_mean": _mean(approach),
        "steps_played_mean": _mean([e["steps"] for e in eps]),
        "mean_distance": _mean([e["mean_distance_cells"] for e in eps if e["mean_distance_cells"] is not None]),
        "adjacent_steps_per_100": round(100 * sum(e["adjacent_steps"] for e in eps) / max(1, sum(e["steps"] for e in eps)), 2),
        "collisions": sum(e["collisions"] for e in eps),
        "assumption_breaks": sum(e["assumption_breaks"] for e in eps),
        "recovered": sum(e.get("recovered", 0) for e in eps) if any("recovered" in e for e in eps) else None,
        "collisions_recovering": sum(e.get("collisions_recovering", 0) for e in eps)
        if any("recovered" in e for e in eps) else None,
        "retreat_steps": sum(e.get("retreat_steps", 0) for e in eps) if any("recovered" in e for e in eps) else None,
        "cannot_recover": sum(1 for e in eps if e.get("cannot_recover")) if any("recovered" in e for e in eps) else None,
    }


COMPARISONS = {
    "bias-for-action: steps to both goals": (("default", "bias-for-action"), ("random", "adversarial"),
                                             ("steps_to_goals_mean", "steps_to_goals_median", "never_both_goals",
                                              "goal_visits_mean", "collisions")),
    "permissive, most clearance: closest approach [cells]": (("default", "permissive"), ("random", "adversarial"),
                                                             ("closest_approach_min", "mean_distance",
                                                              "adjacent_steps_per_100", "goal_visits_mean",
                                                              "collisions")),
    "recovery after assumption breaks": (("default", "recovery"), ("sparse", "reckless"),
                                         ("steps_played_mean", "assumption_breaks", "recovered", "collisions",
                                          "collisions_recovering", "retreat_steps", "cannot_recover",
                                          "goal_visits_mean")),
}


#: The option sets of the speed table: SLUGS's command-line flags.
SPEED_OPTIONS = {
    "recovery": ["--explicitStrategy", "--simpleRecovery"],
    "bias": ["--biasForAction", "--explicitStrategy"],
    "permissive": ["--extractExplicitPermissiveStrategy"],
}


def _cpu(argv: list[str], timeout: float) -> float | None:
    """CPU seconds (user + system, from wait4) of the child ``argv``; None when it ran over
    ``timeout`` seconds of wall time (it is killed)."""
    import subprocess
    import time

    proc = subprocess.Popen(argv, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + timeout
    while True:
        pid, _status, used = os.wait4(proc.pid, os.WNOHANG)
        if pid:
            proc.returncode = 0  # reaped here; keeps Popen from waiting again
            return used.ru_utime + used.ru_stime
        if time.monotonic() > deadline:
            proc.kill()
            os.wait4(proc.pid, 0)
            proc.returncode = -9
            return None
        time.sleep(0.005)


def speed(real: str | None, timeout: float = 60.0) -> list[dict]:
    """Issue 19's speed target on the light corpus (tests/slugs/test_slugs_identity.py's
    files): per option set, CPU of our run with the option against our default run
    (realizability only), our ``--explicitStrategy`` run (what ``gaitkeeper synth`` runs) and
    SLUGS with the option (when ``real`` names one), measured in this run. Prints the table
    (geometric mean and largest ratio per option), then the files outside 2x of the default,
    and returns the rows."""
    import math
    import tempfile

    from bench.common import format_table
    from tests.slugs.test_slugs_identity import OURS, light_corpus

    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        files = light_corpus(Path(tmp))
        for f in files:
            base = _cpu([str(OURS), str(f)], timeout)
            explicit = _cpu([str(OURS), "--explicitStrategy", str(f)], timeout)
            for name, flags in SPEED_OPTIONS.items():
                ours = _cpu([str(OURS), *flags, str(f)], timeout)
                theirs = _cpu([real, *flags, str(f)], timeout) if real else None
                rows.append({"file": f.name, "option": name, "default": base, "explicit": explicit, "ours": ours,
                             "slugs": theirs})
    table = []
    for name in SPEED_OPTIONS:
        mine = [r for r in rows if r["option"] == name and r["ours"] is not None and r["default"] is not None]
        vs_default = [r["ours"] / max(r["default"], 0.01) for r in mine]
        vs_slugs = [r["ours"] / max(r["slugs"], 0.01) for r in mine if r["slugs"] is not None]
        slugs_timeouts = sum(1 for r in rows if r["option"] == name and real and r["slugs"] is None)

        def gm(xs):
            return round(math.exp(sum(math.log(max(x, 1e-6)) for x in xs) / len(xs)), 2) if xs else None

        vs_explicit = [r["ours"] / max(r["explicit"], 0.01) for r in mine if r["explicit"] is not None]
        ours_timeouts = sum(1 for r in rows if r["option"] == name and r["ours"] is None)
        table.append([name, len(mine), gm(vs_default), round(max(vs_default), 1) if vs_default else None,
                      sum(1 for x in vs_default if x <= 2.0), gm(vs_explicit), sum(1 for x in vs_explicit if x <= 2.0),
                      gm(vs_slugs), round(max(vs_slugs), 2) if vs_slugs else None, slugs_timeouts, ours_timeouts])
    print(f"\nbench_slugs_strategies: speed of the options on {len(files)} light corpus files "
          f"(CPU s, ratios ours-with-option / ours-default (realizability only), / ours --explicitStrategy and / "
          f"SLUGS-with-option; times below 0.01 s floored)")
    print(format_table(["option", "files", "vs default gmean", "vs default max", "files within 2x",
                        "vs --explicitStrategy gmean", "within 2x of it", "vs SLUGS gmean", "vs SLUGS max",
                        f"SLUGS over {timeout:.0f} s", f"ours over {timeout:.0f} s"], table))
    for r in rows:  # the files outside 2x of the default, for the record
        if r["ours"] is not None and r["default"] is not None and r["ours"] > 2.0 * max(r["default"], 0.01):
            print(f"  {r['option']:10s} {r['file'][:60]:60s} default {r['default']:.2f} s, --explicitStrategy "
                  f"{r['explicit'] if r['explicit'] is None else round(r['explicit'], 2)} s, with the option {r['ours']:.2f} s"
                  f", SLUGS {r['slugs'] if r['slugs'] is None else round(r['slugs'], 2)} s")
    return rows


def main(args=None) -> int:
    os.chdir(REPO)
    from bench.common import format_table
    from sim.strategies import prepare

    if os.environ.get("GK_BENCH_COMPARE") == "speed":
        speed(os.environ.get("SLUGS") or None)
        return 0

    quick = bool(getattr(args, "quick", False)) or os.environ.get("GK_BENCH_QUICK") == "1"
    episodes = 8 if quick else 40
    only = os.environ.get("GK_BENCH_COMPARE", "")  # a substring of the comparisons' titles
    wanted = {k for title, (kinds, _, _) in COMPARISONS.items() if only in title for k in kinds}
    files = {k: prepare(SPEC, k) for k in sorted(wanted)}
    out: dict[str, list[dict]] = {}
    for title, (kinds, obstacles, columns) in COMPARISONS.items():
        if only and only not in title:
            continue
        rows = [_row(k, o, _campaign(k, o, episodes, files)) for o in obstacles for k in kinds]
        out[title] = rows
        print(f"\nbench_slugs_strategies: {title} ({SPEC}, {episodes} episodes x {STEPS} steps, seeds 0..{episodes - 1})")
        print(format_table(["obstacle", "strategy", *columns], [[r["obstacle"], r["strategy"], *(r[c] for c in columns)]
                                                               for r in rows]))
        sys.stdout.flush()
    path = REPO / "build" / "bench" / "slugs_strategies.json"
    from gaitkeeper import fileio

    old = json.loads(path.read_text()) if path.is_file() else {}
    fileio.write_text(path, json.dumps({**old, **out}, indent=1, sort_keys=True) + "\n")
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
