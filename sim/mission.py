"""A navigation mission as the simulator needs it: the spec's map, its belief model, the
variables' roles, and the terrain the MuJoCo world is built from.

Everything is read from the compiled spec (``compiler.compile_spec``), never from hand-written
tables: the map (``compiler.maps.GridMap``), the belief declaration's model
(``compiler.belief.BeliefModel``), the structured clauses (to name a broken assumption), and
the goals (the system's liveness clauses, any number, any names: :mod:`sim.goals`).

Vocabulary of the navigation spec (documented in ``specs/common/navigation.ltl``): the robot's
cell (an environment input set by the last navigation action), its cardinal heading (a variable
over ``north, east, south, west``), the navigation action (a system output: ``stop`` or a
direction, spelt ``north`` or ``go_north``), and the belief variable.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from compiler.belief import BeliefModel
from compiler.maps import CARDINAL, Cell, GridMap
from compiler.structured import StructuredSpec
from compiler.diagnostics import LocatedError
from sim.goals import Goal

#: Navigation actions by name -> the direction they move the robot (None: stop).  A spec may
#: name the moves ``north`` ... or ``go_north`` ...
NAV_ACTIONS = {"stop": None, **{d: d for d in CARDINAL}, **{f"go_{d}": d for d in CARDINAL}}


def _is_action_domain(names: set[str]) -> bool:
    return "stop" in names and len(names) == 5 and names <= set(NAV_ACTIONS) \
        and {NAV_ACTIONS[n] for n in names} == {None, *CARDINAL}


class MissionError(LocatedError):
    """The spec lacks what the simulator needs (docs/sim.md, "The simulator's contract with a
    spec"): located diagnostics, each naming the missing piece, shown with the line and a caret."""


def _locate(sources: dict[str, str], path: str, pattern: str | None) -> tuple[str, int, int]:
    """(path, line, column) of the first match of the regex ``pattern`` in the spec's sources
    (the main file first), else of its ``spec NAME`` line, else 1:1 of ``path``."""
    import re

    order = [path] + [p for p in sources if p != path]
    for pat in ([pattern] if pattern else []) + [r"^\s*spec\s+\w+"]:
        rx = re.compile(pat, re.M)
        for p in order:
            text = sources.get(p)
            m = rx.search(text) if text is not None else None
            if m:
                line = text.count("\n", 0, m.start()) + 1
                col = m.start() - (text.rfind("\n", 0, m.start()) + 1) + 1
                lead = len(m.group(0)) - len(m.group(0).lstrip())
                return p, line, col + lead
    return path, 1, 1


def _locate_cell(sources: dict[str, str], path: str, cell) -> tuple[str, int, int]:
    """(path, line, column) of ``cell``'s character (row, col) in the map's ``layout`` rows
    (in the file that holds the layout), else of the map block (see :func:`_locate`)."""
    import re

    order = [path] + [p for p in sources if p != path]
    for p in order:
        text = sources.get(p) or ""
        m = re.search(r"\blayout\s*=", text)
        if not m:
            continue
        rows = list(re.finditer(r'"([^"\n]*)"', text[m.end():]))
        if cell[0] < len(rows):
            start = m.end() + rows[cell[0]].start(1) + cell[1]
            line = text.count("\n", 0, start) + 1
            return p, line, start - (text.rfind("\n", 0, start) + 1) + 1
    return _locate(sources, path, r"^\s*map\s+\w+")


@dataclass(frozen=True)
class ObstacleBelief:
    """One hidden obstacle of a mission: its belief variable ``var``, the BeliefModel of its
    ``belief`` declaration (paper Sec. IV-E, built per obstacle by compiler/frontend/beliefs.py)
    and K of its assumption (c), ``yield_distance`` (``closest_within(var, K)``)."""

    var: str
    model: BeliefModel
    yield_distance: int = 3


@dataclass(frozen=True)
class Mission:
    """What the executor reads from a navigation spec.

    ``path``: the spec; ``structured``: its StructuredSpec; ``grid``: its map;
    ``belief``: the BeliefModel of its first belief declaration; ``belief_var``, ``robot_var``,
    ``heading_var``, ``action_var``: variable names; ``obstacles``: one :class:`ObstacleBelief`
    per ``belief`` declaration (the hidden obstacles), in declaration order, the first being
    ``belief_var``/``belief``; ``goals``: the spec's ``always
    eventually`` guarantees (:class:`sim.goals.Goal`, labelled by source text and line), in
    liveness order; ``sources``: the spec's source texts by displayed path."""

    path: str
    structured: StructuredSpec
    grid: GridMap
    belief: BeliefModel
    belief_var: str
    robot_var: str
    heading_var: str
    action_var: str
    goals: tuple[Goal, ...]
    sources: dict = field(default_factory=dict, compare=False, hash=False)
    #: the distance of assumption (c) (``closest_within(belief, K)`` in an assumption): how far
    #: the obstacle must get for the waiting robot (the obstacle policies' ``clearance``)
    yield_distance: int = 3
    obstacles: tuple = ()

    def __post_init__(self) -> None:
        if not self.obstacles:  # built by hand with one belief: that one obstacle
            object.__setattr__(self, "obstacles", (ObstacleBelief(self.belief_var, self.belief, self.yield_distance),))

    @property
    def obstacle_names(self) -> tuple[str, ...]:
        """The belief variables, one per obstacle, in declaration order."""
        return tuple(o.var for o in self.obstacles)

    @property
    def goal_labels(self) -> tuple[str, ...]:
        return tuple(g.label for g in self.goals)

    def terrain(self, goal_cells: tuple[Cell, ...] = ()):
        """The MuJoCo terrain of the mission's map (:func:`sim.terrain.terrain_from_grid`), with
        ``goal_cells`` (the cells the goals frame, :func:`sim.goals.goal_cells`) and the map's
        named cells."""
        from sim.terrain import terrain_from_grid

        return terrain_from_grid(self.grid, goals=tuple(goal_cells), names=dict(self.grid.names))

    def next_cell(self, cell: Cell, action: str) -> Cell:
        """succ_r (Sec. IV-C): the cell the navigation action ``action`` leads to."""
        direction = NAV_ACTIONS[action]
        if direction is None:
            return cell
        dr, dc = CARDINAL[direction]
        return (cell[0] + dr, cell[1] + dc)


CONTRACT = "docs/sim.md, 'The simulator's contract with a spec'"


def load_mission(path: str | Path) -> Mission:
    """Check the ``.ltl`` navigation spec at ``path`` against the simulator's contract and
    collect what the simulator needs: one map, at least one belief declaration (one per hidden
    obstacle, all naming the same robot cell variable), a system variable over the navigation actions, a variable over the four
    headings, and at least one ``always eventually`` guarantee (the goals).

    Raises :class:`compiler.diagnostics.SpecError` for errors in the spec and
    :class:`MissionError` (every missing piece at once, located) when it breaks the contract."""
    from compiler.api import compile_spec
    from compiler.diagnostics import Diagnostic
    from sim.goals import goals_of

    display = str(path)
    compiled = compile_spec(path, lower_now=False)
    structured = compiled.structured
    sources = dict(compiled.sources)
    problems: list[Diagnostic] = []

    def missing(pattern: str | None, message: str) -> None:
        where = _locate(sources, display, pattern)
        problems.append(Diagnostic(*where, f"{message} ({CONTRACT})"))

    grids = list(compiled.maps.values())
    if len(grids) != 1:
        missing(r"^\s*map\s+\w+" if grids else None,
                f"the simulator needs exactly one map (a 'map NAME {{ ... }}' block), the spec has {len(grids)}")
    else:  # the stair rules: what the action game can walk (sim.terrain.stair_problems)
        from sim.terrain import stair_problems

        for cell, message in stair_problems(grids[0]):
            problems.append(Diagnostic(*_locate_cell(sources, display, cell), f"{message} ({CONTRACT})"))
    robot_var = belief_var = model = None
    if not compiled.beliefs:
        missing(None, "the simulator needs at least one belief declaration ('belief NAME { robot: ... }', "
                      "one per hidden obstacle), the spec has none")
    else:
        robots = {name: emission.robot for name, (_, emission) in compiled.beliefs.items()}
        (belief_var, (model, emission)), *_ = compiled.beliefs.items()
        robot_var = emission.robot
        for name, robot in robots.items():
            if robot != robot_var:
                missing(rf"^\s*belief\s+{name}\b", f"belief {name!r} tracks the obstacle against {robot!r}, "
                        f"belief {belief_var!r} against {robot_var!r}: every belief needs the same robot cell variable")
    outputs = [v for v in structured.outputs if _is_action_domain(set(v.value_names.values()))]
    if len(outputs) != 1:
        missing(r"^\s*sys\s+\w+" if outputs else None,
                "the simulator needs one system variable over the navigation actions "
                f"{{stop, north, east, south, west}} (e.g. 'sys nav : {{stop, north, east, south, west}}'), "
                f"the spec has {len(outputs)}")
    headings = [v for v in structured.inputs + structured.outputs
                if set(v.value_names.values()) == set(CARDINAL)]
    if len(headings) != 1:
        missing(None, "the simulator needs one variable over the headings {north, east, south, west} "
                      f"(e.g. 'sys heading : Dir'), the spec has {len(headings)}")
    from gaitkeeper.resources import project_of

    goals = goals_of(structured, sources, project_of(path))
    if not goals:
        missing(None, "the simulator needs at least one goal, an 'always eventually' guarantee "
                      "(e.g. 'guarantee always eventually robot = home')")
    if problems:
        raise MissionError(problems, sources)
    obstacles = tuple(ObstacleBelief(name, m, _yield_distance(sources, name))
                      for name, (m, _) in compiled.beliefs.items())
    return Mission(path=display, structured=structured, grid=grids[0], belief=model,
                   belief_var=belief_var, robot_var=robot_var, heading_var=headings[0].name,
                   action_var=outputs[0].name, goals=goals, sources=sources,
                   yield_distance=obstacles[0].yield_distance, obstacles=obstacles)


def _yield_distance(sources: dict[str, str], belief_var: str, default: int = 3) -> int:
    """K of assumption (c), ``assume always eventually ... closest_within(<belief>, K)`` (the
    smallest K written in an assumption; ``default`` when the spec has none).  The assumption
    may also name the belief through a define over a belief argument (``define gets_away(B) =
    ... closest_within(B, K)`` and ``assume always eventually gets_away(<belief>)``,
    specs/common/two_obstacles.ltl): then K is the define's."""
    import re

    rx = re.compile(rf"^\s*assume\b.*closest_within\(\s*{re.escape(belief_var)}\s*,\s*(\d+)\s*\)", re.M)
    found = [int(m.group(1)) for text in sources.values() for m in rx.finditer(text)]
    defs = re.compile(r"^\s*define\s+(\w+)\s*\(\s*(\w+)\s*\)\s*=.*closest_within\(\s*(\w+)\s*,\s*(\d+)\s*\)", re.M)
    for text in sources.values():
        for m in defs.finditer(text):
            if m.group(2) != m.group(3):
                continue
            call = re.compile(rf"^\s*assume\b.*\b{m.group(1)}\(\s*{re.escape(belief_var)}\s*\)", re.M)
            if any(call.search(t) for t in sources.values()):
                found.append(int(m.group(4)))
    return min(found) if found else default
