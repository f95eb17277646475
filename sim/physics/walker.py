"""Cassie walking a :class:`~sim.plan.MotionPlan` under MuJoCo physics (issue 12).

``simulate(world, plan)`` steps MuJoCo at the model's own 0.5 ms with the model's actuators,
loops and springs (no external force, weld or changed gravity; the mobile obstacle is a
kinematic mocap body) and closes the loop with :class:`sim.physics.osc.OSC` every
``Gains.control_every`` steps (``mj_step1`` -> QP -> ``mj_step2``, the same as ``mj_step``).

Gait timing: the plan's touch-down times are kept; a foot stays down (double support) until at
most ``Gains.swing_time`` before its next planned touch-down, so the single-support phases,
where the line-footed robot has no lateral ankle torque, stay short.  The CoM reference is
psp's made reachable on line feet and recomputed at every touch-down on the real feet
(:mod:`sim.physics.reference`).  Each swing follows :func:`swing_curve` to the planned foothold
shifted by the lateral capture-point correction of :func:`placement` and a fixed outward and
forward offset, all within ``Gains.placement_bound`` (reported per step).  ``push`` (scenario 1 only) is the test disturbance: a force on the pelvis
for a time window, the test input, not an assist.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import mujoco
import numpy as np

from psp import constants as K
from sim.cassie import swing_apex
from sim.physics.gains import Gains
from sim.physics.osc import OSC
from sim.plan import Foothold, MotionPlan
from sim.world import FEET, FOOT_RADIUS, World

#: Fall: the pelvis lower than this above the terrain under it [m] (issue 12).
FALL_PELVIS_HEIGHT = 0.55


@dataclass
class Push:
    """A test disturbance: ``force`` (3,) [N] on the pelvis from ``start`` for ``duration`` [s]."""

    start: float
    duration: float
    force: tuple[float, float, float]


@dataclass
class SwingState:
    foot: str
    k: int                  # index of the target foothold in the foot's sequence
    lift: float
    touchdown: float
    start: Foothold         # where the swing began (actual sole, terrain-height z)
    planned: Foothold
    apex: float
    correction: np.ndarray = field(default_factory=lambda: np.zeros(2))
    widen: np.ndarray | None = None


@dataclass
class PhysicsRun:
    """What :func:`simulate` measured.  ``frames_t`` / ``frames_qpos`` / ``frames_mocap``:
    samples for the video; ``com`` / ``com_plan`` (F, 3) the physical and planned CoM at the
    frames; ``touchdowns``: one dict per step (foot, planned and actual xy, correction)."""

    metrics: dict
    frames_t: np.ndarray
    frames_qpos: np.ndarray
    frames_mocap: np.ndarray
    com: np.ndarray
    com_plan: np.ndarray
    touchdowns: list


@dataclass
class TickLog:
    """What :func:`safety_tick` records over a run, shared by both walkers (this module's and
    :mod:`sim.physics.cadence`): ``fall`` (None, or ``{"time", "reason"}`` of the first fall),
    ``collisions`` (times of Cassie-obstacle contacts), ``non_foot`` (ticks x contacts of a
    non-foot Cassie geom with the terrain), ``apex`` (per stance key, the CoM's sagittal
    offset and, once it has crossed the foot, its apex state ``(t, v_sagittal, d_lateral,
    foothold)`` for :func:`physical_criteria`) and the video's frames (``fr_*``)."""

    world: World
    foot_geoms: frozenset
    frame_dt: float
    next_frame: float
    fall: dict | None = None
    collisions: list = field(default_factory=list)
    non_foot: int = 0
    apex: dict = field(default_factory=dict)
    fr_t: list = field(default_factory=list)
    fr_q: list = field(default_factory=list)
    fr_m: list = field(default_factory=list)
    fr_c: list = field(default_factory=list)
    fr_cp: list = field(default_factory=list)
    obstacle_geoms: frozenset = frozenset()

    def __post_init__(self):
        self.obstacle_geoms = self.world.static_obstacle_geoms | self.world.mobile_obstacle_geoms

    def frames(self):
        """The recorded frames as arrays: (times, qpos, mocap, CoM, planned CoM)."""
        return (np.array(self.fr_t), np.array(self.fr_q), np.array(self.fr_m), np.array(self.fr_c),
                np.array(self.fr_cp))


