"""Partial evaluation of slugsin formulas (read by :mod:`synthesis.slugsin_reader`) for the verifier.

The verifier asks, for every state ``u`` of an automaton, which next moves a formula such
as ENV_TRANS allows. Evaluating the whole formula once per candidate move costs its full
size each time; instead we *restrict* it: fix the bits of ``u`` and simplify, leaving a
small residual formula over the primed bits only (the cofactor of Shannon's expansion,
Boole/Shannon; the same operation BDD packages call ``restrict``). Residuals are built
with the reader's hash-consing constructors, so equal residuals are the same object.

:class:`Restrictor` shares work between states: formulas are grouped by the unprimed bits
they read, and states that agree on those bits share one restriction. The verifier uses
:func:`conjunction_by_state`, which also finds bit-parallel, over all states at once, where the
guard of an implication holds, and restricts it only there. The branching in :func:`uncovered_move` is the Davis-Putnam-Logemann-Loveland splitting rule
(Davis, Logemann and Loveland, CACM 1962) over the primed bits, pruned by constant
propagation; it enumerates only moves the formula allows, never all 2^n valuations.
"""

from __future__ import annotations

import functools
import itertools
from typing import Callable, Mapping, Sequence

import numpy as np

from synthesis.slugsin_reader import FALSE, TRUE, Formula, conj, disj, neg, variables_of, xor


#: ``&`` and ``|`` are duals: per operator, its absorbing constant, its identity, its constructor.
_AND_OR = {"and": (FALSE, TRUE, conj), "or": (TRUE, FALSE, disj)}


def restrict(formula: Formula, fixed: Mapping[str, bool], memo: dict | None = None) -> Formula:
    """``formula`` with the bits in ``fixed`` replaced by constants and simplified
    (constants folded, ``!!f = f``, ``f & f = f``, ``f | f = f``, ``f ^ f = 0``).
    The right operand of ``&``/``|`` is not visited when the left one decides (so a
    clause ``| ! guard body`` whose guard is false costs only the guard). ``memo`` (node ->
    result) may be shared between calls with the same ``fixed``. Iterative, so deep
    formulas are fine; shared nodes are visited once."""
    if memo is None:
        memo = {}
    if formula in memo:
        return memo[formula]
    # stage 0: first visit; 1: left operand done; 2: both done
    stack: list[tuple[Formula, int]] = [(formula, 0)]
    while stack:
        node, stage = stack.pop()
        if stage == 0 and node in memo:
            continue
        op = node.op
        if op == "const":
            memo[node] = node
            continue
        if op == "var":
            value = fixed.get(node.name)  # type: ignore[arg-type]
            memo[node] = node if value is None else (TRUE if value else FALSE)
            continue
        args = node.args
        if stage == 1 and op != "not":
            a = memo[args[0]]
            if a is _AND_OR.get(op, (None,))[0]:  # the left operand decides
                memo[node] = a
                continue
        if stage < len(args):  # visit operand `stage` next, then come back at stage + 1
            child = args[stage]
            stack.append((node, stage + 1))
            if child not in memo:
                stack.append((child, 0))
            continue
        a = memo[args[0]]
        if op == "not":
            if a is TRUE:
                out = FALSE
            elif a is FALSE:
                out = TRUE
            elif a.op == "not":
                out = a.args[0]
            elif a is args[0]:
                out = node
            else:
                out = neg(a)
            memo[node] = out
            continue
        b = memo[args[1]]
        dual = _AND_OR.get(op)
        if dual is not None:
            absorbing, identity, build = dual
            if b is absorbing:
                out = absorbing
            elif a is identity:
                out = b
            elif b is identity or a is b:
                out = a
            else:
                out = node if (a is args[0] and b is args[1]) else build(a, b)
        else:  # xor
            if a is b:
                out = FALSE
            elif a.op == "const" and b.op == "const":
                out = TRUE if a.value != b.value else FALSE
            elif a.op == "const" or b.op == "const":
                c, f = (a, b) if a.op == "const" else (b, a)
                out = f if c is FALSE else (f.args[0] if f.op == "not" else neg(f))
            else:
                out = node if (a is args[0] and b is args[1]) else xor(a, b)
        memo[node] = out
    return memo[formula]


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


