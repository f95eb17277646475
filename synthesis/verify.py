"""The independent verifier: is an automaton a winning strategy of a ``.slugsin`` spec?

It reads the spec only through :mod:`synthesis.slugsin_reader` (docs/slugs.md, *Input* and *Semantics*) and never
uses the synthesizer's code. The conditions are those of GR(1) realizability with SLUGS's
default semantics (Bloem, Jobstmann, Piterman, Pnueli and Sa'ar, "Synthesis of
Reactive(1) designs", JCSS 2012, section 2; SLUGS README for the section rules):

1. *Initial coverage*: every input valuation allowed by ENV_INIT has an initial state with
   those inputs; every initial state satisfies ENV_INIT and SYS_INIT.
2. *Successor coverage*: from every reachable state ``u``, every next input allowed by
   ENV_TRANS(u, x') has a successor with those inputs.
3. *Safety*: every successor ``v`` of ``u`` reached by an allowed input satisfies
   SYS_TRANS(u, v).
4. *Liveness*: on every cycle of allowed transitions that visits every environment goal,
   every system goal is visited too. Goals may use primed bits, so they are evaluated on
   transitions (u, v). Checked per system goal j: drop the transitions satisfying goal j;
   a strongly connected component (networkx) of the rest with an internal transition for
   every environment goal is a counterexample (a cycle through all those transitions
   exists inside a strongly connected component).

Condition 2 never enumerates 2^n inputs: ENV_TRANS is restricted by ``u``'s bits (see
:mod:`synthesis.residual`) and split over the primed inputs only as far as its
constraints need.
"""

from __future__ import annotations

import itertools
import time
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Callable, Mapping, Sequence

import numpy as np

from synthesis.slugsin_reader import TRUE, Formula, SlugsinSpec, evaluate

from .model import Automaton, VarInfo, state_bits
from .residual import (conjunction_by_state, count_models, evaluate_masks, pack_mask, restrict_all, uncovered_move,
                       unpack_mask)

if TYPE_CHECKING:
    from networkx import DiGraph

# scipy's strongly connected components and networkx (the witness cycle) are imported where they
# are used: together they are most of this package's import time (0.5 s of CPU), which every
# command that only reads automata (sim, campaign, a stand-in backend reading a .slugsin) would
# otherwise pay.


@dataclass(frozen=True)
class Violation:
    """One reason the automaton is not a winning strategy. ``state`` is the label of the
    state concerned (None for a missing initial state); ``kind`` one of ``initial``,
    ``coverage``, ``safety``, ``liveness``, ``structure``."""

    kind: str
    state: str | None
    message: str

    def __str__(self) -> str:
        where = f"state {self.state}: " if self.state is not None else ""
        return f"{self.kind}: {where}{self.message}"


@dataclass
class Report:
    """The verdict: ``ok`` iff no violations; sizes and time for the summary line."""

    violations: list[Violation] = field(default_factory=list)
    states: int = 0
    transitions: int = 0
    seconds: float = 0.0

    @property
    def ok(self) -> bool:
        return not self.violations

    def summary(self) -> str:
        verdict = "winning strategy" if self.ok else f"NOT a winning strategy ({len(self.violations)} problem(s))"
        return f"{verdict}: {self.states} reachable states, {self.transitions} transitions checked in {self.seconds:.2f} s"


def _show_move(variables: Sequence[VarInfo], bits: Sequence[str], values: Sequence[bool]) -> str:
    """Source-level text of an assignment to (some variables') bits; codes outside a
    variable's range are shown as ``lo+code (out of range)``."""
    got = dict(zip(bits, values))
    parts = []
    for v in variables:
        if not all(b in got for b in v.bits):
            continue
        code = sum(1 << i for i, b in enumerate(v.bits) if got[b])
        if v.kind == "bool":
            parts.append(f"{v.name}={'true' if code else 'false'}")
        elif v.lo + code > v.hi:
            parts.append(f"{v.name}={v.lo + code}(out of range {v.lo}..{v.hi})")
        else:
            parts.append(f"{v.name}={v.show(v.lo + code)}")
    return " ".join(parts)


