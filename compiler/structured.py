"""The structuredslugs level: a typed, in-memory SLUGS structuredslugs specification.

Contract C3 (``/work/coord/CONTRACTS.md``): the frontend produces a :class:`StructuredSpec`
from a ``.ltl`` file; the backend lowers it to ``.slugsin`` (:mod:`compiler.lowering`).
A ``StructuredSpec`` is also read directly from SLUGS's own ``.structuredslugs`` text
(:func:`parse_structuredslugs`) and written back (:func:`render_structuredslugs`).

The format (documented in SLUGS's README, section "structuredslugs"): sections headed
``[INPUT]``, ``[OUTPUT]``, ``[ENV_INIT]``, ``[SYS_INIT]``, ``[ENV_TRANS]``, ``[SYS_TRANS]``,
``[ENV_LIVENESS]``, ``[SYS_LIVENESS]``; variable lines ``name`` (a bool) or ``name:lo...hi``
(a bounded integer); one formula per line elsewhere; ``#`` starts a comment.
"""

from __future__ import annotations

import re
import sys
from dataclasses import dataclass, field, replace

from compiler.diagnostics import Diagnostic, SpecError
from gaitkeeper.errors import GaitkeeperError

#: The eight formula sections, in the order SLUGS's slugsin lists them.
SECTIONS: tuple[str, ...] = (
    "ENV_INIT", "SYS_INIT", "ENV_TRANS", "SYS_TRANS", "ENV_LIVENESS", "SYS_LIVENESS",
)
#: The two declaration sections.
DECLARATIONS: tuple[str, ...] = ("INPUT", "OUTPUT")

#: Attribute of :class:`StructuredSpec` holding each section's clauses.
SECTION_FIELD: dict[str, str] = {s: s.lower() for s in SECTIONS}


@dataclass(frozen=True)
class Variable:
    """One declared variable.

    ``kind`` is ``"bool"`` or ``"int"``; for ints ``lo <= hi`` are the inclusive bounds
    (bools carry ``lo=0, hi=1``). ``value_names`` maps integer values to display names
    (enumeration values, map cells such as ``"r2c3"``); it is passed through to the
    symbol table and does not affect the lowering.
    """

    name: str
    kind: str = "bool"
    lo: int = 0
    hi: int = 1
    value_names: dict[int, str] = field(default_factory=dict, hash=False, compare=True)

    def __post_init__(self) -> None:
        if self.kind not in ("bool", "int"):
            raise ValueError(f"variable {self.name!r}: kind must be 'bool' or 'int', not {self.kind!r}")
        if self.kind == "int" and self.lo > self.hi:
            raise ValueError(f"variable {self.name!r}: empty range {self.lo}...{self.hi}")

    @property
    def width(self) -> int:
        """Number of slugsin bits: 1 for a bool, else the bits needed to write ``hi - lo``
        in binary (SLUGS's convention: the least n with ``2**n > hi - lo``, so a
        one-value range ``x:5...5`` has no bits at all)."""
        if self.kind == "bool":
            return 1
        return (self.hi - self.lo).bit_length()

    @property
    def bits(self) -> tuple[str, ...]:
        """The slugsin bit names, least significant first: ``x@0.lo.hi``, ``x@1``, ... for
        an int (SLUGS's naming, doc/input_formats.md), ``(name,)`` for a bool."""
        if self.kind == "bool":
            return (self.name,)
        return tuple(f"{self.name}@0.{self.lo}.{self.hi}" if i == 0 else f"{self.name}@{i}"
                     for i in range(self.width))

    @property
    def needs_limit(self) -> bool:
        """Whether SLUGS adds range constraints: an int whose ``hi - lo + 1`` values are not
        exactly the ``2**width`` bit patterns."""
        return self.kind == "int" and (1 << self.width) != self.hi - self.lo + 1


@dataclass(frozen=True)
class Clause:
    """One structuredslugs formula line (infix or prefix syntax) and where it came from.

    ``origin`` is ``(path, line, column)`` of the source construct (a ``.ltl`` clause or a
    ``.structuredslugs`` line), used to locate errors found later; ``None`` if generated.
    """

    text: str
    origin: tuple[str, int, int] | None = None


@dataclass
class StructuredSpec:
    """A whole structuredslugs specification (C3).

    ``inputs`` are environment-owned variables, ``outputs`` system-owned, each in
    declaration order. The six clause lists are conjoined (init, trans) or are the list
    of liveness goals (liveness; an empty list means the single goal TRUE, as in SLUGS).
    """

    name: str = "spec"
    inputs: list[Variable] = field(default_factory=list)
    outputs: list[Variable] = field(default_factory=list)
    env_init: list[Clause] = field(default_factory=list)
    sys_init: list[Clause] = field(default_factory=list)
    env_trans: list[Clause] = field(default_factory=list)
    sys_trans: list[Clause] = field(default_factory=list)
    env_liveness: list[Clause] = field(default_factory=list)
    sys_liveness: list[Clause] = field(default_factory=list)

    def section(self, name: str) -> list[Clause]:
        """The clause list of section ``name`` (e.g. ``"SYS_TRANS"``)."""
        return getattr(self, SECTION_FIELD[name])

    def variables(self) -> list[tuple[str, Variable]]:
        """All variables as ``(owner, variable)``, owner ``"input"`` or ``"output"``, inputs first."""
        return [("input", v) for v in self.inputs] + [("output", v) for v in self.outputs]


