"""Boolean formulas over structuredslugs atoms, hash-consed, simplified as they are built.

The checker (:mod:`compiler.frontend.checker`) builds every clause as a :class:`Node` DAG and
renders it with :func:`render` as one structuredslugs formula line (docs/structuredslugs.md: infix
``! & | -> <-> ^ = != < <= > >= + -``, ``x'``, integer constants, parentheses).

Node kinds (``Node.op``):

- ``"T"``/``"F"``: the constants; rendered ``TRUE``/``FALSE`` (they only survive at the top
  of a clause, constant folding removes them everywhere else);
- ``"b"``: a boolean variable, ``args = (name, primed)``;
- ``"cmp"``: a linear comparison ``sum(pos) + c  op  sum(neg)`` normalised by :func:`compare`,
  ``args = (op, pos, neg, c)`` with ``pos``/``neg`` tuples of ``((name, primed), coef)``;
- ``"not"``, ``"and"``, ``"or"``, ``"xor"``, ``"imp"``, ``"iff"``.

Nodes are interned: structurally equal nodes are the same object, so ``is``/``==`` and hashing
are O(1) and a decision-tree expansion can group equal sub-formulas cheaply.
"""

from __future__ import annotations

from typing import Iterable, Mapping, Sequence

Key = tuple[str, bool]          # (variable name, primed)


class Node:
    """An interned formula node; build with the module's constructors, never directly."""

    __slots__ = ("op", "args", "_hash", "__weakref__")

    def __init__(self, op: str, args: tuple):
        self.op = op
        self.args = args
        self._hash = hash((op, args))

    def __hash__(self) -> int:
        return self._hash

    def __eq__(self, other: object) -> bool:
        return self is other

    def __repr__(self) -> str:
        return f"Node({render(self)})"


_TABLE: dict[tuple, Node] = {}


def _mk(op: str, args: tuple) -> Node:
    key = (op, args)
    node = _TABLE.get(key)
    if node is None:
        node = _TABLE[key] = Node(op, args)
    return node


TRUE = _mk("T", ())
FALSE = _mk("F", ())


def const(value: bool) -> Node:
    return TRUE if value else FALSE


def boolvar(name: str, primed: bool = False) -> Node:
    return _mk("b", (name, primed))


_NEGATED_CMP = {"=": "!=", "!=": "=", "<": ">=", ">=": "<", ">": "<=", "<=": ">"}
_FLIPPED_CMP = {"=": "=", "!=": "!=", "<": ">", ">": "<", "<=": ">=", ">=": "<="}


def neg(a: Node) -> Node:
    """``!a``, with double negations removed and comparisons negated in place."""
    op = a.op
    if op == "T":
        return FALSE
    if op == "F":
        return TRUE
    if op == "not":
        return a.args[0]
    if op == "cmp":
        cop, pos, negs, c = a.args
        return _mk("cmp", (_NEGATED_CMP[cop], pos, negs, c))
    return _mk("not", (a,))


def conj(items: Iterable[Node]) -> Node:
    """The conjunction of ``items`` (flattened, TRUE dropped, duplicates removed, FALSE absorbs)."""
    out: list[Node] = []
    seen: set[Node] = set()
    for a in items:
        if a is TRUE:
            continue
        if a is FALSE:
            return FALSE
        for b in (a.args if a.op == "and" else (a,)):
            if b not in seen:
                seen.add(b)
                out.append(b)
    if not out:
        return TRUE
    if len(out) == 1:
        return out[0]
    return _mk("and", tuple(out))


def disj(items: Iterable[Node]) -> Node:
    """The disjunction of ``items`` (flattened, FALSE dropped, duplicates removed, TRUE absorbs)."""
    out: list[Node] = []
    seen: set[Node] = set()
    for a in items:
        if a is FALSE:
            continue
        if a is TRUE:
            return TRUE
        for b in (a.args if a.op == "or" else (a,)):
            if b not in seen:
                seen.add(b)
                out.append(b)
    if not out:
        return FALSE
    if len(out) == 1:
        return out[0]
    return _mk("or", tuple(out))


def implies(a: Node, b: Node) -> Node:
    if a is FALSE or b is TRUE:
        return TRUE
    if a is TRUE:
        return b
    if b is FALSE:
        return neg(a)
    if a is b:
        return TRUE
    return _mk("imp", (a, b))


