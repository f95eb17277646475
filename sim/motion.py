"""The action game and the keyframe policy at run time (paper Fig. 3, lower layers; Sec. IV-B,
III-B, V-B).

For each navigation move the action planner's automaton (``specs/action.ltl``) is played from
the robot's fine position in its coarse cell, with its environment inputs -- the requested
direction, the heading the robot entered with, the terrain of the move, the entry offset and the
foot the robot stands over -- held fixed as the spec assumes, until the action game's goal (its
``always eventually`` guarantee, ``arrived``: standing in the next cell) holds.  Every automaton
state gives one keyframe action a = (d, dtheta, dz_foot, i_st, c_stop) in the vocabulary of specs/action.ltl.
Of the automaton's initial states for those inputs the one whose play is shortest is taken (the
strategy then descends the goal's attractor one layer per keyframe, docs/automata.md, so the play
is as short as the game allows; ``tests/sim_executor/test_plays.py`` checks it against a
breadth-first search over the spec).

No blending: the keyframe policy (psp) picks v_apex and psp's trajectory gives the CoM and the
footholds, which are executed as they are.  A move's psp plan starts where the last one ended:
standing, the CoM over the foot the last stopping step landed on, at that foot's world position
(so every foothold of the run is one psp placed).  A moving step of the play is a KeyframeAction
whose d lies in the step's commanded range, chosen by :mod:`sim.arrival` near the fine
displacement's component along the new heading so that the stopping step (psp's, as in the game,
docs/psp.md) lands on the game's arrival point.  The tracking error of a move is the distance from
the CoM's rest point to the game's arrival point (world frame), reported, never corrected.

Every executed keyframe is checked again by :mod:`sim.recheck` (a second implementation of the
safety criteria that integrates the pendulum numerically from the executed keyframes and
footholds); the keyframe sequence and psp's local plan of a move depend only on the move's
inputs, so both are cached.
"""

from __future__ import annotations

import math
from collections import OrderedDict
from dataclasses import dataclass, field, replace
from functools import cached_property
from pathlib import Path

import numpy as np

from synthesis import Automaton
from compiler.maps import CARDINAL
from compiler.structured import Scope, StructuredSpec, evaluate, parse_formula
from gaitkeeper.errors import SimulationError

#: The action spec's inputs held fixed during one play (documented at the top of specs/action.ltl).
REQUEST, FROM, TERRAIN, OFFSET, FOOT = "request", "from", "terrain", "offset", "foot"
#: The fine position (fine cells of a 3 x 3 coarse-cell window; the current cell's centre is
#: FINE_CENTRE) and the fine cells per coarse cell (paper Sec. V-A: 26 x 26).
FINE_X, FINE_Y, FINE_CENTRE, FINE_PER_CELL = "fx", "fy", 39, 26
C7_VARIABLES = ("heading", "stance", "heading_change", "step_length", "step_height", "stop")
#: Heading index (specs/action.ltl) of each cardinal direction (heading * 22.5 deg counter-clockwise from east).
HEADING_OF = {"east": 0, "north": 4, "west": 8, "south": 12}
YAW_OF = {d: h * math.pi / 8 for d, h in HEADING_OF.items()}
#: Longest play of the action game accepted for one coarse move (keyframes).
MAX_KEYFRAMES = 80


class ActionGameError(SimulationError):
    """The action automaton could not realise a navigation move (the message says which)."""


#: Entries each of choose_play's caches (``ActionGame._chosen``, ``_clear``, ``_depth``) keeps,
#: the least recently used dropped first.  Their keys hold the exact start, so nothing but this
#: bound stops them growing over a long campaign on a map whose starts keep changing (patrol's
#: repeat: 41, 56 and 70 entries after 10 episodes, none added in the next 30; docs/sim.md); a
#: dropped entry is computed again, the same (the choice is a function of its key), so the
#: bound changes no result.
CHOICE_CACHE = 50_000
MISSING = object()  # a cache lookup's default where None is a value


class BoundedCache(OrderedDict):
    """A memo of at most ``maxsize`` entries, the least recently used dropped first; read it
    through :meth:`lookup` and write through :meth:`store` (a plain ``[]`` does not count as a use)."""

    def __init__(self, maxsize: int = CHOICE_CACHE):
        super().__init__()
        self.maxsize = maxsize

    def lookup(self, key, default=None):
        """The value stored for ``key`` (now the most recently used), else ``default``."""
        if key not in self:
            return default
        self.move_to_end(key)
        return self[key]

    def store(self, key, value) -> None:
        """Keep ``value`` for ``key``, dropping the least recently used beyond ``maxsize``."""
        self[key] = value
        self.move_to_end(key)
        while len(self) > self.maxsize:
            self.popitem(last=False)