# ---------------------------------------------------------------------------------------
# Formula syntax trees
#
# A parsed formula is a tree of tuples (cheap to build and to walk):
#   Boolean:  ("b", bit, primed)         a Boolean variable, or one bit of an int, by name
#             ("c", value)               TRUE / FALSE
#             ("!", f)  ("->", f, g)  ("<->", f, g)
#             ("&", (f1, f2, ...))  ("|", (...))  ("^", (...))   chains, left to right
#             ("cmp", op, e1, e2)        op in = != < <= > >=
#   Integer:  ("i", variable, primed)    an integer variable (value = bits + lo)
#             ("n", value)               a literal
#             ("+", e1, e2)  ("-", e1, e2)  ("neg", e)
# ---------------------------------------------------------------------------------------

BOOL_TAGS = frozenset({"b", "c", "!", "->", "<->", "&", "|", "^", "cmp"})
INT_TAGS = frozenset({"i", "n", "+", "-", "neg"})
COMPARATORS = ("=", "!=", "<", "<=", ">", ">=")
_COMPARATOR_SET = frozenset(COMPARATORS)
_ARITH_OR_CMP = frozenset(COMPARATORS + ("+", "-", "*", "/"))

#: Words SLUGS's structuredslugs tokenizer reserves (temporal operators and constants).
RESERVED = frozenset({"TRUE", "FALSE", "X", "F", "G", "U", "W", "next"})

# Which variables each section may mention (as in the slugsin rules of contract C2):
# (inputs, outputs, primed inputs, primed outputs).
SECTION_RULES: dict[str, tuple[bool, bool, bool, bool]] = {
    "ENV_INIT": (True, False, False, False),
    "SYS_INIT": (True, True, False, False),
    "ENV_TRANS": (True, True, True, False),
    "SYS_TRANS": (True, True, True, True),
    "ENV_LIVENESS": (True, True, True, True),
    "SYS_LIVENESS": (True, True, True, True),
}
_RULE_TEXT = {
    "ENV_INIT": "only unprimed input variables",
    "SYS_INIT": "only unprimed variables",
    "ENV_TRANS": "unprimed variables and primed input variables only",
}

_FAST_TOKEN_RE = re.compile(
    r"(\s*)(?:([0-9]+)|([A-Za-z_.][A-Za-z0-9_.@]*'?)"
    r"|(<-->|<->|-->|->|<=|>=|!=|&&|\|\||/\\|\\/|[!~&|^=<>+\-*/()])|(\S))"
)
_OP_ALIASES = {"~": "!", "&&": "&", "/\\": "&", "||": "|", "\\/": "|", "-->": "->", "<-->": "<->"}
# Binary logic operators by binding strength (SLUGS's grammar.wi: & binds tightest, then
# |, ^, ->, <->; all left-associative).
_LOGIC_LEVELS = ("<->", "->", "^", "|", "&")
_LOGIC_PREC = {op: i for i, op in enumerate(_LOGIC_LEVELS)}
_NARY = frozenset({"&", "|", "^"})

_DECL_RE = re.compile(r"^([A-Za-z_.][A-Za-z0-9_.]*)\s*(?::\s*([+-]?[0-9]+)\s*\.\.\.\s*([+-]?[0-9]+))?$")
_VALUES_RE = re.compile(r"^##\s*values\s+([A-Za-z_.][A-Za-z0-9_.]*)\s*:(.*)$")


class FormulaError(GaitkeeperError):
    """A problem in one formula line: ``offset`` is the 0-based character position."""

    def __init__(self, offset: int, message: str):
        super().__init__(message)
        self.offset = offset
        self.message = message


class Scope:
    """The names a formula may use: variables of a spec, and the bit names of its ints
    (SLUGS lets formulas mention ``x@1`` directly). Built once per spec."""

    def __init__(self, inputs: list[Variable], outputs: list[Variable]):
        self.vars: dict[str, tuple[Variable, str]] = {}
        self.bits: dict[str, str] = {}  # bit name -> owner
        self.bit_of: dict[str, tuple[Variable, int]] = {}  # bit name -> (int variable, index)
        for owner, group in (("input", inputs), ("output", outputs)):
            for v in group:
                self.vars[v.name] = (v, owner)
                if v.kind == "int":
                    for i, b in enumerate(v.bits):
                        self.bits[b] = owner
                        self.bit_of[b] = (v, i)

    def owner_of_bit(self, name: str) -> str | None:
        """Owner of a Boolean atom name (a bool variable or an int's bit), else None."""
        entry = self.vars.get(name)
        if entry is not None:
            return entry[1] if entry[0].kind == "bool" else None
        return self.bits.get(name)


def _check_use(scope_owner: str, primed: bool, section: str, name: str, offset: int) -> None:
    rule = SECTION_RULES[section]
    allowed = rule[(2 if primed else 0) + (0 if scope_owner == "input" else 1)]
    if not allowed:
        what = ("primed " if primed else "") + scope_owner + " variable"
        shown = name + ("'" if primed else "")
        raise FormulaError(offset, f"{what} '{shown}' cannot be used in [{section}], "
                                   f"which may mention {_RULE_TEXT[section]}")


