"""Seeded policies of the dynamic obstacle (paper Sec. IV-A, assumptions (a)-(c)).

Each step the obstacle at ``o`` picks its next cell from ``M(o)`` (stay, or a free edge
neighbour: assumption (b)), never the robot's cell when the robot stands still (assumption (a)).

Assumption (c), "it will eventually move out of the way to allow the robot to pass", is what the
navigation spec assumes as an environment liveness (``specs/pickup.ltl``: whenever the robot
waits, infinitely often the closest cell the obstacle may occupy is more than ``clearance``
obstacle steps away).  Under the belief abstraction that needs more than backing off: a hidden
obstacle's belief only grows, so the robot can only learn that the way is clear by *seeing* the
obstacle far away.  Both policies therefore *yield* once the robot has waited ``patience``
consecutive steps: the obstacle heads (shortest path through L_o, around the robot) for the
nearest cell that the robot can see and that is more than ``clearance`` obstacle steps from it
(else merely that far, else as far as it can get), and stays there until the robot moves on.
It avoids such cells in a dead end that one move of the robot can shut (a blind pocket): a
robot that then waits in the pocket's mouth makes assumption (c) impossible to keep, and the
robot's strategy may do exactly that.

- ``random``: otherwise a uniformly random allowed move.
- ``adversarial``: otherwise it heads for the robot and tries to block it: the allowed move with
  the fewest obstacle steps to the robot's next cell (around the walls), ties broken at random.
- ``ambush``: otherwise it lies in wait out of the robot's sight next to a cell the robot must
  pass (an articulation point of the robot's free cells: the stairs, the corridor cells around
  them) -- the hiding cell one obstacle step from such a cell that the robot does not see -- and
  steps out when that is worst for the robot: into the cell the robot is about to enter when it
  can reach it, else into the robot's way when the robot is two cells off.  Within (a)-(b).
- ``sparse``: the random policy with a sparse break of assumption (b) (what SLUGS's recovery is
  for, docs/slugs.md): every ``SPARSE_PERIOD``-th step it jumps to a random cell the robot
  sees, at least ``SPARSE_GAP`` obstacle steps from where it was and from the robot's next
  cell (never onto the robot); otherwise within (a)-(c).
- ``reckless``: a seeded negative control that breaks (a)/(b) on purpose.  Each episode draws
  its reach (2 to ``RECKLESS_REACH`` obstacle steps) and whether it aims at the robot (one
  episode in two).  When the robot's next cell is within reach it jumps, every step, to a
  seeded one of the cells one obstacle step from that cell (one that misses the robot: mostly a
  break of (b) in the robot's sight; the cell is not filtered by sight, so on bigger maps a few
  such jumps land out of sight, breaks the robot cannot detect, and from one or two steps off the
  cell may be a legal obstacle move, no break at all) or, when it aims, of those cells and the robot's next cell itself (a
  collision; into a standing robot, too: a break of (a)); else two obstacle steps towards it
  (a seeded one of those cells, through walls).  Runs against it must report the broken
  assumptions and the collisions where a jump lands on the robot; the jumps that miss are
  what a recovery strategy must answer (docs/sim.md).

``patience`` is how many consecutive waiting steps of the robot the obstacle blocks before it
yields (default :data:`DEFAULT_PATIENCE`; ``default_patience`` gives the largest the episode
length allows on the mission's map, derived by :mod:`sim.patience`, docs/sim.md).
"""

from __future__ import annotations

import random
from collections import deque
from dataclasses import dataclass, field
from functools import cached_property

from compiler.belief import BeliefModel
from compiler.maps import Cell
from sim.patience import PICKUP_BLOCKINGS, PICKUP_ROUND_TRIP

POLICIES = ("random", "adversarial", "ambush", "reckless", "sparse")
#: The patience of the obstacle when none is given [navigation steps].
DEFAULT_PATIENCE = 3
#: The shortest pick-up -> drop-off -> pick-up round trip of specs/pickup.ltl [coarse moves]
#: (what :mod:`sim.patience` derives from that map; a mission's own is derived from its map).
ROUND_TRIP = PICKUP_ROUND_TRIP
#: How often an obstacle may block the robot on one round trip of specs/pickup.ltl (docs/sim.md,
#: derived by :mod:`sim.patience`): on each of the two crossings of the passage between the rooms
#: (the stairs and the cells either side of them) once before and once inside it, and as often
#: at the drop-off nook's entrance.
BLOCKINGS_PER_ROUND_TRIP = PICKUP_BLOCKINGS
#: The longest reach of the reckless obstacle [obstacle steps]: each episode draws its reach from
#: 2..RECKLESS_REACH.
RECKLESS_REACH = 3
#: Steps between two jumps of the sparse obstacle, and the least length of a jump [obstacle steps].
SPARSE_PERIOD = 25
SPARSE_GAP = 3


