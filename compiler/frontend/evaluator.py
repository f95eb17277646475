"""The compile-time interpreter of ``.ltl`` expressions (docs/language.md, *Formulas and terms*).

:class:`Evaluator` walks a parse tree in an environment of quantifier bindings (name -> value)
and returns its value: a formula (:mod:`.formula`), a term or set (:mod:`.types`), or ERR after
reporting. Constants fold, quantifiers (:mod:`.quantifiers`) and defines (:mod:`.defines`)
expand, built-ins (:mod:`.builtins`) and belief predicates (:mod:`.beliefs`) are applied, and
the values are combined by :class:`.terms.Terms`. What it reads and writes is given to it:
the :class:`.state.Scope` (symbols, read; lazily evaluated symbols are filled in), the
:class:`.state.Reporter` (errors) and the :class:`.state.EvalState` (first uses, defines in
progress, the call memo).
"""

from __future__ import annotations

from fractions import Fraction
from typing import Callable

from lark import Token, Tree

from compiler.frontend import formula as fm
from compiler.frontend.beliefs import BeliefRef, predicate
from compiler.frontend.builtins import BUILTINS, Builtins
from compiler.frontend.common import CELL_NAME as _CELL_NAME, Sym
from compiler.frontend.common import describe as _describe
from compiler.frontend.declarations import eval_type, suggest
from compiler.frontend.defines import call_define, lazy_value
from compiler.frontend.expansion import Expander
from compiler.frontend.mapblocks import builtin_region, region_value, the_map
from compiler.frontend.quantifiers import quantified
from compiler.frontend.state import EvalState, Reporter, Scope
from compiler.frontend.terms import Terms
from compiler.frontend.types import (
    BOOL, ERR, AmbiguousEnum, Const, EnumType, IntType, SetVal, VarT, same_family,
)

_BELIEF_PREDICATES = ("may_be_at", "may_reach", "closest_within", "seen")