@dataclass(frozen=True)
class Play:
    """One play of the action game: ``actions`` (psp DiscreteAction per moving keyframe, the
    last one the stopping step), the fine positions ``positions`` (fx, fy) of every keyframe
    (one more than actions: the last is the arrival, standing), the ``headings`` (specs/action.ltl's index) of every
    keyframe, and ``foot``, the foot the robot stands over at the arrival."""

    actions: tuple
    positions: tuple[tuple[int, int], ...]
    headings: tuple[int, ...] = ()
    foot: str = ""

    @property
    def start(self) -> tuple[int, int]:
        return self.positions[0]

    @property
    def end(self) -> tuple[int, int]:
        return self.positions[-1]

    def displacements(self) -> list[tuple[int, int]]:
        """The fine displacement (dx, dy) of every step."""
        return [(b[0] - a[0], b[1] - a[1]) for a, b in zip(self.positions, self.positions[1:])]

    def concrete_actions(self, cell_size: float) -> list:
        """psp KeyframeActions of the play: d is the component of the step's fine displacement
        along its new heading (heading' * 22.5 deg), so psp's apexes advance as the action
        planner's fine grid does (sim.arrival starts from these); a stop while walking is psp's
        stopping step of that length; a stop while standing keeps its discrete form (psp keeps
        standing)."""
        from psp.keyframe import KeyframeAction

        fine = cell_size / FINE_PER_CELL
        out = []
        headings = self.headings or (0,) * len(self.positions)
        for act, (dx, dy), h in zip(self.actions, self.displacements(), headings[1:]):
            yaw = h * math.pi / 8
            d = (dx * math.cos(yaw) + dy * math.sin(yaw)) * fine
            if d <= 0.0:
                out.append(act)
            else:
                out.append(KeyframeAction(d=d, dtheta=act.heading_change.radians, dz_foot=act.step_height.metres,
                                          i_st=act.i_st, c_stop=act.c_stop))
        return out


def lateral_offset(direction: str, dx: int, dy: int) -> int:
    """Fine cells left of the travel line of heading ``direction`` for a displacement (dx, dy)."""
    return {"east": dy, "west": -dy, "north": -dx, "south": dx}[direction]


def end_offset(play, request: str) -> int:
    """Fine cells left of the travel line at which ``play`` (a move towards ``request``) ends,
    measured from the next cell's centre: the offset the next move starts at."""
    dr, dc = CARDINAL[request]
    return lateral_offset(request, play.end[0] - FINE_CENTRE - FINE_PER_CELL * dc,
                          play.end[1] - FINE_CENTRE + FINE_PER_CELL * dr)


@dataclass
class MoveSegment:
    """One coarse move in world coordinates, exactly as psp planned it: ``traj`` samples, the
    footholds, ``duration`` [s], ``tracking_error`` [m] (from the CoM's rest point to the action
    game's arrival point), ``rest_foot`` (x, y, z) of the foot the move ends over and
    ``violations`` (keyframe transitions psp refused)."""

    t: np.ndarray
    com: np.ndarray
    com_vel: np.ndarray
    heading: np.ndarray
    footholds: np.ndarray
    foot_sides: tuple[str, ...]
    foot_times: np.ndarray
    duration: float
    keyframes: int
    tracking_error: float
    violations: tuple[str, ...]
    traj: object = None
    rest_foot: tuple[float, float, float] = (0.0, 0.0, 0.0)
    origin: tuple[float, float, float] = (0.0, 0.0, 0.0)


