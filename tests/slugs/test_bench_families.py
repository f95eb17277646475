"""The benchmark's generated families and its omega translation, checked against the
reference solver on sizes it can enumerate."""

from __future__ import annotations

import importlib.util
import random
import sys
from pathlib import Path

import pytest

from synthesis.slugsin_reader import parse_slugsin

from .games import random_game
from .reference import ExplicitGame

# bench/ is not an installed package: load the module from its file.
_spec = importlib.util.spec_from_file_location(
    "bench_slugs", Path(__file__).resolve().parents[2] / "bench" / "bench_slugs.py")
bench_slugs = sys.modules.setdefault("bench_slugs", importlib.util.module_from_spec(_spec))
_spec.loader.exec_module(bench_slugs)
evasion_slugsin, pickup_slugsin = bench_slugs.evasion_slugsin, bench_slugs.pickup_slugsin
omega_solve, _omega_applicable = bench_slugs.omega_solve, bench_slugs._omega_applicable


@pytest.mark.parametrize("make", [evasion_slugsin, pickup_slugsin])
def test_families_are_realizable_at_the_smallest_size(make):
    spec = parse_slugsin(make(4))
    assert len(spec.variables) <= 8
    assert ExplicitGame(spec).realizable()


def test_families_are_deterministic_and_grow():
    for make in (evasion_slugsin, pickup_slugsin):
        assert make(8) == make(8)
        assert len(parse_slugsin(make(64)).variables) > len(parse_slugsin(make(8)).variables)


def test_omega_translation_agrees_with_the_reference(tmp_path):
    pytest.importorskip("omega")
    rng = random.Random(5)
    checked = 0
    while checked < 25:
        text = random_game(rng)
        path = tmp_path / f"g{checked}.slugsin"
        path.write_text(text)
        if _omega_applicable(path) is not None:
            continue
        expected = "realizable" if ExplicitGame(parse_slugsin(text)).realizable() else "unrealizable"
        assert omega_solve(str(path)) == expected, text
        checked += 1
