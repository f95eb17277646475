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
this relation. Where the relation has no move (the play left the winning region), the
:class:`Retreat` gets back onto the automaton, or makes a one-step-safe move, or says why no
move is safe (cornered). A break is ``recovered`` once the play is back in the winning region
(the relation answers, or the automaton again) with no collision since the break.
"""

from __future__ import annotations

import dataclasses
import math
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


class Retreat:
    """What the executor does after a break where SLUGS's relation has no move (the play left
    the winning region Z, e.g. the obstacle's belief is now next to or on the robot).

    Each step, in this order (:meth:`step`):

    1. *back in Z*: a state of the explicit automaton (all its states are winning) whose
       inputs are the observed ones and whose move from the current state the system's own
       safety guarantees (``[SYS_TRANS]``, evaluated by :class:`sim.monitor.AssumptionMonitor`)
       allow; the first in canonical order. The executor goes on on the automaton from there.
    2. *retreat*: a move ``[SYS_TRANS]`` allows that is *one-step safe*: the robot's next cell
       ``d`` (stay, or the cell its action leads to) is no cell the obstacle can be on after
       any move assumptions (a)-(b) allow from any cell the belief leaves possible (``M(p)``,
       without the robot's cell when it stays), and no swap. Among those the one with the most
       clearance (obstacle steps from ``d`` to the nearest possible cell), ties to the first
       output in domain order. This is a greedy choice, not an attractor to Z: it keeps the
       robot safe against every legal obstacle move and waits for the belief to return to Z.
    3. *cornered*: no such move (the obstacle is on the robot's cell, so staying is a
       collision and every neighbour is one legal step away for it; or every neighbour and
       the robot's cell are in reach). :meth:`step` returns the reason and the run stops.
    """

    #: The most output valuations a retreat enumerates (the navigation game has 5 x 4).
    MAX_OUTPUTS = 4096

    def __init__(self, mission, automaton):
        from sim.monitor import AssumptionMonitor

        self.mission, self.automaton = mission, automaton
        self.sys_monitor = AssumptionMonitor(mission.structured, "SYS_TRANS")
        self._by_inputs: dict[tuple, list[int]] = {}
        for s in range(len(automaton)):
            self._by_inputs.setdefault(automaton.input_values(s), []).append(s)
        self._outs = [v for v in automaton.variables if v.owner == "output"]

    def _named(self, raw) -> dict[str, int]:
        return {v.name: int(x) for v, x in zip(self.automaton.variables, raw)}

    def _allowed(self, cur, nxt) -> bool:
        return not self.sys_monitor.broken(self._named(cur), self._named(nxt))

    def resync(self, cur, inputs: tuple) -> int | None:
        """The automaton state of case 1, or None."""
        for s in self._by_inputs.get(tuple(inputs), ()):
            if self._allowed(cur, self.automaton.values[s]):
                return s
        return None

    def one_step_safe(self, robot, dest, possible) -> bool:
        """Whether the robot's move ``robot -> dest`` meets no legal obstacle move from any
        cell of ``possible`` (same cell after the step, or a swap)."""
        model = self.mission.belief
        for p in possible:
            for o in model.moves(p):
                if dest == robot and o == robot:
                    continue  # assumption (a): never into a robot that stands still
                if o == dest or (o == robot and p == dest):
                    return False
        return dest != robot or robot not in possible

    def step(self, cur, inputs: tuple, robot, tracker) -> tuple[int | None, tuple] | str:
        """``(automaton state, raw values)`` of case 1 (state set) or 2 (state None) for the
        observed ``inputs`` (raw input values) with the robot on ``robot``; or the reason of
        case 3."""
        m, a = self.mission, self.automaton
        state = self.resync(cur, inputs)
        if state is not None:
            return state, a.values[state]
        sizes = [v.size for v in self._outs]
        if math.prod(sizes) > self.MAX_OUTPUTS:
            return f"no retreat searched: {math.prod(sizes)} output valuations (more than {self.MAX_OUTPUTS})"
        possible = tracker.possible_cells(robot)
        dist_cache: dict = {}
        best, best_key = None, None
        names = [v.name for v in a.variables]
        action_at = names.index(m.action_var)
        unsafe: set[str] = set()
        for combo in itertools.product(*(range(n) for n in sizes)):
            outs = tuple(bool(i) if v.kind == "bool" else v.lo + i for v, i in zip(self._outs, combo))
            nxt = tuple(inputs) + outs
            action = a.variables[action_at].show(nxt[action_at])
            try:
                dest = m.next_cell(robot, action)
            except Exception:  # noqa: BLE001 - an action that is no move of the robot here
                continue
            if dest not in m.belief.cells_r or not self._allowed(cur, nxt):
                continue
            if not self.one_step_safe(robot, dest, possible):
                unsafe.add(action)
                continue
            if dest not in dist_cache:
                steps = m.belief.steps_to(dest)
                dist_cache[dest] = min((steps.get(p, 99) for p in possible), default=99)
            key = -dist_cache[dest]
            if best_key is None or key < best_key:
                best, best_key = nxt, key
        if best is not None:
            return None, best
        where = m.grid.value_name(robot)
        seen = ", ".join(sorted(m.grid.value_name(c) for c in possible)[:6])
        if robot in possible:
            return (f"cornered: the obstacle may be on the robot's cell {where}, so staying is a collision and "
                    f"it can step onto every cell the robot can move to (legal moves from {seen})")
        return (f"cornered: every move of the robot from {where} meets a legal move of the obstacle "
                f"(possible cells {seen}; unsafe: {', '.join(sorted(unsafe)) or 'none the guarantees allow'})")

