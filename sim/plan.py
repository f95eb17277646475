"""Plain-data inputs of the MuJoCo world (docs/sim-mujoco.md, *Inputs*): :class:`Terrain` and :class:`MotionPlan`.

The executor (``sim/executor.py``) builds these from the map of the spec and from psp's
trajectories; ``sim/world.py``, ``sim/cassie.py`` and ``sim/render.py`` read them.  They hold
only numbers, tuples and numpy arrays (no automata, no MuJoCo objects), are immutable, and
round-trip through JSON (:func:`terrain_to_dict` / :func:`terrain_from_dict`,
:func:`plan_to_dict` / :func:`plan_from_dict`).

Units: metres, seconds, radians.  Yaw is measured counter-clockwise from world +x (east), the
convention of specs/action.ltl (``heading * 22.5 deg``).

World frame of the coarse grid (paper Sec. IV-A, Fig. 7: cells of 2.7 m):

* cell ``(row, col)`` covers ``x in [col*s, (col+1)*s]`` and ``y in [(rows-1-row)*s, (rows-row)*s]``
  with ``s = cell_size``; row 0 is the *north* (top) row of the ASCII map, so heading "N"
  (+y, heading 4 of specs/action.ltl) goes from row r to row r-1 and heading "E" (+x, heading 0) from col c to c+1;
* ``z`` is up; a cell's ground is flat at ``ground[row][col]``; stair steps are boxes standing on
  the ground, so the fine height at a point is the largest of the cell's ground and the tops of the
  steps covering it (:meth:`Terrain.height_at`).  Put a flight of stairs on the *lower* level,
  rising towards the higher one (see :func:`stair_flight`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Iterable, Mapping, Sequence

import numpy as np

Cell = tuple[int, int]

#: Coarse cell size of the paper's navigation grid [m] (Sec. IV-A).
CELL_SIZE = 2.7

LEFT = "left"
RIGHT = "right"


# --------------------------------------------------------------------------------------------
# Terrain
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class StairStep:
    """One stair step: an axis-aligned box from the ground up to ``top`` [m] over the rectangle
    ``[x_min, x_max] x [y_min, y_max]`` [m]."""

    x_min: float
    x_max: float
    y_min: float
    y_max: float
    top: float

    def __post_init__(self) -> None:
        if not (self.x_max > self.x_min and self.y_max > self.y_min):
            raise ValueError(f"empty stair step {self!r}")

    def contains(self, x: float, y: float) -> bool:
        """True when the point (x, y) lies on the step (closed rectangle)."""
        return self.x_min <= x <= self.x_max and self.y_min <= y <= self.y_max


def stair_flight(
    start: tuple[float, float],
    yaw: float,
    width: float,
    depth: float,
    tops: Sequence[float],
) -> tuple[StairStep, ...]:
    """Steps of a straight flight of stairs.

    Reads: ``start`` (x, y) [m], the middle of the flight's first edge; ``yaw`` [rad], the
    walking direction, which must be a multiple of pi/2 (steps are axis-aligned boxes);
    ``width`` [m] across the flight; ``depth`` [m] of each step along ``yaw``; ``tops`` [m],
    the absolute top height of each step in walking order.
    Returns one :class:`StairStep` per entry of ``tops``; step ``k`` spans
    ``[k*depth, (k+1)*depth]`` along ``yaw`` from ``start``.
    """
    quarter = round(yaw / (math.pi / 2))
    if abs(yaw - quarter * math.pi / 2) > 1e-9:
        raise ValueError(f"stair yaw must be a multiple of pi/2, got {yaw!r}")
    dx, dy = round(math.cos(yaw)), round(math.sin(yaw))
    x0, y0 = start
    steps = []
    for k, top in enumerate(tops):
        a, b = k * depth, (k + 1) * depth
        ax, ay = x0 + dx * a, y0 + dy * a
        bx, by = x0 + dx * b, y0 + dy * b
        # the across-flight half width lies along the perpendicular axis
        hx, hy = abs(dy) * width / 2, abs(dx) * width / 2
        steps.append(
            StairStep(
                x_min=min(ax, bx) - hx,
                x_max=max(ax, bx) + hx,
                y_min=min(ay, by) - hy,
                y_max=max(ay, by) + hy,
                top=float(top),
            )
        )
    return tuple(steps)


@dataclass(frozen=True)
class Terrain:
    """The coarse grid map as geometry (paper Sec. IV-A, Fig. 7).

    Fields:
      ``rows``, ``cols``: grid size; ``cell_size`` [m] (default 2.7 m, the paper's);
      ``ground``: ``rows`` tuples of ``cols`` floats, the flat ground height of each cell [m]
      (two rooms at different heights = two groups of cells with different values);
      ``obstacles``: static obstacle cells (drawn as boxes of height ``obstacle_height``);
      ``stairs``: stair steps (:class:`StairStep`), boxes standing on the ground;
      ``goals``: goal cells (drawn green in the top-down figure);
      ``names``: optional cell names (e.g. ``{"pickup": (0, 3)}``) for labels;
      ``obstacle_radius`` [m]: radius of the mobile-robot obstacle (a cylinder in MuJoCo);
      ``obstacle_height`` [m]: height of static obstacle boxes above their cell's ground.
    """

    rows: int
    cols: int
    ground: tuple[tuple[float, ...], ...]
    cell_size: float = CELL_SIZE
    obstacles: frozenset[Cell] = frozenset()
    stairs: tuple[StairStep, ...] = ()
    goals: tuple[Cell, ...] = ()
    names: Mapping[str, Cell] = field(default_factory=dict)
    obstacle_radius: float = 0.35
    obstacle_height: float = 1.0

    def __post_init__(self) -> None:
        if self.rows < 1 or self.cols < 1:
            raise ValueError("terrain needs at least one row and one column")
        if len(self.ground) != self.rows or any(len(r) != self.cols for r in self.ground):
            raise ValueError(f"ground must be {self.rows} rows of {self.cols} heights")
        object.__setattr__(self, "ground", tuple(tuple(float(h) for h in r) for r in self.ground))
        object.__setattr__(self, "obstacles", frozenset((int(r), int(c)) for r, c in self.obstacles))
        object.__setattr__(self, "stairs", tuple(self.stairs))
        object.__setattr__(self, "goals", tuple((int(r), int(c)) for r, c in self.goals))
        object.__setattr__(self, "names", dict(self.names))
        for cell in (*self.obstacles, *self.goals, *self.names.values()):
            if not self.in_grid(cell):
                raise ValueError(f"cell {cell} is outside the {self.rows}x{self.cols} grid")

    # -- grid <-> world ---------------------------------------------------------------------

    @classmethod
    def flat(cls, rows: int, cols: int, height: float = 0.0, **kw) -> "Terrain":
        """A grid whose cells all have ground ``height`` [m]; other fields from ``kw``."""
        return cls(rows=rows, cols=cols, ground=tuple((height,) * cols for _ in range(rows)), **kw)

    def in_grid(self, cell: Cell) -> bool:
        r, c = cell
        return 0 <= r < self.rows and 0 <= c < self.cols

    def cell_center(self, cell: Cell) -> tuple[float, float]:
        """World (x, y) [m] of the centre of ``cell`` = (row, col)."""
        r, c = cell
        s = self.cell_size
        return ((c + 0.5) * s, (self.rows - 1 - r + 0.5) * s)

    def cell_bounds(self, cell: Cell) -> tuple[float, float, float, float]:
        """(x_min, x_max, y_min, y_max) [m] of ``cell``."""
        r, c = cell
        s = self.cell_size
        return (c * s, (c + 1) * s, (self.rows - 1 - r) * s, (self.rows - r) * s)

    def cell_of(self, x: float, y: float) -> Cell | None:
        """The cell holding point (x, y), or None outside the grid (edges belong to the cell
        with the larger column / the smaller row)."""
        s = self.cell_size
        c = math.floor(x / s)
        r = self.rows - 1 - math.floor(y / s)
        return (r, c) if self.in_grid((r, c)) else None

    @property
    def extent(self) -> tuple[float, float]:
        """World size (x, y) [m] of the grid."""
        return (self.cols * self.cell_size, self.rows * self.cell_size)

    # -- heights ----------------------------------------------------------------------------

    def ground_height(self, cell: Cell) -> float:
        r, c = cell
        return self.ground[r][c]

    def height_at(self, x: float, y: float) -> float:
        """Fine terrain height [m] at (x, y): the cell's ground raised by any stair step there.
        Outside the grid, the nearest cell's ground.  Static obstacle boxes are not terrain
        (walking into them is a collision, not a foothold)."""
        s = self.cell_size
        c = min(max(math.floor(x / s), 0), self.cols - 1)
        r = min(max(self.rows - 1 - math.floor(y / s), 0), self.rows - 1)
        h = self.ground[r][c]
        for step in self.stairs:
            if step.contains(x, y) and step.top > h:
                h = step.top
        return h

    def heights_at(self, xy: np.ndarray) -> np.ndarray:
        """Vectorised :meth:`height_at` over points ``xy`` of shape (..., 2)."""
        xy = np.asarray(xy, dtype=float)
        flat = xy.reshape(-1, 2)
        out = np.array([self.height_at(px, py) for px, py in flat])
        return out.reshape(xy.shape[:-1])


# --------------------------------------------------------------------------------------------
# Motion plan
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Foothold:
    """One step of the foothold sequence (paper Sec. II: keyframe = foot placement).

    ``foot`` ("left"/"right") stands at ``position`` (x, y, z) [m] — z is the sole height, i.e.
    the terrain height there — with yaw ``yaw`` [rad] from ``touchdown`` to ``liftoff`` [s].
    While it stands it is the stance foot.  The first footholds of each foot may have a
    ``touchdown`` at or before the plan's first time (the initial stance); the last ones a
    ``liftoff`` of ``math.inf`` (they stay down)."""

    position: tuple[float, float, float]
    yaw: float
    foot: str
    touchdown: float
    liftoff: float

    def __post_init__(self) -> None:
        if self.foot not in (LEFT, RIGHT):
            raise ValueError(f"foot must be 'left' or 'right', got {self.foot!r}")
        if not self.liftoff >= self.touchdown:
            raise ValueError(f"liftoff {self.liftoff} before touchdown {self.touchdown}")
        object.__setattr__(self, "position", tuple(float(v) for v in self.position))


@dataclass(frozen=True)
class CoarseState:
    """The task planner's view at one coarse decision (paper Sec. IV, Fig. 7), for the
    top-down figure and the metrics.  ``time`` [s]; ``robot_cell``; ``heading`` (specs/action.ltl's index
    0..15, or None); ``obstacle_cell``: where the obstacle really is; ``obstacle_visible``:
    whether the robot sees it; ``visible_cells``: cells the robot sees; ``belief_cells``: cells
    where the planner believes the obstacle may be (a single cell when visible); ``others``:
    with several obstacles, the second and further ones as ``(obstacle_cell, obstacle_visible,
    belief_cells)``, in the spec's declaration order."""

    time: float
    robot_cell: Cell
    heading: int | None = None
    obstacle_cell: Cell | None = None
    obstacle_visible: bool = False
    visible_cells: frozenset[Cell] = frozenset()
    belief_cells: frozenset[Cell] = frozenset()
    others: tuple = ()

    @property
    def obstacles(self) -> tuple:
        """Every obstacle as ``(cell, visible, belief_cells)``, the first one first."""
        return ((self.obstacle_cell, self.obstacle_visible, self.belief_cells), *self.others)

    def __post_init__(self) -> None:
        object.__setattr__(self, "robot_cell", _cell(self.robot_cell))
        if self.obstacle_cell is not None:
            object.__setattr__(self, "obstacle_cell", _cell(self.obstacle_cell))
        object.__setattr__(self, "visible_cells", frozenset(map(_cell, self.visible_cells)))
        object.__setattr__(self, "belief_cells", frozenset(map(_cell, self.belief_cells)))
        object.__setattr__(self, "others", tuple((None if c is None else _cell(c), bool(v), frozenset(map(_cell, b)))
                                                 for c, v, b in self.others))


@dataclass(frozen=True, eq=False)
class MotionPlan:
    """A whole run as time series (what the executor produces, docs/sim-mujoco.md, *Inputs*).

    Fields (N samples, M obstacle samples; arrays are copied and made read-only):
      ``times`` (N,) [s], strictly increasing;
      ``com_pos`` (N, 3) [m] and ``com_vel`` (N, 3) [m/s]: the CoM of psp's prismatic
      inverted pendulum (paper Sec. II), in world coordinates (z absolute, not above ground);
      ``footholds``: the :class:`Foothold` sequence in touchdown order (both feet);
      ``heading`` (N,) [rad] or None: the torso yaw; when None it is interpolated from the
      stance footholds' yaw (:meth:`torso_yaw`);
      ``obstacle_times`` (M,) [s] and ``obstacle_xy`` (M, 2) [m]: the mobile robot's centre
      (M may be 0: no obstacle);
      ``other_obstacles``: with several obstacles, the tracks ``(times (M_k,), xy (M_k, 2))`` of
      the second and further ones, in the spec's declaration order;
      ``coarse``: :class:`CoarseState` snapshots, one per coarse decision;
      ``info``: free-form JSON-able metadata (spec name, seed, ...).
    """

    times: np.ndarray
    com_pos: np.ndarray
    com_vel: np.ndarray
    footholds: tuple[Foothold, ...]
    heading: np.ndarray | None = None
    obstacle_times: np.ndarray = field(default_factory=lambda: np.zeros(0))
    obstacle_xy: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    coarse: tuple[CoarseState, ...] = ()
    info: Mapping[str, object] = field(default_factory=dict)
    other_obstacles: tuple = ()

    def __post_init__(self) -> None:
        def arr(name, shape_tail):
            a = np.array(getattr(self, name), dtype=float)
            if a.ndim != 1 + len(shape_tail) or a.shape[1:] != shape_tail:
                raise ValueError(f"{name} must have shape (n, {', '.join(map(str, shape_tail))})"
                                 if shape_tail else f"{name} must be one-dimensional")
            a.setflags(write=False)
            object.__setattr__(self, name, a)
            return a

        t = arr("times", ())
        if t.size < 1:
            raise ValueError("a motion plan needs at least one sample")
        if np.any(np.diff(t) <= 0):
            raise ValueError("times must be strictly increasing")
        for name in ("com_pos", "com_vel"):
            if arr(name, (3,)).shape[0] != t.size:
                raise ValueError(f"{name} needs one row per time")
        if self.heading is not None and arr("heading", ()).shape[0] != t.size:
            raise ValueError("heading needs one value per time")
        ot = arr("obstacle_times", ())
        if arr("obstacle_xy", (2,)).shape[0] != ot.size:
            raise ValueError("obstacle_xy needs one row per obstacle time")
        if np.any(np.diff(ot) <= 0):
            raise ValueError("obstacle_times must be strictly increasing")
        others = []
        for k, (times, xy) in enumerate(self.other_obstacles):
            times, xy = np.array(times, dtype=float).reshape(-1), np.array(xy, dtype=float).reshape(-1, 2)
            if times.size != xy.shape[0] or np.any(np.diff(times) <= 0):
                raise ValueError(f"other_obstacles[{k}] needs strictly increasing times, one xy row each")
            times.setflags(write=False), xy.setflags(write=False)
            others.append((times, xy))
        object.__setattr__(self, "other_obstacles", tuple(others))
        object.__setattr__(self, "footholds", tuple(self.footholds))
        object.__setattr__(self, "coarse", tuple(self.coarse))
        object.__setattr__(self, "info", dict(self.info))
        object.__setattr__(self, "_sequences", {
            foot: tuple(sorted((f for f in self.footholds if f.foot == foot), key=lambda f: f.touchdown))
            for foot in (LEFT, RIGHT)})
        for foot in (LEFT, RIGHT):
            seq = self.foot_sequence(foot)
            if not seq:
                raise ValueError(f"no foothold for the {foot} foot")
            for a, b in zip(seq, seq[1:]):
                if b.touchdown < a.liftoff:
                    raise ValueError(f"{foot} foot touches down at {b.touchdown} before lifting off at {a.liftoff}")

    # -- queries ----------------------------------------------------------------------------

    @property
    def duration(self) -> float:
        return float(self.times[-1] - self.times[0])

    def foot_sequence(self, foot: str) -> tuple[Foothold, ...]:
        """The footholds of one foot in touchdown order."""
        return self._sequences[foot]

    def com_at(self, t: float) -> np.ndarray:
        """CoM position [m] at time ``t`` (linear interpolation, clamped to the plan)."""
        return np.array([np.interp(t, self.times, self.com_pos[:, k]) for k in range(3)])

    def obstacle_at(self, t: float) -> np.ndarray | None:
        """Obstacle centre (x, y) [m] at ``t`` (linear interpolation, clamped), or None."""
        if self.obstacle_times.size == 0:
            return None
        return np.array([np.interp(t, self.obstacle_times, self.obstacle_xy[:, k]) for k in range(2)])

    def obstacle_tracks(self) -> tuple:
        """Every obstacle's track ``(times, xy)``, the first one first (none without obstacles)."""
        first = ((self.obstacle_times, self.obstacle_xy),) if self.obstacle_times.size else ()
        return first + self.other_obstacles

    def obstacles_at(self, t: float) -> list:
        """Every obstacle's centre (x, y) [m] at ``t`` (interpolated, clamped), the first first."""
        return [np.array([np.interp(t, times, xy[:, k]) for k in range(2)]) for times, xy in self.obstacle_tracks()]

    def torso_yaw(self, t: float) -> float:
        """Torso yaw [rad] at ``t``: ``heading`` interpolated on the unwrapped angle when given;
        otherwise the mean yaw of the two feet's current (or last) footholds."""
        if self.heading is not None:
            return float(np.interp(t, self.times, np.unwrap(self.heading)))
        yaws = []
        for foot in (LEFT, RIGHT):
            seq = self.foot_sequence(foot)
            current = seq[0]
            for f in seq:
                if f.touchdown <= t:
                    current = f
            yaws.append(current.yaw)
        a, b = yaws
        return a + math.remainder(b - a, 2 * math.pi) / 2

    def stance_feet(self, t: float) -> tuple[str, ...]:
        """Feet on the ground at ``t`` (one in single support, two in double support)."""
        return tuple(foot for foot in (LEFT, RIGHT)
                     if any(f.touchdown <= t <= f.liftoff for f in self.foot_sequence(foot)))


# --------------------------------------------------------------------------------------------
# JSON round trip (deterministic: keys sorted by json.dumps(sort_keys=True) at the caller)
# --------------------------------------------------------------------------------------------


def _cell(c: Iterable[int]) -> Cell:
    r, k = c
    return (int(r), int(k))


def _num(v: float):
    """JSON-safe float (+-inf as the strings "inf" / "-inf")."""
    if math.isinf(v):
        return "inf" if v > 0 else "-inf"
    return float(v)


def _unnum(v) -> float:
    return float(v)  # float() reads "inf" and "-inf" too


def terrain_to_dict(t: Terrain) -> dict:
    """A JSON-able dict of ``t`` (cells as [row, col] lists, sorted)."""
    return {
        "rows": t.rows, "cols": t.cols, "cell_size": t.cell_size,
        "ground": [list(r) for r in t.ground],
        "obstacles": sorted([list(c) for c in t.obstacles]),
        "stairs": [[s.x_min, s.x_max, s.y_min, s.y_max, s.top] for s in t.stairs],
        "goals": [list(c) for c in t.goals],
        "names": {k: list(v) for k, v in sorted(t.names.items())},
        "obstacle_radius": t.obstacle_radius, "obstacle_height": t.obstacle_height,
    }


def terrain_from_dict(d: Mapping) -> Terrain:
    """Inverse of :func:`terrain_to_dict`."""
    return Terrain(
        rows=int(d["rows"]), cols=int(d["cols"]), cell_size=float(d["cell_size"]),
        ground=tuple(tuple(r) for r in d["ground"]),
        obstacles=frozenset(_cell(c) for c in d["obstacles"]),
        stairs=tuple(StairStep(*map(float, s)) for s in d["stairs"]),
        goals=tuple(_cell(c) for c in d["goals"]),
        names={k: _cell(v) for k, v in d["names"].items()},
        obstacle_radius=float(d["obstacle_radius"]), obstacle_height=float(d["obstacle_height"]),
    )


def plan_to_dict(p: MotionPlan) -> dict:
    """A JSON-able dict of ``p``."""
    return {
        "times": p.times.tolist(), "com_pos": p.com_pos.tolist(), "com_vel": p.com_vel.tolist(),
        "heading": None if p.heading is None else p.heading.tolist(),
        "footholds": [
            {"position": list(f.position), "yaw": f.yaw, "foot": f.foot,
             "touchdown": _num(f.touchdown), "liftoff": _num(f.liftoff)}
            for f in p.footholds
        ],
        "obstacle_times": p.obstacle_times.tolist(), "obstacle_xy": p.obstacle_xy.tolist(),
        "coarse": [
            {"time": c.time, "robot_cell": list(c.robot_cell), "heading": c.heading,
             "obstacle_cell": None if c.obstacle_cell is None else list(c.obstacle_cell),
             "obstacle_visible": c.obstacle_visible,
             "visible_cells": sorted(map(list, c.visible_cells)),
             "belief_cells": sorted(map(list, c.belief_cells)),
             **({"others": [{"obstacle_cell": None if o is None else list(o), "obstacle_visible": v,
                             "belief_cells": sorted(map(list, b))} for o, v, b in c.others]} if c.others else {})}
            for c in p.coarse
        ],
        "info": dict(p.info),
        **({"other_obstacles": [{"times": t.tolist(), "xy": xy.tolist()} for t, xy in p.other_obstacles]}
           if p.other_obstacles else {}),
    }


def plan_from_dict(d: Mapping) -> MotionPlan:
    """Inverse of :func:`plan_to_dict`."""
    return MotionPlan(
        times=np.array(d["times"], dtype=float),
        com_pos=np.array(d["com_pos"], dtype=float).reshape(-1, 3),
        com_vel=np.array(d["com_vel"], dtype=float).reshape(-1, 3),
        heading=None if d.get("heading") is None else np.array(d["heading"], dtype=float),
        footholds=tuple(
            Foothold(position=tuple(f["position"]), yaw=float(f["yaw"]), foot=f["foot"],
                     touchdown=_unnum(f["touchdown"]), liftoff=_unnum(f["liftoff"]))
            for f in d["footholds"]
        ),
        obstacle_times=np.array(d.get("obstacle_times", []), dtype=float),
        obstacle_xy=np.array(d.get("obstacle_xy", []), dtype=float).reshape(-1, 2),
        coarse=tuple(
            CoarseState(time=float(c["time"]), robot_cell=_cell(c["robot_cell"]), heading=c["heading"],
                        obstacle_cell=None if c["obstacle_cell"] is None else _cell(c["obstacle_cell"]),
                        obstacle_visible=bool(c["obstacle_visible"]),
                        visible_cells=frozenset(map(_cell, c["visible_cells"])),
                        belief_cells=frozenset(map(_cell, c["belief_cells"])),
                        others=tuple((None if o["obstacle_cell"] is None else _cell(o["obstacle_cell"]),
                                      bool(o["obstacle_visible"]), frozenset(map(_cell, o["belief_cells"])))
                                     for o in c.get("others", ())))
            for c in d.get("coarse", [])
        ),
        info=dict(d.get("info", {})),
        other_obstacles=tuple((np.array(o["times"], dtype=float), np.array(o["xy"], dtype=float).reshape(-1, 2))
                              for o in d.get("other_obstacles", ())),
    )


# --------------------------------------------------------------------------------------------
# A synthetic scenario (for tests, benches and demos, until and besides the executor)
# --------------------------------------------------------------------------------------------


def synthetic_scenario(step_time: float = 0.4, double_support: float = 0.08,
                       com_height: float = 1.0, hip_width: float = 0.135) -> tuple[Terrain, MotionPlan]:
    """A hand-made 2x3 world and walk: straight east in the upper room, a 90-degree right turn
    in four 22.5-degree steps, then down a stair (0.3 m room, two 0.1 m treads) south into the lower room, stop.

    The centre line is built from simple formulas (step length 0.35 m east, 0.3 m turning,
    0.4 m south = the tread depth, so every southward foothold lands in the middle of a tread);
    feet sit ``hip_width`` [m] either side of it; foothold j touches down at ``j*step_time`` and
    the previous one of the same foot lifts off ``double_support`` [s] after the other foot's
    touchdown.  The CoM passes over the centre-line point of the stance step at mid-step (the
    pendulum's apex, paper Sec. II), ``com_height`` [m] above the terrain there, interpolated
    monotonically (PCHIP) in time.  A mobile robot paces north-south in cell (1, 2).
    Returns (terrain, plan)."""
    from scipy.interpolate import PchipInterpolator

    s = CELL_SIZE
    upper, lower = 0.3, 0.0
    edge = s  # y of the boundary between row 0 (north, upper room) and row 1 (south)
    tread = 0.4
    # centre line, before the y shift that aligns the southward steps with the treads
    pts = [np.array([s / 2, 1.5 * s])]
    heads = [0.0]
    for _ in range(5):
        pts.append(pts[-1] + 0.35 * np.array([1.0, 0.0]))
        heads.append(0.0)
    for k in range(1, 5):
        th = -k * math.pi / 8
        pts.append(pts[-1] + 0.3 * np.array([math.cos(th), math.sin(th)]))
        heads.append(th)
    y_turned = pts[-1][1]
    shift = (edge + tread / 2 - y_turned) % tread
    pts = [p + np.array([0.0, shift]) for p in pts]
    while pts[-1][1] > 1.2:
        pts.append(pts[-1] + np.array([0.0, -tread]))
        heads.append(-math.pi / 2)
    x_stair = float(pts[-1][0])
    steps = stair_flight((x_stair, edge), yaw=-math.pi / 2, width=1.0, depth=tread, tops=(0.2, 0.1))
    terrain = Terrain(rows=2, cols=3, ground=((upper,) * 3, (lower,) * 3), obstacles={(0, 2)},
                      stairs=steps, goals=((0, 0), (1, 1)), names={"start": (0, 0), "goal": (1, 1)})

    n = len(pts) - 1
    normal = lambda th: np.array([-math.sin(th), math.cos(th)])  # noqa: E731
    T, ds = step_time, double_support
    t_td = [j * T for j in range(n + 2)]

    def hold(foot, p, th, td, lo):
        side = 1.0 if foot == LEFT else -1.0
        xy = p + side * hip_width * normal(th)
        return Foothold((xy[0], xy[1], terrain.height_at(*xy)), th, foot, td, lo)

    feet = [hold(LEFT, pts[0], heads[0], 0.0, ds), hold(RIGHT, pts[0], heads[0], 0.0, t_td[1] + ds)]
    for j in range(1, n + 1):
        foot = LEFT if j % 2 else RIGHT
        lo = t_td[j + 1] + ds if j < n else math.inf
        feet.append(hold(foot, pts[j], heads[j], t_td[j], lo))
    last = RIGHT if n % 2 else LEFT  # the closing step brings the other foot alongside
    feet.append(hold(last, pts[n], heads[n], t_td[n + 1], math.inf))

    knots_t = [0.0] + [t_td[j] + T / 2 for j in range(1, n + 1)] + [t_td[n + 1] + T]
    knots_p = [pts[0]] + pts[1:] + [pts[n]]
    knots_z = [terrain.height_at(*p) + com_height for p in knots_p]
    knots = np.column_stack([np.array(knots_p), knots_z])
    spline = PchipInterpolator(knots_t, knots, axis=0)
    times = np.round(np.arange(0.0, knots_t[-1] + 1e-9, 0.01), 6)
    com = spline(times)
    vel = spline(times, 1)
    ot = np.linspace(0.0, times[-1], 9)
    oy = 1.35 + 0.8 * np.sin(np.linspace(0.0, 2 * math.pi, 9))
    plan = MotionPlan(times=times, com_pos=com, com_vel=vel, footholds=tuple(feet),
                      obstacle_times=ot, obstacle_xy=np.column_stack([np.full(9, 2.5 * s), oy]),
                      coarse=(CoarseState(0.0, (0, 0), 0, (1, 2), False, {(0, 0), (0, 1)},
                                          {(1, 2), (1, 1), (1, 0)}),
                              CoarseState(t_td[6], (0, 1), 12, (1, 2), True,
                                          {(0, 1), (1, 1), (1, 2), (0, 0)}, {(1, 2)})),
                      info={"scenario": "synthetic: straight, right turn, stairs down"})
    return terrain, plan