def safety_tick(log: TickLog, d: mujoco.MjData, t: float, com: np.ndarray, com_plan, stance=(), com_vel=None):
    """The per-tick safety checks and records of both walkers, after ``mj_step2`` at time ``t``:

    * apex states: for each ``(key, foothold)`` of ``stance`` (the stance footholds whose apex
      is measured), the CoM ``com`` crossing the foot along its yaw (sagittal offset from < 0
      to >= 0) records ``(t, v_sagittal, d_lateral, foothold)`` with the velocity from
      ``com_vel()`` (called only then);
    * the fall check (issue 12): the pelvis below :data:`FALL_PELVIS_HEIGHT` above the terrain
      under it, or any contact of a non-foot Cassie geom with the terrain;
    * contacts: Cassie with a static or the mobile obstacle is a collision;
    * a video frame (qpos, obstacle, ``com``, ``com_plan``) every ``log.frame_dt``.

    Returns ``log.fall`` (None while standing)."""
    world = log.world
    m = world.model
    for key, fh in stance:
        cy, sy = math.cos(fh.yaw), math.sin(fh.yaw)
        rel = com[:2] - np.array(fh.position[:2])
        sag = rel[0] * cy + rel[1] * sy
        prev = log.apex.get(key)
        if prev is None:
            log.apex[key] = {"sag": sag, "state": None}
        elif prev["state"] is None and prev["sag"] < 0.0 <= sag:
            v = com_vel()
            prev["state"] = (t, float(v[0] * cy + v[1] * sy), float(-rel[0] * sy + rel[1] * cy), fh)
        else:
            prev["sag"] = sag
    px, py, pz = d.xpos[world.pelvis_body].tolist()
    pz -= world.terrain.height_at(px, py)
    if pz < FALL_PELVIS_HEIGHT and log.fall is None:
        log.fall = {"time": round(t, 3), "reason": f"pelvis {pz:.3f} m above the terrain"}
    obstacle_geoms = log.obstacle_geoms
    cassie_geoms, terrain_geoms, foot_geoms = world.cassie_geoms, world.terrain_geoms, log.foot_geoms
    for g1, g2 in (d.contact.geom[:d.ncon].tolist() if d.ncon else ()):
        if (g1 in obstacle_geoms and g2 in cassie_geoms) or (g2 in obstacle_geoms and g1 in cassie_geoms):
            log.collisions.append(round(t, 3))
        elif ((g1 in terrain_geoms and g2 in cassie_geoms and g2 not in foot_geoms)
              or (g2 in terrain_geoms and g1 in cassie_geoms and g1 not in foot_geoms)):
            log.non_foot += 1
            if log.fall is None:
                gg = g1 if g2 in terrain_geoms else g2
                log.fall = {"time": round(t, 3),
                            "reason": f"non-foot geom {gg} of {m.body(m.geom_bodyid[gg]).name} on the terrain"}
    if t >= log.next_frame:
        log.fr_t.append(t)
        log.fr_q.append(d.qpos.copy())
        log.fr_m.append(d.mocap_pos[world.obstacle_mocap].copy())
        log.fr_c.append(np.array(com, copy=True))
        log.fr_cp.append(np.array(com_plan, copy=True))
        log.next_frame += log.frame_dt
    return log.fall


