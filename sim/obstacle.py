"""Seeded policies of the dynamic obstacle (paper Sec. IV-A, assumptions (a)-(c)).

Each step the obstacle at ``o`` picks its next cell from ``M(o)`` (stay, or a free edge
neighbour: assumption (b)), never the robot's cell when the robot stands still (assumption (a)).
Assumption (c) ("it will eventually move out of the way") is honoured by a *patience*: a policy
that has stayed next to the robot for ``patience`` consecutive steps backs off for ``retreat``
steps, moving to the allowed cell farthest from the robot.

- ``random``: a uniformly random allowed move.
- ``adversarial``: heads for the robot and tries to block it: the allowed move with the fewest
  obstacle steps to the robot's next cell (around the walls), ties broken at random (seeded).

The caller may further restrict the candidates (e.g. to the moves the spec's environment
assumptions allow) through ``allowed``.
"""

from __future__ import annotations

import random
from dataclasses import dataclass, field
from typing import Callable, Iterable

from compiler.belief import BeliefModel
from compiler.maps import Cell

POLICIES = ("random", "adversarial")


@dataclass
class ObstaclePolicy:
    """A seeded obstacle mover over ``model``'s motion model."""

    model: BeliefModel
    kind: str = "adversarial"
    seed: int = 0
    patience: int = 4
    retreat: int = 3
    _rng: random.Random = field(init=False, repr=False)
    _near_for: int = field(default=0, init=False)
    _retreating: int = field(default=0, init=False)

    def __post_init__(self) -> None:
        if self.kind not in POLICIES:
            raise ValueError(f"unknown obstacle policy {self.kind!r} (choose from {', '.join(POLICIES)})")
        self._rng = random.Random(self.seed)

    def candidates(self, obstacle: Cell, robot: Cell, robot_next: Cell) -> list[Cell]:
        """The moves the motion assumptions (a)-(b) allow, in row-major order."""
        moves = sorted(self.model.moves(obstacle))
        if robot_next == robot:
            moves = [c for c in moves if c != robot]
        return moves

    def choose(self, obstacle: Cell, robot: Cell, robot_next: Cell,
               allowed: Callable[[Cell], bool] | None = None) -> Cell:
        """The obstacle's next cell, given its cell and the robot's move ``robot -> robot_next``."""
        moves = [c for c in self.candidates(obstacle, robot, robot_next) if allowed is None or allowed(c)]
        if not moves:  # nothing allowed: stay (allowed by (b) unless the robot is there, see (a))
            return obstacle
        dist = self.model.steps_to(robot_next)
        far = max(dist.values(), default=0) + 1

        def steps(c: Cell) -> int:
            return dist.get(c, far)

        if self.kind == "random":
            return self._rng.choice(moves)
        near_now = steps(obstacle) <= 1
        self._near_for = self._near_for + 1 if near_now else 0
        if self._retreating == 0 and self._near_for >= self.patience:
            self._retreating, self._near_for = self.retreat, 0
        if self._retreating > 0:
            self._retreating -= 1
            best = max(steps(c) for c in moves)
        else:
            best = min(steps(c) for c in moves)
        ties = [c for c in moves if steps(c) == best]
        return self._rng.choice(ties)


def initial_cells(model: BeliefModel) -> Iterable[Cell]:
    """Where the obstacle may start: the spec's known initial cell (Sec. IV-E)."""
    return (model.obstacle_start,)
