"""The decoded strategy automaton: variables by source name, states as value tuples.

An :class:`Automaton` is a finite graph whose states carry one value for every source
variable (inputs first, then outputs, in the spec's declaration order). The environment
picks the next inputs, the system answers with the next outputs; a state's successors are
its possible next states. This is the semantics of SLUGS's explicit strategies (Ehlers and
Raman, "Slugs: Extensible GR(1) Synthesis", CAV 2016) with the bits decoded back to the
variables of the source spec through the symbol table (contract C3).

This module is independent of the synthesizer: it reads symbol tables and SLUGS JSON
strategies (contract C1), and nothing else.
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass, field
from typing import Iterable, Mapping, Sequence

from compiler.diagnostics import LocatedError
from gaitkeeper.errors import AutomatonError  # noqa: F401  (re-exported: the family's automaton error)

Value = int | bool


class AutomatonSyntaxError(LocatedError, AutomatonError):
    """A malformed ``.gka`` file: located diagnostics, shown with the line and a caret
    (an :class:`AutomatonError`, not a spec error)."""


@dataclass(frozen=True)
class VarInfo:
    """One source variable as the automaton sees it (from the symbol table, C3).

    ``owner`` is ``"input"`` (environment) or ``"output"`` (system); ``kind`` is ``"bool"``
    or ``"int"`` (enums and cells are ints with ``value_names``); ``bits`` are the slugsin
    bit names, little-endian of ``value - lo``.
    """

    name: str
    owner: str
    kind: str
    lo: int = 0
    hi: int = 1
    bits: tuple[str, ...] = ()
    value_names: Mapping[int, str] = field(default_factory=dict, hash=False)

    @property
    def size(self) -> int:
        """Number of values in the domain."""
        return 2 if self.kind == "bool" else self.hi - self.lo + 1

    def index(self, value: Value) -> int:
        """Position of ``value`` in the domain (0 for False/lo)."""
        return int(value) if self.kind == "bool" else int(value) - self.lo

    def show(self, value: Value) -> str:
        """The source text of ``value``: ``true``/``false``, a value name, or the integer."""
        if self.kind == "bool":
            return "true" if value else "false"
        return self.value_names.get(int(value), str(int(value)))

    def parse(self, text: str) -> Value:
        """Inverse of :meth:`show`; raises ``ValueError`` for a value outside the domain."""
        if self.kind == "bool":
            if text in ("true", "false"):
                return text == "true"
            raise ValueError(f"'{text}' is not true or false (variable {self.name})")
        for number, name in self.value_names.items():
            if name == text:
                return int(number)
        try:
            number = int(text)
        except ValueError:
            raise ValueError(f"'{text}' is not a value of {self.name}") from None
        if not self.lo <= number <= self.hi:
            raise ValueError(f"{number} is outside {self.lo}..{self.hi} (variable {self.name})")
        return number

    def coerce(self, value) -> Value:
        """A raw value from a user's ``value`` (a raw value, or a value name/text)."""
        if isinstance(value, str):
            return self.parse(value)
        if self.kind == "bool":
            return bool(value)
        number = int(value)
        if not self.lo <= number <= self.hi:
            raise ValueError(f"{number} is outside {self.lo}..{self.hi} (variable {self.name})")
        return number

    def encode(self, value: Value) -> dict[str, bool]:
        """The slugsin bits of ``value`` (little-endian of ``value - lo``)."""
        code = self.index(value)
        return {bit: bool(code >> i & 1) for i, bit in enumerate(self.bits)}

    def decode(self, bits: Mapping[str, bool]) -> Value:
        """The value whose bits are ``bits``; raises ``ValueError`` when out of range."""
        code = 0
        for i, bit in enumerate(self.bits):
            if bits[bit]:
                code |= 1 << i
        if self.kind == "bool":
            return bool(code)
        value = self.lo + code
        if value > self.hi:
            raise ValueError(f"bits of {self.name} encode {value}, outside {self.lo}..{self.hi}")
        return value


def variables_from_symbols(symbols: Mapping) -> tuple[VarInfo, ...]:
    """The variables of a symbol table (the JSON object of contract C3)."""
    out = []
    try:
        for entry in symbols["variables"]:
            names = {int(k): str(v) for k, v in (entry.get("value_names") or {}).items()}
            kind = entry["kind"]
            lo, hi = (0, 1) if kind == "bool" else (int(entry["lo"]), int(entry["hi"]))
            out.append(VarInfo(entry["name"], entry["owner"], kind, lo, hi, tuple(entry["bits"]), names))
    except (KeyError, TypeError, ValueError) as exc:
        raise AutomatonError(f"malformed symbol table: {type(exc).__name__}: {exc}") from None
    return tuple(out)


