"""Lowering a :class:`~compiler.structured.StructuredSpec` to SLUGS's ``.slugsin`` (contract C3).

Conventions (SLUGS's structuredslugs compiler, documented in its ``doc/input_formats.md``):

- A Boolean variable is one bit of the same name. An integer ``x:lo...hi`` is stored as the
  little-endian bits of ``x - lo``, named ``x@0.lo.hi``, ``x@1``, ..., as few as write
  ``hi - lo`` in binary (none when ``lo == hi``).
- When ``hi - lo + 1`` is not a power of two, the range bound ``x - lo <= hi - lo`` is added
  to the owner's INIT section (``[ENV_INIT]`` for an input, ``[SYS_INIT]`` for an output)
  and its primed form to the owner's TRANS section, after the user's clauses.
- Arithmetic is exact: ``+`` widens by a carry bit, comparisons compare integers of any
  width, so ``x' = x + 1`` is false when ``x = hi`` rather than wrapping (SLUGS's compiler
  keeps the final carry the same way). SLUGS rejects ``-``; here it is exact integer
  subtraction, lowered by moving terms across the comparison so that both sides are
  sums of non-negative bit vectors (the same integer semantics, negative bounds allowed).

Each formula line becomes one slugsin formula. It is built as a hash-consed DAG with
constant folding; every sub-circuit the printed formula would otherwise repeat (carry
chains, sum bits, repeated comparisons) becomes an entry of one ``$ N ... ? i`` memo
buffer per line, so the text stays linear in the circuit size. Output is deterministic.
"""

from __future__ import annotations

from compiler.diagnostics import Diagnostic, SpecError
from compiler.symbols import make_symbols
from compiler.structured import (
    SECTIONS,
    FormulaError,
    Scope,
    StructuredSpec,
    Variable,
    deep_call,
    parse_formula,
    parsed_trees,
)

FALSE = 0
TRUE = 1


