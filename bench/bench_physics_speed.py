"""The physics controller's per-tick cost against a baseline revision, on the same input (issue 12).

Scenarios 1-4 short (``sim.physics.scenarios``; 1 with psp's stand controller, 2-4 with
``keyframe_cadence()``, as ``bench_physics_keyframe``) are walked twice, back to back, each in
its own child process: by this tree and by the baseline revision ``GK_PHYSICS_BASELINE``
(default :data:`BASELINE`, the tree before session 13's speed work; ``git archive`` into a
temporary directory).  Per scenario and tree: the CPU time of the walk (user + sys,
``time.process_time``), its real-time factor, and the same-run ratio to a bare ``mj_step`` loop
of the same model measured in the same child (``realtime_factor / bare``: 1 would be a free
controller), and the trajectory digest: SHA-256 over qpos and the motor commands at every
control tick (the ``trace`` hook), the touch-downs and the metrics (less the wall-clock ones).
The ratio of the two CPU times is the speed-up on the same input.  Exits 1 when a digest
differs: the speed work is meant to leave the numerics bit-identical, so compare against a
revision with the same walking rules (set ``GK_PHYSICS_BASELINE`` when those have changed).
Skips without a Cassie model or without git.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

from bench.common import REPO, Skipped, format_table, load_text, run_measured

#: The revision before session 13's speed work (speed13): the default baseline.
BASELINE = "5ff8187"
NAMES = ("stand", "straight", "turns", "stop_restart")

# Run in the child, with the tree to measure first on sys.path: one scenario, one JSON line.
_CHILD = r"""
import hashlib, json, sys, time
import mujoco
from sim.physics import scenarios
from sim.physics.cadence import keyframe_cadence, simulate_cadence
from sim.physics.walker import simulate
from sim.world import ModelUnavailable, build_world

name = sys.argv[1]
terrain, plan, push = scenarios.build(name, short=True)
try:
    world = build_world(terrain)
except ModelUnavailable as exc:
    print(json.dumps({"skip": str(exc)}))
    sys.exit(0)


def bare(seconds=2.0):
    # bench_physics's bare loop, spelt out here: this script runs against the baseline
    # revision's tree too, which need not have that helper (or the same one)
    d = mujoco.MjData(world.model)
    d.qpos[:] = world.home_qpos
    n = int(seconds / world.model.opt.timestep)
    start = time.perf_counter()
    for _ in range(n):
        mujoco.mj_step(world.model, d)
    return n * world.model.opt.timestep / (time.perf_counter() - start)


h = hashlib.sha256()


def trace(t, d, osc, ref, u):
    h.update(d.qpos.tobytes())
    h.update(u.tobytes())


b0 = bare()
cpu = time.process_time()
if name == "stand":
    run = simulate(world, plan, push=push, fps=5, gait="psp", trace=trace)
else:
    run = simulate_cadence(world, plan, keyframe_cadence(), fps=5, trace=trace)
cpu = time.process_time() - cpu
b1 = bare()
m = dict(run.metrics)
rtf = m.pop("realtime_factor")
m.pop("wall_s")
h.update(json.dumps(m, sort_keys=True, default=str).encode())
h.update(json.dumps(run.touchdowns, sort_keys=True, default=str).encode())
print(json.dumps({"digest": h.hexdigest(), "cpu": cpu, "rtf": rtf, "bare": 0.5 * (b0 + b1),
                  "sim": m["sim_time_s"], "falls": m["falls"]}))
"""


def _walk(tree: Path, name: str) -> dict:
    """One scenario walked by the sources in ``tree`` (a child process): the JSON it printed."""
    env = dict(os.environ, PYTHONPATH=str(tree))
    res = run_measured([sys.executable, "-c", _CHILD, name], own_group=False, cwd=str(tree), env=env)
    if res.returncode != 0:
        raise RuntimeError(f"{name} in {tree}: exit {res.returncode}: {res.stderr[-400:]}")
    return json.loads(res.stdout.strip().splitlines()[-1])


def main(args) -> int:
    rev = os.environ.get("GK_PHYSICS_BASELINE") or BASELINE
    with tempfile.TemporaryDirectory(prefix="gk-physics-baseline-") as tmp:
        base = Path(tmp)
        try:
            archive = subprocess.run(["git", "-C", str(REPO), "archive", rev], capture_output=True, check=True).stdout
        except (OSError, subprocess.CalledProcessError) as exc:
            raise Skipped(f"no baseline revision {rev}: {exc}")
        subprocess.run(["tar", "-x", "-C", str(base)], input=archive, check=True)
        print(f"physics per-tick cost: this tree against {rev} on scenarios 1-4 short, {load_text()}")
        rows, differ = [], []
        for name in NAMES:
            old = _walk(base, name)
            if "skip" in old:
                raise Skipped(f"no Cassie model: {old['skip']}")
            new = _walk(REPO, name)
            same = old["digest"] == new["digest"]
            if not same:
                differ.append(name)
            rows.append((name, f"{new['sim']:.2f}", f"{old['cpu']:.1f}", f"{new['cpu']:.1f}",
                         f"{old['cpu'] / new['cpu']:.2f}x", f"{old['rtf']:.2f} / {old['rtf'] / old['bare']:.3f}",
                         f"{new['rtf']:.2f} / {new['rtf'] / new['bare']:.3f}", "equal" if same else "DIFFERS"))
        print(format_table(("scenario", "sim [s]", f"CPU {rev} [s]", "CPU now [s]", "speed-up (CPU)",
                            f"{rev}: real-time / to bare", "now: real-time / to bare", "digest"), rows))
        print(f"({load_text()} at the end)")
    if differ:
        print(f"physics_speed: the trajectory digest differs from {rev} in: {', '.join(differ)}")
    return 1 if differ else 0
