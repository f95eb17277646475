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

- ``random``: otherwise a uniformly random allowed move.
- ``adversarial``: otherwise it heads for the robot and tries to block it: the allowed move with
  the fewest obstacle steps to the robot's next cell (around the walls), ties broken at random.
"""

from __future__ import annotations

import random
from collections import deque
from dataclasses import dataclass, field

from compiler.belief import BeliefModel
from compiler.maps import Cell

POLICIES = ("random", "adversarial")


@dataclass
class ObstaclePolicy:
    """A seeded obstacle mover over ``model``'s motion model."""

    model: BeliefModel
    kind: str = "adversarial"
    seed: int = 0
    patience: int = 3
    clearance: int = 3
    _rng: random.Random = field(init=False, repr=False)
    _waited: int = field(default=0, init=False)

    def __post_init__(self) -> None:
        if self.kind not in POLICIES:
            raise ValueError(f"unknown obstacle policy {self.kind!r} (choose from {', '.join(POLICIES)})")
        self._rng = random.Random(self.seed)

    @property
    def yielding(self) -> bool:
        """Whether the obstacle is currently giving way (assumption (c))."""
        return self._waited >= self.patience

    def candidates(self, obstacle: Cell, robot: Cell, robot_next: Cell) -> list[Cell]:
        """The moves assumptions (a)-(b) allow, in row-major order."""
        moves = sorted(self.model.moves(obstacle))
        if robot_next == robot:
            moves = [c for c in moves if c != robot]
        return moves

    def _yield_move(self, obstacle: Cell, moves: list[Cell], robot: Cell) -> Cell:
        """The first move of a shortest path (through L_o, around the robot) to the nearest cell of
        the best tier: seen by the robot and more than ``clearance`` steps from it; else merely
        more than ``clearance`` steps away; else as far as the obstacle can get."""
        grid, cells = self.model.grid, self.model.cells_o
        first: dict[Cell, Cell | None] = {obstacle: None}  # cell -> first move on the way there
        order = [obstacle]
        queue = deque([obstacle])
        while queue:
            c = queue.popleft()
            for n in grid.neighbours(c):
                if n in cells and n != robot and n not in first:
                    first[n] = n if c == obstacle else first[c]
                    order.append(n)
                    queue.append(n)
        dist = self.model.steps_to(robot)
        seen = self.model.seen_from(robot)
        far = [c for c in order if dist.get(c, 0) > self.clearance]
        tier = [c for c in far if c in seen] or far
        if not tier:
            best = max(dist.get(c, 0) for c in order)
            tier = [c for c in order if dist.get(c, 0) == best]
        target = tier[0]  # breadth-first order: the nearest one
        step = first[target]
        if step is None or step not in moves:
            return obstacle if obstacle in moves else moves[0]
        return step

    def choose(self, obstacle: Cell, robot: Cell, robot_next: Cell) -> Cell:
        """The obstacle's next cell, given its cell and the robot's move ``robot -> robot_next``."""
        self._waited = self._waited + 1 if robot_next == robot else 0
        moves = self.candidates(obstacle, robot, robot_next)
        if not moves:  # boxed in: staying is all that is left (never into a standing robot)
            return obstacle
        if self.yielding:
            return self._yield_move(obstacle, moves, robot_next)
        if self.kind == "random":
            return self._rng.choice(moves)
        dist = self.model.steps_to(robot_next)
        far = max(dist.values(), default=0) + 1
        best = min(dist.get(c, far) for c in moves)
        return self._rng.choice([c for c in moves if dist.get(c, far) == best])
