"""An explicit-state model of SLUGS's strategy extensions, the independent truth for them.

On top of tests/slugs/reference.py's :class:`ExplicitGame` (every state enumerated, sets as
bit sets) it transcribes, from their definitions, what SLUGS writes for

- ``--explicitStrategy`` (with ``--simpleRecovery``, ``--jsonOutput``),
- ``--biasForAction`` (through the transition sets it prefers),
- ``--extractExplicitPermissiveStrategy``,

so that tests can compare our binary's bytes with it without a real SLUGS (nothing is
shared with the C++ code in slugs/src). The definitions (SLUGS a188d83's documentation and
its strategy-extraction construction, Bloem et al., JCSS 2012, Sec. 5):

Preferred transition sets. The triple fixpoint is iterated literally, the inner nu X from
the set of all states, and in every outer iteration the list of sets of goal j is rebuilt
(the last outer iteration's lists are the result): in each iteration of mu Y, with
``live = (J^s_j & Z') | Y'``, for each environment goal i the set
``rho_s & (live | (!J^e_i & X_i'))`` at the nu X fixpoint. ``--biasForAction`` puts before
them, in each mu Y iteration, the sets ``rho_s & (live | B_m')`` of the least fixpoint
``B_0 = Y, B_{m+1} = cpre(live | B_m')`` (each iterate, the last included), and the next Y
is ``B | X_1 | ... | X_n``.

Explicit strategy. The strategy for goal j answers a state and a next input with the moves
of the first set that has one; the system takes the smallest next output (lexicographic in
declaration order, first bit most significant, 0 < 1). Nodes (state, j) are numbered
breadth-first from the initial states (Z & ENV_INIT & SYS_INIT, or Z & SYS_INIT with
recovery; lexicographic order, rank 0); successors follow the next inputs in lexicographic
order, those ENV_TRANS allows (with recovery: every input the strategy answers); the rank
moves past every system goal the transition fulfils, cyclically, one lap at most.

Permissive strategy. From a state, goal j's sets are united in order up to and including the
first after which every allowed input has a move; every allowed (input, output) of the union
is a successor, in lexicographic order. Initial nodes: all of Z, rank 0.
"""

from __future__ import annotations

import json
from collections import deque

from .reference import ExplicitGame


