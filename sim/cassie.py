"""Cassie animated along a :class:`~sim.plan.MotionPlan` by inverse kinematics, with checks.

Inputs: docs/sim-mujoco.md, *Inputs*.  Each IK frame solves, with ``mink`` and the ``daqp`` QP solver (differential IK:
a few QP steps from the previous frame's configuration):

* ``ComTask``: Cassie's whole-body CoM on the plan's CoM (psp's prismatic-inverted-pendulum CoM,
  paper Sec. II), re-targeted in height (:attr:`IKOptions.com_height`, see :func:`com_offset`);
* ``FrameTask`` on the pelvis orientation: upright, yawed to the plan's torso heading;
* ``FrameTask`` on each foot's sole site (``sim/world.py``): a stance foot on its foothold, a swing
  foot on :func:`swing_pose` (lift, move, lower, with an apex above the terrain under the foot's
  whole path);
* a small ``PostureTask`` towards the ``home`` keyframe (regularisation);
* hard constraints (``solve_ik(constraints=...)``): the model's four ``connect`` equalities (the
  achilles and plantar rods' closed loops) through ``EqualityConstraintTask``, and the passive
  shin and heel springs frozen at rest (``DofFreezingTask``); ``ConfigurationLimit`` keeps joints
  inside their ranges.

Checks on every frame (:func:`check_frame`), using MuJoCo's own collision detection and
constraint residuals, independent of the IK's targets: terrain penetration deeper than
``tolerance``, contact with a static obstacle box or the mobile robot, left-right leg contact,
joint-limit violations, the closed-loop residual, and the IK tracking errors.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import mink
import mujoco
import numpy as np

from sim.plan import LEFT, RIGHT, Foothold, MotionPlan, Terrain
from sim.world import FEET, FOOT_RADIUS, PREFIX, World

#: Height of Cassie's CoM above the ground at the ``home`` keyframe is about 0.877 m; walking
#: with slightly bent legs keeps the swing leg reachable.
NOMINAL_COM_HEIGHT = 0.80

#: The passive spring joints, held at rest by the kinematic animation.
SPRING_JOINTS = ("left-shin", "left-heel-spring", "right-shin", "right-heel-spring")


@dataclass(frozen=True)
class IKOptions:
    """Knobs of :func:`animate`.

    ``rate`` [Hz]: IK frames per second of plan time; ``iterations``: QP steps per frame (the
    first frame gets ``settle_iterations``); ``com_height`` [m]: Cassie's CoM height above the
    ground to which the plan's nominal CoM height is mapped (None keeps the plan's heights);
    ``swing_clearance`` [m]: apex of a swing above the highest terrain under the foot's path;
    ``tolerance`` [m]: penetration depth tolerated by the checks (IK residual);
    ``costs``: task weights."""

    rate: float = 30.0
    iterations: int = 3
    settle_iterations: int = 40
    com_height: float | None = NOMINAL_COM_HEIGHT
    swing_clearance: float = 0.08
    tolerance: float = 0.005
    com_cost: float = 20.0
    pelvis_cost: float = 5.0
    foot_position_cost: float = 50.0
    foot_orientation_cost: float = 5.0
    posture_cost: float = 0.02
    damping: float = 1e-3


@dataclass
class Animation:
    """The result of :func:`animate`.

    ``times`` (F,) [s]; ``qpos`` (F, nq) Cassie's configurations; ``mocap`` (F, 3) the mobile
    robot's position; ``com_target`` (F, 3) and ``foot_target`` (F, 2, 3) the IK targets (left,
    right sole points at ground contact height); ``stance`` (F, 2) bools; ``com_offset`` [m]
    the height re-targeting used; ``report``: the checks (see :func:`summarise`)."""

    times: np.ndarray
    qpos: np.ndarray
    mocap: np.ndarray
    com_target: np.ndarray
    foot_target: np.ndarray
    stance: np.ndarray
    com: np.ndarray
    feet: np.ndarray
    com_offset: float
    report: dict = field(default_factory=dict)
    #: (F, K, 3) the second and further mobile robots' positions (None: one obstacle)
    other_mocap: np.ndarray | None = None


# --------------------------------------------------------------------------------------------
# Targets
# --------------------------------------------------------------------------------------------


def _minjerk(s: float) -> float:
    """Minimum-jerk blend 10s^3 - 15s^4 + 6s^5 of s clipped to [0, 1] (Flash & Hogan 1985)."""
    s = min(max(s, 0.0), 1.0)
    return s * s * s * (10.0 + s * (-15.0 + 6.0 * s))


def swing_apex(a: Foothold, b: Foothold, terrain: Terrain, clearance: float,
               half_length: float = 0.1) -> float:
    """Apex height [m] of the swing from foothold ``a`` to ``b``: ``clearance`` above the
    highest terrain under the foot's footprint (its centre +- ``half_length`` along its yaw)
    anywhere along the straight path, and above both footholds."""
    pa, pb = np.array(a.position), np.array(b.position)
    highest = max(pa[2], pb[2])
    for s in np.linspace(0.0, 1.0, 41):
        x, y = pa[:2] + s * (pb[:2] - pa[:2])
        yaw = a.yaw + s * math.remainder(b.yaw - a.yaw, 2 * math.pi)
        for u in (-half_length, 0.0, half_length):
            highest = max(highest, terrain.height_at(x + u * math.cos(yaw), y + u * math.sin(yaw)))
    return highest + clearance


def swing_pose(a: Foothold, b: Foothold, tau: float, apex: float) -> tuple[np.ndarray, float]:
    """Sole point (x, y, z) [m] and yaw [rad] at phase ``tau`` in [0, 1] of the swing a -> b.

    Three blended phases, so the foot never moves sideways below ``apex``: lift from ``a`` to
    the apex (tau in [0, 0.3]), travel to above ``b`` (horizontal minimum-jerk centred on [0.25,
    0.75]), lower onto ``b`` (tau in [0.7, 1])."""
    pa, pb = np.array(a.position), np.array(b.position)
    s = _minjerk((tau - 0.25) / 0.5)
    if tau < 0.5:
        z = pa[2] + (apex - pa[2]) * _minjerk(tau / 0.3)
    else:
        z = apex + (pb[2] - apex) * _minjerk((tau - 0.7) / 0.3)
    xy = pa[:2] + s * (pb[:2] - pa[:2])
    yaw = a.yaw + s * math.remainder(b.yaw - a.yaw, 2 * math.pi)
    return np.array([xy[0], xy[1], z]), yaw


def foot_target(plan: MotionPlan, terrain: Terrain, foot: str, t: float,
                clearance: float, apex_cache: dict | None = None) -> tuple[np.ndarray, float, bool]:
    """Where ``foot`` should be at time ``t``: (sole point (x, y, z) [m], yaw [rad], in stance).

    In stance on a foothold between its touchdown and liftoff (and before the first / after the
    last foothold); otherwise in swing between the last liftoff and the next touchdown.
    ``apex_cache`` (a dict) keeps each swing's :func:`swing_apex` across calls."""
    seq = plan.foot_sequence(foot)
    if t <= seq[0].touchdown:
        return np.array(seq[0].position), seq[0].yaw, True
    for k, f in enumerate(seq):
        if f.touchdown <= t <= f.liftoff:
            return np.array(f.position), f.yaw, True
        if k + 1 < len(seq) and f.liftoff < t < seq[k + 1].touchdown:
            nxt = seq[k + 1]
            tau = (t - f.liftoff) / (nxt.touchdown - f.liftoff)
            key = (f, nxt, clearance)
            apex = apex_cache.get(key) if apex_cache is not None else None
            if apex is None:
                apex = swing_apex(f, nxt, terrain, clearance)
                if apex_cache is not None:
                    apex_cache[key] = apex
            pos, yaw = swing_pose(f, nxt, tau, apex)
            return pos, yaw, False
    last = seq[-1]
    return np.array(last.position), last.yaw, True


