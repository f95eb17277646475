"""The executor's belief of the hidden obstacle, kept exactly as the spec constructs it.

The navigation spec's belief variable (paper Sec. IV-E; construction in
``compiler/belief.py``) ranges over ``B_o = L_o + P(P_e)``.  At run time the robot sees the
obstacle only within its visible range, so the executor must feed the automaton the belief
that the construction's ``succ_b`` allows *and* that matches what the robot observed:

    b' = o'                                   if o' in V(r')          (seen)
    b' = {R in P_e : R meets N(b, r, r') \\ V(r')}   otherwise          (hidden)

where ``N(b, r, r')`` is the set of cells the obstacle may reach (``BeliefModel.next_cells``)
and ``V(r')`` the cells visible from the robot's next cell.  Both values are members of
``succ_b(b, r, r')``; an observation outside ``N(b, r, r')`` means the real obstacle broke the
spec's motion assumptions (a)-(b) of Sec. IV-A, and is reported as an
:class:`AssumptionBreak`, never silently absorbed.
"""

from __future__ import annotations

from dataclasses import dataclass

from compiler.belief import Belief, BeliefModel
from compiler.maps import Cell
from gaitkeeper.errors import GaitkeeperError


class AssumptionBreak(GaitkeeperError):
    """The environment moved in a way the spec's assumptions forbid; ``assumption`` names it."""

    def __init__(self, assumption: str, detail: str):
        self.assumption = assumption
        self.detail = detail
        super().__init__(f"{assumption}: {detail}")


@dataclass
class BeliefTracker:
    """The current belief ``belief`` of ``model``, updated by :meth:`step` from each observation."""

    model: BeliefModel
    belief: Belief = None  # type: ignore[assignment]

    def __post_init__(self) -> None:
        if self.belief is None:
            self.belief = self.model.initial_belief()

    def possible_cells(self, robot: Cell) -> frozenset[Cell]:
        """poss(b, r): where the obstacle may be now, with the robot at ``robot``."""
        return self.model.poss(self.belief, robot)

    def step(self, robot: Cell, robot_next: Cell, obstacle_next: Cell) -> Belief:
        """Advance the belief over one navigation step in which the robot moves ``robot`` ->
        ``robot_next`` and the (true) obstacle ends in ``obstacle_next``; returns the new belief.

        Raises :class:`AssumptionBreak` when the observation is impossible under the spec's
        motion model (the obstacle jumped, or walked into a robot standing still)."""
        m = self.model
        if robot_next == robot and obstacle_next == robot:
            raise AssumptionBreak("assumption (a)", f"the obstacle entered {m.grid.value_name(robot)}, "
                                  "where the robot stands still")
        reach = m.next_cells(self.belief, robot, robot_next)
        if obstacle_next not in reach:
            raise AssumptionBreak("assumption (b)", f"the obstacle reached {m.grid.value_name(obstacle_next)}, "
                                  f"which is not one move from where it may have been")
        seen = m.seen_from(robot_next)
        if obstacle_next in seen:
            new = obstacle_next
        else:
            new = m.hidden_belief(reach - seen)
        self.belief = new
        return new

    def observe(self, robot_next: Cell, obstacle_next: Cell) -> Belief:
        """After an :class:`AssumptionBreak`: the belief from the observation alone (the
        obstacle's cell when ``robot_next`` sees it, else every cell of L_o out of sight), which
        holds the true cell whatever the obstacle did. Used when the executor recovers
        (:mod:`sim.recovery`); returns the new belief."""
        m = self.model
        seen = m.seen_from(robot_next)
        self.belief = obstacle_next if obstacle_next in seen else m.hidden_belief(m.cells_o - seen)
        return self.belief

    def name(self) -> str:
        """The belief's value name, as in the symbol table."""
        return self.model.value_name(self.belief)
