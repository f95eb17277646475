"""A tiny explicit-state GR(1) strategy synthesizer, the source of *good* automata for the
automata tests (independent of slugs/ and of the verifier's partial evaluation).

For games of at most ~8 bits it enumerates all states, solves the transition-labelled
triple fixpoint of Bloem, Jobstmann, Piterman, Pnueli and Sa'ar ("Synthesis of Reactive(1)
Designs", JCSS 2012, sections 3-4):

    Z = nu Z. AND_j mu Y. OR_i nu X. cpre((g_j & Z') | Y' | (!e_i & X'))

and extracts the standard strategy with memory j (the system goal pursued): from a state
whose least ring is (r, i), answer each allowed input with the first output reaching
(a) g_j and Z (then pursue j+1), else (b) the lower ring Y_{r-1}, else (c) !e_i inside
X_{j,r,i}. The result is a SLUGS JSON strategy (contract C1) whose nodes are (state, j).
Formulas are evaluated with the reader's ``evaluate`` on every pair of states.
"""

from __future__ import annotations

import itertools
import json

from synthesis import canonical as _canonical
from synthesis.loading import from_slugsin_text
from synthesis.model import from_slugs_json
from synthesis.strategy import mark_initial
from synthesis.slugsin_reader import TRUE, SlugsinSpec, evaluate


def _all(clauses, env) -> bool:
    return all(evaluate(c, env) for c in clauses)


def synthesize(spec: SlugsinSpec) -> str | None:
    """The SLUGS JSON text of a winning strategy for ``spec``, or None if unrealizable
    (SLUGS's default semantics: every allowed initial input has an initial output)."""
    names = list(spec.inputs) + list(spec.outputs)
    n_in = len(spec.inputs)
    states = list(itertools.product((0, 1), repeat=len(names)))
    idx = {s: k for k, s in enumerate(states)}
    env_g = list(spec.env_liveness) or [TRUE]
    sys_g = list(spec.sys_liveness) or [TRUE]

    cur = [dict(zip(names, s)) for s in states]
    moves: list[list[list[int]]] = []  # moves[s] = for each allowed x': list of s' with sys_trans
    goal_s: dict[tuple[int, int], list[bool]] = {}
    goal_e: dict[tuple[int, int], list[bool]] = {}
    for k, s in enumerate(states):
        per_x = []
        for x in itertools.product((0, 1), repeat=n_in):
            env = dict(cur[k])
            env.update({b + "'": v for b, v in zip(spec.inputs, x)})
            if not _all(spec.env_trans, env):
                continue
            options = []
            for y in itertools.product((0, 1), repeat=len(names) - n_in):
                full = dict(env)
                full.update({b + "'": v for b, v in zip(spec.outputs, y)})
                if _all(spec.sys_trans, full):
                    t = idx[x + y]
                    options.append(t)
                    goal_s[(k, t)] = [evaluate(g, full) for g in sys_g]
                    goal_e[(k, t)] = [evaluate(g, full) for g in env_g]
            per_x.append(options)
        moves.append(per_x)

    def cpre(target) -> set[int]:
        return {k for k in range(len(states)) if all(any(target(k, t) for t in opts) for opts in moves[k])}

    everything = set(range(len(states)))
    z = set(everything)
    while True:
        rings: list[list[list[set[int]]]] = []  # rings[j][r][i] = X_{j,r,i}
        new_z = set(everything)
        for j in range(len(sys_g)):
            y: set[int] = set()
            rj = []
            while True:
                xs = []
                for i in range(len(env_g)):
                    x = set(everything)
                    while True:
                        nx_ = cpre(lambda k, t: (goal_s[(k, t)][j] and t in z) or t in y
                                   or (not goal_e[(k, t)][i] and t in x))
                        if nx_ == x:
                            break
                        x = nx_
                    xs.append(x)
                new_y = set().union(*xs)
                rj.append(xs)
                if new_y == y:
                    break
                y = new_y
            rings.append(rj)
            new_z &= y
        if new_z == z:
            break
        z = new_z

    def ring(j: int, k: int) -> tuple[int, int]:
        for r, xs in enumerate(rings[j]):
            for i, x in enumerate(xs):
                if k in x:
                    return r, i
        raise AssertionError("state outside the winning region")

    init = []
    for x in itertools.product((0, 1), repeat=n_in):
        if not _all(spec.env_init, dict(zip(spec.inputs, x))):
            continue
        for yv in itertools.product((0, 1), repeat=len(names) - n_in):
            k = idx[x + yv]
            if k in z and _all(spec.sys_init, cur[k]):
                init.append(k)
                break
        else:
            return None

    nodes: dict[tuple[int, int], int] = {}
    order: list[tuple[int, int]] = []
    trans: dict[tuple[int, int], list[tuple[int, int]]] = {}

    def node(key):
        if key not in nodes:
            nodes[key] = len(order)
            order.append(key)
        return nodes[key]

    for k in init:
        node((k, 0))
    pos = 0
    while pos < len(order):
        k, j = order[pos]
        pos += 1
        r, i = ring(j, k)
        lower = set().union(*rings[j][r - 1]) if r > 0 else set()
        succ = []
        for opts in moves[k]:
            pick = next(((t, (j + 1) % len(sys_g)) for t in opts if goal_s[(k, t)][j] and t in z), None)
            if pick is None:
                pick = next(((t, j) for t in opts if t in lower), None)
            if pick is None:
                pick = next((t, j) for t in opts if not goal_e[(k, t)][i] and t in rings[j][r][i])
            succ.append(node(pick))
        trans[(k, j)] = succ
    out = {"version": 0, "slugs": "0.0.1", "variables": names,
           "nodes": {str(n): {"rank": key[1], "state": list(states[key[0]]), "trans": trans[key]}
                     for n, key in enumerate(order)}}
    return json.dumps(out)