def com_offset(plan: MotionPlan, terrain: Terrain, com_height: float | None) -> float:
    """Constant height offset [m] added to the plan's CoM: maps the plan's median CoM height
    above the terrain under it to ``com_height`` (0 when ``com_height`` is None).  The plan's
    vertical motion (stairs, pendulum height changes) is kept; only its level shifts, because a
    point-mass model's CoM height need not equal the real robot's."""
    if com_height is None:
        return 0.0
    above = plan.com_pos[:, 2] - terrain.heights_at(plan.com_pos[:, :2])
    return float(com_height - np.median(above))


def _yaw_rotation(yaw: float) -> mink.SO3:
    return mink.SO3.from_rpy_radians(0.0, 0.0, yaw)


# --------------------------------------------------------------------------------------------
# Checks
# --------------------------------------------------------------------------------------------


def _limited_joints(model: mujoco.MjModel) -> list[tuple[str, int, float, float]]:
    out = []
    for j in range(model.njnt):
        if model.jnt_limited[j] and int(model.jnt_type[j]) in (int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE)):
            lo, hi = model.jnt_range[j]
            out.append((model.joint(j).name, int(model.jnt_qposadr[j]), float(lo), float(hi)))
    return out


def _geom_label(model: mujoco.MjModel, g: int) -> str:
    """A geom's name, or for an unnamed one (Cassie's capsules) its body's name and index."""
    name = model.geom(g).name
    return name if name else f"{model.body(model.geom_bodyid[g]).name}#{g}"


