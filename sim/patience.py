"""The obstacles' default patience, derived from the mission's own map (docs/sim.md, "Patience").

Assumption (c) only says that a blocking obstacle *eventually* gets out of the way; the
simulator's obstacles give way once the robot has waited ``patience`` consecutive steps
(:mod:`sim.obstacle`).  The default is the largest patience for which one round trip through
the goals still fits into an episode of ``steps`` navigation steps:

    patience = (steps - round_trip) // blockings          (at least 1)

where both numbers come from the map, the goals' cells and the obstacles:

- ``round_trip``: the shortest closed tour of the robot (Sec. IV-C moves, through its free
  cells) from its start cell through one cell of every goal and back (:func:`shortest_tour`);
- ``blockings``: how often the obstacles may make the robot wait on that tour
  (:func:`blockings`), per obstacle (they return one after the other):

  * every crossing of a *blockable passage* counts ``BLOCKINGS_PER_CROSSING`` = 2 (once before
    it and once inside it).  A passage is a connected group of doorway cells between two
    consecutive goals of the tour: cells of the robot's minimal cuts that are a straight run
    of at most three cells (:func:`passage_cells`).  The robot may not step into a cell the
    obstacle may reach (the collision rule, paper Sec. IV-A), and one obstacle in the middle
    of such a run reaches all of it, so one obstacle shuts the way.
  * after a yield the obstacle stands more than ``K`` obstacle steps off (``K`` of assumption
    (c), ``closest_within(B, K)``), and the adversary comes back: when it yielded *ahead* of
    the robot they walk towards each other, the gap closes by 2 per step, and the robot may
    not step into a cell the obstacle may reach, so it is sure of only ``F = max(1, K // 2)``
    moves per yield (:func:`head_on_moves`; one for K = 2 or 3).  So along each leg
    (:func:`_leg_open_moves`): a crossing's span (its first to last cell in the passage) and
    a stretch between two spans walk their first ``K + 1`` moves on the crossing's two
    blockings (the earlier argument's allowance, not the head-on bound: pickup's runs bear it
    out, and with ``F`` there pickup's 8 would be 18) and count 1 per ``F`` moves after that;
    a stretch from or to a goal, where no crossing's blockings come first, counts 1 per ``F``
    moves after its first ``F``.  Both
    failures of the earlier count came from forgetting the head-on return: ferry's 3-move
    stretch to its goal on the lower floor was "walked in one go" (K + 1 = 3) but is blocked
    after every move (8+ blockings traced on a tour counted 4, derived patience 11 at 60
    steps); terrace's doorways on its two-row floors form one 19-cell passage, counted 2 per
    leg although a leg walks up to 12 moves through it (6 blockings counted, patience 27 at
    200 steps: the garage never reached).  warehouse's hall, measured blocked on each of its
    cells at patience 22, is the same head-on return.
  * at least one blocking per leg of the tour (an obstacle can always wait by the next goal).

On the paper's map (specs/pickup.ltl, one obstacle, K = 3) this gives the values the
simulator used before it derived them (:data:`PICKUP_ROUND_TRIP` = 20 coarse moves,
:data:`PICKUP_BLOCKINGS` = 8: two passages, the stairs with the cells either side of them and
the drop-off nook's entrance, each crossed twice; their spans and the stretch between them at
most K + 1 = 4 moves, the stretches to the goals one move); a test checks that they are
reproduced.
"""

from __future__ import annotations

import itertools
from collections import deque
from dataclasses import dataclass

from compiler.maps import Cell
from gaitkeeper.errors import SimulationError

#: Blockings per crossing of a blockable passage: once before it, once inside it.
BLOCKINGS_PER_CROSSING = 2
#: The values of specs/pickup.ltl the derivation reproduces (tests/sim_executor/test_patience.py).
PICKUP_ROUND_TRIP = 20
PICKUP_BLOCKINGS = 8