def gait_schedule(plan: MotionPlan, g: Gains) -> dict[str, list[tuple[float, float]]]:
    """Per foot, the swing windows ``(lift, touchdown)`` into each foothold k >= 1 of the
    foot's sequence: lift = max(planned lift-off, touchdown - swing_time), not before the
    other foot's previous touchdown + 0.02 s."""
    out = {}
    for foot in FEET:
        seq = plan.foot_sequence(foot)
        wins = []
        for a, b in zip(seq, seq[1:]):
            lift = max(a.liftoff, b.touchdown - g.swing_time)
            if b.touchdown - lift < g.min_swing_time:
                lift = min(a.liftoff, b.touchdown - g.min_swing_time) if a.liftoff < b.touchdown - g.min_swing_time \
                    else a.liftoff
            wins.append((lift, b.touchdown))
        out[foot] = wins
    # no two swings at once: a later swing starts after the earlier one's touchdown
    allw = sorted((w[0], w[1], f, i) for f, ws in out.items() for i, w in enumerate(ws))
    busy_until = -math.inf
    for lift, td, f, i in allw:
        if lift < busy_until + 0.02:
            out[f][i] = (min(busy_until + 0.02, td - 0.15), td)
        busy_until = max(busy_until, td)
    return out


def placement(com, vel, stance_xy, plan_com, plan_vel, plan_stance_xy, dt_left, omega, bound):
    """DCM foot-placement correction [m] (x, y): the predicted capture-point error at the
    touch-down, ``e = (p - p*)(1 - E) + (xi - xi*) E`` with ``xi = c + v/omega`` and
    ``E = exp(omega dt_left)`` (the linear inverted pendulum about the stance foot, Gong and
    Grizzle's ALIP in its capture-point form), clipped to ``bound``."""
    E = math.exp(omega * max(dt_left, 0.0))
    xi = com[:2] + vel[:2] / omega
    xi_p = plan_com[:2] + plan_vel[:2] / omega
    e = (np.asarray(stance_xy) - np.asarray(plan_stance_xy)) * (1.0 - E) + (xi - xi_p) * E
    n = float(np.hypot(e[0], e[1]))
    if n > bound:
        e = e * (bound / n)
    return e


def _alip_correction(m, d, world, pelvis, stance_foot, swing, windows, com_ref, t, b_planned) -> np.ndarray:
    """The ALIP foot placement's change of the planned foothold [m] (x, y) (``sim/physics/alip.py``):
    the angular momentum about the real stance sole now (MuJoCo's ``subtree_angmom`` and
    ``subtree_linvel`` of the pelvis subtree), predicted to the planned touch-down, and the next
    step (to the stance foot's next planned touch-down) ending with the reference CoM's momentum
    ``m H v_ref`` there.  Unbounded; the caller scales and bounds it."""
    from sim.physics.alip import G, alip_foothold, angular_momentum_about

    mujoco.mj_subtreeVel(m, d)
    st = d.site_xpos[world.sole_sites[stance_foot]]
    com = d.subtree_com[pelvis]
    mass = float(m.body_subtreemass[pelvis])
    height = max(float(com[2] - st[2]), 0.3)
    w = math.sqrt(G / height)
    L = angular_momentum_about(st, com, d.subtree_linvel[pelvis], d.subtree_angmom[pelvis], mass)
    nxt = [td for (lift, td) in windows[stance_foot] if td > swing.touchdown + 1e-6]
    t_next = min(max((nxt[0] - swing.touchdown) if nxt else 0.4, 0.2), 1.5)
    v_des = com_ref.at(swing.touchdown + t_next)[1][:2].copy()
    p_rel = alip_foothold(com[:2] - st[:2], L, swing.touchdown - t, t_next, mass * height * v_des, w, mass, height)
    return st[:2] + p_rel - np.asarray(b_planned.position[:2])


