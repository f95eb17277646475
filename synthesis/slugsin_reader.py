"""Reading SLUGS's ``.slugsin`` format into Python (contract C2).

The format (documented in SLUGS's ``doc/input_formats.md`` and its CAV 2016 tool paper,
Ehlers and Raman, "Slugs: Extensible GR(1) Synthesis", appendix):

- The file is read line by line; each line is trimmed of surrounding blanks. Empty lines
  and lines whose first character is ``#`` are ignored.
- ``[INPUT] [OUTPUT] [ENV_INIT] [SYS_INIT] [ENV_TRANS] [SYS_TRANS] [ENV_LIVENESS]
  [SYS_LIVENESS]`` start a section; a section may appear more than once (its lines are
  appended). Any other ``[...]`` line is an error, and so is a line before any section.
- In ``[INPUT]``/``[OUTPUT]`` each line declares one bit; ``x'`` is its next-step copy.
- Elsewhere each line is one formula in prefix notation: ``! f``, ``| f g``, ``& f g``,
  ``^ f g``, ``0``, ``1``, a variable ``x`` or ``x'``, and memo buffers
  ``$ N f0 ... fN-1`` whose value is ``fN-1``; inside them ``? i`` stands for the entry
  ``fi`` of the innermost buffer, which must already have been read (``i`` smaller than
  the number of entries read so far).
- INIT and TRANS lines are conjoined; each LIVENESS line is one always-eventually goal; an
  empty liveness section means the single goal TRUE.
- Which bits each section may use: ENV_INIT unprimed inputs; SYS_INIT unprimed inputs and
  outputs; ENV_TRANS unprimed bits and primed inputs; SYS_TRANS and both LIVENESS sections
  every bit. As in SLUGS, a formula may use only bits declared on earlier lines.

Every problem becomes a :class:`compiler.diagnostics.Diagnostic` (1-based line and column of
the offending token); all of them are raised together as one
:class:`compiler.diagnostics.SpecError`.

Formulas are hash-consed: two structurally equal formulas built by this module are the same
object, so equality and hashing are O(1) even for the DAGs that memo buffers create.
"""

from __future__ import annotations

import re
import weakref
from dataclasses import dataclass
from typing import Iterable, Mapping

from compiler.diagnostics import Diagnostic, SpecError
from gaitkeeper.errors import GaitkeeperError

__all__ = [
    "Formula",
    "SlugsinSpec",
    "parse_slugsin",
    "read_slugsin",
    "evaluate",
    "variables_of",
    "format_formula",
    "format_slugsin",
    "TRUE",
    "FALSE",
    "var",
    "neg",
    "conj",
    "disj",
    "xor",
    "SECTIONS",
]

SECTIONS = (
    "INPUT",
    "OUTPUT",
    "ENV_INIT",
    "SYS_INIT",
    "ENV_TRANS",
    "SYS_TRANS",
    "ENV_LIVENESS",
    "SYS_LIVENESS",
)

_OPERATORS = frozenset({"!", "|", "&", "^", "$", "?", "0", "1"})


class Formula:
    """An immutable, hash-consed Boolean formula node.

    ``op`` is one of ``"const"`` (``value`` is the bool), ``"var"`` (``name`` is the bit,
    with a trailing ``'`` for the next-step copy), ``"not"``, ``"and"``, ``"or"``, ``"xor"``
    (``args`` holds the operands). Build nodes with :func:`var`, :func:`neg`, :func:`conj`,
    :func:`disj`, :func:`xor`, :data:`TRUE`, :data:`FALSE`; never call the class directly.
    """

    __slots__ = ("op", "args", "name", "value", "__weakref__")
    _table: "weakref.WeakValueDictionary[tuple, Formula]" = weakref.WeakValueDictionary()

    op: str
    args: tuple["Formula", ...]
    name: str | None
    value: bool | None

    @classmethod
    def _make(cls, op: str, args: tuple["Formula", ...] = (), name: str | None = None,
              value: bool | None = None) -> "Formula":
        # Children are interned, so their identities determine the structure.
        key = (op, name, value, tuple(id(a) for a in args))
        node = cls._table.get(key)
        if node is None:
            node = object.__new__(cls)
            object.__setattr__(node, "op", op)
            object.__setattr__(node, "args", args)
            object.__setattr__(node, "name", name)
            object.__setattr__(node, "value", value)
            cls._table[key] = node
        return node

    def __setattr__(self, key, val):  # immutability
        raise AttributeError("Formula is immutable")

    def __reduce__(self):
        return (_rebuild, (format_formula(self),))

    def __repr__(self) -> str:
        text = format_formula(self)
        if len(text) > 80:
            text = text[:77] + "..."
        return f"Formula({text!r})"

    def __str__(self) -> str:
        return format_formula(self)


