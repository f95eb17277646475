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

import re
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