class _InfixParser:
    """Precedence-climbing parser for one infix structuredslugs formula line.

    Grammar (SLUGS's grammar.wi, as documented in its doc/input_formats.md):
    ``<->`` < ``->`` < ``^`` < ``|`` < ``&`` (loosest to tightest, left-associative), then
    the unary ``!``/``~`` and ``X``/``next`` (prime the operand), then one comparison
    ``e1 op e2`` between integer expressions, then ``+``/``-`` (left-associative), unary
    minus, and atoms: numerals, variables (``x`` or ``x'``), ``TRUE``, ``FALSE``,
    parenthesised formulas or expressions. Types are checked while parsing.
    """

    __slots__ = ("toks", "pos", "scope", "section", "primed", "base")

    def __init__(self, text: str, scope: Scope, section: str, base_col: int = 1):
        self.base = base_col
        toks = []
        append = toks.append
        pos = 0
        # One findall (fast) with the blanks before each token as the first group, so the
        # offsets follow from the lengths.
        for blank, num, ident, op, bad in _FAST_TOKEN_RE.findall(text):
            pos += len(blank)
            if ident:
                append(("kw" if ident in RESERVED else "id", ident, pos))
                pos += len(ident)
            elif op:
                append(("op", _OP_ALIASES.get(op, op), pos))
                pos += len(op)
            elif num:
                append(("num", num, pos))
                pos += len(num)
            else:
                if bad == "#":
                    break  # a trailing comment
                raise FormulaError(pos, f"unexpected character {bad!r}")
        toks.append(("end", "", len(text.rstrip())))
        self.toks = toks
        self.pos = 0
        self.scope = scope
        self.section = section
        self.primed = False

    def parse(self):
        node, off = self.formula(0)
        kind, val, o = self.toks[self.pos]
        if kind != "end":
            if val == ")":
                raise FormulaError(o, "unmatched ')'")
            raise FormulaError(o, f"unexpected {self._describe(kind, val)} after a complete formula")
        if node[0] not in BOOL_TAGS:
            raise FormulaError(off, "this line is an integer expression, not a formula "
                                    "(compare it with = != < <= > >=)")
        return node

    @staticmethod
    def _describe(kind: str, val: str) -> str:
        if kind == "end":
            return "end of line"
        if kind == "num":
            return f"number {val}"
        if kind in ("id", "kw"):
            return f"'{val}'"
        return f"'{val}'"

    def _expect_bool(self, node, off: int, op: str):
        if node[0] not in BOOL_TAGS:
            raise FormulaError(off, f"operand of '{op}' is an integer expression, not a formula")

    def formula(self, min_level: int):
        """Binary logic operators of level >= min_level (precedence climbing)."""
        left, loff = self.unary()
        toks = self.toks
        while True:
            kind, op, ooff = toks[self.pos]
            if kind != "op":
                return left, loff
            level = _LOGIC_PREC.get(op)
            if level is None or level < min_level:
                if op in ("U", "W"):
                    raise FormulaError(ooff, f"temporal operator '{op}' is not allowed in GR(1) sections")
                return left, loff
            self._expect_bool(left, loff, op)
            if op in _NARY:
                parts = [left]
                while toks[self.pos][0] == "op" and toks[self.pos][1] == op:
                    self.pos += 1
                    right, roff = self.formula(level + 1)
                    self._expect_bool(right, roff, op)
                    parts.append(right)
                left = (op, tuple(parts))
            else:
                self.pos += 1
                right, roff = self.formula(level + 1)
                self._expect_bool(right, roff, op)
                left = (op, left, right)

    def unary(self):
        kind, val, off = self.toks[self.pos]
        if kind == "op" and val == "!":
            self.pos += 1
            node, noff = self.unary()
            self._expect_bool(node, noff, "!")
            return ("!", node), off
        if kind == "kw" and val in ("X", "next"):
            if self.primed:
                raise FormulaError(off, f"nested '{val}': a formula can look only one step ahead")
            self.pos += 1
            self.primed = True
            try:
                node, noff = self.unary()
            finally:
                self.primed = False
            return node, off
        if kind == "kw" and val in ("F", "G"):
            raise FormulaError(off, f"temporal operator '{val}' is not allowed here: the section "
                                    "already says when the formula must hold")
        return self.comparison()

    def comparison(self):
        toks = self.toks
        p = self.pos
        kind, val, off = toks[p]
        if kind == "id":
            # Fast path for the commonest atom, "variable op numeral" (e.g. robot' = 12).
            k1, op, _ = toks[p + 1]
            if k1 == "op" and op in _COMPARATOR_SET and toks[p + 2][0] == "num":
                k3, v3, _ = toks[p + 3]
                if k3 != "op" or (v3 not in _ARITH_OR_CMP):
                    left = self.identifier(val, off)
                    if left[0] == "i":
                        self.pos = p + 3
                        return ("cmp", op, left, ("n", int(toks[p + 2][1]))), off
        left, loff = self.sum()
        kind, op, ooff = self.toks[self.pos]
        if kind != "op" or op not in COMPARATORS:
            return left, loff
        self.pos += 1
        right, roff = self.sum()
        if left[0] not in INT_TAGS:
            raise FormulaError(loff, f"left side of '{op}' is a formula, not an integer expression")
        if right[0] not in INT_TAGS:
            raise FormulaError(roff, f"right side of '{op}' is a formula, not an integer expression")
        kind2, op2, o2 = self.toks[self.pos]
        if kind2 == "op" and op2 in COMPARATORS:
            raise FormulaError(o2, f"comparisons do not chain: parenthesise, e.g. (a {op} b) & (b {op2} c)")
        return ("cmp", op, left, right), loff

    def sum(self):
        left, loff = self.negation()
        toks = self.toks
        while True:
            kind, op, ooff = toks[self.pos]
            if kind != "op" or op not in ("+", "-"):
                if kind == "op" and op in ("*", "/"):
                    raise FormulaError(ooff, f"'{op}' is not supported (integer expressions have only + and -)")
                return left, loff
            self.pos += 1
            right, roff = self.negation()
            if left[0] not in INT_TAGS:
                raise FormulaError(loff, f"left operand of '{op}' is a formula, not an integer expression")
            if right[0] not in INT_TAGS:
                raise FormulaError(roff, f"right operand of '{op}' is a formula, not an integer expression")
            left = (op, left, right)

    def negation(self):
        kind, val, off = self.toks[self.pos]
        if kind == "op" and val == "-":
            self.pos += 1
            node, noff = self.negation()
            if node[0] not in INT_TAGS:
                raise FormulaError(noff, "operand of unary '-' is a formula, not an integer expression")
            if node[0] == "n":
                return ("n", -node[1]), off
            return ("neg", node), off
        return self.atom()

    def atom(self):
        kind, val, off = self.toks[self.pos]
        self.pos += 1
        if kind == "num":
            return ("n", int(val)), off
        if kind == "id":
            return self.identifier(val, off), off
        if kind == "kw":
            if val == "TRUE":
                return ("c", True), off
            if val == "FALSE":
                return ("c", False), off
            if val in ("X", "next", "F", "G"):
                self.pos -= 1
                return self.unary()
            raise FormulaError(off, f"temporal operator '{val}' is not allowed in GR(1) sections")
        if kind == "op" and val == "(":
            node, noff = self.formula(0)
            k2, v2, o2 = self.toks[self.pos]
            if k2 == "op" and v2 == ")":
                self.pos += 1
                return node, off
            raise FormulaError(o2, f"expected ')' to close the '(' at column {off + self.base}, "
                                   f"found {self._describe(k2, v2)}")
        if kind == "op" and val in ("!", "-"):
            self.pos -= 1
            return self.unary()
        if kind == "end":
            raise FormulaError(off, "formula ends too early: expected a variable, number or '('")
        raise FormulaError(off, f"expected a variable, number or '(', found {self._describe(kind, val)}")

    def identifier(self, text: str, off: int):
        primed = text.endswith("'")
        name = text[:-1] if primed else text
        if primed and self.primed:
            raise FormulaError(off, f"'{text}' is primed inside X/next: a formula can look only one step ahead")
        primed = primed or self.primed
        scope = self.scope
        entry = scope.vars.get(name)
        if entry is not None:
            var, owner = entry
            _check_use(owner, primed, self.section, name, off)
            if var.kind == "bool":
                return ("b", name, primed)
            return ("i", var, primed)
        owner = scope.bits.get(name)
        if owner is not None:
            _check_use(owner, primed, self.section, name, off)
            return ("b", name, primed)
        raise FormulaError(off, f"unknown variable '{name}'")