def _rebuild(text: str) -> Formula:
    """Unpickling: re-parse the prefix text of a formula (all variables allowed)."""
    return _parse_free(text)


TRUE = Formula._make("const", value=True)
FALSE = Formula._make("const", value=False)


def var(name: str) -> Formula:
    """The bit ``name`` (``"x"`` or ``"x'"``)."""
    return Formula._make("var", name=name)


def neg(f: Formula) -> Formula:
    """``! f``."""
    return Formula._make("not", (f,))


def conj(f: Formula, g: Formula) -> Formula:
    """``& f g``."""
    return Formula._make("and", (f, g))


def disj(f: Formula, g: Formula) -> Formula:
    """``| f g``."""
    return Formula._make("or", (f, g))


def xor(f: Formula, g: Formula) -> Formula:
    """``^ f g``."""
    return Formula._make("xor", (f, g))


_SYMBOL = {"not": "!", "and": "&", "or": "|", "xor": "^"}


def format_formula(f: Formula) -> str:
    """Prefix text of ``f`` that :func:`parse_slugsin` reads back to the same formula.

    Shared sub-formulas are written out in full (no memo buffers), so the text of a DAG
    can be much longer than the input it came from.
    """
    out: list[str] = []
    stack = [f]
    while stack:
        node = stack.pop()
        if node.op == "const":
            out.append("1" if node.value else "0")
        elif node.op == "var":
            out.append(node.name)  # type: ignore[arg-type]
        else:
            out.append(_SYMBOL[node.op])
            stack.extend(reversed(node.args))
    return " ".join(out)


def evaluate(formula: Formula, assignment: Mapping[str, bool]) -> bool:
    """The truth value of ``formula`` under ``assignment`` (bit name -> bool; primed bits
    are the keys ``"x'"``). Raises ``KeyError`` for a bit the assignment lacks.

    Each shared node is evaluated once (memo on node identity), so memo-buffer DAGs cost
    time linear in their size; the walk is iterative, so deep formulas are fine.
    """
    memo: dict[int, bool] = {}
    stack: list[tuple[Formula, bool]] = [(formula, False)]
    while stack:
        node, children_done = stack.pop()
        key = id(node)
        if key in memo:
            continue
        op = node.op
        if op == "const":
            memo[key] = bool(node.value)
        elif op == "var":
            memo[key] = bool(assignment[node.name])  # type: ignore[index]
        elif not children_done:
            stack.append((node, True))
            stack.extend((a, False) for a in node.args if id(a) not in memo)
        elif op == "not":
            memo[key] = not memo[id(node.args[0])]
        elif op == "and":
            memo[key] = memo[id(node.args[0])] and memo[id(node.args[1])]
        elif op == "or":
            memo[key] = memo[id(node.args[0])] or memo[id(node.args[1])]
        else:  # xor
            memo[key] = memo[id(node.args[0])] != memo[id(node.args[1])]
    return memo[id(formula)]


def variables_of(formula: Formula) -> frozenset[str]:
    """The bit names (primed ones with their ``'``) that occur in ``formula``."""
    seen: set[int] = set()
    names: set[str] = set()
    stack = [formula]
    while stack:
        node = stack.pop()
        if id(node) in seen:
            continue
        seen.add(id(node))
        if node.op == "var":
            names.add(node.name)  # type: ignore[arg-type]
        stack.extend(node.args)
    return frozenset(names)


@dataclass(frozen=True)
class SlugsinSpec:
    """A parsed ``.slugsin`` file (contract C2).

    ``inputs``/``outputs``: bit names in declaration order. ``env_init``, ``sys_init``,
    ``env_trans``, ``sys_trans``: the lines of those sections, to be conjoined (empty means
    TRUE). ``env_liveness``/``sys_liveness``: one formula per goal; empty means the single
    goal TRUE (as SLUGS does).
    """

    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    env_init: tuple[Formula, ...] = ()
    sys_init: tuple[Formula, ...] = ()
    env_trans: tuple[Formula, ...] = ()
    sys_trans: tuple[Formula, ...] = ()
    env_liveness: tuple[Formula, ...] = ()
    sys_liveness: tuple[Formula, ...] = ()
    path: str = "<string>"

    @property
    def variables(self) -> tuple[str, ...]:
        """All unprimed bits, inputs first (the order of SLUGS's strategy states)."""
        return self.inputs + self.outputs

    def section(self, name: str) -> tuple[Formula, ...]:
        """The formulas of section ``name`` (e.g. ``"SYS_TRANS"``)."""
        return getattr(self, name.lower())


# Token: a maximal run of non-blank characters, with its 0-based column.
_TOKEN = re.compile(r"\S+")

