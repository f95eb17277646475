"""Clearance of the robot's footprint to static obstacles, measured on the motion plan.

MuJoCo catches a wall contact only in ``gaitkeeper sim``; campaigns never run it.  This check
runs wherever a :class:`sim.plan.MotionPlan` exists (sim and every campaign episode with the
motion layer) and measures, in the ground plane, the robot's footprint against the walls:

- the body: a capsule across the direction of travel at every plan sample -- its axis runs
  through the planned CoM (x, y) along the left-right axis of the planned heading, reaching
  ``BODY_HALF_WIDTH`` to either side, with radius ``BODY_RADIUS`` (so it is
  ``2 * BODY_RADIUS`` long fore and aft).  From MuJoCo Menagerie's
  ``agility_cassie/cassie.xml``: the pelvis's collision capsules (radius 0.095 m at y = +-0.14 m)
  reach 0.235 m to the side and its ellipsoid 0.18 m forward; the hip-pitch capsules (radius
  0.08 m) hang from the hip-roll joints at y = +-0.135 m and swing out with hip roll, so 0.30 m
  bounds the body to the side and 0.18 m fore and aft;
- the feet: Cassie's foot is a capsule of radius 0.02 m and 0.16 m long
  (``left-foot``'s collision geom); here a segment of half-length ``FOOT_HALF_LENGTH`` along the
  foot's yaw with radius ``FOOT_RADIUS`` (1 cm of margin), at every foothold while it stands
  and along the straight path between two consecutive footholds of one foot (the swing), its
  yaw turning linearly from one foothold's to the next.

A static obstacle is the box MuJoCo builds for a wall cell (``sim/world.py``): centred in the
cell, ``WALL_HALF_FRACTION`` of the cell size either side; a foot whose centre is beyond the map's
edge (off the floor of the map's cells) counts as a contact with the edge.  Walls count at any
height: MuJoCo's wall boxes are 1 m tall from the lower floor, so a hip can pass above one next
to the upper floor unnoticed there; the navigation abstraction promises the robot its free cells.  A *contact* is a time interval in which some part of the footprint overlaps a
box (clearance < 0) or a foot stands beyond the map's edge; every contact is a collision.  Returns the smallest clearance too, so a
near miss is visible before it becomes a contact.
"""

from __future__ import annotations

import math

import numpy as np

#: Cassie's body footprint (module docstring) [m]: half its width, and the capsule's radius
#: (= half its depth fore and aft).
BODY_HALF_WIDTH = 0.30
BODY_RADIUS = 0.18
#: A foot's footprint (module docstring) [m].
FOOT_HALF_LENGTH = 0.08
FOOT_RADIUS = 0.03
#: Points per capsule axis: the distance to a box is convex along a segment, so sampling the
#: axis at this many points errs by well under a millimetre at these lengths.
AXIS_POINTS = 9
#: A wall cell's box as sim/world.py builds it: 0.45 of the cell size either side of its centre.
WALL_HALF_FRACTION = 0.45


def _boxes(terrain) -> np.ndarray:
    """(n, 4) x0, x1, y0, y1 of the static obstacle boxes, sorted by cell."""
    out = []
    for cell in sorted(terrain.obstacles):
        x, y = terrain.cell_center(cell)
        h = WALL_HALF_FRACTION * terrain.cell_size
        out.append((x - h, x + h, y - h, y + h))
    return np.asarray(out, dtype=float).reshape(-1, 4)


def _point_box_distance(px: np.ndarray, py: np.ndarray, boxes: np.ndarray) -> np.ndarray:
    """(len(px), len(boxes)) Euclidean distances of points to boxes (0 inside)."""
    dx = np.maximum(np.maximum(boxes[None, :, 0] - px[:, None], px[:, None] - boxes[None, :, 1]), 0.0)
    dy = np.maximum(np.maximum(boxes[None, :, 2] - py[:, None], py[:, None] - boxes[None, :, 3]), 0.0)
    return np.hypot(dx, dy)


