"""Differential tests: the synthesizer (slugs/build/slugs, docs/slugs.md) against the
explicit reference solver (tests/slugs/reference.py) on seeded random games.

For every game (tests/slugs/games.py, seed ``SEED``, ``GAMES`` of them):
- the verdict of the default semantics equals the reference's, with a strategy and without
  (realizability alone takes other paths in gr1.cpp), and so (for every second
  game) does that of ``--sysInitRoboticsSemantics`` (with its strategy checked too) and
  (for every eighth game) that of ``--fixedPointRecycling``;
- a realizable game's ``--explicitStrategy --jsonOutput`` strategy passes
  strategy_check.check_strategy (walked state by state, goals checked on its cycles);
  for every tenth one the text strategy lists the same nodes, and for every twentieth
  the strategy written to a trailing OUTPUT file is the one printed on stdout;
- an unrealizable game's ``--counterStrategy`` passes strategy_check.check_counterstrategy.
Mutated games with one broken line must fail with exit status 1 and a one-line
``file:line:`` error naming the line that synthesis/slugsin_reader.py rejects.

The binary under test is ``slugs/build/slugs`` (``make test`` builds it first), or the one
named by the environment variable ``SLUGS_UNDER_TEST`` (for running this harness against
a real SLUGS). Failing games are written to ``build/slugs-differential/`` for replay.
"""

from __future__ import annotations

import json
import os
import random
import re
import subprocess
from pathlib import Path

import pytest

from compiler.diagnostics import SpecError
from synthesis.slugsin_reader import parse_slugsin

from .games import mutate_to_error, random_game
from .reference import ExplicitGame
from .strategy_check import check_counterstrategy, check_strategy, text_strategy_as_json

SEED = 20261213
GAMES = 520
ERROR_GAMES = 60
REPO = Path(__file__).resolve().parents[2]
KEEP = REPO / "build" / "slugs-differential"
TIMEOUT = 30


def _binary() -> Path:
    named = os.environ.get("SLUGS_UNDER_TEST")
    path = Path(named) if named else REPO / "slugs" / "build" / "slugs"
    if not (path.is_file() and os.access(path, os.X_OK)):
        pytest.fail(f"the synthesizer binary {path} is missing: build it with `make build` "
                    "(or name one with SLUGS_UNDER_TEST=/path/to/slugs)", pytrace=False)
    return path


@pytest.fixture(scope="module")
def binary() -> Path:
    return _binary()


