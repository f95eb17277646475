"""The physics branch of ``gaitkeeper sim`` (issue 12): walk the executor's plan under MuJoCo
physics, write the video, Fig. 7, Fig. 8 and ``metrics.json`` (with its ``"physics"`` section),
and fail the run on a fall, a collision or a safety-criterion violation."""

from __future__ import annotations

import json
import sys
from pathlib import Path

from gaitkeeper import fileio


def physics_sim(prog: str, args, plan, terrain, run, motion, action, out: Path) -> int:
    """Reads the parsed ``gaitkeeper sim`` arguments and the executor's plan; returns the exit
    status (1 when Cassie fell, collided, violated a criterion, or could not run)."""
    from sim.physics.run import WALKERS, run_physics
    from sim.world import ModelUnavailable

    nav_summary = run.summary()
    try:
        res = run_physics(plan, terrain, out, video=not args.no_video, progress=True,
                          walker=args.walker or WALKERS[0])
    except ModelUnavailable as exc:
        print(f"{prog}: error: Cassie: {exc}; point MENAGERIE_ROOT at a mujoco-menagerie checkout, "
              "or pass --no-cassie to skip Cassie", file=sys.stderr)
        return 1
    phys = res["physics"]
    metrics = {
        "spec": args.spec, "action_spec": action, "seed": args.seed, "obstacle": args.obstacle,
        "navigation": nav_summary, "motion": motion, "physics": phys, "walker": args.walker or WALKERS[0],
        "physics_touchdowns": res["touchdowns"],
        "files": {k: res.get(k) for k in ("video", "topdown", "trajectory")},
    }
    metrics_path = Path(out) / "metrics.json"
    fileio.write_text(metrics_path, json.dumps(metrics, indent=1, sort_keys=True, default=str) + "\n")
    for label, path in (("video", res.get("video")), ("top-down figure (Fig. 7)", res.get("topdown")),
                        ("3D figure (Fig. 8)", res.get("trajectory")), ("metrics", str(metrics_path))):
        if path:
            print(f"{label}: {path}")
    for reason in res["skipped"]:
        print(f"skipped: {reason}")
    print(f"physics: falls={phys['falls']} completed={phys['completed']} steps={phys['steps_taken']}/"
          f"{phys['steps_planned']} foothold_error_mean={phys['foothold_error_mean']:.3f} m "
          f"max={phys['foothold_error_max']:.3f} m com_rms_error={phys['com_rms_error']:.3f} m "
          f"heading_error_max={phys['heading_error_max']:.3f} rad torque_saturation={phys['torque_saturation']:.3f} "
          f"realtime_factor={phys['realtime_factor']:.2f} criteria_violations={phys['criteria_violations']}/"
          f"{phys['checked']} collisions={phys['collisions']} assist={phys['assist']}")
    if phys["fall"] is not None:
        print(f"{prog}: error: Cassie fell at t={phys['fall']['time']} s ({phys['fall']['reason']})",
              file=sys.stderr)
    bad = (nav_summary["collisions"] + nav_summary["assumption_breaks"] + motion["violations"]
           + motion["continuous_collisions"] + motion["static_contacts"] + phys["falls"] + phys["collisions"] + phys["criteria_violations"])
    missing = [r for r in res["skipped"] if not args.no_video]
    for line in missing:
        print(f"{prog}: error: {line}", file=sys.stderr)
    return 1 if bad or not phys["completed"] or missing else 0