def _intervals(times: np.ndarray, touching: np.ndarray) -> list[tuple[float, float]]:
    """Maximal runs of ``touching`` as (start, end) times."""
    out = []
    start = None
    for t, on in zip(times, touching):
        if on and start is None:
            start = t
        elif not on and start is not None:
            out.append((start, prev))
            start = None
        prev = t
    if start is not None:
        out.append((start, float(times[-1])))
    return out


def _swing_samples(plan, step: float = 0.05):
    """Points along every foot's path (standing footholds and swing segments), sorted by time:
    x, y, the time at which the foot is there, which foot it is, its yaw, and whether it is
    swinging there (False: standing on a foothold)."""
    xs, ys, ts, who, yaws, swing = [], [], [], [], [], []
    for foot in ("left", "right"):
        seq = plan.foot_sequence(foot)
        for k, f in enumerate(seq):
            t_on = max(f.touchdown, float(plan.times[0]))
            xs.append(f.position[0]), ys.append(f.position[1]), ts.append(t_on), who.append(foot)
            yaws.append(f.yaw), swing.append(False)
            if k + 1 < len(seq):
                g = seq[k + 1]
                a, b = np.asarray(f.position[:2]), np.asarray(g.position[:2])
                n = max(2, int(math.ceil(float(np.hypot(*(b - a))) / step)) + 1)
                t0 = f.liftoff if math.isfinite(f.liftoff) else g.touchdown
                for s in np.linspace(0.0, 1.0, n)[1:-1]:
                    p = a + s * (b - a)
                    xs.append(p[0]), ys.append(p[1]), ts.append(t0 + s * (g.touchdown - t0)), who.append(foot)
                    yaws.append(f.yaw + s * (g.yaw - f.yaw)), swing.append(True)
    order = np.argsort(np.asarray(ts, dtype=float), kind="stable")
    return (np.asarray(xs, dtype=float)[order], np.asarray(ys, dtype=float)[order],
            np.asarray(ts, dtype=float)[order], [who[i] for i in order], np.asarray(yaws, dtype=float)[order],
            np.asarray(swing, dtype=bool)[order])


def _capsule_clearance(px, py, ax, ay, half: float, radius: float, boxes: np.ndarray):
    """Per capsule (axis centre (px, py), unit axis direction (ax, ay), axis half-length
    ``half``, ``radius``): the smallest distance to the boxes minus the radius, and the index
    of the nearest box."""
    s = np.linspace(-half, half, AXIS_POINTS)
    qx = (px[:, None] + s[None, :] * ax[:, None]).ravel()
    qy = (py[:, None] + s[None, :] * ay[:, None]).ravel()
    d = _point_box_distance(qx, qy, boxes).reshape(len(px), AXIS_POINTS, len(boxes)).min(axis=1)
    nearest = np.argmin(d, axis=1)
    return d[np.arange(len(px)), nearest] - radius, nearest


def _move_at(moves, t: float) -> str:
    """The entry of ``moves`` ((start time, text) in time order) under way at time ``t``."""
    if not moves:
        return ""
    k = int(np.searchsorted(np.asarray([m[0] for m in moves], dtype=float), t, side="right")) - 1
    return moves[max(k, 0)][1]


def _cell_name(terrain, x: float, y: float) -> str:
    cell = terrain.cell_of(x, y)
    return "off the map" if cell is None else f"r{cell[0]}c{cell[1]}"


