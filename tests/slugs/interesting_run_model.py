"""An explicit-state model of SLUGS's ``--computeInterestingRunOfTheSystem``: the truth for
tests/slugs/test_traces.py (nothing shared with slugs/src).

Definitions (SLUGS a188d83's interesting-run extension; docs/slugs.md, "The interesting
run"), over :class:`tests.slugs.extensions_model.ExtensionModel`'s enumeration:

- The system plays, for its goal j, the positional strategy of the preferred sets: from
  state s with next input x, the successors of the first set of goal j that has a
  SYS_TRANS move with input x.
- The environment first avoids deadlocks: D is the largest set of states from which some
  allowed input has every SYS_TRANS answer in D (answers into D: N(s)); then for its goal i
  it plays the attractor of "goal i holds, or A", inside N: A_0 = {}, M_{k+1}(s) = the
  successors t such that every answer t' with t's inputs satisfies rho_s -> (J^e_i(s,t')
  or t' in A_k) and t' in N(s); A_{k+1} = {s | M_{k+1}(s) != {}}. From a state first
  reached at step k+1 it plays M_{k+1}; from outside A, anything.
- From the lexicographically smallest state of Z & ENV_INIT & SYS_INIT, each step has the
  successors T allowed by ENV_TRANS, the system's and the environment's choices; an edge
  and the next state are picked from T independently, bit by bit (variable order), with a
  coin per bit from glibc's unseeded rand() (odd: try 0 first). 100 steps, or until T is
  empty. A goal is fulfilled when the edge is strictly inside it (so an empty edge fulfils
  every goal that is not FALSE; an edge equal to the goal does not).

The table layout is SLUGS's (right-aligned columns, each followed by a space). The last
row's environment-goal flags are read out of bounds by SLUGS (their values vary from run
to run); the model gives the value SLUGS shows for full 100-step runs: not fulfilled, no
violation.
"""

from __future__ import annotations

from .extensions_model import ExtensionModel

NO_INITIAL = ("There is no position that is winning for the system and that satisfies both the "
              "initialization assumptions and the initialization guarantees.\n")


class GlibcRand:
    """glibc's rand() with its default seed 1 (the TYPE_3 additive feedback generator,
    as documented for random_r): r_0 = seed, r_i = 16807 r_{i-1} mod (2^31 - 1) for
    i < 31, r_i = r_{i-31} for i = 31..33, then r_i = r_{i-31} + r_{i-3} mod 2^32; the
    k-th output is r_{k+344} >> 1."""

    def __init__(self, seed: int = 1):
        r = [seed]
        for i in range(1, 31):
            r.append((16807 * r[-1]) % 2147483647)
        r += r[:3]
        self.r = r
        for _ in range(310):
            self._next()

    def _next(self) -> int:
        v = (self.r[-31] + self.r[-3]) & 0xFFFFFFFF
        self.r.append(v)
        del self.r[0]
        return v

    def __call__(self) -> int:
        return self._next() >> 1


