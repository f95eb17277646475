"""Canonical form of strategy automata: stable names, order and text (docs/automata.md).

State names are *content addressed*: a state's label is the mixed-radix number of its
valuation (every variable's domain position, declaration order, inputs first, most
significant first), plus ``.k`` for the k-th further state with the same valuation
(k >= 1, in breadth-first discovery order from the initial states). So a state keeps its
name when the spec changes elsewhere, and a one-line spec change gives a text diff
proportional to the states whose behaviour changed (docs/automata.md measures this).

Order is canonical without looking at the synthesizer's node numbers: states are first
split into classes by signature refinement (Kanellakis and Smolka, "CCS expressions,
finite state processes, and three problems of equivalence", 1990: a state's signature is
its valuation and the set of its successors' classes, refined to a fixed point). Classes
get integer ids by sorting signatures, so ids depend only on the graph, never on input
numbering. The fixed point is strong bisimulation on valuation-labelled graphs, which is
also what :func:`minimise` quotients by.
"""

from __future__ import annotations

import re
from collections import deque
from typing import Sequence

from compiler.diagnostics import Diagnostic

from .model import Automaton, AutomatonError, AutomatonSyntaxError, Value, VarInfo
from gaitkeeper import fileio

FORMAT = "gaitkeeper-automaton/1"
EXTENSION = ".gka"


def domain_key(variables: Sequence[VarInfo], values: Sequence[Value]) -> tuple[int, ...]:
    """Domain positions of ``values``; sorting by it sorts valuations lexicographically."""
    return tuple(v.index(x) for v, x in zip(variables, values))


def radix_number(variables: Sequence[VarInfo], values: Sequence[Value]) -> int:
    """The mixed-radix number of a valuation (first variable most significant)."""
    n = 0
    for v, x in zip(variables, values):
        n = n * v.size + v.index(x)
    return n


def reachable(a: Automaton) -> list[int]:
    """States reachable from ``a.initial``, in breadth-first order of indices."""
    seen = set(a.initial)
    order = list(dict.fromkeys(a.initial))
    queue = deque(order)
    while queue:
        s = queue.popleft()
        for t in a.successors[s]:
            if t not in seen:
                seen.add(t)
                order.append(t)
                queue.append(t)
    return order


def refine(a: Automaton) -> list[int]:
    """Canonical bisimulation class id of every state of ``a`` (all states, reachable or
    not): round 0 splits by valuation, each round by (class, set of successor classes),
    until the number of classes stops growing. Ids are ranks of sorted signatures, so
    isomorphic automata get the same ids for corresponding states."""
    keys = [domain_key(a.variables, v) for v in a.values]
    order = sorted(set(keys))
    rank = {k: i for i, k in enumerate(order)}
    cls = [rank[k] for k in keys]
    count = len(order)
    while True:
        sigs = [(cls[s], tuple(sorted({cls[t] for t in a.successors[s]}))) for s in range(len(a))]
        distinct = sorted(set(sigs))
        if len(distinct) == count:
            return cls
        rank2 = {k: i for i, k in enumerate(distinct)}
        cls = [rank2[k] for k in sigs]
        count = len(distinct)


def _restrict(a: Automaton, keep: Sequence[int]) -> Automaton:
    """The sub-automaton on states ``keep`` (in that order); edges leaving it are dropped."""
    new = {s: i for i, s in enumerate(keep)}
    return Automaton(
        a.variables,
        [a.values[s] for s in keep],
        [tuple(sorted(new[t] for t in a.successors[s] if t in new)) for s in keep],
        tuple(sorted(new[s] for s in a.initial if s in new)),
        a.spec,
        a.slugsin_sha256,
        ranks=[a.ranks[s] for s in keep] if a.ranks else None,
    )


