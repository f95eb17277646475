"""Partial evaluation of slugsin formulas (contract C2 formulas) for the verifier.

The verifier asks, for every state ``u`` of an automaton, which next moves a formula such
as ENV_TRANS allows. Evaluating the whole formula once per candidate move costs its full
size each time; instead we *restrict* it: fix the bits of ``u`` and simplify, leaving a
small residual formula over the primed bits only (the cofactor of Shannon's expansion,
Boole/Shannon; the same operation BDD packages call ``restrict``). Residuals are built
with the reader's hash-consing constructors, so equal residuals are the same object.

:func:`residuals_by_state` shares work between states through a trie over the variables:
states that agree on a prefix of the valuation share the restriction of that prefix. The
branching in :func:`uncovered_move` is the Davis-Putnam-Logemann-Loveland splitting rule
(Davis, Logemann and Loveland, CACM 1962) over the primed bits, pruned by constant
propagation; it enumerates only moves the formula allows, never all 2^n valuations.
"""

from __future__ import annotations

import itertools
from typing import Mapping, Sequence

from compiler.slugsin_reader import FALSE, TRUE, Formula, conj, disj, neg, xor


def restrict(formula: Formula, fixed: Mapping[str, bool], memo: dict | None = None) -> Formula:
    """``formula`` with the bits in ``fixed`` replaced by constants and simplified
    (constants folded, ``!!f = f``, ``f & f = f``, ``f | f = f``, ``f ^ f = 0``).
    ``memo`` (node id -> result) may be shared between calls with the same ``fixed``.
    Iterative, so deep formulas are fine; shared nodes are visited once."""
    if memo is None:
        memo = {}
    root = id(formula)
    if root in memo:
        return memo[root]
    stack: list[tuple[Formula, bool]] = [(formula, False)]
    while stack:
        node, ready = stack.pop()
        key = id(node)
        if key in memo:
            continue
        op = node.op
        if op == "const":
            memo[key] = node
            continue
        if op == "var":
            value = fixed.get(node.name)  # type: ignore[arg-type]
            memo[key] = node if value is None else (TRUE if value else FALSE)
            continue
        if not ready:
            stack.append((node, True))
            for a in node.args:
                if id(a) not in memo:
                    stack.append((a, False))
            continue
        if op == "not":
            a = memo[id(node.args[0])]
            if a is TRUE:
                out = FALSE
            elif a is FALSE:
                out = TRUE
            elif a.op == "not":
                out = a.args[0]
            elif a is node.args[0]:
                out = node
            else:
                out = neg(a)
        else:
            a = memo[id(node.args[0])]
            b = memo[id(node.args[1])]
            if op == "and":
                if a is FALSE or b is FALSE:
                    out = FALSE
                elif a is TRUE:
                    out = b
                elif b is TRUE or a is b:
                    out = a
                else:
                    out = node if (a is node.args[0] and b is node.args[1]) else conj(a, b)
            elif op == "or":
                if a is TRUE or b is TRUE:
                    out = TRUE
                elif a is FALSE:
                    out = b
                elif b is FALSE or a is b:
                    out = a
                else:
                    out = node if (a is node.args[0] and b is node.args[1]) else disj(a, b)
            else:  # xor
                if a is b:
                    out = FALSE
                elif a.op == "const" and b.op == "const":
                    out = TRUE if a.value != b.value else FALSE
                elif a.op == "const" or b.op == "const":
                    c, f = (a, b) if a.op == "const" else (b, a)
                    out = f if c is FALSE else (f.args[0] if f.op == "not" else neg(f))
                else:
                    out = node if (a is node.args[0] and b is node.args[1]) else xor(a, b)
        memo[key] = out
    return memo[root]


Clauses = tuple[Formula, ...] | None  # None stands for FALSE (a violated conjunct)


