"""Recovery after an assumption break: SLUGS's ``--simpleRecovery`` relation, followed on-line.

SLUGS's recovery (``--simpleRecovery``, docs/slugs.md) answers every next input, also those
that break the environment's safety assumptions, with a move of the positional strategy of the
goal pursued, whenever the position stays winning. As an explicit automaton that is every input
of every winning state: on ``specs/pickup.ltl`` about 10^5 nodes with up to 4,096 successors
each, more than any explicit extraction (ours or SLUGS's) can write in a session. The same
relation as one BDD is small: ``slugs --simpleSymbolicStrategy`` writes it (DDDMP text), over
the game's bits, their primed copies and the goal counter ``_jx_b*``:

    OR_j [j] & S_j(x, y, x', y') & ((J^s_j & [j+1 mod n]') | (!J^s_j & [j]'))

where ``S_j`` is the positional strategy of goal ``j`` for *every* next input (SLUGS's
construction, slugs/src/symbolic.hpp). :class:`RecoveryStrategy` reads that file and answers
"which move now?" for any state, counter and next input: the lexicographically smallest next
output (first bit first, 0 before 1), exactly the choice SLUGS's explicit extraction makes. On
moves the assumptions allow it therefore makes the explicit automaton's choices
(tests/sim_executor/test_recovery.py checks that on whole runs).

The executor (:mod:`sim.navigation`) follows the explicit automaton until the first break, then
this relation: each break it answers is one ``recovered``.
"""

from __future__ import annotations

import dataclasses
import itertools
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Mapping, Sequence

from gaitkeeper.errors import SimulationError


class RecoveryFileError(SimulationError):
    """The recovery file is missing or not a DDDMP dump of a simple symbolic strategy."""


@dataclass(frozen=True)
class _Node:
    var: int
    then_id: int
    else_id: int
    else_neg: bool


class Dddmp:
    """One BDD of a DDDMP-2.0 text dump (mode A) in CUDD's complement-edge form, as SLUGS and
    slugs/src/symbolic.cpp write it. ``names[v]`` is the name of BDD variable ``v`` (from the
    ``# v: name`` comment lines, or ``.orderedvarnames`` with ``.permids``)."""

    def __init__(self, text: str, path: str = "<dddmp>"):
        self.path = path
        self.names: dict[int, str] = {}
        for m in re.finditer(r"^#\s+(\d+): (\S+)$", text, re.M):
            self.names[int(m.group(1))] = m.group(2)
        header: dict[str, str] = {}
        nodes: dict[int, _Node] = {}
        in_nodes = False
        for line in text.splitlines():
            if not line or line.startswith("#"):
                continue
            if in_nodes:
                if line.startswith(".end"):
                    break
                parts = line.split()
                if len(parts) != 5:
                    raise RecoveryFileError(f"{path}: bad node line {line!r}")
                if parts[1] == "T":
                    continue
                e = int(parts[4])
                nodes[int(parts[0])] = _Node(int(parts[1]), int(parts[3]), abs(e), e < 0)
            elif line.startswith(".nodes"):
                in_nodes = True
            elif line.startswith("."):
                key, _, value = line.partition(" ")
                header[key] = value
        if header.get(".ver") != "DDDMP-2.0" or ".rootids" not in header:
            raise RecoveryFileError(f"{path}: not a DDDMP-2.0 text dump")
        if not self.names:
            raise RecoveryFileError(f"{path}: no variable names (the '# v: name' lines of a SLUGS strategy)")
        root = int(header[".rootids"].split()[0])
        self.root, self.root_neg = abs(root), root < 0
        self.nodes = nodes
        self.index = {name: v for v, name in self.names.items()}

    def __call__(self, assignment: Mapping[int, bool]) -> bool:
        """The BDD's value under ``assignment`` (BDD variable -> value; every variable on the
        path must be given)."""
        node, neg = self.root, self.root_neg
        while node != 1:
            n = self.nodes[node]
            if assignment[n.var]:
                node = n.then_id
            else:
                neg ^= n.else_neg
                node = n.else_id
        return not neg


