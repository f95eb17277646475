"""Bounded quantifiers of ``.ltl`` (docs/language.md, *Quantifier domains*): ``forall`` and
``exists`` over regions, enum types, sets and ranges, with ``where`` filters.

:func:`bindings` yields the environments (name -> value) a quantifier ranges over,
:func:`domain` the values of one binder's domain, :func:`quantified` the expansion of a
quantified formula. Each evaluates sub-expressions with the ``evaluate(tree, env)`` it is given
and reports to the :class:`.state.Reporter` it is given; nothing else is read.
"""

from __future__ import annotations

from typing import Any, Callable

from lark import Token, Tree

from compiler.frontend import formula as fm
from compiler.frontend.state import Reporter
from compiler.frontend.types import BOOL, ERR, Const, IntType, SetVal

Evaluate = Callable[[Any, dict], Any]


def _mentions(tree, names: set) -> bool:
    """Does ``tree`` contain a NAME token among ``names``?"""
    if not names:
        return False
    stack = [tree]
    while stack:
        n = stack.pop()
        if isinstance(n, Token):
            if n.type == "NAME" and str(n) in names:
                return True
        elif isinstance(n, Tree):
            stack.extend(n.children)
    return False


def bindings(t, env, evaluate: Evaluate, report: Reporter, status: list | None = None):
    """Every environment extending ``env`` with one value per binder of quantifier ``t``,
    in order. Each binder's ``where`` filter is checked as soon as its name is bound, and a
    later binder's filter is tried early too, with the names not yet bound standing for
    "unknown" (ERR, which every operation propagates): when it is already false, as
    ``adjacent(c, n)`` in ``where adjacent(c, n) & ...`` with ``d`` unbound, the inner loops
    are skipped (a trial reports nothing: its diagnostics are dropped from ``report``).
    ``status[0]`` becomes True when a domain or filter has an error."""
    binders = [c for c in t.children if isinstance(c, Tree) and c.data == "binder"]
    bound = [str(b.children[0]) for b in binders]
    wheres = [(k, b.children[2].children[0]) for k, b in enumerate(binders) if len(b.children) > 2]
    # a domain that mentions none of the earlier binders is the same for every outer value
    fixed: dict[int, Any] = {}
    for i, b in enumerate(binders):
        if not _mentions(b.children[1], set(bound[:i])):
            fixed[i] = None

    def failed():
        if status is not None:
            status[0] = True

    def doomed(i, cur) -> bool:
        for k, where in wheres:
            if k <= i:
                continue
            trial = dict(cur)
            for j in range(i + 1, k + 1):
                trial[bound[j]] = ERR
            mark = len(report.diags)
            cond = evaluate(where, trial)
            del report.diags[mark:]          # a trial never reports anything
            if cond is fm.FALSE:
                return True
        return False

    def rec(i, cur):
        if i == len(binders):
            yield cur
            return
        name_tok, dom, *rest = binders[i].children
        if i in fixed:
            if fixed[i] is None:
                fixed[i] = domain(dom, cur, evaluate, report)
            values = fixed[i]
        else:
            values = domain(dom, cur, evaluate, report)
        if values is ERR:
            failed()
            return
        where = rest[0].children[0] if rest else None
        for v in values:
            nxt = dict(cur)
            nxt[str(name_tok)] = v
            if where is not None:
                cond = evaluate(where, nxt)
                if cond is ERR:
                    failed()
                    return
                if cond is not fm.TRUE and cond is not fm.FALSE:
                    report.error(report.pos(where), "the 'where' condition must be known at "
                                 "compile time (it may not use variables)")
                    failed()
                    return
                if cond is fm.FALSE:
                    continue
            if i + 1 < len(binders) and doomed(i, nxt):
                continue
            yield from rec(i + 1, nxt)

    yield from rec(0, env)


def domain(dom: Tree, env, evaluate: Evaluate, report: Reporter):
    """The values (Consts, or formulas for booleans) of a binder's domain tree ``dom``, or ERR."""
    if dom.data == "range_domain":
        lo, hi = (evaluate(c, env) for c in dom.children)
        if lo is ERR or hi is ERR:
            return ERR
        for v, c in ((lo, dom.children[0]), (hi, dom.children[1])):
            if not (isinstance(v, Const) and isinstance(v.type, IntType)):
                return report.error(report.pos(c), "range bounds must be integer constants")
        return [Const(IntType(i, i), i) for i in range(int(lo.value), int(hi.value) + 1)]
    value = evaluate(dom.children[0], env)
    if value is ERR:
        return ERR
    if not isinstance(value, SetVal):
        return report.error(report.pos(dom.children[0]), "a quantifier ranges over a region, an enum "
                            "type, a set {a, b} or a range lo..hi")
    elem = value.elem
    out = []
    for v in value.values:
        ty = IntType(v, v) if isinstance(elem, IntType) else elem
        out.append(fm.const(v) if elem is BOOL else Const(ty, v))
    return out


def quantified(t, env, evaluate: Evaluate, as_formula: Callable, report: Reporter, combine):
    """Expand bounded quantifier ``t``: its body once per binding (each value made a formula by
    ``as_formula(value, tree)``), joined by ``combine`` (conjunction for ``forall``,
    disjunction for ``exists``); ERR on any error."""
    body = t.children[-1]
    parts = []
    status = [False]
    for env2 in bindings(t, env, evaluate, report, status):
        v = as_formula(evaluate(body, env2), body)
        if v is ERR:
            return ERR
        parts.append(v)
    return ERR if status[0] else combine(parts)