def equality_residual(model: mujoco.MjModel, data: mujoco.MjData) -> float:
    """Largest violation [m] of the model's equality constraints (the four ``connect`` closed
    loops) in ``data`` after ``mj_forward``: the max |efc_pos| over equality rows."""
    rows = data.efc_type[: data.nefc] == int(mujoco.mjtConstraint.mjCNSTR_EQUALITY)
    return float(np.abs(data.efc_pos[: data.nefc][rows]).max(initial=0.0))


def check_frame(world: World, data: mujoco.MjData, tolerance: float,
                limits: list[tuple[str, int, float, float]] | None = None,
                angle_tolerance: float = 1e-3) -> dict:
    """Checks of one configuration (``data`` after ``mj_forward``).

    Returns a dict: ``penetration`` (deepest terrain penetration [m], positive = into the
    ground, from MuJoCo's contacts between Cassie's collision capsules and the terrain geoms),
    ``penetrating`` (list of (cassie geom, terrain geom) names deeper than ``tolerance``),
    ``obstacle_contacts`` (geom name pairs touching a static obstacle or the mobile robot),
    ``leg_contacts`` (left-right leg contacts), ``limit_violations`` (joint, excess [rad]) beyond
    ``angle_tolerance``, ``loop_residual`` [m]."""
    model = world.model
    deepest = 0.0
    penetrating, obstacle, legs = [], [], []
    for i in range(data.ncon):
        con = data.contact[i]
        g1, g2 = int(con.geom1), int(con.geom2)
        pair = {g1, g2}
        depth = -float(con.dist)
        cassie = pair & world.cassie_geoms
        if not cassie:
            continue
        names = tuple(sorted(_geom_label(model, g) for g in pair))
        if pair & world.terrain_geoms:
            deepest = max(deepest, depth)
            if depth > tolerance:
                penetrating.append(names)
        elif pair & (world.static_obstacle_geoms | world.mobile_obstacle_geoms):
            obstacle.append(names)
        elif len(cassie) == 2:
            legs.append(names)
    violations = []
    for name, adr, lo, hi in (limits if limits is not None else _limited_joints(model)):
        q = float(data.qpos[adr])
        excess = max(lo - q, q - hi)
        if excess > angle_tolerance:
            violations.append((name, excess))
    return {
        "penetration": deepest,
        "penetrating": penetrating,
        "obstacle_contacts": obstacle,
        "leg_contacts": legs,
        "limit_violations": violations,
        "loop_residual": equality_residual(model, data),
    }


# --------------------------------------------------------------------------------------------
# Animation
# --------------------------------------------------------------------------------------------


def initial_qpos(world: World, position: np.ndarray, yaw: float) -> np.ndarray:
    """Cassie's ``home`` keyframe moved so its pelvis stands above ``position`` (x, y, ground z)
    and turned by ``yaw``."""
    q = world.home_qpos.copy()
    rot = np.zeros(4)
    mujoco.mju_axisAngle2Quat(rot, np.array([0.0, 0.0, 1.0]), yaw)
    q[0:3] = [position[0], position[1], position[2] + q[2]]
    quat = np.zeros(4)
    mujoco.mju_mulQuat(quat, rot, q[3:7].copy())
    q[3:7] = quat
    return q