@dataclass
class ActionGame:
    """The action planner: its structured spec, its automaton, and per-move caches."""

    structured: StructuredSpec
    automaton: Automaton
    cell_size: float = 2.7
    _keyframes: dict = field(default_factory=dict)
    _local: dict = field(default_factory=dict)
    _realised: dict = field(default_factory=dict)
    _chosen: BoundedCache = field(default_factory=lambda: BoundedCache(CHOICE_CACHE))
    _clear: BoundedCache = field(default_factory=lambda: BoundedCache(CHOICE_CACHE))
    _depth: BoundedCache = field(default_factory=lambda: BoundedCache(CHOICE_CACHE))

    @classmethod
    def load(cls, spec_path: str | Path, automaton: Automaton) -> "ActionGame":
        """The game of ``spec_path`` (compiled now) with its ``automaton``; checks the vocabulary."""
        from compiler.api import compile_spec
        from compiler.symbols import sha256_text

        compiled = compile_spec(spec_path)
        if automaton.slugsin_sha256 != sha256_text(compiled.slugsin_text):
            raise ActionGameError(f"{spec_path}: the action automaton was synthesized from another version of "
                                  f"the spec; run 'gaitkeeper synth {spec_path}'")
        structured = compiled.structured
        names = {v.name: v for v in automaton.variables}
        missing = [n for n in (*C7_VARIABLES, REQUEST, FROM, TERRAIN, FINE_X, FINE_Y) if n not in names]
        if missing:
            raise ActionGameError(f"{spec_path}: the action spec lacks the variable(s) {', '.join(missing)}")
        return cls(structured, automaton)

    @cached_property
    def _goals(self) -> list:
        scope = Scope(self.structured.inputs, self.structured.outputs)
        return [(parse_formula(c.text, scope, "SYS_LIVENESS"), scope) for c in self.structured.sys_liveness]

    @cached_property
    def _inputs(self) -> set[str]:
        return {v.name for v in self.automaton.variables if v.owner == "input"}

    @cached_property
    def terrain_values(self) -> tuple[str, ...]:
        var = next(v for v in self.automaton.variables if v.name == TERRAIN)
        return tuple(var.value_names[k] for k in sorted(var.value_names))

    def _raw(self, state: int) -> dict[str, int]:
        return {v.name: int(v.coerce(x)) for v, x in zip(self.automaton.variables, self.automaton.values[state])}

    def _goal_holds(self, state: int, nxt: int) -> bool:
        values = self._raw(state)
        values.update({f"{k}'": v for k, v in self._raw(nxt).items()})
        return all(evaluate(tree, values, scope) for tree, scope in self._goals)

    def input_combinations(self) -> list[dict]:
        """Every input valuation the automaton has an initial state for, in canonical order."""
        seen, out = set(), []
        names = [v.name for v in self.automaton.variables if v.owner == "input"]
        for s in self.automaton.initial:
            v = self.automaton.decoded(s)
            key = tuple(str(v[n]) for n in names)
            if key not in seen:
                seen.add(key)
                out.append({n: v[n] for n in names})
        return out

    def keyframes(self, request: str, entered: str, terrain: str, offset: int = 0, foot: str | None = None) -> "Play":
        """The shortest play of the game for these inputs over the automaton's initial states
        (``foot`` None: either foot): the keyframe actions (psp DiscreteAction) taken before the
        goal holds, the fine positions and headings from the start to the arrival.  Raises
        ActionGameError when the automaton has no play for these inputs or does not arrive
        within MAX_KEYFRAMES."""
        key = (request, entered, terrain, offset, foot)
        if key not in self._keyframes:
            self._keyframes[key] = self.plays(request, entered, terrain, offset, foot)[0]
        return self._keyframes[key]

    def plays(self, request: str, entered: str, terrain: str, offset: int = 0,
              foot: str | None = None) -> tuple["Play", ...]:
        """Every distinct play the automaton has for these inputs (one per initial state, the
        same play once), shortest first; among equally long ones in the order of the feet
        (left, right) and of the automaton's initial states, so the first is :meth:`keyframes`'s.
        Raises ActionGameError as :meth:`keyframes` does."""
        key = ("plays", request, entered, terrain, offset, foot)
        if key in self._keyframes:
            return self._keyframes[key]
        inputs = {REQUEST: request, FROM: entered, TERRAIN: terrain}
        if OFFSET in self._inputs:
            inputs[OFFSET] = offset
        elif offset:
            raise ActionGameError(f"the action spec has no '{OFFSET}' input for an entry offset of {offset}")
        feet = [foot] if foot is not None else ["left", "right"]
        if FOOT not in self._inputs:
            feet = [None]
        found, problems = [], []
        for f in feet:
            full = dict(inputs) if f is None else {**inputs, FOOT: f}
            key_in = self.automaton._inputs_key(full)
            starts = [s for s in self.automaton.initial if self.automaton.input_values(s) == key_in]
            if not starts:
                problems.append(f"action automaton has no initial state for {full}")
            for s in starts:
                try:
                    play = self._play(s, full)
                except ActionGameError as exc:
                    problems.append(str(exc))
                    continue
                if play not in found:
                    found.append(play)
        if not found:
            raise ActionGameError(problems[0] if problems else f"no play for {inputs}")
        out = tuple(sorted(found, key=lambda p: len(p.actions)))  # stable: ties keep their order
        self._keyframes[key] = out
        return out

    def _play(self, state: int, inputs: dict) -> "Play":
        from psp.keyframe import DiscreteAction

        a = self.automaton
        actions, positions, headings = [], [self._fine(state)], [int(a.decoded(state)["heading"])]
        for _ in range(MAX_KEYFRAMES + 1):
            nxt = a.successor(state, inputs)
            if nxt is None:
                raise ActionGameError(f"action automaton is stuck at {a.describe(state)} for {inputs}")
            if self._goal_holds(state, nxt):
                return Play(tuple(actions), tuple(positions), tuple(headings), str(a.decoded(state)["stance"]))
            v = a.decoded(state)
            actions.append(DiscreteAction(str(v["stance"]), str(v["heading_change"]), str(v["step_length"]),
                                          str(v["step_height"]), bool(v["stop"])))
            state = nxt
            positions.append(self._fine(state))
            headings.append(int(a.decoded(state)["heading"]))
        raise ActionGameError(f"action automaton did not arrive within {MAX_KEYFRAMES} keyframes for {inputs}")

    def _fine(self, state: int) -> tuple[int, int]:
        v = self.automaton.decoded(state)
        return int(v[FINE_X]), int(v[FINE_Y])

    def local_plan(self, request: str, entered: str, terrain: str, offset: int = 0, foot: str | None = None,
                   play: "Play | None" = None):
        """psp's plan of the move from standing at the origin (cached), the play, and the
        keyframe transitions psp refuses (InfeasibleStep).  ``play``: one of :meth:`plays` for
        these inputs (default: :meth:`keyframes`'s)."""
        from psp.trajectory import InfeasibleStep

        if play is None:
            play = self.keyframes(request, entered, terrain, offset, foot)
        key = (request, entered, terrain, offset, foot, play)
        if key not in self._local:
            try:
                traj = self._realise(play, YAW_OF[entered])
                violations = ()
            except InfeasibleStep as exc:
                traj, violations = None, (f"{request} from {entered} on {terrain}: {exc}",)
            self._local[key] = (traj, play, violations)
        return self._local[key]

    def _realise(self, play: "Play", yaw: float):
        """psp's trajectory of ``play`` with the step lengths that put its stop foot on the
        game's arrival point (:mod:`sim.arrival`), facing ``yaw`` at the start.  The solve is
        done facing east and shared by every play with the same actions and (rotated) arrival."""
        from psp.trajectory import plan
        from sim.arrival import realise, rotate, step_ranges

        fine = self.cell_size / FINE_PER_CELL
        target = ((play.end[0] - play.start[0]) * fine, (play.end[1] - play.start[1]) * fine)
        local = rotate(target, -yaw)
        key = (play.actions, round(local[0], 9), round(local[1], 9))
        concrete = play.concrete_actions(self.cell_size)
        if not play.actions or not play.actions[-1].c_stop or any(a.c_stop for a in play.actions[:-1]):
            return plan(concrete, yaw=yaw)  # not a play of specs/action.ltl: nothing to land on
        if key not in self._realised:
            self._realised[key] = realise(concrete, step_ranges(play.actions), local, 0.0)
        return plan(self._realised[key].actions(concrete), yaw=yaw)


