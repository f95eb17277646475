"""The algebra of evaluated ``.ltl`` values (docs/language.md, *Formulas and terms*).

:class:`Terms` combines values the evaluator (:mod:`.evaluator`) has already computed: formulas
(:mod:`.formula`), terms and sets (:mod:`.types`). It builds conditionals, next values,
membership, comparisons and integer arithmetic, keeping linear integer terms symbolic (what
structuredslugs arithmetic expresses) and expanding everything else over the variables' domains
through an :class:`.expansion.Expander`. It reads nothing but its arguments; type errors go to
the :class:`.state.Reporter` at the position of the tree ``t`` they came from, and return ERR.
"""

from __future__ import annotations

from fractions import Fraction

from compiler.frontend import formula as fm
from compiler.frontend.common import describe as _describe
from compiler.frontend.expansion import Expander
from compiler.frontend.state import Reporter
from compiler.frontend.types import (
    BOOL, ERR, _Err, AmbiguousEnum, CasesT, CellType, Const, EnumType, IntType, LinT, OpaqueT,
    SetVal, Term, VarInfo, VarT, same_family,
)


class Terms:
    """Operations on evaluated values; ``report`` takes type errors, ``expander`` expands."""

    def __init__(self, report: Reporter, expander: Expander) -> None:
        self.report = report
        self.expander = expander

    def as_formula(self, v, t):
        if v is ERR or isinstance(v, fm.Node):
            return v
        return self.report.error(self.report.pos(t), f"expected a formula, found {_describe(v)}")

    def ite(self, c, a, b, t):
        """``if c then a else b``: a formula for formula branches, else a CasesT term."""
        if c is fm.TRUE:
            return a
        if c is fm.FALSE:
            return b
        if isinstance(a, fm.Node) and isinstance(b, fm.Node):
            return fm.conj((fm.implies(c, a), fm.implies(fm.neg(c), b)))
        if isinstance(a, fm.Node) or isinstance(b, fm.Node) or isinstance(a, SetVal) or isinstance(b, SetVal):
            return self.report.error(self.report.pos(t), "both branches of 'if' must be formulas, or both terms")
        ty = a.type if not isinstance(a.type, AmbiguousEnum) else b.type
        if not isinstance(a.type, AmbiguousEnum) and not isinstance(b.type, AmbiguousEnum) \
                and not same_family(a.type, b.type):
            return self.report.error(self.report.pos(t), f"the branches of 'if' have different types "
                                     f"({a.type.describe()} and {b.type.describe()})")
        if isinstance(a.type, IntType) and isinstance(b.type, IntType):
            ty = IntType(min(a.type.lo, b.type.lo), max(a.type.hi, b.type.hi))
        cases = []
        for guard, term in ((c, a), (fm.neg(c), b)):
            if isinstance(term, CasesT):
                cases.extend((fm.conj((guard, g)), x) for g, x in term.cases)
            else:
                cases.append((guard, term))
        return CasesT(ty, tuple(cases))

    def prime(self, v, t):
        """``next(v)``: every variable of value ``v`` replaced by its next value; a variable that
        is already primed is the nested-next error (outside GR(1))."""
        if v is ERR or isinstance(v, SetVal):
            return v
        nested = lambda: self.report.error(self.report.pos(t), "nested next: a GR(1) formula may look at most one "
                                           "step ahead")
        if isinstance(v, fm.Node):
            p = fm.prime(v)
            return nested() if p is None else p
        if isinstance(v, Const):
            return v
        if isinstance(v, VarT):
            return nested() if v.primed else VarT(v.var, True)
        if isinstance(v, LinT):
            if any(k[1] for k in v.terms):
                return nested()
            return LinT({(k[0], True): x for k, x in v.terms.items()}, v.const, v.type)
        if isinstance(v, OpaqueT):
            if any(x.primed for x in v.vars):
                return nested()
            return OpaqueT(v.type, tuple(VarT(x.var, True) for x in v.vars), v.fn)
        if isinstance(v, CasesT):
            cases = []
            for g, x in v.cases:
                pg, px = self.prime(g, t), self.prime(x, t)
                if pg is ERR or px is ERR:
                    return ERR
                cases.append((pg, px))
            return CasesT(v.type, tuple(cases))
        return v

    def member(self, a, s: SetVal, t):
        """``a in s`` as a formula (``s`` a compile-time set, ambiguous enum names resolved by ``a``)."""
        if isinstance(s.elem, AmbiguousEnum):     # {left, right} with nothing to resolve it yet
            target = a.type if isinstance(a, Term) else None
            if not isinstance(target, EnumType):
                return self.report.error(self.report.pos(t), f"cannot tell which enumeration '{s.elem.name}' belongs to")
            vals = []
            for c in s.values:
                idx = c.type.resolve(target)
                if idx is None:
                    return self.report.error(self.report.pos(t), f"'{c.type.name}' is not a value of {target.describe()}")
                vals.append(idx)
            s = SetVal(target, tuple(vals))
        if isinstance(a, fm.Node):
            if s.elem is not BOOL:
                return self.report.error(self.report.pos(t), "a formula can only be a member of a set of booleans")
            return fm.disj(fm.iff(a, fm.const(v)) for v in s.values)
        if isinstance(a, SetVal):
            return self.report.error(self.report.pos(t), "'in' needs a value on its left, found a set")
        if isinstance(a, CasesT):
            return _guarded((g, self.member(x, s, t)) for g, x in a.cases)
        if not self.compatible(a.type, s.elem):
            return self.report.error(self.report.pos(t), f"cannot test whether {a.type.describe()} is in a set of "
                                     f"{s.elem.describe()}")
        if isinstance(a, Const):
            return fm.const(a.value in s.values)
        if isinstance(a, VarT):
            return self.expander.var_in(a, set(s.values))
        members = set(s.values)
        return self.expander.enumerate(self.expander.term_vars(a), lambda vals, f=self.expander.leaf(a, self.expander.term_vars(a)): f(vals) in members, t)

    def compatible(self, a, b) -> bool:
        if isinstance(a, IntType) and isinstance(b, IntType):
            return True
        return same_family(a, b)

    def compare(self, op: str, a, b, t):
        """``a op b`` as a formula: booleans as <->/^, conditional terms distributed, constants
        folded, linear integer terms kept symbolic (structuredslugs arithmetic), variables of one
        encoding compared directly, anything else expanded over the variables' domains."""
        if isinstance(a, SetVal) or isinstance(b, SetVal):
            return self.report.error(self.report.pos(t), f"cannot compare sets with '{op}' (use 'in' for membership)")
        if isinstance(a, fm.Node) or isinstance(b, fm.Node):
            if not (isinstance(a, fm.Node) and isinstance(b, fm.Node)):
                other = b if isinstance(a, fm.Node) else a
                return self.report.error(self.report.pos(t), f"cannot compare a formula with {_describe(other)}")
            if op == "=":
                return fm.iff(a, b)
            if op == "!=":
                return fm.xor(a, b)
            return self.report.error(self.report.pos(t), f"'{op}' needs integers; booleans only have = and !=")
        if isinstance(a, CasesT):
            return _guarded((g, self.compare(op, x, b, t)) for g, x in a.cases)
        if isinstance(b, CasesT):
            return _guarded((g, self.compare(op, a, x, t)) for g, x in b.cases)
        a, b = self.resolve_enums(a, b, t)
        if a is ERR or b is ERR:
            return ERR
        ta, tb = a.type, b.type
        if isinstance(ta, EnumType) and isinstance(tb, EnumType) and ta is not tb:
            return self.compare_enums(op, a, b, t)
        if not self.compatible(ta, tb):
            return self.report.error(self.report.pos(t), f"cannot compare {ta.describe()} with {tb.describe()}")
        if op not in ("=", "!=") and not isinstance(ta, IntType):
            return self.report.error(self.report.pos(t), f"'{op}' needs integers; {ta.describe()} values only have = and !=")
        if isinstance(a, Const) and isinstance(b, Const):
            return fm.const(_cmp_values(op, a.value, b.value))
        if op in ("=", "!="):
            for x, y in ((a, b), (b, a)):
                if isinstance(x, VarT) and isinstance(y, Const) and y.literal is not None \
                        and x.var.encode(y.value) is None:
                    return self.report.error(y.literal, f"{_value_text(y)} is not a value of '{x.var.name}' "
                                             f"({_domain_text(x.var)})")
        if isinstance(ta, IntType):
            la, lb = self.linear(a), self.linear(b)
            if la is not None and lb is not None:
                terms: dict = {}
                bounds = {}
                for lin, sign in ((la, 1), (lb, -1)):
                    for k, (info, coef) in lin.terms.items():
                        terms[k] = terms.get(k, 0) + sign * coef
                        bounds[k] = (info.lo, info.hi)
                c = la.const - lb.const
                if isinstance(c, int) or Fraction(c).denominator == 1:
                    return fm.compare(op, terms, int(c), bounds)
        else:
            if isinstance(a, Const):
                a, b = b, a
            if isinstance(a, VarT) and isinstance(b, Const):
                enc = a.var.encode(b.value)
                if enc is None:
                    return fm.const(op == "!=")
                return fm.compare(op, {a.key: 1}, -enc, {a.key: (a.var.lo, a.var.hi)})
            if isinstance(a, VarT) and isinstance(b, VarT) and a.var.values == b.var.values:
                return fm.compare(op, {a.key: 1, b.key: -1} if a.key != b.key else {}, 0,
                                  {a.key: (a.var.lo, a.var.hi), b.key: (b.var.lo, b.var.hi)})
        vars_ = self.expander.term_vars(a, b)
        fa, fb = self.expander.leaf(a, vars_), self.expander.leaf(b, vars_)
        return self.expander.enumerate(vars_, lambda vals: _cmp_values(op, fa(vals), fb(vals)), t)

    def compare_enums(self, op: str, a, b, t):
        """``a op b`` for values of two different enumerations (docs/language.md, "Comparing
        enumerations"): they are compared by value name, so ``nav = d`` with ``nav : {stop,
        north, ...}`` and ``d : Dir = {north, ...}`` holds when both are ``north``; a name only
        one of them has equals nothing of the other.  Only ``=`` and ``!=``, and only when
        the two share at least one name (else the comparison is surely a mistake).  Reads two
        resolved operands; returns a formula or ERR (reported)."""
        ta, tb = a.type, b.type
        if not set(ta.values) & set(tb.values):
            return self.report.error(self.report.pos(t), f"cannot compare {ta.describe()} with {tb.describe()}: "
                                                         "they share no value name")
        if op not in ("=", "!="):
            return self.report.error(self.report.pos(t), f"'{op}' needs integers; enumeration values only have = and !=")
        if isinstance(a, Const) and isinstance(b, Const):
            return fm.const(_cmp_values(op, ta.values[a.value], tb.values[b.value]))
        for x, y in ((a, b), (b, a)):
            if isinstance(y, Const):  # the constant's name in the other enumeration
                name = y.type.values[y.value]
                if name not in x.type.values:
                    return fm.const(op == "!=")
                return self.compare(op, x, Const(x.type, x.type.values.index(name), literal=y.literal), t)
        vars_ = self.expander.term_vars(a, b)
        fa, fb = self.expander.leaf(a, vars_), self.expander.leaf(b, vars_)
        na, nb = ta.values, tb.values
        return self.expander.enumerate(vars_, lambda vals: _cmp_values(op, na[fa(vals)], nb[fb(vals)]), t)

    def resolve_enums(self, a, b, t):
        """Resolve an enum value name shared by several enumerations from the other operand."""
        for x, y in ((a, b), (b, a)):
            if isinstance(x.type, AmbiguousEnum):
                if isinstance(y.type, EnumType):
                    idx = x.type.resolve(y.type)
                    if idx is None:
                        self.report.error(x.literal or self.report.pos(t), f"'{x.type.name}' is not a value of {y.type.describe()}")
                        return ERR, ERR
                    fixed = Const(y.type, idx, literal=x.literal)
                    return (fixed, b) if x is a else (a, fixed)
                if isinstance(y.type, AmbiguousEnum):
                    self.report.error(self.report.pos(t), f"cannot tell which enumeration '{x.type.name}' and "
                                      f"'{y.type.name}' belong to")
                    return ERR, ERR
                self.report.error(self.report.pos(t), f"cannot compare enum value '{x.type.name}' with {y.type.describe()}")
                return ERR, ERR
        return a, b

    def linear(self, v) -> LinT | None:
        if isinstance(v, Const) and isinstance(v.type, IntType):
            return LinT({}, v.value)
        if isinstance(v, VarT) and isinstance(v.type, IntType):
            return LinT({v.key: (v.var, 1)}, 0)
        if isinstance(v, LinT):
            return v
        return None

    def int_term(self, v, t):
        if v is ERR:
            return ERR
        if isinstance(v, Term) and isinstance(v.type, IntType):
            return v
        return self.report.error(self.report.pos(t), f"expected an integer, found {_describe(v)}")

    def arith(self, a, b, t, sign: int):
        """``a + b`` (sign 1) or ``a - b`` (sign -1) of evaluated operands of tree ``t``: sets
        united or subtracted, integer terms combined."""
        if a is ERR or b is ERR:
            return ERR
        if isinstance(a, SetVal) and isinstance(b, SetVal):
            if not same_family(a.elem, b.elem) and a.values and b.values:
                return self.report.error(self.report.pos(t), "cannot combine sets of different kinds")
            if sign > 0:
                return SetVal(a.elem, tuple(dict.fromkeys(a.values + b.values)))
            drop = set(b.values)
            return SetVal(a.elem, tuple(v for v in a.values if v not in drop))
        a, b = self.int_term(a, t.children[0]), self.int_term(b, t.children[1])
        if a is ERR or b is ERR:
            return ERR
        return self.combine(a, b, sign)

    def combine(self, a, b, sign: int):
        """``a + b`` (sign 1) or ``a - b`` (sign -1) of integer terms."""
        if isinstance(a, CasesT):
            return CasesT(a.type, tuple((g, self.combine(x, b, sign)) for g, x in a.cases))
        if isinstance(b, CasesT):
            return CasesT(b.type, tuple((g, self.combine(a, x, sign)) for g, x in b.cases))
        lo = a.type.lo + (b.type.lo if sign > 0 else -b.type.hi)
        hi = a.type.hi + (b.type.hi if sign > 0 else -b.type.lo)
        ty = IntType(lo, hi)
        if isinstance(a, Const) and isinstance(b, Const):
            v = a.value + sign * b.value
            return Const(IntType(v, v), v)
        la, lb = self.linear(a), self.linear(b)
        if la is not None and lb is not None:
            terms = dict(la.terms)
            for k, (info, coef) in lb.terms.items():
                old = terms.get(k, (info, 0))[1]
                terms[k] = (info, old + sign * coef)
            return LinT({k: v for k, v in terms.items() if v[1] != 0}, la.const + sign * lb.const, ty)
        vars_ = self.expander.term_vars(a, b)
        fa, fb = self.expander.leaf(a, vars_), self.expander.leaf(b, vars_)
        return OpaqueT(ty, vars_, lambda *vals: fa(vals) + sign * fb(vals))

    def product(self, a, b, t, op: str):
        """``a * b`` (one side a constant keeps a linear term linear), ``a / k`` (integer
        division rounding down) and ``a mod k`` (result in 0..k-1) for a positive constant k,
        of integer terms ``a``, ``b`` (ERR when already reported) of tree ``t``; over variables
        they are expanded over the variables' domains when compared."""
        if a is ERR or b is ERR:
            return ERR
        if op != "*":
            if not (isinstance(b, Const) and b.value == int(b.value) and b.value > 0):
                return self.report.error(self.report.pos(t.children[1]), f"the right side of '{op}' must be a positive "
                                         "integer constant")
            k = int(b.value)
            fn = (lambda x: x // k) if op == "/" else (lambda x: x % k)
            ty = IntType(0, k - 1) if op == "mod" else IntType(a.type.lo // k, a.type.hi // k)
            return self.map_term(a, fn, ty)
        if isinstance(a, Const) and isinstance(b, Const):
            return Const(IntType(a.value * b.value, a.value * b.value), a.value * b.value)
        if isinstance(a, Const):
            a, b = b, a
        if isinstance(b, Const) and Fraction(b.value).denominator == 1:
            k = int(b.value)
            lo, hi = sorted((a.type.lo * k, a.type.hi * k))
            lin = self.linear(a)
            if lin is not None:
                return LinT({key: (info, coef * k) for key, (info, coef) in lin.terms.items() if coef * k},
                            lin.const * k, IntType(lo, hi))
            return self.map_term(a, lambda x: x * k, IntType(lo, hi))
        if isinstance(a, CasesT):
            return CasesT(a.type, tuple((g, self.product_terms(x, b)) for g, x in a.cases))
        if isinstance(b, CasesT):
            return CasesT(b.type, tuple((g, self.product_terms(a, x)) for g, x in b.cases))
        return self.product_terms(a, b)

    def product_terms(self, a, b):
        corners = [x * y for x in (a.type.lo, a.type.hi) for y in (b.type.lo, b.type.hi)]
        vars_ = self.expander.term_vars(a, b)
        fa, fb = self.expander.leaf(a, vars_), self.expander.leaf(b, vars_)
        return OpaqueT(IntType(min(corners), max(corners)), vars_, lambda *vals: fa(vals) * fb(vals))

    def map_term(self, a, fn, ty):
        if isinstance(a, Const):
            v = fn(a.value)
            return Const(IntType(v, v), v)
        if isinstance(a, CasesT):
            return CasesT(ty, tuple((g, self.map_term(x, fn, ty)) for g, x in a.cases))
        vars_ = self.expander.term_vars(a)
        f = self.expander.leaf(a, vars_)
        return OpaqueT(ty, vars_, lambda *vals: fn(f(vals)))


def _guarded(pairs) -> fm.Node | _Err:
    """``|(guard & value)`` over (guard, formula) pairs; ERR if any value is ERR."""
    parts = []
    for g, v in pairs:
        if v is ERR:
            return ERR
        parts.append(fm.conj((g, v)))
    return fm.disj(parts)


def _cmp_values(op: str, a, b) -> bool:
    if op == "=":
        return a == b
    if op == "!=":
        return a != b
    if op == "<":
        return a < b
    if op == "<=":
        return a <= b
    if op == ">":
        return a > b
    return a >= b


def _value_text(c: Const) -> str:
    if isinstance(c.type, CellType):
        return f"cell {c.type.grid.grid.value_name(c.value)}"
    if isinstance(c.type, EnumType):
        return f"'{c.type.values[c.value]}'"
    return str(c.value)


def _domain_text(info: VarInfo) -> str:
    ty = info.type
    if isinstance(ty, IntType):
        return f"range {info.values[0]}..{info.values[-1]}"
    if isinstance(ty, CellType):
        return f"{len(info.values)} cells of {ty.map_name}"
    return ty.describe()