@pytest.fixture(scope="module")
def game_dir(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("games")


def _games() -> list[str]:
    rng = random.Random(SEED)
    return [random_game(rng) for _ in range(GAMES)]


GAME_TEXTS = _games()


def run(binary: Path, flags: list[str], path: Path) -> tuple[str, str, int]:
    """Run the binary; return (verdict or None-like text, stdout, exit status)."""
    proc = subprocess.run([str(binary), *flags, str(path)], capture_output=True, text=True, timeout=TIMEOUT)
    if "RESULT: Specification is realizable." in proc.stderr:
        verdict = "realizable"
    elif "RESULT: Specification is unrealizable." in proc.stderr:
        verdict = "unrealizable"
    else:
        verdict = f"no verdict (exit {proc.returncode}): {proc.stderr.strip()[-300:]}"
    return verdict, proc.stdout, proc.returncode


def _keep(name: str, text: str) -> Path:
    KEEP.mkdir(parents=True, exist_ok=True)
    path = KEEP / name
    path.write_text(text)
    return path


def _word(b: bool) -> str:
    return "realizable" if b else "unrealizable"


@pytest.mark.parametrize("index", range(GAMES), ids=lambda k: f"game{k:03d}")
def test_game(index: int, binary: Path, game_dir: Path):
    text = GAME_TEXTS[index]
    path = game_dir / f"game{index:03d}.slugsin"
    path.write_text(text)
    game = ExplicitGame(parse_slugsin(text, str(path)))
    expected = _word(game.realizable())
    expected_robotics = _word(game.realizable(robotics=True))
    problems: list[str] = []

    verdict, out, status = run(binary, ["--explicitStrategy", "--jsonOutput"], path)
    if verdict != expected:
        problems.append(f"default semantics: binary says {verdict}, reference says {expected}")
    elif verdict == "realizable":
        try:
            data = json.loads(out)
        except ValueError as err:
            problems.append(f"strategy is not JSON: {err}")
        else:
            problems += [f"strategy: {p}" for p in check_strategy(game, data)]
            if index % 20 == 0 and not problems:
                # The optional trailing OUTPUT argument gets the same strategy.
                target = game_dir / f"game{index:03d}.json"
                subprocess.run([str(binary), "--explicitStrategy", "--jsonOutput", str(path), str(target)],
                               capture_output=True, text=True, timeout=TIMEOUT)
                if not target.exists() or target.read_text() != out:
                    problems.append("the strategy written to the OUTPUT file differs from the one on stdout")
            if index % 10 == 0 and not problems:
                _, text_out, _ = run(binary, ["--explicitStrategy"], path)
                try:
                    if text_strategy_as_json(text_out, game.names)["nodes"] != data["nodes"]:
                        problems.append("text strategy lists other nodes than the JSON strategy")
                except ValueError as err:
                    problems.append(f"text strategy unparsable: {err}")
    else:
        _, counter, _ = run(binary, ["--counterStrategy"], path)
        problems += [f"counterstrategy: {p}" for p in check_counterstrategy(game, counter)]

    verdict, out, _ = run(binary, ["--sysInitRoboticsSemantics", "--explicitStrategy", "--jsonOutput"], path) \
        if index % 2 == 0 else (expected_robotics, None, 0)
    if verdict != expected_robotics:
        problems.append(f"--sysInitRoboticsSemantics: binary says {verdict}, reference says {expected_robotics}")
    elif verdict == "realizable" and out is not None:
        try:
            problems += [f"robotics strategy: {p}" for p in check_strategy(game, json.loads(out), robotics=True)]
        except ValueError as err:
            problems.append(f"robotics strategy is not JSON: {err}")

    # Realizability alone (no strategy, so no layers are kept): the fixpoint may then compute
    # each cpre only on the states a layer can still gain (gr1.cpp), which no strategy mode
    # exercises.
    verdict, _, _ = run(binary, [], path)
    if verdict != expected:
        problems.append(f"realizability only (no options): binary says {verdict}, reference says {expected}")

    if index % 8 == 0:
        verdict, _, _ = run(binary, ["--fixedPointRecycling"], path)
        if verdict != expected:
            problems.append(f"--fixedPointRecycling: binary says {verdict}, reference says {expected}")

    if problems:
        kept = _keep(path.name, text)
        pytest.fail(f"{kept}:\n  " + "\n  ".join(problems[:12]), pytrace=False)


def test_generator_covers_the_interesting_cases():
    """The random games are not all alike: both verdicts, empty and unsatisfiable inits,
    primed goals, memo buffers and repeated sections all occur."""
    specs = [parse_slugsin(t) for t in GAME_TEXTS]
    verdicts = [ExplicitGame(s).realizable() for s in specs]
    assert 0.25 < sum(verdicts) / len(verdicts) < 0.75
    assert sum(not ExplicitGame(s).env_initial_inputs() for s in specs) >= 10
    assert sum(1 for t in GAME_TEXTS if "$ " in t) >= 100
    assert sum(1 for t in GAME_TEXTS if "? " in t) >= 50
    assert sum(1 for s in specs if not s.sys_liveness) >= 50
    assert sum(1 for s in specs if any("'" in str(f) for f in s.sys_liveness + s.env_liveness)) >= 100
    assert sum(1 for t in GAME_TEXTS if len(re.findall(r"^\[SYS_TRANS\]", t, re.M)) > 1) >= 10
    assert sum(1 for s in specs if not s.env_init and not s.sys_init) >= 20


def _error_cases() -> list[tuple[str, int]]:
    rng = random.Random(SEED + 1)
    cases = []
    while len(cases) < ERROR_GAMES:
        text = mutate_to_error(rng, random_game(rng))
        try:
            parse_slugsin(text, "x")
        except SpecError as err:
            cases.append((text, err.diagnostics[0].line))
    return cases


@pytest.mark.parametrize("index", range(ERROR_GAMES), ids=lambda k: f"flawed{k:02d}")
def test_flawed_game_is_a_located_error(index: int, binary: Path, game_dir: Path):
    text, line = _ERROR_CASES[index]
    path = game_dir / f"flawed{index:02d}.slugsin"
    path.write_text(text)
    proc = subprocess.run([str(binary), str(path)], capture_output=True, text=True, timeout=TIMEOUT)
    errors = [l for l in proc.stderr.splitlines() if re.match(rf"{re.escape(str(path))}:\d+(:\d+)?: error: ", l)]
    if proc.returncode != 1 or not errors or f"{path}:{line}:" not in errors[0]:
        kept = _keep(path.name, text)
        pytest.fail(f"{kept}: expected exit 1 and '{path.name}:{line}:...: error: ...', got exit "
                    f"{proc.returncode} and stderr {proc.stderr.strip()[-300:]!r}", pytrace=False)


_ERROR_CASES = _error_cases()
