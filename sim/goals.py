"""The goals of a navigation mission: the spec's own ``always eventually`` guarantees.

A spec's goals are its system liveness clauses (GR(1)'s ``always eventually`` guarantees; the
paper's Eq. (11) has two, GT1 and GT2), any number, with any names.  Each is known to the
simulator by its source text and location, e.g. ``GT1 (specs/common/navigation.ltl:145)`` or
``robot = store (patrol.ltl:40)``: that label keys the per-goal counts in the metrics, the
summary lines and campaign summaries (docs/sim.md, "The simulator's contract with a spec").

A goal is *visited* when it starts to hold: at the start of a run when it holds there, and at
every navigation step after which it holds but did not before (for a goal ``robot = c`` that is
an entry into the cell ``c``).  It is evaluated on the navigation automaton's states with the
structured spec's own semantics (``compiler.structured.evaluate``), so any formula the
language allows as a goal is counted correctly, not only ``robot = cell``.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from functools import cached_property

from compiler.structured import Clause, Scope, StructuredSpec, evaluate, parse_formula

_PREFIX = re.compile(r"^\s*(guarantee\s+)?(always\s+eventually\s+|\[\]\s*<>\s*)?")


@dataclass(frozen=True)
class Goal:
    """One system liveness clause: ``label`` (its source text and ``file:line``), ``clause``
    (the structured clause), ``origin`` (``(path, line, column)`` or None)."""

    label: str
    clause: Clause
    origin: tuple[str, int, int] | None


def source_text(origin, sources: dict[str, str]) -> str | None:
    """The goal's text as written: the source line at ``origin`` without ``guarantee always
    eventually`` and a trailing comment, or None when the source is not at hand."""
    if origin is None:
        return None
    path, line, _ = origin
    text = sources.get(path)
    if text is None:
        return None
    lines = text.splitlines()
    if not 1 <= line <= len(lines):
        return None
    shown = lines[line - 1].split("#", 1)[0]
    shown = _PREFIX.sub("", shown).strip()
    return " ".join(shown.split()) or None


def _shown(path: str, base) -> str:
    """``path`` relative to the folder ``base`` when inside it (labels do not depend on how
    the spec was named on the command line), else as given."""
    import os

    if base is None:
        return path
    try:
        rel = os.path.relpath(os.path.abspath(path), os.fspath(base))
    except ValueError:
        return path
    return path if rel.startswith("..") else rel


def goals_of(structured: StructuredSpec, sources: dict[str, str], base=None) -> tuple[Goal, ...]:
    """The goals of ``structured`` in liveness order, labelled by source text and line (the
    file shown relative to ``base``, the spec's project, when inside it).  Goals written once
    but expanded into several clauses (``forall ... : always eventually``) are told apart by
    their compiled text."""
    raw = []
    for clause in structured.sys_liveness:
        text = source_text(clause.origin, sources) or clause.text
        where = f"{_shown(clause.origin[0], base)}:{clause.origin[1]}" if clause.origin else "generated"
        raw.append((f"{text} ({where})", clause))
    counts: dict[str, int] = {}
    for label, _ in raw:
        counts[label] = counts.get(label, 0) + 1
    out = []
    for label, clause in raw:
        if counts[label] > 1:
            label = f"{label} [{clause.text}]"
        out.append(Goal(label, clause, clause.origin))
    return tuple(out)


class GoalMonitor:
    """Evaluates the goals of a spec on raw variable values (ints, as in the automaton)."""

    def __init__(self, structured: StructuredSpec, goals: tuple[Goal, ...]):
        self.goals = goals
        self.scope = Scope(structured.inputs, structured.outputs)

    @cached_property
    def _trees(self) -> list:
        return [parse_formula(g.clause.text, self.scope, "SYS_LIVENESS") for g in self.goals]

    def holding(self, current: dict[str, int], nxt: dict[str, int] | None = None) -> tuple[bool, ...]:
        """Which goals hold on the state ``current`` (``nxt``: the successor's values, for a
        goal that mentions primed variables; defaults to ``current``)."""
        values = dict(current)
        values.update({f"{k}'": v for k, v in (nxt or current).items()})
        return tuple(bool(evaluate(t, values, self.scope)) for t in self._trees)


def goal_cells(mission, automaton) -> dict[str, frozenset]:
    """Per goal label, the robot cells of the automaton's states in which the goal holds
    (what the figures frame as that goal); empty for a goal that does not mention the robot."""
    monitor = GoalMonitor(mission.structured, mission.goals)
    mentions = [re.search(rf"\b{re.escape(mission.robot_var)}\b", g.clause.text) is not None
                for g in mission.goals]
    cells: list[set] = [set() for _ in mission.goals]
    robot_var = next(v for v in automaton.variables if v.name == mission.robot_var)
    for state in range(len(automaton)):
        raw = {v.name: int(v.coerce(x)) for v, x in zip(automaton.variables, automaton.values[state])}
        # a cell variable's value is its position among the cells it ranges over: its name says which
        robot = mission.grid.lookup(robot_var.value_names[raw[mission.robot_var]])
        for i, h in enumerate(monitor.holding(raw)):
            if h and mentions[i]:
                cells[i].add(robot)
    return {g.label: frozenset(c) for g, c in zip(mission.goals, cells)}


def unreached_goals(mission, automaton) -> list[str]:
    """The labels of the goals that mention the robot but hold in no state of ``automaton``:
    no play of the strategy ever reaches them.  A winning strategy can do that only by forcing
    the environment to break its assumptions forever (the spec is not well-separated, paper
    Sec. IV-E; ``gaitkeeper synth`` warns, ``gaitkeeper explain`` shows the evidence)."""
    cells = goal_cells(mission, automaton)
    return [g.label for g in mission.goals
            if re.search(rf"\b{re.escape(mission.robot_var)}\b", g.clause.text) and not cells[g.label]]


def union_of(cells: dict) -> tuple:
    """Every cell of :func:`goal_cells`' answer, row-major (what the ambush obstacle must
    separate, and what the terrain marks as goals)."""
    return tuple(sorted({c for cs in cells.values() for c in cs}))


def all_goal_cells(mission, automaton) -> tuple:
    """Every cell in which one of the mission's goals holds, row-major."""
    return union_of(goal_cells(mission, automaton))
