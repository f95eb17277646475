"""An explicit-state model of SLUGS's assumption analyses, the independent truth for them.

For ``--analyzeSafetyLivenessInteraction``, ``--computeWeakenedSafetyAssumptions`` and
``--analyzeAssumptions`` it computes, on a small game whose states are all enumerated, the
report SLUGS writes on standard output (SLUGS a188d83: the definitions of the three analyses,
their fixpoints and their output format; docs/slugs.md, "The assumption analyses", states
them as formulas). Nothing is shared with the C++ code in slugs/src: states are numbers,
sets are Python integers used as bit sets, and every operator is a transcription of its
definition over them.

An :class:`Arena` holds a game by rows: for a state ``s`` (bit ``k`` of the number is bit
``k`` of ``spec.variables``, inputs first), ``rho_e[s]``/``rho_s[s]``/goal rows are the bit
sets of the successors ``t`` the formula allows on the transition ``(s, t)``; ``env_init``
and ``sys_init`` are bit sets of states. Everything an analysis replaces (a dropped part is
TRUE, a list of goals can be empty) is a field of the arena.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

from .reference import ExplicitGame


@dataclass(frozen=True)
class Arena:
    n: int  # bits of a state
    n_in: int  # input bits (the low bits of a state number)
    rho_e: tuple[int, ...]
    rho_s: tuple[int, ...]
    env_goals: tuple[tuple[int, ...], ...]
    sys_goals: tuple[tuple[int, ...], ...]
    env_init: int
    sys_init: int

    @property
    def states(self) -> range:
        return range(1 << self.n)

    @property
    def every(self) -> int:
        return (1 << (1 << self.n)) - 1

    def true_rows(self) -> tuple[int, ...]:
        return tuple(self.every for _ in self.states)

    def blocks(self) -> list[int]:
        """blocks[x]: the bit set of the states whose inputs are x."""
        out = [0] * (1 << self.n_in)
        for t in self.states:
            out[t & ((1 << self.n_in) - 1)] |= 1 << t
        return out

    def cpre(self, target) -> int:
        """The states s from which, for every next input x' that rho_e allows (it never reads
        next outputs), some next output y' with rho_s(s, (x', y')) lands in ``target(s)``
        (a bit set of successors)."""
        blocks = self.blocks()
        result = 0
        for s in self.states:
            row = target(s) & self.rho_s[s]
            if all(row & b for b in blocks if self.rho_e[s] & b):
                result |= 1 << s
        return result

    def distances(self):
        """SLUGS's fixpoint, every iterate kept: returns ``(Z, distance, paths)`` where, in
        the last iteration of nu Z, ``distance[j]`` lists the values of mu Y of goal j after
        each round (the last round repeats the fixpoint) and ``paths[j]`` the transitions of
        each round: for each state s the bit set, united over environment goals i, of
        rho_s & (live | (!J^e_i & X_i')) with live = (J^s_j & Z') | Y'."""
        every = self.every
        z = every
        while True:
            distance, paths = [], []
            new_z = every
            for goal in self.sys_goals:
                y, dj, pj = 0, [], []
                while True:
                    live = [(goal[s] & z) | y for s in self.states]
                    new_y, found = y, [0] * len(live)
                    for assumption in self.env_goals:
                        x = every
                        while True:
                            new_x = self.cpre(lambda s: live[s] | (~assumption[s] & x))
                            if new_x == x:
                                break
                            x = new_x
                        new_y |= x
                        for s in self.states:
                            found[s] |= self.rho_s[s] & (live[s] | (~assumption[s] & x & every))
                    done = new_y == y
                    y = new_y
                    dj.append(y)
                    pj.append(tuple(found))
                    if done:
                        break
                distance.append(dj)
                paths.append(pj)
                new_z &= y
            if new_z == z:
                return z, distance, paths
            z = new_z

    def winning(self) -> int:
        return self.distances()[0]

    def standard_initial(self, w: int) -> bool:
        """forall x. theta_e(x) -> exists y. theta_s(x, y) & (x, y) in w."""
        mask = (1 << self.n_in) - 1
        good = {s & mask for s in self.states if (self.sys_init & w) >> s & 1}
        return all(s & mask in good for s in self.states if self.env_init >> s & 1)

    def robotics_initial(self, w: int) -> bool:
        """theta_e & theta_s -> w."""
        return self.env_init & self.sys_init & ~w == 0

    def with_failure_bit(self) -> Arena:
        """The arena with one more output f (the top bit): rho_s becomes f' <-> (!rho_s | f),
        the goal !f' is added, the rest ignores f."""
        half = 1 << self.n  # successors with f' = 1 are the upper half
        lower = (1 << half) - 1

        def lift(row: int) -> int:
            return row | (row << half)

        rho_s = []
        for f in (0, 1):
            for s in self.states:
                rho_s.append(lower << half if f else (self.rho_s[s] | ((lower & ~self.rho_s[s]) << half)))
        double = lambda rows: tuple(lift(r) for r in rows) * 2  # noqa: E731
        return Arena(self.n + 1, self.n_in, double(self.rho_e), tuple(rho_s),
                     tuple(double(g) for g in self.env_goals),
                     tuple(double(g) for g in self.sys_goals) + (tuple([lower] * (2 * half)),),
                     lift(self.env_init), lift(self.sys_init))


def arena_of(game: ExplicitGame) -> Arena:
    """The arena of an :class:`ExplicitGame`."""
    def init_set(section: str) -> int:
        rows = game.rows(game.conjunction_table(game.spec.section(section)))
        return sum(1 << s for s in game.states if rows[s] & 1)
    return Arena(game.n, game.n_in, tuple(game.rows(game.rho_e)), tuple(game.rows(game.rho_s)),
                 tuple(tuple(game.rows(g)) for g in game.env_goals),
                 tuple(tuple(game.rows(g)) for g in game.sys_goals),
                 init_set("ENV_INIT"), init_set("SYS_INIT"))


# --- --analyzeSafetyLivenessInteraction --------------------------------------------------

_RULE = "+--------+----------+--------+----------++---------------------+--------------------+\n"


def safety_liveness_report(arena: Arena) -> str:
    """SLUGS's --analyzeSafetyLivenessInteraction report (docs/slugs.md)."""
    out = ["Realizability matrix when activating/deactivating some specification parts:\n\n",
           "+-------------------+-------------------++------------------------------------------+\n",
           "| Assumptions       | Guarantees        || Results                                  |\n",
           _RULE,
           "| Safety | Liveness | Safety | Liveness || Classical semantics | Robotics semantics |\n", _RULE]
    true_rows = arena.true_rows()
    classical, robotics = [], []
    for k in range(16):
        sa, la, sg, lg = (bool(k & b) for b in (8, 4, 2, 1))
        part = replace(arena, rho_e=arena.rho_e if sa else true_rows, env_goals=arena.env_goals if la else (true_rows,),
                       rho_s=arena.rho_s if sg else true_rows, sys_goals=arena.sys_goals if lg else (true_rows,))
        w = part.winning()
        classical.append(part.standard_initial(w))
        robotics.append(part.robotics_initial(w))
        mark = lambda on, width: ("+" if on else "-").center(width)  # noqa: E731
        out.append(f"| {mark(sa, 7)}| {mark(la, 9)}| {mark(sg, 7)}| {mark(lg, 9)}|| "
                   f"{' ' * 9}{'yes ' if classical[k] else 'no  '}{' ' * 7}| "
                   f"{' ' * 8}{'yes ' if robotics[k] else 'no  '}{' ' * 7}|\n")
    out.append(_RULE + "\n")
    if not (classical[15] and robotics[15]):
        ext = arena.with_failure_bit()
        w = ext.winning()
        c, r = ext.standard_initial(w), ext.robotics_initial(w)
        out.append("With a non-strict implication,\n")
        out.append("- the specification becomes realizable in the non-robotics semantics,\n" if c and not classical[15]
                   else "- nothing changes in the non-robotics semantics,\n")
        out.append("- and the specification becomes realizable in the robotics semantics.\n\n" if r and not robotics[15]
                   else "- and nothing changes in the robotics semantics, either.\n\n")
    note = "Note that with only the safety assumptions and guarantees, "
    blocks = arena.blocks()
    mask = (1 << arena.n_in) - 1
    if not classical[10]:
        # E_{k+1} = E_k | {s | some allowed x' such that every y' is forbidden or lands in E_k}
        e, before, round_, found = 0, None, 0, -1
        while e != before and found == -1:
            before = e
            for s in arena.states:
                if any(arena.rho_e[s] & b and not (arena.rho_s[s] & b & ~before) for b in blocks):
                    e |= 1 << s
            round_ += 1
            # exists x. forall y. !theta_s | (theta_e & E)
            good = lambda s: not (arena.sys_init >> s & 1) or (arena.env_init & e) >> s & 1  # noqa: E731
            if any(all(good(s) for s in arena.states if s & mask == x) for x in range(1 << arena.n_in)):
                found = round_
        if found > -1:
            out.append(note + f"the environment can falsify the system's specification within {found} steps.\n")
            if arena.env_init & arena.sys_init & e == 0:
                out.append("However, there is no corresponding strategy that starts from a position that satisfies "
                           "all initialization constraints\n")
        else:
            out.append(note + "the environment can't falsify the system's specification.\n")
    else:
        a, before, round_, found = 0, None, 0, -1
        while a != before:
            before = a
            a |= arena.cpre(lambda s: before)
            round_ += 1
            if found == -1 and arena.standard_initial(a):
                found = round_
        out.append(note + (f"the system can falsify the environment's specification within {found} steps.\n"
                           if found > -1 else "the system can't falsify the environment's specification.\n"))
    return "".join(out)


# --- --computeWeakenedSafetyAssumptions ----------------------------------------------------

def declared_names(text: str) -> list[str]:
    """The bit names in the order the .slugsin text declares them (SLUGS's variable order)."""
    names, section = [], None
    for raw in text.splitlines():
        line = raw.strip()
        if not line or line.startswith("#"):
            continue
        if line.startswith("["):
            section = line
        elif section in ("[INPUT]", "[OUTPUT]"):
            names.append(line)
    return names


class Tables:
    """Boolean functions of SLUGS's variables (every bit, unprimed and primed) as the truth
    tables of :class:`ExplicitGame` (one bit per pair (s, t))."""

    def __init__(self, game: ExplicitGame, text: str):
        self.game = game
        self.full = game.full
        self.vars = []  # (name as SLUGS prints it, position of its bit in a pair's index)
        for name in declared_names(text):
            self.vars.append((name, game.position[name]))
            self.vars.append((name + "'", game.position[name + "'"]))
        self.masks = [self.var(p) for _, p in self.vars]

    def var(self, position: int) -> int:
        return sum(1 << i for i in range(1 << self.game.width) if i >> position & 1)

    def exists(self, table: int, k: int) -> int:
        """exists v_k. table."""
        shift, mask = 1 << self.vars[k][1], self.masks[k]
        low = (table & ~mask & self.full) | ((table & mask) >> shift)
        return low | (low << shift)

    def literal(self, k: int, sign: int) -> int:
        return self.masks[k] if sign > 0 else self.full & ~self.masks[k]

    def is_input(self, k: int) -> bool:
        return self.vars[k][0].rstrip("'") in self.game.spec.inputs

    def primed(self, k: int) -> bool:
        return self.vars[k][0].endswith("'")


def weakened_safety_report(game: ExplicitGame, text: str) -> str:
    """SLUGS's --computeWeakenedSafetyAssumptions report (slugs/src/weakened_safety.hpp
    lists the five steps; they are transcribed here over truth tables)."""
    tab = Tables(game, text)
    base = arena_of(game)
    full = tab.full

    def realizable(a: int) -> bool:
        arena = replace(base, rho_e=tuple(game.rows(a)))
        return arena.standard_initial(arena.winning())

    a = game.rho_e
    nv = len(tab.vars)
    for input_, primed in ((True, True), (False, False), (True, False)):
        for k in range(nv):
            if tab.is_input(k) == input_ and tab.primed(k) == primed:
                weaker = tab.exists(a, k)
                if realizable(weaker):
                    a = weaker
    by_length: dict[int, list[tuple[tuple[int, ...], int]]] = {}
    while a != full:
        c = full & ~a
        for k in range(nv):
            zero = c & ~tab.masks[k]
            c = c & tab.masks[k] if zero == 0 else zero
        lits = []
        for k in range(nv):
            wider = tab.exists(c, k)
            if wider & a == 0:
                lits.append(0)
                c = wider
            else:
                lits.append(1 if c & tab.masks[k] == 0 else -1)
        by_length.setdefault(sum(1 for x in lits if x), []).append((tuple(lits), full & ~c))
        a |= c
    kept, kept_lits = full, set()
    lengths = sorted(by_length, reverse=True)
    for li, length in enumerate(lengths):
        group = by_length[length]
        for k, (lits, clause) in enumerate(group):
            rest = full
            for _, later in group[k + 1:]:
                rest &= later
            for shorter in lengths[li + 1:]:
                for _, later in by_length[shorter]:
                    rest &= later
            if not realizable(rest & kept):
                kept &= clause
                kept_lits.add(lits)

    def clause_table(lits) -> int:
        t = 0
        for k, sign in enumerate(lits):
            if sign:
                t |= tab.literal(k, sign)
        return t

    shortened, before = set(), full
    pending = sorted(kept_lits)
    while pending:
        clause = pending.pop(0)
        others = clause_table(clause) if pending else full
        result, committed = [], 0
        for i in range(nv):
            rest = committed | clause_table([0] * (i + 1) + list(clause[i + 1:]))
            literal = tab.literal(i, 1 if clause[i] > 0 else -1)
            context = before & others
            if context & rest == context & (rest | literal):
                result.append(0)
            else:
                committed |= literal
                result.append(clause[i])
        before &= committed
        shortened.add(tuple(result))
    lines = ["# Simplified safety assumption CNF clauses:\n"]
    for clause in sorted(shortened):
        lines.append("".join(("!" if sign < 0 else "") + tab.vars[k][0] + " " for k, sign in enumerate(clause) if sign)
                     + "\n")
    lines.append("# End of list\n")
    return "".join(lines)


# --- --analyzeAssumptions --------------------------------------------------------------------

def assumption_names(text: str) -> tuple[list[str], list[str]]:
    """SLUGS's names of the ENV_TRANS and ENV_LIVENESS lines: the text of a "## name" comment
    (trimmed) that comes before the line with no declaration or formula line in between,
    else "Safety Assumption k" / "Liveness Assumption k"."""
    safety, liveness, section, pending = [], [], None, ""
    for raw in text.splitlines():
        line = raw.strip()
        if line.startswith("##"):
            pending = line[2:].strip()
            continue
        if not line or line.startswith("#"):
            continue
        if line.startswith("["):
            section = line
            continue
        if section == "[ENV_TRANS]":
            safety.append(pending or f"Safety Assumption {len(safety) + 1}")
        elif section == "[ENV_LIVENESS]":
            liveness.append(pending or f"Liveness Assumption {len(liveness) + 1}")
        pending = ""
    if not liveness:
        liveness.append("Automatically added TRUE liveness assumption")
    return safety, liveness


def _most_general_reachable(arena: Arena, paths) -> int:
    """Positions reachable from theta_e & theta_s when goal j's strategy takes, from each
    position and next input, the transitions of the first mu Y round that has any for them,
    and the goal switches after a J^s_j transition."""
    blocks = arena.blocks()
    strategy = []
    for rounds in paths:
        rows, covered = [0] * len(arena.states), set()  # covered: (s, x') pairs
        for found in rounds:
            for s in arena.states:
                for x, b in enumerate(blocks):
                    if found[s] & b and (s, x) not in covered:
                        rows[s] |= found[s] & b
                        covered.add((s, x))
        strategy.append(rows)
    switch = arena.env_init & arena.sys_init
    reached = switch
    while True:
        every = reached
        for j, rows in enumerate(strategy):
            inner = switch
            while True:
                wider = inner
                for s in arena.states:
                    if inner >> s & 1:
                        switch |= rows[s] & arena.sys_goals[j][s]
                        wider |= rows[s]
                if wider == inner:
                    break
                inner = wider
            every |= inner
        if every == reached:
            return reached
        reached = every


def assumptions_report(game: ExplicitGame, text: str) -> str:
    """SLUGS's --analyzeAssumptions report (slugs/src/analyze_assumptions.hpp states it)."""
    arena = arena_of(game)
    z, ref_distance, ref_paths = arena.distances()
    if not arena.standard_initial(z):
        return "Starting with an unrealizable specification --> Analyzing the assumptions does not make sense.\n"
    out = ["Starting with a realizable specification (in the standard GR(1) semantics).\n\n"]
    reachable = _most_general_reachable(arena, ref_paths)
    safety_names, liveness_names = assumption_names(text)

    def judge(part: Arena, redundant: bool) -> str:
        w, distance, _ = part.distances()
        if not part.standard_initial(w):
            return "is crucially needed.\n"
        if w != z and w & ~z == 0:
            e = arena.env_init
            if w & e != z & e and w & e & ~(z & e) == 0:
                return "makes more positions winning, which helps for satisfying the GR(1) robotics semantics.\n"
            return "makes more positions winning, but without any effect of the GR(1) robotics semantics.\n"
        if redundant:
            return "is redundant and implied by the other safety assumptions.\n"
        needs = []
        for j, rounds in enumerate(distance):
            ref = ref_distance[j]
            differing = [ref[min(len(ref) - 1, k)] & ~y for k, y in enumerate(rounds) if ref[min(len(ref) - 1, k)] != y]
            if differing:
                needs.append(str(j) + ("" if any(d & reachable for d in differing)
                                       else " (but not in most general stategy)"))
        return f"makes reaching the system goals {', '.join(needs)} easier for the system.\n" if needs \
            else "is superfluous.\n"

    lines = [game.table(f) for f in game.spec.env_trans]
    for i, name in enumerate(safety_names):
        rest = game.full
        for k, t in enumerate(lines):
            if k != i:
                rest &= t
        out.append(f'"{name}" ' + judge(replace(arena, rho_e=tuple(game.rows(rest))), rest == game.rho_e))
    true_rows = arena.true_rows()
    for i, name in enumerate(liveness_names):
        goals = arena.env_goals[:i] + arena.env_goals[i + 1:]
        out.append(f'"{name}" ' + judge(replace(arena, rho_e=true_rows, env_goals=goals), False))
    return "".join(out)