class Restrictor:
    """Restricts a list of formulas by the (unprimed) bits of one state at a time.

    Formulas are grouped by the unprimed bits they mention; within a group, states that
    agree on those bits share one restriction (a clause about the robot's cell is
    restricted once per cell, not once per state). With ``conjoin`` the formulas are one
    conjunction and a state gets its :data:`Clauses` (non-TRUE residuals, None for FALSE);
    otherwise the list of residuals, one per formula.
    """

    def __init__(self, formulas: Sequence[Formula], conjoin: bool):
        self.formulas = list(formulas)
        self.conjoin = conjoin
        groups: dict[tuple[str, ...], list[int]] = {}
        for i, f in enumerate(self.formulas):
            unprimed = tuple(sorted(b for b in support([f]) if not b.endswith("'")))
            groups.setdefault(unprimed, []).append(i)
        self.plan = sorted(groups.items())
        self.caches: list[dict] = [{} for _ in self.plan]

    def __call__(self, st: Mapping[str, bool]):
        formulas = self.formulas
        acc: list[Formula] | None = []
        each: list = [None] * len(formulas)
        for g, (bits, members) in enumerate(self.plan):
            key = tuple(st[b] for b in bits)
            cache = self.caches[g]
            got = cache.get(key)
            if got is None:
                fixed = dict(zip(bits, key))
                memo: dict = {}
                got = cache[key] = [restrict(formulas[i], fixed, memo) for i in members]
            if self.conjoin:
                if acc is None:
                    break
                for r in got:
                    if r is FALSE:
                        acc = None
                        break
                    if r is not TRUE:
                        acc.append(r)
            else:
                for i, r in zip(members, got):
                    each[i] = r
        if self.conjoin:
            return None if acc is None else tuple(dict.fromkeys(acc))
        return each


def _unprimed_guard(formula: Formula) -> Formula | None:
    """G when ``formula`` is the implication ``| ! G B`` (how the compiler writes ``G -> B``)
    and G reads unprimed bits only; else None."""
    if formula.op != "or" or formula.args[0].op != "not":
        return None
    guard = formula.args[0].args[0]
    if any(b.endswith("'") for b in support([guard])):
        return None
    return guard


def conjunction_by_state(formulas: Sequence[Formula], states: Sequence[Mapping[str, bool]]) -> list[Clauses]:
    """The :data:`Clauses` of the conjunction ``formulas`` restricted by each of ``states`` (which
    fix every unprimed bit the formulas read): what ``Restrictor(formulas, conjoin=True)`` gives
    per state, as a set of residuals.

    Faster when most formulas are implications ``G -> B`` whose guard G reads unprimed bits only
    (the belief's transitions: one per pair (belief, robot cell)): the guards are evaluated
    bit-parallel over all states at once (:func:`evaluate_masks`, state k as bit k), and a
    formula is restricted only at the states where its guard holds, where it equals B (elsewhere
    it is TRUE). The other formulas go through :class:`Restrictor`."""
    guarded: list[tuple[int, Formula]] = []
    plain: list[Formula] = []
    for i, f in enumerate(formulas):
        g = _unprimed_guard(f)
        if g is None:
            plain.append(f)
        else:
            guarded.append((i, g))
    active: list[list[int]] = [[] for _ in states]
    if guarded and states:
        n = len(states)
        bits = sorted(support([g for _, g in guarded]))
        masks = {b: pack_mask(np.fromiter((st[b] for st in states), dtype=bool, count=n)) for b in bits}
        for (i, _), m in zip(guarded, evaluate_masks([g for _, g in guarded], masks, (1 << n) - 1)):
            for k in np.flatnonzero(unpack_mask(m, n)).tolist():
                active[k].append(i)
    rest = Restrictor(plain, conjoin=True)
    body_bits = {i: tuple(sorted(b for b in support([formulas[i].args[1]]) if not b.endswith("'")))
                 for i, _ in guarded}
    # states that agree on the bits a body reads share its restriction (a belief transition's
    # body is restricted once per value of those bits, not once per state)
    cache: dict[tuple, Formula] = {}
    out: list[Clauses] = []
    for st, here in zip(states, active):
        acc = rest(st)
        if acc is not None and here:
            got: list[Formula] = list(acc)
            for i in here:
                key = (i, tuple(st[b] for b in body_bits[i]))
                r = cache.get(key)
                if r is None:
                    r = cache[key] = restrict(formulas[i].args[1], dict(zip(body_bits[i], key[1])))
                if r is FALSE:
                    got = None  # type: ignore[assignment]
                    break
                if r is not TRUE:
                    got.append(r)
            acc = None if got is None else tuple(dict.fromkeys(got))
        out.append(acc)
    return out


