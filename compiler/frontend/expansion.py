"""Finite-domain expansion: a predicate over a few variables written as a compact formula.

:meth:`Expansion.enumerate` builds a decision tree over the variables (in the order given:
unprimed first, then declaration order), merging equal sub-trees (formulas are hash-consed,
so equality is identity) and writing each set of values as the shortest of: a list of
equalities, the negated list of the other values, or interval bounds over the encoding
(:meth:`Expansion.var_in`). This is how built-ins over variables, comparisons of differently
encoded cells and non-linear arithmetic become structuredslugs formulas.

An :class:`Expander` reads the spec's variables (their declaration order is the expansion
order) and reports an expansion that would be too large to a :class:`.state.Reporter`; it
returns formulas (:mod:`.formula`) and never changes either.
"""

from __future__ import annotations

from typing import Callable

from compiler.frontend import formula as fm
from compiler.frontend.state import Reporter
from compiler.frontend.types import BOOL, Const, LinT, OpaqueT, VarInfo, VarT

#: Largest number of variable-value combinations one expression may be expanded over
#: (scaled by the last variable's domain when its values come as sets, ``last_set``).
MAX_EXPANSION = 1_000_000


class Expander:
    """Expanding terms over the domains of their variables.

    ``variables``: the spec's variables (read at each call: beliefs are appended after the
    first expansions); ``report``: where a too-large expansion is reported."""

    def __init__(self, variables: list[VarInfo], report: Reporter) -> None:
        self.variables = variables
        self.report = report

    def term_vars(self, *terms) -> tuple[VarT, ...]:
        """The variables of ``terms``, each once: unprimed first, then in declaration order."""
        seen: dict = {}
        for a in terms:
            if isinstance(a, VarT):
                seen.setdefault(a.key, a)
            elif isinstance(a, LinT):
                for k, (info, _) in a.terms.items():
                    seen.setdefault(k, VarT(info, k[1]))
            elif isinstance(a, OpaqueT):
                for v in a.vars:
                    seen.setdefault(v.key, v)
        order = {info.name: i for i, info in enumerate(self.variables)}
        return tuple(sorted(seen.values(), key=lambda v: (v.primed, order.get(v.var.name, 0))))

    def leaf(self, a, vars_: tuple[VarT, ...]) -> Callable:
        """A function from the source values of ``vars_`` (a tuple) to the value of term ``a``."""
        index = {v.key: i for i, v in enumerate(vars_)}
        if isinstance(a, Const):
            value = a.value
            return lambda vals: value
        if isinstance(a, VarT):
            i = index[a.key]
            return lambda vals: vals[i]
        if isinstance(a, LinT):
            parts = [(index[k], coef) for k, (_, coef) in a.terms.items()]
            c = a.const
            return lambda vals: c + sum(coef * vals[i] for i, coef in parts)
        if isinstance(a, OpaqueT):
            idx = [index[v.key] for v in a.vars]
            fn = a.fn
            return lambda vals: fn(*(vals[i] for i in idx))
        raise TypeError(a)

    def enumerate(self, vars_: tuple[VarT, ...], pred: Callable, t,
                  prune: Callable[[int, list], bool] | None = None,
                  last_set: Callable[[list], set] | None = None) -> fm.Node:
        """The formula over ``vars_`` that holds exactly where ``pred(values)`` does: a decision
        tree over the variables in order, each level grouping the values whose sub-trees are
        equal (hash-consed) into one compact membership test (:meth:`var_in`).
        ``prune(i, values)``, when given, may declare that every completion of the first ``i``
        values is false, which skips that sub-tree; ``last_set(values)``, when given, returns
        at once the set of values of the last variable for which ``pred`` holds after the
        other values (a shortcut that must agree with ``pred``)."""
        total = 1
        for v in vars_:
            total *= len(v.var.values)
        limit = MAX_EXPANSION * (len(vars_[-1].var.values) if last_set is not None and vars_ else 1)
        if total > limit and prune is None:
            return self.report.error(self.report.pos(t), f"expanding this expression needs {total} "
                                     f"combinations of variable values (limit {limit}); simplify it")
        n = len(vars_)
        vals: list = [None] * n

        def build(i: int) -> fm.Node:
            if prune is not None and 0 < i < n and prune(i, vals):
                return fm.FALSE
            if i == n:
                return fm.const(bool(pred(tuple(vals))))
            if i == n - 1:
                # the last variable: collect its values where pred holds, in one tight loop
                if last_set is not None:
                    return self.var_in(vars_[i], last_set(vals))
                hits = set()
                for value in vars_[i].var.values:
                    vals[i] = value
                    if pred(tuple(vals)):
                        hits.add(value)
                return self.var_in(vars_[i], hits)
            groups: dict[fm.Node, list] = {}
            for value in vars_[i].var.values:
                vals[i] = value
                groups.setdefault(build(i + 1), []).append(value)
            if len(groups) == 1:
                return next(iter(groups))
            parts = []
            for sub, values in groups.items():
                if sub is fm.FALSE:
                    continue
                parts.append(fm.conj((self.var_in(vars_[i], set(values)), sub)))
            return fm.disj(parts)

        return build(0)

    def var_in(self, v: VarT, values: set) -> fm.Node:
        """``v`` takes one of the source ``values``: the shortest of a list of equalities, the
        negated list of the other values, or interval bounds over the encoding."""
        info = v.var
        if info.type is BOOL:
            atom = fm.boolvar(info.name, v.primed)
            if True in values and False in values:
                return fm.TRUE
            return atom if True in values else (fm.neg(atom) if False in values else fm.FALSE)
        key = v.key
        encs = sorted(e for e in (info.encode(x) for x in values) if e is not None)
        if not encs:
            return fm.FALSE
        lo, hi = info.lo, info.hi
        if len(encs) == hi - lo + 1:
            return fm.TRUE
        bounds = {key: (lo, hi)}

        def runs(seq):
            out = []
            for e in seq:
                if out and out[-1][1] == e - 1:
                    out[-1][1] = e
                else:
                    out.append([e, e])
            return out

        def run_formula(a, b):
            if a == b:
                return fm.compare("=", {key: 1}, -a, bounds)
            return fm.conj((fm.compare(">=", {key: 1}, -a, bounds), fm.compare("<=", {key: 1}, -b, bounds)))

        def cost(rs):
            return sum(1 if a == b else (a != lo) + (b != hi) for a, b in rs)

        def gaps(rs):          # the runs of the other values of lo..hi (encodings are contiguous)
            out, nxt = [], lo
            for a, b in rs:
                if a > nxt:
                    out.append([nxt, a - 1])
                nxt = b + 1
            if nxt <= hi:
                out.append([nxt, hi])
            return out

        rin = runs(encs)
        rout = gaps(rin)
        if cost(rin) <= cost(rout):
            return fm.disj(run_formula(a, b) for a, b in rin)
        return fm.neg(fm.disj(run_formula(a, b) for a, b in rout))
