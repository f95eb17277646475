"""A short, readable summary of an environment counterstrategy: one play of it.

A counterstrategy (SLUGS's ``--counterStrategy``, docs/slugs.md; see slugs/src/counter.hpp)
is a graph of states with rank ``(i,j)``: ``j`` is the system goal the environment
prevents, ``i`` the environment goal it pursues. The environment wins a play either by
keeping the system away from goal ``j`` forever (an infinite play, a *lasso*: a stem from
an initial state to a cycle that avoids goal ``j``; in the dual fixpoint of Koenighofer,
Hofferek, Bloem, STTT 2013, a play stays in one layer of Z only while goal j is not met,
so such cycles are what the environment forces) or by leaving the system no legal move (a
finite play ending in a state ``With no successors``, a *deadlock*).

:func:`lasso` finds the lasso with the shortest stem (breadth-first from the initial states
in state order, successors in listed order), then the shortest goal-free cycle through its
last state; ties go to the earlier state. :func:`frontier_deadlock` finds, among the
deadlocks, the one at the edge of what the environment lets the system reach: the deadlock
whose least frequent input value (over all states of the strategy) is the rarest, ties to
the shallower, then earlier, state; on a map that is where the robot gets furthest before
it is stuck. :func:`summary` renders both, at most ``max_lines`` lines.
"""

from __future__ import annotations

import re
from collections import Counter, deque
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

from synthesis.slugsin_reader import SlugsinSpec, evaluate

from .model import VarInfo
from .strategy import CounterState, show_values

MAX_CANDIDATES = 2000  # states tried as the start of the lasso's cycle, in breadth-first order
_RANK = re.compile(r"^\(\s*(\d+)\s*,\s*(\d+)\s*\)$")


def rank_goal(st: CounterState) -> int:
    """The system goal ``j`` of a ``(i,j)`` rank (0 for a rank we cannot read)."""
    m = _RANK.match(st.rank.strip())
    return int(m.group(2)) if m else 0


def _holds(formulas: Sequence, bits: dict[str, bool]) -> bool | None:
    """All ``formulas`` true under ``bits`` (None when the bits do not decide them)."""
    try:
        return all(evaluate(f, bits) for f in formulas)
    except KeyError:
        return None


def initial_states(states: list[CounterState], spec: SlugsinSpec) -> list[int]:
    """Indices of the initial states: SLUGS and slugs/ list them first (breadth-first
    numbering from the initial states), so the leading run of states satisfying ENV_INIT and
    SYS_INIT (for a deadlock state, which lists the inputs only: ENV_INIT); the first state
    when even that one does not."""
    out = []
    for k, st in enumerate(states):
        ok = _holds(spec.env_init + spec.sys_init, st.bits)
        if ok is None:
            ok = _holds(spec.env_init, st.bits)
        if not ok:
            break
        out.append(k)
    return out or ([0] if states else [])


def goal_met(spec: SlugsinSpec, j: int, here: CounterState, nxt: CounterState) -> bool:
    """System goal ``j`` (SYS_LIVENESS line ``j``; the single goal TRUE when there is none)
    holds on the step ``here -> nxt`` (primed bits from ``nxt``); undecidable counts as met."""
    goals = spec.sys_liveness
    if not goals:
        return True
    if j >= len(goals):
        return True
    bits = dict(here.bits)
    bits.update({b + "'": v for b, v in nxt.bits.items()})
    return _holds([goals[j]], bits) is not False


@dataclass
class Play:
    """A play: ``path`` (state indices); ``cycle_start`` is the index in ``path`` where the
    cycle begins (the last state's successor is ``path[cycle_start]``), None for a
    deadlock play (the last state has no successors)."""

    path: list[int]
    cycle_start: int | None
    goal: int


def _index(states: list[CounterState]) -> tuple[dict[str, int], list[list[int]]]:
    ids = {st.ident: k for k, st in enumerate(states)}
    succ = [[ids[t] for t in st.successors if t in ids] for st in states]
    return ids, succ


