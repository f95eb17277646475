"""Expanding constants and defines (docs/language.md, *Macros*).

:func:`lazy_value` gives the value of a constant or parameterless define, evaluated once;
:func:`call_define` the value of a call of a parameterised define, remembered per argument
values in a :class:`CallMemo`. Both evaluate the body with the ``evaluate(tree, env)`` they are
given, with ``report.path`` set to the file that declares it, and keep :class:`.state.EvalState`
``uses`` (first use of each variable, for the section rules) right across the memo: a remembered
call adds the uses its body had.
"""

from __future__ import annotations

from typing import Any, Callable

from compiler.frontend import formula as fm
from compiler.frontend.beliefs import BeliefRef
from compiler.frontend.common import Sym
from compiler.frontend.state import EvalState, Reporter
from compiler.frontend.types import ERR, AmbiguousEnum, Const, IntType, SetVal, VarT

Evaluate = Callable[[Any, dict], Any]

#: Stands for an unknown (ERR) argument in a wildcard memo key (see CallMemo.lookup).
_UNKNOWN = ("unknown",)


def memo_key(name: str, args: list, unknown_ok: bool = False) -> tuple | None:
    """A cache key for a define call, when every argument has a value-based identity: a
    compile-time value, a formula (hash-consed) or a variable reference. The call is then a
    pure function of the key. Other terms (sums, conditional or expanded terms) give None.
    With ``unknown_ok`` an ERR argument becomes :data:`_UNKNOWN` (a wildcard key)."""
    parts: list = [name]
    for a in args:
        if unknown_ok and a is ERR:
            parts.append(_UNKNOWN)
        elif isinstance(a, fm.Node):
            parts.append(a)
        elif isinstance(a, Const) and not isinstance(a.type, AmbiguousEnum):
            parts.append((id(a.type) if not isinstance(a.type, IntType) else "int", a.value))
        elif isinstance(a, VarT):
            parts.append(("var", a.var.name, a.primed))
        elif isinstance(a, BeliefRef):
            parts.append(("belief", a.name))
        else:
            return None
    return tuple(parts)


class CallMemo:
    """The remembered ``(value, uses)`` of define calls, by :func:`memo_key`.

    ``calls``: key -> (value, uses); ``wild_masks``: per define name, the argument positions
    (tuples of bools) left unknown in the wildcard keys of ``calls``."""

    def __init__(self) -> None:
        self.calls: dict[tuple, Any] = {}
        self.wild_masks: dict[str, set[tuple[bool, ...]]] = {}

    def lookup(self, name: str, key):
        """The remembered ``(value, uses)`` of a define call, or None.

        First the exact ``key``; then every wildcard key of ``name`` recorded so far: a call
        whose arguments at some positions were unknown (ERR) and that still evaluated to
        TRUE or FALSE without an error. ERR propagates through every operation (the same
        fact :func:`.quantifiers.bindings` relies on to skip loops), so such a body never read
        those arguments, and the constant holds for any values there. This is what makes
        ``exists n in free where step(c, n, d)`` cheap once ``step(c, n, ?)`` is known false."""
        memo = self.calls
        if key is not None:
            hit = memo.get(key)
            if hit is not None:
                return hit
        masks = self.wild_masks.get(name)
        if masks and key is not None:
            for mask in masks:
                wild = tuple(_UNKNOWN if m else part for m, part in zip((False,) + mask, key))
                hit = memo.get(wild)
                if hit is not None:
                    return hit
        return None

    def remember_wild(self, name: str, args: list, wild: tuple, value, uses: dict) -> None:
        """Remember a call with unknown (ERR) ``args`` under wildcard key ``wild``."""
        self.calls[wild] = (value, uses)
        mask = tuple(a is ERR for a in args)
        self.wild_masks.setdefault(name, set()).add(mask)


def _is_constant(v) -> bool:
    return v is fm.TRUE or v is fm.FALSE or isinstance(v, (Const, SetVal))


def lazy_value(sym: Sym, what: str, evaluate: Evaluate, report: Reporter, state: EvalState):
    """The value of constant (``what`` = "constant") or parameterless define ("define")
    ``sym``, evaluated once; a cycle, or a constant not known at compile time, is reported."""
    if sym.state == "done":
        return sym.value
    if sym.state == "busy":
        sym.value, sym.state = report.error(sym.pos, f"cyclic {what}: '{sym.name}' depends on itself"), "done"
        return ERR
    sym.state = "busy"
    saved_path, saved_uses = report.path, state.uses
    report.path = sym.path
    state.uses = {}
    state.define_depth += what == "define"
    value = evaluate(sym.node, {})
    state.define_depth -= what == "define"
    if what == "constant" and value is not ERR and not _is_constant(value):
        value = report.error(report.pos(sym.node), f"constant '{sym.name}' must be known at compile time")
    report.path = saved_path
    for k, v in state.uses.items():
        saved_uses.setdefault(k, v)
    state.uses = saved_uses
    if sym.state == "busy":
        sym.value, sym.state = value, "done"
    return sym.value


def call_define(sym: Sym, args: list, evaluate: Evaluate, report: Reporter, state: EvalState):
    """The value of parameterised define ``sym`` applied to evaluated ``args`` (whose number
    the caller has checked): the body evaluated with the parameters bound, or remembered in
    ``state.memo``; a define that calls itself is reported.

    An argument that is ERR (an error already reported, or an unknown value while a
    quantifier filter is tried early) is passed on: the body may not need it, as in
    ``adjacent(c, n) & ...`` when adjacent(c, n) is false; otherwise the result is ERR."""
    name = sym.name
    if name in state.expanding:
        return report.error(sym.pos, f"cyclic define: '{name}' uses itself")
    memo: CallMemo = state.memo
    key = memo_key(name, args)
    hit = memo.lookup(name, key)
    if hit is not None:
        value, uses = hit
        for k, v in uses.items():
            state.uses.setdefault(k, v)
        return value
    # A call with unknown (ERR) arguments, as tried by `bindings` before the names are
    # bound, is remembered under a wildcard key when it still gives a constant: see
    # CallMemo.lookup.
    wild = (memo_key(name, args, unknown_ok=True)
            if key is None and any(a is ERR for a in args) else None)
    state.expanding.append(name)
    saved, saved_uses = report.path, state.uses
    report.path = sym.path
    if key is not None or wild is not None:
        state.uses = {}
    mark = len(report.diags)
    state.define_depth += 1
    value = evaluate(sym.node, dict(zip(sym.params, args)))
    state.define_depth -= 1
    if key is not None:
        for k, v in state.uses.items():
            saved_uses.setdefault(k, v)
        memo.calls[key] = (value, state.uses)
    elif wild is not None:
        for k, v in state.uses.items():
            saved_uses.setdefault(k, v)
        if (value is fm.TRUE or value is fm.FALSE) and len(report.diags) == mark:
            memo.remember_wild(name, args, wild, value, state.uses)
    report.path, state.uses = saved, saved_uses
    state.expanding.pop()
    return value
