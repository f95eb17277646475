"""The explicit reference solver on hand-derived games and on the small corpus files
whose verdicts SLUGS records in ../shared/corpus/expected.tsv."""

from __future__ import annotations

import pytest

from synthesis.slugsin_reader import parse_slugsin, read_slugsin

from .reference import ExplicitGame, _var_table, solve


def game(body: str, inputs=("e",), outputs=("o",)) -> str:
    return "[INPUT]\n" + "\n".join(inputs) + "\n[OUTPUT]\n" + "\n".join(outputs) + "\n" + body


@pytest.mark.parametrize(
    "body, default, robotics",
    [
        # The system sees e' before choosing o': copying it is always possible.
        ("[SYS_TRANS]\n! ^ o' e'\n", True, True),
        # o must equal the NEXT input, chosen freely afterwards: cannot be predicted.
        ("[SYS_TRANS]\n! ^ o e'\n", False, False),
        # ... unless the environment promises e' = e (then keep o equal to e forever);
        # the initial o must be chosen right, so the robotics semantics (any init) fails.
        ("[ENV_TRANS]\n! ^ e' e\n[SYS_TRANS]\n! ^ o e'\n", True, False),
        # Infinitely often o, but o' is forced to follow e': needs the env goal "e".
        ("[SYS_TRANS]\n! ^ o' e'\n[SYS_LIVENESS]\no\n", False, False),
        ("[SYS_TRANS]\n! ^ o' e'\n[ENV_LIVENESS]\ne\n[SYS_LIVENESS]\no\n", True, True),
        # A goal on the transition: o' must differ from o infinitely often (toggle).
        ("[SYS_LIVENESS]\n^ o o'\n", True, True),
        # Toggling forbidden by safety: the goal cannot be met.
        ("[SYS_TRANS]\n! ^ o o'\n[SYS_LIVENESS]\n^ o o'\n", False, False),
        # Unsatisfiable ENV_INIT: realizable in both semantics.
        ("[ENV_INIT]\n& e ! e\n[SYS_TRANS]\n0\n", True, True),
        # Unsatisfiable SYS_INIT: unrealizable; vacuously fine for the robotics semantics.
        ("[SYS_INIT]\n0\n", False, True),
        # The environment can never move: every state is winning for the system.
        ("[ENV_TRANS]\n0\n[SYS_TRANS]\n0\n", True, True),
        # The system can never move while the environment can: lost.
        ("[SYS_TRANS]\n0\n", False, False),
        # Two env goals e and !e; the system must then hit o (o' free): fine.
        ("[ENV_LIVENESS]\ne\n! e\n[SYS_LIVENESS]\no\n! o\n", True, True),
        # The system must make o' = e' at every step where e' holds, and o infinitely
        # often, while the environment may keep e' false forever: lost in every semantics.
        ("[SYS_TRANS]\n| ! e' o'\n| e' ! o'\n[SYS_LIVENESS]\no\n", False, False),
    ],
)
def test_hand_games(body, default, robotics):
    spec = parse_slugsin(game(body))
    assert solve(spec) is default
    assert solve(spec, robotics=True) is robotics


def test_unsat_env_init_without_inputs_and_winning_set():
    spec = parse_slugsin("[OUTPUT]\na\nb\n[SYS_TRANS]\n| ! a ! a'\n[SYS_LIVENESS]\nb\n! b\n")
    g = ExplicitGame(spec)
    # a, once true, must become false; b toggles freely: every state is winning.
    assert g.winning == frozenset(range(4))
    spec = parse_slugsin("[OUTPUT]\na\n[SYS_TRANS]\n| a ! a'\n[SYS_LIVENESS]\na\n")
    g = ExplicitGame(spec)
    # a can never rise (a=0 forces a'=0), so only the state a=1 (staying 1) wins.
    assert g.winning == frozenset({1})
    assert g.realizable() is True and g.realizable(robotics=True) is False


def test_var_tables_are_the_index_bits():
    for width in range(1, 9):
        for position in range(width):
            t = _var_table(position, width)
            assert [(t >> i) & 1 for i in range(1 << width)] == [(i >> position) & 1 for i in range(1 << width)]


SMALL = 10  # bits the reference enumerates within a second or two


def test_small_corpus_verdicts(shared):
    rows = (shared / "corpus" / "expected.tsv").read_text().splitlines()[1:]
    checked = 0
    for row in rows:
        name, _, _, verdict, _ = row.split("\t")
        path = shared / "corpus" / name
        if not (name.endswith(".slugsin") or name.endswith(".txt")) or not path.exists():
            continue
        spec = read_slugsin(path)
        if len(spec.variables) > SMALL:
            continue
        assert ("realizable" if solve(spec) else "unrealizable") == verdict, name
        checked += 1
    assert checked >= 10