def _bfs(starts: list[int], succ: list[list[int]]) -> tuple[list[int], dict[int, int | None], dict[int, int]]:
    order, parent, depth = [], {}, {}
    queue = deque()
    for s in starts:
        if s not in parent:
            parent[s], depth[s] = None, 0
            queue.append(s)
    while queue:
        s = queue.popleft()
        order.append(s)
        for t in succ[s]:
            if t not in parent:
                parent[t], depth[t] = s, depth[s] + 1
                queue.append(t)
    return order, parent, depth


def _path_to(parent: dict[int, int | None], s: int) -> list[int]:
    path = [s]
    while parent[path[-1]] is not None:
        path.append(parent[path[-1]])  # type: ignore[arg-type]
    return path[::-1]


def _goal_free_cycle(c: int, states: list[CounterState], succ: list[list[int]], spec: SlugsinSpec) -> list[int] | None:
    """The shortest cycle ``c -> ... -> c`` among states of ``c``'s rank whose steps all miss
    that rank's goal (breadth-first, successors in order), as ``[c, ..., last]``."""
    j = rank_goal(states[c])
    parent: dict[int, int] = {}
    queue = deque([c])
    seen = {c}
    while queue:
        s = queue.popleft()
        for t in succ[s]:
            if rank_goal(states[t]) != j or goal_met(spec, j, states[s], states[t]):
                continue
            if t == c:
                cyc = [s]
                while cyc[-1] != c:
                    cyc.append(parent[cyc[-1]])
                return cyc[::-1]
            if t not in seen:
                seen.add(t)
                parent[t] = s
                queue.append(t)
    return None


def lasso(states: list[CounterState], spec: SlugsinSpec, prefer: Sequence[int] = ()) -> Play | None:
    """The lasso with the shortest stem, then the shortest goal-free cycle (module doc).
    With ``prefer`` (a play from an initial state, e.g. :func:`frontier_deadlock`'s), the
    lasso leaves it at its last state that lies on a goal-free cycle, when there is one."""
    _, succ = _index(states)
    for k in range(len(prefer) - 1, -1, -1):
        cyc = _goal_free_cycle(prefer[k], states, succ, spec)
        if cyc is not None:
            for p in range(k):  # the stem may already meet the cycle: start the cycle there
                if prefer[p] in cyc:
                    r = cyc.index(prefer[p])
                    cyc, k = cyc[r:] + cyc[:r], p
                    break
            return Play(list(prefer[:k]) + cyc, k, rank_goal(states[prefer[k]]))
    order, parent, _ = _bfs(initial_states(states, spec), succ)
    for c in order[:MAX_CANDIDATES]:  # each try is a breadth-first search: bound the work
        cyc = _goal_free_cycle(c, states, succ, spec)
        if cyc is not None:
            stem = _path_to(parent, c)
            return Play(stem[:-1] + cyc, len(stem) - 1, rank_goal(states[c]))
    return None


def frontier_deadlock(states: list[CounterState], spec: SlugsinSpec,
                      variables: tuple[VarInfo, ...]) -> Play | None:
    """The play to the deadlock at the edge of the reachable states (module doc)."""
    _, succ = _index(states)
    order, parent, depth = _bfs(initial_states(states, spec), succ)
    inputs = [v.name for v in variables if v.owner == "input"]
    freq = {name: Counter(st.values.get(name) for st in states) for name in inputs}
    best = None
    for s in order:
        if succ[s] or states[s].successors:
            continue
        known = [freq[n][states[s].values.get(n)] for n in inputs if states[s].values.get(n) is not None]
        key = (min(known) if known else len(states), depth[s], s)
        if best is None or key < best:
            best = key
    if best is None:
        return None
    path = _path_to(parent, best[2])
    return Play(path, None, rank_goal(states[path[-1]]))


