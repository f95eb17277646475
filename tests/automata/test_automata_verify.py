"""The independent verifier accepts synthesized strategies and rejects every corruption
that matters (the mutation tests of docs/automata.md), naming the state concerned."""

from __future__ import annotations

import dataclasses
import random

import pytest
from automata_support import ARBITER, COUNTER, REQ_GRANT, SPECS, good_automaton

from synthesis.canonical import canonicalize, parse_automaton, with_bits, write_text
from synthesis.model import Automaton
from synthesis.verify import verify



def copy(a: Automaton) -> Automaton:
    return dataclasses.replace(a, values=list(a.values), successors=list(a.successors), labels=list(a.labels))


@pytest.mark.parametrize("name", sorted(SPECS))
def test_synthesized_strategies_are_winning(name):
    spec, aut = good_automaton(SPECS[name], name)
    report = verify(spec.slugsin, aut)
    assert report.ok, [str(v) for v in report.violations]
    assert report.states == len(aut) and report.transitions == aut.n_transitions()


@pytest.mark.parametrize("name", sorted(SPECS))
def test_round_trip_through_text_still_verifies(name):
    spec, aut = good_automaton(SPECS[name], name)
    back = with_bits(parse_automaton(write_text(aut)), spec.variables)
    assert verify(spec.slugsin, back).ok


@pytest.mark.parametrize("name", sorted(SPECS))
def test_dropping_any_successor_is_a_coverage_violation_at_that_state(name):
    spec, aut = good_automaton(SPECS[name], name)
    rng = random.Random(7)
    states = [s for s in range(len(aut)) if aut.successors[s]]
    for s in rng.sample(states, min(5, len(states))):
        for t in aut.successors[s]:
            bad = copy(aut)
            bad.successors[s] = tuple(x for x in aut.successors[s] if x != t)
            report = verify(spec.slugsin, bad)
            kinds = {(v.kind, v.state) for v in report.violations}
            assert ("coverage", aut.labels[s]) in kinds, (aut.labels[s], aut.labels[t], kinds)


def test_changing_an_output_breaks_safety_naming_the_predecessor():
    spec, aut = good_automaton(ARBITER, "arbiter")
    target = next(s for s in range(len(aut)) if any(s in aut.successors[p] for p in range(len(aut))))
    preds = {aut.labels[p] for p in range(len(aut)) if target in aut.successors[p]}
    bad = copy(aut)
    bad.values[target] = aut.values[target][:2] + (True, True)  # both grants: forbidden
    report = verify(spec.slugsin, bad)
    safety = {v.state for v in report.violations if v.kind == "safety"}
    assert safety and safety <= preds


def test_changing_an_output_of_an_initial_state_breaks_the_initial_condition():
    spec, aut = good_automaton(COUNTER, "counter")
    s = aut.initial[0]
    bad = copy(aut)
    bad.values[s] = (aut.values[s][0], True, aut.values[s][2])  # counter starts at 1
    report = verify(spec.slugsin, bad)
    assert ("initial", aut.labels[s]) in {(v.kind, v.state) for v in report.violations}


def test_breaking_the_liveness_cycle_is_caught_with_a_cycle_through_the_state():
    spec, aut = good_automaton(REQ_GRANT, "req_grant")
    granting = [s for s in range(len(aut)) if aut.values[s][1]]
    assert granting
    bad = copy(aut)
    for s in granting:  # the system stops granting: no safety rule is broken
        bad.values[s] = (aut.values[s][0], False)
    report = verify(spec.slugsin, bad)
    live = [v for v in report.violations if v.kind == "liveness"]
    assert live and not [v for v in report.violations if v.kind != "liveness"]
    assert "never system goal 1" in live[0].message and live[0].state in aut.labels


def test_liveness_break_in_one_of_two_goals_names_the_goal():
    spec, aut = good_automaton(ARBITER, "arbiter")
    bad = copy(aut)
    for s in range(len(aut)):  # never grant 1, which keeps g1 & g2 false
        bad.values[s] = aut.values[s][:2] + (False, aut.values[s][3])
    report = verify(spec.slugsin, bad)
    live = [v for v in report.violations if v.kind == "liveness"]
    assert live and all("system goal 1 of 2" in v.message for v in live)


def test_removing_an_initial_state_leaves_initial_inputs_uncovered():
    spec, aut = good_automaton(ARBITER, "arbiter")
    for s in aut.initial:
        same_inputs = [t for t in aut.initial if aut.values[t][:2] == aut.values[s][:2]]
        bad = copy(aut)
        bad.initial = tuple(t for t in aut.initial if t not in same_inputs)
        report = verify(spec.slugsin, bad)
        msgs = [v.message for v in report.violations if v.kind == "initial"]
        r1, r2 = ("true" if x else "false" for x in aut.values[s][:2])
        assert msgs == [f"no initial state for the allowed initial inputs r1={r1} r2={r2}"]


