"""Partial evaluation, bit-parallel evaluation, model counting and missing-move search
against brute force over every assignment (the reader's ``evaluate`` is the truth)."""

from __future__ import annotations

import itertools
import random

import pytest

from synthesis.residual import (conjunction_by_state, count_models, evaluate_masks, residuals_by_state,
                                restrict, restrict_all, uncovered_move)
from synthesis.slugsin_reader import FALSE, TRUE, conj, disj, evaluate, neg, var, xor

BITS = ["a", "b", "c", "d", "e", "f"]


def random_formula(rng: random.Random, depth: int, bits=BITS):
    if depth == 0 or rng.random() < 0.2:
        r = rng.random()
        return TRUE if r < 0.05 else FALSE if r < 0.1 else var(rng.choice(bits))
    op = rng.choice("!&|^&|")
    if op == "!":
        return neg(random_formula(rng, depth - 1, bits))
    make = {"&": conj, "|": disj, "^": xor}[op]
    return make(random_formula(rng, depth - 1, bits), random_formula(rng, depth - 1, bits))


def assignments(bits):
    for vals in itertools.product((False, True), repeat=len(bits)):
        yield dict(zip(bits, vals))


@pytest.mark.parametrize("seed", range(40))
def test_restrict_agrees_with_evaluation(seed):
    rng = random.Random(seed)
    f = random_formula(rng, 5)
    fixed = {b: rng.random() < 0.5 for b in rng.sample(BITS, 3)}
    r = restrict(f, fixed)
    for env in assignments(BITS):
        if all(env[b] == v for b, v in fixed.items()):
            assert evaluate(r, env) == evaluate(f, env)


@pytest.mark.parametrize("seed", range(40))
def test_masks_counts_and_missing_moves_agree_with_brute_force(seed):
    rng = random.Random(1000 + seed)
    clauses = tuple(random_formula(rng, 4) for _ in range(rng.randint(1, 4)))
    envs = list(assignments(BITS))
    truth = [all(evaluate(c, e) for c in clauses) for e in envs]
    masks = {b: sum(1 << k for k, e in enumerate(envs) if e[b]) for b in BITS}
    full = (1 << len(envs)) - 1
    for _ in range(3):  # walked on first use, compiled to straight-line code afterwards
        got = full
        for m in evaluate_masks(clauses, masks, full):
            got &= m
        assert [bool(got >> k & 1) for k in range(len(envs))] == truth
    residual = restrict_all(clauses, {})
    for direct in (0, 2, 14):
        assert count_models(residual, BITS, direct) == sum(truth)
    models = [tuple(e[b] for b in BITS) for e, t in zip(envs, truth) if t]
    assert uncovered_move(residual, BITS, models) is None
    if models:
        drop = rng.choice(models)
        assert uncovered_move(residual, BITS, [m for m in models if m != drop]) == drop


def test_residuals_by_state_restricts_every_formula_to_each_state():
    rng = random.Random(5)
    formulas = [random_formula(rng, 4, BITS + ["a'", "b'"]) for _ in range(6)]
    states = [dict(zip(BITS, vals)) for vals in itertools.product((False, True), repeat=6)][::7]
    each = residuals_by_state(formulas, states, conjoin=False)
    conj_ = residuals_by_state(formulas, states, conjoin=True)
    for st, rs, cl in zip(states, each, conj_):
        for nxt in assignments(["a'", "b'"]):
            env = {**st, **nxt}
            for f, r in zip(formulas, rs):
                assert evaluate(r, nxt) == evaluate(f, env)
            want = all(evaluate(f, env) for f in formulas)
            assert (cl is not None and all(evaluate(c, nxt) for c in cl)) == want


@pytest.mark.parametrize("seed", range(20))
def test_conjunction_by_state_agrees_with_evaluation_on_guarded_and_plain_formulas(seed):
    """Implications ``G -> B`` with unprimed guards (restricted only where G holds) mixed with
    plain formulas and implications whose guard reads a primed bit (the general path)."""
    rng = random.Random(300 + seed)
    nxt_bits = ["a'", "b'"]
    formulas = []
    for _ in range(rng.randint(1, 8)):
        kind = rng.random()
        body = random_formula(rng, 3, BITS[:3] + nxt_bits)
        if kind < 0.6:
            formulas.append(disj(neg(random_formula(rng, 3, BITS)), body))  # G -> B, G unprimed
        elif kind < 0.8:
            formulas.append(disj(neg(random_formula(rng, 2, BITS + nxt_bits)), body))
        else:
            formulas.append(body)
    states = [dict(zip(BITS, vals)) for vals in itertools.product((False, True), repeat=6)][seed % 3::3]
    got = conjunction_by_state(formulas, states)
    for st, cl in zip(states, got):
        for nxt in assignments(nxt_bits):
            env = {**st, **nxt}
            want = all(evaluate(f, env) for f in formulas)
            assert (cl is not None and all(evaluate(c, nxt) for c in cl)) == want