_PREFIX_BINARY = frozenset({"&", "|", "^"})
# Characters of infix syntax only: a line with one of them is not a prefix line.
_NOT_PREFIX = re.compile(r"[=<>()+\-~/\\*]")


def _parse_prefix(text: str, scope: Scope, section: str):
    """Read ``text`` as a line that is already in slugsin's prefix form over Boolean atoms
    (operators ``! & | ^``, constants ``0``/``1``); SLUGS's compiler passes such lines
    through unchanged. Returns ``(tree, "")``, or ``(None, reason)`` when the line is not
    of that form (then it is read as infix). Section rules are checked on the atoms."""
    bad = _NOT_PREFIX.search(text)
    if bad:
        return None, f"{bad.group()!r} cannot occur in a prefix line"
    tokens = [(m.group(), m.start()) for m in re.finditer(r"\S+", text)]
    if not tokens:
        return None, "the line is empty"
    stack: list = []
    for tok, off in reversed(tokens):
        if tok == "!":
            if not stack:
                return None, f"'!' at column {off + 1} has no operand"
            stack.append(("!", stack.pop()))
        elif tok in _PREFIX_BINARY:
            if len(stack) < 2:
                return None, f"'{tok}' at column {off + 1} needs two operands after it"
            a = stack.pop()
            b = stack.pop()
            stack.append((tok, (a, b)))
        elif tok == "0" or tok == "1":
            stack.append(("c", tok == "1"))
        else:
            primed = tok.endswith("'")
            name = tok[:-1] if primed else tok
            owner = scope.owner_of_bit(name)
            if owner is None:
                return None, f"'{tok}' is not a Boolean variable or bit"
            stack.append(("b", name, primed, off))
    if len(stack) != 1:
        return None, f"it leaves {len(stack)} formulas instead of one"
    # Atoms carry offsets only until the section rules are checked.
    return _strip_offsets(stack[0], section, scope), ""


def _strip_offsets(node, section: str, scope: Scope):
    work = [node]
    out: dict[int, object] = {}
    # Iterative rebuild (prefix lines can be long chains).
    order = []
    while work:
        n = work.pop()
        order.append(n)
        tag = n[0]
        if tag == "!":
            work.append(n[1])
        elif tag in _PREFIX_BINARY:
            work.extend(n[1])
    for n in reversed(order):
        tag = n[0]
        if tag == "b":
            _check_use(scope.owner_of_bit(n[1]), n[2], section, n[1], n[3])
            out[id(n)] = ("b", n[1], n[2])
        elif tag == "c":
            out[id(n)] = n
        elif tag == "!":
            out[id(n)] = ("!", out[id(n[1])])
        else:
            out[id(n)] = (tag, tuple(out[id(c)] for c in n[1]))
    return out[id(node)]


