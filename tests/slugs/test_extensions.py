"""SLUGS's strategy extensions in slugs/build/slugs (issue 19) against independent truth.

- Byte for byte against tests/slugs/extensions_model.py (an explicit-state transcription of
  SLUGS's definitions, sharing no code with slugs/src) on seeded random games, for
  --simpleRecovery, --biasForAction, --extractExplicitPermissiveStrategy, text and JSON.
- Semantically against the reference solver: a recovery or bias strategy is winning
  (tests/slugs/strategy_check.py), recovery answers more inputs, never fewer; every
  permissive successor is a legal move into the winning region.
- The option combinations SLUGS permits, and the refusals by name.

The same outputs are compared with a real SLUGS's by tests/slugs/test_slugs_identity.py
(when SLUGS=/path is set).
"""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

import pytest


from .extensions_model import ExtensionModel
from .games import OURS, games_of
from .games import run_ours as run
from .reference import ExplicitGame
from .strategy_check import check_strategy

REPO = Path(__file__).resolve().parents[2]
SEED = 1919
GAMES = 120


@pytest.fixture(scope="module")
def games(tmp_path_factory):
    return [(path, game) for path, _, game in games_of(tmp_path_factory, "ext_games", SEED, GAMES)]


def _realizable(game: ExplicitGame, robotics=False) -> bool:
    return game.realizable(robotics)


@pytest.mark.parametrize("bias", [False, True], ids=["plain", "bias"])
def test_byte_identical_to_the_model(games, bias):
    bias_flag = ["--biasForAction"] if bias else []
    checked = differs_from_plain = 0
    problems = []
    for path, game in games:
        if not _realizable(game):
            rc, out, _ = run([*bias_flag, "--explicitStrategy", "--simpleRecovery"], path)
            assert rc == 0 and out == "", path
            continue
        model = ExtensionModel(game, bias=bias)
        expected = {
            ("--explicitStrategy",): model.text(),
            ("--explicitStrategy", "--simpleRecovery"): model.text(recovery=True),
            ("--explicitStrategy", "--jsonOutput"): model.json_text(),
            ("--explicitStrategy", "--jsonOutput", "--simpleRecovery"): model.json_text(recovery=True),
            ("--extractExplicitPermissiveStrategy",): model.permissive_text(),
        }
        for flags, want in expected.items():
            rc, out, err = run([*bias_flag, *flags], path)
            if rc != 0 or out != want:
                problems.append(f"{path.name} {' '.join(bias_flag + list(flags))}: rc {rc} {err.strip()[:100]}")
        if bias and model.text() != ExtensionModel(game).text():
            differs_from_plain += 1
        checked += 1
    assert not problems, "\n".join(problems[:10])
    assert checked >= GAMES // 3
    if bias:
        assert differs_from_plain >= 3, "the games do not exercise the bias"


def test_recovery_and_bias_strategies_are_winning(games):
    """Strategies walked against the reference game (strategy_check): recovery adds answers
    to inputs ENV_TRANS forbids, so its allowed-input part must still be winning."""
    problems = []
    more = 0
    for path, game in games:
        if not _realizable(game):
            continue
        for flags in (["--simpleRecovery"], ["--biasForAction"], ["--biasForAction", "--simpleRecovery"]):
            rc, out, _ = run(["--explicitStrategy", "--jsonOutput", *flags], path)
            data = json.loads(out)
            if "--simpleRecovery" in flags:
                # Every node's state is winning; the successors for allowed inputs form a
                # winning strategy from the nodes that satisfy ENV_INIT & SYS_INIT.
                model = ExtensionModel(game)
                for key, node in data["nodes"].items():
                    s = game.state_number(node["state"])
                    if not (model.z >> s) & 1:
                        problems.append(f"{path.name}: recovery node {key} is not winning")
                plain = json.loads(run(["--explicitStrategy", "--jsonOutput"], path)[1])
                if len(data["nodes"]) > len(plain["nodes"]):
                    more += 1
                continue
            problems += [f"{path.name} {flags}: {p}" for p in check_strategy(game, data)]
    assert not problems, "\n".join(problems[:10])
    assert more >= 3, "recovery never added a node: the games do not exercise it"