def _mj(s: float) -> tuple[float, float, float]:
    """Minimum-jerk blend ``10s^3 - 15s^4 + 6s^5`` of ``s`` clipped to [0, 1] and its first two
    derivatives with respect to ``s`` (Flash and Hogan 1985)."""
    if s <= 0.0:
        return 0.0, 0.0, 0.0
    if s >= 1.0:
        return 1.0, 0.0, 0.0
    return (s * s * s * (10.0 + s * (-15.0 + 6.0 * s)), 30.0 * s * s * (1.0 - s) ** 2,
            60.0 * s * (1.0 - s) * (1.0 - 2.0 * s))


def swing_curve(a: np.ndarray, b: np.ndarray, apex: float, tau: float, T: float, g: Gains):
    """Sole position, velocity and acceleration [m, m/s, m/s^2] at phase ``tau`` in [0, 1] of a
    swing of duration ``T`` [s] from ``a`` to ``b`` (sole points, terrain-height z): rise to
    ``apex`` over ``[0, g.swing_rise]``, lower over ``[1 - g.swing_rise, 1]``, travel
    horizontally (minimum jerk) over ``[g.swing_travel[0], g.swing_travel[1]]``.  The travel
    starts later than the rise and ends after the lowering starts, so the foot clears the
    terrain's edges, and spreads over most of the swing, so the leg's acceleration (and its
    reaction on the body) stays moderate."""
    h0, h1 = g.swing_travel
    s, ds, dds = _mj((tau - h0) / (h1 - h0))
    k = 1.0 / ((h1 - h0) * T)
    p = np.empty(3)
    v = np.empty(3)
    acc = np.empty(3)
    d = b[:2] - a[:2]
    p[:2] = a[:2] + s * d
    v[:2] = ds * k * d
    acc[:2] = dds * k * k * d
    r = g.swing_rise
    if tau < 0.5:
        z, dz, ddz = _mj(tau / r)
        kz = 1.0 / (r * T)
        h = apex - a[2]
        p[2], v[2], acc[2] = a[2] + h * z, h * dz * kz, h * ddz * kz * kz
    else:
        z, dz, ddz = _mj((tau - (1.0 - r)) / r)
        kz = 1.0 / (r * T)
        h = b[2] - apex
        p[2], v[2], acc[2] = apex + h * z, h * dz * kz, h * ddz * kz * kz
    return p, v, acc, s


def _yaw_of(R: np.ndarray) -> float:
    return math.atan2(R[1, 0], R[0, 0])


def initial_state(world: World, plan: MotionPlan, d: mujoco.MjData) -> None:
    """Cassie's ``home`` pose placed on the plan's first footholds (mid-point, yaw)."""
    from sim.cassie import initial_qpos

    l0, r0 = plan.foot_sequence("left")[0], plan.foot_sequence("right")[0]
    mid = (np.array(l0.position) + np.array(r0.position)) / 2
    d.qpos[:] = initial_qpos(world, mid, plan.torso_yaw(float(plan.times[0])))
    d.qvel[:] = 0.0


