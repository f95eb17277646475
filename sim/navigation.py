"""The navigation game at run time (paper Sec. IV-A, IV-E; Fig. 3, top layer).

Each navigation step (the robot enters a coarse cell, or waits one step):

1. the navigation automaton's current state gives the action ``n_a`` (stop or go_<dir>);
2. the environment moves: the robot goes to succ_r(l_r, n_a) with the action's heading; the
   real obstacle picks its next cell with a seeded policy (:mod:`sim.obstacle`), and the
   robot's belief of it is updated from what it sees (:mod:`sim.belief_tracker`);
3. the automaton takes the successor whose inputs are (robot', heading', belief').  None means
   the environment broke an assumption: the run stops and names the clause
   (:mod:`sim.monitor`).  With a recovery strategy (:mod:`sim.recovery`, ``gaitkeeper synth
   --recovery``) the run goes on instead, on SLUGS's recovery relation from the belief the
   robot observes; where that relation has no move either, :class:`sim.recovery.Retreat` gets
   back onto the automaton or retreats one safe step, and the run stops only when the robot is
   cornered (``cannot_recover`` says why).  A break is ``recovered`` once the play is back in
   the winning region with no collision since.  Collisions on steps where the environment kept
   its assumptions after a break are ``collisions_recovering`` (the recovery's own; a
   collision on a break step is the obstacle's illegal move landing on the robot).

Collisions are checked on the true obstacle cell: the same cell after the step, or a swap.

Several obstacles (one per ``belief`` declaration of the spec, :mod:`sim.obstacles`): one
belief tracker and one policy each; the automaton reads every belief variable; a collision
with any obstacle is a collision (named after its belief), and the run's metrics are also
given per obstacle (``obstacles`` of :meth:`NavRun.summary`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from synthesis import Automaton
from compiler.maps import Cell
from sim.goals import GoalMonitor
from sim.belief_tracker import AssumptionBreak, BeliefTracker
from sim.mission import NAV_ACTIONS, Mission
from sim.monitor import AssumptionMonitor
from sim.obstacle import ObstaclePolicy
from gaitkeeper.errors import SimulationError


@dataclass(frozen=True)
class NavStep:
    """One navigation step: the state on entry and the action taken."""

    index: int
    robot: Cell
    heading: str
    action: str
    obstacle: Cell
    belief: str
    visible: bool
    possible: frozenset[Cell]
    automaton_state: str
    #: every obstacle's cell, belief name, visibility and possible cells, in the spec's
    #: declaration order (the single fields above are the first obstacle's); () means one
    obstacles: tuple = ()
    beliefs: tuple = ()
    visibles: tuple = ()
    possibles: tuple = ()

    @property
    def all_obstacles(self) -> tuple:
        """Every obstacle's true cell (the first alone for a step made with one obstacle)."""
        return self.obstacles or (self.obstacle,)

    @property
    def all_possible(self) -> tuple:
        """Every obstacle's possible cells poss(b, r)."""
        return self.possibles or (self.possible,)

    @property
    def all_visible(self) -> tuple:
        return self.visibles or (self.visible,)