def move_segment(game: ActionGame, centre: tuple[float, float], cell_size: float, z0: float,
                 request: str, entered: str, terrain: str, t0: float, offset: int = 0,
                 foot: str | None = None, start: tuple[float, float] | None = None,
                 play: Play | None = None) -> tuple["MoveSegment", Play]:
    """The world-frame motion of one coarse move from the cell whose centre is ``centre``,
    starting at time ``t0`` on ground height ``z0``, exactly as psp planned it: standing with
    the CoM over the foot at ``start`` (x, y) (default: the play's fine start point).  The
    tracking error is the distance from the CoM's last sample (at rest) to the game's
    arrival point.  ``play``: one of ``game.plays(...)`` for the inputs (default: the
    shortest, ``game.keyframes``).  Returns the segment and the play."""
    traj, play, violations = game.local_plan(request, entered, terrain, offset, foot, play)
    if traj is None:
        raise ActionGameError(violations[0])
    fine = cell_size / FINE_PER_CELL
    end_xy = (centre[0] + (play.end[0] - FINE_CENTRE) * fine, centre[1] + (play.end[1] - FINE_CENTRE) * fine)
    if start is None:
        start = (centre[0] + (play.start[0] - FINE_CENTRE) * fine, centre[1] + (play.start[1] - FINE_CENTRE) * fine)
    t = np.asarray(traj.t, dtype=float)
    T = float(t[-1]) if t[-1] > 0 else 1.0
    origin = np.array([start[0], start[1], z0])
    com = np.asarray(traj.com, dtype=float) + origin
    vel = np.asarray(traj.com_vel, dtype=float)
    feet = np.asarray(traj.footholds, dtype=float) + origin
    ftimes = np.asarray(traj.foot_times, dtype=float)
    error = np.asarray(end_xy) - com[-1, :2]
    rest = feet[-2] if traj.actions and traj.actions[-1].c_stop else feet[-1]
    heading = np.interp(t, np.asarray(traj.apex_times, dtype=float), np.unwrap(np.asarray(traj.headings)))
    return MoveSegment(t=t + t0, com=com, com_vel=vel, heading=heading, footholds=feet,
                       foot_sides=tuple(traj.foot_sides), foot_times=ftimes + t0, duration=T,
                       keyframes=len(play.actions), tracking_error=float(np.hypot(*error)),
                       violations=violations, traj=traj, rest_foot=tuple(float(v) for v in rest),
                       origin=tuple(float(v) for v in origin)), play


def segment_plan(seg: "MoveSegment"):
    """One move's segment as a MotionPlan of its own (CoM samples, heading, footholds with
    their touch-down and lift-off times), for :func:`sim.clearance.check_clearance`."""
    from sim.motion_plan import footholds_from
    from sim.plan import MotionPlan

    keep = np.concatenate([[True], np.diff(seg.t) > 1e-9])
    yaws = np.interp(seg.foot_times, seg.t, seg.heading)
    return MotionPlan(times=seg.t[keep], com_pos=seg.com[keep], com_vel=seg.com_vel[keep],
                      heading=seg.heading[keep],
                      footholds=footholds_from(seg.footholds, seg.foot_sides, seg.foot_times, yaws))


#: How many of the moves after this one (stops skipped) :func:`choose_play` looks through: a
#: play is taken only if the next LOOKAHEAD moves can follow it with clear plays, when some play
#: allows that.  2, not 1: a straight move entered 11 fine cells off its line has no play ending
#: on the other foot (docs/sim.md, "Known limits"), so a turn after it is entered on whichever
#: foot the move before the straight one left the robot on (patrol: r1c1 -> r1c2 -> r1c3 and
#: south towards the wall r1c4; tests/sim_executor/test_wall_contacts.py builds that corner).
LOOKAHEAD = 2