class Circuit:
    """A hash-consed Boolean circuit for one formula line.

    Nodes are small integers (children always smaller than parents, so ascending ids are
    a topological order); 0 is FALSE, 1 is TRUE. ``op[n]`` is ``"v"`` (a bit, ``a[n]`` its
    name), ``"!"``, ``"&"``, ``"|"`` or ``"^"``; constructors fold constants and trivial
    identities (x & x, x ^ !x, !!x, ...).
    """

    __slots__ = ("op", "a", "b", "table", "opaque", "plain")

    #: Largest comparison circuit (inner nodes) printed from a cache.
    OPAQUE_LIMIT = 256

    def __init__(self) -> None:
        self.op: list[str] = ["c", "c"]
        self.a: list = [0, 1]
        self.b: list = [0, 0]
        self.table: dict = {}
        self.opaque: dict[int, frozenset] = {}
        self.plain: dict[int, str] = {}

    def _node(self, op: str, a, b=0) -> int:
        key = (op, a, b)
        n = self.table.get(key)
        if n is None:
            n = len(self.op)
            self.op.append(op)
            self.a.append(a)
            self.b.append(b)
            self.table[key] = n
        return n

    def var(self, name: str) -> int:
        return self._node("v", name)

    def neg(self, x: int) -> int:
        if x < 2:
            return 1 - x
        if self.op[x] == "!":
            return self.a[x]
        return self._node("!", x)

    def _complement(self, x: int, y: int) -> bool:
        op = self.op
        return (op[x] == "!" and self.a[x] == y) or (op[y] == "!" and self.a[y] == x)

    def conj(self, x: int, y: int) -> int:
        if x == FALSE or y == FALSE:
            return FALSE
        if x == TRUE or x == y:
            return y
        if y == TRUE:
            return x
        if self._complement(x, y):
            return FALSE
        return self._node("&", x, y)

    def disj(self, x: int, y: int) -> int:
        if x == TRUE or y == TRUE:
            return TRUE
        if x == FALSE or x == y:
            return y
        if y == FALSE:
            return x
        if self._complement(x, y):
            return TRUE
        return self._node("|", x, y)

    def xor(self, x: int, y: int) -> int:
        # Negations move out of xor (!x ^ y = !(x ^ y)) so that they can cancel.
        if x > 1 and self.op[x] == "!":
            return self.neg(self.xor(self.a[x], y))
        if y > 1 and self.op[y] == "!":
            return self.neg(self.xor(x, self.a[y]))
        if x == FALSE:
            return y
        if y == FALSE:
            return x
        if x == TRUE:
            return self.neg(y)
        if y == TRUE:
            return self.neg(x)
        if x == y:
            return FALSE
        if self._complement(x, y):
            return TRUE
        return self._node("^", x, y)

    # -- bit vectors (lists of nodes, least significant bit first) ---------------------

    @staticmethod
    def constant(value: int) -> list[int]:
        """The bits of a non-negative integer (no bits for 0)."""
        assert value >= 0
        bits = []
        while value:
            bits.append(TRUE if value & 1 else FALSE)
            value >>= 1
        return bits

    def add(self, xs: list[int], ys: list[int], bound: int | None = None) -> list[int]:
        """Ripple-carry sum, exact (no overflow): as wide as ``bound`` needs when the
        caller knows the sum never exceeds ``bound`` (higher bits are then provably 0),
        else one bit wider than the wider operand."""
        if not xs:
            return ys
        if not ys:
            return xs
        n = max(len(xs), len(ys))
        width = n + 1 if bound is None else bound.bit_length()
        out = []
        carry = FALSE
        for i in range(width):
            x = xs[i] if i < len(xs) else FALSE
            y = ys[i] if i < len(ys) else FALSE
            half = self.xor(x, y)
            out.append(self.xor(half, carry))
            if i + 1 < width:
                carry = self.disj(self.conj(x, y), self.conj(carry, half))
        while out and out[-1] == FALSE:
            out.pop()
        return out

    def equal(self, xs: list[int], ys: list[int]) -> int:
        """xs == ys as unsigned integers of any widths."""
        n = max(len(xs), len(ys))
        result = TRUE
        for i in range(n - 1, -1, -1):
            x = xs[i] if i < len(xs) else FALSE
            y = ys[i] if i < len(ys) else FALSE
            result = self.conj(result, self.neg(self.xor(x, y)))
            if result == FALSE:
                return FALSE
        return result

    def less(self, xs: list[int], ys: list[int], strict: bool) -> int:
        """xs < ys (strict) or xs <= ys, unsigned: from the least significant bit,
        r := (!x & y) | ((!x | y) & r), starting from r = FALSE (<) or TRUE (<=)."""
        n = max(len(xs), len(ys))
        r = FALSE if strict else TRUE
        for i in range(n):
            x = xs[i] if i < len(xs) else FALSE
            y = ys[i] if i < len(ys) else FALSE
            nx = self.neg(x)
            r = self.disj(self.conj(nx, y), self.conj(self.disj(nx, y), r))
        return r

    # -- printing -------------------------------------------------------------------------

    def mark_opaque(self, n: int) -> None:
        """Remember ``n`` (a comparison's result) as an opaque unit when its sub-circuit
        is tree-shaped (no inner node reachable twice; literals may repeat) and small:
        :meth:`emit` then prints it from a cache unless the line shares its insides."""
        op, a, b = self.op, self.a, self.b
        if n > 1 and op[n] == "!":
            n = a[n]
        if n < 2 or op[n] == "v" or n in self.opaque:
            return
        inner = {n}
        stack = [n]
        while stack:
            m = stack.pop()
            for c in (a[m], b[m]):
                if c < 2:
                    continue
                if op[c] == "!":
                    c = a[c]
                if op[c] == "v":
                    continue
                if c in inner or len(inner) >= self.OPAQUE_LIMIT:
                    return  # shared inside (it needs a memo buffer), or too big to bother
                inner.add(c)
                stack.append(c)
        self.opaque[n] = frozenset(inner)

    def emit(self, root: int) -> str:
        """The slugsin prefix text of ``root``: sub-circuits that would be printed more
        than once become entries of a ``$ N`` memo buffer (referenced as ``? i``), in
        ascending node order; the buffer's last entry is the formula itself."""
        if root < 2:
            return str(root)
        # Fast path: opaque units (see mark_opaque) are not entered, which gives the same
        # counts as the full walk whenever no two of them (nor the rest) share an inner
        # node; otherwise walk everything.
        result = self._emit(root, True)
        return result if result is not None else self._emit(root, False)

    def _emit(self, root: int, use_opaque: bool) -> str | None:
        op, a, b = self.op, self.a, self.b
        opaque = self.opaque if use_opaque else {}
        # How often each node would be printed, counting a shared parent once: every
        # edge from a distinct parent counts 1, and a negation is transparent (its edges
        # count for the negated node, since "! x" is never worth a buffer entry).
        # The nodes reached are ``start`` and the keys of ``count`` (``start`` is nobody's
        # child: children have smaller ids); the two children are unrolled for speed.
        count: dict[int, int] = {}
        start = a[root] if op[root] == "!" else root
        stack = [start]
        units = []
        while stack:
            n = stack.pop()
            if op[n] == "v":
                continue
            if n in opaque:
                units.append(n)
                continue
            c = a[n]
            if c > 1:
                if op[c] == "!":
                    c = a[c]
                if c in count:
                    count[c] += 1
                else:
                    count[c] = 1
                    stack.append(c)
            c = b[n]
            if c > 1:
                if op[c] == "!":
                    c = a[c]
                if c in count:
                    count[c] += 1
                else:
                    count[c] = 1
                    stack.append(c)
        if units:
            # Inner nodes of the units must be disjoint from each other and from the rest.
            taken = set(count)
            taken.add(start)
            taken.difference_update(units)
            for u in units:
                inner = opaque[u]
                if not taken.isdisjoint(inner.difference((u,))):
                    return None
                taken |= inner
        shared = [n for n, k in count.items() if k > 1 and op[n] != "v"]
        index: dict[int, int] = {}
        entries = []
        for n in sorted(shared):
            entries.append(self._plain(n) if n in opaque else self._text(n, index, opaque))
            index[n] = len(index)
        body = self._text(root, index, opaque)
        if not entries:
            return body
        entries.append(body)
        return f"$ {len(entries)} " + " ".join(entries)

    def _plain(self, n: int) -> str:
        """The fully expanded text of an opaque unit (cached)."""
        text = self.plain.get(n)
        if text is None:
            text = self.plain[n] = self._text(n, {}, {})
        return text

    def _text(self, n: int, index: dict[int, int], opaque) -> str:
        op, a, b = self.op, self.a, self.b
        out = []
        append = out.append
        stack = [n]
        first = True
        while stack:
            m = stack.pop()
            if m < 2:
                append("1" if m else "0")
                continue
            if not first:
                if m in index:
                    append(f"? {index[m]}")
                    continue
                if m in opaque:
                    append(self._plain(m))
                    continue
            first = False
            o = op[m]
            if o == "v":
                append(a[m])
            elif o == "!":
                append("!")
                stack.append(a[m])
            else:
                append(o)
                stack.append(b[m])
                stack.append(a[m])
        return " ".join(out)