class RecoveryStrategy:
    """SLUGS's recovery relation of one spec (a ``--simpleSymbolicStrategy`` dump), over the
    automaton's ``variables`` (names, owners and ranges; their bits are read from the dump's
    variable names, SLUGS's ``x@0.lo.hi``, ``x@1``, ... convention). States are tuples of raw
    values in ``variables`` order, as in :class:`synthesis.Automaton`."""

    def __init__(self, dump: Dddmp, variables: Sequence):
        from synthesis.model import variables_from_bits

        self.dump = dump
        named = [dump.names[v] for v in sorted(dump.names)]
        ins = [n[3:] for n in named if n.startswith("in_") and not n.endswith("'")]
        outs = [n for n in named if not n.startswith(("in_", "_jx_")) and not n.endswith("'")]
        own = variables_from_bits(ins, outs)
        mine = [(v.name, v.owner, v.lo, v.hi) for v in own]
        theirs = [(v.name, v.owner, v.lo, v.hi) for v in variables]
        if mine != theirs:
            raise RecoveryFileError(f"{dump.path}: its variables {mine} are not the automaton's {theirs} "
                                    "(the strategy of another spec? run gaitkeeper synth --recovery again)")
        # the automaton's variables (value names and all) with the dump's bit names
        self.variables = tuple(dataclasses.replace(v, bits=o.bits) for v, o in zip(variables, own))
        self.n_inputs = sum(1 for v in own if v.owner == "input")
        self._cur = {b: dump.index[f"in_{b}" if v.owner == "input" else b] for v in own for b in v.bits}
        self._next = {b: dump.index[(f"in_{b}" if v.owner == "input" else b) + "'"] for v in own for b in v.bits}
        counter = sorted((n for n in dump.index if re.fullmatch(r"_jx_b\d+", n)), key=lambda n: int(n[5:]))
        if not counter or any(n + "'" not in dump.index for n in counter):
            raise RecoveryFileError(f"{dump.path}: no goal counter _jx_b0, _jx_b0' (not a --simpleSymbolicStrategy dump)")
        self._counter = [dump.index[n] for n in counter]
        self._counter_next = [dump.index[n + "'"] for n in counter]
        self.goals = 1  # the number of system goals: set by load() from the header

    @classmethod
    def load(cls, path: str | Path, variables: Sequence) -> "RecoveryStrategy":
        """The relation in the dump at ``path`` over the automaton's ``variables``."""
        path = Path(path)
        try:
            text = path.read_text(encoding="utf-8")
        except OSError as exc:
            raise RecoveryFileError(f"{path}: cannot read the recovery strategy ({exc.strerror or exc})") from None
        m = re.search(r"^# Num goals: (\d+)$", text, re.M)
        if m is None:
            raise RecoveryFileError(f"{path}: no '# Num goals:' line (not a SLUGS symbolic strategy)")
        strategy = cls(Dddmp(text, str(path)), variables)
        strategy.goals = max(1, int(m.group(1)))
        return strategy

    def _put(self, a: dict[int, bool], where: dict[str, int], raw: Sequence, variables) -> None:
        for v, x in zip(variables, raw):
            code = v.index(x)
            for i, b in enumerate(v.bits):
                a[where[b]] = bool(code >> i & 1)

    def _put_goal(self, a: dict[int, bool], where: list[int], goal: int) -> None:
        for k, v in enumerate(where):
            a[v] = bool(goal >> k & 1)

    def allows(self, current: Sequence, goal: int, nxt: Sequence, next_goal: int) -> bool:
        """Whether the relation holds on (state ``current``, goal ``goal``) -> (state ``nxt``,
        goal ``next_goal``); states are raw-value tuples."""
        a: dict[int, bool] = {}
        self._put(a, self._cur, current, self.variables)
        self._put(a, self._next, nxt, self.variables)
        self._put_goal(a, self._counter, goal)
        self._put_goal(a, self._counter_next, next_goal)
        return self.dump(a)

    def move(self, current: Sequence, goal: int, next_inputs: Sequence) -> tuple[tuple, int] | None:
        """The recovery move from state ``current`` pursuing goal ``goal`` when the next inputs
        are ``next_inputs`` (raw values of the input variables): (the next state, the next
        goal) with the smallest next output bits in bit order (0 first, SLUGS's choice), or
        None when the relation has no move (the position is not winning for that input, or no
        output of the relation is in range)."""
        a: dict[int, bool] = {}
        self._put(a, self._cur, current, self.variables)
        self._put(a, self._next, next_inputs, self.variables[: self.n_inputs])
        self._put_goal(a, self._counter, goal)
        out_bits = [b for v in self.variables[self.n_inputs:] for b in v.bits]
        for values in itertools.product((False, True), repeat=len(out_bits)):
            a.update({self._next[b]: x for b, x in zip(out_bits, values)})
            for j in ((goal + 1) % self.goals, goal):
                self._put_goal(a, self._counter_next, j)
                if self.dump(a):
                    bits = dict(zip(out_bits, values))
                    try:
                        outs = tuple(v.decode(bits) for v in self.variables[self.n_inputs:])
                    except ValueError:
                        return None  # SLUGS's smallest choice is no value of the spec
                    return tuple(next_inputs) + outs, j
        return None
