"""Several dynamic obstacles: one seeded policy per ``belief`` declaration, moved together.

A spec with N ``belief`` declarations (one per hidden obstacle, docs/belief.md "Two
obstacles") has N real obstacles in the simulator, in declaration order.  Each has its own
policy of :mod:`sim.obstacle` (``random``, ``adversarial``, ``ambush``, ...), chosen on the
command line as one name for all (``--obstacle adversarial``) or a comma-separated list, one
per obstacle (``--obstacle adversarial,random``).  Each keeps assumptions (a)-(c) of Sec.
IV-A on its own, against the robot, as each belief of the spec assumes.  In addition an
obstacle moves onto a cell another one holds (or moves onto in the same step) only when both
are *yielding* on that step (assumption (c): giving way to a waiting robot); once they share
it, either may stay (staying is never blocked) until it moves off.  The spec's beliefs do not
see each other, so its environment may put every obstacle on one cell; a simulator stricter
than that can make the joint assumption (c) impossible to keep: a robot waiting where a single
cell is both in its sight and far enough away waits for ever (the campaign's seed 477,
docs/belief.md).  Two machines parked side by side fit one 2.7 m cell (0.35 m radius each);
the motion layer sets the obstacles that share a cell apart inside it
(``sim.motion.obstacle_centres``), so the MuJoCo world and the figures show them side by
side.  Obstacles that block or chase the robot never come to share a cell.

The adversarial obstacles coordinate: they *pinch*.  The adversarial obstacle closest (in
its own obstacle steps) to the robot's next cell heads for that cell, as a lone adversary
does; every further one heads for a cell next to it, the free neighbour farthest (in obstacle
steps around the robot, which no obstacle walks through) from the obstacles already assigned, so that the robot is approached from two sides (in a corridor,
from both ends).  Each yields, as a lone obstacle does, once the robot has waited its
patience (assumption (c)); since the robot's waiting is the same for all, they yield
together, which is what the joint assumption (c) of ``specs/pickup_two_obstacles_joint.ltl``
asks.
"""

from __future__ import annotations

from dataclasses import dataclass

from compiler.maps import Cell
from gaitkeeper.errors import UsageError
from sim.obstacle import POLICIES, ObstaclePolicy, steps_around

#: Seed offset between consecutive obstacles (obstacle 0 keeps the episode's seed, so a
#: one-obstacle run is the same as before several obstacles existed).
SEED_STRIDE = 1_000_003


class PolicyListError(UsageError):
    """A bad ``--obstacle`` value: an unknown policy, or a list of the wrong length."""


def parse_policies(text: str) -> tuple[str, ...]:
    """The policies of ``--obstacle TEXT``: one name, or names separated by commas (one per
    obstacle, in the spec's declaration order).  Raises :class:`PolicyListError` for an empty
    or unknown name.  Used as an argparse ``type`` (argparse reports the message)."""
    names = tuple(n.strip() for n in str(text).split(","))
    for n in names:
        if n not in POLICIES:
            shown = n if n else "(empty)"
            raise PolicyListError(f"unknown obstacle policy {shown!r} in {text!r} (choose from {', '.join(POLICIES)}; "
                                  "one for every obstacle, or one per obstacle separated by commas)")
    return names


def policies_for(obstacle: str | tuple[str, ...], names: tuple[str, ...]) -> tuple[str, ...]:
    """One policy per obstacle ``names`` (the belief variables) from ``obstacle``: a single
    policy applies to all; a list must have one per obstacle.  Raises :class:`PolicyListError`."""
    kinds = parse_policies(obstacle) if isinstance(obstacle, str) else tuple(obstacle)
    if len(kinds) == 1:
        return kinds * len(names)
    if len(kinds) != len(names):
        raise PolicyListError(f"--obstacle {','.join(kinds)}: {len(kinds)} policies for {len(names)} obstacle(s) "
                              f"({', '.join(names)}, the spec's belief declarations in order): give one policy "
                              "for all or one per obstacle")
    return kinds