def _holds(clauses: Sequence[Formula], assignment: dict[str, bool]) -> bool:
    return all(evaluate(c, assignment) for c in clauses)


def verify(spec: SlugsinSpec, automaton: Automaton, *, max_reports: int = 20,
           progress: Callable[[str], None] | None = None,
           sys_goal_origins: Sequence[str | None] = ()) -> Report:
    """Check that ``automaton`` (its variables carrying the slugsin bit names, e.g. from
    :func:`synthesis.canonical.with_bits`) is a winning strategy for ``spec``.

    Returns a :class:`Report`; each violation names the state (its canonical label) and
    what fails in source terms. Stops collecting after ``max_reports`` violations of one
    kind. ``progress`` receives a short text before each stage. ``sys_goal_origins[j]``,
    when given, is where system goal j comes from in the source (shown in messages).
    """
    t0 = time.perf_counter()
    a = automaton
    report = Report()
    say = progress or (lambda _msg: None)
    variables = a.variables
    in_vars = [v for v in variables if v.owner == "input"]
    in_bits = [b for v in in_vars for b in v.bits]
    in_bits_primed = [b + "'" for b in in_bits]
    out_bits = {b for v in variables if v.owner == "output" for b in v.bits}
    if set(in_bits) != set(spec.inputs) or out_bits != set(spec.outputs):
        report.violations.append(Violation("structure", None, "the automaton's variables do not match the spec's bits"))
        report.seconds = time.perf_counter() - t0
        return report

    def add(kind: str, state: int | None, message: str) -> bool:
        if sum(1 for v in report.violations if v.kind == kind) < max_reports:
            report.violations.append(Violation(kind, None if state is None else a.label(state), message))
            return True
        return False

    bits_of = [state_bits(variables, a.values[s]) for s in range(len(a))]

    # 1. initial states
    say("initial states")
    good_initial = []
    for s in dict.fromkeys(a.initial):
        if not _holds(spec.env_init, bits_of[s]):
            add("initial", s, f"initial state {a.describe(s)} violates the environment's initial condition")
        elif not _holds(spec.sys_init, bits_of[s]):
            add("initial", s, f"initial state {a.describe(s)} violates the system's initial condition")
        else:
            good_initial.append(s)
    covered = [tuple(bits_of[s][b] for b in in_bits) for s in good_initial]
    missing = uncovered_move(restrict_all(spec.env_init, {}), in_bits, covered)
    if missing is not None:
        add("initial", None, f"no initial state for the allowed initial inputs {_show_move(in_vars, in_bits, missing)}")

    # Every transition formula and goal is evaluated on every edge (s, t) of the automaton at
    # once, bit-parallel (residual.evaluate_masks: edge k is bit k of each mask, its unprimed
    # bits from s and its primed bits from t): one pass over each formula's DAG in all.
    # States are then explored breadth-first from the good initial states along *allowed*
    # moves only: a successor for a move the assumptions exclude can never be taken. The
    # environment's moves are counted per state on ENV_TRANS restricted by the state's bits
    # (residual.py), to find moves that no successor covers.
    say("successors")
    env_live = list(spec.env_liveness) or [TRUE]
    sys_live = list(spec.sys_liveness) or [TRUE]
    env_at = conjunction_by_state(spec.env_trans, bits_of)
    names = [b for v in variables for b in v.bits]
    table = _bit_table(bits_of, names)
    n_out = np.fromiter((len(x) for x in a.successors), dtype=np.int64, count=len(a))
    first_edge = np.zeros(len(a) + 1, dtype=np.int64)
    np.cumsum(n_out, out=first_edge[1:])
    src = np.repeat(np.arange(len(a), dtype=np.int64), n_out)
    dst = np.fromiter(itertools.chain.from_iterable(a.successors), dtype=np.int64, count=int(first_edge[-1]))
    env_ok, sys_ok, goal_ok = _edge_masks(spec, env_live + sys_live, names, table, src, dst)
    n_env = len(env_live)
    # the edges ENV_TRANS allows, per state: allowed_edges[allowed_from[s]:allowed_from[s + 1]]
    allowed_all = np.flatnonzero(env_ok)
    allowed_from = np.searchsorted(allowed_all, first_edge).tolist()
    allowed_edges = allowed_all.tolist()
    dst_of = dst.tolist()
    safe = sys_ok.tolist()
    # one hashable key per state for its input bits (equal keys iff equal inputs)
    in_columns = [names.index(b) for b in in_bits]
    move_key = [row.tobytes() for row in np.packbits(table[:, in_columns], axis=1)] if in_columns \
        else [b""] * len(a)
    checked: list[int] = []  # the allowed, safe edges out of reachable states (for liveness)
    count_memo: dict[tuple, int] = {}
    live = list(dict.fromkeys(good_initial))
    seen = set(live)
    for s in live:  # grows while we iterate: breadth-first
        env_r = env_at[s]
        if env_r is None:
            continue  # the environment has no legal move: nothing to check
        allowed = allowed_edges[allowed_from[s]:allowed_from[s + 1]]
        report.transitions += len(allowed)
        for k in allowed:
            t = dst_of[k]
            if t not in seen:
                seen.add(t)
                live.append(t)
        n_moves = len({move_key[dst_of[k]] for k in allowed})
        if env_r not in count_memo:
            count_memo[env_r] = count_models(env_r, in_bits_primed)
        if n_moves != count_memo[env_r]:
            moves = [tuple(bits_of[dst_of[k]][b] for b in in_bits) for k in allowed]
            missing = uncovered_move(env_r, in_bits_primed, moves)
            add("coverage", s, f"no successor of {a.describe(s)} for the allowed environment move "
                               f"{_show_move(in_vars, in_bits, missing) if missing else '(not found)'}")
        for k in allowed:
            if not safe[k]:
                add("safety", s, f"the transition from {a.describe(s)} to {a.describe(dst_of[k])} violates the "
                                 "system's safety guarantees")
                continue
            checked.append(k)

    report.states = len(live)

    # 4. liveness
    say("liveness cycles")
    from scipy.sparse import csr_matrix
    from scipy.sparse.csgraph import connected_components

    order = np.full(len(a), len(a), dtype=np.int64)  # breadth-first position of each reachable state
    order[live] = np.arange(len(live))
    checked_arr = np.array(checked, dtype=np.int64)
    for j in range(len(sys_live)):
        keep_idx = checked_arr[~goal_ok[n_env + j][checked_arr]]  # the edges that miss goal j
        if not len(keep_idx):
            continue
        ks, kd = src[keep_idx], dst[keep_idx]
        graph = csr_matrix((np.ones(len(keep_idx), dtype=np.int8), (ks, kd)), shape=(len(a), len(a)))
        _, comp_of = connected_components(graph, directed=True, connection="strong")
        inner = comp_of[ks] == comp_of[kd]  # the edges inside a strongly connected component
        bad = np.unique(comp_of[ks[inner]])  # components that visit every environment goal
        for i in range(n_env):
            bad = np.intersect1d(bad, comp_of[ks[inner & goal_ok[i][keep_idx]]])
        if not len(bad):
            continue
        first_of = np.full(len(a), len(a), dtype=np.int64)  # per component, its earliest state
        np.minimum.at(first_of, comp_of, order)
        for c in sorted(bad.tolist(), key=lambda c: first_of[c]):
            at = np.flatnonzero(inner & (comp_of[ks] == c))  # positions in keep_idx, in edge order
            internal = list(zip(ks[at].tolist(), kd[at].tolist()))
            witness = [internal[int(np.flatnonzero(goal_ok[i][keep_idx[at]])[0])] for i in range(n_env)]
            first = int(live[first_of[c]])
            import networkx as nx

            sub = nx.DiGraph()
            sub.add_edges_from(internal)
            cycle = _cycle_through(sub, [first] + [x for e in witness for x in e])
            shown = " -> ".join(a.label(x) for x in cycle[:12]) + (" ..." if len(cycle) > 12 else "")
            goal = f"system goal {j + 1} of {len(sys_live)}"
            if j < len(sys_goal_origins) and sys_goal_origins[j]:
                goal += f" ({sys_goal_origins[j]})"
            if not add("liveness", first, f"the cycle {shown} visits every environment goal but never {goal} "
                                          f"(from {a.describe(first)}; {sub.number_of_nodes()} states in the "
                                          "component)"):
                break
    report.seconds = time.perf_counter() - t0
    return report


