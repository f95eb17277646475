"""The built-in functions of ``.ltl`` over cells (docs/language.md, *Built-ins over cells*),
defined by :class:`compiler.maps.GridMap`: adjacent, distance, row, col, height, visible, the
region terms rows/cols/block/neighbours and the built-in regions cells/free/obstacles.

A built-in applied to constants folds; applied to variables it becomes an expansion over their
domains (:mod:`.expansion`). :class:`Builtins` reads the map symbols of a :class:`.state.Scope`,
reports to a :class:`.state.Reporter` and expands through an :class:`.expansion.Expander`;
:meth:`Builtins.call` returns the value of one call (a formula, a term, a set, or ERR).
"""

from __future__ import annotations

from fractions import Fraction
from typing import Callable

from lark import Tree

from compiler.frontend import formula as fm
from compiler.frontend.common import describe as _describe
from compiler.frontend.expansion import Expander
from compiler.frontend.mapblocks import builtin_region, the_map
from compiler.frontend.state import Reporter, Scope
from compiler.frontend.types import BOOL, ERR, CasesT, CellType, Const, IntType, OpaqueT, SetVal, Term, VarT

#: name -> how to call it (for messages)
BUILTINS = {
    "adjacent": "adjacent(a, b)", "distance": "distance(a, b)", "row": "row(a)", "col": "col(a)",
    "height": "height(a)", "visible": "visible(a, b) or visible(a, b, range)",
    "rows": "rows(first, last)", "cols": "cols(first, last)", "block": "block(corner, corner)",
    "cells": "cells(map)", "free": "free(map)", "obstacles": "obstacles(map)",
    "neighbours": "neighbours(cell)",
    "may_be_at": "may_be_at(belief, cell)", "may_reach": "may_reach(belief, cell)",
    "closest_within": "closest_within(belief, distance)", "seen": "seen(belief)",
}


_ARITY = {"adjacent": (2,), "distance": (2,), "row": (1,), "col": (1,), "height": (1,),
          "visible": (2, 3), "rows": (2,), "cols": (2,), "block": (2,), "cells": (1,),
          "free": (1,), "obstacles": (1,), "neighbours": (1,)}

#: built-ins computed directly when every argument is a constant cell of one map
_CONSTANT_FAST = {
    "adjacent": (2, lambda grid, a, b: grid.adjacent(a, b)),
    "distance": (2, lambda grid, a, b: grid.distance(a, b)),
    "row": (1, lambda grid, a: a[0]),
    "col": (1, lambda grid, a: a[1]),
}