# -- specs and helpers for the automata tests ------------------------------------------

# Two requests, mutually exclusive grants, every request answered at once (two system goals).
ARBITER = """[INPUT]
r1
r2
[OUTPUT]
g1
g2
[SYS_INIT]
! g1
! g2
[SYS_TRANS]
! & g1' g2'
[SYS_LIVENESS]
| ! r1' g1'
| ! r2' g2'
"""

# GF req -> GF grant with no safety constraint: only liveness can be broken.
REQ_GRANT = """[INPUT]
req
[OUTPUT]
grant
[ENV_INIT]
! req
[SYS_INIT]
! grant
[ENV_LIVENESS]
req
[SYS_LIVENESS]
grant
"""

# A 2-bit counter that counts the environment's ticks; the environment must tick
# infinitely often, must not tick twice in a row, and the counter must reach 3 infinitely often.
COUNTER = """[INPUT]
tick
[OUTPUT]
c0
c1
[ENV_INIT]
! tick
[ENV_TRANS]
! & tick tick'
[SYS_INIT]
! c0
! c1
[SYS_TRANS]
| tick' & ! ^ c0' c0 ! ^ c1' c1
| ! tick' & ^ c0' c0 ! ^ c1' ^ c1 c0
[ENV_LIVENESS]
tick
[SYS_LIVENESS]
& c0 c1
"""

SPECS = {"arbiter": ARBITER, "req_grant": REQ_GRANT, "counter": COUNTER}


def good_automaton(text: str, name: str = "test"):
    """(LoadedSpec, canonical Automaton with slugsin bits) of the slugsin ``text``, the
    automaton synthesized by :func:`synthesize` and decoded like ``gaitkeeper synth``."""
    spec = from_slugsin_text(text, f"{name}.slugsin", name, None)
    strategy = synthesize(spec.slugsin)
    assert strategy is not None, "the test spec must be realizable"
    aut = from_slugs_json(strategy, spec.variables)
    aut.spec, aut.slugsin_sha256 = name, spec.sha256
    mark_initial(aut, spec.slugsin)
    return spec, _canonical.canonicalize(aut)
