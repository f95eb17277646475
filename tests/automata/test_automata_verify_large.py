"""The verifier's array paths (numpy bit tables, packed edge masks over many chunks, scipy's
strongly connected components) on a large automaton: a good strategy copied many times over
stays winning, and one bad transition planted deep inside it is caught, at the right state.

The large automaton is ``copies`` copies of a small synthesized strategy, copy c's edges
leading into copy c + 1 (the last back into the first): each copy behaves exactly like the
original, so it is winning exactly when the original is (a cycle of the copy projects to a
closed walk of the original with the same goals).
"""

from __future__ import annotations

import dataclasses
import importlib

import pytest
from automata_support import ARBITER, REQ_GRANT, good_automaton

from synthesis.model import Automaton
from synthesis.verify import verify

VERIFY = importlib.import_module("synthesis.verify")  # the package's `verify` is the function


def blown_up(aut: Automaton, copies: int) -> Automaton:
    """``copies`` copies of ``aut``; state s of copy c is ``c * len(aut) + s``, and its
    successors are those of s in copy ``(c + 1) % copies``. Initial states: copy 0's."""
    n = len(aut)
    return dataclasses.replace(
        aut,
        values=[v for _ in range(copies) for v in aut.values],
        successors=[tuple(((c + 1) % copies) * n + t for t in aut.successors[s])
                    for c in range(copies) for s in range(n)],
        initial=tuple(aut.initial),
        labels=[f"{lab}.{c}" for c in range(copies) for lab in aut.labels])


@pytest.fixture(params=[None, 1001], ids=["chunk-default", "chunk-1001"])
def chunk(request, monkeypatch):
    """Verify with the default EDGE_CHUNK and with chunks of 1001 edges (boundaries off the
    bytes numpy packs)."""
    if request.param is not None:
        monkeypatch.setattr(VERIFY, "EDGE_CHUNK", request.param)
    return request.param


def test_a_large_copy_of_a_winning_strategy_is_winning(chunk):
    spec, aut = good_automaton(ARBITER, "arbiter")
    big = blown_up(aut, 1200)
    assert big.n_transitions() > VERIFY.EDGE_CHUNK  # more than one chunk at either size
    report = verify(spec.slugsin, big)
    assert report.ok, [str(v) for v in report.violations][:3]
    reach = set(big.initial)  # copy 0's initial states with no predecessor appear once only
    frontier = list(reach)
    while frontier:
        frontier = [t for s in frontier for t in big.successors[s] if t not in reach and not reach.add(t)]
    assert report.states == len(reach) > 10 * len(aut)
    assert report.transitions == sum(len(big.successors[s]) for s in reach)


def test_a_planted_unsafe_state_deep_in_a_large_automaton_names_its_predecessors(chunk):
    spec, aut = good_automaton(ARBITER, "arbiter")
    big = blown_up(aut, 1200)
    target = next(s for s in range(len(big) - 3 * len(aut), len(big))
                  if any(s in big.successors[p] for p in range(len(big))))
    preds = {big.labels[p] for p in range(len(big)) if target in big.successors[p]}
    big.values[target] = big.values[target][:2] + (True, True)  # both grants: forbidden
    report = verify(spec.slugsin, big, max_reports=1000)
    assert {v.kind for v in report.violations} == {"safety"}
    assert {v.state for v in report.violations} == preds


def test_a_dropped_successor_deep_in_a_large_automaton_is_a_coverage_violation_there(chunk):
    spec, aut = good_automaton(ARBITER, "arbiter")
    big = blown_up(aut, 1200)
    s = next(s for s in range(len(big) - 2 * len(aut), len(big)) if len(big.successors[s]) > 1)
    big.successors[s] = big.successors[s][1:]
    report = verify(spec.slugsin, big)
    assert [(v.kind, v.state) for v in report.violations] == [("coverage", big.labels[s])]


def test_a_liveness_break_in_one_copy_of_a_large_automaton_is_found_in_that_copy(chunk):
    spec, aut = good_automaton(REQ_GRANT, "req_grant")
    copies = 3000
    big = blown_up(aut, copies)
    n = len(aut)
    last = copies - 1
    # copy `last` loops on itself and never grants: a cycle through the environment's goal
    # (req) that avoids the system's (grant), reachable only at the far end of the automaton
    for s in range(n):
        k = last * n + s
        big.values[k] = (aut.values[s][0], False)
        big.successors[k] = tuple(last * n + t for t in aut.successors[s])
    report = verify(spec.slugsin, big)
    live = [v for v in report.violations if v.kind == "liveness"]
    assert live and {v.kind for v in report.violations} == {"liveness"}
    assert all(v.state.endswith(f".{last}") and "never system goal 1" in v.message for v in live)
