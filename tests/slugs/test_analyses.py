"""SLUGS's assumption analyses in slugs/build/slugs (issue 19) against independent truth.

Byte for byte against tests/slugs/analyses_model.py (an explicit-state transcription of
the analyses' definitions, sharing no code with slugs/src) on seeded random games, and the
option rules SLUGS applies to them. A real SLUGS's bytes are compared by
tests/slugs/test_analyses_identity.py (when SLUGS=/path is set).
"""

from __future__ import annotations

from pathlib import Path

import pytest


from .analyses_model import arena_of, assumptions_report, safety_liveness_report, weakened_safety_report
from .games import games_of
from .games import run_ours as run

REPO = Path(__file__).resolve().parents[2]
SEED = 1907
GAMES = 60


@pytest.fixture(scope="module")
def games(tmp_path_factory):
    return games_of(tmp_path_factory, "analysis_games", SEED, GAMES)


def _matches_the_model(games, flag: str, model) -> list[str]:
    """Runs OURS with ``flag`` on every game and checks its stdout is ``model(text, game)``,
    byte for byte, with no verdict line (the analysis replaces it, as in SLUGS); returns the
    model's reports."""
    reports = []
    for path, text, game in games:
        want = model(text, game)
        rc, out, err = run([flag], path)
        assert rc == 0, err
        assert out == want, path
        assert "RESULT:" not in err
        reports.append(want)
    return reports


def test_safety_liveness_interaction_matches_the_model(games):
    seen = set()
    for want in _matches_the_model(games, "--analyzeSafetyLivenessInteraction",
                                   lambda text, game: safety_liveness_report(arena_of(game))):
        seen |= {line.split(" within ")[0] for line in want.splitlines() if line.startswith(("Note", "- ", "However"))}
    # The games reach every branch of the report but one: "the environment can't falsify"
    # needs a spec unrealizable with safety only whose losing positions never meet the
    # initial condition, which the standard semantics rules out.
    assert len(seen) == 8, seen


def test_safety_liveness_rounds_derived_by_hand(tmp_path):
    # The environment has no legal next input once y = 1 (ENV_TRANS: y -> !x' and y -> x').
    # From the initial state (x = 0, y = 0) the system needs 2 steps to leave it stuck:
    # A_1 = {y = 1}, A_2 = every state (set y' = 1). Every part of the spec is realizable.
    spec = tmp_path / "g.slugsin"
    spec.write_text("[INPUT]\nx\n[OUTPUT]\ny\n[ENV_INIT]\n! x\n[SYS_INIT]\n! y\n"
                    "[ENV_TRANS]\n| ! y ! x'\n| ! y x'\n")
    rc, out, _ = run(["--analyzeSafetyLivenessInteraction"], spec)
    assert rc == 0
    rows = [line for line in out.splitlines() if line.startswith("|    ")]
    assert len(rows) == 16 and all(line.count("yes") == 2 for line in rows)
    assert "With a non-strict implication" not in out
    assert out.endswith("Note that with only the safety assumptions and guarantees, the system can falsify the "
                        "environment's specification within 2 steps.\n")


@pytest.mark.parametrize("flag", ["--analyzeSafetyLivenessInteraction", "--computeWeakenedSafetyAssumptions",
                                  "--analyzeAssumptions"])
def test_analyses_take_no_output_file_and_no_other_option(flag, tmp_path):
    spec = tmp_path / "g.slugsin"
    spec.write_text("[INPUT]\nx\n[OUTPUT]\ny\n[SYS_TRANS]\n| y' x'\n")
    rc, out, err = run([flag], spec)
    assert rc == 0 and out
    rc, out, err = run([flag, spec], tmp_path / "out.txt")
    assert rc == 1 and "take no OUTPUT file" in err and not (tmp_path / "out.txt").exists()
    for other in ("--sysInitRoboticsSemantics", "--explicitStrategy", "--analyzeInitialPositions"):
        rc, out, err = run([flag, other], spec)
        assert rc == 1 and "cannot be combined" in err, other