def iff(a: Node, b: Node) -> Node:
    if a is TRUE:
        return b
    if b is TRUE:
        return a
    if a is FALSE:
        return neg(b)
    if b is FALSE:
        return neg(a)
    if a is b:
        return TRUE
    return _mk("iff", (a, b))


def xor(a: Node, b: Node) -> Node:
    if a is FALSE:
        return b
    if b is FALSE:
        return a
    if a is TRUE:
        return neg(b)
    if b is TRUE:
        return neg(a)
    if a is b:
        return FALSE
    return _mk("xor", (a, b))


def compare(op: str, terms: Mapping[Key, int], c: int | float,
            bounds: Mapping[Key, tuple[int, int]] | None = None) -> Node:
    """The atom ``sum(coef * var) + c  op  0`` (``terms`` maps (name, primed) to a coefficient).

    Folds to TRUE/FALSE when no variable is left or when ``bounds`` (each variable's
    inclusive value range) decide it; otherwise normalises to ``pos + c' op neg + c''`` with
    positive coefficients on both sides, the constant on the side that keeps it positive.
    """
    items = tuple(sorted((k, v) for k, v in terms.items() if v != 0))
    if bounds is not None or not items:
        lo = hi = c
        for k, v in items:
            b = bounds.get(k) if bounds is not None else None
            if b is None:
                lo, hi = float("-inf"), float("inf")
                break
            lo += min(v * b[0], v * b[1])
            hi += max(v * b[0], v * b[1])
        decided = _decide(op, lo, hi)
        if decided is not None:
            return const(decided)
    pos = tuple((k, v) for k, v in items if v > 0)
    negs = tuple((k, -v) for k, v in items if v < 0)
    if not pos:                    # -neg + c op 0  <=>  neg flip(op) c
        return _mk("cmp", (_FLIPPED_CMP[op], negs, (), -c))
    return _mk("cmp", (op, pos, negs, c))


def _decide(op: str, lo: float, hi: float) -> bool | None:
    """The truth of ``v op 0`` for every v in [lo, hi], or None if it depends on v."""
    if op == "=":
        return False if lo > 0 or hi < 0 else (True if lo == hi == 0 else None)
    if op == "!=":
        return True if lo > 0 or hi < 0 else (False if lo == hi == 0 else None)
    if op == "<":
        return True if hi < 0 else (False if lo >= 0 else None)
    if op == "<=":
        return True if hi <= 0 else (False if lo > 0 else None)
    if op == ">":
        return True if lo > 0 else (False if hi <= 0 else None)
    if op == ">=":
        return True if lo >= 0 else (False if hi < 0 else None)
    raise ValueError(op)


# --------------------------------------------------------------------------- priming
def prime(node: Node, memo: dict[Node, Node] | None = None) -> Node | None:
    """``node`` with every variable replaced by its next-step copy, or None when some variable
    is already primed (a nested ``next``, outside GR(1))."""
    memo = {} if memo is None else memo
    hit = memo.get(node)
    if hit is not None or node in memo:
        return hit
    op = node.op
    result: Node | None
    if op in ("T", "F"):
        result = node
    elif op == "b":
        name, primed = node.args
        result = None if primed else boolvar(name, True)
    elif op == "cmp":
        cop, pos, negs, c = node.args
        if any(k[1] for k, _ in pos) or any(k[1] for k, _ in negs):
            result = None
        else:
            result = _mk("cmp", (cop, tuple(((k[0], True), v) for k, v in pos),
                                 tuple(((k[0], True), v) for k, v in negs), c))
    else:
        subs = []
        result = None
        for a in node.args:
            p = prime(a, memo)
            if p is None:
                break
            subs.append(p)
        else:
            result = _mk(op, tuple(subs))
    memo[node] = result
    return result


# --------------------------------------------------------------------------- queries
def variables(node: Node) -> set[Key]:
    """Every (name, primed) pair that occurs in ``node``."""
    out: set[Key] = set()
    seen: set[int] = set()
    stack = [node]
    while stack:
        n = stack.pop()
        if id(n) in seen:
            continue
        seen.add(id(n))
        if n.op == "b":
            out.add(n.args)
        elif n.op == "cmp":
            out.update(k for k, _ in n.args[1])
            out.update(k for k, _ in n.args[2])
        elif n.op not in ("T", "F"):
            stack.extend(n.args)
    return out