def goal_text(spec: SlugsinSpec, j: int, origins: Sequence[str | None]) -> str:
    """System goal ``j`` named by its source location and text when known."""
    origin = origins[j] if j < len(origins) else None
    if not origin:
        return f"system goal {j} (SYS_LIVENESS line {j + 1} of the compiled spec)"
    from synthesis.explain import clause_text  # (explain imports this module)

    text = ""
    parts = origin.rsplit(":", 2)
    try:  # the clause as written, without its comment (as explain names the core)
        text = clause_text(Path(parts[0]).read_text(encoding="utf-8").splitlines(), int(parts[1]), int(parts[2]))
    except (OSError, ValueError, IndexError, UnicodeDecodeError):
        text = ""
    return f"the goal at {origin}" + (f" ({text})" if text else "")


def trap_step(play: Play, states: list[CounterState]) -> int | None:
    """For a deadlock play: the first step ``k`` whose input leaves the system only answers
    (the successors of step ``k-1``) from which every next input is a deadlock; None if none."""
    if play.cycle_start is not None:
        return None
    _, succ = _index(states)
    for k in range(1, len(play.path)):
        answers = succ[play.path[k - 1]]
        if answers and all(succ[a] and all(not succ[t] for t in succ[a]) for a in answers):
            return k
    return None


def _answers_text(answers: list[int], states: list[CounterState], variables: tuple[VarInfo, ...]) -> str:
    parts = []
    for v in variables:
        if v.owner != "output":
            continue
        vals = list(dict.fromkeys(states[a].values.get(v.name) for a in answers))
        if len(vals) > 1:
            parts.append(f"{v.name}={'/'.join(str(x) for x in vals)}")
    return ", ".join(parts) or "its only answer"


def _rows(play: Play, states: list[CounterState], variables: tuple[VarInfo, ...], cap: int,
          first: int = 0) -> list[str]:
    """One line per step of ``play`` from step ``first``, at most ``cap`` lines."""
    rows = []
    trap = trap_step(play, states)
    _, succ = _index(states)
    for k, s in enumerate(play.path):
        if k < first:
            continue
        mark = "cycle>" if play.cycle_start == k else "      "
        rows.append(f"  {mark} {k:>2}. state {states[s].ident}: {show_values(states[s], variables)}")
        if k == trap:
            rows[-1] += (f"  <- trapped: whichever answer ({_answers_text(succ[play.path[k - 1]], states, variables)})"
                         " the system picks, the next input leaves it no legal move")
    if play.cycle_start is not None:
        rows.append(f"         back to step {play.cycle_start} (state {states[play.path[play.cycle_start]].ident}), forever")
    else:
        rows[-1] += "  <- the system has no legal move"
    if len(rows) > cap:  # keep the start and the end
        head = cap // 3
        tail = cap - head - 1
        rows = rows[:head] + [f"         ... {len(rows) - head - tail} steps ..."] + rows[-tail:]
    return rows


def summary(states: list[CounterState], spec: SlugsinSpec, variables: tuple[VarInfo, ...],
            origins: Sequence[str | None] = (), max_lines: int = 30) -> str:
    """The summary play(s) of a counterstrategy in source terms, at most ``max_lines`` lines:
    the lasso, anchored on the furthest deadlock play when it can be, then that deadlock
    play from where it leaves the lasso's stem."""
    out: list[str] = []
    dead = frontier_deadlock(states, spec, variables)
    loop = lasso(states, spec, dead.path if dead is not None else ())
    if loop is not None:
        out.append(f"A play the environment forces forever (lasso; {goal_text(spec, loop.goal, origins)} "
                   "is never met on the cycle):")
        out += _rows(loop, states, variables, (max_lines - 2) // 2 if dead is not None else max_lines - 1)
    if dead is not None:
        shared = 0
        if loop is not None:
            while (shared < min(len(dead.path), len(loop.path)) - 1
                   and dead.path[shared + 1] == loop.path[shared + 1]):
                shared += 1
        head = (f"What the system cannot do: from step {shared} on, the furthest play before the environment "
                "leaves it no legal move:" if shared else
                "The furthest the system gets before the environment leaves it no legal move:")
        out.append(head)
        out += _rows(dead, states, variables, max_lines - len(out), first=shared)
    if not out:
        out.append("(no play found in the counterstrategy)")
    return "\n".join(out[:max_lines])
