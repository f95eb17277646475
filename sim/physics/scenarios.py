"""The physics scenarios of issue 12, as (terrain, plan, push) built with psp's own planner.

1. ``stand``: stand on the first footholds, then a 60 N lateral push on the pelvis for 0.2 s;
2. ``straight``: walk straight on flat ground (10 m in the bench, shorter in the tests);
3. ``turns``: 90-degree turns both ways (4 x 22.5-degree steps each);
4. ``stop_restart``: walk, stop, stand, walk on;
5. ``stairs``: down then up four 0.1 m risers (the stair cell of specs/pickup.ltl: 0.4 m
   between the rooms).

``short=True`` gives the short versions used by ``make test``.

``pace="cassie"`` (scenarios 2 and 4; session 12) plans the same walk with psp at Cassie's own
pace (:data:`CASSIE_PACE`): psp's step time follows from its apex velocity and step length
(the pendulum, psp.transition), and straight steps of 0.2 m (the lower end of the vocabulary's
"small" range) at the cruising apex velocity 0.4 m/s (``KeyframePolicy(v_target=0.4)``) last
0.451 s, the cadence walker's ``T_ss + T_ds`` = 0.35 + 0.1 s, where psp's default straight walk
(0.4 m at 0.3 m/s) steps every 0.905 s, two of the walker's steps.  The plan is psp's own
(every transition passes psp's checks, :func:`psp.trajectory.plan`), only planned at that pace;
docs/sim-mujoco.md, Physics, session 12.

``build("stairs", pace="cassie")`` (session 13, stairs13) plans the same stair cell (the
terrain of the default plan: four 0.1 m risers, 0.4 m treads) with psp at Cassie's pace
(:func:`paced_stair_footholds`): two footholds on every tread, 0.1 m apart, so each tread is
crossed by a 0.3 m step and walked by a 0.1 m one (both feet on each tread, a step-to pattern
planned by psp), 0.2 m steps on the level parts, each a ``KeyframeAction`` (``d`` and
``dz_foot``, Definition 2.1) that psp's own checks accept at ``v_target`` 0.4 m/s
(``psp.trajectory.plan`` raises otherwise); docs/sim-mujoco.md, Physics, session 13 (stairs).
"""

from __future__ import annotations

import math

import numpy as np

from psp.keyframe import DiscreteAction, Foot, HeadingChange, KeyframeAction, StepHeight, StepLength
from psp.policy import KeyframePolicy
from psp.trajectory import plan as psp_plan
from sim.motion_plan import motion_plan
from sim.physics.walker import Push
from sim.plan import Foothold, MotionPlan, StairStep, Terrain

NAMES = ("stand", "straight", "turns", "stop_restart", "stairs")

#: psp's plan at Cassie's pace (``build(..., pace="cassie")``): straight steps of ``d`` [m] and
#: the policy's cruising apex velocity ``v_target`` [m/s].  Periodic straight walking switches
#: feet half-way, so a step lasts 2 asinh(omega d / (2 v)) / omega (psp.transition,
#: steady_indicators): 0.45 s for d 0.2 m, v 0.4 m/s, omega 3.5/s (psp measures 0.451 s), the
#: walker's 0.45 s; d 0.25 gives 0.54 s, d 0.3 0.62 s, v 0.45 with d 0.2 0.41 s (docs/sim-mujoco.md,
#: Physics, session 12, the table of psp's step times)
CASSIE_PACE = dict(d=0.2, v_target=0.4)

#: ``pace="cassie_quick"`` (session 13): :data:`CASSIE_PACE` with psp's start from standing at
#: ``v_start`` [m/s] (``KeyframePolicy(v_start=...)``, a departure from the paper's footnote 2,
#: psp.policy) instead of 0.1 m/s and one 0.05 m/s increment per step: the first steps then
#: last 0.48 and 0.44 s, the walker's own step from the first one, where from 0.1 m/s they last
#: 1.14, 0.91, 0.76, 0.65, 0.57, 0.51 s (docs/sim-mujoco.md, Physics, session 13)
CASSIE_QUICK = dict(CASSIE_PACE, v_start=0.35)
PACES = (None, "cassie", "cassie_quick")