def canonicalize(a: Automaton) -> Automaton:
    """The canonical form of ``a``: only states reachable from the initial ones, sorted by
    label (valuation number, then copy index), successors sorted, labels set.

    Copies of one valuation are numbered in breadth-first discovery order from the initial
    states, taking the initial states and each state's successors in the order
    (valuation, bisimulation class, SLUGS rank, index) -- the last two break ties only
    between bisimilar copies, which never arise in a minimised automaton.
    """
    a = _restrict(a, reachable(a))
    cls = refine(a)
    ranks = a.ranks or [0] * len(a)
    key = [(domain_key(a.variables, a.values[s]), cls[s], ranks[s], s) for s in range(len(a))]
    start = sorted(set(a.initial), key=key.__getitem__)
    seen = set(start)
    order = list(start)
    queue = deque(start)
    while queue:
        s = queue.popleft()
        for t in sorted(a.successors[s], key=key.__getitem__):
            if t not in seen:
                seen.add(t)
                order.append(t)
                queue.append(t)
    copies: dict[tuple[Value, ...], int] = {}
    copy_of = {}
    for s in order:
        copy_of[s] = copies.get(a.values[s], 0)
        copies[a.values[s]] = copy_of[s] + 1
    numbers = {s: radix_number(a.variables, a.values[s]) for s in order}
    final = sorted(order, key=lambda s: (numbers[s], copy_of[s]))
    out = _restrict(a, final)
    out.labels = [str(numbers[s]) if copy_of[s] == 0 else f"{numbers[s]}.{copy_of[s]}" for s in final]
    return out


def minimise(a: Automaton) -> Automaton:
    """The bisimulation quotient of ``a``'s reachable part, canonicalised: states with equal
    valuations and the same successor classes merge. Runs of the quotient are exactly the
    runs of ``a`` (as valuation sequences), so it wins exactly when ``a`` does."""
    a = _restrict(a, reachable(a))
    cls = refine(a)
    members: dict[int, int] = {}
    for s in range(len(a)):
        members.setdefault(cls[s], s)
    ids = sorted(members)
    index = {c: i for i, c in enumerate(ids)}
    q = Automaton(
        a.variables,
        [a.values[members[c]] for c in ids],
        [tuple(sorted({index[cls[t]] for t in a.successors[members[c]]})) for c in ids],
        tuple(sorted({index[cls[s]] for s in a.initial})),
        a.spec,
        a.slugsin_sha256,
    )
    return canonicalize(q)


# -- text ----------------------------------------------------------------------------

_NAME_OK = re.compile(r"^[A-Za-z_][A-Za-z0-9_.]*$")


def _variable_line(v: VarInfo) -> str:
    if v.kind == "bool":
        return f"{v.owner} {v.name} bool"
    line = f"{v.owner} {v.name} int {v.lo} {v.hi}"
    if v.value_names:
        for number, name in v.value_names.items():
            if not _NAME_OK.match(name) or name in ("true", "false"):
                raise AutomatonError(f"variable {v.name}: value name '{name}' cannot be written "
                                     "(names must be identifiers)")
        line += " names " + " ".join(v.value_names.get(x, "-") for x in range(v.lo, v.hi + 1))
    return line


def write_text(a: Automaton) -> str:
    """The canonical text of ``a`` (canonicalised first if it has no labels). Byte-identical
    for isomorphic automata with the same header; format in docs/automata.md."""
    if not a.labels:
        a = canonicalize(a)
    lines = [
        "# gaitkeeper strategy automaton, canonical form (docs/automata.md)",
        f"format {FORMAT}",
        f"spec {a.spec or '-'}",
        f"slugsin-sha256 {a.slugsin_sha256 or '-'}",
    ]
    lines += [_variable_line(v) for v in a.variables]
    lines.append(f"states {len(a)} transitions {a.n_transitions()}")
    lines.append("initial " + " ".join(a.labels[s] for s in a.initial) if a.initial else "initial")
    for s in range(len(a)):
        succ = " ".join(a.labels[t] for t in a.successors[s])
        lines.append(f"{a.labels[s]}: {a.valuation_text(a.values[s])} ->{' ' + succ if succ else ''}")
    return "\n".join(lines) + "\n"


def write_automaton(a: Automaton, path) -> None:
    """Write :func:`write_text` of ``a`` to ``path`` atomically (``gaitkeeper.fileio``)."""
    fileio.write_text(path, write_text(a))


class _Reader:
    def __init__(self, path: str, text: str):
        self.path = path
        self.text = text
        self.diags: list[Diagnostic] = []

    def error(self, line: int, col: int, msg: str) -> None:
        self.diags.append(Diagnostic(self.path, line, col, msg))

    def fail(self) -> None:
        if self.diags:
            raise AutomatonSyntaxError(self.diags[:50], {self.path: self.text})