class Builtins:
    """Evaluating calls of built-ins: ``scope`` (maps and their names), ``report``, ``expander``."""

    def __init__(self, scope: Scope, report: Reporter, expander: Expander) -> None:
        self.scope = scope
        self.report = report
        self.expander = expander

    def cell_arg(self, v, t, i):
        if isinstance(v, Term) and isinstance(v.type, CellType):
            return v
        return self.report.error(self.report.pos(t.children[i + 1]), f"expected a cell, found {_describe(v)}")

    def call(self, name: str, args: list, t):
        """The value of built-in ``name`` applied to evaluated ``args`` (call tree ``t``)."""
        if name in _CONSTANT_FAST and len(args) == _CONSTANT_FAST[name][0]:
            # the common case inside quantifiers: a relation between two constant cells
            a = args[0]
            if isinstance(a, Const) and isinstance(a.type, CellType) and all(
                    isinstance(b, Const) and b.type is a.type for b in args[1:]):
                value = _CONSTANT_FAST[name][1](a.type.grid.grid, *(b.value for b in args))
                return fm.const(value) if isinstance(value, bool) else Const(IntType(value, value), value)
        arity = _ARITY[name]
        if len(args) not in arity:
            return self.report.error(self.report.pos(t.children[0]), f"{BUILTINS[name]} takes "
                                     f"{' or '.join(map(str, arity))} argument(s), {len(args)} given")
        if name in ("cells", "free", "obstacles"):
            tok = t.children[1]
            sym = self.scope.globals.get(str(tok)) if isinstance(tok, Tree) and tok.data == "name" else None
            if sym is None or sym.kind != "map":
                return self.report.error(self.report.pos(tok), f"{name}() takes the name of a map")
            return builtin_region(name, sym.value) if sym.value.grid is not None else ERR
        if name in ("rows", "cols"):
            info = the_map(self.scope.maps, self.report, self.report.pos(t.children[0]))
            lo, hi = (self.const_of(a, t, i, IntType) for i, a in enumerate(args))
            if info is None or lo is ERR or hi is ERR:
                return ERR
            grid = info.grid
            cells = [c for c in grid.cells if lo <= (c[0] if name == "rows" else c[1]) <= hi]
            return SetVal(info.ctype, tuple(cells))
        if name == "neighbours":
            cell = self.const_of(args[0], t, 0, CellType)
            if cell is ERR:
                return ERR
            info = args[0].type.grid
            return SetVal(info.ctype, tuple(sorted(info.grid.neighbours(cell, free_only=True))))
        if name == "block":
            a, b = (self.const_of(x, t, i, CellType) for i, x in enumerate(args))
            if a is ERR or b is ERR:
                return ERR
            info = args[0].type.grid
            r0, r1 = sorted((a[0], b[0]))
            c0, c1 = sorted((a[1], b[1]))
            return SetVal(info.ctype, tuple(c for c in info.grid.cells if r0 <= c[0] <= r1 and c0 <= c[1] <= c1))
        cells = [self.cell_arg(a, t, i)
                 for i, a in enumerate(args[:2] if name in ("adjacent", "distance", "visible") else args[:1])]
        if ERR in cells:
            return ERR
        grids = {id(c.type.grid) for c in cells}
        if len(grids) > 1:
            return self.report.error(self.report.pos(t), f"{name}() of cells of different maps")
        info = cells[0].type.grid
        grid = info.grid
        if name == "adjacent":
            pair = self._relation_of_two_variables(cells, lambda a: grid.neighbours(a, free_only=False),
                                                   grid.adjacent, t)
            if pair is not None:
                return pair
            return self.lift(cells, lambda a, b: grid.adjacent(a, b), BOOL, t)
        if name == "distance":
            return self.lift(cells, lambda a, b: grid.distance(a, b), IntType(0, grid.rows + grid.cols), t)
        if name == "row":
            return self.lift(cells, lambda a: a[0], IntType(0, grid.rows - 1), t)
        if name == "col":
            return self.lift(cells, lambda a: a[1], IntType(0, grid.cols - 1), t)
        if name == "height":
            table = info.exact_heights
            if table is None:     # heights as exact decimals (0.1 + 0.2 = 0.3), once per map
                table = info.exact_heights = {c: Fraction(str(grid.height(c))) for c in grid.cells}
            hs = list(table.values()) + [Fraction(0)]
            return self.lift(cells, table.__getitem__, IntType(min(hs), max(hs)), t)
        if name == "visible":
            if len(args) == 3:
                rng = self.const_of(args[2], t, 2, IntType)
                if rng is ERR:
                    return ERR
            else:
                rng = info.visibility_range
                if rng is None:
                    return self.report.error(self.report.pos(t), "visible() needs a range: visible(a, b, range), "
                                             f"or set visibility_range in map '{info.name}'")
            memo: dict = {}

            def vis(a, b):
                key = (a, b)
                if key not in memo:
                    memo[key] = grid.visible(a, b, float(rng))
                return memo[key]

            reach = int(float(rng))

            def seen_from(a):      # only cells within the range's bounding box can be visible
                return [c for c in grid.cells if abs(c[0] - a[0]) <= reach and abs(c[1] - a[1]) <= reach
                        and vis(a, c)]

            pair = self._relation_of_two_variables(cells, seen_from, vis, t)
            if pair is not None:
                return pair
            return self.lift(cells, vis, BOOL, t)
        return self.report.error(self.report.pos(t), f"unknown built-in {name}")

    def _relation_of_two_variables(self, cells, related: Callable, test: Callable, t):
        """``R(x, y)`` for two different cell variables and a symmetric relation R given by
        ``related(a)`` (the cells b with R(a, b)) and ``test(a, b)``: per value of the first
        variable, the set of the second at once (so ``adjacent(robot, robot')`` over a 26 x 26
        grid costs 676 small sets, not 676 x 676 tests). None when the arguments are not two
        different variables."""
        if not (len(cells) == 2 and all(isinstance(c, VarT) for c in cells) and cells[0].key != cells[1].key):
            return None
        vars_ = self.expander.term_vars(*cells)
        return self.expander.enumerate(vars_, lambda vals: bool(test(vals[0], vals[1])), t,
                              last_set=lambda vals: set(related(vals[0])))

    def const_of(self, v, t, i, kind):
        if isinstance(v, Const) and isinstance(v.type, kind):
            return v.value
        what = "an integer" if kind is IntType else "a cell"
        return self.report.error(self.report.pos(t.children[i + 1]),
                                 f"expected {what} known at compile time, found {_describe(v)}")

    def lift(self, args: list, fn: Callable, result, t):
        """Apply compile-time function ``fn`` to terms: folded for constants, distributed over
        conditional terms, else an OpaqueT (a formula, enumerated, when ``result`` is BOOL)."""
        for i, a in enumerate(args):
            if isinstance(a, CasesT):
                branches = [(g, self.lift(args[:i] + [x] + args[i + 1:], fn, result, t)) for g, x in a.cases]
                if any(b is ERR for _, b in branches):
                    return ERR
                if result is BOOL:
                    return fm.disj(fm.conj((g, b)) for g, b in branches)
                return CasesT(result, tuple(branches))
        if all(isinstance(a, Const) for a in args):
            v = fn(*(a.value for a in args))
            if result is BOOL:
                return fm.const(bool(v))
            return Const(IntType(v, v), v)
        vars_ = self.expander.term_vars(*args)
        leaves = [self.expander.leaf(a, vars_) for a in args]
        opaque = OpaqueT(result, vars_, lambda *vals: fn(*(f(vals) for f in leaves)))
        if result is BOOL:
            return self.expander.enumerate(vars_, lambda vals: bool(opaque.fn(*vals)), t)
        return opaque