def simulate(world: World, plan: MotionPlan, gains: Gains = Gains(), *, push: Push | None = None,
             fps: float = 30.0, progress=None, settle: float = 1.5, trace=None, gait: str = "psp") -> PhysicsRun:
    """Run the plan under physics.  ``settle`` [s]: standing on the first footholds before
    the plan's time starts (the CoM lowers from the home pose to the plan's).  ``trace``: None,
    or a callable ``trace(t, d, osc, ref, u)`` called after each control tick's QP (before
    ``mj_step2``), for diagnostics (``bench/trace_physics.py``).  Returns a
    :class:`PhysicsRun`; stops early at a fall.  ``gait="cadence"``: Cassie's own cadence with
    ALIP foot placement instead of psp's step timing (:mod:`sim.physics.cadence`; ``gains`` and
    ``settle`` are then that walker's own); ``gait="keyframe"``: the same, its steps aimed at
    psp's footholds with keyframe mode's one setting (:func:`sim.physics.cadence.keyframe_cadence`)."""
    if gait in ("cadence", "keyframe"):
        from sim.physics.cadence import Cadence, keyframe_cadence, simulate_cadence

        cad = keyframe_cadence() if gait == "keyframe" else Cadence()
        return simulate_cadence(world, plan, cad, push=push, fps=fps, progress=progress, trace=trace)
    if gait != "psp":
        raise ValueError(f"unknown gait {gait!r}; known: psp, cadence, keyframe")
    m = world.model
    d = mujoco.MjData(m)
    initial_state(world, plan, d)
    if plan.obstacle_times.size == 0:  # no mobile robot in this plan: park it far away
        d.mocap_pos[world.obstacle_mocap] = [-100.0, -100.0, 0.0]
    mujoco.mj_forward(m, d)
    osc = OSC(m, world.home_qpos, gains)
    g = gains
    dt = m.opt.timestep
    every = g.control_every
    t0 = float(plan.times[0])
    t_end = float(plan.times[-1])
    times = plan.times
    heading = np.unwrap(np.array([plan.torso_yaw(float(t)) for t in times]))
    yaw_rate = np.gradient(heading, times) if len(times) > 2 else np.zeros_like(heading)
    terrain = world.terrain
    omega = K.OMEGA if hasattr(K, "OMEGA") else math.sqrt(9.81 / 0.8)
    seqs = {f: plan.foot_sequence(f) for f in FEET}
    windows = gait_schedule(plan, g)
    stance_idx = {f: 0 for f in FEET}
    swing: SwingState | None = None
    touchdowns: list = []
    pelvis = world.pelvis_body
    have_obstacle = plan.obstacle_times.size > 0
    com0 = d.subtree_com[pelvis].copy()
    # the CoM reference: psp's, made reachable on line feet (sim/physics/reference.py)
    from sim.physics.reference import CoMReference, single_supports

    supports = single_supports(plan, windows)
    com_ref = CoMReference(plan, supports, com0, t0 - settle, omega, margin=g.com_margin,
                           blend=g.com_blend, settle_end=t0 - 0.2 * settle, late=g.late_touchdown + 0.03,
                           apex_next=g.apex_next, widen=g.step_widen, ds_margin=g.ds_margin,
                           apex_orbit=g.apex_orbit, ds_direct=g.ds_direct)
    landed_at = {f: -math.inf for f in FEET}
    vel_f = np.zeros(3)
    jac_c = np.zeros((3, m.nv))

    def replan_reference(t_now):
        """The CoM reference from now to the end of the next single support, on the real feet."""
        feet = {f: (d.site_xpos[world.sole_sites[f]][:2].copy(),
                    _yaw_of(d.site_xmat[world.sole_sites[f]].reshape(3, 3))) for f in FEET}
        nxt = next((ss for ss in supports if ss.lift > t_now + 1e-6), None)
        side = 0.0
        if nxt is not None:
            sxy, syaw = feet[nxt.stance.foot]
            nrm = np.array([-math.sin(syaw), math.cos(syaw)])
            side = math.copysign(1.0, float(np.dot(np.asarray(nxt.swing_to.position[:2]) - sxy, nrm)) or 1.0)
        com_ref.replan(t_now, feet, nxt, side)

    replan_reference(t0 - settle)

    def heading_at(t):
        """The plan's torso heading and yaw rate at ``t``, linearly interpolated (0 rate outside)."""
        i = int(np.searchsorted(times, t))
        if i <= 0:
            return heading[0], 0.0
        if i >= len(times):
            return heading[-1], 0.0
        s = (t - times[i - 1]) / (times[i] - times[i - 1])
        return heading[i - 1] + s * (heading[i] - heading[i - 1]), yaw_rate[i - 1] + s * (yaw_rate[i] - yaw_rate[i - 1])

    n_steps = int(math.ceil((t_end - t0 + settle + 1.0) / dt))
    log = TickLog(world, frozenset(osc.foot_geom.values()), 1.0 / fps, t0)
    sq_err = 0.0
    sq_track = 0.0
    n_err = 0
    head_max = 0.0
    sat = 0
    ticks = 0
    started = time.perf_counter()
    sat_lim = np.maximum(np.abs(osc.u_lo), np.abs(osc.u_hi)) * 0.999
    for step in range(n_steps):
        t = t0 - settle + step * dt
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
        touching = osc.touching(d)
        # the CoM velocity, low-pass filtered (the QP's forces make it ring): foot placement's input
        if osc.have_prev:
            mujoco.mj_jacSubtreeCom(m, d, jac_c, pelvis)
            vel_f += (jac_c @ d.qvel - vel_f) * min(dt * every / g.vel_filter, 1.0)
        for f in FEET:  # a foot within a few mm of the ground counts as down (contact flickers)
            if not touching[f]:
                sp = d.site_xpos[world.sole_sites[f]]
                touching[f] = sp[2] - FOOT_RADIUS - terrain.height_at(sp[0], sp[1]) < g.touch_gap
        # --- gait phase
        if swing is None:
            for f in FEET:
                k = stance_idx[f]
                if k < len(windows[f]) and t >= windows[f][k][0]:
                    other = "right" if f == "left" else "left"
                    a_pos = d.site_xpos[world.sole_sites[f]].copy()
                    yaw_now = _yaw_of(d.site_xmat[world.sole_sites[f]].reshape(3, 3))
                    start = Foothold((a_pos[0], a_pos[1], a_pos[2] - FOOT_RADIUS), yaw_now, f, t, t)
                    tgt = seqs[f][k + 1]
                    swing = SwingState(f, k + 1, t, windows[f][k][1], start, tgt,
                                       swing_apex(start, tgt, terrain, g.swing_clearance))
                    del other
                    break
        if swing is not None:
            f = swing.foot
            other = "right" if f == "left" else "left"
            T = max(swing.touchdown - swing.lift, 1e-3)
            tau = (t - swing.lift) / T
            if g.placement and t < swing.touchdown - g.placement_freeze:
                st = seqs[other][stance_idx[other]]
                c_ref, v_ref, _ = com_ref.at(t)
                com = d.subtree_com[pelvis]
                vel = vel_f
                st_xy = d.site_xpos[world.sole_sites[other]][:2]
                # the reference is built on the real stance foot (reference.py), so its error is
                # the capture point's alone; sagittally the stance foot's centre of pressure
                # also acts, so that direction is corrected with a smaller gain
                if g.placement_model == "alip":
                    e = _alip_correction(m, d, world, pelvis, other, swing, windows, com_ref, t, b_planned=swing.planned)
                else:
                    e = placement(com, vel, st_xy, c_ref, v_ref, st_xy, swing.touchdown - t, omega, math.inf)
                cy, sy = math.cos(st.yaw), math.sin(st.yaw)
                e_s, e_l = e[0] * cy + e[1] * sy, -e[0] * sy + e[1] * cy
                e_s *= g.placement_gain[0]
                e_l *= g.placement_gain[1]
                e = np.array([e_s * cy - e_l * sy, e_s * sy + e_l * cy])
                nrm_e = float(np.hypot(e[0], e[1]))
                if nrm_e > g.placement_bound:
                    e *= g.placement_bound / nrm_e
                swing.correction = e
            b = swing.planned
            if (g.step_widen or g.step_lead) and swing.widen is None and g.placement_model != "alip":
                # outwards, away from the stance foot, and forwards along the target's yaw
                st_f = seqs[other][stance_idx[other]]
                nrm_w = np.array([-math.sin(st_f.yaw), math.cos(st_f.yaw)])
                out_s = math.copysign(1.0, float(np.dot(np.asarray(b.position[:2]) - st_f.position[:2], nrm_w)) or 1.0)
                fwd = np.array([math.cos(b.yaw), math.sin(b.yaw)])
                moving = float(np.dot(np.asarray(b.position[:2]) - st_f.position[:2], fwd)) > 0.05
                swing.widen = out_s * g.step_widen * nrm_w + (g.step_lead * fwd if moving else 0.0)
            off = swing.correction if swing.widen is None else swing.correction + swing.widen
            n_off = float(np.hypot(off[0], off[1]))
            if n_off > g.placement_bound:  # the whole change of the foothold stays in the bound
                off = off * (g.placement_bound / n_off)
            tgt = Foothold((b.position[0] + off[0], b.position[1] + off[1],
                            b.position[2]), b.yaw, f, b.touchdown, b.liftoff)
            p0, v_sw, a_sw, s_h = swing_curve(np.asarray(swing.start.position), np.asarray(tgt.position), swing.apex,
                                              min(max(tau, 0.0), 1.0), T, g)
            yaw_sw = swing.start.yaw + s_h * math.remainder(tgt.yaw - swing.start.yaw, 2 * math.pi)
            p0[2] += FOOT_RADIUS
            if tau > 1.0:
                p0[2] -= 0.3 * (t - swing.touchdown)
                v_sw = np.array([0.0, 0.0, -0.3])
                a_sw = np.zeros(3)
            landed = (tau >= 0.7 and touching[f]) or t >= swing.touchdown + g.late_touchdown
            if landed:
                sole = d.site_xpos[world.sole_sites[f]]
                touchdowns.append({"foot": f, "time": round(t, 4), "planned": [round(v, 4) for v in b.position[:2]],
                                   "actual": [round(float(v), 4) for v in sole[:2]],
                                   "correction": [round(float(v), 4) for v in off],
                                   "error": float(np.hypot(sole[0] - b.position[0], sole[1] - b.position[1])),
                                   "late": bool(not touching[f])})
                stance_idx[f] = swing.k
                landed_at[f] = t
                swing = None
                replan_reference(t)
                sw_ref = None
            else:
                sw_ref = (f, p0, v_sw, a_sw, yaw_sw)
        else:
            sw_ref = None
        # --- stance scales (unload the foot that lifts next)
        stance = {}
        for f in FEET:
            if sw_ref is not None and sw_ref[0] == f:
                stance[f] = 0.0
                continue
            k = stance_idx[f]
            s = min(1.0, g.load_floor + (1.0 - g.load_floor) * (t - landed_at[f]) / g.load_time)
            if k < len(windows[f]):
                lift = windows[f][k][0]
                if lift - t < g.unload_time:
                    s = max((lift - t) / g.unload_time, 0.05)
            stance[f] = s
        # --- references
        c_ref, v_ref, a_ref = com_ref.at(t)
        yaw_ref, yr = heading_at(max(t, t0))
        if t < t0:
            yr = 0.0
        ref = {"com": c_ref, "com_vel": v_ref, "com_acc": a_ref, "yaw": yaw_ref, "yaw_rate": yr,
               "stance": stance, "swing": sw_ref, "touching": touching}
        u = osc.solve(d, ref)
        if trace is not None:
            trace(t, d, osc, ref, u)
        d.ctrl[:] = u
        mujoco.mj_step2(m, d)
        ticks += 1
        if (np.abs(u) >= sat_lim).any():
            sat += 1
        # --- measurements
        com = d.subtree_com[pelvis]
        if t >= t0:
            # issue 12's com_rms_error is against psp's CoM; the tracking error against the
            # reference the controller really follows (reference.py) is reported beside it
            e = com - com_ref.psp_at(t)
            sq_err += float(e @ e)
            e = com - c_ref
            sq_track += float(e @ e)
            n_err += 1
            yaw_p = _yaw_of(d.xmat[pelvis].reshape(3, 3))
            head_max = max(head_max, abs(math.remainder(yaw_p - yaw_ref, 2 * math.pi)))
            # physical apex of each stance foothold: the CoM passing its foot along its yaw
            apex_of = [((f, stance_idx[f]), seqs[f][stance_idx[f]]) for f in FEET
                       if sw_ref is None or sw_ref[0] != f]
        else:
            apex_of = ()
        safety_tick(log, d, t, com, c_ref, apex_of, lambda: osc.T[0:3] @ d.qvel)
        if progress is not None and ticks % 2000 == 0:
            progress(min(t - t0, t_end - t0), t_end - t0)
        if log.fall is not None:
            break
        if t > t_end + 0.5 and swing is None:
            break
    wall = time.perf_counter() - started
    sim_time = (step + 1) * dt
    errs = [td["error"] for td in touchdowns]
    checked, violations, details = physical_criteria(log.apex, seqs, omega)
    all_planned = sum(len(s) - 1 for s in seqs.values())
    metrics = {
        "falls": 0 if log.fall is None else 1,
        "fall": log.fall,
        "completed": log.fall is None and len(touchdowns) == all_planned,
        "steps_planned": all_planned,
        "steps_taken": len(touchdowns),
        "foothold_error_mean": float(np.mean(errs)) if errs else 0.0,
        "foothold_error_max": float(np.max(errs)) if errs else 0.0,
        "foothold_correction_max": float(max((np.hypot(*td["correction"]) for td in touchdowns), default=0.0)),
        "foothold_correction_bound": g.placement_bound,
        "late_touchdowns": sum(td["late"] for td in touchdowns),
        "com_rms_error": math.sqrt(sq_err / n_err) if n_err else 0.0,
        "com_tracking_rms_error": math.sqrt(sq_track / n_err) if n_err else 0.0,
        "heading_error_max": head_max,
        "torque_saturation": sat / max(ticks, 1),
        "realtime_factor": sim_time / wall if wall > 0 else 0.0,
        "wall_s": wall,
        "sim_time_s": sim_time,
        "assist": "none",
        "push": None if push is None else {"start": push.start, "duration": push.duration, "force": list(push.force)},
        "collisions": len(set(log.collisions)),
        "non_foot_contacts": log.non_foot,
        "qp_failures": osc.failures,
        "criteria_violations": violations,
        "criteria_violation_details": details[:10],
        "checked": checked,
        "control_rate_hz": 1.0 / (dt * every),
    }
    return PhysicsRun(metrics, *log.frames(), touchdowns)