#: Python recursion allowed while parsing and lowering deeply nested formulas (pure-Python
#: frames; CPython 3.11+ does not grow the C stack for them).
DEEP_RECURSION = 200_000


def deep_call(fn, *args):
    """``fn(*args)`` with the recursion limit raised to :data:`DEEP_RECURSION`; a formula
    nested deeper still raises :class:`FormulaError` instead of a traceback."""
    old = sys.getrecursionlimit()
    if old < DEEP_RECURSION:
        sys.setrecursionlimit(DEEP_RECURSION)
    try:
        return fn(*args)
    except RecursionError:
        raise FormulaError(0, "formula nested too deeply to process") from None
    finally:
        if old < DEEP_RECURSION:
            sys.setrecursionlimit(old)


def parse_formula(text: str, scope: Scope, section: str, base_col: int = 1):
    """Parse one formula line of ``section`` (prefix slugsin form first, as SLUGS does,
    then infix). ``base_col`` is the line's column in its file (for messages). Returns
    the tree described above; raises :class:`FormulaError`."""
    return deep_call(_parse_formula, text, scope, section, base_col)


def _parse_formula(text: str, scope: Scope, section: str, base_col: int):
    node, reason = _parse_prefix(text, scope, section)
    if node is not None:
        return node
    try:
        return _InfixParser(text, scope, section, base_col).parse()
    except FormulaError as err:
        first = text.lstrip()[:1]
        if first in ("|", "&", "^") and err.offset == len(text) - len(text.lstrip()):
            raise FormulaError(err.offset, f"this line starts with '{first}' but is not a valid prefix "
                                           f"(slugsin) formula: {reason}") from None
        raise


# ---------------------------------------------------------------------------------------
# Reading and writing .structuredslugs files
# ---------------------------------------------------------------------------------------

_ALL_SECTIONS = DECLARATIONS + SECTIONS


def _parse_declaration(stripped: str) -> tuple[Variable | None, int, str]:
    """``name`` or ``name:lo...hi`` -> (variable, 0, "") or (None, offset, message)."""
    m = _DECL_RE.match(stripped)
    if m:
        name, lo, hi = m.group(1), m.group(2), m.group(3)
        if name in RESERVED:
            return None, 0, f"'{name}' is a reserved word and cannot name a variable"
        if lo is None:
            return Variable(name, "bool"), 0, ""
        lo_i, hi_i = int(lo), int(hi)
        if lo_i > hi_i:
            return None, stripped.index(":") + 1, f"empty range {lo_i}...{hi_i}: the lower bound exceeds the upper bound"
        return Variable(name, "int", lo_i, hi_i), 0, ""
    for ch in "'@":
        if ch in stripped:
            return None, stripped.index(ch), f"variable names must not contain {ch!r}"
    if ":" in stripped:
        colon = stripped.index(":")
        if not re.match(r"^[A-Za-z_.][A-Za-z0-9_.]*\s*$", stripped[:colon]):
            return None, 0, f"'{stripped[:colon].strip()}' is not a valid variable name"
        return None, colon + 1, "expected an integer range 'lo...hi' after ':' (e.g. x:0...7)"
    return None, 0, (f"'{stripped}' is not a variable declaration "
                     "(expected a name, or name:lo...hi for an integer)")


def _spec_name(path: str) -> str:
    if path.startswith("<"):
        return "spec"
    base = path.replace("\\", "/").rsplit("/", 1)[-1]
    for suffix in (".structuredslugs", ".structureslugs", ".slugsin", ".ltl"):
        if base.endswith(suffix):
            return base[: -len(suffix)] or "spec"
    return base.rsplit(".", 1)[0] if "." in base[1:] else base