class _RowDecoder:
    """The values and successors of well-formed state rows, fast: a row is decoded only when
    every token is ``NAME=VALUE`` in the declared order, every successor is a state and the
    label matches the valuation (else it returns None and :func:`_check_row` says what is
    wrong). Each distinct token is parsed once (:meth:`VarInfo.parse`) and remembered with its
    column and its domain position times the column's radix weight, so the label's mixed-radix
    number (:func:`radix_number`) is the sum of the row's weighted positions."""

    def __init__(self, variables: Sequence[VarInfo], n_in: int, index: dict[str, int]):
        self.variables = list(variables)
        self.prefixes = [v.name + "=" for v in variables]
        self.weights = [1] * len(self.variables)
        for i in range(len(self.variables) - 2, -1, -1):
            self.weights[i] = self.weights[i + 1] * self.variables[i + 1].size
        self.order = tuple(range(len(self.variables)))
        self.n_in = n_in
        self.n_tokens = len(variables) + (1 if n_in else 0)
        self.index = index
        self.memo: dict[str, tuple[Value, int, int]] = {}  # token -> (value, column, weighted position)
        # a name with '=' in it would make "name=" prefixes ambiguous: such files take the checks
        self.usable = all("=" not in v.name for v in variables)

    def _learn(self, toks: list[str], hits: list) -> bool:
        """Parse the tokens of ``toks`` not yet in the memo (each for the column it stands in);
        False when one is not ``NAME=VALUE`` with a value of that column's variable."""
        for i, (tok, hit) in enumerate(zip(toks, hits)):
            if hit is None:
                v, prefix = self.variables[i], self.prefixes[i]
                if not tok.startswith(prefix):
                    return False
                try:
                    x = v.parse(tok[len(prefix):])
                except ValueError:
                    return False
                hits[i] = self.memo[tok] = (x, i, v.index(x) * self.weights[i])
        return True

    def __call__(self, label: str, vals: str, succ: str) -> tuple[tuple[Value, ...], tuple[int, ...]] | None:
        toks = vals.split()
        if not self.usable or len(toks) != self.n_tokens:
            return None
        if self.n_in:
            if toks[self.n_in] != "|":
                return None
            del toks[self.n_in]
        hits = list(map(self.memo.get, toks))
        if None in hits and not self._learn(toks, hits):
            return None
        state, columns, weighted = zip(*hits) if hits else ((), (), ())
        if columns != self.order:
            return None
        succ_idx = list(map(self.index.get, succ.split()))
        if None in succ_idx:
            return None
        head, _, copy = label.partition(".")
        if head != str(sum(weighted)) or (copy and not (copy.isdigit() and int(copy) >= 1)):
            return None
        return state, tuple(sorted(set(succ_idx)))


def _check_row(r: _Reader, text: str, lineno: int, label: str, vals: str, succ: str,
               variables: Sequence[VarInfo], want: list[str], by_name: dict[str, VarInfo],
               index: dict[str, int]) -> tuple[tuple[Value, ...], tuple[int, ...]]:
    """The values and successors of one state row, recording in ``r`` every problem of the row
    (``want``: the variable names in row order, ``|`` between inputs and outputs)."""
    toks = vals.split()
    if len(toks) != len(want):
        r.error(lineno, len(label) + 3, f"expected {len(variables)} values in the order {' '.join(want)}")
        return (), ()
    state: list[Value] = []
    ok = True
    for tok, name in zip(toks, want):
        if name == "|":
            if tok != "|":
                r.error(lineno, raw_col(text, lineno, tok), "expected '|' between inputs and outputs")
                ok = False
            continue
        vname, eq, vtext = tok.partition("=")
        v = by_name[name]
        if vname != name or not eq:
            r.error(lineno, raw_col(text, lineno, tok), f"expected '{name}=VALUE', found '{tok}'")
            ok = False
            continue
        try:
            state.append(v.parse(vtext))
        except ValueError as exc:
            r.error(lineno, raw_col(text, lineno, tok), str(exc))
            ok = False
    succ_idx = []
    for t in succ.split():
        if t not in index:
            r.error(lineno, raw_col(text, lineno, t), f"successor {t} is not a state")
            ok = False
        else:
            succ_idx.append(index[t])
    if ok:
        number, _, copy = label.partition(".")
        if number != str(radix_number(variables, state)) or (copy and not (copy.isdigit() and int(copy) >= 1)):
            r.error(lineno, 1, f"label {label} does not match the state's values "
                               f"(expected {radix_number(variables, state)} or {radix_number(variables, state)}.k)")
    return tuple(state), tuple(sorted(set(succ_idx)))