class InterestingRunModel:
    def __init__(self, model: ExtensionModel):
        self.m = model
        self.g = model.g

    # --- the players ---------------------------------------------------------------------
    def sys_successors(self, j: int, s: int, x: int) -> int:
        for f in self.m.sets[j]:
            moves = f(s) & self.m.rho_s[s] & self.m.block[x]
            if moves:
                return moves
        return 0

    def env_strategies(self) -> list[list[int]]:
        """E[i][s]: the bit set of successors the environment may choose for goal i."""
        g, m = self.g, self.m
        n_in = g.n_in
        states = list(g.states)
        every_input = range(1 << n_in)

        def answers_in(s, x, good_row):
            # every SYS_TRANS answer with inputs x lies in good_row
            return (m.rho_s[s] & m.block[x]) & ~good_row == 0

        d = g.all_states
        while True:
            n = [0] * len(states)
            for s in states:
                for x in m.allowed[s]:
                    if answers_in(s, x, d):
                        n[s] |= m.block[x]
            d_new = sum(1 << s for s in states if n[s])
            if d_new == d:
                break
            d = d_new
        result = []
        for goal in m.env_goals:
            a = 0
            moves = [0] * len(states)
            while True:
                mk = [0] * len(states)
                for s in states:
                    good = (goal[s] | a) & n[s]
                    for x in every_input:
                        if answers_in(s, x, good):
                            mk[s] |= m.block[x]
                a_new = sum(1 << s for s in states if mk[s])
                for s in states:
                    if (a_new >> s) & 1 and not (a >> s) & 1:
                        moves[s] |= mk[s]
                if a_new == a:
                    break
                a = a_new
            result.append([moves[s] if (a >> s) & 1 else g.all_states for s in states])
        return result

    # --- the play ------------------------------------------------------------------------
    def pick(self, succ: int, rand: GlibcRand) -> int | None:
        """One state of the bit set ``succ`` (None if empty), chosen bit by bit."""
        cands = [t for t in self.g.states if (succ >> t) & 1]
        for k in range(self.g.n):
            zero_first = rand() % 2 == 1
            want = 0 if zero_first else 1
            kept = [t for t in cands if (t >> k) & 1 == want]
            if kept:
                cands = kept
        return cands[0] if cands else None

    def _strictly_inside(self, table: int, s: int, t: int | None) -> bool:
        if t is None:
            return table != 0
        single = table & (table - 1) == 0
        return self.g.holds(table, s, t) and not (single and table == 1 << (t + (s << self.g.n)))

    def rows(self):
        """[(state or None, env goal, env done, env violated, sys goal, sys done)]."""
        g, m = self.g, self.m
        init = [s for s in g.states if (m.z >> s) & 1 and g.init_ok(s, "ENV_INIT") and g.init_ok(s, "SYS_INIT")]
        if not init:
            return None
        env = self.env_strategies()
        rho_e_rows = g.rows(g.rho_e)
        rand = GlibcRand()
        state = min(init, key=lambda v: m._key(v, g.n))
        i = j = 0
        out = []
        for _ in range(100):
            succ = 0
            for x in range(1 << g.n_in):
                succ |= self.sys_successors(j, state, x)
            succ &= env[i][state]
            allowed = 0
            for x in m.allowed[state]:
                allowed |= m.block[x]
            succ &= allowed
            edge = self.pick(succ, rand)
            sys_done = self._strictly_inside(g.sys_goals[j], state, edge)
            env_done = self._strictly_inside(g.env_goals[i], state, edge)
            violated = not self._strictly_inside(g.rho_e, state, edge)
            out.append((state, i, env_done, violated, j, sys_done))
            i = (i + 1) % len(g.env_goals) if env_done else i
            j = (j + 1) % len(g.sys_goals) if sys_done else j
            nxt = self.pick(succ, rand)
            if nxt is None:
                prev = state
                out.append((None, i, False, False, j, False, rho_e_rows[prev] == 0))
                return out
            state = nxt
        out.append((state, i, False, False, j, False))
        return out

    # --- SLUGS's table -----------------------------------------------------------------------
    def text(self) -> str:
        rows = self.rows()
        if rows is None:
            return NO_INITIAL
        g = self.g
        names = g.names
        grouped = [("@" in n) for n in names]
        groups: dict[str, list] = {}
        masters = {}
        for b, name in enumerate(names):
            at = name.find("@")
            if at < 0 or at == len(name) - 1:
                continue
            key = name[:at]
            if name[at + 1:at + 3] == "0.":
                groups[key] = [int(name[at + 3:].split(".")[0]), b]
                masters[b] = key
            else:
                groups[key].append(b)

        def cells(s, inputs):
            side = [b for b in range(g.n) if (b < g.n_in) == inputs]
            out = [("" if (s >> b) & 1 else "!") + names[b] for b in side if not grouped[b]]
            for b in side:
                if b in masters:
                    low, *bits = groups[masters[b]]
                    value = sum(((s >> v) & 1) << k for k, v in enumerate(bits))
                    out.append(f"{masters[b]}={value + low}")
            return out

        table = []
        n_inputs = len(cells(rows[0][0], True))
        for row in rows:
            state, i, env_done, violated, j, sys_done = row[:6]
            line = [f"{i}{'+' if env_done else ' '}{' (safety prop. violation)' if violated else ''}", "|",
                    f"{j}{'+' if sys_done else ' '}", "|"]
            if state is None:
                line.append("Env.Loses" if row[6] else "Sys.Loses")
                line += [""] * (len(table[0]) - len(line))
            else:
                line += cells(state, True) + ["|"] + cells(state, False)
            table.append(line)
        width = [max([8, 1, 8, 1][k] if k < 4 else 0, *(len(r[k]) for r in table)) for k in range(len(table[0]))]
        in_pad = sum(w + 1 for w in width[4:4 + n_inputs]) - 5
        out_pad = sum(w + 1 for w in width[5 + n_inputs:]) - 7
        text = ("Env.L.A. | Sys.L.G. | Input" + " " * max(0, in_pad) + "| Output" + " " * max(0, out_pad) +
                "\n---------+----------+-" + "-" * max(0, in_pad + 5) + "+" + "-" * max(0, out_pad + 7) + "\n")
        for line in table:
            text += "".join(c.rjust(w) + " " for c, w in zip(line, width)) + "\n"
        return text + "\n"