#: psp's stairs at Cassie's pace (:func:`paced_stair_footholds`): where the two footholds of a
#: tread lie, from the tread's edge behind [m].  Going down, 0.17 and 0.27 m past the nose behind,
#: inside the cadence walker's tread window there (its ``tread_back`` 0.16 m past the nose to the
#: foot's half-length 0.1 m short of the next nose, session 11): the heel 0.07 m past the nose, the
#: toe 0.03 m short of the next one; going up the mirror image, 0.13 and 0.23 m past the riser
#: behind (the heel 0.03 m past it, the toe 0.07 m short of the riser ahead)
STAIR_OFFSETS = {"down": (0.17, 0.27), "up": (0.13, 0.23)}
#: the level steps of psp's stairs at Cassie's pace [m] (:data:`CASSIE_PACE`'s ``d``)
STAIR_LEVEL_STEP = CASSIE_PACE["d"]


def alternating_actions(rows):
    """DiscreteActions from (heading, length, height, stop) rows, the stance foot alternating from the left."""
    out, foot = [], Foot.LEFT
    for heading, length, height, stop in rows:
        out.append(DiscreteAction(foot, HeadingChange(heading), StepLength(length), StepHeight(height), stop))
        foot = foot.other
    return out


def _walk(n, length="large", height="flat"):
    return [("none", length, height, False)] * n


def _stop():
    return [("none", "small", "flat", True)]


def standing_plan(x: float, y: float, duration: float, z: float = 0.0, half_width: float = 0.12) -> MotionPlan:
    """Both feet down for ``duration`` [s], the CoM 0.8 m above their mid-point."""
    times = np.array([0.0, duration])
    com = np.array([[x, y, z + 0.8]] * 2)
    feet = (Foothold((x, y + half_width, z), 0.0, "left", 0.0, math.inf),
            Foothold((x, y - half_width, z), 0.0, "right", 0.0, math.inf))
    return MotionPlan(times=times, com_pos=com, com_vel=np.zeros((2, 3)), footholds=feet, heading=np.zeros(2))


def paced_actions(rows, d: float):
    """KeyframeActions from (length, stop) rows for straight walking on flat ground at the step
    length ``d`` [m] (``length`` is ignored: every step, the stop's included, is ``d`` long), the
    stance foot alternating from the left."""
    out, foot = [], Foot.LEFT
    for _heading, _length, _height, stop in rows:
        out.append(KeyframeAction(d=d, i_st=foot, c_stop=stop))
        foot = foot.other
    return out


def _paced(rows, pace):
    """psp's trajectory of the straight ``rows`` at ``pace`` (None: the vocabulary's discrete
    actions with psp's default policy; "cassie": :data:`CASSIE_PACE`)."""
    if pace is None:
        return psp_plan(alternating_actions(rows), x=1.0, y=1.35, yaw=0.0, z_foot=0.0)
    return psp_plan(paced_actions(rows, CASSIE_PACE["d"]), x=1.0, y=1.35, yaw=0.0, z_foot=0.0, policy=pace_policy(pace))


def pace_policy(pace: str) -> KeyframePolicy:
    """psp's keyframe policy for a paced plan: "cassie" (:data:`CASSIE_PACE`) or "cassie_quick"
    (:data:`CASSIE_QUICK`, the same with its quick start from standing); ValueError otherwise."""
    if pace is None or pace not in PACES:
        raise ValueError(f"unknown pace {pace!r}; known: {', '.join(p for p in PACES if p)}")
    if pace == "cassie_quick":
        return KeyframePolicy(v_target=CASSIE_QUICK["v_target"], v_start=CASSIE_QUICK["v_start"])
    return KeyframePolicy(v_target=CASSIE_PACE["v_target"])


