"""Identity with a real SLUGS for --computeInterestingRunOfTheSystem and
--computeAbstractWinningTrace (issue 19).

SLUGS's run is deterministic (its coins come from glibc's unseeded rand()) except for one
cell: the environment-goal column of the last row, which SLUGS reads past the end of a
vector (its '+' and '(safety prop. violation)' there vary from run to run of the same
SLUGS, and widen the column when they appear). The comparison is therefore byte for byte
on the header lines and cell for cell on the rows, with that one cell's flags dropped on
both sides. Light corpus files and ``GAMES`` seeded random games (tests/slugs/games.py).
Skipped without ``SLUGS=/path/to/slugs``.
"""

from __future__ import annotations

import random
import subprocess

import pytest

from .games import random_game
from .test_slugs_identity import OURS, _real_slugs, light_corpus

SEED = 19
GAMES = 200
RUN = "--computeInterestingRunOfTheSystem"


def comparable(text: str):
    lines = text.split("\n")
    rows = [[cell.strip() for cell in line.split(" | ")] for line in lines[2:]]
    if len(rows) >= 3 and len(rows[-3]) > 1:  # the last table row (the text ends with "\n\n")
        rows[-3][0] = rows[-3][0].replace("(safety prop. violation)", "").strip().rstrip("+")
    return lines[:2], rows


def _stdout(binary, spec) -> str:
    return subprocess.run([str(binary), RUN, str(spec)], capture_output=True, text=True, timeout=300).stdout


def _differences(real, specs) -> list[str]:
    return [spec.name for spec in specs if comparable(_stdout(real, spec)) != comparable(_stdout(OURS, spec))]


def test_interesting_run_light_corpus(tmp_path):
    real = _real_slugs()
    files = light_corpus(tmp_path)
    assert len(files) >= 25
    assert not _differences(real, files)


def test_interesting_run_random_games(tmp_path):
    real = _real_slugs()
    rng = random.Random(SEED)
    specs = []
    for k in range(GAMES):
        spec = tmp_path / f"game{k:03d}.slugsin"
        spec.write_text(random_game(rng))
        specs.append(spec)
    assert not _differences(real, specs)


def test_abstract_trace_byte_identical(tmp_path):
    """--computeAbstractWinningTrace is deterministic: byte for byte, light corpus and games."""
    real = _real_slugs()
    specs = light_corpus(tmp_path)
    rng = random.Random(SEED)
    for k in range(GAMES):
        spec = tmp_path / f"game{k:03d}.slugsin"
        spec.write_text(random_game(rng))
        specs.append(spec)

    def out(binary, spec):
        return subprocess.run([str(binary), "--computeAbstractWinningTrace", str(spec)], capture_output=True,
                              text=True, timeout=300).stdout

    differ = [s.name for s in specs if out(real, s) != out(OURS, s)]
    assert not differ, differ[:10]
    assert sum("trace:" in out(OURS, s) for s in specs[:60]) >= 10  # not only empty outputs