def physical_criteria(apex: dict, seqs: dict, omega: float) -> tuple[int, int, list[str]]:
    """The paper's Props. 2.1-2.2 on the physical CoM apex states (psp/criteria.py): for each
    pair of consecutive stance footholds both with a measured apex (the CoM passing over the
    foot), Prop. 2.2 on (v_c, v_n, d) for a straight step, Prop. 2.1 on (v_c, dy2_c, dtheta)
    for a steering step.  Returns (checked, violations, details)."""
    from psp.criteria import proposition_2_1, proposition_2_2

    states = sorted((s["state"] for s in apex.values() if s["state"] is not None), key=lambda x: x[0])
    checked = violations = 0
    details = []
    for (tc, vc, dy2, fc), (tn, vn, _, fn) in zip(states, states[1:]):
        dtheta = math.remainder(fn.yaw - fc.yaw, 2 * math.pi)
        if abs(dtheta) > 1e-6:
            ok, margin = proposition_2_1(vc, dy2, dtheta, omega)
            name = "Prop. 2.1"
        else:
            # the sagittal distance between the two feet (apexes over the feet), along the heading
            d_step = abs((fn.position[0] - fc.position[0]) * math.cos(fc.yaw)
                         + (fn.position[1] - fc.position[1]) * math.sin(fc.yaw))
            ok, margin = proposition_2_2(vc, vn, d_step, omega)
            name = "Prop. 2.2"
        checked += 1
        if not bool(ok):
            violations += 1
            details.append(f"t={tc:.2f} s {name}: margin {float(margin):.3f}")
    return checked, violations, details
