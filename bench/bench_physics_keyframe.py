"""Cassie under MuJoCo physics, the keyframe walker (issue 12): scenarios 1-4 in full.

Scenario 1 (stand 10 s, then a 60 N lateral push for 0.2 s) with psp's stand controller
(``sim.physics.walker.simulate``, as in bench_physics); scenarios 2 (10 m straight), 3 (90-degree
turns both ways) and 4 (stop and restart) with keyframe mode's one setting
(``sim.physics.cadence.keyframe_cadence()``: the cadence walker's own ~0.43 s steps aimed at
psp's footholds, then the stop and the stand).  Per scenario: the result (a fall is reported as
a fall, with its time; a walk that released some of psp's footholds is "not completed"), own
steps, psp's footholds unmatched (released), foothold error, CoM RMS error, Props. 2.1-2.2 on the
physical CoM state (violated of checked), torque saturation, the real-time factor and the
process CPU time.  Baseline measured in the same run: a bare ``mj_step`` loop on the same world
(the controller's cost is the ratio).  ``--quick``: the short scenarios.  Exits 1 when any
scenario falls (docs/sim-mujoco.md, Physics, session 12); skips without a Cassie model.
"""

from __future__ import annotations

import time

from bench.common import Skipped, format_table, load_text

NAMES = ("stand", "straight", "turns", "stop_restart")


def main(args) -> int:
    from bench.bench_physics import _bare_steps_per_second
    from sim.physics import scenarios
    from sim.physics.cadence import keyframe_cadence, simulate_cadence
    from sim.physics.walker import simulate
    from sim.world import ModelUnavailable, build_world

    quick = getattr(args, "quick", False)
    print(f"physics scenarios 1-4 ({'short' if quick else 'full'}; 1 psp's stand, 2-4 keyframe_cadence()), "
          f"{load_text()}")
    rows, fell = [], []
    for name in NAMES:
        terrain, plan, push = scenarios.build(name, short=quick)
        try:
            world = build_world(terrain)
        except ModelUnavailable as exc:
            raise Skipped(f"no Cassie model: {exc}")
        bare = _bare_steps_per_second(world) * world.model.opt.timestep
        cpu0 = time.process_time()
        if name == "stand":
            m = simulate(world, plan, push=push, fps=5, gait="psp").metrics
            released = "-"
        else:
            m = simulate_cadence(world, plan, keyframe_cadence(), fps=5).metrics
            released = f"{m['footholds_unmatched']} ({m['keyframes_released']})"
        cpu = time.process_time() - cpu0
        if m["falls"]:
            fell.append(name)
            status = f"FELL at {m['fall']['time']} s"
        else:
            status = "ok" if m["completed"] else "no fall, not completed"
        rows.append((name, status, f"{m['steps_taken']}/{m['steps_planned']}", released,
                     f"{m['foothold_error_mean']:.3f} / {m['foothold_error_max']:.3f}", f"{m['com_rms_error']:.3f}",
                     f"{m['criteria_violations']} of {m['checked']}", f"{m['torque_saturation']:.3f}",
                     f"{m['realtime_factor']:.2f}", f"{bare:.1f}", f"{bare / max(m['realtime_factor'], 1e-9):.1f}x",
                     f"{cpu:.1f}"))
    print(format_table(("scenario", "result", "steps (own/psp)", "unmatched (released)", "foothold mean / max [m]",
                        "CoM RMS [m]", "criteria violated", "torque sat.", "real-time", "bare mj_step real-time",
                        "control cost", "CPU [s]"), rows))
    if fell:
        print(f"physics (keyframe): {len(fell)} scenario(s) fell: {', '.join(fell)}")
    return 1 if fell else 0