def parse_structuredslugs(text: str, path: str = "<string>") -> StructuredSpec:
    """Read a SLUGS ``.structuredslugs`` file (format in the module docstring).

    Reads ``text`` (the file's contents; ``path`` names it in messages and gives the spec
    its name, the file's stem). Every formula is parsed and checked: syntax, unknown
    names, types (bool vs int), and the section rules (an ``[ENV_INIT]`` line may mention
    only unprimed inputs, ``[SYS_INIT]`` only unprimed variables, ``[ENV_TRANS]`` no
    primed outputs). Lines already in slugsin prefix form are accepted, as SLUGS does.
    Comments ``## values x: 0=a 1=b`` (gaitkeeper's, written by
    :func:`render_structuredslugs`) restore ``value_names``.

    Returns a :class:`StructuredSpec` whose clauses carry ``origin = (path, line,
    column of the first character)``. Raises :class:`compiler.diagnostics.SpecError` with
    one located diagnostic per bad line (all of them).
    """
    diags: list[Diagnostic] = []
    section: str | None = None
    decls: dict[str, list[tuple[str, int, int]]] = {"INPUT": [], "OUTPUT": []}
    formulas: list[tuple[str, str, int, int]] = []  # (section, text, line, col)
    values: list[tuple[str, str, int, int]] = []
    for lineno, raw in enumerate(text.splitlines(), start=1):
        stripped = raw.strip()
        if not stripped:
            continue
        col = len(raw) - len(raw.lstrip()) + 1
        if stripped.startswith("#"):
            if stripped.startswith("##"):
                m = _VALUES_RE.match(stripped)
                if m:
                    values.append((m.group(1), m.group(2), lineno, col))
            continue
        if stripped.startswith("["):
            name = stripped[1:-1].strip() if stripped.endswith("]") else None
            if name in _ALL_SECTIONS:
                section = name
            else:
                diags.append(Diagnostic(path, lineno, col, f"unknown section header '{stripped}' (expected one of "
                                        + " ".join(f"[{s}]" for s in _ALL_SECTIONS) + ")"))
                section = "?"
            continue
        if section is None:
            diags.append(Diagnostic(path, lineno, col, "this line comes before any section header "
                                    "(start with [INPUT], [OUTPUT], [SYS_TRANS], ...)"))
            section = "?"
            continue
        if section == "?":
            continue
        if section in decls:
            decls[section].append((stripped, lineno, col))
        else:
            formulas.append((section, stripped, lineno, col))

    inputs: list[Variable] = []
    outputs: list[Variable] = []
    seen: dict[str, int] = {}
    for sec, group in (("INPUT", inputs), ("OUTPUT", outputs)):
        for stripped, lineno, col in decls[sec]:
            var, off, msg = _parse_declaration(stripped)
            if var is None:
                diags.append(Diagnostic(path, lineno, col + off, msg))
                continue
            if var.name in seen:
                diags.append(Diagnostic(path, lineno, col, f"variable '{var.name}' is already declared "
                                        f"on line {seen[var.name]}"))
                continue
            seen[var.name] = lineno
            group.append(var)

    # Value names (our own comment convention) are attached before formulas are read.
    named: dict[str, dict[int, str]] = {}
    all_vars = {v.name: v for v in inputs + outputs}
    for vname, body, lineno, col in values:
        var = all_vars.get(vname)
        if var is None or var.kind != "int":
            diags.append(Diagnostic(path, lineno, col, f"'## values' names '{vname}', which is not an "
                                    "integer variable of this spec"))
            continue
        table: dict[int, str] = {}
        for item in body.split():
            k, eq, label = item.partition("=")
            if not eq or not re.fullmatch(r"[+-]?[0-9]+", k) or not label:
                diags.append(Diagnostic(path, lineno, col, f"'## values' entry {item!r} is not value=name"))
                break
            table[int(k)] = label
        named[vname] = table
    if named:
        inputs = [replace(v, value_names=named.get(v.name, v.value_names)) for v in inputs]
        outputs = [replace(v, value_names=named.get(v.name, v.value_names)) for v in outputs]

    spec = StructuredSpec(name=_spec_name(path), inputs=inputs, outputs=outputs)
    scope = Scope(inputs, outputs)
    trees: dict = {}
    for sec, stripped, lineno, col in formulas:
        try:
            trees[(sec, stripped)] = parse_formula(stripped, scope, sec, col)
        except FormulaError as err:
            diags.append(Diagnostic(path, lineno, col + err.offset, err.message))
            continue
        spec.section(sec).append(Clause(stripped, (path, lineno, col)))
    if diags:
        raise SpecError(diags, {path: text})
    # The trees are kept for lowering, valid while the declarations stay as they are.
    spec.__dict__["_parsed"] = ((tuple(inputs), tuple(outputs)), trees)
    return spec


def parsed_trees(spec: StructuredSpec) -> dict:
    """The syntax trees :func:`parse_structuredslugs` already built for ``spec``, keyed by
    ``(section, clause text)``; empty when the spec was built otherwise or its
    declarations changed since (then callers parse the clauses themselves)."""
    cached = spec.__dict__.get("_parsed")
    if cached is None or cached[0] != (tuple(spec.inputs), tuple(spec.outputs)):
        return {}
    return cached[1]


def read_structuredslugs(path) -> StructuredSpec:
    """Read and parse the ``.structuredslugs`` file at ``path`` (str or Path)."""
    with open(path, encoding="utf-8", errors="replace") as fh:
        text = fh.read()
    return parse_structuredslugs(text, str(path))


def render_structuredslugs(spec: StructuredSpec, portable: bool = False) -> str:
    """The ``.structuredslugs`` text of ``spec``: declarations, then the six sections in
    the order of :data:`SECTIONS` (each written once, even when empty), one clause per
    line. Value names go into ``## values`` comments, which SLUGS ignores and
    :func:`parse_structuredslugs` reads back. Deterministic; raises ValueError for a
    clause that is not one line.

    By default every clause is written verbatim, gaitkeeper's extensions included. With
    ``portable=True`` the spec is first made readable by SLUGS's own compiler
    (:func:`portable_spec`); clauses that need no change are still written verbatim.
    """
    shifts: dict[str, int] = {}
    if portable:
        spec, shifts = portable_spec(spec)
    out = [f"# {spec.name}: structuredslugs (SLUGS's structured input format)", ""]
    for name, lo in shifts.items():
        out.append(f"# {name} is stored shifted: its value in the source is {name} - {-lo}")
    if shifts:
        out.append("")
    for header, group in (("INPUT", spec.inputs), ("OUTPUT", spec.outputs)):
        out.append(f"[{header}]")
        for v in group:
            out.append(v.name if v.kind == "bool" else f"{v.name}:{v.lo}...{v.hi}")
        out.append("")
    for v in spec.inputs + spec.outputs:
        if v.value_names:
            for label in v.value_names.values():
                if not label or any(c.isspace() or c == "=" for c in label):
                    raise ValueError(f"value name {label!r} of {v.name} must be non-empty, without blanks or '='")
            items = " ".join(f"{k}={v.value_names[k]}" for k in sorted(v.value_names))
            out.append(f"## values {v.name}: {items}")
    if out[-1] != "":
        out.append("")
    for sec in SECTIONS:
        out.append(f"[{sec}]")
        for clause in spec.section(sec):
            text = clause.text.strip()
            if "\n" in text or "\r" in text or not text:
                raise ValueError(f"clause {clause.text!r} in [{sec}] must be exactly one non-empty line")
            out.append(text)
        out.append("")
    return "\n".join(out)


