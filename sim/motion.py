"""The action game and the keyframe policy at run time (paper Fig. 3, lower layers; Sec. IV-B,
III-B, V-B).

For each navigation move the action planner's automaton (``specs/action.ltl``) is played from
the centre of the robot's coarse cell, with its environment inputs -- the requested direction,
the heading the robot entered with, and the terrain of the move -- held fixed as the spec
assumes, until the action game's goal (its ``always eventually`` guarantee, ``arrived``) holds.
Every automaton state gives one keyframe action a = (d, dtheta, dz_foot, i_st, c_stop) in the C7
vocabulary.  The keyframe policy (psp) picks v_apex for each keyframe and psp's trajectory gives
the CoM and the footholds (``psp.trajectory.plan``), from standing at the cell centre.

Waypoint tracking: psp picks the step length inside the commanded range, so a move's CoM ends
near, not at, the next cell's centre.  The gap ``e`` (the tracking error, reported per move) is
removed by shifting the move's samples by ``e * t / T`` (t from the move's start, T its duration)
and each foothold by the shift at its touch-down, so that consecutive moves join exactly.

Every executed keyframe transition is checked again against psp's safety criteria and Theorem 3.1
(``psp.transition.transition(...).viable``); the keyframe sequence and psp plan of a move depend
only on the move's inputs, so both are cached.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

import numpy as np

from synthesis import Automaton
from compiler.maps import CARDINAL
from compiler.structured import Scope, StructuredSpec, evaluate, parse_formula
from gaitkeeper.errors import SimulationError

#: The action spec's inputs held fixed during one play (documented at the top of specs/action.ltl).
REQUEST, FROM, TERRAIN, OFFSET = "request", "from", "terrain", "offset"
#: The fine position (fine cells of a 3 x 3 coarse-cell window; the current cell's centre is
#: FINE_CENTRE) and the fine cells per coarse cell (paper Sec. V-A: 26 x 26).
FINE_X, FINE_Y, FINE_CENTRE, FINE_PER_CELL = "fx", "fy", 39, 26
C7_VARIABLES = ("heading", "stance", "heading_change", "step_length", "step_height", "stop")
#: C7 heading index of each cardinal direction (heading * 22.5 deg counter-clockwise from east).
HEADING_OF = {"east": 0, "north": 4, "west": 8, "south": 12}
YAW_OF = {d: h * math.pi / 8 for d, h in HEADING_OF.items()}
#: Longest play of the action game accepted for one coarse move (keyframes).
MAX_KEYFRAMES = 80


class ActionGameError(SimulationError):
    """The action automaton could not realise a navigation move (the message says which)."""


@dataclass(frozen=True)
class Play:
    """One play of the action game: ``actions`` (psp DiscreteAction per keyframe), the fine
    positions ``positions`` (fx, fy) of every keyframe, and where it starts and ends."""

    actions: tuple
    positions: tuple[tuple[int, int], ...]

    @property
    def start(self) -> tuple[int, int]:
        return self.positions[0]

    @property
    def end(self) -> tuple[int, int]:
        return self.positions[-1]

    def concrete_actions(self, cell_size: float) -> list:
        """The keyframe actions with the step length the play really walks: a moving step of
        the fine game becomes a psp KeyframeAction whose d is the length of its fine
        displacement (so psp's footholds follow the action planner's fine grid); a stop keeps
        its discrete form (psp stops over the next foot, the fine game in place)."""
        from psp.keyframe import KeyframeAction

        fine = cell_size / FINE_PER_CELL
        out = []
        for act, a, b in zip(self.actions, self.positions, self.positions[1:]):
            d = math.hypot(b[0] - a[0], b[1] - a[1]) * fine
            if act.c_stop or d == 0.0:
                out.append(act)
            else:
                out.append(KeyframeAction(d=d, dtheta=act.heading_change.radians, dz_foot=act.step_height.metres,
                                          i_st=act.i_st, c_stop=False))
        return out


def lateral_offset(direction: str, dx: int, dy: int) -> int:
    """Fine cells left of the travel line of heading ``direction`` for a displacement (dx, dy)."""
    return {"east": dy, "west": -dy, "north": -dx, "south": dx}[direction]


@dataclass
class MoveSegment:
    """One coarse move in world coordinates: ``traj`` (the psp Trajectory, shifted), the keyframe
    ``actions``, ``duration`` [s], ``tracking_error`` [m] (the gap psp's CoM left at the next
    cell's centre) and ``violations`` (keyframe transitions outside the safety criteria)."""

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


@dataclass
class ActionGame:
    """The action planner: its structured spec, its automaton, and per-move caches."""

    structured: StructuredSpec
    automaton: Automaton
    cell_size: float = 2.7
    _keyframes: dict = field(default_factory=dict)
    _local: dict = field(default_factory=dict)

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
    def terrain_values(self) -> tuple[str, ...]:
        var = next(v for v in self.automaton.variables if v.name == TERRAIN)
        return tuple(var.value_names[k] for k in sorted(var.value_names))

    def _raw(self, state: int) -> dict[str, int]:
        return {v.name: int(v.coerce(x)) for v, x in zip(self.automaton.variables, self.automaton.values[state])}

    def _goal_holds(self, state: int, nxt: int) -> bool:
        values = self._raw(state)
        values.update({f"{k}'": v for k, v in self._raw(nxt).items()})
        return all(evaluate(tree, values, scope) for tree, scope in self._goals)

    def keyframes(self, request: str, entered: str, terrain: str, offset: int = 0) -> "Play":
        """One play of the game: the keyframe actions (psp DiscreteAction) up to and including
        the state where the goal holds, and the fine positions where it starts and ends.
        Raises ActionGameError when the automaton has no play for these inputs or does not
        arrive within MAX_KEYFRAMES."""
        from psp.keyframe import DiscreteAction

        key = (request, entered, terrain, offset)
        if key in self._keyframes:
            return self._keyframes[key]
        a = self.automaton
        inputs = {REQUEST: request, FROM: entered, TERRAIN: terrain}
        if OFFSET in {v.name for v in a.variables}:
            inputs[OFFSET] = offset
        elif offset:
            raise ActionGameError(f"the action spec has no '{OFFSET}' input for an entry offset of {offset}")
        state = a.initial_state(inputs)
        if state is None:
            raise ActionGameError(f"action automaton has no initial state for {inputs}")
        actions = []
        positions = [self._fine(state)]
        for _ in range(MAX_KEYFRAMES):
            v = a.decoded(state)
            actions.append(DiscreteAction(str(v["stance"]), str(v["heading_change"]), str(v["step_length"]),
                                          str(v["step_height"]), bool(v["stop"])))
            nxt = a.successor(state, inputs)
            if nxt is None:
                raise ActionGameError(f"action automaton is stuck at {a.describe(state)} for {inputs}")
            if self._goal_holds(state, nxt):
                break
            state = nxt
            positions.append(self._fine(state))
        else:
            raise ActionGameError(f"action automaton did not arrive within {MAX_KEYFRAMES} keyframes for {inputs}")
        play = Play(tuple(actions), tuple(positions))
        self._keyframes[key] = play
        return play

    def _fine(self, state: int) -> tuple[int, int]:
        v = self.automaton.decoded(state)
        return int(v[FINE_X]), int(v[FINE_Y])

    def local_plan(self, request: str, entered: str, terrain: str, offset: int = 0):
        """psp's plan of the move from standing at the origin (cached), the play, and the
        keyframe transitions that fail psp's criteria."""
        from psp.trajectory import InfeasibleStep, plan

        key = (request, entered, terrain, offset)
        if key not in self._local:
            play = self.keyframes(request, entered, terrain, offset)
            try:
                traj = plan(play.concrete_actions(self.cell_size), yaw=YAW_OF[entered])
                violations = tuple(check_transitions(traj))
            except InfeasibleStep as exc:
                traj, violations = None, (f"{request} from {entered} on {terrain}: {exc}",)
            self._local[key] = (traj, play, violations)
        return self._local[key]


def check_transitions(traj) -> list[str]:
    """Keyframe transitions of a psp Trajectory that fail psp's safety criteria (Props. 2.1-2.2,
    Corollaries 1-2) or another check of Theorem 3.1, re-evaluated from the executed states."""
    from psp.transition import transition

    bad = []
    for i, (s_c, act, s_n) in enumerate(zip(traj.states, traj.actions, traj.states[1:])):
        if s_c.standing and act.c_stop:
            continue  # standing still: no step
        step = transition(s_c.v_apex, s_c.dy2, act.i_st.lateral_sign, act.d, act.dtheta, s_n.v_apex, act.dz_foot)
        if not bool(np.all(step.viable)):
            failed = [name for name, ok in step.checks.items() if not bool(np.all(ok))]
            bad.append(f"keyframe {i}: {', '.join(failed)}")
    return bad


def move_segment(game: ActionGame, centre: tuple[float, float], cell_size: float, z0: float,
                 request: str, entered: str, terrain: str, t0: float, offset: int = 0) -> tuple["MoveSegment", Play]:
    """The world-frame motion of one coarse move from the cell whose centre is ``centre``,
    starting at time ``t0`` on ground height ``z0``; the play's fine start and end positions
    fix where it starts and ends (see the module docstring).  Returns the segment and the play."""
    traj, play, violations = game.local_plan(request, entered, terrain, offset)
    if traj is None:
        raise ActionGameError(violations[0])
    fine = cell_size / FINE_PER_CELL
    start_xy = (centre[0] + (play.start[0] - FINE_CENTRE) * fine, centre[1] + (play.start[1] - FINE_CENTRE) * fine)
    end_xy = (centre[0] + (play.end[0] - FINE_CENTRE) * fine, centre[1] + (play.end[1] - FINE_CENTRE) * fine)
    t = np.asarray(traj.t, dtype=float)
    T = float(t[-1]) if t[-1] > 0 else 1.0
    offset = np.array([start_xy[0], start_xy[1], z0])
    com = np.asarray(traj.com, dtype=float) + offset
    error = np.asarray(end_xy) - com[-1, :2]
    ramp = np.clip(t / T, 0.0, 1.0)[:, None]
    com[:, :2] += ramp * error
    vel = np.asarray(traj.com_vel, dtype=float).copy()
    vel[:, :2] += error / T
    feet = np.asarray(traj.footholds, dtype=float) + offset
    ftimes = np.asarray(traj.foot_times, dtype=float)
    feet[:, :2] += np.clip(ftimes / T, 0.0, 1.0)[:, None] * error
    heading = np.interp(t, np.asarray(traj.apex_times, dtype=float), np.unwrap(np.asarray(traj.headings)))
    return MoveSegment(t=t + t0, com=com, com_vel=vel, heading=heading, footholds=feet,
                       foot_sides=tuple(traj.foot_sides), foot_times=ftimes + t0, duration=T,
                       keyframes=len(play.actions), tracking_error=float(np.hypot(*error)),
                       violations=violations), play


#: How long the robot stands for a navigation ``stop`` [s]: about one coarse move of walking,
#: so that the obstacle's one-cell-per-step motion (assumption (b)) keeps a plausible speed.
STOP_DURATION = 6.0
#: Continuous-space safety radius between the robot's CoM and the obstacle's centre [m]:
#: Cassie's half-width (~0.3 m) + the obstacle's radius (0.35 m) + a margin.
SAFETY_RADIUS = 1.0


def terrain_of(grid, cell, nxt, values: tuple[str, ...]) -> str:
    """The action game's terrain input for the move ``cell -> nxt`` (see specs/action.ltl)."""
    stairs = grid.stairs
    if "stair_here" in values:
        if cell in stairs:
            return "stair_here"
        if nxt in stairs:
            return "stair_ahead"
        return "flat"
    return "stairs" if cell in stairs and "stairs" in values else "flat"


def build_motion(mission, game: ActionGame, run, terrain) -> tuple[object, dict]:
    """The MotionPlan of a navigation run (robot, obstacle, coarse snapshots) and its metrics:
    keyframes, keyframe-criterion violations, continuous collisions (CoM closer than
    SAFETY_RADIUS to the obstacle), the largest tracking error, and the duration."""
    from sim.motion_plan import footholds_from
    from sim.plan import CoarseState, MotionPlan

    grid, model = mission.grid, mission.belief
    ts, coms, vels, heads = [], [], [], []
    feet, sides, ftimes = [], [], []
    step_times, obstacle_xy, coarse = [], [], []
    violations: list[str] = []
    tracking, keyframes, clock = 0.0, 0, 0.0
    from psp import constants as K

    def centre(cell):
        return terrain.cell_center(cell)

    yaw = YAW_OF[run.steps[0].heading] if run.steps else 0.0
    offset = 0  # fine cells left of the travel line, carried from one move to the next
    position = centre(run.steps[0].robot) if run.steps else (0.0, 0.0)  # the robot's CoM (x, y)
    for k, step in enumerate(run.steps):
        cell = step.robot
        nxt = run.steps[k + 1].robot if k + 1 < len(run.steps) else mission.next_cell(cell, step.action)
        step_times.append(clock)
        obstacle_xy.append(centre(step.obstacle))
        coarse.append(CoarseState(clock, cell, HEADING_OF[step.heading], step.obstacle, step.visible,
                                  model.seen_from(cell), step.possible))
        z0 = terrain.ground_height(cell) if cell not in grid.stairs else terrain.height_at(*centre(cell))
        if nxt == cell:  # stand still
            n = 4
            tt = clock + np.linspace(0.0, STOP_DURATION, n)
            ts.append(tt), coms.append(np.tile([*position, z0 + K.H_APEX], (n, 1)))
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
        direction = next(d for d in HEADING_OF if mission.next_cell(cell, d) == nxt)
        seg, play = move_segment(game, centre(cell), grid.cell_size, z0, direction, step.heading,
                                 terrain_of(grid, cell, nxt, game.terrain_values), clock, offset)
        dr, dc = CARDINAL[direction]  # the arrival, relative to the next cell's centre
        offset = lateral_offset(direction, play.end[0] - FINE_CENTRE - FINE_PER_CELL * dc,
                                play.end[1] - FINE_CENTRE + FINE_PER_CELL * dr)
        keyframes += seg.keyframes
        violations.extend(f"step {k}: {v}" for v in seg.violations)
        tracking = max(tracking, seg.tracking_error)
        first = 2 if feet else 0  # a move starts standing: its two initial feet are already down
        ts.append(seg.t), coms.append(seg.com), vels.append(seg.com_vel), heads.append(seg.heading)
        feet.extend(seg.footholds[first:]), sides.extend(seg.foot_sides[first:])
        ftimes.extend(seg.foot_times[first:])
        clock += seg.duration
        yaw = float(seg.heading[-1])
        position = (float(seg.com[-1, 0]), float(seg.com[-1, 1]))
    step_times.append(clock)
    if run.steps:
        last = run.steps[-1]
        obstacle_xy.append(centre(last.obstacle))
    t = np.concatenate(ts)
    keep = np.concatenate([[True], np.diff(t) > 1e-9])
    com, vel, heading = np.concatenate(coms)[keep], np.concatenate(vels)[keep], np.concatenate(heads)[keep]
    t = t[keep]
    o_t = np.asarray(step_times)
    o_xy = np.asarray(obstacle_xy, dtype=float)
    ox = np.interp(t, o_t, o_xy[:, 0])
    oy = np.interp(t, o_t, o_xy[:, 1])
    gaps = np.hypot(com[:, 0] - ox, com[:, 1] - oy)
    close = gaps < SAFETY_RADIUS
    yaws = np.interp(np.asarray(ftimes), t, heading)
    plan = MotionPlan(times=t, com_pos=com, com_vel=vel, heading=heading,
                      footholds=footholds_from(np.asarray(feet), sides, np.asarray(ftimes), yaws),
                      obstacle_times=o_t, obstacle_xy=o_xy, coarse=tuple(coarse),
                      info={"spec": mission.path, "navigation_steps": len(run.steps)})
    metrics = {"keyframes": keyframes, "violations": len(violations), "violation_details": violations[:10],
               "continuous_collisions": int(np.count_nonzero(close[1:] & ~close[:-1]) + int(close[0])),
               "min_obstacle_distance": float(gaps.min()), "max_tracking_error": tracking,
               "duration": float(t[-1] - t[0])}
    return plan, metrics


@dataclass
class MotionLayer:
    """The action game and psp for campaigns: checks the motion of whole navigation runs."""

    game: ActionGame
    _terrain: dict = field(default_factory=dict)

    @classmethod
    def load(cls, action_spec: str | Path) -> "MotionLayer":
        from synthesis import read_automaton
        from sim.automata_io import automaton_path

        return cls(ActionGame.load(action_spec, read_automaton(automaton_path(action_spec))))

    def check_run(self, mission, run) -> dict:
        """build_motion's metrics for ``run`` (plus ``details``: the first violations)."""
        key = mission.path
        if key not in self._terrain:
            self._terrain[key] = mission.terrain()
        try:
            plan, metrics = build_motion(mission, self.game, run, self._terrain[key])
        except ActionGameError as exc:
            return {"violations": 1, "keyframes": 0, "continuous_collisions": 0, "details": [str(exc)]}
        from sim.clearance import check_clearance  # the footprint against the walls

        return {**metrics, **check_clearance(plan, self._terrain[key]), "details": metrics["violation_details"]}