def choose_play(game: ActionGame, terrain, centre: tuple[float, float], cell_size: float, z0: float,
                request: str, entered: str, move_terrain: str, t0: float, offset: int = 0,
                foot: str | None = None, start: tuple[float, float] | None = None,
                then: tuple = ()) -> tuple["MoveSegment", Play]:
    """The move of :func:`move_segment` with the play the executor takes: of the automaton's
    plays for the move's inputs (``game.plays``, shortest first; each is a play of the verified
    action game), the first that is *clear* -- its footprint clear of ``terrain``'s walls and
    the map's edge (:func:`sim.clearance.check_clearance` on the move alone: the body's
    half-width and every foot, standing and swinging) and every foothold on the ground
    (:func:`sim.footing.check_footing`) -- and after which the next moves ``then`` have clear plays.
    The action game keeps the CoM inside the current and the requested cell but treats the robot
    as a point, and its arrival lets a play end up to 11 fine cells (1.14 m) off the travel line,
    which Cassie's 0.30 m half-width and the pendulum's sway do not fit beside a wall; its plays
    for one input differ in their first action, hence in sway and in where they arrive, and in
    the foot they end on (specs/action.ltl's ``end_foot``), which is the next move's entry foot:
    a 90-degree turn entered on its own side's foot walks 10 fine cells along the old heading
    before it has turned, on the other foot 8, and where the old heading runs into a wall only
    the second is clear (docs/sim.md, "Clearance to static obstacles").

    ``then``: the next moves, each ``(centre, z0, request, entered, terrain)``, in order (empty:
    none, or not looked at; the executor passes up to LOOKAHEAD); each one's offset, foot and
    start follow from the play before it.  A play's *depth* is 0 when it is not clear, else 1 +
    the most of the moves ``then`` that can follow it, one after another, with clear
    plays (:func:`_clear_depth`).  Preference: the first play of the greatest depth (so a clear
    play after which all of ``then`` can be walked clear, else the first clear one, ...), else
    the first psp can plan, else the shortest (which then raises); contacts of the play taken are
    reported (build_motion), never hidden.  The choice depends only on the inputs, the start,
    ``then`` and the walls, so it is cached, keyed on their exact values (two starts a hair apart
    may differ in clearance), in bounded caches (:data:`CHOICE_CACHE`).  Each candidate's
    segment is built once per call (:func:`_segment`) and the one taken is returned, shifted to
    ``t0``."""
    candidates = game.plays(request, entered, move_terrain, offset, foot)
    then = tuple(then or ())
    base = (request, entered, move_terrain, offset, foot, tuple(float(v) for v in centre),
            None if start is None else tuple(float(v) for v in start), _ground_key(terrain),
            float(cell_size), float(z0))
    key = base + (then,)
    built: dict = {}  # (base, i) -> the segment of play i at rest at t = 0 (None: psp cannot plan it)
    index = game._chosen.lookup(key)
    if index is None:
        feasible, best, best_depth = None, None, 0
        for i in range(len(candidates)):
            ok = _play_clear(game, terrain, base, i, built)
            if ok is None:  # psp cannot plan it
                continue
            if feasible is None:
                feasible = i
            if not ok:
                continue
            depth = 1 + _clear_depth(game, terrain, base, i, then, built)
            if depth > best_depth:
                best, best_depth = i, depth
                if depth == 1 + len(then):
                    break
        index = best if best is not None else feasible if feasible is not None else 0
        game._chosen.store(key, index)
    seg = _segment(game, base, index, built)
    if seg is None:  # psp cannot plan even the shortest: move_segment raises its refusal
        return move_segment(game, centre, cell_size, z0, request, entered, move_terrain, t0, offset, foot, start,
                            candidates[index])
    return replace(seg, t=seg.t + t0, foot_times=seg.foot_times + t0), candidates[index]


def _ground_key(terrain) -> tuple:
    """What of ``terrain`` a play's soundness depends on (the walls, the map's extent, the floor
    heights and the stair boxes): part of choose_play's cache keys, so two maps never share a
    verdict."""
    return (terrain.obstacles, terrain.extent, terrain.ground, terrain.stairs)


def _segment(game: ActionGame, base: tuple, i: int, built: dict) -> "MoveSegment | None":
    """The segment (:func:`move_segment`, at ``t0`` = 0) of play ``i`` of ``game.plays`` for the
    move ``base`` (choose_play's key: inputs, centre, start, ground, cell size, ground height),
    or None when psp cannot plan it; built once per choose_play call and kept in ``built``."""
    key = (base, i)
    if key not in built:
        request, entered, move_terrain, offset, foot, centre, start, _, cell_size, z0 = base
        play = game.plays(request, entered, move_terrain, offset, foot)[i]
        traj, _, _ = game.local_plan(request, entered, move_terrain, offset, foot, play)
        built[key] = None if traj is None else move_segment(game, centre, cell_size, z0, request, entered,
                                                            move_terrain, 0.0, offset, foot, start, play)[0]
    return built[key]


def _play_clear(game: ActionGame, terrain, base: tuple, i: int, built: dict) -> bool | None:
    """Whether play ``i`` of ``game.plays`` for the move ``base`` (choose_play's key) is sound
    on ``terrain``: its footprint clear of the walls and the map's edge
    (:func:`sim.clearance.check_clearance`) and every foothold on the ground the map builds
    (:func:`sim.footing.check_footing`: the action game places keyframes on the CoM's line, psp
    the feet beside it, so on a turn onto a flight a foot can land across a riser or beside the
    stair cell; docs/sim.md, "Known limits").  None when psp cannot plan it.  Cached on
    ``game`` (``_clear``); the segment comes from :func:`_segment`."""
    from sim.clearance import check_clearance
    from sim.footing import check_footing

    key = (*base, i)
    verdict = game._clear.lookup(key, MISSING)
    if verdict is MISSING:
        seg = _segment(game, base, i, built)
        if seg is None:
            verdict = None
        else:
            plan = segment_plan(seg)
            verdict = (check_clearance(plan, terrain)["static_contacts"] == 0
                       and check_footing(plan, terrain)["footing_errors"] == 0)
        game._clear.store(key, verdict)
    return verdict


def _clear_depth(game: ActionGame, terrain, base: tuple, i: int, then: tuple, built: dict) -> int:
    """How many of the moves ``then`` (each (centre, z0, request, entered, terrain)), in order,
    can follow play ``i`` of the move ``base`` with clear plays (:func:`_play_clear`), at best:
    the first of them starts where play ``i`` rests (its end offset, its end foot, the rest
    foot's position), and so on.  0 when ``then`` is empty or no play of its first move is
    clear.  A depth-first search over the automaton's plays, cached on ``game`` (``_depth``)."""
    if not then:
        return 0
    key = (*base, i, then)
    best = game._depth.lookup(key)
    if best is not None:
        return best
    request, entered, move_terrain, offset, foot, centre, start, ground_key, cell_size, z0 = base
    play = game.plays(request, entered, move_terrain, offset, foot)[i]
    rest = _segment(game, base, i, built).rest_foot
    next_offset = end_offset(play, request)
    n_centre, n_z0, n_request, n_entered, n_terrain = then[0]
    try:
        n_plays = game.plays(n_request, n_entered, n_terrain, next_offset, play.foot)
    except ActionGameError:
        n_plays = ()
    n_base = (n_request, n_entered, n_terrain, next_offset, play.foot, tuple(float(v) for v in n_centre),
              (float(rest[0]), float(rest[1])), ground_key, float(cell_size), float(n_z0))
    best = 0
    for j in range(len(n_plays)):
        if _play_clear(game, terrain, n_base, j, built):
            best = max(best, 1 + _clear_depth(game, terrain, n_base, j, then[1:], built))
            if best == len(then):
                break
    game._depth.store(key, best)
    return best