def evaluate(node: Node, assignment: Mapping[Key, int | bool]) -> bool:
    """The truth value of ``node`` when each (name, primed) takes its (encoded) value."""
    memo: dict[int, bool] = {}

    def ev(n: Node) -> bool:
        hit = memo.get(id(n))
        if hit is not None:
            return hit
        op = n.op
        if op == "T":
            r = True
        elif op == "F":
            r = False
        elif op == "b":
            r = bool(assignment[n.args])
        elif op == "cmp":
            cop, pos, negs, c = n.args
            lhs = sum(v * assignment[k] for k, v in pos) + c
            rhs = sum(v * assignment[k] for k, v in negs)
            r = _CMP_EVAL[cop](lhs, rhs)
        elif op == "not":
            r = not ev(n.args[0])
        elif op == "and":
            r = all(ev(a) for a in n.args)
        elif op == "or":
            r = any(ev(a) for a in n.args)
        elif op == "xor":
            r = ev(n.args[0]) != ev(n.args[1])
        elif op == "imp":
            r = (not ev(n.args[0])) or ev(n.args[1])
        elif op == "iff":
            r = ev(n.args[0]) == ev(n.args[1])
        else:
            raise ValueError(op)
        memo[id(n)] = r
        return r

    return ev(node)


_CMP_EVAL = {
    "=": lambda a, b: a == b, "!=": lambda a, b: a != b, "<": lambda a, b: a < b,
    "<=": lambda a, b: a <= b, ">": lambda a, b: a > b, ">=": lambda a, b: a >= b,
}


# --------------------------------------------------------------------------- rendering
def _render_key(k: Key) -> str:
    return k[0] + ("'" if k[1] else "")


def _render_sum(terms: Sequence[tuple[Key, int]], c: int | float) -> str:
    parts: list[str] = []
    for k, v in terms:
        parts.extend([_render_key(k)] * v)
    if c or not parts:
        parts.append(_number(c))
    return " + ".join(parts)


def _number(c: int | float) -> str:
    if isinstance(c, float) and c.is_integer():
        c = int(c)
    return str(c)


def _render_cmp(args: tuple) -> str:
    op, pos, negs, c = args
    if not negs:
        return f"{_render_sum(pos, 0)} {op} {_number(-c) if c else '0'}"
    if c >= 0:
        return f"{_render_sum(pos, c)} {op} {_render_sum(negs, 0)}"
    return f"{_render_sum(pos, 0)} {op} {_render_sum(negs, -c)}"


_INFIX = {"and": " & ", "or": " | ", "xor": " ^ ", "imp": " -> ", "iff": " <-> "}


def render(node: Node, cache: dict[Node, str] | None = None) -> str:
    """One-line infix text of ``node``. Every operand that is itself a binary operation is
    parenthesised (except inside a chain of the same ``&`` or ``|``), so the text does not
    depend on the reader's precedences among the logical operators; comparisons bind tighter
    than every logical operator (as in SLUGS's structuredslugs examples, ``a'!=b | c<4``)."""
    cache = {} if cache is None else cache

    def atomic(n: Node) -> bool:
        return n.op in ("T", "F", "b", "not", "cmp")

    def operand(n: Node, parent: str) -> str:
        text = go(n)
        if atomic(n) or (n.op == parent and parent in ("and", "or")):
            return text
        return f"({text})"

    def go(n: Node) -> str:
        hit = cache.get(n)
        if hit is not None:
            return hit
        op = n.op
        if op == "T":
            text = "TRUE"
        elif op == "F":
            text = "FALSE"
        elif op == "b":
            text = _render_key(n.args)
        elif op == "cmp":
            text = _render_cmp(n.args)
        elif op == "not":
            a = n.args[0]
            text = "!" + (go(a) if a.op in ("b", "not") else f"({go(a)})")
        else:
            text = _INFIX[op].join(operand(a, op) for a in n.args)
        cache[n] = text
        return text

    return go(node)