#: Automata parsed in this process, by their text (the last few): a simulator run, a campaign and
#: a test module read the same large automaton more than once (the action game's is 28,416 states).
_PARSED: dict[str, Automaton] = {}
_PARSED_KEEP = 4


def _copy(a: Automaton) -> Automaton:
    """A new :class:`Automaton` equal to ``a`` whose lists are its own (values and successors are
    tuples, variables frozen), so a caller that changes its automaton changes no other's."""
    return Automaton(a.variables, list(a.values), list(a.successors), a.initial, a.spec, a.slugsin_sha256,
                     list(a.labels), None if a.ranks is None else list(a.ranks))


def parse_automaton(text: str, path: str = "<automaton>") -> Automaton:
    """Read the canonical text format (as written by :func:`write_text`). Raises
    :class:`AutomatonSyntaxError` with ``path:line:col`` diagnostics on malformed input; checks that
    every label matches its state's valuation and every successor exists.

    The result depends on ``text`` alone, so a text parsed before in this process (one of the
    last few) is not parsed again: the caller gets a copy of that automaton (:func:`_copy`).
    Malformed texts are never remembered; their errors are raised every time."""
    found = _PARSED.pop(text, None)
    if found is None:
        found = _parse(text, path)
    _PARSED[text] = found  # the most recent last
    while len(_PARSED) > _PARSED_KEEP:
        del _PARSED[next(iter(_PARSED))]
    return _copy(found)


def _parse(text: str, path: str) -> Automaton:
    """:func:`parse_automaton` without the memo."""
    r = _Reader(path, text)
    header: dict[str, str] = {}
    variables: list[VarInfo] = []
    rows: list[tuple[int, str, str, str]] = []  # line, label, valuation text, successors
    initial_line: tuple[int, str] | None = None
    counts: tuple[int, int, int] | None = None
    for lineno, raw in enumerate(text.splitlines(), 1):
        line = raw.strip()
        if not line or line.startswith("#"):
            continue
        head, _, rest = line.partition(" ")
        if head in ("format", "spec", "slugsin-sha256") and not rows:
            header[head] = rest.strip()
            if head == "format" and header[head] != FORMAT:
                r.error(lineno, 8, f"unknown format '{header[head]}' (expected {FORMAT})")
        elif head in ("input", "output") and not rows:
            f = rest.split()
            try:
                if len(f) == 2 and f[1] == "bool":
                    variables.append(VarInfo(f[0], head, "bool", 0, 1, (f[0],)))
                elif len(f) >= 4 and f[1] == "int":
                    lo, hi = int(f[2]), int(f[3])
                    if lo > hi:
                        raise ValueError("empty range")
                    names: dict[int, str] = {}
                    if len(f) > 4:
                        if f[4] != "names" or len(f) != 5 + hi - lo + 1:
                            raise ValueError(f"'names' must list {hi - lo + 1} values")
                        names = {lo + i: n for i, n in enumerate(f[5:]) if n != "-"}
                    variables.append(VarInfo(f[0], head, "int", lo, hi, (), names))
                else:
                    raise ValueError("expected 'NAME bool' or 'NAME int LO HI [names ...]'")
            except ValueError as exc:
                r.error(lineno, 1, f"bad variable declaration: {exc}")
        elif head == "states":
            f = rest.split()
            if len(f) == 3 and f[1] == "transitions" and f[0].isdigit() and f[2].isdigit():
                counts = (lineno, int(f[0]), int(f[2]))
            else:
                r.error(lineno, 1, "expected 'states N transitions M'")
        elif head == "initial":
            initial_line = (lineno, rest)
        else:
            label, colon, body = line.partition(":")
            if not colon or "->" not in body:
                r.error(lineno, 1, "expected 'LABEL: VALUES -> SUCCESSORS'")
                continue
            vals, _, succ = body.partition("->")
            rows.append((lineno, label.strip(), vals, succ))
    r.fail()
    if [v.owner for v in variables] != sorted((v.owner for v in variables), key=("input", "output").index):
        r.error(1, 1, "input variables must be declared before output variables")
    labels = [row[1] for row in rows]
    index: dict[str, int] = {}
    for lineno, label, _, _ in rows:
        if label in index:
            r.error(lineno, 1, f"state {label} is defined twice")
        index[label] = len(index)
    values: list[tuple[Value, ...]] = []
    successors: list[tuple[int, ...]] = []
    n_in = sum(1 for v in variables if v.owner == "input")
    by_name = {v.name: v for v in variables}
    if len(by_name) != len(variables):
        r.error(1, 1, "a variable is declared twice")
        r.fail()
    want = [v.name for v in variables]
    if n_in:
        want = want[:n_in] + ["|"] + want[n_in:]
    decode = _RowDecoder(variables, n_in, index)
    for lineno, label, vals, succ in rows:
        row = decode(label, vals, succ)
        if row is None:  # something is wrong with the row: the checks below say what
            row = _check_row(r, text, lineno, label, vals, succ, variables, want, by_name, index)
        values.append(row[0])
        successors.append(row[1])
    initial: list[int] = []
    if initial_line is None:
        r.error(1, 1, "missing 'initial' line")
    else:
        for t in initial_line[1].split():
            if t not in index:
                r.error(initial_line[0], raw_col(text, initial_line[0], t), f"initial state {t} is not a state")
            else:
                initial.append(index[t])
    if counts is not None and not r.diags:
        n_trans = sum(len(s) for s in successors)
        if (counts[1], counts[2]) != (len(rows), n_trans):
            r.error(counts[0], 1, f"header says {counts[1]} states and {counts[2]} transitions, "
                                  f"the file has {len(rows)} and {n_trans}")
    r.fail()
    return Automaton(tuple(variables), values, successors, tuple(sorted(set(initial))),
                     header.get("spec", "-"), header.get("slugsin-sha256", "-"), labels)