class ExtensionModel:
    """SLUGS's extension outputs for ``game`` (an :class:`ExplicitGame`)."""

    def __init__(self, game: ExplicitGame, bias: bool = False):
        self.g = game
        n, n_in = game.n, game.n_in
        self.n_out = n - n_in
        self.block = [0] * (1 << n_in)  # block[x]: the states with inputs x
        for t in game.states:
            self.block[t & game.input_mask] |= 1 << t
        self.rho_s = game.rows(game.rho_s)
        rho_e = game.rows(game.rho_e)
        # allowed[s]: next inputs ENV_TRANS allows from s (it does not read next outputs).
        self.allowed = [[x for x in range(1 << n_in) if (rho_e[s] >> x) & 1] for s in game.states]
        self.env_goals = [game.rows(t) for t in game.env_goals]
        self.sys_goals = [game.rows(t) for t in game.sys_goals]
        self.sets = self._preferred(bias)

    # --- the fixpoint -----------------------------------------------------------------
    def cpre(self, target) -> int:
        """States from which every allowed next input has a SYS_TRANS move into ``target(s)``."""
        result = 0
        for s in self.g.states:
            t = target(s) & self.rho_s[s]
            if all(t & self.block[x] for x in self.allowed[s]):
                result |= 1 << s
        return result

    def _preferred(self, bias: bool):
        """The last outer iteration's lists of sets, per goal: functions s -> successor bit set."""
        every = self.g.all_states
        z = every
        while True:
            sets = []
            new_z = every
            for goal in self.sys_goals:
                mine = []
                y = 0
                while True:
                    def live(s, y=y, goal=goal, z=z):
                        return (goal[s] & z) | y
                    good = y
                    if bias:
                        b = y
                        while True:
                            f = (lambda s, live=live, b=b: live(s) | b)
                            mine.append(f)
                            b_next = self.cpre(f)
                            if b_next == b:
                                break
                            b = b_next
                        good = b
                    for assumption in self.env_goals:
                        x = every
                        while True:
                            f = (lambda s, live=live, x=x, a=assumption: live(s) | (~a[s] & x))
                            x_next = self.cpre(f)
                            if x_next == x:
                                break
                            x = x_next
                        mine.append(f)
                        good |= x
                    if good == y:
                        break
                    y = good
                sets.append(mine)
                new_z &= y
            if new_z == z:
                self.z = z
                return sets
            z = new_z

    # --- orders -------------------------------------------------------------------------
    def _key(self, value: int, width: int):
        return tuple((value >> k) & 1 for k in range(width))

    def _bits(self, s: int) -> list[int]:
        return [(s >> k) & 1 for k in range(self.g.n)]

    def _next_rank(self, j: int, s: int, t: int) -> int:
        n = len(self.sys_goals)
        r = j
        for _ in range(n):
            if not (self.sys_goals[r][s] >> t) & 1:
                break
            r = (r + 1) % n
        return r

    def _init(self, section: str) -> set[int]:
        return {s for s in self.g.states if self.g.init_ok(s, section)}

    # --- strategies ------------------------------------------------------------------------
    def deterministic_moves(self, s: int, j: int, recovery: bool) -> list[int]:
        """The successor states of (s, j), in order of their next inputs."""
        result = []
        inputs = range(1 << self.g.n_in) if recovery else self.allowed[s]
        for x in sorted(inputs, key=lambda v: self._key(v, self.g.n_in)):
            for f in self.sets[j]:
                m = f(s) & self.rho_s[s] & self.block[x]
                if m:
                    outs = [t for t in self.g.states if (m >> t) & 1]
                    result.append(min(outs, key=lambda t: self._key(t >> self.g.n_in, self.n_out)))
                    break
        return result

    def permissive_moves(self, s: int, j: int) -> list[int]:
        union = 0
        for f in self.sets[j]:
            union |= f(s) & self.rho_s[s]
            if all(union & self.block[x] for x in self.allowed[s]):
                break
        allowed = 0
        for x in self.allowed[s]:
            allowed |= self.block[x]
        return sorted((t for t in self.g.states if ((union & allowed) >> t) & 1),
                      key=lambda t: self._key(t, self.g.n))

    def nodes(self, recovery: bool = False, permissive: bool = False, initial=None):
        """[(state, rank, [successor node numbers])] in numbering order."""
        if initial is None:
            if permissive:
                initial = {s for s in self.g.states if (self.z >> s) & 1}
            else:
                initial = {s for s in self._init("SYS_INIT") if (self.z >> s) & 1}
                if not recovery:
                    initial &= self._init("ENV_INIT")
        index: dict[tuple[int, int], int] = {}
        order: list[tuple[int, int]] = []
        todo: deque[int] = deque()

        def intern(s, j):
            if (s, j) not in index:
                index[(s, j)] = len(order)
                order.append((s, j))
                todo.append(index[(s, j)])
            return index[(s, j)]

        for s in sorted(initial, key=lambda v: self._key(v, self.g.n)):
            intern(s, 0)
        result = []
        while todo:
            s, j = order[todo.popleft()]
            succ = self.permissive_moves(s, j) if permissive else self.deterministic_moves(s, j, recovery)
            result.append((s, j, [intern(t, self._next_rank(j, s, t)) for t in succ]))
        return result

    # --- SLUGS's layouts --------------------------------------------------------------------
    def text(self, recovery: bool = False) -> str:
        names = self.g.names
        out = []
        for k, (s, j, succ) in enumerate(self.nodes(recovery)):
            bits = ", ".join(f"{n}:{b}" for n, b in zip(names, self._bits(s)))
            out.append(f"State {k} with rank {j} -> <{bits}>\n\tWith successors : {', '.join(map(str, succ))}\n")
        return "".join(out)

    def json_text(self, recovery: bool = False) -> str:
        nodes = self.nodes(recovery)
        out = ['{"version": 0,\n "slugs": "0.0.1",\n\n "variables": [',
               ", ".join(json.dumps(n) for n in self.g.names), '],\n\n "nodes": {\n']
        for k, (s, j, succ) in enumerate(nodes):
            out.append(f'"{k}": {{\n\t"rank": {j},\n\t"state": [{", ".join(map(str, self._bits(s)))}],\n'
                       f'\t"trans": [{", ".join(map(str, succ))}]\n}}{"," if k + 1 < len(nodes) else ""}\n\n')
        out.append("}}\n")
        return "".join(out)

    def permissive_text(self) -> str:
        names = self.g.names
        out = []
        for k, (s, j, succ) in enumerate(self.nodes(permissive=True)):
            out.append(f"State {k} with rank {j}\n")
            out.append(", ".join(f"{n}:{b}" for n, b in zip(names, self._bits(s))) + "\n")
            out.extend(f"{t}\n" for t in succ)
            out.append("\n")
        return "".join(out)