#: How long the robot stands for a navigation ``stop`` [s]: about one coarse move of walking,
#: so that the obstacle's one-cell-per-step motion (assumption (b)) keeps a plausible speed.
STOP_DURATION = 6.0
#: Continuous-space safety radius between the robot's CoM and the obstacle's centre [m]:
#: Cassie's half-width (~0.3 m) + the obstacle's radius (0.35 m) + a margin.
SAFETY_RADIUS = 1.0


def terrain_of(grid, cell, nxt, values: tuple[str, ...]) -> str:
    """The action game's terrain input for the move ``cell -> nxt`` (see specs/action.ltl and
    :func:`sim.terrain.stair_terrain`); raises ActionGameError for an action spec whose terrain
    input does not know that ground (never a move planned as flat over a stair)."""
    from sim.terrain import stair_terrain

    terrain = stair_terrain(grid, cell, nxt)
    if terrain not in values:
        raise ActionGameError(f"the action spec's terrain input has no value {terrain!r} for the move "
                              f"{grid.value_name(cell)} -> {grid.value_name(nxt)} (it knows {', '.join(values)})")
    return terrain


def obstacle_centres(terrain, steps) -> list[list[tuple[float, float]]]:
    """Per obstacle (in the spec's declaration order), where the motion layer places it at the
    start of each navigation step of ``steps`` (:class:`sim.navigation.NavStep`), and once more
    at the run's end: its cell's centre [m].  Obstacles that share a cell (yielding ones may,
    :mod:`sim.obstacles`) are set apart inside it, the i-th of m of them on a circle of radius
    a quarter cell around the centre at angle 2 pi i / m (two: a quarter cell west and east of
    it), so that the MuJoCo world, the figures and the continuous collision check see two
    machines side by side (a 2.7 m cell: 1.35 m apart, each 0.35 m in radius, 0.33 m inside
    the cell).  A lone obstacle is always on its cell's centre."""
    r = terrain.cell_size / 4.0
    n = len(steps[0].all_obstacles) if steps else 0
    out: list[list[tuple[float, float]]] = [[] for _ in range(n)]
    for step in list(steps) + list(steps[-1:]):
        cells = step.all_obstacles
        for j, cell in enumerate(cells):
            x, y = terrain.cell_center(cell)
            sharing = [i for i, c in enumerate(cells) if c == cell]
            if len(sharing) > 1:
                a = 2.0 * math.pi * sharing.index(j) / len(sharing)
                x, y = x - r * math.cos(a), y + r * math.sin(a)
            out[j].append((x, y))
    return out


def obstacle_track(model, cells, step_times, centres) -> tuple[np.ndarray, np.ndarray]:
    """The obstacle's track (times [s], centres (x, y) [m]) for the continuous check: from the
    obstacle's cell ``cells[k]`` at ``step_times[k]`` (centre ``centres[k]``) a straight line to
    the next cell's centre when that is one move of M(o) (assumption (b)); a *jump* (a move
    that breaks (b), e.g. the sparse obstacle's) stays on its cell through the step and is on
    the new cell at the step's end, when the robot sees it. The navigation layer gives a jump
    no path, and a straight line across the map would run through walls at several cells per
    step (tests/sim_executor/test_recovery_motion.py)."""
    times, xy = [float(t) for t in step_times], [tuple(map(float, c)) for c in centres]
    out_t, out_xy = [times[0]], [xy[0]]
    for k in range(1, len(times)):
        if k < len(cells) and cells[k] not in model.moves(cells[k - 1]):
            out_t.append(times[k] - min(1e-3, (times[k] - times[k - 1]) / 2))
            out_xy.append(xy[k - 1])
        out_t.append(times[k])
        out_xy.append(xy[k])
    return np.asarray(out_t), np.asarray(out_xy, dtype=float)