def residuals_by_state(formulas: Sequence[Formula], states: Sequence[Mapping[str, bool]],
                       conjoin: bool) -> list:
    """:class:`Restrictor` applied to each of ``states`` (a list of results)."""
    r = Restrictor(formulas, conjoin)
    return [r(st) for st in states]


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


def _topological(formulas: Sequence[Formula]) -> list[Formula]:
    """The nodes of the DAG of ``formulas``, children before parents, each once."""
    order: list[Formula] = []
    done: set[Formula] = set()
    for f in formulas:
        stack: list[tuple[Formula, bool]] = [(f, False)]
        while stack:
            node, ready = stack.pop()
            if node in done:
                continue
            if ready or not node.args:
                done.add(node)
                order.append(node)
            else:
                stack.append((node, True))
                stack.extend((a, False) for a in node.args if a not in done)
    return order


_COMPILED: dict[tuple[Formula, ...], object] = {}
_COMPILED_LIMIT = 20000


def _compile(formulas: tuple[Formula, ...]):
    """A Python function ``(masks, full) -> list[int]`` that evaluates ``formulas``
    bit-parallel: the DAG written out as straight-line code, one local per node (the
    interpreter then runs one bytecode per operator instead of a generic walk)."""
    order = _topological(formulas)
    name = {node: f"v{i}" for i, node in enumerate(order)}
    lines = ["def _f(m, full):"]
    for node in order:
        op, v = node.op, name[node]
        if op == "const":
            lines.append(f" {v} = full" if node.value else f" {v} = 0")
        elif op == "var":
            lines.append(f" {v} = m[{node.name!r}]")
        elif op == "not":
            lines.append(f" {v} = full ^ {name[node.args[0]]}")
        else:
            sym = {"and": "&", "or": "|", "xor": "^"}[op]
            lines.append(f" {v} = {name[node.args[0]]} {sym} {name[node.args[1]]}")
    lines.append(f" return [{', '.join(name[f] for f in formulas)}]")
    scope: dict = {}
    exec(compile("\n".join(lines), "<formula>", "exec"), scope)  # noqa: S102 - code built from our own DAG
    return scope["_f"]


def evaluate_masks(formulas: Sequence[Formula], masks: Mapping[str, int], full: int) -> list[int]:
    """Evaluate ``formulas`` on many assignments at once: ``masks[b]`` has bit k set when
    bit ``b`` is true in assignment k, ``full`` has every assignment's bit set. Returns one
    mask per formula (bit k set when it holds in assignment k). One pass over the shared
    DAG serves all assignments (bit-parallel evaluation with Python integers); the pass is
    compiled to straight-line code once per distinct tuple of formulas and reused."""
    key = tuple(formulas)
    fn = _COMPILED.get(key)
    if fn is None:
        if len(_COMPILED) >= _COMPILED_LIMIT:
            _COMPILED.clear()
        # Compiling costs about ten walks: walk on first use, compile on the second.
        _COMPILED[key] = _walk
        return _walk(key, masks, full)
    if fn is _walk:
        fn = _COMPILED[key] = _compile(key)
    return fn(masks, full)  # type: ignore[operator]