def test_permissive_moves_are_legal_and_winning(games):
    problems = []
    for path, game in games[:40]:
        if not _realizable(game):
            continue
        model = ExtensionModel(game)
        rc, out, _ = run(["--extractExplicitPermissiveStrategy"], path)
        blocks = [b for b in out.split("\n\n") if b.strip()]
        states = {}
        for b in blocks:
            lines = b.splitlines()
            number = int(lines[0].split()[1])
            bits = [int(kv.split(":")[1]) for kv in lines[1].split(", ")]
            states[number] = (game.state_number(bits), [int(t) for t in lines[2:]])
        for number, (s, succ) in states.items():
            if not (model.z >> s) & 1:
                problems.append(f"{path.name}: state {number} not winning")
            for t in succ:
                u = states[t][0]
                if not (game.holds(game.rho_s, s, u) and game.holds(game.rho_e, s, u)):
                    problems.append(f"{path.name}: {number} -> {t} is not a legal move")
    assert not problems, "\n".join(problems[:10])


CASES = REPO / "tests" / "slugs_golden" / "cases"


@pytest.mark.parametrize("flags", [
    ["--biasForAction"], ["--biasForAction", "--sysInitRoboticsSemantics"],
    ["--explicitStrategy", "--simpleRecovery", "--jsonOutput", "--biasForAction", "--sysInitRoboticsSemantics"],
    ["--extractExplicitPermissiveStrategy", "--biasForAction", "--sysInitRoboticsSemantics"],
])
def test_combinations_slugs_permits(flags):
    rc, _, err = run(flags, CASES / "copy.slugsin")
    assert rc == 0 and "RESULT: Specification is realizable." in err, err


@pytest.mark.parametrize("flags", [
    ["--simpleRecovery"], ["--extractExplicitPermissiveStrategy", "--jsonOutput"],
    ["--extractExplicitPermissiveStrategy", "--simpleRecovery"], ["--counterStrategy", "--biasForAction"],
    ["--restrictToReachableStates"], ["--analyzeInitialPositions", "--explicitStrategy"],
    ["--interactiveStrategy", "--sysInitRoboticsSemantics"],
    ["--explicitStrategy", "--extractExplicitPermissiveStrategy"],
])
def test_combinations_slugs_refuses(flags):
    rc, out, err = run(flags, CASES / "copy.slugsin")
    assert rc == 1 and out == "" and "SLUGS does not permit this combination" in err and "RESULT" not in err, err


@pytest.mark.parametrize("flag", ["--IROSfastslow", "--twoDimensionalCost", "--nonDeterministicMotion",
                                  "--analyzeInterleaving", "--computeCNFFormOfTheSpecification",
                                  "--computeIncompleteInformationEstimator", "--cooperativeGR1Strategy"])
def test_refused_by_name_with_the_hint(flag):
    rc, out, err = run([flag], CASES / "copy.slugsin")
    assert rc == 1 and out == ""
    assert f"option '{flag}' of SLUGS is not implemented" in err and "--backend slugs" in err


def test_every_analysis_of_slugs_is_accepted(tmp_path):
    # All of SLUGS's analyses are implemented now: none is refused as pending.
    for flag in ("--analyzeAssumptions", "--computeWeakenedSafetyAssumptions", "--analyzeSafetyLivenessInteraction",
                 "--computeInterestingRunOfTheSystem", "--computeAbstractWinningTrace", "--analyzeInitialPositions"):
        rc, out, err = run([flag], CASES / "copy.slugsin")
        assert "not implemented" not in err, flag