class Evaluator:
    """Evaluating expression trees of one spec.

    ``scope``: the symbols; ``report``: errors (and the file being read); ``state``: uses,
    defines in progress, call memo; ``expander``, ``builtins``, ``terms``: the parts it
    delegates to (all sharing the same ``scope``/``report``)."""

    def __init__(self, scope: Scope, report: Reporter, state: EvalState) -> None:
        self.scope = scope
        self.report = report
        self.state = state
        self.expander = Expander(scope.variables, report)
        self.builtins = Builtins(scope, report, self.expander)
        self.terms = Terms(report, self.expander)
        self._handlers: dict[str, Callable | None] = {}

    def ev(self, t, env: dict):
        """The value of expression tree ``t``: a formula Node, a Term, a SetVal, or ERR."""
        if isinstance(t, Token):
            return self.ev_name(t, env)
        handler = self._handlers.get(t.data)
        if handler is None:
            handler = self._handlers[t.data] = getattr(self, "ev_" + t.data, None)
        if handler is None:
            return self.report.error(self.report.pos(t), f"unexpected '{t.data}' in an expression")
        return handler(t, env)

    def ev_int(self, t, env):
        return Const(IntType(int(t.children[0]), int(t.children[0])), int(t.children[0]), literal=self.report.pos(t))

    def ev_decimal(self, t, env):
        v = Fraction(str(t.children[0]))
        return Const(IntType(v, v), v, literal=self.report.pos(t))

    def ev_true(self, t, env):
        return fm.TRUE

    def ev_false(self, t, env):
        return fm.FALSE

    def ev_name(self, t, env):
        tok = t.children[0] if isinstance(t, Tree) else t
        name = str(tok)
        if name in env:
            value = env[name]
            if isinstance(value, BeliefRef):
                return self.report.error(self.report.pos(tok), f"'{name}' is a belief ('{value.name}'): use may_be_at({name}, c), "
                                         f"may_reach({name}, c), closest_within({name}, d) or seen({name})")
            return value
        sym = self.scope.globals.get(name)
        if sym is None:
            m = _CELL_NAME.match(name)
            if m is not None:
                cell = (int(m.group(1)), int(m.group(2)))
                owners = [mi for mi in self.scope.maps if mi.grid is not None and mi.grid.in_bounds(cell)]
                if len(owners) == 1:
                    return Const(owners[0].ctype, cell, literal=self.report.pos(tok))
                if len(owners) > 1:
                    return self.report.error(self.report.pos(tok), f"cell '{name}' exists in several maps")
                if self.scope.maps:
                    sizes = ", ".join(f"{mi.name} is {mi.grid.rows} x {mi.grid.cols}" for mi in self.scope.maps if mi.grid)
                    return self.report.error(self.report.pos(tok), f"cell '{name}' is outside the map ({sizes})")
            if name in ("cells", "free", "obstacles"):
                info = the_map(self.scope.maps, self.report, self.report.pos(tok))
                return builtin_region(name, info) if info else ERR
            if name in BUILTINS:
                return self.report.error(self.report.pos(tok), f"built-in '{name}' needs arguments: {BUILTINS[name]}")
            return self.report.error(self.report.pos(tok), f"unknown name '{name}'" + self.suggest(name, None, env))
        kind = sym.kind
        if kind == "var":
            info = sym.value
            if info is None or info is ERR:
                return ERR
            self.state.uses.setdefault(name, self.report.pos(tok))
            if info.type is BOOL:
                return fm.boolvar(name)
            return VarT(info)
        if kind == "const":
            return self.lazy(sym, "constant")
        if kind == "define":
            if sym.params:
                return self.report.error(self.report.pos(tok), f"'{name}' needs {len(sym.params)} argument(s): "
                                         f"{name}({', '.join(sym.params)})")
            return self.lazy(sym, "define")
        if kind == "enumval":
            cands = sym.value
            if len(cands) == 1:
                return Const(cands[0][0], cands[0][1], literal=self.report.pos(tok))
            return Const(AmbiguousEnum(name, cands), None, literal=self.report.pos(tok))
        if kind == "cell":
            return Const(sym.value.type, sym.value.value, literal=self.report.pos(tok))
        if kind == "region":
            value = region_value(sym, self.report, self.ev) if sym.state != "done" else sym.value
            return value
        if kind == "type":
            ty = eval_type(sym.node, self.scope, self.report, self.ev) if sym.state != "done" else sym.value
            if isinstance(ty, EnumType):
                return SetVal(ty, tuple(range(len(ty.values))))
            if isinstance(ty, IntType):
                return SetVal(IntType(ty.lo, ty.hi), tuple(range(int(ty.lo), int(ty.hi) + 1)))
            return self.report.error(self.report.pos(tok), f"type '{name}' cannot be used as a value here")
        if kind == "map":
            return self.report.error(self.report.pos(tok), f"'{name}' is a map, not a value")
        if kind == "belief":
            return self.report.error(self.report.pos(tok), f"'{name}' is a belief: use may_be_at({name}, c), "
                                     f"may_reach({name}, c), closest_within({name}, d) or seen({name})")
        return self.report.error(self.report.pos(tok), f"'{name}' cannot be used here")

    def suggest(self, name: str, kinds, env=None) -> str:
        """A "did you mean" hint among the globals of ``kinds`` and the names of ``env``."""
        return suggest(name, self.scope.globals, kinds, env)

    def lazy(self, sym: Sym, what: str):
        """The value of a constant or parameterless define, evaluated once (:mod:`.defines`)."""
        return lazy_value(sym, what, self.ev, self.report, self.state)

    def _in_define(self) -> str:
        return ("; a define holds a formula without temporal operators: put them in the clause "
                "that uses it") if self.state.define_depth else ""

    def ev_always(self, t, env):
        return self.report.error(self.report.pos(t), "'always' may only begin a clause (GR(1) clauses are "
                                 "'initially F', 'always F' and 'always eventually F')" + self._in_define())

    def ev_eventually(self, t, env):
        return self.report.error(self.report.pos(t), "'eventually' is only allowed as 'always eventually' at the "
                                 "beginning of a clause (GR(1))" + self._in_define())

    def ev_initially(self, t, env):
        return self.report.error(self.report.pos(t), "'initially' may only begin a clause" + self._in_define())

    def ev_until(self, t, env):
        return self.report.error(self.report.pos(t), "'until' is not GR(1); express the obligation with an "
                                 "auxiliary system variable and 'always eventually'")

    def ev_forall(self, t, env):
        return quantified(t, env, self.ev, self.terms.as_formula, self.report, fm.conj)

    def ev_exists(self, t, env):
        return quantified(t, env, self.ev, self.terms.as_formula, self.report, fm.disj)

    def _binary_formula(self, t, env, build, short=None):
        """Evaluate both operands and combine them; when the left operand is the compile-time
        constant ``short`` the right one cannot matter and is skipped (this is what makes
        ``forall c in free, n in free: adjacent(c, n) & ...`` cheap)."""
        a = self.terms.as_formula(self.ev(t.children[0], env), t.children[0])
        if a is ERR:
            return ERR
        if a is short:
            return build(a, fm.TRUE)
        b = self.terms.as_formula(self.ev(t.children[-1], env), t.children[-1])
        if b is ERR:
            return ERR
        return build(a, b)

    def _chain(self, t, env, kind: str, short, build):
        """A left-nested chain ``a & b & c ...`` evaluated without recursion (long chains are
        common in generated specs); stops at the first constant ``short`` operand."""
        operands = []
        node = t
        while isinstance(node, Tree) and node.data == kind:
            operands.append(node.children[1])
            node = node.children[0]
        operands.append(node)
        parts = []
        for sub in reversed(operands):
            v = self.terms.as_formula(self.ev(sub, env), sub)
            if v is ERR:
                return ERR
            if v is short:
                return short
            parts.append(v)
        return build(parts)

    def ev_conj(self, t, env):
        return self._chain(t, env, "conj", fm.FALSE, fm.conj)

    def ev_disj(self, t, env):
        return self._chain(t, env, "disj", fm.TRUE, fm.disj)

    def ev_xor(self, t, env):
        return self._binary_formula(t, env, fm.xor)

    def ev_implies(self, t, env):
        return self._binary_formula(t, env, fm.implies, fm.FALSE)

    def ev_iff(self, t, env):
        return self._binary_formula(t, env, fm.iff)

    def ev_neg(self, t, env):
        a = self.terms.as_formula(self.ev(t.children[0], env), t.children[0])
        return ERR if a is ERR else fm.neg(a)

    def ev_ite(self, t, env):
        ch = t.children
        conds = [(ch[0], ch[1])]
        for e in ch[2:-1]:
            conds.append((e.children[0], e.children[1]))
        result = self.ev(ch[-1], env)
        for cnode, vnode in reversed(conds):
            c = self.terms.as_formula(self.ev(cnode, env), cnode)
            v = self.ev(vnode, env)
            if ERR in (c, v, result):
                return ERR
            result = self.terms.ite(c, v, result, t)
        return result

    def ev_next(self, t, env):
        return self.terms.prime(self.ev(t.children[0], env), t)

    def ev_prime(self, t, env):
        return self.terms.prime(self.ev(t.children[0], env), t)

    def ev_set(self, t, env):
        values = []
        for c in t.children:
            v = self.ev(c, env)
            if v is ERR:
                return ERR
            if v is fm.TRUE or v is fm.FALSE:
                values.append(Const(BOOL, v is fm.TRUE))
                continue
            if not isinstance(v, Const):
                return self.report.error(self.report.pos(c), "the elements of a set {...} must be known at compile time")
            values.append(v)
        typed = [v.type for v in values if not isinstance(v.type, AmbiguousEnum)]
        elem = typed[0] if typed else None
        out = []
        for v, c in zip(values, t.children):
            if isinstance(v.type, AmbiguousEnum):
                if not isinstance(elem, EnumType):
                    # stays ambiguous: resolved when compared with a variable
                    out.append(v)
                    continue
                idx = v.type.resolve(elem)
                if idx is None:
                    return self.report.error(self.report.pos(c), f"'{v.type.name}' is not a value of {elem.describe()}")
                out.append(Const(elem, idx))
            elif not (v.type is BOOL and elem is BOOL) and not same_family(v.type, elem):
                return self.report.error(self.report.pos(c), f"a set mixes {elem.describe()} and {v.type.describe()}")
            else:
                out.append(v)
        if elem is None:
            return SetVal(values[0].type, tuple(v for v in out))
        if isinstance(elem, IntType):
            vals = [v.value for v in out]
            elem = IntType(min(vals), max(vals))
        return SetVal(elem, tuple(dict.fromkeys(v.value for v in out)), literal=self.report.pos(t))

    def ev_member(self, t, env):
        a = self.ev(t.children[0], env)
        s = self.ev(t.children[1], env)
        if a is ERR or s is ERR:
            return ERR
        if not isinstance(s, SetVal):
            return self.report.error(self.report.pos(t.children[1]), f"'in' needs a region or a set on its right, found {_describe(s)}")
        return self.terms.member(a, s, t)

    def ev_cmp(self, t, env):
        a = self.ev(t.children[0], env)
        op = str(t.children[1].children[0])
        b = self.ev(t.children[2], env)
        if a is ERR or b is ERR:
            return ERR
        return self.terms.compare(op, a, b, t)

    def arith(self, t, env, sign: int):
        return self.terms.arith(self.ev(t.children[0], env), self.ev(t.children[1], env), t, sign)

    def product(self, t, env, op: str):
        """``*``, ``/`` and ``mod`` of two integer operands (:meth:`.terms.Terms.product`)."""
        a = self.terms.int_term(self.ev(t.children[0], env), t.children[0])
        b = self.terms.int_term(self.ev(t.children[1], env), t.children[1])
        return self.terms.product(a, b, t, op)

    def ev_mul(self, t, env):
        return self.product(t, env, "*")

    def ev_div(self, t, env):
        return self.product(t, env, "/")

    def ev_mod(self, t, env):
        return self.product(t, env, "mod")

    def ev_add(self, t, env):
        return self.arith(t, env, 1)

    def ev_sub(self, t, env):
        return self.arith(t, env, -1)

    def ev_minus(self, t, env):
        a = self.terms.int_term(self.ev(t.children[0], env), t.children[0])
        if a is ERR:
            return ERR
        value = self.terms.combine(Const(IntType(0, 0), 0), a, -1)
        if isinstance(a, Const) and a.literal is not None:
            value.literal = self.report.pos(t)
        return value

    def define_argument(self, a, env):
        """The value of call argument ``a``; a bare belief name becomes a :class:`BeliefRef`, so a
        define can state a rule once and be applied to each obstacle (``clear_of(obstacle)``):
        inside the body the parameter is usable only as the first argument of a belief predicate."""
        if isinstance(a, Tree) and a.data == "name":
            name = str(a.children[0])
            sym = self.scope.globals.get(name)
            if name not in env and sym is not None and sym.kind == "belief":
                return BeliefRef(name)
        return self.ev(a, env)

    def ev_call(self, t, env):
        name_tok = t.children[0]
        name = str(name_tok)
        if name in _BELIEF_PREDICATES and name not in env and name not in self.scope.globals:
            return predicate(name, list(t.children[1:]), t, env, self.scope.globals, self.report,
                             self.state, self.expander, self.ev)
        args = [self.define_argument(a, env) for a in t.children[1:]]
        if name in env:
            return self.report.error(self.report.pos(name_tok), f"'{name}' is not a function")
        sym = self.scope.globals.get(name)
        if sym is None:
            if name in BUILTINS:
                if ERR in args:
                    return ERR
                return self.builtins.call(name, args, t)
            return self.report.error(self.report.pos(name_tok), f"unknown function '{name}'" +
                                     self.suggest(name, ("define",)))
        if sym.kind != "define" or sym.params is None:
            return self.report.error(self.report.pos(name_tok), f"'{name}' is not a parameterised define")
        if len(args) != len(sym.params):
            return self.report.error(self.report.pos(name_tok), f"'{name}' takes {len(sym.params)} argument(s), "
                                     f"{len(args)} given")
        return call_define(sym, args, self.ev, self.report, self.state)

