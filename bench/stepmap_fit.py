"""Identify the cadence walker's own step-to-step map (docs/sim-mujoco.md, Physics, session 7).

``python -m bench.stepmap_fit run straight --probe 0.03 --out build/stepmap/straight.json``
walks a short scenario with :func:`sim.physics.cadence.simulate_cadence` (the ``Cadence``
fields given by ``--cadence "k=v;k=v"``, and ``--map FILE`` for ``step_map``) and writes its
metrics and touch-downs; ``python -m bench.stepmap_fit fit A.json B.json --out map.json``
fits :func:`sim.physics.stepmap.fit_step_map` over their step pairs and prints the fit with
its standard errors, residuals and ALIP's map for comparison.
"""

from __future__ import annotations

import argparse
import ast
import json
import math
import sys


def _cadence(text: str, map_file: str | None):
    from sim.physics.cadence import Cadence
    from sim.physics.stepmap import from_json

    kw = {}
    for item in filter(None, (s.strip() for s in text.split(";"))):
        k, _, v = item.partition("=")
        kw[k.strip()] = ast.literal_eval(v.strip())
    if map_file:
        with open(map_file) as fh:
            kw["step_map"] = from_json(json.load(fh))
    return Cadence(**kw)


def run(args) -> int:
    from gaitkeeper.fileio import write_text
    from sim.physics import scenarios
    from sim.physics.cadence import simulate_cadence

    from sim.menagerie import cassie_model_path
    from sim.world import build_world

    terrain, plan, _ = scenarios.build(args.scenario, short=True)
    world = build_world(terrain, cassie_model_path(download=False))
    res = simulate_cadence(world, plan, _cadence(args.cadence, args.map))
    m = res.metrics
    keys = ("falls", "fall", "completed", "steps_taken", "footholds_unmatched", "foothold_error_mean",
            "foothold_error_max", "com_rms_error", "heading_error_max", "width_clips", "reach_clips",
            "foothold_correction_max", "keyframes_released", "keyframes_released_next", "criteria_violations", "checked",
            "torque_saturation", "realtime_factor", "qp_failures", "collisions")
    print(json.dumps({k: m.get(k) for k in keys}, default=str))
    if args.out:
        write_text(args.out, json.dumps({"metrics": {k: m.get(k) for k in keys}, "touchdowns": res.touchdowns},
                                        default=str, sort_keys=True) + "\n")
    return 0


def fit(args) -> int:
    import numpy as np

    from gaitkeeper.fileio import write_text
    from sim.physics.stepmap import alip_axis_map, fit_step_map, merge_pairs, step_pairs, to_json

    datas = []
    for f in args.files:
        with open(f) as fh:
            datas.append(step_pairs(json.load(fh)["touchdowns"]))
        print(f"{f}: {len(datas[-1]['u'])} pairs")
    sm = fit_step_map(merge_pairs(*datas))
    w = math.sqrt(9.81 / 0.8)
    M, G, _ = alip_axis_map(0.4, w)
    print(f"ALIP (T 0.4 s, H 0.8 m): x' = {M[0,0]:.3f} x + {M[0,1]:.3f} v + {G[0]:.3f} u;"
          f"  v' = {M[1,0]:.3f} x + {M[1,1]:.3f} v + {G[1]:.3f} u  (lateral mirrored: all signs flipped)")
    for name, ax in (("sagittal", sm.sagittal), ("lateral (mirrored)", sm.lateral)):
        c, se = np.array(ax.coef), np.array(ax.stderr)
        for r, lab in enumerate(("x'", "v'")):
            terms = "  ".join(f"{c[r, j]:+.3f}(+-{se[r, j]:.3f}) {n}" for j, n in enumerate(("x", "v", "u", "e_L", "e_R")))
            print(f"{name:19s} {lab} = {terms}   rms {ax.residual_rms[r]:.4f}  R^2 {ax.r2[r]:.3f}  n {ax.n}")
    if args.out:
        write_text(args.out, json.dumps(to_json(sm), sort_keys=True, indent=1) + "\n")
    return 0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m bench.stepmap_fit", description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run", help="walk a short scenario, write its touch-downs")
    r.add_argument("scenario")
    r.add_argument("--cadence", default="", help='Cadence fields, "k=v;k=v"')
    r.add_argument("--probe", type=float, default=None)
    r.add_argument("--map", default=None, help="a fitted map (JSON) as Cadence.step_map")
    r.add_argument("--out", default=None)
    f = sub.add_parser("fit", help="fit the step-to-step map over runs' touch-downs")
    f.add_argument("files", nargs="+")
    f.add_argument("--out", default=None)
    args = ap.parse_args(argv)
    if args.cmd == "run":
        if args.probe is not None:
            args.cadence = f"{args.cadence};probe={args.probe}"
        return run(args)
    return fit(args)


if __name__ == "__main__":
    sys.exit(main())