def paced_stair_footholds(levels, x_first: float, step: float = STAIR_LEVEL_STEP, walk_on: float = 0.6):
    """The sagittal footholds [m] along the heading and their heights, in order, of psp's stairs
    at Cassie's pace (``build("stairs", pace="cassie")``).  ``levels`` are (x_min, x_max, height)
    of the ground's levels along the heading, in order, the first one stood on.  On the first
    level the footholds are ``step`` apart from ``x_first`` while the foot (0.1 m each way) stays
    0.1 m clear of its edge; on a tread (a level shorter than 2 ``step`` + 0.1 m, not the last)
    two footholds at :data:`STAIR_OFFSETS` from its edge behind ("down" or "up" by its height
    against the level before); on a landing ``step`` apart from the first offset as on the first
    level; on the last level ``step`` apart from the first offset for ``walk_on`` [m]."""
    xs, zs = [], []
    for i, (a, b, z) in enumerate(levels):
        last = i == len(levels) - 1
        if i == 0:
            x, end = x_first, b - 0.2
        else:
            offsets = STAIR_OFFSETS["down" if z < levels[i - 1][2] else "up"]
            if not last and b - a < 2 * step + 0.1:
                xs += [a + off for off in offsets]
                zs += [z] * len(offsets)
                continue
            x, end = a + offsets[0], (a + walk_on if last else b - 0.2)
        while x <= end + 1e-9:
            xs.append(x)
            zs.append(z)
            x += step
    return xs, zs


def paced_stairs_trajectory(terrain: Terrain, short: bool, pace: str = "cassie"):
    """psp's plan of the stair cell ``terrain`` at Cassie's pace (:func:`paced_stair_footholds`
    turned into ``KeyframeAction``s, Definition 2.1: ``d`` the foothold's advance along the
    heading, ``dz_foot`` its height change; then a 0.2 m stop) from the default plan's start (the
    CoM's apex over (1.0, 1.35), the stance foot 0.4 m up, psp's footholds 0.01 m ahead of the
    apexes), with :func:`pace_policy`'s policy of ``pace``.  Short: down to the ground; full: down,
    across, up and 0.6 m on."""
    levels, x = [], 0.0
    for st in sorted(terrain.stairs, key=lambda st: st.x_min):
        if st.x_min > x + 1e-9:
            levels.append((x, st.x_min, 0.0))
        levels.append((st.x_min, st.x_max, st.top))
        x = st.x_max
    if short:
        levels = levels[:4] + [(x if len(levels) == 4 else levels[4][0], math.inf, 0.0)]
    xs, zs = paced_stair_footholds(levels, 1.01 + STAIR_LEVEL_STEP)
    acts, foot, x_prev, z_prev = [], Foot.LEFT, 1.01, levels[0][2]
    for xk, zk in zip(xs, zs):
        acts.append(KeyframeAction(d=xk - x_prev, dz_foot=zk - z_prev, i_st=foot))
        foot, x_prev, z_prev = foot.other, xk, zk
    acts.append(KeyframeAction(d=STAIR_LEVEL_STEP, i_st=foot, c_stop=True))
    return psp_plan(acts, x=1.0, y=1.35, yaw=0.0, z_foot=levels[0][2], policy=pace_policy(pace))