def check_clearance(plan, terrain, moves=()) -> dict:
    """Measure the footprint of ``plan`` (a MotionPlan) against ``terrain``'s static obstacles
    and the map's border (module docstring).  ``moves``: (start time [s], text) of each
    navigation step in time order (:func:`sim.motion.build_motion` names the step and the play
    of the action game), so that a contact says what the robot was doing.

    Returns ``{"static_contacts": n, "min_static_clearance": metres (body or foot, whichever
    is closer; negative = overlap), "min_body_clearance", "min_foot_clearance",
    "static_contact_details": up to 10 lines, "static_contact_records": the same contacts as
    dicts}``.  A contact names its time interval, the part (the body's capsule of half-width
    BODY_HALF_WIDTH, or a foot standing or swinging), the wall cell (or the map's edge) it
    touches, its depth (the largest overlap in the interval [m]) and where that is: the point,
    the cell the part is in, and the entry of ``moves`` under way then."""
    boxes = _boxes(terrain)
    walls = sorted(terrain.obstacles)
    width, height = terrain.extent
    details: list[str] = []
    records: list[dict] = []
    contacts = 0
    mins = {}
    cx, cy = np.asarray(plan.com_pos[:, 0], dtype=float), np.asarray(plan.com_pos[:, 1], dtype=float)
    heading = np.asarray(plan.heading, dtype=float)
    fx, fy, ft, fwho, fyaw, fswing = _swing_samples(plan)
    parts = [("body", cx, cy, np.asarray(plan.times, dtype=float), -np.sin(heading), np.cos(heading),
              BODY_HALF_WIDTH - BODY_RADIUS, BODY_RADIUS, None)]
    for foot in ("left", "right"):  # each foot's own time line: its contacts are its own intervals
        mine = np.asarray([w == foot for w in fwho], dtype=bool)
        parts.append((f"{foot} foot", fx[mine], fy[mine], ft[mine], np.cos(fyaw[mine]), np.sin(fyaw[mine]),
                      FOOT_HALF_LENGTH, FOOT_RADIUS, fswing[mine]))
    for part, px, py, times, ax, ay, half, radius, swinging in parts:
        if len(px) == 0:
            mins[part] = math.inf
            continue
        # the map's edge is the floor's: a foot whose centre is beyond it steps off the floor (a
        # toe may overhang it, the body may lean over it)
        edge = (np.minimum(np.minimum(px, width - px), np.minimum(py, height - py))
                if part != "body" else np.full(len(px), math.inf))
        if len(boxes):
            wall, nearest = _capsule_clearance(px, py, ax, ay, half, radius, boxes)
        else:
            nearest = np.zeros(len(px), dtype=int)
            wall = np.full(len(px), math.inf)
        clearance = np.minimum(wall, edge)
        mins[part] = float(clearance.min())
        touching = clearance < 0.0
        for start, end in _intervals(times, touching):
            contacts += 1
            lo = int(np.searchsorted(times, start, side="left"))
            hi = int(np.searchsorted(times, end, side="right"))
            i = lo + int(np.argmin(np.where(touching[lo:hi], clearance[lo:hi], np.inf)))  # the deepest sample
            what = "wall r{}c{}".format(*walls[int(nearest[i])]) if wall[i] <= edge[i] else "the map's edge"
            if part == "body":
                which = f"body (half-width {BODY_HALF_WIDTH:.2f} m)"
            else:
                which = f"{part} ({'swinging' if swinging[i] else 'standing'})"
            record = {"t_start": round(float(start), 3), "t_end": round(float(end), 3), "part": which,
                      "touches": what, "depth": round(float(-clearance[i]), 4),
                      "at": [round(float(px[i]), 3), round(float(py[i]), 3)],
                      "cell": _cell_name(terrain, float(px[i]), float(py[i])), "move": _move_at(moves, float(times[i]))}
            if len(details) < 10:
                records.append(record)
                details.append(f"t={start:.2f}-{end:.2f} s: {which} {record['depth']:.3f} m into {what} "
                               f"at ({px[i]:.2f}, {py[i]:.2f}) in {record['cell']}"
                               + (f"; {record['move']}" if record["move"] else ""))
    return {"static_contacts": contacts, "min_static_clearance": min(mins.values()),
            "min_body_clearance": mins["body"], "min_foot_clearance": min(mins["left foot"], mins["right foot"]),
            "static_contact_details": details, "static_contact_records": records}