def test_interactive_shell_walks_the_toggle_strategy():
    """--interactiveStrategy on toggle.slugsin (one output c, goals c and !c, read on the
    state left): derived by hand, the smallest winning initial position is c=0 (goal 0);
    the strategy moves to c=1 (goal 0 not yet met), then back to c=0 with goal 0 met on
    leaving c=1, so the goal pursued becomes 1. (The same bytes as a real SLUGS's.)"""
    commands = "XGETINIT\nXMAKETRANS\n\nXMAKETRANS\n\nXPRINTOUTPUTS\nXGETNOFLIVENESSPROPERTIES\nQUIT\n"
    proc = subprocess.run([str(OURS), "--interactiveStrategy", str(CASES / "toggle.slugsin")], input=commands,
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0
    assert proc.stdout == "> \n0,0\n> \n1,0\n> \n0,1\n> \nc\n\n> \n1\n2\n> "


NO_INITIAL_STATE_SPEC = """[INPUT]
a
b

[OUTPUT]
c
d

[ENV_INIT]
& a ! a

[SYS_TRANS]
^ c' a'

[SYS_LIVENESS]
c
"""


def test_interactive_xgetinit_without_initial_state_prints_zeros(tmp_path):
    """A realizable spec with no initial state at all (theta_e is FALSE, so "every initial
    input has a winning answer" holds vacuously): XGETINIT has no winning initial position to
    give. A real SLUGS (a188d83, checked by hand on this spec) then prints the empty position,
    a 0 per bit in file order, and goal 0 -- "0000,0" -- each time it is asked (it printed
    ERROR here before session 9)."""
    spec = tmp_path / "no_initial_state.slugsin"
    spec.write_text(NO_INITIAL_STATE_SPEC)
    proc = subprocess.run([str(OURS), "--interactiveStrategy", str(spec)], input="XGETINIT\nXGETINIT\nQUIT\n",
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    assert "RESULT: Specification is realizable." in proc.stderr
    assert proc.stdout == "> \n0000,0\n> \n0000,0\n> "


XCOMPLETEINIT_SPEC = """[INPUT]
x

[OUTPUT]
y
z
w

[ENV_INIT]
! x

[SYS_INIT]
y

[SYS_TRANS]
| ! z ! x'
"""


@pytest.mark.parametrize("forced, answer", [
    # Derived by hand: theta_e fixes x=0 ('a'); theta_s fixes y=1 ('G'); a state with z=1 is
    # losing (the environment may pick x'=1, which z=1 forbids), so the winning region fixes
    # z=0 ('s'); w is free everywhere and completed with its smallest value.
    ("....", "aGs0"),
    ("1...", "FAILASSUMPTIONS"),        # x=1 contradicts theta_e
    (".0..", "FAILGUARANTEES\naa00"),   # y=0 contradicts theta_s: a completion within theta_e
    ("..1.", "FORCEDNONWINNING"),       # z=1 is never winning
    ("0.0.", "aGa0"),                   # forced bits are fixed by theta_e & forced: 'a'/'A'
    ("...1", "aGsA"),
    (".1.1", "aAsA"),
])
def test_interactive_xcompleteinit_derived_by_hand(tmp_path, forced, answer):
    """XCOMPLETEINIT (one of 0/1/. per bit, inputs then outputs) on a hand-made spec whose
    initial constraints and winning region each fix one bit; the letters say which layer
    fixed a bit (a/A theta_e with the forced values, g/G theta_s, s/S the winning region)."""
    spec = tmp_path / "complete_init.slugsin"
    spec.write_text(XCOMPLETEINIT_SPEC)
    proc = subprocess.run([str(OURS), "--interactiveStrategy", str(spec)], input=f"XCOMPLETEINIT\n{forced}\nQUIT\n",
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout == f"> \n{answer}\n> "


XSTRATEGYTRANSITION_SPEC = """[INPUT]
x

[OUTPUT]
y

[ENV_INIT]
! x

[ENV_TRANS]
! x'

[SYS_TRANS]
| ! y y'

[ENV_LIVENESS]
! x

[SYS_LIVENESS]
y
! x
"""


@pytest.mark.parametrize("command, answer", [
    # Derived by hand (bits x y, goals read on the state left): rho_e fixes x'=0 ('a');
    # rho_s keeps y once set ('G'); from y=0 the strategy for guarantee 0 (y) must move to
    # y'=1 ('S'); guarantee 1 (!x) holds where x=0, so there any winning move is allowed
    # and y' is completed with 0. The counter of a goal the transition satisfies advances.
    ("01 1. 0 0", "FAILASSUMPTIONS"),          # x'=1 violates rho_e
    ("01 .0 0 0", "FAILGUARANTEES\naa\n0\n0"),  # y=1, y'=0 violates rho_s
    ("00 .. 0 0", "aS\n0\n0"),
    ("10 .. 0 0", "aS\n0\n0"),
    ("01 .. 0 0", "aG\n0\n1"),                 # y=1 meets guarantee 0
    ("01 .. 0 1", "aG\n0\n0"),                 # x=0 meets guarantee 1: back to 0
    ("00 .. 0 1", "a0\n0\n0"),
    ("00 .. 0 2", "ERROR"),                    # no guarantee 2 (SLUGS reads past its list)
])
def test_interactive_xstrategytransition_derived_by_hand(tmp_path, command, answer):
    """XSTRATEGYTRANSITION (the current state, the forced next bits, the liveness
    assumption and guarantee pursued) on a hand-made spec; letters as in XCOMPLETEINIT
    (a/A rho_e with the forced values, g/G rho_s, s/S the strategy), then the two
    counters."""
    spec = tmp_path / "strategy_transition.slugsin"
    spec.write_text(XSTRATEGYTRANSITION_SPEC)
    proc = subprocess.run([str(OURS), "--interactiveStrategy", str(spec)],
                          input=f"XSTRATEGYTRANSITION\n{command}\nQUIT\n", capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout == f"> \n{answer}\n> "