def animate(world: World, plan: MotionPlan, options: IKOptions = IKOptions(), *,
            progress=None) -> Animation:
    """Solve the IK along ``plan`` at ``options.rate`` frames per second and check every frame.

    Reads the compiled ``world`` and the ``plan``; ``progress`` is an optional callable
    ``progress(done, total)``.  Returns an :class:`Animation` whose ``report`` is
    :func:`summarise` of the per-frame checks plus IK timing (``ik_frames_per_second``,
    ``ik_ms_per_solve``)."""
    model, terrain = world.model, world.terrain
    t0, t1 = float(plan.times[0]), float(plan.times[-1])
    n = max(1, int(math.floor((t1 - t0) * options.rate + 1e-9)) + 1)
    times = t0 + np.arange(n) / options.rate
    dz = com_offset(plan, terrain, options.com_height)

    com0 = plan.com_at(t0)
    yaw0 = plan.torso_yaw(t0)
    ground0 = terrain.height_at(com0[0], com0[1])
    conf = mink.Configuration(model, initial_qpos(world, np.array([com0[0], com0[1], ground0]), yaw0))

    com_task = mink.ComTask(cost=options.com_cost)
    pelvis_task = mink.FrameTask(PREFIX + "cassie-pelvis", "body", position_cost=0.0,
                                 orientation_cost=options.pelvis_cost)
    foot_tasks = {side: mink.FrameTask(PREFIX + f"{side}-sole", "site",
                                       position_cost=options.foot_position_cost,
                                       orientation_cost=options.foot_orientation_cost)
                  for side in FEET}
    posture = mink.PostureTask(model, cost=options.posture_cost)
    posture.set_target(world.home_qpos)
    loops = mink.EqualityConstraintTask(model, cost=1.0)
    spring_dofs = [int(model.jnt_dofadr[model.joint(PREFIX + j).id]) for j in SPRING_JOINTS]
    springs = mink.DofFreezingTask(model, dof_indices=spring_dofs)
    limits = [mink.ConfigurationLimit(model)]
    tasks = [com_task, pelvis_task, foot_tasks[LEFT], foot_tasks[RIGHT], posture]
    joint_limits = _limited_joints(model)

    qpos = np.zeros((n, model.nq))
    mocap = np.zeros((n, 3))
    others = world.other_obstacle_mocaps
    other_mocap = np.zeros((n, len(others), 3))
    com_t = np.zeros((n, 3))
    foot_t = np.zeros((n, 2, 3))
    com_real = np.zeros((n, 3))
    feet_real = np.zeros((n, 2, 3))
    stance = np.zeros((n, 2), dtype=bool)
    checks = []
    solves = 0
    solve_time = 0.0
    tracking_time = 0.0  # IK time of the frames after the first (the first one settles)
    failures: list[int] = []  # frames where the QP had no solution
    apexes: dict = {}  # swing apex per (foothold, next foothold)
    hidden = np.array([-50.0, -50.0, -50.0])
    data = mujoco.MjData(model)
    for k, t in enumerate(times):
        c = plan.com_at(t)
        c[2] += dz
        com_task.set_target(c)
        pelvis_task.set_target(mink.SE3.from_rotation_and_translation(_yaw_rotation(plan.torso_yaw(t)), np.zeros(3)))
        for i, side in enumerate(FEET):
            pos, yaw, down = foot_target(plan, terrain, side, t, options.swing_clearance, apexes)
            foot_t[k, i] = pos
            stance[k, i] = down
            site = pos + np.array([0.0, 0.0, FOOT_RADIUS])
            foot_tasks[side].set_target(mink.SE3.from_rotation_and_translation(_yaw_rotation(yaw), site))
        com_t[k] = c
        iterations = options.settle_iterations if k == 0 else options.iterations
        start = time.perf_counter()
        for _ in range(iterations):
            try:
                v = mink.solve_ik(conf, tasks, 1.0, "daqp", damping=options.damping,
                                  limits=limits, constraints=[loops, springs])
            except mink.NoSolutionFound:
                failures.append(k)  # keep the previous configuration; reported, not fatal
                break
            conf.integrate_inplace(v, 1.0)
        elapsed = time.perf_counter() - start
        solve_time += elapsed
        tracking_time += elapsed if k > 0 else 0.0
        solves += iterations
        qpos[k] = conf.q
        ob = plan.obstacle_at(t)
        mocap[k] = hidden if ob is None else [ob[0], ob[1], terrain.height_at(ob[0], ob[1])]
        data.qpos[:] = conf.q
        data.mocap_pos[world.obstacle_mocap] = mocap[k]
        more = plan.obstacles_at(t)[1:]
        for j, m_id in enumerate(others):
            ob = more[j] if j < len(more) else None
            other_mocap[k, j] = hidden if ob is None else [ob[0], ob[1], terrain.height_at(ob[0], ob[1])]
            data.mocap_pos[m_id] = other_mocap[k, j]
        mujoco.mj_forward(model, data)
        com_real[k] = data.subtree_com[world.pelvis_body]
        for i, side in enumerate(FEET):
            feet_real[k, i] = data.site_xpos[world.sole_sites[side]] - np.array([0.0, 0.0, FOOT_RADIUS])
        checks.append(check_frame(world, data, options.tolerance, joint_limits))
        if progress is not None:
            progress(k + 1, n)
    anim = Animation(times=times, qpos=qpos, mocap=mocap, com_target=com_t, foot_target=foot_t,
                     stance=stance, com=com_real, feet=feet_real, com_offset=dz,
                     other_mocap=other_mocap if others else None)
    anim.report = summarise(anim, checks, options.tolerance)
    anim.report["ik_failure_frames"] = len(set(failures))
    if failures:
        anim.report["ok"] = False
        anim.report["first_violations"].append([round(float(times[failures[0]]), 4), "ik_failure",
                                                "the IK QP had no solution", 0.0])
    anim.report["ik_ms_per_solve"] = 1e3 * solve_time / max(solves, 1)
    anim.report["ik_frames_per_second"] = (n - 1) / tracking_time if n > 1 and tracking_time > 0 else 0.0
    return anim