# The kinds of bits ("pre input" etc.) each formula section may use.
_ALLOWED = {
    "ENV_INIT": frozenset({"in"}),
    "SYS_INIT": frozenset({"in", "out"}),
    "ENV_TRANS": frozenset({"in", "out", "in'"}),
    "SYS_TRANS": frozenset({"in", "out", "in'", "out'"}),
    "ENV_LIVENESS": frozenset({"in", "out", "in'", "out'"}),
    "SYS_LIVENESS": frozenset({"in", "out", "in'", "out'"}),
}
_KIND_TEXT = {"in": "an input", "out": "an output", "in'": "a primed input", "out'": "a primed output"}
_SECTION_RULE = {
    "ENV_INIT": "unprimed inputs",
    "SYS_INIT": "unprimed inputs and outputs",
    "ENV_TRANS": "unprimed bits and primed inputs",
}


class _LineError(GaitkeeperError):
    def __init__(self, column: int, message: str):
        super().__init__(message)
        self.column = column
        self.message = message


class _FormulaParser:
    """Reads one prefix formula from the tokens of one line (iteratively, so that very
    long lines cannot exhaust Python's stack)."""

    def __init__(self, kinds: Mapping[str, str] | None, allowed: frozenset[str] | None,
                 section: str):
        self.kinds = kinds  # bit name (with ') -> kind; None: any name is a bit
        self.allowed = allowed
        self.section = section

    def parse(self, line: str) -> Formula:
        tokens = [(m.group(0), m.start() + 1) for m in _TOKEN.finditer(line)]
        pos = 0
        end_col = len(line) + 1

        def take() -> tuple[str, int]:
            nonlocal pos
            if pos >= len(tokens):
                raise _LineError(end_col, "premature end of formula (an operand is missing)")
            tok = tokens[pos]
            pos += 1
            return tok

        # Explicit stack of frames: [op, needed, collected, buffer-or-None]
        # op: "not"/"and"/"or"/"xor" or "$" (memo buffer).
        buffers: list[list[Formula]] = []
        frames: list[list] = []
        result: Formula | None = None
        while True:
            tok, col = take()
            value: Formula | None = None
            if tok in ("!",):
                frames.append(["not", 1, []])
            elif tok in ("&", "|", "^"):
                frames.append([{"&": "and", "|": "or", "^": "xor"}[tok], 2, []])
            elif tok == "1":
                value = TRUE
            elif tok == "0":
                value = FALSE
            elif tok == "$":
                ntok, ncol = take()
                if not ntok.isdigit():
                    raise _LineError(ncol, f"expected the number of memo-buffer entries after '$', found '{ntok}'")
                n = int(ntok)
                if n == 0:
                    raise _LineError(ncol, "a memo buffer '$' needs at least one entry")
                buf: list[Formula] = []
                buffers.append(buf)
                frames.append(["$", n, buf])
            elif tok == "?":
                ntok, ncol = take()
                if not ntok.isdigit():
                    raise _LineError(ncol, f"expected an entry number after '?', found '{ntok}'")
                if not buffers:
                    raise _LineError(col, "'?' outside any memo buffer '$'")
                i = int(ntok)
                if i >= len(buffers[-1]):
                    raise _LineError(ncol, f"'? {i}' recalls a memo-buffer entry that has not been stored yet "
                                           f"(entries stored: {len(buffers[-1])})")
                value = buffers[-1][i]
            else:
                value = self._variable(tok, col)
            # Feed completed values up the frame stack.
            while value is not None:
                if not frames:
                    result = value
                    break
                frame = frames[-1]
                frame[2].append(value)
                if len(frame[2]) < frame[1]:
                    value = None
                    break
                frames.pop()
                op, _, got = frame
                if op == "$":
                    buffers.pop()
                    value = got[-1]
                elif op == "not":
                    value = neg(got[0])
                else:
                    value = Formula._make(op, (got[0], got[1]))
            if result is not None:
                break
        if pos < len(tokens):
            tok, col = tokens[pos]
            raise _LineError(col, f"stray token '{tok}' after a complete formula")
        return result

    def _variable(self, tok: str, col: int) -> Formula:
        if self.kinds is None:
            return var(tok)
        kind = self.kinds.get(tok)
        if kind is None:
            raise _LineError(col, f"unknown variable '{tok}'")
        if self.allowed is not None and kind not in self.allowed:
            raise _LineError(col, f"{_KIND_TEXT[kind]} '{tok}' is not allowed in [{self.section}] "
                                  f"(it may use {_SECTION_RULE[self.section]})")
        return var(tok)


def _parse_free(text: str) -> Formula:
    return _FormulaParser(None, None, "").parse(text)