def default_patience(steps: int, mission=None, automaton=None) -> int:
    """The longest patience assumption (c) allows in an episode of ``steps`` navigation steps
    so that one round trip still fits: the round trip's moves plus its blockings' waits of
    ``patience`` steps each (at least 1).  Both are derived from ``mission``'s map, goals (their
    cells read from ``automaton``) and obstacles (:func:`sim.patience.mission_patience`);
    without a mission, specs/pickup.ltl's ROUND_TRIP and BLOCKINGS_PER_ROUND_TRIP."""
    if mission is not None and automaton is not None:
        from sim.patience import mission_patience

        return mission_patience(mission, automaton, steps)
    return max(1, (steps - ROUND_TRIP) // BLOCKINGS_PER_ROUND_TRIP)


def steps_around(model: BeliefModel, goal: Cell, avoid: Cell) -> dict[Cell, int]:
    """Obstacle steps (through L_o) from every cell to ``goal`` on paths that do not pass
    ``avoid`` (the robot's cell: another obstacle cannot walk through it); ``goal`` itself 0."""
    dist = {goal: 0}
    queue = deque([goal])
    while queue:
        c = queue.popleft()
        for n in model.grid.neighbours(c):
            if n in model.cells_o and n != avoid and n not in dist:
                dist[n] = dist[c] + 1
                queue.append(n)
    return dist


@dataclass
class ObstaclePolicy:
    """A seeded obstacle mover over ``model``'s motion model."""

    model: BeliefModel
    kind: str = "adversarial"
    seed: int = 0
    patience: int = DEFAULT_PATIENCE
    clearance: int = 3
    goals: tuple = ()
    _rng: random.Random = field(init=False, repr=False)
    _waited: int = field(default=0, init=False)
    _spent: set = field(default_factory=set, init=False, repr=False)
    _target: Cell | None = field(default=None, init=False, repr=False)
    _hide: Cell | None = field(default=None, init=False, repr=False)
    _reach: int = field(default=0, init=False, repr=False)
    _aims: bool = field(default=False, init=False, repr=False)
    _steps: int = field(default=0, init=False, repr=False, compare=False)  # calls of choose() so far

    def __post_init__(self) -> None:
        if self.kind not in POLICIES:
            raise ValueError(f"unknown obstacle policy {self.kind!r} (choose from {', '.join(POLICIES)})")
        self._rng = random.Random(self.seed)
        if self.kind == "reckless":
            self._reach = self._rng.randint(2, RECKLESS_REACH)
            self._aims = self._rng.random() < 0.5

    @property
    def yielding(self) -> bool:
        """Whether the obstacle gave way on its last step (assumption (c)): the robot had then
        waited ``patience`` consecutive steps."""
        return self._waited >= self.patience

    def yields_on(self, robot: Cell, robot_next: Cell) -> bool:
        """Whether the obstacle gives way on the step of the robot's move ``robot ->
        robot_next`` (what :meth:`choose` will do with it): the waiting count *after* that
        move, not the last step's (:attr:`yielding`), so a robot that moves again ends the yield
        on that very step and one that waits its ``patience``-th step starts it."""
        return self._waits_after(robot, robot_next) >= self.patience

    def gives_way_on(self, robot: Cell, robot_next: Cell) -> bool:
        """Whether :meth:`choose` makes its yield move on the step of the robot's move ``robot ->
        robot_next``: it yields (:meth:`yields_on`) and is neither the reckless negative control
        (which never gives way) nor a sparse obstacle on a step it jumps.  Only obstacles that
        give way on a step may come to share a cell on it (:mod:`sim.obstacles`)."""
        if self.kind == "reckless" or not self.yields_on(robot, robot_next):
            return False
        return not self._sparse_jump_due()

    def _sparse_jump_due(self) -> bool:
        """Whether the next :meth:`choose` is a sparse obstacle's jump step (every
        ``SPARSE_PERIOD``-th)."""
        return self.kind == "sparse" and (self._steps + 1) % SPARSE_PERIOD == 0

    def _waits_after(self, robot: Cell, robot_next: Cell) -> int:
        """The robot's consecutive waiting steps once it has made the move ``robot -> robot_next``."""
        return self._waited + 1 if robot_next == robot else 0

    def candidates(self, obstacle: Cell, robot: Cell, robot_next: Cell, blocked: frozenset = frozenset()) -> list[Cell]:
        """The moves assumptions (a)-(b) allow, in row-major order, without the ``blocked``
        cells (other obstacles', :mod:`sim.obstacles`); staying is never blocked."""
        moves = sorted(self.model.moves(obstacle))
        if robot_next == robot:
            moves = [c for c in moves if c != robot]
        return [c for c in moves if c == obstacle or c not in blocked]

    def _yield_move(self, obstacle: Cell, moves: list[Cell], robot: Cell, blocked: frozenset = frozenset()) -> Cell:
        """The first move of a shortest path (through L_o, around the robot and the ``blocked``
        cells of other obstacles) to the nearest cell of the best tier: seen by the robot, more
        than ``clearance`` steps from it and not a dead end the robot can shut
        (:meth:`_trappable`); else seen and that far; else merely that far;
        else as far as the obstacle can get."""
        grid, cells = self.model.grid, self.model.cells_o
        first: dict[Cell, Cell | None] = {obstacle: None}  # cell -> first move on the way there
        order = [obstacle]
        queue = deque([obstacle])
        while queue:
            c = queue.popleft()
            for n in grid.neighbours(c):
                if n in cells and n != robot and n not in blocked and n not in first:
                    first[n] = n if c == obstacle else first[c]
                    order.append(n)
                    queue.append(n)
        dist = self.model.steps_to(robot)
        seen = self.model.seen_from(robot)
        far = [c for c in order if dist.get(c, 0) > self.clearance]
        tier = [c for c in far if c in seen]
        tier = [c for c in tier if not self._trappable(c, robot, blocked)] or tier or far
        if not tier:
            best = max(dist.get(c, 0) for c in order)
            tier = [c for c in order if dist.get(c, 0) == best]
        target = tier[0]  # breadth-first order: the nearest one
        step = first[target]
        if step is None or step not in moves:
            return obstacle if obstacle in moves else moves[0]
        return step

    def _trappable(self, c: Cell, robot: Cell, blocked: frozenset = frozenset()) -> bool:
        """Whether one move of the robot from ``robot`` (to ``r2``) can shut an obstacle at ``c``
        away from every cell seen from ``r2`` and more than ``clearance`` steps from it: a dead
        end such as a blind pocket, where a robot that steps into its mouth and waits would make
        assumption (c) impossible to keep (the robot's strategy may do exactly that: it then wins
        by the environment's violation).  ``blocked``: the other obstacles' cells
        (:mod:`sim.obstacles`), which shut a way as the robot does (a pocket whose other exit
        another obstacle holds is a dead end too)."""
        cache = self.__dict__.setdefault("_trappable_at", {})
        key = (c, robot, blocked)
        if key not in cache:
            m = self.model
            cache[key] = False
            for r2 in m.robot_moves(robot):
                if r2 == c:
                    continue
                dist, seen = m.steps_to(r2), m.seen_from(r2)
                reach, queue = {c}, deque([c])
                while queue:
                    x = queue.popleft()
                    for n in m.grid.neighbours(x):
                        if n in m.cells_o and n != r2 and n not in blocked and n not in reach:
                            reach.add(n)
                            queue.append(n)
                if not any(x in seen and dist.get(x, 0) > self.clearance for x in reach):
                    cache[key] = True
                    break
        return cache[key]

    def choose(self, obstacle: Cell, robot: Cell, robot_next: Cell, *, target: Cell | None = None,
               blocked: frozenset = frozenset()) -> Cell:
        """The obstacle's next cell, given its cell and the robot's move ``robot -> robot_next``.
        With several obstacles (:class:`sim.obstacles.ObstacleTeam`): ``target`` is the cell an
        adversarial one heads for instead of ``robot_next`` (the pinch), ``blocked`` the cells
        it must not enter (where the other obstacles are or go)."""
        self._waited = self._waits_after(robot, robot_next)
        if self.kind == "reckless":
            jump = self._reckless(obstacle, robot_next)
            return obstacle if jump in blocked else jump  # another obstacle took that cell
        jump_due = self._sparse_jump_due()
        self._steps += 1
        if jump_due:
            jump = self._sparse_jump(obstacle, robot_next)
            if jump is not None and jump not in blocked:
                return jump
        moves = self.candidates(obstacle, robot, robot_next, blocked)
        if not moves:  # boxed in: staying is all that is left (never into a standing robot)
            return obstacle
        if self.yielding:
            if self.kind == "ambush":
                self._give_way()
            return self._yield_move(obstacle, moves, robot_next, blocked)
        if self.kind in ("random", "sparse"):
            return self._rng.choice(moves)
        if self.kind == "ambush":
            return self._ambush(obstacle, moves, robot, robot_next)
        dist = self.model.steps_to(robot_next) if target is None else steps_around(self.model, target, robot_next)
        far = max(dist.values(), default=0) + 1
        best = min(dist.get(c, far) for c in moves)
        return self._rng.choice([c for c in moves if dist.get(c, far) == best])

    # ---- ambush ----------------------------------------------------------------------------

    @cached_property
    def must_pass(self) -> tuple[Cell, ...]:
        """Cells the robot must pass: the articulation points of the graph of the robot's free
        cells that separate two of ``goals`` (all articulation points when no goals are given),
        in row-major order."""
        import networkx as nx

        grid, cells = self.model.grid, self.model.cells_r
        g = nx.Graph()
        g.add_nodes_from(cells)
        g.add_edges_from((c, n) for c in cells for n in grid.neighbours(c) if n in cells)
        points = sorted(nx.articulation_points(g))
        if len(self.goals) < 2:
            return tuple(points)
        out = []
        for c in points:
            rest = g.subgraph(n for n in cells if n != c)
            if any(not nx.has_path(rest, a, b) for a in self.goals for b in self.goals if a < b and c not in (a, b)):
                out.append(c)
        return tuple(out)

    def _ambush(self, obstacle: Cell, moves: list[Cell], robot: Cell, robot_next: Cell) -> Cell:
        """Step out into the robot's next cell when reachable, or into its way when it is two
        steps off; otherwise go (shortest path) to a hiding cell (seeded choice) out of the
        robot's sight next to the must-pass cell closest to the robot.  A passage the obstacle
        has given way at (assumption (c)) is left alone until the robot is 4 steps past it."""
        dist_r = self.model.steps_to(robot_next)
        self._spent = {c for c in self._spent if dist_r.get(c, 99) < 4}
        if robot_next != robot and robot_next in moves:
            return robot_next  # the worst moment: the cell the robot walks into
        guarding = self._target is not None and self.model.steps_to(self._target).get(robot_next, 99) <= 1
        if guarding and dist_r.get(obstacle, 99) == 2:
            towards = [c for c in moves if dist_r.get(c, 99) == 1]
            if towards:
                return self._rng.choice(towards)
        seen = self.model.seen_from(robot_next)
        targets = sorted((c for c in self.must_pass if c not in self._spent), key=lambda c: (dist_r.get(c, 99), c))
        for target in targets:
            near = self.model.steps_to(target)
            hides = sorted(c for c in self.model.cells_o if near.get(c) == 1 and c not in seen and c != robot_next)
            if hides:
                self._target = target
                if self._hide not in hides:
                    self._hide = self._rng.choice(hides)
                return self._towards(obstacle, moves, self._hide)
        return obstacle if obstacle in moves else moves[0]

    def _give_way(self) -> None:
        """Remember the passage the ambush gave way at (the must-pass cells within 2 steps)."""
        if self._target is not None:
            near = self.model.steps_to(self._target)
            self._spent |= {c for c in self.must_pass if near.get(c, 99) <= 2}
            self._target, self._hide = None, None

    def _towards(self, obstacle: Cell, moves: list[Cell], goal: Cell) -> Cell:
        """The allowed move with the fewest obstacle steps to ``goal`` (staying when there)."""
        dist = self.model.steps_to(goal)
        return min(moves, key=lambda c: (dist.get(c, 99), c != obstacle, c))

    def _sparse_jump(self, obstacle: Cell, robot_next: Cell) -> Cell | None:
        """A seeded jump breaking (b): a cell seen from ``robot_next``, at least SPARSE_GAP
        obstacle steps from ``obstacle`` and from ``robot_next`` (None when there is none)."""
        from_o, from_r = self.model.steps_to(obstacle), self.model.steps_to(robot_next)
        cells = sorted(c for c in self.model.seen_from(robot_next) if c in self.model.cells_o
                       and from_o.get(c, 99) >= SPARSE_GAP and from_r.get(c, 99) >= SPARSE_GAP)
        return self._rng.choice(cells) if cells else None

    # ---- reckless (negative control) -----------------------------------------------------------

    def _reckless(self, obstacle: Cell, robot_next: Cell) -> Cell:
        """Breaks assumptions (a)/(b): when the robot's next cell is within the episode's reach
        (obstacle steps), a seeded one of the cells one obstacle step from it, and of that cell
        itself (a standing robot's cell included) when the episode aims at the robot; else a
        seeded one of the cells two obstacle steps closer to it (through walls: a jump, not a
        path)."""
        dist = self.model.steps_to(robot_next)
        here = dist.get(obstacle, 99)
        if here <= self._reach:
            near = sorted(c for c in self.model.cells_o if dist.get(c, 99) == 1)
            cells = ([robot_next] if self._aims else []) + near
            return self._rng.choice(cells) if cells else obstacle
        closer = sorted((c for c in self.model.cells_o if dist.get(c, 99) == max(here - 2, 0)))
        return self._rng.choice(closer) if closer else obstacle
