"""An explicit-state GR(1) solver: the independent truth for the synthesizer's tests.

It enumerates every state of a small game (all valuations of the unprimed bits; keep the
total number of bits at about 10 or fewer) and decides realizability with SLUGS's default
semantics, or with ``--sysInitRoboticsSemantics``. It is written to be obviously correct,
not fast: plain Python sets of state numbers, nothing shared with the C++ code.

Game (Bloem, Jobstmann, Piterman, Pnueli, Sa'ar, "Synthesis of Reactive(1) Designs",
JCSS 78(3), 2012, section 2 and 3): a state ``s`` is a valuation of the inputs and outputs.
From ``s`` the environment picks next inputs ``x'`` with ``rho_e(s, x')``; then the system,
seeing them, picks next outputs ``y'`` with ``rho_s(s, x', y')``. Goals are read on the
*transition* ``(s, s')`` (SLUGS allows primed bits in liveness formulas), so the algorithm
is the transition-labelled form of the triple fixpoint of the paper (its equation for
``Z``, with the goal sets ``J_j`` and ``not J^e_i`` moved under the controllable
predecessor):

    Z = nu Z. AND_j mu Y. OR_i nu X. cpre( (J^s_j & Z') | Y' | (!J^e_i & X') )

where ``cpre(T) = { s | for all x' with rho_e(s, x'): exists y' with rho_s(s, x', y')
and T(s, (x', y')) }``. A state from which the environment has no legal move is winning
for the system (the assumption is violated at once).

Realizability (SLUGS's default, "for every initial input there is an initial output"):
for every input valuation ``x`` with ENV_INIT(x) there is an output valuation ``y`` with
SYS_INIT(x, y) and ``(x, y)`` in ``Z``. With ``robotics=True``: every state satisfying
ENV_INIT and SYS_INIT is in ``Z``. An unsatisfiable ENV_INIT makes both realizable.

Formulas are tabulated once over all ``2**(2n)`` pairs ``(s, s')`` with Python big
integers used as bit sets (bit ``s' + s * 2**n`` of a formula's table is its value on that
pair); each operator is the corresponding bitwise operation, so the tables are exact. Sets
of states are bit sets too (bit ``t`` for state ``t``), and the row of a table for a fixed
``s`` is the bit set of the successors ``t`` for which the formula holds on ``(s, t)``; with
those, ``cpre`` is a direct transcription of its definition.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

from synthesis.slugsin_reader import Formula, SlugsinSpec, TRUE

MAX_BITS = 12


def _var_table(position: int, width: int) -> int:
    """The table (over ``2**width`` indices) of the bit at ``position`` of the index:
    bit ``i`` of the result is ``(i >> position) & 1``. Built from its byte pattern."""
    size = max((1 << width) // 8, 1)
    if position < 3:
        pattern = bytes([(0xAA, 0xCC, 0xF0)[position]]) * size
    else:
        half = 1 << (position - 3)  # bytes of zeros, then of ones
        pattern = (b"\x00" * half + b"\xff" * half) * (size // (2 * half))
    table = int.from_bytes(pattern, "little")
    return table & ((1 << (1 << width)) - 1)


@dataclass
class ExplicitGame:
    """All states and moves of the game of ``spec`` (state numbering: bit ``k`` of the state
    number is the ``k``-th unprimed variable of ``spec.variables``, inputs first)."""

    spec: SlugsinSpec
    # Formula -> table. Formulas are hash-consed, so a node is its own structural key.
    _tables: dict[Formula, int] = field(default_factory=dict, repr=False)

    def __post_init__(self) -> None:
        self.names = self.spec.variables
        self.n = len(self.names)
        self.n_in = len(self.spec.inputs)
        if self.n > MAX_BITS:
            raise ValueError(f"{self.n} bits is too many for the explicit reference solver")
        self.width = 2 * self.n
        self.full = (1 << (1 << self.width)) - 1
        # Index of a pair (s, t) = t + s * 2**n: primed bit k is index bit k,
        # unprimed bit k is index bit n + k.
        self.position = {name: self.n + k for k, name in enumerate(self.names)}
        self.position.update({name + "'": k for k, name in enumerate(self.names)})
        self.states = range(1 << self.n)
        self.all_states = (1 << (1 << self.n)) - 1  # bit set of every state
        self.input_mask = (1 << self.n_in) - 1

    # --- formula tables -------------------------------------------------------------
    def table(self, f: Formula) -> int:
        """The truth table of ``f`` over all pairs (bit ``s | t << n`` = value on (s, t))."""
        order: list[Formula] = []
        seen: set[Formula] = set()
        stack: list[tuple[Formula, bool]] = [(f, False)]
        while stack:  # post-order over the DAG
            node, done = stack.pop()
            if done:
                order.append(node)
            elif node not in seen and node not in self._tables:
                seen.add(node)
                stack.append((node, True))
                stack.extend((a, False) for a in node.args)
        for node in order:
            if node.op == "const":
                t = self.full if node.value else 0
            elif node.op == "var":
                t = _var_table(self.position[node.name], self.width)
            else:
                a = [self._tables[x] for x in node.args]
                t = {"not": lambda: self.full ^ a[0],
                     "and": lambda: a[0] & a[1],
                     "or": lambda: a[0] | a[1],
                     "xor": lambda: a[0] ^ a[1]}[node.op]()
            self._tables[node] = t
        return self._tables[f]

    def conjunction_table(self, formulas) -> int:
        t = self.full
        for f in formulas:
            t &= self.table(f)
        return t

    def row(self, table: int, s: int) -> int:
        """The bit set of the successors ``t`` with ``table`` true on ``(s, t)``."""
        return (table >> (s << self.n)) & self.all_states

    def rows(self, table: int) -> list[int]:
        """``[self.row(table, s) for s in self.states]``, computed in one pass."""
        if self.n < 3:
            return [self.row(table, s) for s in self.states]
        size = 1 << (self.n - 3)  # bytes per row
        raw = table.to_bytes(size << self.n, "little")
        return [int.from_bytes(raw[s * size:(s + 1) * size], "little") for s in self.states]

    def holds(self, table: int, s: int, t: int) -> bool:
        """Is ``table`` true on the pair ``(s, t)``?"""
        return bool((table >> (t + (s << self.n))) & 1)

    # --- the game ---------------------------------------------------------------------
    @cached_property
    def rho_e(self) -> int:
        return self.conjunction_table(self.spec.env_trans)

    @cached_property
    def rho_s(self) -> int:
        return self.conjunction_table(self.spec.sys_trans)

    @cached_property
    def env_goals(self) -> list[int]:
        return [self.table(f) for f in (self.spec.env_liveness or (TRUE,))]

    @cached_property
    def sys_goals(self) -> list[int]:
        return [self.table(f) for f in (self.spec.sys_liveness or (TRUE,))]

    @cached_property
    def moves(self) -> list[list[int]]:
        """``moves[s]``: for each next input ``x'`` the environment may pick from ``s``
        (in increasing order of ``x'``), the bit set of the successor states ``(x', y')``
        that SYS_TRANS allows (possibly empty: the system is then stuck)."""
        block = [0] * (1 << self.n_in)  # block[x]: bit set of the states with inputs x
        for t in self.states:
            block[self.input_part(t)] |= 1 << t
        result = []
        rho_s_rows = self.rows(self.rho_s)
        rho_e_rows = self.rows(self.rho_e)
        for s in self.states:
            allowed = rho_s_rows[s]
            # rho_e does not read next outputs (reader rule), so test it at y' = 0.
            result.append([allowed & block[x] for x in range(1 << self.n_in)
                           if (rho_e_rows[s] >> x) & 1])
        return result

    def cpre(self, target_row) -> int:
        """The bit set of states from which the system can force the next transition into
        ``target_row(s)`` (a bit set of successors) whatever legal input comes next."""
        result = 0
        for s in self.states:
            target = target_row(s)
            if all(succ & target for succ in self.moves[s]):
                result |= 1 << s
        return result

    @cached_property
    def winning(self) -> frozenset[int]:
        """The system's winning states ``Z`` (fixpoint in the module docstring)."""
        every = self.all_states
        env_rows = [self.rows(g) for g in self.env_goals]
        sys_rows = [self.rows(g) for g in self.sys_goals]
        z = every
        while True:
            new_z = every
            for goal in sys_rows:
                y = 0
                while True:
                    new_y = y
                    for assumption in env_rows:
                        x = every
                        while True:
                            new_x = self.cpre(lambda s: (goal[s] & z) | y | (~assumption[s] & x))
                            if new_x == x:
                                break
                            x = new_x
                        new_y |= x
                    if new_y == y:
                        break
                    y = new_y
                new_z &= y
            if new_z == z:
                return frozenset(t for t in self.states if (z >> t) & 1)
            z = new_z

    # --- initial conditions -----------------------------------------------------------
    def init_ok(self, s: int, section: str) -> bool:
        """Does state ``s`` satisfy the (unprimed) INIT section ``section``?"""
        table = self.conjunction_table(self.spec.section(section))
        return self.holds(table, s, 0)

    def env_initial_inputs(self) -> list[int]:
        return [x for x in range(1 << self.n_in) if self.init_ok(x, "ENV_INIT")]

    def realizable(self, robotics: bool = False) -> bool:
        """SLUGS's verdict (module docstring); ``robotics``: --sysInitRoboticsSemantics."""
        n_out = self.n - self.n_in
        win = self.winning
        for x in self.env_initial_inputs():
            candidates = [x | (y << self.n_in) for y in range(1 << n_out)]
            inits = [s for s in candidates if self.init_ok(s, "SYS_INIT")]
            if robotics:
                if not all(s in win for s in inits):
                    return False
            elif not any(s in win for s in inits):
                return False
        return True

    # --- helpers for strategy checks --------------------------------------------------
    def state_number(self, bits) -> int:
        """The state number of a list of 0/1 values in ``spec.variables`` order."""
        return sum(int(b) << k for k, b in enumerate(bits))

    def input_part(self, s: int) -> int:
        return s & self.input_mask


def solve(spec: SlugsinSpec, robotics: bool = False) -> bool:
    """Is ``spec`` realizable (SLUGS's semantics; ``robotics`` for
    --sysInitRoboticsSemantics)? Raises ValueError past ``MAX_BITS`` bits."""
    return ExplicitGame(spec).realizable(robotics)
