"""--interactiveStrategy on an unrealizable specification (issue 19): the shell then plays
the ENVIRONMENT's counterstrategy, as SLUGS's does. Sessions derived by hand on a tiny game
(no real SLUGS needed; test_traces_identity.py compares with one on the corpus and on
random games).

The game (bits x, y; inputs first): theta_e = !x, theta_s = y, rho_s = !(x' & y'), one
system goal y, no environment goal (SLUGS's TRUE). By hand, the environment's fixpoint
(counter.hpp: Z layers of nu Y. mu X. epre((!y | Z') & Y' & X'...)):
  - Z0 = FALSE: Y = !y (from y=0 the environment plays x'=1, which forces y'=0); its
    memorised moves are !y & x' (twice: the X iterates FALSE and !y);
  - Z1 = !y: Y = TRUE, moves !y | x' (from y=1 it must play x'=1 to force y'=0 into Z1);
  - Z2 = TRUE = E, the fixpoint (every state is the environment's), moves TRUE.
The positional strategy for the one assumption takes, per state, the first layer's moves:
!y & x' where y=0, then y & x' where y=1, i.e. x' = 1 everywhere; y' is left free.
"""

from __future__ import annotations

import subprocess

import pytest

from .games import OURS

SPEC = """[INPUT]
x

[OUTPUT]
y

[ENV_INIT]
! x

[SYS_INIT]
y

[SYS_TRANS]
! & x' y'

[SYS_LIVENESS]
y
"""


def _session(tmp_path, commands: str) -> subprocess.CompletedProcess:
    spec = tmp_path / "counter_shell.slugsin"
    spec.write_text(SPEC)
    return subprocess.run([str(OURS), "--interactiveStrategy", str(spec)], input=commands, capture_output=True,
                          text=True, timeout=60)


def test_the_shell_opens_on_an_unrealizable_spec(tmp_path):
    proc = _session(tmp_path, "XGETINIT\nXGETNOFLIVENESSPROPERTIES\nQUIT\n")
    assert proc.returncode == 0, proc.stderr
    assert "RESULT: Specification is unrealizable." in proc.stderr
    # E & theta_e & theta_s = !x & y: the smallest such position is x=0, y=1.
    assert proc.stdout == "> \n01,0\n> \n1\n1\n> "


def test_move_follows_the_environment_strategy(tmp_path):
    """STARTPOS (x=0, y=1), then MOVE with x'=1: the strategy's move (y' free, so the
    smallest, 0); the transition satisfies the TRUE assumption 0, the guarantee y on the state
    left (y=1), and lies in the strategy. From x=1, y=0 the input x'=0 is allowed by rho_e but
    not by the strategy: SLUGS's 'internal error' line."""
    commands = "STARTPOS\nMOVE\n0\n1\nMOVE\n0\n0\nQUIT\n"
    proc = _session(tmp_path, commands)
    assert proc.returncode == 0, proc.stderr
    lists = ("- The transition is a goal transition for the following liveness assumptions: 0\n"
             "- The transition is a goal transition for the following liveness guarantees: 0\n"
             "- The transition is a possible transition in a strategy for the following goals: 0\n")
    assert proc.stdout == (">  - x: 0\n - y: 1\n> Guarantee No.: To: \n - x':  - y' = 0\n" + lists +
                           "> Guarantee No.: To: \n - x': "
                           "    -> Error: Input not allowed here.\n"
                           "       -> Actually, that's an internal error!\n> ")


@pytest.mark.parametrize("forced, answer", [
    ("..", "aG"),                  # theta_e fixes x=0 ('a'); E fixes nothing; theta_s y=1 ('G')
    ("1.", "FAILASSUMPTIONS"),     # x=1 contradicts theta_e
    (".0", "FAILGUARANTEES\naa"),  # winning (E is everything), but theta_s wants y=1
])
def test_xcompleteinit_for_the_environment(tmp_path, forced, answer):
    proc = _session(tmp_path, f"XCOMPLETEINIT\n{forced}\nQUIT\n")
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout == f"> \n{answer}\n> "


@pytest.mark.parametrize("command, answer", [
    # The environment's strategy comes before rho_s: it fixes x'=1 ('S'), and then rho_s
    # fixes y'=0 ('g'): the letters in the other order than for a realizable spec. The TRUE
    # assumption is met by every transition (0 -> 0 modulo 1); guarantee y is not (y=0).
    ("00 .. 0 0", "Sg\n0\n0"),
    ("00 0. 0 0", "FORCEDNONWINNING"),         # x'=0 is not the environment's move
    ("00 .1 0 0", "FAILGUARANTEES\nSA\n0\n0"),  # x'=1, y'=1: the system is forced out of rho_s
    ("01 .. 0 0", "Sg\n0\n0"),                 # from y=1 the guarantee is met: 0 -> 1 mod 1 = 0
])
def test_xstrategytransition_for_the_environment(tmp_path, command, answer):
    proc = _session(tmp_path, f"XSTRATEGYTRANSITION\n{command}\nQUIT\n")
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout == f"> \n{answer}\n> "


def test_xmaketrans_is_refused_as_slugs_does(tmp_path):
    """SLUGS's XMAKETRANS is for realizable specs only: it stops with an error (exit 1)."""
    proc = _session(tmp_path, "XGETINIT\nXMAKETRANS\n1\nXGETINIT\n")
    assert proc.returncode == 1
    assert proc.stdout == "> \n01,0\n> \n"
    assert "XMAKETRANS is only supported for realizable specifications" in proc.stderr