def pack_mask(flags: np.ndarray) -> int:
    """The mask with bit k set when ``flags[k]`` (a boolean array) is true: the input of
    :func:`evaluate_masks` for one bit over many assignments."""
    return int.from_bytes(np.packbits(flags, bitorder="little").tobytes(), "little")


def unpack_mask(mask: int, n: int) -> np.ndarray:
    """The boolean array of the low ``n`` bits of ``mask`` (element k is bit k): the inverse
    of :func:`pack_mask`."""
    raw = np.frombuffer(mask.to_bytes((n + 7) // 8, "little"), dtype=np.uint8)
    return np.unpackbits(raw, bitorder="little", count=n).astype(bool)


def _walk(formulas: Sequence[Formula], masks: Mapping[str, int], full: int) -> list[int]:
    """:func:`evaluate_masks` by walking the DAG (no compilation)."""
    memo: dict[Formula, int] = {}
    for node in _topological(formulas):
        op = node.op
        if op == "const":
            memo[node] = full if node.value else 0
        elif op == "var":
            memo[node] = masks[node.name]  # type: ignore[index]
        elif op == "not":
            memo[node] = full ^ memo[node.args[0]]
        elif op == "and":
            memo[node] = memo[node.args[0]] & memo[node.args[1]]
        elif op == "or":
            memo[node] = memo[node.args[0]] | memo[node.args[1]]
        else:
            memo[node] = memo[node.args[0]] ^ memo[node.args[1]]
    return [memo[f] for f in formulas]


@functools.lru_cache(maxsize=512)
def _pattern(i: int, m: int) -> int:
    """The mask over the 2^m assignments of m bits in which bit i is true (assignment k
    gives bit i the value of bit i of k)."""
    block = 1 << i
    period = block << 1
    unit = ((1 << block) - 1) << block
    reps = (1 << m) // period
    return unit * (((1 << (period * reps)) - 1) // ((1 << period) - 1))


_SUPPORT: dict[Formula, frozenset[str]] = {}


def support(clauses: Sequence[Formula]) -> frozenset[str]:
    """The bits the conjunction ``clauses`` mentions (cached per formula)."""
    out: set[str] = set()
    for c in clauses:
        got = _SUPPORT.get(c)
        if got is None:
            got = _SUPPORT[c] = variables_of(c)
        out |= got
    return frozenset(out)


def _cached(key: tuple, compute: Callable[[], int]) -> int:
    """``_COUNTS[key]``, computed by ``compute()`` and stored on a miss (the cache is emptied
    when it reaches :data:`_COUNTS_LIMIT` entries)."""
    got = _COUNTS.get(key)
    if got is None:
        if len(_COUNTS) >= _COUNTS_LIMIT:
            _COUNTS.clear()
        got = _COUNTS[key] = compute()
    return got


def count_models(clauses: Clauses, bits: Sequence[str], direct: int = 14) -> int:
    """The number of valuations of ``bits`` satisfying the conjunction ``clauses`` (which
    mentions no other bits).

    Unit propagation first: conjunctions among the clauses are split into their conjuncts,
    and a conjunct that is a literal (``b`` or ``! b``) fixes its bit, which is restricted
    away from the rest (a bit fixed both ways gives 0). The clauses left are split into
    components that share no bits (union-find over each clause's bits); the count is the
    product of the components' counts, times 2 for each unmentioned bit. A component with at
    most ``direct`` bits is counted bit-parallel over its 2^direct valuations; a larger one is
    split (DPLL) on its first bit.
    """
    if clauses is None:
        return 0
    if not clauses:
        return 1 << len(bits)
    return _cached((clauses, tuple(bits), direct), lambda: _count_models(clauses, bits, direct))


#: count_models's results by (clauses, bits, direct). The residuals are hash-consed, so states
#: whose restricted ENV_TRANS share a component (or a DPLL sub-problem) count it once. The
#: key holds the formulas, so their identities stay valid while cached.
_COUNTS: dict[tuple, int] = {}
_COUNTS_LIMIT = 200000


def _units(clauses: tuple[Formula, ...]) -> tuple[dict[str, bool] | None, tuple[Formula, ...]]:
    """The literals among the conjuncts of ``clauses`` (top-level ``&`` split) as bit ->
    value, or None if some bit is required both ways; and the conjuncts that are not
    literals."""
    fixed: dict[str, bool] = {}
    others: list[Formula] = []
    stack = list(reversed(clauses))
    while stack:
        c = stack.pop()
        if c.op == "and":
            stack.extend(reversed(c.args))
            continue
        if c.op == "var":
            name, value = c.name, True
        elif c.op == "not" and c.args[0].op == "var":
            name, value = c.args[0].name, False
        else:
            others.append(c)
            continue
        if fixed.setdefault(name, value) != value:  # type: ignore[arg-type]
            return None, ()
    return fixed, tuple(others)


def _count_models(clauses: tuple[Formula, ...], bits: Sequence[str], direct: int) -> int:
    """:func:`count_models` without the cache (``clauses`` not None, not empty)."""
    fixed, others = _units(clauses)
    if fixed is None:
        return 0
    if fixed:
        if not fixed.keys() <= set(bits):
            raise ValueError(f"formula mentions bits outside the moves: {sorted(fixed.keys() - set(bits))[:5]}")
        return count_models(restrict_all(others, fixed), [b for b in bits if b not in fixed], direct)
    position = {b: i for i, b in enumerate(bits)}
    parent: dict[str, str] = {}

    def find(x: str) -> str:
        while parent[x] != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x

    supports = []
    for c in clauses:
        sup = support([c])
        if not sup <= position.keys():
            raise ValueError(f"formula mentions bits outside the moves: {sorted(sup - position.keys())[:5]}")
        supports.append(sup)
        names = sorted(sup)
        for b in names:
            parent.setdefault(b, b)
        for b in names[1:]:
            ra, rb = find(names[0]), find(b)
            if ra != rb:
                parent[rb] = ra
    components: dict[str, list[Formula]] = {}
    for c, sup in zip(clauses, supports):
        if sup:
            components.setdefault(find(next(iter(sup))), []).append(c)
        elif c is FALSE:
            return 0
    total = 1
    for root, members in sorted(components.items()):
        comp_bits = sorted((b for b in parent if find(b) == root), key=position.__getitem__)
        total *= _count_component(tuple(members), comp_bits, direct)
        if total == 0:
            return 0
    return total << (len(bits) - len(parent))


def _count_component(clauses: tuple[Formula, ...], bits: list[str], direct: int) -> int:
    """The models over ``bits`` of one connected component ``clauses`` (cached like
    :func:`count_models`: many states' residuals share a component)."""
    return _cached(("component", clauses, tuple(bits), direct),
                   lambda: _count_component_uncached(clauses, bits, direct))


def _count_component_uncached(clauses: tuple[Formula, ...], bits: list[str], direct: int) -> int:
    if len(bits) <= direct:
        m = len(bits)
        full = (1 << (1 << m)) - 1
        masks = {b: _pattern(i, m) for i, b in enumerate(bits)}
        result = full
        for mask in evaluate_masks(clauses, masks, full):
            result &= mask
        return bin(result).count("1")
    b, rest = bits[0], bits[1:]
    return sum(count_models(restrict_all(clauses, {b: v}), rest, direct) for v in (False, True))
