"""Per-tick trace of a physics scenario, for diagnosing falls (docs/sim-mujoco.md, Physics).

``python -m bench.trace_physics straight --until 2.0 --gains "apex_orbit=True;ds_direct=True"
--out build/trace.npz`` runs the short scenario through ``sim.physics.walker.simulate``'s
``trace`` hook and records per control tick: the QP's status, the stance scales and swing
foot, MuJoCo's measured normal force on each foot and the QP's planned one per contact point,
the CoM and its reference (position, velocity), the sole heights and velocities, the four
spring deflections, saturated motors, the pelvis height, the weighted task residuals, and the
four contact points.  It prints, at ``--at`` times, how far the CoM and its reference are
inside the convex hull of the contact points (negative: outside) and the hull's width.
"""

from __future__ import annotations

import argparse
import ast
import io
import sys

import numpy as np

COLS = ("t flag stance_l stance_r swing touch_l touch_r fz_l fz_r qp_fz_lt qp_fz_lh qp_fz_rt qp_fz_rh "
        "cx cy cz rx ry rz vx vy vz rvx rvy rvz sole_zl sole_zr spring_ls spring_lh spring_rs spring_rh "
        "n_sat pelvis_z res_com res_contact res_swing res_pelvis vzl vzr p0x p0y p1x p1y p2x p2y p3x p3y").split()


def _gains(text: str):
    from sim.physics.gains import Gains

    kw = {}
    for item in filter(None, (s.strip() for s in text.split(";"))):
        k, _, v = item.partition("=")
        kw[k.strip()] = ast.literal_eval(v.strip())
    return Gains(**kw)


def trace(name: str, until: float, gains):
    """(rows (n, len(COLS)), metrics or None when stopped at ``until``) of scenario ``name``."""
    import mujoco

    from sim.physics import scenarios
    from sim.physics.walker import simulate
    from sim.world import FEET, build_world

    terrain, plan, push = scenarios.build(name, short=True)
    world = build_world(terrain)
    m = world.model
    springs = [int(m.jnt_qposadr[m.joint("cassie/" + n).id])
               for n in ("left-shin", "left-heel-spring", "right-shin", "right-heel-spring")]
    rows, f6, jv = [], np.zeros(6), np.zeros((3, m.nv))

    class Stop(Exception):
        pass

    def hook(t, d, osc, ref, u):
        if t > until:
            raise Stop
        fz = dict.fromkeys(FEET, 0.0)
        for i in range(d.ncon):
            c = d.contact[i]
            for s in FEET:
                if osc.foot_geom[s] in (c.geom1, c.geom2):
                    mujoco.mj_contactForce(m, d, i, f6)
                    fz[s] += abs((c.frame.reshape(3, 3).T @ f6[:3])[2])
        z = np.concatenate([osc.last_u, osc.last_f])
        res = osc.last_TA @ z + osc.last_r0 if osc.last_TA is not None else np.zeros(osc.N_TASK)
        wr = res * np.sqrt(osc.w)
        sw = ref["swing"]
        row = [t, osc.last_flag, ref["stance"]["left"], ref["stance"]["right"],
               -1 if sw is None else FEET.index(sw[0]), ref["touching"]["left"], ref["touching"]["right"],
               fz["left"], fz["right"], *osc.last_f[2::3], *d.subtree_com[osc.pelvis], *ref["com"],
               *(osc.T[0:3] @ d.qvel), *ref["com_vel"], *[d.site_xpos[world.sole_sites[s]][2] for s in FEET],
               *d.qpos[springs], float(np.sum(np.abs(u) >= 0.999 * np.maximum(abs(osc.u_lo), abs(osc.u_hi)))),
               d.xpos[osc.pelvis][2], np.linalg.norm(wr[0:3]), np.linalg.norm(wr[6:18]), np.linalg.norm(wr[18:21]),
               np.linalg.norm(wr[3:6])]
        for s in FEET:
            mujoco.mj_jacSite(m, d, jv, None, world.sole_sites[s])
            row.append(float((jv @ d.qvel)[2]))
        for s in FEET:
            for q in osc.foot_points(d, s):
                row += [float(q[0]), float(q[1])]
        rows.append(row)

    try:
        metrics = simulate(world, plan, gains=gains, push=push, fps=5, trace=hook).metrics
    except Stop:
        metrics = None
    return np.array(rows), metrics


def hull_margins(rows: np.ndarray, times) -> list[str]:
    """At each time: the CoM's and the reference's distance inside the hull of the four contact
    points (all four, i.e. double support geometry) and the hull's least width [cm]."""
    from scipy.spatial import ConvexHull

    ix = {c: i for i, c in enumerate(COLS)}
    out = []
    for t in times:
        r = rows[int(np.argmin(np.abs(rows[:, 0] - t)))]
        pts = np.array([[r[ix[f"p{k}x"]], r[ix[f"p{k}y"]]] for k in range(4)])
        h = ConvexHull(pts)
        inside = lambda q: 100 * float(np.min(-(h.equations[:, :2] @ q + h.equations[:, 2])))  # noqa: E731
        width = 100 * min(float(np.max(np.abs(eq[:2] @ pts.T + eq[2]))) for eq in h.equations)
        out.append(f"t={r[0]:.3f} s  CoM inside by {inside(r[[ix['cx'], ix['cy']]]):+.1f} cm, reference "
                   f"{inside(r[[ix['rx'], ix['ry']]]):+.1f} cm, hull width {width:.1f} cm")
    return out


def main(argv=None) -> int:
    from gaitkeeper import fileio

    p = argparse.ArgumentParser(prog="python -m bench.trace_physics", description=__doc__.split("\n")[0])
    p.add_argument("scenario")
    p.add_argument("--until", type=float, default=3.0, help="stop at this plan time [s]")
    p.add_argument("--gains", default="", help='Gains overrides, "name=value;name=value"')
    p.add_argument("--at", default="", help="comma-separated times for the hull table")
    p.add_argument("--out", default="", help="write the trace (.npz) here")
    a = p.parse_args(argv)
    rows, metrics = trace(a.scenario, a.until, _gains(a.gains))
    print("stopped at", a.until, "s" if metrics is None else f"fall {metrics['fall']}, steps {metrics['steps_taken']}")
    if a.at:
        print("\n".join(hull_margins(rows, [float(v) for v in a.at.split(",")])))
    if a.out:
        buf = io.BytesIO()
        np.savez(buf, data=rows, cols=np.array(COLS))
        fileio.write_bytes(a.out, buf.getvalue())
    return 0


if __name__ == "__main__":
    sys.exit(main())