def evaluate(tree, values, scope: Scope | None = None) -> bool | int:
    """The value of a parsed formula or integer expression in the source semantics.

    ``values`` maps variable names to their current values (bools, or ints for integer
    variables) and ``name + "'"`` to their next values. An int's bit name ``x@i`` used
    as a Boolean atom reads bit ``i`` of ``x - lo`` (``scope`` must then be given).
    Integers are exact (no overflow), as in the lowering: this is the reference semantics
    the lowering is tested against.
    """
    return deep_call(_evaluate, tree, values, scope)


def _evaluate(tree, values, scope: Scope | None = None) -> bool | int:
    """Recursive worker of :func:`evaluate`."""
    tag = tree[0]
    if tag == "b":
        key = tree[1] + "'" if tree[2] else tree[1]
        if key in values:
            return bool(values[key])
        if scope is None or tree[1] not in scope.bit_of:
            raise KeyError(key)
        var, index = scope.bit_of[tree[1]]
        raw = values[var.name + "'" if tree[2] else var.name]
        return bool((raw - var.lo) >> index & 1)
    if tag == "c":
        return tree[1]
    if tag == "!":
        return not _evaluate(tree[1], values, scope)
    if tag == "&":
        return all(_evaluate(t, values, scope) for t in tree[1])
    if tag == "|":
        return any(_evaluate(t, values, scope) for t in tree[1])
    if tag == "^":
        r = False
        for t in tree[1]:
            r ^= bool(_evaluate(t, values, scope))
        return r
    if tag == "->":
        return (not _evaluate(tree[1], values, scope)) or bool(_evaluate(tree[2], values, scope))
    if tag == "<->":
        return bool(_evaluate(tree[1], values, scope)) == bool(_evaluate(tree[2], values, scope))
    if tag == "cmp":
        a, b = _evaluate(tree[2], values, scope), _evaluate(tree[3], values, scope)
        return {"=": a == b, "!=": a != b, "<": a < b, "<=": a <= b, ">": a > b, ">=": a >= b}[tree[1]]
    if tag == "i":
        return values[tree[1].name + "'" if tree[2] else tree[1].name]
    if tag == "n":
        return tree[1]
    if tag == "+":
        return _evaluate(tree[1], values, scope) + _evaluate(tree[2], values, scope)
    if tag == "-":
        return _evaluate(tree[1], values, scope) - _evaluate(tree[2], values, scope)
    if tag == "neg":
        return -_evaluate(tree[1], values, scope)
    raise ValueError(f"not a syntax tree: {tree!r}")


def slugs_compatibility(spec: StructuredSpec) -> list[Diagnostic]:
    """What a real SLUGS structuredslugs compiler would not accept in ``spec``.

    Reads the spec's declarations and clauses; returns warnings (``severity="warning"``,
    located at each clause's origin, or at ``<name>:1:1`` for generated ones) for the
    gaitkeeper extensions: negative bounds, subtraction, unary minus or negative literals
    (SLUGS's compiler rejects ``-`` and loops on negative numbers), trailing ``#`` comments,
    and infix ``^`` (in SLUGS's grammar, but its translator has no case for it).
    The lowering handles all of these exactly; this only tells whether the text is portable.
    """
    out: list[Diagnostic] = []
    where = f"<{spec.name}>"

    def warn(origin, message):
        path, line, col = origin if origin else (where, 1, 1)
        out.append(Diagnostic(path, line, col, message, "warning"))

    for v in spec.inputs + spec.outputs:
        if v.kind == "int" and v.lo < 0:
            warn(None, f"variable '{v.name}' has a negative lower bound ({v.lo}), which SLUGS cannot compile")
    scope = Scope(spec.inputs, spec.outputs)
    for sec in SECTIONS:
        for clause in spec.section(sec):
            try:
                tree = parse_formula(clause.text, scope, sec)
            except FormulaError:
                continue  # reported as an error elsewhere
            if "#" in clause.text:
                warn(clause.origin, "SLUGS allows comments only on lines of their own")
            prefix, _ = _parse_prefix(clause.text, scope, sec)
            if prefix is None and "^" in clause.text:
                warn(clause.origin, "SLUGS's compiler parses infix '^' but cannot translate it")
            minus = _MINUS.search(clause.text) is not None
            stack = [tree]
            while stack and not minus:
                n = stack.pop()
                tag = n[0]
                minus = tag in ("-", "neg") or (tag == "n" and n[1] < 0)
                if tag in ("&", "|", "^"):
                    stack.extend(n[1])
                elif tag in ("!", "->", "<->", "+", "-", "neg"):
                    stack.extend(n[1:])
                elif tag == "cmp":
                    stack.extend(n[2:])
            if minus:
                warn(clause.origin, "SLUGS's compiler does not support subtraction or negative numbers")
    return out