def build(name: str, short: bool = False, pace: str | None = None):
    """(terrain, plan, push or None) of scenario ``name``; ``pace`` (scenarios 2, 4 and 5 only):
    None, or "cassie" for psp's plan at :data:`CASSIE_PACE` (the same distance in twice the
    steps: 12 short and 50 full for scenario 2, 6 + 6 short and 6 + 12 full for scenario 4; the
    stairs: the same stair cell, two footholds on each tread, :func:`paced_stair_footholds`), or
    "cassie_quick" for the same with psp's quick start (:data:`CASSIE_QUICK`)."""
    if pace is not None and name not in ("straight", "stop_restart", "stairs"):
        raise ValueError(f"scenario {name!r} has no pace {pace!r} (only straight, stop_restart and stairs)")
    if pace not in PACES:
        raise ValueError(f"unknown pace {pace!r}; known: {', '.join(p for p in PACES if p)}")
    if name == "stand":
        stand = 3.0 if short else 10.0
        terrain = Terrain.flat(2, 2, 0.0)
        plan = standing_plan(2.7, 2.7, stand + 3.0)
        return terrain, plan, Push(start=stand, duration=0.2, force=(0.0, 60.0, 0.0))
    if name == "straight":
        n = 6 if short else 22  # large steps ~0.5 m: 22 steps ~ 10 m
        if pace is not None:
            n = 12 if short else 50  # 0.2 m steps
        plan = motion_plan(_paced(_walk(n) + _stop(), pace))
        span = max(f.position[0] for f in plan.footholds) + 2.0
        cols = max(2, int(math.ceil(span / 2.7)))
        return Terrain.flat(1, cols, 0.0), plan, None
    if name == "turns":
        rows = _walk(2) + [("left", "large", "flat", False)] * 4 + _walk(2 if short else 3)
        if not short:
            rows += [("right", "large", "flat", False)] * 4 + _walk(3)
        rows += _stop()
        plan = motion_plan(psp_plan(alternating_actions(rows), x=4.0, y=4.0, yaw=0.0, z_foot=0.0))
        return Terrain.flat(4, 4, 0.0), plan, None
    if name == "stop_restart":
        rows = _walk(3) + _stop() + _walk(3 if short else 6) + _stop()
        if pace is not None:
            rows = _walk(6) + _stop() + _walk(6 if short else 12) + _stop()
        plan = motion_plan(_paced(rows, pace))
        span = max(f.position[0] for f in plan.footholds) + 2.0
        return Terrain.flat(1, max(2, int(math.ceil(span / 2.7))), 0.0), plan, None
    if name == "stairs":
        down = _walk(2) + [("none", "large", "down1", False)] * 4 + _walk(2)
        up = [("none", "large", "up1", False)] * 4 + _walk(2)
        rows = down + (_stop() if short else up + _stop())
        plan = motion_plan(psp_plan(alternating_actions(rows), x=1.0, y=1.35, yaw=0.0, z_foot=0.4))
        if pace is not None:  # the same stair cell (the default plan's terrain), psp's plan at Cassie's pace
            terrain, _, _ = build("stairs", short=short)
            return terrain, motion_plan(paced_stairs_trajectory(terrain, short, pace)), None
        feet = sorted(plan.footholds, key=lambda f: (f.touchdown, f.position[0]))
        # treads: the height changes half-way between consecutive footholds of different heights
        xs = sorted({round(f.position[0], 6): f.position[2] for f in feet}.items())
        steps = []
        for (xa, za), (xb, zb) in zip(xs, xs[1:]):
            if abs(za - zb) > 1e-9:
                steps.append(((xa + xb) / 2, za, zb))
        return _stair_terrain(plan, steps), plan, None
    raise ValueError(f"unknown scenario {name!r}; known: {', '.join(NAMES)}")


def _stair_terrain(plan: MotionPlan, edges) -> Terrain:
    """Flat ground at 0 with boxes raising each x-interval to its footholds' height."""
    xs = [f.position[0] for f in plan.footholds]
    x_end = max(xs) + 2.0
    heights = {}
    for f in plan.footholds:
        heights.setdefault(round(f.position[0], 6), f.position[2])
    # intervals between the edges take the height of the footholds inside them
    bounds = [0.0] + [e[0] for e in edges] + [x_end]
    stairs = []
    for a, b in zip(bounds, bounds[1:]):
        inside = [h for x, h in heights.items() if a <= x < b]
        top = max(inside) if inside else 0.0
        if top > 1e-9:
            stairs.append(StairStep(a, b, 0.0, 2.7, top))
    cols = max(2, int(math.ceil(x_end / 2.7)))
    return Terrain.flat(1, cols, 0.0, stairs=tuple(stairs))