_NAME = re.compile(r"[^\s'\[#][^\s']*")


def parse_slugsin(text: str, path: str = "<string>") -> SlugsinSpec:
    """Parse the text of a ``.slugsin`` file (rules in the module docstring).

    Returns a :class:`SlugsinSpec`; raises :class:`SpecError` holding one located
    :class:`Diagnostic` per bad line (all of them, not only the first).
    """
    return _parse(text, path)


def read_slugsin(path) -> SlugsinSpec:
    """Read and parse the file at ``path`` (a ``str`` or ``Path``)."""
    with open(path, encoding="utf-8", errors="replace") as fh:
        text = fh.read()
    return parse_slugsin(text, str(path))


def _parse(text: str, path: str) -> SlugsinSpec:
    diags: list[Diagnostic] = []
    inputs: list[str] = []
    outputs: list[str] = []
    kinds: dict[str, str] = {}
    formulas: dict[str, list[Formula]] = {s: [] for s in SECTIONS[2:]}
    section: str | None = None
    parsers = {s: _FormulaParser(kinds, _ALLOWED[s], s) for s in SECTIONS[2:]}

    for lineno, raw in enumerate(text.splitlines(), start=1):
        stripped = raw.strip()
        if not stripped or stripped.startswith("#"):
            continue
        indent = len(raw) - len(raw.lstrip())
        col0 = indent + 1
        if stripped.startswith("["):
            name = stripped[1:-1] if stripped.endswith("]") else None
            if name in SECTIONS:
                section = name
            else:
                diags.append(Diagnostic(path, lineno, col0, f"unknown section '{stripped}' "
                                        f"(expected one of {', '.join('[' + s + ']' for s in SECTIONS)})"))
                section = "?"  # skip the lines of the unknown section
            continue
        if section is None:
            diags.append(Diagnostic(path, lineno, col0, f"'{stripped.split()[0]}' is outside any section "
                                    "(a section header such as [INPUT] must come first)"))
            section = "?"
            continue
        if section == "?":
            continue
        if section in ("INPUT", "OUTPUT"):
            m = _TOKEN.search(raw)
            name_tok = m.group(0)
            rest = _TOKEN.search(raw, m.end())
            if rest is not None:
                diags.append(Diagnostic(path, lineno, rest.start() + 1,
                                        f"stray token '{rest.group(0)}' after the variable name '{name_tok}'"))
                continue
            if name_tok in _OPERATORS or not _NAME.fullmatch(name_tok):
                diags.append(Diagnostic(path, lineno, col0, f"'{name_tok}' is not a valid variable name "
                                        "(it must not contain a prime ' nor be an operator ! & | ^ $ ? 0 1)"))
                continue
            if name_tok in kinds:
                diags.append(Diagnostic(path, lineno, col0, f"variable '{name_tok}' is declared twice"))
                continue
            kind = "in" if section == "INPUT" else "out"
            kinds[name_tok] = kind
            kinds[name_tok + "'"] = kind + "'"
            (inputs if section == "INPUT" else outputs).append(name_tok)
            continue
        try:
            formulas[section].append(parsers[section].parse(raw))
        except _LineError as err:
            diags.append(Diagnostic(path, lineno, err.column, err.message))

    if diags:
        raise SpecError(diags, {path: text})
    return SlugsinSpec(
        inputs=tuple(inputs),
        outputs=tuple(outputs),
        env_init=tuple(formulas["ENV_INIT"]),
        sys_init=tuple(formulas["SYS_INIT"]),
        env_trans=tuple(formulas["ENV_TRANS"]),
        sys_trans=tuple(formulas["SYS_TRANS"]),
        env_liveness=tuple(formulas["ENV_LIVENESS"]),
        sys_liveness=tuple(formulas["SYS_LIVENESS"]),
        path=path,
    )


def format_slugsin(spec: SlugsinSpec) -> str:
    """The ``.slugsin`` text of ``spec`` (each section once, in the order of
    :data:`SECTIONS`, shared sub-formulas written out); :func:`parse_slugsin` reads it back
    to an equal spec (apart from ``path``)."""
    lines: list[str] = []
    for name in SECTIONS:
        lines.append(f"[{name}]")
        if name == "INPUT":
            lines.extend(spec.inputs)
        elif name == "OUTPUT":
            lines.extend(spec.outputs)
        else:
            lines.extend(format_formula(f) for f in spec.section(name))
        lines.append("")
    return "\n".join(lines)


def conjunction(formulas: Iterable[Formula]) -> Formula:
    """The conjunction of ``formulas`` (TRUE for none)."""
    result: Formula | None = None
    for f in formulas:
        result = f if result is None else conj(result, f)
    return TRUE if result is None else result