# ---------------------------------------------------------------------------------------
# From syntax trees to circuits
# ---------------------------------------------------------------------------------------

def _bits_of(circuit: Circuit, var: Variable, primed: bool) -> list[int]:
    suffix = "'" if primed else ""
    return [circuit.var(b + suffix) for b in var.bits]


def _linear(node, sign: int, pos: list, neg: list, const: list) -> None:
    """Collect the integer expression ``node`` (times ``sign``) as variable occurrences
    (their bit vectors hold ``value - lo``) plus a constant."""
    stack = [(node, sign)]
    while stack:
        n, s = stack.pop()
        tag = n[0]
        if tag == "n":
            const[0] += s * n[1]
        elif tag == "i":
            var = n[1]
            (pos if s > 0 else neg).append((var, n[2]))
            const[0] += s * var.lo
        elif tag == "+":
            stack.append((n[2], s))
            stack.append((n[1], s))
        elif tag == "-":
            stack.append((n[2], -s))
            stack.append((n[1], s))
        elif tag == "neg":
            stack.append((n[1], -s))
        else:  # pragma: no cover - the parser checked the types
            raise AssertionError(f"not an integer expression: {n!r}")


def _comparison(circuit: Circuit, op: str, left, right) -> int:
    """Lower ``left op right`` exactly: left - right = sum(pos) + k - sum(neg), so the
    comparison is sum(pos) + max(k, 0) op sum(neg) + max(-k, 0) over naturals."""
    pos: list = []
    neg: list = []
    const = [0]
    _linear(left, 1, pos, neg, const)
    _linear(right, -1, pos, neg, const)
    # x - x cancels: drop occurrences present on both sides (keeping source order).
    if pos and neg:
        remaining = list(neg)
        kept = []
        for occ in pos:
            for j, other in enumerate(remaining):
                if other[0] is occ[0] and other[1] == occ[1]:
                    del remaining[j]
                    break
            else:
                kept.append(occ)
        pos, neg = kept, remaining
    k = const[0]
    # Each side is a sum of bit vectors; its bound is the sum of their largest bit
    # patterns (2**width - 1, not hi - lo: out-of-range patterns keep their arithmetic
    # meaning, as in SLUGS), which fixes how wide each partial sum needs to be.
    lhs: list[int] = []
    lmax = 0
    for var, primed in pos:
        lmax += (1 << var.width) - 1
        lhs = circuit.add(lhs, _bits_of(circuit, var, primed), lmax)
    rhs: list[int] = []
    rmax = 0
    for var, primed in neg:
        rmax += (1 << var.width) - 1
        rhs = circuit.add(rhs, _bits_of(circuit, var, primed), rmax)
    if k > 0:
        lhs = circuit.add(lhs, circuit.constant(k), lmax + k)
    elif k < 0:
        rhs = circuit.add(rhs, circuit.constant(-k), rmax - k)
    if op == "=":
        return circuit.equal(lhs, rhs)
    if op == "!=":
        return circuit.neg(circuit.equal(lhs, rhs))
    if op == "<":
        return circuit.less(lhs, rhs, True)
    if op == "<=":
        return circuit.less(lhs, rhs, False)
    if op == ">":
        return circuit.less(rhs, lhs, True)
    return circuit.less(rhs, lhs, False)  # >=