def test_weakened_safety_assumptions_match_the_model(games):
    reports = _matches_the_model(games, "--computeWeakenedSafetyAssumptions",
                                 lambda text, game: weakened_safety_report(game, text))
    nonempty = sum(want.count("\n") > 2 for want in reports)
    assert nonempty >= 5  # the comparison covers clauses, not only empty lists


def test_weakened_safety_derived_by_hand(tmp_path):
    # ENV_TRANS x' & (y | !x') = x' & y; the system keeps y = 1 (SYS_INIT y, SYS_TRANS y')
    # and needs x infinitely often. Step 1 tries exists x'. A = y (the environment then picks
    # any x': unrealizable, rejected), exists y. A = x' (realizable: accepted), exists x. x'
    # = x'. The CNF of x' is the one clause "x'". Without SYS_INIT/SYS_TRANS the system could
    # set y = 0 and leave the environment without a legal move, so the answer is "y" then.
    # The output y is declared first: SLUGS's variable order is y, y', x, x'.
    spec = tmp_path / "g.slugsin"
    spec.write_text("[OUTPUT]\ny\n[INPUT]\nx\n[SYS_INIT]\ny\n[SYS_TRANS]\ny'\n[ENV_TRANS]\nx'\n| y ! x'\n"
                    "[SYS_LIVENESS]\nx\n")
    rc, out, _ = run(["--computeWeakenedSafetyAssumptions"], spec)
    assert rc == 0
    assert out == "# Simplified safety assumption CNF clauses:\nx' \n# End of list\n"
    spec.write_text("[OUTPUT]\ny\n[INPUT]\nx\n[ENV_TRANS]\nx'\n| y ! x'\n[SYS_LIVENESS]\nx\n")
    rc, out, _ = run(["--computeWeakenedSafetyAssumptions"], spec)
    assert rc == 0
    assert out == "# Simplified safety assumption CNF clauses:\ny \n# End of list\n"


def test_analyze_assumptions_matches_the_model(games):
    verdicts, unreachable_only = set(), 0
    for want in _matches_the_model(games, "--analyzeAssumptions", lambda text, game: assumptions_report(game, text)):
        unreachable_only += want.count("(but not in most general stategy)")
        verdicts |= {line.split('" ', 1)[1].split(" 0")[0] for line in want.splitlines() if line.startswith('"')}
    assert len(verdicts) >= 5, verdicts  # the games reach every kind of verdict,
    assert unreachable_only >= 1  # and a goal helped only off the most general strategy


def test_analyze_assumptions_derived_by_hand(tmp_path):
    # The environment keeps x = 1 ("keep x"); the second assumption is a tautology; the
    # system's goal is x. Without "keep x" the environment can hold x = 0: unrealizable.
    # Without the tautology rho_e is unchanged: redundant. Without the only (automatic)
    # liveness assumption no environment goal is left, so nu Z is empty: crucially needed.
    spec = tmp_path / "g.slugsin"
    spec.write_text("[INPUT]\nx\n[OUTPUT]\ny\n[ENV_TRANS]\n## keep x \nx'\n# a comment keeps the name pending\n"
                    "| y ! y\n[SYS_LIVENESS]\nx\n")
    rc, out, _ = run(["--analyzeAssumptions"], spec)
    assert rc == 0
    assert out == ('Starting with a realizable specification (in the standard GR(1) semantics).\n\n'
                   '"keep x" is crucially needed.\n'
                   '"Safety Assumption 2" is redundant and implied by the other safety assumptions.\n'
                   '"Automatically added TRUE liveness assumption" is crucially needed.\n')
    spec.write_text("[INPUT]\nx\n[OUTPUT]\ny\n[SYS_INIT]\ny\n[SYS_TRANS]\ny'\n[SYS_LIVENESS]\n! y\n")
    rc, out, _ = run(["--analyzeAssumptions"], spec)
    assert rc == 0
    assert out == "Starting with an unrealizable specification --> Analyzing the assumptions does not make sense.\n"
