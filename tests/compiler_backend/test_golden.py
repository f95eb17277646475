"""Golden outputs of the lowering, checked byte for byte and, independently, for meaning.

For each tests/compiler_backend/golden/NAME.structuredslugs: the lowering must reproduce
NAME.slugsin and NAME.symbols.json exactly (determinism, and review of every change as a
diff), and every formula of the golden .slugsin, read by the C2 reader, must agree with
the structured clause's integer semantics (compiler.structured.evaluate) on every
in-range assignment of the variables the clause mentions.
"""

from __future__ import annotations

import itertools
import json
from pathlib import Path

import pytest

from compiler.lowering import lower
from compiler.symbols import sha256_text
from synthesis.slugsin_reader import evaluate as eval_slugsin
from synthesis.slugsin_reader import parse_slugsin
from compiler.structured import SECTIONS, Scope, evaluate, parse_formula, read_structuredslugs
from compiler.symbols import dumps, encode

GOLDEN = Path(__file__).resolve().parent / "golden"
CASES = sorted(p.stem for p in GOLDEN.glob("*.structuredslugs"))


def test_there_are_golden_cases():
    assert len(CASES) >= 3


@pytest.mark.parametrize("name", CASES)
def test_golden_bytes(name):
    text, symbols = lower(read_structuredslugs(GOLDEN / f"{name}.structuredslugs"))
    hint = "run .venv/bin/python tests/compiler_backend/regen_golden.py and review the diff"
    assert text == (GOLDEN / f"{name}.slugsin").read_text(encoding="utf-8"), hint
    assert dumps(symbols) == (GOLDEN / f"{name}.symbols.json").read_text(encoding="utf-8"), hint
    assert symbols["slugsin_sha256"] == sha256_text(text)


def _atoms(tree, acc):
    """(variable name, primed) pairs a syntax tree mentions (bit atoms by their int)."""
    tag = tree[0]
    if tag in ("b", "i"):
        name = tree[1] if tag == "b" else tree[1].name
        acc.add((name.split("@")[0], tree[2]))
        return acc
    for child in tree[1:]:
        if isinstance(child, tuple):
            if child and isinstance(child[0], tuple):
                for c in child:
                    _atoms(c, acc)
            else:
                _atoms(child, acc)
    return acc


@pytest.mark.parametrize("name", CASES)
def test_golden_meaning(name):
    spec = read_structuredslugs(GOLDEN / f"{name}.structuredslugs")
    symbols = json.loads((GOLDEN / f"{name}.symbols.json").read_text(encoding="utf-8"))
    lowered = parse_slugsin((GOLDEN / f"{name}.slugsin").read_text(encoding="utf-8"), f"{name}.slugsin")
    scope = Scope(spec.inputs, spec.outputs)
    variables = {v.name: v for v in spec.inputs + spec.outputs}
    all_bits = {b + p: False for v in symbols["variables"] for b in v["bits"] for p in ("", "'")}
    checked = 0
    for sec in SECTIONS:
        clauses = spec.section(sec)
        formulas = lowered.section(sec)
        # User clauses first, then one range bound per non-power-of-two variable owned here.
        assert len(formulas) >= len(clauses)
        for clause, formula in zip(clauses, formulas):
            tree = parse_formula(clause.text, scope, sec)
            occ = sorted(_atoms(tree, set()))
            domains = [[False, True] if variables[n].kind == "bool"
                       else range(variables[n].lo, variables[n].hi + 1) for n, _ in occ]
            for combo in itertools.product(*domains):
                bits = dict(all_bits)
                values = {}
                for (n, primed), val in zip(occ, combo):
                    bits.update(encode(symbols, {n: val}, primed=primed))
                    values[n + ("'" if primed else "")] = val
                assert eval_slugsin(formula, bits) == bool(evaluate(tree, values, scope)), (clause.text, values)
                checked += 1
        owner = spec.inputs if sec.startswith("ENV") else spec.outputs
        limits = [v for v in owner if v.needs_limit] if sec.endswith(("INIT", "TRANS")) else []
        assert len(formulas) == len(clauses) + len(limits)
    assert checked > 0