def lower_formula(circuit: Circuit, node, cache: dict | None = None) -> int:
    """The circuit node of a Boolean syntax tree (see :mod:`compiler.structured`).

    ``cache`` (optional) maps comparison trees already lowered into ``circuit`` to their
    nodes, so a comparison repeated across the lines of a spec is built once.
    """
    tag = node[0]
    if tag == "b":
        return circuit.var(node[1] + "'" if node[2] else node[1])
    if tag == "c":
        return TRUE if node[1] else FALSE
    if tag == "!":
        return circuit.neg(lower_formula(circuit, node[1], cache))
    if tag == "&":
        r = TRUE
        for part in node[1]:
            r = circuit.conj(r, lower_formula(circuit, part, cache))
        return r
    if tag == "|":
        r = FALSE
        for part in node[1]:
            r = circuit.disj(r, lower_formula(circuit, part, cache))
        return r
    if tag == "^":
        r = FALSE
        for part in node[1]:
            r = circuit.xor(r, lower_formula(circuit, part, cache))
        return r
    if tag == "->":
        return circuit.disj(circuit.neg(lower_formula(circuit, node[1], cache)),
                            lower_formula(circuit, node[2], cache))
    if tag == "<->":
        return circuit.neg(circuit.xor(lower_formula(circuit, node[1], cache),
                                       lower_formula(circuit, node[2], cache)))
    if tag == "cmp":
        if cache is None:
            return _comparison(circuit, node[1], node[2], node[3])
        n = cache.get(node)
        if n is None:
            n = cache[node] = _comparison(circuit, node[1], node[2], node[3])
            circuit.mark_opaque(n)
        return n
    raise AssertionError(f"not a formula: {node!r}")  # pragma: no cover


