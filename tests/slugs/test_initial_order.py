"""The initial variable order (slugs/src/order.cpp; docs/slugs.md, "Algorithm" and the tenth
round of levers) changes no output, only the speed.

Metamorphic: each seeded random game of tests/slugs/games.py whose inputs e0.. and outputs
s0.. have the same width (2 or 3 bits) gets one more SYS_TRANS line, a tautology that XORs a
bit of each with a compound formula (``| 1 ^ e0 & e1 s0`` and its mirror), which makes both
integer variables coordinates by the rule, so that the synthesizer interleaves them most
significant bit first. Its stdout, stderr and exit status under the options below must equal
those of the game as drawn, which keeps the bits' numbering and whose results test_differential checks against the
explicit reference solver. ``--verbose`` shows which order each run used, so the test fails if
the rule stops firing."""

from __future__ import annotations

import random

import pytest

from .games import random_game, run_ours

SEED = 20261218
GAMES = 300
FLAGS = ([], ["--explicitStrategy"], ["--explicitStrategy", "--jsonOutput"], ["--counterStrategy"],
         ["--sysInitRoboticsSemantics", "--explicitStrategy"], ["--biasForAction", "--explicitStrategy"],
         ["--extractExplicitPermissiveStrategy"], ["--analyzeInitialPositions"],
         ["--explicitStrategy", "--simpleRecovery"])


def _widths(text: str) -> tuple[list[str], list[str]]:
    """The declared inputs and outputs of a random game."""
    section, names = None, {"INPUT": [], "OUTPUT": []}
    for line in text.splitlines():
        if line.startswith("["):
            section = line.strip("[]")
        elif section in names and line.strip() and not line.startswith("#"):
            names[section].append(line.strip())
    return names["INPUT"], names["OUTPUT"]


def _games() -> list[tuple[int, str, str]]:
    """(index, game, variant) of the random games with e0.. and s0.. of one width, 2 or 3."""
    rng = random.Random(SEED)
    out = []
    for k in range(GAMES):
        text = random_game(rng)
        ins, outs = _widths(text)
        w = len(ins)
        if w not in (2, 3) or len(outs) != w or ins != [f"e{i}" for i in range(w)] or outs != [f"s{i}" for i in range(w)]:
            continue
        variant = text.replace("[SYS_TRANS]\n", "[SYS_TRANS]\n| 1 ^ e0 & e1 s0\n| 1 ^ s0 & s1 e0\n", 1)
        if "[SYS_TRANS]\n" not in text:
            variant = text + "\n[SYS_TRANS]\n| 1 ^ e0 & e1 s0\n| 1 ^ s0 & s1 e0\n"
        out.append((k, text, variant))
    return out


CASES = _games()


def test_enough_games_qualify():
    assert len(CASES) >= 30, len(CASES)


@pytest.mark.parametrize("index, text, variant", CASES, ids=[f"game{k:03d}" for k, _, _ in CASES])
def test_interleaved_order_changes_no_output(index, text, variant, tmp_path):
    plain, moved = tmp_path / "plain.slugsin", tmp_path / "moved.slugsin"
    plain.write_text(text)
    moved.write_text(variant)
    w = len(_widths(text)[0])
    expected_order = " ".join(f"{name}{i}" for i in reversed(range(w)) for name in ("e", "s"))
    _, _, err = run_ours(["--verbose"], moved)
    assert f"[bdd] initial order: coordinates interleaved, moved: {expected_order}" in err.splitlines()[0]
    _, _, err_plain = run_ours(["--verbose"], plain)  # the game as drawn keeps the numbering, so the
    assert err_plain.splitlines()[0].endswith("initial order: the bits' numbering")  # pair compares two orders
    for flags in FLAGS:
        assert run_ours(flags, moved) == run_ours(flags, plain), flags