_INT_BIT0 = re.compile(r"^(.+)@0\.(-?\d+)\.(-?\d+)$")
_INT_BITK = re.compile(r"^(.+)@(\d+)$")


def variables_from_bits(inputs: Sequence[str], outputs: Sequence[str]) -> tuple[VarInfo, ...]:
    """Variables inferred from slugsin bit names alone, for a ``.slugsin`` without a
    symbol table: SLUGS names the bits of an integer ``x:lo...hi`` ``x@0.lo.hi``, ``x@1``,
    ... (SLUGS README, structuredslugs); every other bit is a bool of its own name."""
    out: list[VarInfo] = []
    for owner, names in (("input", inputs), ("output", outputs)):
        i = 0
        while i < len(names):
            m0 = _INT_BIT0.match(names[i])
            if not m0:
                out.append(VarInfo(names[i], owner, "bool", 0, 1, (names[i],)))
                i += 1
                continue
            name, lo, hi = m0.group(1), int(m0.group(2)), int(m0.group(3))
            bits = [names[i]]
            i += 1
            while i < len(names):
                mk = _INT_BITK.match(names[i])
                if not (mk and mk.group(1) == name and int(mk.group(2)) == len(bits)):
                    break
                bits.append(names[i])
                i += 1
            out.append(VarInfo(name, owner, "int", lo, hi, tuple(bits)))
    return tuple(out)


@dataclass
class Automaton:
    """A decoded strategy automaton.

    ``variables``: inputs then outputs (:class:`VarInfo`). ``values[i]``: the raw values of
    state ``i`` in that order (bools, ints). ``successors[i]``: indices of the possible next
    states, sorted. ``initial``: indices of the initial states. ``labels[i]``: the state's
    name in the canonical file (empty until :func:`synthesis.canonical.canonicalize`).
    ``spec``/``slugsin_sha256``: the header (name and hash of the compiled spec).

    The executor steps it with :meth:`initial_state` and :meth:`successor`.
    """

    variables: tuple[VarInfo, ...]
    values: list[tuple[Value, ...]]
    successors: list[tuple[int, ...]]
    initial: tuple[int, ...]
    spec: str = ""
    slugsin_sha256: str = ""
    labels: list[str] = field(default_factory=list)
    ranks: list[int] | None = None  # SLUGS's goal counter per state, when known (not written)

    # -- shape -------------------------------------------------------------------------
    def __len__(self) -> int:
        return len(self.values)

    @property
    def n_inputs(self) -> int:
        return sum(1 for v in self.variables if v.owner == "input")

    @property
    def inputs(self) -> tuple[str, ...]:
        """Names of the environment's variables, in declaration order."""
        return tuple(v.name for v in self.variables if v.owner == "input")

    @property
    def outputs(self) -> tuple[str, ...]:
        """Names of the system's variables, in declaration order."""
        return tuple(v.name for v in self.variables if v.owner == "output")

    def n_transitions(self) -> int:
        return sum(len(s) for s in self.successors)

    def label(self, state: int) -> str:
        """The canonical name of ``state`` (its index as text before canonicalisation)."""
        return self.labels[state] if self.labels else str(state)

    # -- values ------------------------------------------------------------------------
    def decoded(self, state: int) -> dict[str, Value | str]:
        """The values of ``state`` by variable name, in source terms (value names for enums
        and cells, ints, bools)."""
        out: dict[str, Value | str] = {}
        for v, x in zip(self.variables, self.values[state]):
            out[v.name] = x if v.kind == "bool" or int(x) not in v.value_names else v.value_names[int(x)]
        return out

    def describe(self, state: int) -> str:
        """``label [a=1 b=r2c3 | c=north]``: a state for messages."""
        return f"{self.label(state)} [{self.valuation_text(self.values[state])}]"

    def valuation_text(self, values: Sequence[Value]) -> str:
        parts = []
        k = self.n_inputs
        for i, (v, x) in enumerate(zip(self.variables, values)):
            if i == k and k:
                parts.append("|")
            parts.append(f"{v.name}={v.show(x)}")
        if k == len(self.variables) and k:
            parts.append("|")
        return " ".join(parts)

    def input_values(self, state: int) -> tuple[Value, ...]:
        return self.values[state][: self.n_inputs]


    def _inputs_key(self, inputs: Mapping[str, object]) -> tuple[Value, ...]:
        ins = [v for v in self.variables if v.owner == "input"]
        missing = [v.name for v in ins if v.name not in inputs]
        if missing:
            raise KeyError(f"missing input value(s): {', '.join(missing)}")
        unknown = set(inputs) - {v.name for v in ins}
        if unknown:
            raise KeyError(f"not input variables: {', '.join(sorted(unknown))}")
        return tuple(v.coerce(inputs[v.name]) for v in ins)

    # -- stepping ----------------------------------------------------------------------
    def initial_state(self, inputs: Mapping[str, object]) -> int | None:
        """The first initial state (in canonical order) whose inputs are ``inputs``
        (variable name -> raw value or value name), or None if the strategy has none
        (the environment's initial condition excludes those inputs)."""
        key = self._inputs_key(inputs)
        for s in self.initial:
            if self.input_values(s) == key:
                return s
        return None

    def successor(self, state: int, next_inputs: Mapping[str, object]) -> int | None:
        """The first successor of ``state`` whose inputs are ``next_inputs``, or None
        (the environment's move violates its safety assumptions)."""
        key = self._inputs_key(next_inputs)
        for t in self.successors[state]:
            if self.input_values(t) == key:
                return t
        return None

    def step(self, state: int, next_inputs: Mapping[str, object]) -> dict[str, Value | str] | None:
        """The system's answer: the decoded outputs of :meth:`successor` (None if none)."""
        t = self.successor(state, next_inputs)
        if t is None:
            return None
        return {k: v for k, v in self.decoded(t).items() if k in self.outputs}