_LINES_CACHE: dict[int, tuple[str, list[str]]] = {}


def raw_col(text: str, lineno: int, token: str) -> int:
    """1-based column of ``token`` in line ``lineno`` of ``text`` (1 if not found)."""
    cached = _LINES_CACHE.get(id(text))
    if cached is None or cached[0] is not text:
        _LINES_CACHE.clear()
        cached = _LINES_CACHE[id(text)] = (text, text.splitlines())
    line = cached[1][lineno - 1]
    pos = line.find(token)
    return pos + 1 if pos >= 0 else 1


def read_text_file(path, what: str = "an automaton file", error=AutomatonSyntaxError) -> str:
    """The text of ``path`` as UTF-8. Raises ``error`` (a located error class, by default
    :class:`AutomatonSyntaxError`) located at the first byte
    that is not UTF-8 (binary or mis-encoded input is a user error, not a crash; the
    message asks whether the file is ``what``) and ``OSError`` if it cannot be read.
    Newlines are translated as by text-mode ``open`` (``\\r\\n`` and ``\\r`` become ``\\n``)."""
    with open(path, "rb") as fh:
        data = fh.read()
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        before = data[:exc.start]
        line = before.count(b"\n") + 1
        column = exc.start - (before.rfind(b"\n") + 1) + 1
        raise error([Diagnostic(str(path), line, column,
                                    f"not UTF-8 text (byte 0x{data[exc.start]:02x}); "
                                    f"is this {what}?")]) from None
    # newlines as text-mode open() reads them (universal newlines), so hashes and parses
    # of CRLF files are what they were before this function existed
    return text.replace("\r\n", "\n").replace("\r", "\n")


def read_automaton(path) -> Automaton:
    """Read a canonical automaton file (the executor's entry point). Raises
    :class:`AutomatonSyntaxError` (located diagnostics) on malformed files, ``OSError`` if unreadable."""
    return parse_automaton(read_text_file(path), str(path))


def with_bits(a: Automaton, variables: Sequence[VarInfo]) -> Automaton:
    """``a`` with its variables replaced by ``variables`` (same names, owners, domains,
    with slugsin bit names from a symbol table), so that states can be encoded to bits.
    Raises :class:`AutomatonError` when they do not describe the same variables."""
    mine = [(v.name, v.owner, v.kind, v.lo, v.hi) for v in a.variables]
    theirs = [(v.name, v.owner, v.kind, v.lo, v.hi) for v in variables]
    if mine != theirs:
        diff = [f"{m} vs {t}" for m, t in zip(mine, theirs) if m != t][:3]
        raise AutomatonError("the automaton's variables differ from the spec's "
                             f"({len(mine)} vs {len(theirs)} variables; {'; '.join(diff) or 'order differs'})")
    return Automaton(tuple(variables), a.values, a.successors, a.initial, a.spec, a.slugsin_sha256,
                     list(a.labels), a.ranks)