@dataclass
class NavRun:
    """A whole navigation episode."""

    steps: list[NavStep] = field(default_factory=list)
    collisions: list[str] = field(default_factory=list)
    assumption_breaks: list[str] = field(default_factory=list)
    goal_visits: dict[str, int] = field(default_factory=dict)
    recovery: bool = False  # whether the run followed a recovery strategy after breaks
    recovered: int = 0      # assumption breaks the recovery strategy answered
    collisions_recovering: list[str] = field(default_factory=list)
    stopped: str | None = None  # why a recovering run stopped without an assumption break
    cannot: str | None = None   # why the run could not recover (cornered: sim.recovery.Retreat)
    retreat_steps: int = 0      # steps on the retreat, outside the winning region
    unresolved: int = 0         # breaks not back in the winning region when the run ended
    recovering_steps: list[int] = field(default_factory=list)  # steps after a break, within the assumptions
    round_trip_step: int | None = None  # steps until every goal was entered after the start
    obstacle_names: tuple = ("obstacle",)  # the belief variables, one per obstacle
    collisions_with: list[int] = field(default_factory=list)  # per collision: the obstacle's index

    def closest_approach(self, k: int | None = None) -> float | None:
        """The least distance between the robot's and the true cell centre of obstacle ``k``
        (None: of any obstacle) over the run's steps [cells] (None for a run without steps)."""
        if not self.steps:
            return None
        return round(min(self._distances(k)), 3)

    def _distances(self, k: int | None = None) -> list[float]:
        """Per step, the distance to obstacle ``k`` (None: to the nearest obstacle) [cells]."""
        def dist(s, o):
            return math.hypot(s.robot[0] - o[0], s.robot[1] - o[1])

        if k is None:
            return [min(dist(s, o) for o in s.all_obstacles) for s in self.steps]
        return [dist(s, s.all_obstacles[k]) for s in self.steps]

    def mean_distance(self, k: int | None = None) -> float | None:
        """The mean distance between the robot's cell and obstacle ``k``'s (None: the nearest
        obstacle's) [cells]."""
        d = self._distances(k)
        return round(sum(d) / len(d), 3) if d else None

    def adjacent_steps(self, k: int | None = None) -> int:
        """Steps on which obstacle ``k`` (None: any obstacle) was on a cell next to the robot's."""
        return sum(1 for x in self._distances(k) if x <= 1.0)

    def per_obstacle(self) -> dict:
        """Per obstacle (by belief name): its collisions, closest approach, mean distance and
        steps next to the robot [cells]."""
        return {name: {"collisions": sum(1 for j in self.collisions_with if j == k),
                       "closest_approach_cells": self.closest_approach(k) if self.steps else None,
                       "mean_distance_cells": self.mean_distance(k), "adjacent_steps": self.adjacent_steps(k)}
                for k, name in enumerate(self.obstacle_names)}

    def recovering_collisions(self, steps) -> int:
        """How many of the continuous check's collisions, given by their step indices
        (``continuous_collision_steps`` of :func:`sim.motion.build_motion`), are on steps
        after a break on which the environment kept its assumptions (``collisions_recovering``
        that the cell-level check does not see)."""
        recovering = set(self.recovering_steps)
        return sum(1 for k in steps if k in recovering)

    def summary(self) -> dict:
        out = {"steps": len(self.steps), "collisions": len(self.collisions),
               "assumption_breaks": len(self.assumption_breaks), "goal_visits": dict(self.goal_visits),
               "collision_details": self.collisions[:5], "assumption_details": self.assumption_breaks[:5],
               "steps_to_goals": self.round_trip_step, "closest_approach_cells": self.closest_approach(),
               "mean_distance_cells": self.mean_distance(), "adjacent_steps": self.adjacent_steps()}
        if len(self.obstacle_names) > 1:
            out["obstacles"] = self.per_obstacle()
        if self.recovery:
            out |= {"recovered": self.recovered, "collisions_recovering": len(self.collisions_recovering),
                    "retreat_steps": self.retreat_steps, "breaks_unresolved": self.unresolved}
            if self.stopped:
                out["stopped"] = self.stopped
            if self.cannot:
                out["cannot_recover"] = self.cannot
        return out


