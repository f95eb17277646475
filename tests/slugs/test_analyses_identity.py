"""Byte-identity with a real SLUGS for the assumption analyses (issue 19).

``--analyzeSafetyLivenessInteraction``, ``--computeWeakenedSafetyAssumptions`` and
``--analyzeAssumptions`` are deterministic (no cube is left to the BDD package: the
weakening's clauses start from SLUGS's own lexicographically smallest assignment), so our
``slugs/build/slugs`` must write exactly the bytes a real SLUGS writes on standard output,
with the same exit status, on every light corpus file and on ``GAMES`` seeded random games.

The real SLUGS is named by the environment variable ``SLUGS``; without it these tests are
skipped. ``make test`` runs tests/slugs/test_analyses.py instead, which compares the same
outputs with the explicit-state model in tests/slugs/analyses_model.py.
"""

from __future__ import annotations

import random
import subprocess

import pytest

from .games import random_game
from .test_slugs_identity import KEEP, OURS, _real_slugs, light_corpus

SEED = 1919
GAMES = 200
FLAGS = ["--analyzeSafetyLivenessInteraction", "--computeWeakenedSafetyAssumptions", "--analyzeAssumptions"]


# The weakening runs one fixpoint per variable and per clause: on 3 light corpus files
# (fastslow_fastslow_ICRA, example_outermost_fixed_point_unrealizability,
# error_resilience_exampleB) a real SLUGS needs more than this, as on fastslow_fastslow_ICRA
# with --analyzeAssumptions; such files are left out.
TIMEOUT = 30.0


def _differs(real, spec, flag):
    try:
        a = subprocess.run([str(real), flag, str(spec)], capture_output=True, text=True, timeout=TIMEOUT)
    except subprocess.TimeoutExpired:
        return None
    b = subprocess.run([str(OURS), flag, str(spec)], capture_output=True, text=True, timeout=300)
    if (a.returncode, a.stdout) == (b.returncode, b.stdout):
        return None
    KEEP.mkdir(parents=True, exist_ok=True)
    stem = spec.stem + flag.replace("--", "_")
    (KEEP / f"{stem}.slugs.out").write_text(a.stdout)
    (KEEP / f"{stem}.ours.out").write_text(b.stdout + b.stderr)
    return f"{spec.name} {flag}: exit {a.returncode} vs {b.returncode}, outputs kept in {KEEP}"


@pytest.mark.parametrize("flag", FLAGS)
def test_light_corpus_byte_identical(flag, tmp_path):
    real = _real_slugs()
    files = light_corpus(tmp_path)
    assert len(files) >= 25
    problems = [p for f in files if (p := _differs(real, f, flag))]
    assert not problems, "\n".join(problems)


@pytest.mark.parametrize("flag", FLAGS)
def test_random_games_byte_identical(flag, tmp_path):
    real = _real_slugs()
    rng = random.Random(SEED)
    problems = []
    for k in range(GAMES):
        spec = tmp_path / f"game{k:03d}.slugsin"
        spec.write_text(random_game(rng))
        if problem := _differs(real, spec, flag):
            problems.append(problem)
    assert not problems, "\n".join(problems[:20])
