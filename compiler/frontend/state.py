"""What the parts of the ``.ltl`` checker share, as three objects handed to each part explicitly.

- :class:`Reporter`: the diagnostics found so far and the file being read; every position a
  part reports is in that file. Loading, registration, evaluation and clause checking write
  to it; a part that reads another file (a constant, define or type declared in an import)
  sets ``path`` for the time it reads and restores it.
- :class:`Scope`: the spec's symbols: global names, variables in declaration order, maps,
  beliefs and the enumeration of each ``enum_type`` node. Filled by :mod:`.declarations`,
  :mod:`.mapblocks` and :mod:`.beliefs`; read by evaluation.
- :class:`EvalState`: the evaluator's bookkeeping across nested evaluations: where each
  variable is first used in the clause being checked (for the section rules), the define
  calls in progress (cycle detection), how deep inside defines evaluation is (for messages),
  and the memo of define calls (:class:`compiler.frontend.defines.CallMemo`).

Nothing else is shared: each part's function or class takes the objects it reads.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from compiler.diagnostics import Diagnostic
from compiler.frontend.common import MapInfo, Pos, Sym, line_col
from compiler.frontend.types import ERR, EnumType, VarInfo


@dataclass(eq=False)
class Reporter:
    """The diagnostics of one compilation; ``path`` is the file positions are given in."""

    path: str = ""
    diags: list[Diagnostic] = field(default_factory=list)

    def error(self, where, message: str):
        """Record ``message`` at ``where`` (a Pos, or a Lark token/tree of the file ``path``);
        returns ERR so that callers can ``return report.error(...)``."""
        if isinstance(where, tuple):
            path, line, col = where
        else:
            path, (line, col) = self.path, line_col(where)
        self.diags.append(Diagnostic(path, line, col, message))
        return ERR

    def pos(self, node) -> Pos:
        """The position of a Lark token or tree of the file ``path``."""
        line, col = line_col(node)
        return (self.path, line, col)


@dataclass(eq=False)
class Scope:
    """The symbols of one spec (and its imports).

    ``globals``: name -> Sym; ``variables``: every VarInfo in declaration order (beliefs last),
    which is also the order of expansion (:mod:`.expansion`); ``maps``: the map blocks that
    could be built; ``broken_maps``: a map could not be built (later name errors would only
    cascade); ``beliefs``: name -> (BeliefModel, BeliefEmission); ``enum_of_node``: id of an
    ``enum_type`` tree -> its EnumType; ``spec_name``: the ``spec NAME`` statement, if any."""

    globals: dict[str, Sym] = field(default_factory=dict)
    variables: list[VarInfo] = field(default_factory=list)
    maps: list[MapInfo] = field(default_factory=list)
    broken_maps: bool = False
    beliefs: dict[str, tuple] = field(default_factory=dict)
    enum_of_node: dict[int, EnumType] = field(default_factory=dict)
    spec_name: str | None = None


@dataclass(eq=False)
class EvalState:
    """The evaluator's bookkeeping (see the module docstring); ``memo`` is a CallMemo."""

    memo: Any
    uses: dict[str, Pos] = field(default_factory=dict)
    expanding: list[str] = field(default_factory=list)
    define_depth: int = 0