@dataclass(frozen=True)
class TourPlan:
    """What the default patience is derived from (see the module's docstring)."""

    tour: tuple[Cell, ...]          # the goals' cells in tour order (closed: back to the first)
    path: tuple[Cell, ...]          # the robot's cells along the whole closed tour
    round_trip: int                 # moves of the closed tour
    passages: tuple[frozenset, ...]  # the blockable passages (cells), in row-major order
    crossings: int                  # passage crossings on the tour
    open_moves: int                 # blockings beyond two per crossing (:func:`_leg_open_moves`)
    obstacles: int
    blockings: int

    def patience(self, steps: int) -> int:
        """The largest patience for which the round trip fits into ``steps`` steps (>= 1).  A
        tour without a move (every goal's cell is the start, or no goal names a cell: neither
        the automaton nor the map, :func:`map_goal_cells`, puts one elsewhere) says nothing:
        then specs/pickup.ltl's values."""
        if self.round_trip == 0:
            return max(1, (steps - PICKUP_ROUND_TRIP) // PICKUP_BLOCKINGS)
        return max(1, (steps - self.round_trip) // max(1, self.blockings))


def _bfs(cells: frozenset, grid, start: Cell, removed=frozenset()) -> dict[Cell, Cell | None]:
    """Breadth-first parents over ``cells`` (neighbours in row-major order) from ``start``."""
    parent: dict[Cell, Cell | None] = {start: None}
    queue = deque([start])
    while queue:
        c = queue.popleft()
        for n in sorted(grid.neighbours(c)):
            if n in cells and n not in removed and n not in parent:
                parent[n] = c
                queue.append(n)
    return parent


def _path(cells, grid, a: Cell, b: Cell) -> tuple[Cell, ...]:
    parent = _bfs(cells, grid, a)
    if b not in parent:
        raise SimulationError(f"goal cell {grid.value_name(b)} cannot be reached from {grid.value_name(a)}: the default "
                              "patience cannot be derived (give --patience N)")
    out = [b]
    while out[-1] != a:
        out.append(parent[out[-1]])
    return tuple(reversed(out))


def shortest_tour(cells, grid, goal_cells: list[frozenset]) -> tuple[tuple[Cell, ...], tuple[Cell, ...]]:
    """The shortest closed tour through one cell of every goal (``goal_cells``: per goal its
    cells): (the chosen cells in tour order, the robot's path, closed).  Exhaustive over the
    goals' orders and cells (missions have a handful of goals); ties: the first in row-major
    order of the choices."""
    goals = [sorted(g & cells) for g in goal_cells if g & cells]
    if not goals:
        return (), ()
    dist: dict[Cell, dict[Cell, int]] = {}
    for c in {c for g in goals for c in g}:
        parent = _bfs(cells, grid, c)
        depth = {c: 0}
        for n in parent:  # parents come before children in BFS order
            if parent[n] is not None:
                depth[n] = depth[parent[n]] + 1
        dist[c] = depth
    best = None
    first, rest = goals[0], goals[1:]
    for order in itertools.permutations(range(len(rest))):
        for choice in itertools.product(first, *(rest[i] for i in order)):
            legs = list(zip(choice, choice[1:] + choice[:1]))
            if any(b not in dist[a] for a, b in legs):
                continue
            length = sum(dist[a][b] for a, b in legs)
            if best is None or length < best[0]:
                best = (length, choice)
    if best is None:
        raise SimulationError("the goals' cells are not all reachable from one another: the default "
                              "patience cannot be derived (give --patience N)")
    choice = best[1]
    path = [choice[0]]
    for a, b in zip(choice, choice[1:] + choice[:1]):
        if a != b:
            path.extend(_path(cells, grid, a, b)[1:])
    return tuple(choice), tuple(path)


def _separates(cells, grid, a: Cell, b: Cell, cut: frozenset) -> bool:
    return b not in _bfs(cells, grid, a, cut)


def passage_cells(model, a: Cell, b: Cell, goals: frozenset) -> set[Cell]:
    """The cells of the robot's *doorways* between ``a`` and ``b``: the minimal cuts of the
    robot's free cells (no goal cell in them) that are a straight run of one, two or three
    edge-adjacent cells.  An obstacle in the middle of such a run may reach all of it in one
    step (``model.moves``, assumption (b)), and the robot may not step into a cell the
    obstacle may reach, so one obstacle shuts it."""
    cells, grid = model.cells_r, model.grid
    out: set[Cell] = set()
    for c in sorted(cells):
        for dr, dc in ((0, 1), (1, 0)):
            for k in (1, 2, 3):
                run = frozenset((c[0] + i * dr, c[1] + i * dc) for i in range(k))
                if not run <= cells or run & goals:
                    continue
                if not _separates(cells, grid, a, b, run):
                    continue
                if any(_separates(cells, grid, a, b, run - {x}) for x in run if len(run) > 1):
                    continue  # not minimal
                out |= run
    return out


def _groups(cells: set[Cell], grid) -> list[frozenset]:
    """Connected groups (edge neighbours) of ``cells``, in row-major order."""
    left, out = set(cells), []
    for c in sorted(cells):
        if c not in left:
            continue
        group, queue = {c}, deque([c])
        left.discard(c)
        while queue:
            x = queue.popleft()
            for n in grid.neighbours(x):
                if n in left:
                    left.discard(n)
                    group.add(n)
                    queue.append(n)
        out.append(frozenset(group))
    return out


def head_on_moves(yield_distance: int) -> int:
    """The moves the robot is sure of after a yield when the obstacle comes back head-on: it
    stands more than K = ``yield_distance`` steps off (at K + 1), the gap closes by 2 per step
    (one move each), and the robot may not step into a cell the obstacle may reach (a cell 1
    off, paper Sec. IV-A), so it moves while the gap is at least 3: ``K // 2`` moves (K = 2 or
    3: one move per yield; at least 1)."""
    return max(1, yield_distance // 2)


def _beyond(moves: int, covered: int, free: int) -> int:
    """Blockings of ``moves`` moves whose first ``covered`` are walked without one and the rest
    ``free`` at a time: ceil(max(0, moves - covered) / free)."""
    return -(-max(0, moves - covered) // free)


def _leg_open_moves(leg: tuple[Cell, ...], passages: list[frozenset], yield_distance: int, free: int) -> int:
    """The blockings of one leg's path ``leg`` (goal to goal) beyond its passages' two per
    crossing (the module's docstring), with K = ``yield_distance`` and ``free`` =
    :func:`head_on_moves`:

    - a crossing's span (the leg's first to last cell in the passage) walks its first K + 1
      moves on the crossing's two blockings, then ``free`` moves per blocking;
    - so does a stretch between two crossings' spans;
    - a stretch from or to a goal (no crossing before it) walks ``free`` moves per blocking,
      the first of them counted by the leg's own (at least one per leg)."""
    spans = sorted((min(at), max(at)) for p in passages for at in [[i for i, c in enumerate(leg) if c in p]] if at)
    out = sum(_beyond(j - i, yield_distance + 1, free) for i, j in spans)
    merged: list[list[int]] = []
    for i, j in spans:
        if merged and i <= merged[-1][1]:
            merged[-1][1] = max(merged[-1][1], j)
        else:
            merged.append([i, j])
    if not merged:
        return out + _beyond(len(leg) - 1, free, free)
    out += _beyond(merged[0][0], free, free) + _beyond(len(leg) - 1 - merged[-1][1], free, free)
    out += sum(_beyond(b[0] - a[1], yield_distance + 1, free) for a, b in zip(merged, merged[1:]))
    return out

def tour_plan(model, goal_cells: list[frozenset], *, obstacles: int = 1, yield_distance: int = 3) -> TourPlan:
    """The derivation of the module's docstring on ``model``'s map (a
    :class:`compiler.belief.BeliefModel`: the robot's and the obstacle's cells and moves, its
    start) for the goals' cells ``goal_cells``, ``obstacles`` obstacles yielding to
    ``yield_distance``.  The tour starts and ends on the robot's start cell."""
    cells, grid = model.cells_r, model.grid
    tour, path = shortest_tour(cells, grid, [frozenset({model.robot_start})] + list(goal_cells))
    goals = frozenset(tour)
    legs = [(a, b) for a, b in zip(tour, tour[1:] + tour[:1]) if a != b]
    per_leg = [passage_cells(model, a, b, goals) for a, b in legs]
    passages = tuple(_groups(set().union(*per_leg), grid)) if per_leg else ()
    crossings = sum(1 for leg in per_leg for p in passages if p & leg)
    free = head_on_moves(yield_distance)
    open_moves = 0
    for (a, b), leg in zip(legs, per_leg):
        open_moves += _leg_open_moves(_path(cells, grid, a, b), [p for p in passages if p & leg], yield_distance, free)
    round_trip = len(path) - 1
    # at least once before every goal of the tour: an obstacle can always stand by a goal
    blockings = obstacles * max(BLOCKINGS_PER_CROSSING * crossings + open_moves, len(legs))
    return TourPlan(tour=tour, path=path, round_trip=round_trip, passages=passages, crossings=crossings,
                    open_moves=open_moves, obstacles=obstacles, blockings=blockings)


def map_goal_cells(mission, automaton, labels) -> dict[str, frozenset]:
    """Per goal label of ``labels``, the robot cells of the map in which that goal holds, read
    from the goal's own formula with the robot's cell the only value given (so for a goal
    that reads the robot alone, e.g. ``robot = cafe``; a goal that reads another variable
    gets no cells).  For the goals no state of ``automaton`` reaches
    (:func:`sim.goals.unreached_goals`): the tour still goes where the spec asks."""
    from compiler.structured import Scope, evaluate, parse_formula

    goals = [g for g in mission.goals if g.label in set(labels)]
    robot_var = next((v for v in automaton.variables if v.name == mission.robot_var), None)
    if not goals or robot_var is None:
        return {}
    scope = Scope(mission.structured.inputs, mission.structured.outputs)
    out = {}
    for g in goals:
        tree = parse_formula(g.clause.text, scope, "SYS_LIVENESS")
        cells = set()
        for value, name in sorted(robot_var.value_names.items()):
            values = {mission.robot_var: value, f"{mission.robot_var}'": value}
            try:
                holds = bool(evaluate(tree, values, scope))
            except (KeyError, LookupError, TypeError, ValueError):
                cells = set()  # the goal reads more than the robot's cell: no cells from the map
                break
            if holds:
                cells.add(mission.grid.lookup(name))
        out[g.label] = frozenset(cells)
    return out


def mission_tour_plan(mission, goal_cells: dict | None = None, automaton=None) -> TourPlan:
    """:func:`tour_plan` for ``mission``: its first obstacle's model (all obstacles share the
    map), its goals' cells (``goal_cells``: label -> cells, default
    :func:`sim.goals.goal_cells` of ``automaton``, and for a goal that holds in no state of
    the automaton its cells on the map, :func:`map_goal_cells`),
    its number of obstacles and the largest yield distance of its assumptions (c)."""
    if goal_cells is None:
        from sim.goals import goal_cells as cells_of

        goal_cells = cells_of(mission, automaton)
        unreached = map_goal_cells(mission, automaton, [label for label, cells in goal_cells.items() if not cells])
        goal_cells = {label: cells or unreached.get(label, frozenset()) for label, cells in goal_cells.items()}
    model = mission.obstacles[0].model
    return tour_plan(model, [frozenset(c) for c in goal_cells.values()], obstacles=len(mission.obstacles),
                     yield_distance=max(o.yield_distance for o in mission.obstacles))


_PLANS: dict = {}


def mission_patience(mission, automaton, steps: int) -> int:
    """The default patience of ``mission`` (whose goals' cells are read from ``automaton``) in
    an episode of ``steps`` steps: ``mission_tour_plan(mission, automaton=automaton).patience``,
    the plan kept per mission file and automaton (campaign workers run many episodes)."""
    key = (mission.path, id(automaton))
    if key not in _PLANS:
        _PLANS[key] = (automaton, mission_tour_plan(mission, automaton=automaton))  # the automaton kept alive: its id stays its own
    return _PLANS[key][1].patience(steps)