def restrict_all(clauses: Sequence[Formula], fixed: Mapping[str, bool]) -> Clauses:
    """The conjunction ``clauses`` restricted by ``fixed``: the non-TRUE residual clauses,
    or None when one of them became FALSE. An empty tuple means TRUE."""
    memo: dict = {}
    out = []
    for c in clauses:
        r = restrict(c, fixed, memo)
        if r is FALSE:
            return None
        if r is not TRUE:
            out.append(r)
    return tuple(dict.fromkeys(out))


def residuals_by_state(formulas: Sequence[Formula], groups: Sequence[Sequence[str]],
                       states: Sequence[Sequence[Mapping[str, bool]]]) -> list[list[Formula]]:
    """For each state, every formula in ``formulas`` restricted by that state's bits.

    ``groups[k]`` are the bit names of variable k; ``states[s][k]`` the bits of variable k
    in state s. Returns ``out[s][i]`` = ``formulas[i]`` restricted by all of state s.
    States sharing a prefix of variable values share the restriction of that prefix.
    """
    n = len(groups)
    out: list[list[Formula]] = [[] for _ in states]
    # Explicit stack: (current formulas, depth, state indices).
    stack: list[tuple[list[Formula], int, list[int]]] = [(list(formulas), 0, list(range(len(states))))]
    while stack:
        current, depth, members = stack.pop()
        if depth == n or all(f.op == "const" for f in current):
            for s in members:
                out[s] = current
            continue
        by_value: dict[tuple, list[int]] = {}
        for s in members:
            bits = states[s][depth]
            by_value.setdefault(tuple(bits[b] for b in groups[depth]), []).append(s)
        for value, group in by_value.items():
            fixed = dict(zip(groups[depth], value))
            memo: dict = {}
            stack.append(([restrict(f, fixed, memo) for f in current], depth + 1, group))
    return out


def _model(clauses: tuple[Formula, ...], bits: Sequence[str], depth: int) -> tuple[bool, ...] | None:
    """One assignment of ``bits[depth:]`` satisfying all ``clauses`` (DPLL splitting with
    constant propagation), or None if there is none. Unmentioned bits are set False."""
    stack: list[tuple[tuple[Formula, ...], int, tuple[bool, ...]]] = [(clauses, depth, ())]
    while stack:
        cl, d, prefix = stack.pop()
        if not cl:
            return prefix + (False,) * (len(bits) - d)
        if d == len(bits):
            raise ValueError(f"formula mentions bits outside {list(bits)}: {cl[0]!r}")
        for value in (True, False):  # False is popped first
            nxt = restrict_all(cl, {bits[d]: value})
            if nxt is not None:
                stack.append((nxt, d + 1, prefix + (value,)))
    return None


def uncovered_move(clauses: Clauses, bits: Sequence[str],
                   covered: Sequence[tuple[bool, ...]]) -> tuple[bool, ...] | None:
    """A valuation of ``bits`` that satisfies the conjunction ``clauses`` (over exactly
    those bits) but is not in ``covered``, or None if every allowed valuation is covered.

    Splits on the bits in order; a branch is closed as soon as the clauses are FALSE, or
    TRUE with all its completions covered. Work is proportional to the allowed moves
    (and the covered ones) times the number of bits, not to 2^len(bits).
    """
    if clauses is None:
        return None
    n = len(bits)
    stack: list[tuple[tuple[Formula, ...], int, list[tuple[bool, ...]], tuple[bool, ...]]] = [
        (clauses, 0, list(set(covered)), ())]
    while stack:
        cl, d, cands, prefix = stack.pop()
        if not cl:
            free = n - d
            if len(cands) == 1 << free:
                continue
            have = {c[d:] for c in cands}
            for combo in itertools.product((False, True), repeat=free):
                if combo not in have:
                    return prefix + combo
        if not cands:
            m = _model(cl, bits, d)
            if m is not None:
                return prefix + m
            continue
        if d == n:
            raise ValueError(f"formula mentions bits outside {list(bits)}: {cl[0]!r}")
        for value in (True, False):
            nxt = restrict_all(cl, {bits[d]: value})
            if nxt is not None:
                stack.append((nxt, d + 1, [c for c in cands if c[d] == value], prefix + (value,)))
    return None
