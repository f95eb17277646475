"""A navigation mission as the simulator needs it: the spec's map, its belief model, the
variables' roles, and the terrain the MuJoCo world is built from.

Everything is read from the compiled spec (``compiler.compile_spec``), never from hand-written
tables: the map (``compiler.maps.GridMap``), the belief declaration's model
(``compiler.belief.BeliefModel``), the structured clauses (to name a broken assumption), and
the goals (the system's liveness clauses).

Vocabulary of the navigation spec (documented in ``specs/common/navigation.ltl``): the robot's
cell (an environment input set by the last navigation action), its cardinal heading (a variable
over ``north, east, south, west``), the navigation action (a system output: ``stop`` or a
direction, spelt ``north`` or ``go_north``), and the belief variable.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from compiler.belief import BeliefModel
from compiler.maps import CARDINAL, Cell, GridMap
from compiler.structured import StructuredSpec
from gaitkeeper.errors import GaitkeeperError

#: Navigation actions by name -> the direction they move the robot (None: stop).  A spec may
#: name the moves ``north`` ... or ``go_north`` ...
NAV_ACTIONS = {"stop": None, **{d: d for d in CARDINAL}, **{f"go_{d}": d for d in CARDINAL}}


def _is_action_domain(names: set[str]) -> bool:
    return "stop" in names and len(names) == 5 and names <= set(NAV_ACTIONS) \
        and {NAV_ACTIONS[n] for n in names} == {None, *CARDINAL}


class MissionError(GaitkeeperError):
    """The spec does not have the shape the simulator needs (one line, names the spec)."""


@dataclass(frozen=True)
class Mission:
    """What the executor reads from a navigation spec.

    ``path``: the spec; ``structured``: its StructuredSpec; ``grid``: its map;
    ``belief``: the BeliefModel of its belief declaration; ``belief_var``, ``robot_var``,
    ``heading_var``, ``action_var``: variable names; ``goals``: (label, cell) of the named goal
    cells the system must visit infinitely often, in liveness order."""

    path: str
    structured: StructuredSpec
    grid: GridMap
    belief: BeliefModel
    belief_var: str
    robot_var: str
    heading_var: str
    action_var: str
    goals: tuple[tuple[str, Cell], ...]

    def terrain(self):
        """The MuJoCo terrain of the mission's map (:func:`sim.terrain.terrain_from_grid`), with
        the goal cells and the map's named cells."""
        from sim.terrain import terrain_from_grid

        return terrain_from_grid(self.grid, goals=tuple(c for _, c in self.goals), names=dict(self.grid.names))

    def next_cell(self, cell: Cell, action: str) -> Cell:
        """succ_r (Sec. IV-C): the cell the navigation action ``action`` leads to."""
        direction = NAV_ACTIONS[action]
        if direction is None:
            return cell
        dr, dc = CARDINAL[direction]
        return (cell[0] + dr, cell[1] + dc)


def load_mission(path: str | Path) -> Mission:
    """Check the ``.ltl`` navigation spec at ``path`` and collect what the simulator needs.

    Raises :class:`compiler.diagnostics.SpecError` for errors in the spec and
    :class:`MissionError` when it lacks a map, a belief declaration or the navigation vocabulary."""
    from compiler.api import compile_spec

    compiled = compile_spec(path, lower_now=False)
    structured = compiled.structured
    grids = list(compiled.maps.values())
    if len(grids) != 1:
        raise MissionError(f"{path}: the simulator needs exactly one map, the spec has {len(grids)}")
    if len(compiled.beliefs) != 1:
        raise MissionError(f"{path}: the simulator needs exactly one belief declaration, "
                           f"the spec has {len(compiled.beliefs)}")
    (belief_var, (model, emission)), = compiled.beliefs.items()
    robot_var = emission.robot
    outputs = [v for v in structured.outputs if _is_action_domain(set(v.value_names.values()))]
    if len(outputs) != 1:
        raise MissionError(f"{path}: no system variable whose values are the navigation actions "
                           "(stop and the four directions)")
    headings = [v for v in structured.inputs + structured.outputs
                if set(v.value_names.values()) == set(CARDINAL)]
    if len(headings) != 1:
        raise MissionError(f"{path}: no variable whose values are the headings {', '.join(CARDINAL)}")
    grid = grids[0]
    goals = []
    for i, name in enumerate(("pickup", "dropoff")):
        cell = grid.lookup(name)
        if cell is None:
            raise MissionError(f"{path}: the map names no '{name}' cell")
        goals.append((f"GT{i + 1}", cell))
    return Mission(path=str(path), structured=structured, grid=grid, belief=model,
                   belief_var=belief_var, robot_var=robot_var, heading_var=headings[0].name,
                   action_var=outputs[0].name, goals=tuple(goals))
