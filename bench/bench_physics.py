"""Cassie under MuJoCo physics (issue 12): the five scenarios in full, and the cost of control.

Scenarios (sim/physics/scenarios.py): 1 stand 10 s then a 60 N push for 0.2 s; 2 walk ~10 m
straight; 3 90-degree turns both ways; 4 stop and restart; 5 down then up four 0.1 m risers.
Per scenario: falls, steps taken of planned, foothold error, CoM RMS error, heading error,
torque saturation and the real-time factor.  Baseline measured in the same run: a bare
``mj_step`` loop on the same world (the controller's cost is the ratio).  Exits 1 when any
scenario falls or does not complete (a fall fails the run); skips without a Cassie model.
``GK_PHYSICS_GAIT=cadence`` walks scenarios 2-5 with the cadence walker (sim/physics/cadence.py)
instead of psp's step timing; ``GK_PHYSICS_GAIT=keyframe`` with the cadence walker aimed at psp's
footholds with keyframe mode's one setting (``sim.physics.cadence.keyframe_cadence``).
"""

from __future__ import annotations

import time

from bench.common import Skipped, format_table, load_text


def _bare_steps_per_second(world, seconds: float = 2.0) -> float:
    import mujoco

    d = mujoco.MjData(world.model)
    d.qpos[:] = world.home_qpos
    n = int(seconds / world.model.opt.timestep)
    start = time.perf_counter()
    for _ in range(n):
        mujoco.mj_step(world.model, d)
    return n / (time.perf_counter() - start)


def main(args) -> int:
    from sim.physics import scenarios
    from sim.physics.walker import simulate
    from sim.world import ModelUnavailable, build_world

    import os

    quick = getattr(args, "quick", False)
    gait = os.environ.get("GK_PHYSICS_GAIT", "psp")  # "cadence", "keyframe": sim/physics/cadence.py
    rows, bad = [], []
    print(f"physics scenarios ({'short' if quick else 'full'}, gait {gait}), {load_text()}")
    for name in scenarios.NAMES:
        terrain, plan, push = scenarios.build(name, short=quick)
        try:
            world = build_world(terrain)
        except ModelUnavailable as exc:
            raise Skipped(f"no Cassie model: {exc}")
        bare = _bare_steps_per_second(world) * world.model.opt.timestep  # real-time factor of bare stepping
        m = simulate(world, plan, push=push, fps=5, gait="psp" if name == "stand" else gait).metrics
        status = "ok" if m["falls"] == 0 and m["completed"] else \
            (f"FELL at {m['fall']['time']} s" if m["fall"] else "incomplete")
        if status != "ok":
            bad.append(name)
        rows.append((name, status, f"{m['steps_taken']}/{m['steps_planned']}", f"{m['foothold_error_mean']:.3f}",
                     f"{m['foothold_error_max']:.3f}", f"{m['com_rms_error']:.3f}", f"{m['heading_error_max']:.3f}",
                     f"{m['torque_saturation']:.3f}", f"{m['realtime_factor']:.2f}", f"{bare:.1f}",
                     f"{bare / max(m['realtime_factor'], 1e-9):.1f}x"))
    print(format_table(("scenario", "result", "steps", "foothold mean [m]", "foothold max [m]", "CoM RMS [m]",
                        "heading max [rad]", "torque sat.", "real-time", "bare mj_step real-time",
                        "control cost"), rows))
    if bad:
        print(f"physics: {len(bad)} scenario(s) failed: {', '.join(bad)}")
    return 1 if bad else 0