def range_limit(var: Variable, primed: bool) -> str:
    """The slugsin text of ``value - lo <= hi - lo`` over ``var``'s bits."""
    circuit = Circuit()
    bits = _bits_of(circuit, var, primed)
    return circuit.emit(circuit.less(bits, circuit.constant(var.hi - var.lo), False))


def _locate(origin, offset: int, text: str, message: str, fallback: str) -> Diagnostic:
    if origin is None:
        return Diagnostic(fallback, 1, 1, f"{message} (in the generated clause `{text}`)")
    path, line, col = origin
    if path.endswith((".structuredslugs", ".structureslugs")) or path.startswith("<"):
        return Diagnostic(path, line, col + offset, message)
    return Diagnostic(path, line, col, f"{message} (in the generated structuredslugs clause `{text}`, "
                                       f"column {offset + 1})")


def lower(spec: StructuredSpec) -> tuple[str, dict]:
    """Translate ``spec`` to slugsin (rules in the module docstring).

    Returns ``(slugsin_text, symbols)`` where ``symbols`` is the symbol table of contract
    C3 (see :mod:`compiler.symbols`). Raises :class:`SpecError` (every bad clause, located
    at its origin) when a clause does not parse or type-check.
    """
    diags: list[Diagnostic] = []
    seen: set[str] = set()
    for v in spec.inputs + spec.outputs:
        if v.name in seen:
            diags.append(Diagnostic(f"<{spec.name}>", 1, 1, f"variable '{v.name}' is declared twice"))
        seen.add(v.name)
    scope = Scope(spec.inputs, spec.outputs)
    trees = parsed_trees(spec)
    circuit = Circuit()
    cache: dict = {}
    out: list[str] = []
    out.append("[INPUT]")
    out.extend(b for v in spec.inputs for b in v.bits)
    out.append("")
    out.append("[OUTPUT]")
    out.extend(b for v in spec.outputs for b in v.bits)
    out.append("")
    for sec in SECTIONS:
        out.append(f"[{sec}]")
        for clause in spec.section(sec):
            node = trees.get((sec, clause.text))
            if node is None:
                try:
                    node = parse_formula(clause.text, scope, sec)
                except FormulaError as err:
                    diags.append(_locate(clause.origin, err.offset, clause.text, err.message, f"<{spec.name}>"))
                    continue
            try:
                out.append(deep_call(lambda: circuit.emit(lower_formula(circuit, node, cache))))
            except FormulaError as err:
                diags.append(_locate(clause.origin, err.offset, clause.text, err.message, f"<{spec.name}>"))
        kind = sec.split("_")[1]
        if kind in ("INIT", "TRANS"):
            group = spec.inputs if sec.startswith("ENV") else spec.outputs
            for v in group:
                if v.needs_limit:
                    primed = kind == "TRANS"
                    shown = v.name + ("'" if primed else "")
                    out.append(f"# range of {shown}: {v.lo}...{v.hi}")
                    out.append(range_limit(v, primed))
        out.append("")
    if diags:
        raise SpecError(diags)
    text = "\n".join(out)
    return text, make_symbols(spec, text)