def test_env_moves_excluded_by_assumptions_need_no_successor():
    spec, aut = good_automaton(COUNTER, "counter")
    # After a tick the environment may not tick again: such states have one successor.
    ticked = [s for s in range(len(aut)) if aut.values[s][0]]
    assert ticked and all(len(aut.successors[s]) == 1 for s in ticked)
    assert verify(spec.slugsin, aut).ok


def test_wide_inputs_are_not_enumerated_blindly():
    # 20 input bits of which ENV_TRANS pins all but one per step: 2 moves per state, not 2^20.
    n = 20
    ins = [f"x{i}" for i in range(n)]
    lines = ["[INPUT]", *ins, "[OUTPUT]", "y", "[ENV_INIT]", *[f"! {x}" for x in ins], "[ENV_TRANS]"]
    lines += [f"! ^ {x}' {x}" for x in ins[1:]]
    lines += ["[SYS_TRANS]", "! ^ y' x0'"]
    text = "\n".join(lines) + "\n"
    from synthesis.loading import from_slugsin_text

    spec = from_slugsin_text(text, "wide.slugsin", "wide", None)
    vals = [tuple([False] * n + [False]), tuple([True] + [False] * (n - 1) + [True])]
    aut = canonicalize(Automaton(spec.variables, vals, [(0, 1), (0, 1)], (0,), "wide", spec.sha256))
    report = verify(spec.slugsin, aut)
    assert report.ok, [str(v) for v in report.violations]
    assert report.seconds < 2.0
    bad = copy(aut)
    bad.successors[1] = (1,)
    assert [v.kind for v in verify(spec.slugsin, bad).violations] == ["coverage"]


def test_successors_for_moves_the_assumptions_exclude_are_never_explored():
    spec, aut = good_automaton(COUNTER, "counter")
    ticked = next(s for s in range(len(aut)) if aut.values[s][0])
    # a junk state (counter jumps to 2) reached only by a forbidden second tick
    junk = Automaton(aut.variables, list(aut.values) + [(True, False, True)],
                     list(aut.successors) + [()], aut.initial, aut.spec, aut.slugsin_sha256,
                     list(aut.labels) + ["junk"])
    junk.successors[ticked] = tuple(sorted(aut.successors[ticked] + (len(aut),)))
    report = verify(spec.slugsin, junk)
    assert report.ok and report.states == len(aut)


def naive_safety_problems(spec, aut) -> set[tuple[str, str | None]]:
    """Brute force, for the cross-check: every input valuation is tried at every state
    reachable by allowed moves, every formula evaluated in full with the reader."""
    from itertools import product

    from synthesis.model import state_bits
    from synthesis.slugsin_reader import evaluate

    s_spec = spec.slugsin
    ins = list(s_spec.inputs)
    out: set[tuple[str, str | None]] = set()
    bits = [state_bits(aut.variables, v) for v in aut.values]
    good = []
    for s in aut.initial:
        if all(evaluate(f, bits[s]) for f in s_spec.env_init + s_spec.sys_init):
            good.append(s)
        else:
            out.add(("initial", aut.labels[s]))
    for x in product((False, True), repeat=len(ins)):
        env = dict(zip(ins, x))
        if all(evaluate(f, env) for f in s_spec.env_init) and not any(
                all(bits[s][b] == env[b] for b in ins) for s in good):
            out.add(("initial", None))
    todo, seen = list(good), set(good)
    while todo:
        s = todo.pop()
        for x in product((False, True), repeat=len(ins)):
            nxt = {b + "'": v for b, v in zip(ins, x)}
            if not all(evaluate(f, {**bits[s], **nxt}) for f in s_spec.env_trans):
                continue
            succ = [t for t in aut.successors[s] if all(bits[t][b] == nxt[b + "'"] for b in ins)]
            if not succ:
                out.add(("coverage", aut.labels[s]))
            for t in succ:
                full = {**bits[s], **{b + "'": v for b, v in bits[t].items()}}
                if not all(evaluate(f, full) for f in s_spec.sys_trans):
                    out.add(("safety", aut.labels[s]))
                if t not in seen:
                    seen.add(t)
                    todo.append(t)
    return out