@dataclass
class ObstacleTeam:
    """The obstacles of a run: ``policies[k]`` moves the obstacle of the mission's k-th belief."""

    policies: list[ObstaclePolicy]

    def __post_init__(self) -> None:
        if not self.policies:
            raise ValueError("an obstacle team needs at least one policy")

    def __len__(self) -> int:
        return len(self.policies)

    def targets(self, obstacles: tuple[Cell, ...], robot: Cell, robot_next: Cell) -> list[Cell | None]:
        """The pinch on the robot's move ``robot -> robot_next``: per obstacle, the cell an
        adversarial one heads for (None for the others, for the ones that give way on this step,
        and for a lone adversary, which heads for ``robot_next`` as in :mod:`sim.obstacle`).
        Whether one gives way is decided by this step's waiting count
        (:meth:`ObstaclePolicy.yields_on`), as its ``choose`` decides it."""
        adv = [k for k, p in enumerate(self.policies) if p.kind == "adversarial" and not p.yields_on(robot, robot_next)]
        out: list[Cell | None] = [None] * len(self.policies)
        if len(adv) < 2:
            return out
        dist = {k: self.policies[k].model.steps_to(robot_next) for k in adv}
        far = 10 ** 6
        adv.sort(key=lambda k: (dist[k].get(obstacles[k], far), k))
        lead = adv[0]
        out[lead] = robot_next
        taken = [robot_next]
        for k in adv[1:]:
            model = self.policies[k].model
            sides = [n for n in sorted(model.grid.neighbours(robot_next)) if n in model.cells_o and n not in taken]
            if not sides:
                out[k] = robot_next
                continue
            # the side farthest from the obstacles already closing in (their current cells)
            here = [obstacles[j] for j in adv if out[j] is not None]
            spread = {n: min(steps_around(model, n, robot_next).get(o, far) for o in here) for n in sides}
            best = max(sides, key=lambda n: (spread[n], -dist[k].get(n, far), tuple(-x for x in n)))
            out[k] = best
            taken.append(best)
        return out

    def choose(self, obstacles: tuple[Cell, ...], robot: Cell, robot_next: Cell) -> tuple[Cell, ...]:
        """Every obstacle's next cell, given their cells and the robot's move ``robot ->
        robot_next``; obstacles move in declaration order.  An obstacle never moves onto a cell
        another one holds or ends on (one that cannot avoid it stays where it is; staying is
        never blocked), except that two obstacles that both give way on this step
        (:meth:`ObstaclePolicy.gives_way_on`) may come to share a cell (module docstring): for a
        yielding obstacle only the others that do not yield block the way."""
        if len(self.policies) == 1:
            return (self.policies[0].choose(obstacles[0], robot, robot_next),)
        targets = self.targets(obstacles, robot, robot_next)
        yielding = [p.gives_way_on(robot, robot_next) for p in self.policies]
        out: list[Cell] = []
        for k, policy in enumerate(self.policies):
            # the others: where the earlier ones went, where the later ones still are
            others = [(j, out[j]) for j in range(k)] + [(j, obstacles[j]) for j in range(k + 1, len(obstacles))]
            blocked = frozenset(c for j, c in others if not (yielding[k] and yielding[j]))
            out.append(policy.choose(obstacles[k], robot, robot_next, target=targets[k], blocked=blocked))
        return tuple(out)


def make_team(mission, obstacle, seed: int, *, goals=(), patience: int) -> ObstacleTeam:
    """The seeded obstacles of ``mission`` (one per belief): policy ``policies_for(obstacle)``,
    obstacle k seeded ``seed + k * SEED_STRIDE``, each yielding to its own assumption (c)'s
    distance; ``goals``: the goal cells the ambush separates."""
    kinds = policies_for(obstacle, mission.obstacle_names)
    return ObstacleTeam([ObstaclePolicy(o.model, kind, seed + k * SEED_STRIDE, goals=tuple(goals),
                                        clearance=o.yield_distance, patience=patience)
                         for k, (o, kind) in enumerate(zip(mission.obstacles, kinds))])
