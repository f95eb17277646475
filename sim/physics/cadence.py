"""Cassie walking psp's CoM path at its own cadence with ALIP foot placement (issue 12).

Why a second gait (docs/sim-mujoco.md, Physics, session 4): psp's steps last 1.1-1.5 s, and on
Cassie's line feet neither a long single support (the lateral CoM diverges as exp(omega t)) nor
a long double support (staggered line feet support the CoM only on a 5-6 cm wide strip) can be
walked.  The published Cassie gaits step every 0.4 s: 0.3 s single and 0.1 s double support
(dairlib's ALIP walking gains; Gong and Grizzle).  This walker does that:

* **timing**: single support ``T_ss``, then double support ``T_ds`` that starts when the swing
  foot really touches the ground (MuJoCo's contact, not the clock; a foot that has not landed
  ``late`` after its time keeps lowering);
* **foot placement** (:func:`sim.physics.alip.alip_foothold`): every control tick of a swing
  until ``freeze`` before its end, from the angular momentum about the real stance contact,
  predicted to the pivot switch (touch-down plus half the double support, where the weight
  moves) and chosen so the next step ends with the wanted momentum
  ``m H (v_des + k_pos (c_goal - c))`` (per heading axis) plus the periodic lateral term of a gait of width ``W``
  (``m H W omega sinh(omega T) / (2 (1 + cosh(omega T)))``, sign by the stance foot);
  ``v_des`` is psp's CoM velocity averaged over ``v_window``, ``c_psp`` psp's CoM: the robot
  follows psp's CoM path and speed, and psp's footholds are its safety envelope (the touch-downs
  are reported against them);
* **the QP** (:class:`sim.physics.osc.OSC`) tracks the CoM height only (its horizontal motion is
  the foot placement's job), the pelvis (upright, psp's heading), the swing sole on
  :func:`sim.physics.walker.swing_curve` to the ALIP target ``land_depth`` below the ground (so
  the foot meets it late in the curve, slowly) and the stance contacts; the leaving foot is
  unloaded over the first half of the double support.

Before the plan's time Cassie settles (``settle``): the CoM lowers to ``H`` and moves to
``prewidth`` inside the first stance foot, so the first single support starts near balance.
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass

import mujoco
import numpy as np

from sim.physics.alip import G, alip_foothold, angular_momentum_about
from sim.physics.gains import Gains
from sim.physics.osc import OSC
from sim.plan import MotionPlan
from sim.world import FEET, FOOT_RADIUS, World


@dataclass(frozen=True)
class Cadence:
    """Timing and foot-placement constants of the cadence walker (module docstring)."""

    T_ss: float = 0.3            # [s] single support (dairlib's ALIP gains for Cassie)
    T_ds: float = 0.1            # [s] double support
    H: float = 0.8               # [m] CoM height above the stance foot's ground (psp's pendulum)
    W: float = 0.24              # [m] nominal step width of the periodic lateral term
    k_pos: tuple = (1.0, 1.0)    # [1/s] psp's CoM position error -> wanted velocity (sagittal, lateral)
    v_window: float = 1.2        # [s] psp's CoM velocity is averaged over this window
    ds_shift: float = 0.5        # the pivot switch, as a fraction of the double support
    ds_unload: float = 0.5       # the leaving foot is unloaded over this fraction of it
    ds_floor: float = 0.6        # the landed foot's force bound starts at this fraction
    freeze: float = 0.05         # [s] before the swing's end its target stops moving
    apex: float = 0.08           # [m] swing apex above the highest ground under the path
    land_depth: float = 0.01     # [m] the swing curve ends this far below the ground
    late: float = 0.12           # [s] a swing not down by then counts as landed (reported)
    min_width: float = 0.10      # [m] lateral distance kept between the feet (no crossing)
    max_width: float = 0.45
    max_ahead: float = 0.5       # [m] sagittal reach of a step from the stance foot
    max_behind: float = 0.4
    settle: float = 2.5          # [s] standing before the plan's time
    prewidth: float = 0.07       # [m] the CoM ends the settle this far inside the first stance foot


#: The QP's gains for this gait: CoM height only, a firmer swing, the swing travelling over
#: most of its time; while settling, the CoM tracked in all three axes.
WALK_GAINS = Gains(com_w=(0.0, 0.0, 100.0), com_w_single=(0.0, 0.0, 100.0), swing_w=20.0,
                   swing_travel=(0.05, 0.9))
SETTLE_GAINS = dataclasses.replace(WALK_GAINS, com_w=(60.0, 60.0, 60.0))


def _quintic01(s: float) -> tuple[float, float]:
    """Minimum-jerk blend of ``s`` clipped to [0, 1] and its derivative."""
    s = min(max(s, 0.0), 1.0)
    return s * s * s * (10.0 + s * (-15.0 + 6.0 * s)), 30.0 * s * s * (1.0 - s) ** 2


def smoothed_velocity(times: np.ndarray, com_pos: np.ndarray, grid: np.ndarray, window: float) -> np.ndarray:
    """psp's CoM velocity (xy) averaged over ``window`` [s] centred at each ``grid`` time:
    (position(t + window/2) - position(t - window/2)) / window, from the CoM samples
    ``com_pos`` (n, 3) at ``times`` (n,), positions clamped to the plan's ends.  Returns
    (len(grid), 2)."""
    t = np.asarray(times, float)
    p = np.asarray(com_pos, float)[:, :2]
    lo = np.clip(grid - window / 2, t[0], t[-1])
    hi = np.clip(grid + window / 2, t[0], t[-1])
    pa = np.stack([np.interp(lo, t, p[:, k]) for k in range(2)], axis=1)
    pb = np.stack([np.interp(hi, t, p[:, k]) for k in range(2)], axis=1)
    return (pb - pa) / window


def simulate_cadence(world: World, plan: MotionPlan, cad: Cadence = Cadence(), *, push=None, fps: float = 30.0,
                     progress=None, trace=None):
    """Walk ``plan`` under physics with the cadence walker; returns a
    :class:`sim.physics.walker.PhysicsRun` with issue 12's metrics (``gait`` "cadence").
    ``push``, ``fps``, ``progress`` and ``trace`` as in :func:`sim.physics.walker.simulate`."""
    from sim.cassie import initial_qpos
    from sim.physics.walker import FALL_PELVIS_HEIGHT, PhysicsRun, physical_criteria, swing_curve
    from sim.plan import Foothold

    m = world.model
    d = mujoco.MjData(m)
    seqs = {f: plan.foot_sequence(f) for f in FEET}
    l0, r0 = seqs["left"][0], seqs["right"][0]
    t0, t_end = float(plan.times[0]), float(plan.times[-1])
    times = np.asarray(plan.times, float)
    heading = np.unwrap(np.array([plan.torso_yaw(float(t)) for t in times]))
    d.qpos[:] = initial_qpos(world, (np.array(l0.position) + np.array(r0.position)) / 2, float(heading[0]))
    d.qvel[:] = 0.0
    if plan.obstacle_times.size == 0:
        d.mocap_pos[world.obstacle_mocap] = [-100.0, -100.0, 0.0]
    mujoco.mj_forward(m, d)
    osc = OSC(m, world.home_qpos, SETTLE_GAINS)
    g = WALK_GAINS
    dt = m.opt.timestep
    every = g.control_every
    pelvis = world.pelvis_body
    terrain = world.terrain
    mass = float(m.body_subtreemass[pelvis])
    sole_site = world.sole_sites
    # psp's CoM and smoothed velocity on a 10 ms grid (lookups per tick, no allocation)
    step_grid = 0.01
    grid = np.arange(t0, t_end + 2.0, step_grid)
    psp_xy = np.stack([np.interp(grid, times, plan.com_pos[:, k]) for k in range(3)], axis=1)
    v_des_grid = smoothed_velocity(times, plan.com_pos, grid, cad.v_window)
    # the goal the foot placement steers to: psp's CoM averaged over the same window (its
    # lateral sway over each foot, +-8 cm, is psp's pendulum, not a path to follow)
    k_box = max(int(round(cad.v_window / step_grid)), 1)
    pad = np.concatenate([np.repeat(psp_xy[:1, :2], k_box // 2, axis=0), psp_xy[:, :2],
                          np.repeat(psp_xy[-1:, :2], k_box - k_box // 2 - 1, axis=0)])
    goal_grid = np.stack([np.convolve(pad[:, k], np.ones(k_box) / k_box, mode="valid") for k in range(2)], axis=1)
    yaw_grid = np.interp(grid, times, heading)
    yaw_rate_grid = np.gradient(yaw_grid, step_grid) if len(grid) > 1 else np.zeros_like(yaw_grid)

    def lookup(t):
        i = min(max(int((t - t0) / step_grid), 0), len(grid) - 1)
        return psp_xy[i], v_des_grid[i], float(yaw_grid[i]), goal_grid[i], float(yaw_rate_grid[i])

    # the first stance foot: the one psp does not move first
    first = min((seqs[f][1].touchdown if len(seqs[f]) > 1 else math.inf, f) for f in FEET)[1]
    stance = "right" if first == "left" else "left"
    swing_foot = first
    phase = "settle"
    t_phase = -cad.settle
    com0 = d.subtree_com[pelvis].copy()
    sw_start = sw_target = None
    sw_apex = 0.0
    t_start_sim = t0 - cad.settle
    n_steps = int(math.ceil((t_end - t0 + cad.settle + 1.5) / dt))
    jv = np.zeros((3, m.nv))
    touchdowns: list = []
    fall = None
    collisions, non_foot = [], 0
    foot_geoms = set(osc.foot_geom.values())
    obstacle_geoms = world.static_obstacle_geoms | world.mobile_obstacle_geoms
    cassie_geoms, terrain_geoms = world.cassie_geoms, world.terrain_geoms
    have_obstacle = plan.obstacle_times.size > 0
    sat_lim = np.maximum(np.abs(osc.u_lo), np.abs(osc.u_hi)) * 0.999
    sat = ticks = n_err = 0
    sq_err = head_max = 0.0
    apex_states: dict = {}
    fr_t, fr_q, fr_m, fr_c, fr_cp = [], [], [], [], []
    next_frame = t0
    ref_com = np.zeros(3)
    ref_vel = np.zeros(3)
    zero3 = np.zeros(3)
    started = time.perf_counter()
    stance_fh = None
    for step in range(n_steps):
        t = t_start_sim + step * dt
        if step % every:
            mujoco.mj_step(m, d)
            continue
        mujoco.mj_step1(m, d)
        if have_obstacle:
            d.mocap_pos[world.obstacle_mocap, :2] = plan.obstacle_at(t)
        if push is not None and push.start <= t < push.start + push.duration:
            d.xfrc_applied[pelvis, :3] = push.force
        else:
            d.xfrc_applied[pelvis, :3] = 0.0
        real = osc.touching(d)
        touching = dict(real)
        for f in FEET:
            if not touching[f]:
                sp = d.site_xpos[sole_site[f]]
                touching[f] = sp[2] - FOOT_RADIUS - terrain.height_at(sp[0], sp[1]) < g.touch_gap
        com = d.subtree_com[pelvis]
        psp_c, v_des, yaw_ref, goal, yaw_rate = lookup(t)
        st = {"left": 1.0, "right": 1.0}
        sw = None
        sp_st = d.site_xpos[sole_site[stance]]
        ground = terrain.height_at(sp_st[0], sp_st[1])
        if phase == "settle":
            ls, rs = d.site_xpos[sole_site["left"]], d.site_xpos[sole_site["right"]]
            mid = 0.5 * (ls + rs)
            tau = t - t_start_sim
            s1, ds1 = _quintic01(tau / 0.8)
            tgt = np.array([mid[0], mid[1], ground + cad.H])
            ref_com[:] = com0 + (tgt - com0) * s1
            ref_vel[:] = (tgt - com0) * ds1 / 0.8
            s2, ds2 = _quintic01((tau - 1.0) / (cad.settle - 1.2))
            inward = mid[:2] - sp_st[:2]
            inward /= max(float(np.hypot(*inward)), 1e-9)
            shift = (sp_st[:2] + cad.prewidth * inward) - mid[:2]
            ref_com[:2] += shift * s2
            ref_vel[:2] += shift * ds2 / (cad.settle - 1.2)
            if t >= t0:
                phase, t_phase = "ss", t
                osc.g = g
                sw_start = d.site_xpos[sole_site[swing_foot]].copy()
                sw_target = None
                stance_fh = Foothold((float(sp_st[0]), float(sp_st[1]), ground), yaw_ref, stance, t, math.inf)
        if phase != "settle":
            ref_com[0], ref_com[1], ref_com[2] = com[0], com[1], ground + cad.H
            mujoco.mj_jacSubtreeCom(m, d, jv, pelvis)
            v = jv @ d.qvel
            ref_vel[0], ref_vel[1], ref_vel[2] = v[0], v[1], 0.0
        if phase == "ss":
            tau = (t - t_phase) / cad.T_ss
            t_left = cad.T_ss - (t - t_phase)
            if sw_target is None or t_left > cad.freeze:
                mujoco.mj_subtreeVel(m, d)
                contact = np.array([sp_st[0], sp_st[1], sp_st[2] - FOOT_RADIUS])
                h = max(float(com[2] - contact[2]), 0.3)
                w = math.sqrt(G / h)
                L = angular_momentum_about(contact, com, d.subtree_linvel[pelvis], d.subtree_angmom[pelvis], mass)
                tn = cad.T_ss + cad.T_ds
                lat = 0.5 * mass * h * cad.W * w * math.sinh(w * tn) / (1.0 + math.cosh(w * tn))
                nl = np.array([-math.sin(yaw_ref), math.cos(yaw_ref)])
                sgn = 1.0 if swing_foot == "right" else -1.0  # next stance right: it ends moving left
                fw0 = np.array([math.cos(yaw_ref), math.sin(yaw_ref)])
                err = goal - com[:2]
                v_fb = cad.k_pos[0] * float(err @ fw0) * fw0 + cad.k_pos[1] * float(err @ nl) * nl
                L_des = mass * h * (v_des + v_fb) + sgn * lat * nl
                shift_t = cad.T_ds * cad.ds_shift
                p_rel = alip_foothold(com[:2] - contact[:2], L, max(t_left, 0.0) + shift_t, tn - shift_t, L_des,
                                      w, mass, h)
                # within reach, no crossing (heading frame)
                fw = np.array([math.cos(yaw_ref), math.sin(yaw_ref)])
                side = 1.0 if swing_foot == "left" else -1.0
                s_sag = float(np.clip(p_rel @ fw, -cad.max_behind, cad.max_ahead))
                s_lat = float(np.clip(side * (p_rel @ nl), cad.min_width, cad.max_width))
                xy = contact[:2] + s_sag * fw + side * s_lat * nl
                z = terrain.height_at(xy[0], xy[1])
                if sw_target is None:
                    sw_apex = max(z, ground, terrain.height_at(*(0.5 * (xy + sw_start[:2])))) + cad.apex
                sw_target = np.array([xy[0], xy[1], z])
            a = np.array([sw_start[0], sw_start[1], sw_start[2] - FOOT_RADIUS])
            b = sw_target.copy()
            b[2] -= cad.land_depth
            p, vv, acc, _ = swing_curve(a, b, sw_apex, min(max(tau, 0.0), 1.0), cad.T_ss, g)
            p[2] += FOOT_RADIUS
            if tau > 1.0:
                p[2] -= 0.3 * (t - t_phase - cad.T_ss)
                vv, acc = np.array([0.0, 0.0, -0.3]), zero3
            st = {stance: 1.0, swing_foot: 0.0}
            sw = (swing_foot, p, vv, acc, yaw_ref)
            if (tau >= 0.6 and real[swing_foot]) or t - t_phase > cad.T_ss + cad.late:
                sole = d.site_xpos[sole_site[swing_foot]]
                touchdowns.append({"foot": swing_foot, "time": round(t, 4),
                                   "actual": [round(float(x), 4) for x in sole[:2]],
                                   "target": [round(float(x), 4) for x in sw_target[:2]],
                                   "late": bool(not real[swing_foot])})
                phase, t_phase, sw = "ds", t, None
        if phase == "ds":
            s = (t - t_phase) / cad.T_ds
            st = {swing_foot: min(1.0, cad.ds_floor + (1.0 - cad.ds_floor) * s / 0.3),
                  stance: max(1.0 - s / cad.ds_unload, 0.05)}
            if s >= 1.0:
                stance, swing_foot = swing_foot, stance
                sp_st = d.site_xpos[sole_site[stance]]
                stance_fh = Foothold((float(sp_st[0]), float(sp_st[1]), terrain.height_at(sp_st[0], sp_st[1])),
                                     yaw_ref, stance, t, math.inf)
                phase, t_phase = "ss", t
                sw_start = d.site_xpos[sole_site[swing_foot]].copy()
                sw_target = None
                st = {stance: 1.0, swing_foot: 0.0}
        ref = {"com": ref_com, "com_vel": ref_vel, "com_acc": zero3, "yaw": yaw_ref,
               "yaw_rate": yaw_rate if phase != "settle" else 0.0, "stance": st, "swing": sw, "touching": touching}
        u = osc.solve(d, ref)
        if trace is not None:
            trace(t, d, osc, ref, u)
        d.ctrl[:] = u
        mujoco.mj_step2(m, d)
        ticks += 1
        if np.any(np.abs(u) >= sat_lim):
            sat += 1
        com = d.subtree_com[pelvis]
        if t >= t0:
            e = com - psp_c
            sq_err += float(e @ e)
            n_err += 1
            yaw_p = math.atan2(d.xmat[pelvis][3], d.xmat[pelvis][0])
            head_max = max(head_max, abs(math.remainder(yaw_p - yaw_ref, 2 * math.pi)))
            if phase == "ss" and stance_fh is not None:
                key = (stance_fh.foot, stance_fh.touchdown)
                cy, sy = math.cos(stance_fh.yaw), math.sin(stance_fh.yaw)
                rel = com[:2] - np.array(stance_fh.position[:2])
                sag = rel[0] * cy + rel[1] * sy
                prev = apex_states.get(key)
                if prev is None:
                    apex_states[key] = {"sag": sag, "state": None}
                elif prev["state"] is None and prev["sag"] < 0.0 <= sag:
                    mujoco.mj_jacSubtreeCom(m, d, jv, pelvis)
                    vc = jv @ d.qvel
                    prev["state"] = (t, float(vc[0] * cy + vc[1] * sy), float(-rel[0] * sy + rel[1] * cy), stance_fh)
                else:
                    prev["sag"] = sag
        pz = d.xpos[pelvis][2] - terrain.height_at(d.xpos[pelvis][0], d.xpos[pelvis][1])
        if pz < FALL_PELVIS_HEIGHT and fall is None:
            fall = {"time": round(t, 3), "reason": f"pelvis {pz:.3f} m above the terrain"}
        for i in range(d.ncon):
            c = d.contact[i]
            g1, g2 = int(c.geom1), int(c.geom2)
            if (g1 in obstacle_geoms and g2 in cassie_geoms) or (g2 in obstacle_geoms and g1 in cassie_geoms):
                collisions.append(round(t, 3))
            elif ((g1 in terrain_geoms and g2 in cassie_geoms and g2 not in foot_geoms)
                  or (g2 in terrain_geoms and g1 in cassie_geoms and g1 not in foot_geoms)):
                non_foot += 1
                if fall is None:
                    gg = g1 if g2 in terrain_geoms else g2
                    fall = {"time": round(t, 3),
                            "reason": f"non-foot geom {gg} of {m.body(m.geom_bodyid[gg]).name} on the terrain"}
        if t >= next_frame:
            fr_t.append(t)
            fr_q.append(d.qpos.copy())
            fr_m.append(d.mocap_pos[world.obstacle_mocap].copy())
            fr_c.append(com.copy())
            fr_cp.append(np.asarray(psp_c).copy())
            next_frame += 1.0 / fps
        if progress is not None and ticks % 2000 == 0:
            progress(min(max(t - t0, 0.0), t_end - t0), t_end - t0)
        if fall is not None:
            break
    wall = time.perf_counter() - started
    sim_time = (step + 1) * dt
    # each planned foothold against the same foot's touch-down nearest to it within one psp
    # step of its planned time (the cadence walker takes about three steps per psp step)
    errs = []
    for f in FEET:
        for fh in seqs[f][1:]:
            cands = [td for td in touchdowns if td["foot"] == f and abs(td["time"] - fh.touchdown) <= 1.5]
            if cands:
                errs.append(min(math.hypot(td["actual"][0] - fh.position[0], td["actual"][1] - fh.position[1])
                                for td in cands))
            else:
                errs.append(math.inf)
    finite = [e for e in errs if math.isfinite(e)]
    checked, violations, details = physical_criteria(apex_states, seqs, math.sqrt(G / cad.H))
    walked = fall is None and t >= t_end
    metrics = {
        "gait": "cadence",
        "falls": 0 if fall is None else 1,
        "fall": fall,
        "completed": bool(walked and len(finite) == len(errs)),
        "steps_planned": len(errs),
        "steps_taken": len(touchdowns),
        "foothold_error_mean": float(np.mean(finite)) if finite else 0.0,
        "foothold_error_max": float(np.max(finite)) if finite else 0.0,
        "footholds_unmatched": len(errs) - len(finite),
        "foothold_correction_max": None,
        "foothold_correction_bound": None,
        "late_touchdowns": sum(td["late"] for td in touchdowns),
        "com_rms_error": math.sqrt(sq_err / n_err) if n_err else 0.0,
        "heading_error_max": head_max,
        "torque_saturation": sat / max(ticks, 1),
        "realtime_factor": sim_time / wall if wall > 0 else 0.0,
        "wall_s": wall,
        "sim_time_s": sim_time,
        "assist": "none",
        "push": None if push is None else {"start": push.start, "duration": push.duration, "force": list(push.force)},
        "collisions": len(set(collisions)),
        "non_foot_contacts": non_foot,
        "qp_failures": osc.failures,
        "criteria_violations": violations,
        "criteria_violation_details": details[:10],
        "checked": checked,
        "control_rate_hz": 1.0 / (dt * every),
    }
    return PhysicsRun(metrics, np.array(fr_t), np.array(fr_q), np.array(fr_m), np.array(fr_c), np.array(fr_cp),
                      touchdowns)