# A minus sign that is not part of -> --> <-> <-->.
_MINUS = re.compile(r"-(?!-?>)")


def _needs_rewrite(tree, text: str, shifted: set[str]) -> bool:
    """Whether a clause uses something SLUGS's compiler cannot translate (see
    :func:`slugs_compatibility`) or a variable that :func:`portable_spec` shifts."""
    if "#" in text or _MINUS.search(text):
        return True  # (a '-' can remain in the text when the parser folded "- (- 6)" to 6)
    stack = [tree]
    while stack:
        n = stack.pop()
        tag = n[0]
        if tag in ("-", "neg", "^") or (tag == "n" and n[1] < 0):
            return True
        if tag == "i" and n[1].name in shifted:
            return True
        if tag == "b" and n[1].split("@", 1)[0] in shifted and "@" in n[1]:
            return True
        if tag in ("&", "|"):
            stack.extend(n[1])
        elif tag in ("!", "->", "<->", "+"):
            stack.extend(n[1:])
        elif tag == "cmp":
            stack.extend(n[2:])
    return False


def _print_portable(tree, new_vars: dict[str, Variable], old_scope: Scope) -> str:
    """Infix text of ``tree`` in the fragment SLUGS's compiler translates: comparisons as
    ``sum + k op sum + k'`` over the (possibly shifted) variables ``new_vars``, numerals
    >= 0, no ``-``, ``^`` written as ``!(a <-> b)``; fully parenthesised."""

    def wrap(node) -> str:
        text = show(node)
        return text if node[0] in ("b", "c") else f"({text})"

    def show(node) -> str:
        tag = node[0]
        if tag == "b":
            name = node[1]
            if name in old_scope.bit_of:
                var, index = old_scope.bit_of[name]
                name = new_vars[var.name].bits[index]
            return name + ("'" if node[2] else "")
        if tag == "c":
            return "TRUE" if node[1] else "FALSE"
        if tag == "!":
            return "! " + wrap(node[1])
        if tag in ("&", "|"):
            return f" {tag} ".join(wrap(p) for p in node[1])
        if tag == "^":
            text = wrap(node[1][0])
            for part in node[1][1:]:
                text = f"!({text} <-> {wrap(part)})"
            return text
        if tag in ("->", "<->"):
            return f"{wrap(node[1])} {tag} {wrap(node[2])}"
        # A comparison: move every term to the side where it is added, as the lowering does.
        pos: list = []
        neg: list = []
        const = 0
        stack = [(node[2], 1), (node[3], -1)]
        while stack:
            n, sign = stack.pop()
            t = n[0]
            if t == "n":
                const += sign * n[1]
            elif t == "i":
                new = new_vars[n[1].name]
                (pos if sign > 0 else neg).append(n[1].name + ("'" if n[2] else ""))
                const += sign * (n[1].lo - new.lo)  # the source value is the printed one + this
            elif t == "+":
                stack.extend([(n[2], sign), (n[1], sign)])
            elif t == "-":
                stack.extend([(n[2], -sign), (n[1], sign)])
            else:  # neg
                stack.append((n[1], -sign))
        left, right = list(pos), list(neg)
        if const > 0:
            left.append(str(const))
        elif const < 0:
            right.append(str(-const))
        return f"{' + '.join(left) or '0'} {node[1]} {' + '.join(right) or '0'}"

    return show(tree)


def portable_spec(spec: StructuredSpec) -> tuple[StructuredSpec, dict[str, int]]:
    """An equivalent spec that SLUGS's own structuredslugs compiler can translate.

    Integer variables with a negative lower bound are shifted to start at 0 (their value
    names move with them); clauses that use a shifted variable, ``-``, negative numbers,
    infix ``^`` or a trailing ``#`` comment are rewritten (:func:`_print_portable`); all
    other clauses are kept verbatim. Returns ``(spec, shifts)`` where ``shifts`` maps each
    shifted variable to its original lower bound (``spec`` itself when nothing changes).
    Raises :class:`SpecError` if a clause does not parse.
    """
    shifts = {v.name: v.lo for v in spec.inputs + spec.outputs if v.kind == "int" and v.lo < 0}

    def moved(v: Variable) -> Variable:
        if v.name not in shifts:
            return v
        return replace(v, lo=0, hi=v.hi - v.lo, value_names={k - v.lo: n for k, n in v.value_names.items()})

    inputs = [moved(v) for v in spec.inputs]
    outputs = [moved(v) for v in spec.outputs]
    new_vars = {v.name: v for v in inputs + outputs}
    scope = Scope(spec.inputs, spec.outputs)
    out = StructuredSpec(name=spec.name, inputs=inputs, outputs=outputs)
    changed = bool(shifts)
    diags = []
    for sec in SECTIONS:
        for clause in spec.section(sec):
            try:
                tree = parse_formula(clause.text, scope, sec)
            except FormulaError as err:
                path, line, col = clause.origin or (f"<{spec.name}>", 1, 1)
                diags.append(Diagnostic(path, line, col, f"{err.message} (in `{clause.text}`)"))
                continue
            if _needs_rewrite(tree, clause.text, set(shifts)):
                out.section(sec).append(Clause(_print_portable(tree, new_vars, scope), clause.origin))
                changed = True
            else:
                out.section(sec).append(clause)
    if diags:
        raise SpecError(diags)
    return (out if changed else spec), shifts