def _check_bits(variables: Iterable[VarInfo], bit_names: Sequence[str], where: str) -> None:
    want = [b for v in variables for b in v.bits]
    if sorted(want) != sorted(bit_names):
        extra = sorted(set(bit_names) - set(want))
        missing = sorted(set(want) - set(bit_names))
        raise AutomatonError(f"{where}: the strategy's bits do not match the symbol table "
                             f"(unknown: {extra[:5]}, missing: {missing[:5]})")


def from_slugs_json(text: str, variables: Sequence[VarInfo], path: str = "<strategy>") -> Automaton:
    """Decode a SLUGS JSON explicit strategy (contract C1: ``variables`` names the bits,
    ``nodes[id].state`` their values in that order, ``trans`` the successor ids,
    ``rank`` the goal counter) into an :class:`Automaton` over ``variables``.

    Initial states are not marked in SLUGS's JSON; :func:`mark_initial` sets them.
    Nodes keep SLUGS's numbering order here; canonicalise before writing.
    """
    try:
        data = json.loads(text)
        bit_names = [str(b) for b in data["variables"]]
        nodes = data["nodes"]
    except (ValueError, KeyError, TypeError) as exc:
        raise AutomatonError(f"{path}: not a SLUGS JSON strategy ({type(exc).__name__}: {exc})") from None
    _check_bits(variables, bit_names, path)
    position = {b: i for i, b in enumerate(bit_names)}
    try:
        ids = sorted(nodes, key=int)
    except ValueError:
        raise AutomatonError(f"{path}: node ids must be integers") from None
    index = {node_id: i for i, node_id in enumerate(ids)}
    values: list[tuple[Value, ...]] = []
    successors: list[tuple[int, ...]] = []
    ranks: list[int] = []
    for node_id in ids:
        node = nodes[node_id]
        try:
            state = node["state"]
            if len(state) != len(bit_names):
                raise ValueError(f"{len(state)} bits for {len(bit_names)} variables")
            bits = {b: bool(state[position[b]]) for b in bit_names}
            values.append(tuple(v.decode(bits) for v in variables))
            successors.append(tuple(sorted({index[str(t)] for t in node["trans"]})))
            rank = node.get("rank", 0)
            ranks.append(int(rank) if isinstance(rank, int) else 0)
        except KeyError as exc:
            raise AutomatonError(f"{path}: node {node_id}: missing {exc} (or a successor that is not a node)") from None
        except (ValueError, TypeError) as exc:
            raise AutomatonError(f"{path}: node {node_id}: {exc}") from None
    return Automaton(tuple(variables), values, successors, (), ranks=ranks)


def state_bits(variables: Sequence[VarInfo], values: Sequence[Value], prime: bool = False) -> dict[str, bool]:
    """The slugsin bits of one state (with ``'`` appended when ``prime``)."""
    out: dict[str, bool] = {}
    tick = "'" if prime else ""
    for v, x in zip(variables, values):
        for bit, b in v.encode(x).items():
            out[bit + tick] = b
    return out