class NavigationExecutor:
    """Runs ``automaton`` (the navigation strategy of ``mission``) against the obstacles' policies."""

    def __init__(self, mission: Mission, automaton: Automaton, policy, recovery=None, choose=None,
                 retreat: bool = True):
        """``policy``: an :class:`ObstaclePolicy` (a mission with one obstacle), a list of them
        (one per belief of the mission, in declaration order) or a
        :class:`sim.obstacles.ObstacleTeam`. ``recovery``: a :class:`sim.recovery.RecoveryStrategy` of the same spec, followed
        after an assumption break (None: the run stops at the first break). ``choose``: for a
        permissive automaton (several successors for one input), ``choose(executor,
        candidates, robot_next, tracker)`` picks one (sim/strategies.py); None: the first.
        ``retreat``: where the relation has no move either, resynchronise or retreat
        (:class:`sim.recovery.Retreat`); False: stop there (SLUGS's relation alone)."""
        from sim.obstacles import ObstacleTeam

        team = policy if isinstance(policy, ObstacleTeam) else \
            ObstacleTeam([policy] if isinstance(policy, ObstaclePolicy) else list(policy))
        if len(team) != len(mission.obstacles):
            raise SimulationError(f"{mission.path}: {len(team)} obstacle policies for {len(mission.obstacles)} "
                                  f"obstacle(s) ({', '.join(mission.obstacle_names)})")
        if recovery is not None and len(team) > 1:
            raise SimulationError(f"{mission.path}: the recovery strategy follows one obstacle's belief; "
                                  f"with {len(team)} obstacles ({', '.join(mission.obstacle_names)}) it is not "
                                  "supported (run the default strategy)")
        self.team = team
        self.policy = team.policies[0]
        self.choose = choose
        self.mission = mission
        self.automaton = automaton
        self.policy = policy
        self.recovery = recovery
        self.retreat = None
        if recovery is not None and retreat:
            from sim.recovery import Retreat

            self.retreat = Retreat(mission, automaton)
        self.monitor = AssumptionMonitor(mission.structured)
        self._var = {v.name: v for v in automaton.variables}
        for name in (mission.robot_var, mission.heading_var, mission.action_var, *mission.obstacle_names):
            if name not in self._var:
                raise ValueError(f"automaton of {automaton.spec!r} has no variable {name!r}")

    def _inputs(self, robot: Cell, heading: str, tracker) -> dict[str, str]:
        """The automaton's input values for this situation (the heading only when the
        environment owns it); ``tracker``: the obstacles' belief trackers (or the one)."""
        m = self.mission
        trackers = tracker if isinstance(tracker, (list, tuple)) else [tracker]
        values = {m.robot_var: m.grid.value_name(robot), m.heading_var: heading}
        values |= {name: t.name() for name, t in zip(m.obstacle_names, trackers)}
        return {k: v for k, v in values.items() if self._var[k].owner == "input"}

    def _named(self, raw) -> dict[str, int]:
        """Raw values (automaton variable order) by name, as ints."""
        return {v.name: int(v.coerce(x)) for v, x in zip(self.automaton.variables, raw)}

    def _raw(self, values: dict[str, object]) -> dict[str, int]:
        return {k: int(self._var[k].coerce(v)) for k, v in values.items()}

    def run(self, n_steps: int, initial_heading: str | None = None) -> NavRun:
        """Play ``n_steps`` navigation steps from the spec's initial state; returns the run."""
        m, a = self.mission, self.automaton
        model = m.belief
        trackers = [BeliefTracker(o.model) for o in m.obstacles]
        self.trackers = trackers
        tracker = trackers[0]
        several = len(trackers) > 1
        robot = model.robot_start
        obstacles = tuple(o.model.obstacle_start for o in m.obstacles)
        obstacle = obstacles[0]
        run = NavRun(goal_visits={g.label: 0 for g in m.goals}, obstacle_names=m.obstacle_names)
        goals = GoalMonitor(m.structured, m.goals)
        state = None
        headings = [initial_heading] if initial_heading else list(self._var[m.heading_var].value_names.values())
        for heading in headings:  # the initial heading the environment's initial condition allows
            state = a.initial_state(self._inputs(robot, heading, trackers))
            if state is not None:
                break
        if state is not None and self._var[m.heading_var].owner == "output":
            heading = str(a.decoded(state)[m.heading_var])
        if state is None:
            run.assumption_breaks.append("initial state: no initial state of the automaton matches the start")
            return run
        rec = self.recovery
        run.recovery = rec is not None
        self._resynced = False
        cur, goal, recovering = a.values[state], 0, False  # raw values; the goal pursued (recovery only)
        pending, collided = 0, False  # breaks not yet back in the winning region; a collision since
        held = goals.holding(self._named(cur))
        for g, h in zip(m.goals, held):
            run.goal_visits[g.label] += h
        entered: set[str] = set()  # goals that started to hold after the start
        for k in range(n_steps):
            values = self._decoded(cur)
            action = str(values[m.action_var])
            seen_now = [o.model.seen_from(robot) for o in m.obstacles]
            extra = {}
            if several:
                extra = dict(obstacles=obstacles, beliefs=tuple(t.name() for t in trackers),
                             visibles=tuple(o in v for o, v in zip(obstacles, seen_now)),
                             possibles=tuple(t.possible_cells(robot) for t in trackers))
            run.steps.append(NavStep(k, robot, heading, action, obstacle, tracker.name(),
                                     obstacle in seen_now[0], tracker.possible_cells(robot),
                                     a.label(state) if state is not None else f"recovery(goal {goal})", **extra))
            robot_next = m.next_cell(robot, action)
            heading_next = NAV_ACTIONS[action] or heading
            obstacles_next = self.team.choose(obstacles, robot, robot_next)
            obstacle_next = obstacles_next[0]
            collision = None
            for j, (o, o_next) in enumerate(zip(obstacles, obstacles_next)):
                if o_next == robot_next or (o_next == robot and o == robot_next):
                    collision = (f"step {k}: robot {m.grid.value_name(robot)}->{m.grid.value_name(robot_next)}, "
                                 f"{m.obstacle_names[j] if several else 'obstacle'} "
                                 f"{m.grid.value_name(o)}->{m.grid.value_name(o_next)}")
                    run.collisions.append(collision)
                    run.collisions_with.append(j)
            broke = None
            for j, (t, o_next) in enumerate(zip(trackers, obstacles_next)):
                try:
                    t.step(robot, robot_next, o_next)
                except AssumptionBreak as exc:
                    if broke is None:
                        broke = f"step {k}: {m.obstacle_names[j] + ': ' if several else ''}{exc}"
                    t.observe(robot_next, o_next)
            if broke is not None and rec is None:
                run.assumption_breaks.append(broke)
                break
            if collision and recovering and broke is None:
                run.collisions_recovering.append(collision)
            if recovering and broke is None:
                run.recovering_steps.append(k)
            nxt = self._inputs(robot_next, heading_next, trackers)
            succ = self._successor(state, nxt, robot_next, tracker) if state is not None and broke is None else None
            if succ is None and state is not None and broke is None:
                broken = self.monitor.broken(self._named(cur), self._raw(nxt))
                named = "; ".join(map(str, broken)) or "no clause fails (the automaton lacks an allowed move)"
                broke = f"step {k}: environment move {nxt} breaks {named}"
                if rec is None:
                    run.assumption_breaks.append(broke)
                    break
            if succ is not None:
                nxt_values = a.values[succ]
                if rec is not None:
                    goal = self._next_goal(cur, goal, nxt_values)
            else:  # on SLUGS's recovery relation, else the retreat (sim/recovery.py)
                if broke:
                    run.assumption_breaks.append(broke)
                    pending += 1
                collided = collided or (pending > 0 and collision is not None)
                nxt_values, goal = self._recovery_move(cur, goal, nxt)
                back = nxt_values is not None  # the relation answers: in the winning region
                why = (f"the recovery strategy has no move for it: no winning position of the spec has the "
                       f"inputs {nxt} (from {self.automaton.valuation_text(cur)})")
                if nxt_values is None and self.retreat is not None:
                    found = self.retreat.step(cur, self._input_raw(nxt), robot_next, tracker)
                    if isinstance(found, str):
                        why += f"; {found}"
                        run.cannot = f"step {k}: {found}"
                    else:
                        succ, nxt_values = found
                        back = succ is not None
                        run.retreat_steps += succ is None
                        if back:  # on the automaton again; its goal counter is read off its next move
                            goal, self._resynced = None, True
                if nxt_values is None:
                    if broke:
                        run.assumption_breaks[-1] += f"; {why}"
                    else:  # no break: a relation that is not a winning strategy (tests make one)
                        run.stopped = f"step {k}: {why}"
                    break
                if back and pending:
                    run.recovered += 0 if collided else pending
                    pending, collided = 0, False
                run.unresolved = pending
                recovering = recovering or broke is not None
            if self._var[m.heading_var].owner == "output":
                heading_next = str(self._decoded(nxt_values)[m.heading_var])
            state, cur, robot, heading, obstacle = succ, nxt_values, robot_next, heading_next, obstacle_next
            obstacles = obstacles_next
            now = goals.holding(self._named(cur))  # a visit: the goal starts to hold
            for g, h, was in zip(m.goals, now, held):
                if h and not was:
                    run.goal_visits[g.label] += 1
                    entered.add(g.label)
            held = now
            if run.round_trip_step is None and len(entered) == len(m.goals):
                run.round_trip_step = k + 1
        return run

    def _successor(self, state: int, nxt: dict[str, str], robot_next: Cell, tracker: BeliefTracker) -> int | None:
        a = self.automaton
        if self.choose is None:
            return a.successor(state, nxt)
        key = a._inputs_key(nxt)
        candidates = [t for t in a.successors[state] if a.input_values(t) == key]
        return self.choose(self, candidates, robot_next, tracker) if candidates else None

    # -- values and the recovery relation ---------------------------------------------------

    def _decoded(self, raw) -> dict[str, object]:
        """Raw values (automaton variable order) by name, in source terms (as Automaton.decoded)."""
        out = {}
        for v, x in zip(self.automaton.variables, raw):
            out[v.name] = x if v.kind == "bool" or int(x) not in v.value_names else v.value_names[int(x)]
        return out

    def _next_goal(self, cur, goal: int | None, nxt_values) -> int:
        """The goal pursued after the automaton's move cur -> nxt_values, read off the recovery
        relation (which holds the explicit strategy's moves, sim/recovery.py)."""
        rec = self.recovery
        # None: unknown, after a resynchronisation onto the automaton (Retreat), whose states
        # need not carry the relation's goal counter: read off each move, never a mismatch
        goals = (goal,) if goal is not None else range(rec.goals)
        for tries in ((goals, range(rec.goals)) if self._resynced else (goals,)):
            for g in tries:
                for j in ((g + 1) % rec.goals, g):
                    if rec.allows(cur, g, nxt_values, j):
                        return j
        if self._resynced:
            return None
        from sim.recovery import RecoveryFileError

        raise RecoveryFileError(f"{rec.dump.path}: the recovery strategy does not hold the automaton's move "
                                f"{self.automaton.valuation_text(cur)} -> {self.automaton.valuation_text(nxt_values)} "
                                "(made from another spec? run gaitkeeper synth --recovery again)")

    def _input_raw(self, nxt: dict[str, str]) -> tuple:
        return tuple(v.coerce(nxt[v.name]) for v in self.automaton.variables if v.owner == "input")

    def _recovery_move(self, cur, goal: int, nxt: dict[str, str]):
        """(next raw values, next goal) of the recovery relation, or (None, goal)."""
        ins = self._input_raw(nxt)
        move = None
        for g in (range(self.recovery.goals) if goal is None else (goal,)):  # None: unknown (resynchronised)
            move = self.recovery.move(cur, g, ins)
            if move is not None:
                break
        return (None, goal) if move is None else move