def build_motion(mission, game: ActionGame, run, terrain) -> tuple[object, dict]:
    """The MotionPlan of a navigation run (robot, obstacle, coarse snapshots) and its metrics:
    keyframes, ``checked`` (keyframe transitions re-checked by :mod:`sim.recheck`), violations
    (psp refusals and failed re-checks), continuous collisions (CoM closer than SAFETY_RADIUS
    to the obstacle), the largest tracking error, the duration, ``terrain_moves`` (moves per
    terrain input and direction, e.g. ``"up_ahead north": 2``), the footing check of every
    foothold against ``terrain`` (:func:`sim.footing.check_footing`; its errors are violations)
    and the footprint's clearance to the walls (:func:`sim.clearance.check_clearance`: static
    contacts, which are collisions)."""
    from psp import constants as K
    from sim.motion_plan import footholds_from
    from sim.plan import CoarseState, MotionPlan
    from sim.footing import check_footing
    from sim.recheck import Footholds, Walk, recheck_walks

    grid, model = mission.grid, mission.belief
    ts, coms, vels, heads = [], [], [], []
    feet, sides, ftimes = [], [], []
    step_times, coarse = [], []
    violations: list[str] = []
    tracking, keyframes, clock = 0.0, 0, 0.0
    walks = []
    moves_on: dict[str, int] = {}  # "<terrain input> <direction>" -> moves
    moves: list[tuple[float, str]] = []  # (start time, what the robot does): names a contact's step and play

    def centre(cell):
        return terrain.cell_center(cell)

    def ground(cell):  # the height a move from ``cell`` starts at (a stair cell's: at its centre)
        return terrain.ground_height(cell) if cell not in grid.stairs else terrain.height_at(*centre(cell))

    def move_of(j):  # the cells of navigation step j: where the robot is and where it goes
        cell = run.steps[j].robot
        return cell, run.steps[j + 1].robot if j + 1 < len(run.steps) else mission.next_cell(cell, run.steps[j].action)

    def move_inputs(j):
        """Navigation step j's move, computed once for the main loop and the look-ahead: its cells
        (cell, nxt), the cell's centre and start height, and for a move (nxt != cell) the request
        and the action game's terrain input, or the ActionGameError of a terrain the game does
        not know (raised when the move is executed)."""
        cell, nxt = move_of(j)
        if nxt == cell:
            return cell, nxt, centre(cell), ground(cell), None, None
        request = next(d for d in HEADING_OF if mission.next_cell(cell, d) == nxt)
        try:
            move_terrain = terrain_of(grid, cell, nxt, game.terrain_values)
        except ActionGameError as exc:
            move_terrain = exc
        return cell, nxt, centre(cell), ground(cell), request, move_terrain

    inputs = [move_inputs(j) for j in range(len(run.steps))]

    def next_moves(k):
        """The first LOOKAHEAD moves after step k (stops skipped: they keep the foot and the
        offset) as choose_play's ``then``: (centre, ground height, request, entered heading,
        terrain) each; it ends early at the run's end or at a move the action game's terrain
        input does not know (reported when that move is executed)."""
        out = []
        for j in range(k + 1, len(run.steps)):
            if len(out) == LOOKAHEAD:
                break
            cell, nxt, at, z0, request, move_terrain = inputs[j]
            if nxt == cell:
                continue
            if isinstance(move_terrain, ActionGameError):
                break
            out.append((tuple(float(v) for v in at), float(z0), request, run.steps[j].heading, move_terrain))
        return tuple(out)

    yaw = YAW_OF[run.steps[0].heading] if run.steps else 0.0
    offset = 0  # fine cells left of the travel line, carried from one move to the next
    position = centre(run.steps[0].robot) if run.steps else (0.0, 0.0)  # where the robot stands (x, y)
    foot = None  # the foot the robot stands over (None before the first move: either)
    for k, step in enumerate(run.steps):
        cell, nxt, at, z0, direction, move_terrain = inputs[k]
        step_times.append(clock)
        others = tuple(zip(step.all_obstacles[1:], step.all_visible[1:], step.all_possible[1:]))
        coarse.append(CoarseState(clock, cell, HEADING_OF[step.heading], step.obstacle, step.visible,
                                  model.seen_from(cell), step.possible, others=others))
        if nxt == cell:  # stand still
            moves.append((clock, f"step {k}: stop in r{cell[0]}c{cell[1]}"))
            n = 4
            tt = clock + np.linspace(0.0, STOP_DURATION, n)
            rest = coms[-1][-1] if coms else np.array([*position, z0 + K.H_APEX])
            ts.append(tt), coms.append(np.tile(rest, (n, 1)))
            vels.append(np.zeros((n, 3))), heads.append(np.full(n, yaw))
            if not feet:  # the very first stance: both feet beside the centre
                half = K.STANCE_HALF_WIDTH
                c, s = math.cos(yaw), math.sin(yaw)
                for side, sign in (("left", 1.0), ("right", -1.0)):
                    x, y = position
                    feet.append(np.array([x - s * sign * half, y + c * sign * half, z0]))
                    sides.append(side), ftimes.append(clock)
            clock += STOP_DURATION
            continue
        if isinstance(move_terrain, ActionGameError):
            raise move_terrain
        moves_on[f"{move_terrain} {direction}"] = moves_on.get(f"{move_terrain} {direction}", 0) + 1
        moves.append((clock, f"step {k}: r{cell[0]}c{cell[1]} -> r{nxt[0]}c{nxt[1]}, play request={direction} "
                             f"from={step.heading} terrain={move_terrain} offset={offset} foot={foot or 'either'}"))
        seg, play = choose_play(game, terrain, at, grid.cell_size, z0, direction, step.heading,
                                move_terrain, clock, offset, foot=foot,
                                start=position if foot is not None else None, then=next_moves(k))
        offset = end_offset(play, direction)
        keyframes += seg.keyframes
        violations.extend(f"step {k}: {v}" for v in seg.violations)
        tracking = max(tracking, seg.tracking_error)
        first = 2 if feet else 0  # a move starts standing: its two initial feet are already down
        if foot is None and feet:  # stood still before the first move: on the feet it starts from
            feet[:2], sides[:2] = list(seg.footholds[:2]), list(seg.foot_sides[:2])
        ts.append(seg.t), coms.append(seg.com), vels.append(seg.com_vel), heads.append(seg.heading)
        feet.extend(seg.footholds[first:]), sides.extend(seg.foot_sides[first:])
        ftimes.extend(seg.foot_times[first:])
        # what is executed, for the independent re-check: this move's samples and keyframes
        walks.append(Walk(seg.t, seg.com, seg.com_vel, np.asarray(seg.traj.apex_times) + clock,
                          np.unwrap(np.asarray(seg.traj.headings)), f"step {k}: "))
        clock += seg.duration
        yaw = float(seg.heading[-1])
        position, foot = (seg.rest_foot[0], seg.rest_foot[1]), play.foot
    step_times.append(clock)
    if not ts:
        raise ActionGameError("the run has no navigation steps to execute")
    # the independent re-check of every executed keyframe against the executed footholds
    result = recheck_walks(walks, Footholds(np.asarray(feet, dtype=float)[:, :2], tuple(sides), np.asarray(ftimes)))
    checked = result.checked
    violations.extend(result.failures)
    t = np.concatenate(ts)
    keep = np.concatenate([[True], np.diff(t) > 1e-9])
    com, vel, heading = np.concatenate(coms)[keep], np.concatenate(vels)[keep], np.concatenate(heads)[keep]
    t = t[keep]
    # every obstacle's track (one per belief of the spec), and the CoM's approaches to each
    tracks, per_gaps, per_entered = [], [], []
    n_obstacles = len(run.steps[0].all_obstacles)
    centres = obstacle_centres(terrain, run.steps)  # cell centres, set apart where obstacles share a cell
    for j in range(n_obstacles):
        cells_j = [s.all_obstacles[j] for s in run.steps]
        xy_j = centres[j]
        o_t, o_xy = obstacle_track(mission.obstacles[j].model if j < len(mission.obstacles) else model,
                                   cells_j, step_times, xy_j)
        tracks.append((o_t, o_xy))
        g = np.hypot(com[:, 0] - np.interp(t, o_t, o_xy[:, 0]), com[:, 1] - np.interp(t, o_t, o_xy[:, 1]))
        c_j = g < SAFETY_RADIUS
        per_gaps.append(g)
        per_entered.append(c_j & ~np.concatenate([[False], c_j[:-1]]))  # the first sample of each approach
    o_t, o_xy = tracks[0]
    gaps = np.min(per_gaps, axis=0)
    o_t_steps = np.asarray(step_times)
    # one record per approach (the CoM coming within SAFETY_RADIUS of one obstacle): its
    # navigation step and obstacle index, in time order; two obstacles approached at one
    # sample are two collisions and two records, so the counts agree
    approaches = sorted((int(k), j) for j, e in enumerate(per_entered)
                        for k in np.searchsorted(o_t_steps, t[e], side="right") - 1)
    yaws = np.interp(np.asarray(ftimes), t, heading)
    plan = MotionPlan(times=t, com_pos=com, com_vel=vel, heading=heading,
                      footholds=footholds_from(np.asarray(feet), sides, np.asarray(ftimes), yaws),
                      obstacle_times=o_t, obstacle_xy=o_xy, coarse=tuple(coarse),
                      info={"spec": mission.path, "navigation_steps": len(run.steps),
                            **({"obstacle_names": list(mission.obstacle_names)} if n_obstacles > 1 else {})},
                      other_obstacles=tuple(tracks[1:]))
    footing = check_footing(plan, terrain)  # every footing error is a violation
    metrics = {"keyframes": keyframes, "checked": checked,
               "violations": len(violations) + footing["footing_errors"],
               "violation_details": (violations + footing["footing_details"])[:10],
               "footing_errors": footing["footing_errors"], "footing_details": footing["footing_details"],
               "terrain_moves": dict(sorted(moves_on.items())),
               "continuous_collisions": len(approaches),
               "continuous_collision_steps": [k for k, _ in approaches],
               "continuous_collision_obstacles": [j for _, j in approaches],
               "min_obstacle_distance": float(gaps.min()), "max_tracking_error": tracking,
               "duration": float(t[-1] - t[0])}
    if n_obstacles > 1:  # per obstacle (by belief name): the CoM's approaches and least distance
        metrics["obstacles"] = {name: {"continuous_collisions": int(np.count_nonzero(e)), "min_obstacle_distance": float(g.min())}
                                for name, g, e in zip(mission.obstacle_names, per_gaps, per_entered)}
    from sim.clearance import check_clearance  # the footprint against the walls, in every motion check

    metrics.update(check_clearance(plan, terrain, moves))
    return plan, metrics


@dataclass
class MotionLayer:
    """The action game and psp for campaigns: checks the motion of whole navigation runs."""

    game: ActionGame
    _terrain: dict = field(default_factory=dict)

    @classmethod
    def load(cls, action_spec: str | Path, action_automaton: str | Path | None = None) -> "MotionLayer":
        """The layer of ``action_spec`` with the automaton at ``action_automaton`` (default: the
        spec's committed one)."""
        from synthesis import read_automaton
        from sim.automata_io import automaton_path

        path = automaton_path(action_spec) if action_automaton is None else action_automaton
        return cls(ActionGame.load(action_spec, read_automaton(path)))

    def check_run(self, mission, run) -> dict:
        """build_motion's metrics for ``run`` (plus ``details``: the first violations)."""
        key = mission.path
        if key not in self._terrain:
            self._terrain[key] = mission.terrain()
        try:
            _, metrics = build_motion(mission, self.game, run, self._terrain[key])
        except ActionGameError as exc:
            return {"violations": 1, "keyframes": 0, "checked": 0, "continuous_collisions": 0, "details": [str(exc)]}
        return {**metrics, "details": metrics["violation_details"]}
