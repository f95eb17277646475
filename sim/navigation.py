"""The navigation game at run time (paper Sec. IV-A, IV-E; Fig. 3, top layer).

Each navigation step (the robot enters a coarse cell, or waits one step):

1. the navigation automaton's current state gives the action ``n_a`` (stop or go_<dir>);
2. the environment moves: the robot goes to succ_r(l_r, n_a) with the action's heading; the
   real obstacle picks its next cell with a seeded policy (:mod:`sim.obstacle`), and the
   robot's belief of it is updated from what it sees (:mod:`sim.belief_tracker`);
3. the automaton takes the successor whose inputs are (robot', heading', belief').  None means
   the environment broke an assumption: the run stops and names the clause
   (:mod:`sim.monitor`).

Collisions are checked on the true obstacle cell: the same cell after the step, or a swap.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from synthesis import Automaton
from compiler.maps import Cell
from sim.goals import GoalMonitor
from sim.belief_tracker import AssumptionBreak, BeliefTracker
from sim.mission import NAV_ACTIONS, Mission
from sim.monitor import AssumptionMonitor
from sim.obstacle import ObstaclePolicy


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


@dataclass
class NavRun:
    """A whole navigation episode."""

    steps: list[NavStep] = field(default_factory=list)
    collisions: list[str] = field(default_factory=list)
    assumption_breaks: list[str] = field(default_factory=list)
    goal_visits: dict[str, int] = field(default_factory=dict)

    def summary(self) -> dict:
        return {"steps": len(self.steps), "collisions": len(self.collisions),
                "assumption_breaks": len(self.assumption_breaks), "goal_visits": dict(self.goal_visits),
                "collision_details": self.collisions[:5], "assumption_details": self.assumption_breaks[:5]}


class NavigationExecutor:
    """Runs ``automaton`` (the navigation strategy of ``mission``) against an obstacle policy."""

    def __init__(self, mission: Mission, automaton: Automaton, policy: ObstaclePolicy):
        self.mission = mission
        self.automaton = automaton
        self.policy = policy
        self.monitor = AssumptionMonitor(mission.structured)
        self._var = {v.name: v for v in automaton.variables}
        for name in (mission.robot_var, mission.heading_var, mission.belief_var, mission.action_var):
            if name not in self._var:
                raise ValueError(f"automaton of {automaton.spec!r} has no variable {name!r}")

    def _inputs(self, robot: Cell, heading: str, tracker: BeliefTracker) -> dict[str, str]:
        """The automaton's input values for this situation (the heading only when the
        environment owns it)."""
        m = self.mission
        values = {m.robot_var: m.grid.value_name(robot), m.heading_var: heading, m.belief_var: tracker.name()}
        return {k: v for k, v in values.items() if self._var[k].owner == "input"}

    def _state_raw(self, state: int) -> dict[str, int]:
        return {v.name: int(v.coerce(x)) for v, x in zip(self.automaton.variables, self.automaton.values[state])}

    def _raw(self, values: dict[str, object]) -> dict[str, int]:
        return {k: int(self._var[k].coerce(v)) for k, v in values.items()}

    def run(self, n_steps: int, initial_heading: str | None = None) -> NavRun:
        """Play ``n_steps`` navigation steps from the spec's initial state; returns the run."""
        m, a = self.mission, self.automaton
        model = m.belief
        tracker = BeliefTracker(model)
        robot, obstacle = model.robot_start, model.obstacle_start
        run = NavRun(goal_visits={g.label: 0 for g in m.goals})
        goals = GoalMonitor(m.structured, m.goals)
        state = None
        headings = [initial_heading] if initial_heading else list(self._var[m.heading_var].value_names.values())
        for heading in headings:  # the initial heading the environment's initial condition allows
            state = a.initial_state(self._inputs(robot, heading, tracker))
            if state is not None:
                break
        if state is not None and self._var[m.heading_var].owner == "output":
            heading = str(a.decoded(state)[m.heading_var])
        if state is None:
            run.assumption_breaks.append("initial state: no initial state of the automaton matches the start")
            return run
        held = goals.holding(self._state_raw(state))
        for g, h in zip(m.goals, held):
            run.goal_visits[g.label] += h
        for k in range(n_steps):
            values = a.decoded(state)
            action = str(values[m.action_var])
            run.steps.append(NavStep(k, robot, heading, action, obstacle, tracker.name(),
                                     obstacle in model.seen_from(robot), tracker.possible_cells(robot),
                                     a.label(state)))
            robot_next = m.next_cell(robot, action)
            heading_next = NAV_ACTIONS[action] or heading
            obstacle_next = self.policy.choose(obstacle, robot, robot_next)
            if obstacle_next == robot_next or (obstacle_next == robot and obstacle == robot_next):
                run.collisions.append(f"step {k}: robot {m.grid.value_name(robot)}->{m.grid.value_name(robot_next)}, "
                                      f"obstacle {m.grid.value_name(obstacle)}->{m.grid.value_name(obstacle_next)}")
            try:
                tracker.step(robot, robot_next, obstacle_next)
            except AssumptionBreak as exc:
                run.assumption_breaks.append(f"step {k}: {exc}")
                break
            nxt = self._inputs(robot_next, heading_next, tracker)
            succ = a.successor(state, nxt)
            if succ is None:
                current = {v.name: int(v.coerce(x)) for v, x in zip(a.variables, a.values[state])}
                broken = self.monitor.broken(current, self._raw(nxt))
                named = "; ".join(map(str, broken)) or "no clause fails (the automaton lacks an allowed move)"
                run.assumption_breaks.append(f"step {k}: environment move {nxt} breaks {named}")
                break
            if self._var[m.heading_var].owner == "output":
                heading_next = str(a.decoded(succ)[m.heading_var])
            state, robot, heading, obstacle = succ, robot_next, heading_next, obstacle_next
            now = goals.holding(self._state_raw(state))  # a visit: the goal starts to hold
            for g, h, was in zip(m.goals, now, held):
                run.goal_visits[g.label] += h and not was
            held = now
        return run