def summarise(anim: Animation, checks: list[dict], tolerance: float) -> dict:
    """Aggregate per-frame checks into a JSON-able report.

    Keys: ``frames``; ``penetration_frames`` (frames with penetration deeper than
    ``tolerance``) and ``max_penetration`` [m]; ``obstacle_contact_frames``;
    ``leg_contact_frames``; ``joint_limit_frames`` and ``max_limit_excess`` [rad];
    ``max_loop_residual`` [m]; ``max_com_error`` [m]; ``max_stance_foot_error`` and
    ``max_swing_foot_error`` [m]; ``violation_episodes`` (runs of consecutive frames with the
    same kind of violation) and ``first_violations``: the first 10 episodes as [start time [s],
    kind, detail of the first frame, duration [s]];
    ``ok`` (no penetration, obstacle contact, leg contact or limit violation; :func:`animate`
    adds ``ik_failure_frames`` and clears ``ok`` when the QP had no solution)."""
    episodes: list = []
    open_episode: dict[str, list] = {}  # kind -> its running episode
    dt = float(anim.times[1] - anim.times[0]) if len(anim.times) > 1 else 0.0

    def note(k, kind, detail, seen):
        seen.add(kind)
        if kind in open_episode:
            open_episode[kind][3] = round(float(anim.times[k] - open_episode[kind][0]) + dt, 4)
            return
        ep = [round(float(anim.times[k]), 4), kind, detail, round(dt, 4)]
        open_episode[kind] = ep
        episodes.append(ep)

    pen = obst = legs = lim = 0
    max_excess = 0.0
    for k, c in enumerate(checks):
        seen: set[str] = set()
        if c["penetrating"]:
            pen += 1
            note(k, "penetration", f"{c['penetration']:.4f} m {c['penetrating'][0]}", seen)
        if c["obstacle_contacts"]:
            obst += 1
            note(k, "obstacle_contact", str(c["obstacle_contacts"][0]), seen)
        if c["leg_contacts"]:
            legs += 1
            note(k, "leg_contact", str(c["leg_contacts"][0]), seen)
        if c["limit_violations"]:
            lim += 1
            name, excess = max(c["limit_violations"], key=lambda v: v[1])
            max_excess = max(max_excess, excess)
            note(k, "joint_limit", f"{name} {excess:.4f} rad", seen)
        for kind in [kind for kind in open_episode if kind not in seen]:
            del open_episode[kind]
    first = episodes[:10]
    ferr = np.linalg.norm(anim.feet - anim.foot_target, axis=2)
    stance_err = ferr[anim.stance]
    swing_err = ferr[~anim.stance]
    report = {
        "frames": int(len(checks)),
        "penetration_tolerance": tolerance,
        "penetration_frames": pen,
        "max_penetration": max((c["penetration"] for c in checks), default=0.0),
        "obstacle_contact_frames": obst,
        "leg_contact_frames": legs,
        "joint_limit_frames": lim,
        "max_limit_excess": max_excess,
        "max_loop_residual": max((c["loop_residual"] for c in checks), default=0.0),
        "max_com_error": float(np.linalg.norm(anim.com - anim.com_target, axis=1).max()),
        "max_stance_foot_error": float(stance_err.max(initial=0.0)),
        "max_swing_foot_error": float(swing_err.max(initial=0.0)),
        "violation_episodes": len(episodes),
        "first_violations": first,
    }
    report["ok"] = not (pen or obst or legs or lim)
    return report
