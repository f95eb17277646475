"""Naming the spec clause an environment move breaks.

When the navigation automaton has no successor for the environment's move, the move violates
the environment's safety assumptions (the automaton covers every allowed move; the verifier of
``synthesis`` checks that).  :class:`AssumptionMonitor` finds which ``assume always``
clause it is, by evaluating the spec's structured ``[ENV_TRANS]`` clauses in the integer
semantics of ``compiler.structured.evaluate``, and reports the clause's source location.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping

from compiler.structured import Scope, StructuredSpec, evaluate, parse_formula


@dataclass(frozen=True)
class BrokenClause:
    """One violated clause: ``where`` is ``path:line:col`` of its source, ``text`` the clause."""

    where: str
    text: str

    def __str__(self) -> str:
        shown = self.text if len(self.text) <= 120 else self.text[:117] + "..."
        return f"{self.where}: {shown}"


class AssumptionMonitor:
    """Evaluates the ``[ENV_TRANS]`` clauses of ``spec`` on (current, next) raw values."""

    def __init__(self, spec: StructuredSpec, section: str = "ENV_TRANS"):
        self.scope = Scope(spec.inputs, spec.outputs)
        self.section = section
        self._clauses = list(spec.section(section))
        self._trees: list | None = None  # parsed on first use: most runs never need them

    def _parsed(self) -> list:
        if self._trees is None:
            self._trees = [parse_formula(c.text, self.scope, self.section) for c in self._clauses]
        return self._trees

    def broken(self, current: Mapping[str, int], nxt: Mapping[str, int]) -> list[BrokenClause]:
        """The clauses false on ``current`` (name -> raw value) and ``nxt`` (the next values)."""
        values = dict(current)
        values.update({f"{k}'": v for k, v in nxt.items()})
        out = []
        for clause, tree in zip(self._clauses, self._parsed()):
            if not evaluate(tree, values, self.scope):
                where = ":".join(map(str, clause.origin)) if clause.origin else "<generated>"
                out.append(BrokenClause(where, clause.text))
        return out