@pytest.mark.parametrize("name", sorted(SPECS))
def test_random_mutations_agree_with_brute_force_on_init_coverage_and_safety(name):
    spec, aut = good_automaton(SPECS[name], name)
    # a fixed seed per spec (str hashes change per process: PYTHONHASHSEED)
    rng = random.Random(sorted(SPECS).index(name) + 11)
    for _ in range(60):
        bad = copy(aut)
        bad.initial = tuple(aut.initial)
        kind = rng.randrange(4)
        s = rng.randrange(len(aut))
        if kind == 0:  # change some values of a state
            bad.values[s] = tuple(rng.random() < 0.5 for _ in aut.values[s])
        elif kind == 1 and aut.successors[s]:  # drop a successor
            bad.successors[s] = tuple(t for t in aut.successors[s] if t != rng.choice(aut.successors[s]))
        elif kind == 2:  # add a successor
            bad.successors[s] = tuple(sorted(set(aut.successors[s]) | {rng.randrange(len(aut))}))
        else:  # remove an initial state
            bad.initial = tuple(t for t in aut.initial if t != rng.choice(aut.initial))
        mine = {(v.kind, v.state) for v in verify(spec.slugsin, bad, max_reports=1000).violations
                if v.kind != "liveness"}
        assert mine == naive_safety_problems(spec, bad), (kind, aut.labels[s])


def naive_liveness_violated(spec, aut) -> bool:
    """Brute force: is there a closed walk of allowed, safe transitions that takes a
    transition of every environment goal and none of some system goal j? Decided with a
    transitive closure (Warshall) and by trying every choice of one transition per
    environment goal: such a walk exists iff all chosen transitions lie in one closed,
    mutually reachable set avoiding goal j's transitions."""
    from itertools import product

    from synthesis.model import state_bits
    from synthesis.slugsin_reader import TRUE, evaluate

    s_spec = spec.slugsin
    env_g = list(s_spec.env_liveness) or [TRUE]
    sys_g = list(s_spec.sys_liveness) or [TRUE]
    bits = [state_bits(aut.variables, v) for v in aut.values]
    edges, allowed = [], []
    for s in range(len(aut)):
        for t in aut.successors[s]:
            full = {**bits[s], **{b + "'": v for b, v in bits[t].items()}}
            if all(evaluate(f, full) for f in s_spec.env_trans):
                allowed.append((s, t))
                if all(evaluate(f, full) for f in s_spec.sys_trans):
                    edges.append((s, t, [evaluate(g, full) for g in env_g], [evaluate(g, full) for g in sys_g]))
    # only what is reachable from the good initial states along allowed moves
    reach = {s for s in aut.initial if all(evaluate(f, bits[s]) for f in s_spec.env_init + s_spec.sys_init)}
    changed = True
    while changed:
        changed = False
        for s, t in allowed:
            if s in reach and t not in reach:
                reach.add(t)
                changed = True
    n = len(aut)
    for j in range(len(sys_g)):
        kept = [(s, t, e) for s, t, e, g in edges if not g[j] and s in reach]
        r = [[False] * n for _ in range(n)]
        for s, t, _ in kept:
            r[s][t] = True
        for k in range(n):
            for a in range(n):
                if r[a][k]:
                    for b in range(n):
                        if r[k][b]:
                            r[a][b] = True
        candidates = [[(s, t) for s, t, e in kept if e[i] and (s == t or r[t][s])] for i in range(len(env_g))]
        for choice in product(*candidates):
            nodes = {x for st in choice for x in st}
            if all(a == b or (r[a][b] and r[b][a]) for a in nodes for b in nodes):
                return True
    return False


@pytest.mark.parametrize("name", sorted(SPECS))
def test_random_mutations_agree_with_brute_force_on_liveness(name):
    spec, aut = good_automaton(SPECS[name], name)
    rng = random.Random(99 + len(name))
    seen_violation = False
    for _ in range(60):
        bad = copy(aut)
        for _ in range(rng.randint(1, 3)):
            s = rng.randrange(len(aut))
            if rng.random() < 0.5:
                bad.values[s] = tuple(rng.random() < 0.5 for _ in aut.values[s])
            else:
                bad.successors[s] = tuple(sorted(set(bad.successors[s]) | {rng.randrange(len(aut))}))
        mine = any(v.kind == "liveness" for v in verify(spec.slugsin, bad, max_reports=1000).violations)
        assert mine == naive_liveness_violated(spec, bad)
        seen_violation |= mine
    assert seen_violation or name == "counter"


@pytest.mark.parametrize("name", sorted(SPECS))
def test_the_same_verdicts_with_edges_evaluated_three_at_a_time(name, monkeypatch):
    """verify evaluates the edges in chunks of EDGE_CHUNK (32,768); the corpus automata here have
    fewer edges, so with chunks of 3 the brute-force comparisons above cover joining chunks."""
    import importlib

    module = importlib.import_module("synthesis.verify")  # the package's `verify` is the function
    monkeypatch.setattr(module, "EDGE_CHUNK", 3)
    assert module.EDGE_CHUNK == 3
    test_random_mutations_agree_with_brute_force_on_init_coverage_and_safety(name)
    test_random_mutations_agree_with_brute_force_on_liveness(name)