#: Edges evaluated per pass of :func:`_edge_masks` (bounds the masks' memory: one mask of this many
#: bits per formula node).
EDGE_CHUNK = 1 << 15


def _bit_table(bits_of: Sequence[Mapping[str, bool]], names: Sequence[str]) -> np.ndarray:
    """The states' bits as a boolean array: row s, column j is bit ``names[j]`` of state s."""
    flat = np.fromiter((st[b] for st in bits_of for b in names), dtype=bool, count=len(bits_of) * len(names))
    return flat.reshape(len(bits_of), len(names))


def _edge_masks(spec: SlugsinSpec, goals: Sequence[Formula], names: Sequence[str], table: np.ndarray,
                src: np.ndarray, dst: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """For the automaton's edges k = (``src[k]``, ``dst[k]``): which satisfy ENV_TRANS (every
    conjunct), SYS_TRANS, and each of ``goals``, read on the valuation of the source's bits
    and the target's bits primed (``table``, from :func:`_bit_table`, gives each state's
    ``names``). Returns boolean arrays over the edges (the goals' one row per goal). Evaluated
    bit-parallel (:func:`residual.evaluate_masks`, edge k as bit k of each bit's mask) in
    chunks of :data:`EDGE_CHUNK` edges."""
    n_edges = len(src)
    env_ok = np.zeros(n_edges, dtype=bool)
    sys_ok = np.zeros(n_edges, dtype=bool)
    goal_ok = np.zeros((len(goals), n_edges), dtype=bool)
    for lo in range(0, n_edges, EDGE_CHUNK):
        hi = min(lo + EDGE_CHUNK, n_edges)
        n = hi - lo
        full = (1 << n) - 1
        before, after = table[src[lo:hi]], table[dst[lo:hi]]
        masks: dict[str, int] = {}
        for j, b in enumerate(names):
            masks[b] = pack_mask(before[:, j])
            masks[b + "'"] = pack_mask(after[:, j])
        env = sys_ = full
        for m in evaluate_masks(list(spec.env_trans), masks, full):
            env &= m
        for m in evaluate_masks(list(spec.sys_trans), masks, full):
            sys_ &= m
        env_ok[lo:hi] = unpack_mask(env, n)
        sys_ok[lo:hi] = unpack_mask(sys_, n)
        for j, m in enumerate(evaluate_masks(list(goals), masks, full)):
            goal_ok[j, lo:hi] = unpack_mask(m, n)
    return env_ok, sys_ok, goal_ok


def _cycle_through(graph: DiGraph, stops: list[int]) -> list[int]:
    """A closed walk in the strongly connected ``graph`` visiting ``stops`` in order and
    returning to the first: concatenated shortest paths (the witness for a liveness
    violation). The result lists states, the first repeated at the end."""
    import networkx as nx

    walk = [stops[0]]
    for target in stops[1:] + [stops[0]]:
        path = nx.shortest_path(graph, walk[-1], target) if walk[-1] != target else [target]
        walk.extend(path[1:])
    if len(walk) == 1:  # a self-loop
        walk.append(stops[0])
    return walk
