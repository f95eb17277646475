"""SLUGS's runs and traces in slugs/build/slugs (issue 19): --computeInterestingRunOfTheSystem.

- Byte for byte against tests/slugs/interesting_run_model.py (explicit states, nothing
  shared with slugs/src) on seeded random games.
- Semantically, from our output alone: the run is a legal play from a winning initial
  state, inside the winning region, with goal counters that move as the table says.
- The glibc sequence the random choices use, against the C library itself.
- The option combinations SLUGS permits.

tests/slugs/test_traces_identity.py compares the same outputs with a real SLUGS's.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import platform
import random
from pathlib import Path

import pytest


from .extensions_model import ExtensionModel
from .games import games_of
from .games import run_ours as run
from .interesting_run_model import NO_INITIAL, GlibcRand, InterestingRunModel
from .reference import ExplicitGame

REPO = Path(__file__).resolve().parents[2]
CASES = REPO / "tests" / "slugs_golden" / "cases"
SEED = 2019
GAMES = 70
RUN = "--computeInterestingRunOfTheSystem"


@pytest.fixture(scope="module")
def games(tmp_path_factory):
    return [(path, game) for path, _, game in games_of(tmp_path_factory, "trace_games", SEED, GAMES)]


def test_glibc_sequence_matches_the_c_library():
    if platform.system() != "Linux" or "glibc" not in " ".join(platform.libc_ver()):
        pytest.skip("the C library is not glibc")
    libc = ctypes.CDLL(ctypes.util.find_library("c"))
    libc.srand(1)
    ours = GlibcRand()
    assert [ours() for _ in range(2000)] == [libc.rand() for _ in range(2000)]
    assert GlibcRand()() == 1804289383  # glibc's documented first value for seed 1


def test_interesting_run_byte_identical_to_the_model(games):
    problems, tables, short, fulfilled = [], 0, 0, 0
    for path, game in games:
        want = InterestingRunModel(ExtensionModel(game)).text()
        rc, out, err = run([RUN], path)
        if rc != 0 or out != want:
            problems.append(f"{path.name}: rc {rc} {err.strip()[:120]}")
        if "RESULT" in err:
            problems.append(f"{path.name}: an analysis prints no verdict")
        if want != NO_INITIAL:
            tables += 1
            short += "Loses" in want
            fulfilled += "+ |" in want
    assert not problems, "\n".join(problems[:10])
    # The games exercise runs, runs that end in a deadlock, and goals being met.
    assert tables >= GAMES // 3 and short >= 3 and fulfilled >= 5, (tables, short, fulfilled)


def _parse_run(game: ExplicitGame, out: str):
    """[(state or None, env goal, env '+', sys goal, sys '+')] from our table."""
    names = game.names
    rows = []
    for line in out.splitlines()[2:]:
        if not line.strip():
            continue
        env_col, sys_col, rest = line.split(" | ", 2)
        env_col, sys_col = env_col.strip(), sys_col.strip()
        cells = rest.replace("|", " ").split()
        if cells[0].endswith("Loses"):
            rows.append((None, int(env_col[0]), env_col.endswith("+"), int(sys_col.rstrip("+")), sys_col.endswith("+")))
            continue
        value = {}
        for c in cells:  # plain bits; the random games have no integer groups except '@' names
            if "=" in c:
                key, v = c.split("=")
                bits = [b for b, n in enumerate(names) if n.startswith(key + "@")]
                low = int(names[bits[0]].split("@0.")[1].split(".")[0])
                for k, b in enumerate(bits):
                    value[b] = ((int(v) - low) >> k) & 1
            else:
                value[names.index(c.lstrip("!"))] = 0 if c.startswith("!") else 1
        s = sum(value[b] << b for b in range(game.n))
        rows.append((s, int(env_col.split("+")[0].split()[0]), "+" in env_col, int(sys_col.rstrip("+")), sys_col.endswith("+")))
    return rows


def test_interesting_run_is_a_legal_play_inside_the_winning_region(games):
    """What SLUGS promises of the run, checked on our output with the reference game only:
    it starts in Z & ENV_INIT & SYS_INIT, every step satisfies ENV_TRANS and SYS_TRANS and
    stays in Z, a goal counter moves on (cyclically) exactly after a '+', and a run that
    stops before 100 steps ends in an environment deadlock (Env.Loses)."""
    problems, checked = [], 0
    for path, game in games:
        rc, out, _ = run([RUN], path)
        if out == NO_INITIAL:
            continue
        model = ExtensionModel(game)
        rows = _parse_run(game, out)
        s0 = rows[0][0]
        if not ((model.z >> s0) & 1 and game.init_ok(s0, "ENV_INIT") and game.init_ok(s0, "SYS_INIT")):
            problems.append(f"{path.name}: the run does not start in a winning initial state")
        n_env, n_sys = len(game.env_goals), len(game.sys_goals)
        for (s, i, ei, j, sj), (t, i2, _, j2, _) in zip(rows, rows[1:]):
            if i2 != ((i + 1) % n_env if ei else i) or j2 != ((j + 1) % n_sys if sj else j):
                problems.append(f"{path.name}: goal counters do not follow the '+' marks")
            if t is None:
                continue
            if not (game.holds(game.rho_e, s, t) and game.holds(game.rho_s, s, t) and (model.z >> t) & 1):
                problems.append(f"{path.name}: step {s} -> {t} is not a legal move inside Z")
        if rows[-1][0] is None:
            # Inside Z the strategy answers every allowed input, and the environment's
            # choice keeps some allowed input: a play can only stop at an environment
            # deadlock (no allowed next input), which the table must call Env.Loses.
            if model.allowed[rows[-2][0]] or "Env.Loses" not in out:
                problems.append(f"{path.name}: the run stops early though the environment can move")
        elif len(rows) != 101:
            problems.append(f"{path.name}: {len(rows)} rows, not 101")
        checked += 1
    assert not problems, "\n".join(problems[:10])
    assert checked >= GAMES // 3


@pytest.mark.parametrize("flags", [
    [RUN, "--explicitStrategy"], [RUN, "--sysInitRoboticsSemantics"], [RUN, "--biasForAction"],
    [RUN, "--analyzeInitialPositions"], [RUN, "--counterStrategy"],
])
def test_interesting_run_stands_alone(flags):
    rc, out, err = run(flags, CASES / "copy.slugsin")
    assert rc == 1 and out == "" and "SLUGS does not permit this combination" in err, err


def test_interesting_run_with_no_winning_initial_state(tmp_path):
    """An unrealizable spec whose only initial state loses at once: SLUGS's one line."""
    spec = tmp_path / "lose.slugsin"
    spec.write_text("[INPUT]\nx\n[OUTPUT]\ny\n[SYS_TRANS]\n0\n")
    rc, out, err = run([RUN], spec)
    assert rc == 0 and out == NO_INITIAL and "RESULT" not in err


# --- --computeAbstractWinningTrace ---------------------------------------------------------

TRACE = "--computeAbstractWinningTrace"


def test_abstract_trace_byte_identical_to_the_model(games):
    from .abstract_trace_model import AbstractTraceModel

    problems, tables = [], {"Abstract countertrace:": 0, "Abstract trace:": 0}
    for path, game in games:
        want = AbstractTraceModel(ExtensionModel(game)).text()
        rc, out, err = run([TRACE], path)
        if rc != 0 or out != want:
            problems.append(f"{path.name}: rc {rc} {err.strip()[:120]}")
        for key in tables:
            tables[key] += key in want
    assert not problems, "\n".join(problems[:10])
    assert min(tables.values()) >= 5, tables  # both sides' traces are exercised


def _parse_traces(game: ExplicitGame, out: str) -> dict[str, list[set[int]]]:
    """{title: [set of states of each round, round 0 first]} from SLUGS's table layout."""
    names = game.names
    result, title, grid = {}, None, []
    for line in out.splitlines() + [""]:
        if line.endswith("trace:"):
            title, grid = line, []
        elif line.startswith("|") and title:
            grid.append([c.strip() for c in line.split("|") if c.strip()])
        elif not line and title:
            header, *rows = grid
            rounds = []
            for k in range(1, len(header)):
                states = set(game.states)
                for row in rows:
                    label, cell = row[0], row[k]
                    if cell == "X":
                        states = set()
                    elif cell != "*":
                        if label in names:
                            b = names.index(label)
                            states = {s for s in states if (s >> b) & 1 == int(cell)}
                        else:
                            bits = [b for b, n in enumerate(names) if n.startswith(label + "@")]
                            low = int(names[bits[0]].split("@0.")[1].split(".")[0])
                            v = int(cell) - low
                            states = {s for s in states if all((s >> b) & 1 == (v >> i) & 1 for i, b in enumerate(bits))}
                rounds.append(states)
            result[title] = rounds
            title = None
    return result


def test_abstract_traces_are_winning_for_the_side_they_claim(games):
    """From our output and the reference game alone: the trace starts in an initial state;
    from every state of a round the side can force the next round whatever the other side
    does (the environment: some allowed input after which every SYS_TRANS answer is in it;
    the system: an answer in it to every allowed input); the environment's last round is
    one input that is allowed and leaves the system no move from every state of the round
    before; the system's last round is empty (the environment has no move left)."""
    problems, checked = [], 0
    for path, game in games:
        rc, out, _ = run([TRACE], path)
        model = ExtensionModel(game)
        for title, rounds in _parse_traces(game, out).items():
            env = title == "Abstract countertrace:"
            (s0,) = rounds[0]
            if not (game.init_ok(s0, "ENV_INIT") and game.init_ok(s0, "SYS_INIT")):
                problems.append(f"{path.name} {title} does not start in an initial state")
            for here, there in zip(rounds[:-1], rounds[1:]):
                if env and there is rounds[-1] and len(rounds) > 1:
                    inputs = {t & game.input_mask for t in there}
                    if len(inputs) != 1 or any(x not in model.allowed[s] or model.rho_s[s] & model.block[x]
                                               for s in here for x in inputs):
                        problems.append(f"{path.name}: the last input does not deadlock the system")
                    continue
                target = sum(1 << t for t in there)
                for s in here:
                    answers = [model.rho_s[s] & model.block[x] for x in model.allowed[s]]
                    ok = any(a & ~target == 0 for a in answers) if env else all(a & target for a in answers)
                    if not ok:
                        problems.append(f"{path.name} {title}: state {s} cannot force the next round")
            if not env and rounds[-1]:
                problems.append(f"{path.name}: the system's trace does not end in an environment deadlock")
            checked += 1
    assert not problems, "\n".join(problems[:10])
    assert checked >= 10


@pytest.mark.parametrize("flags", [[TRACE, "--explicitStrategy"], [TRACE, RUN], [TRACE, "--sysInitRoboticsSemantics"]])
def test_abstract_trace_stands_alone(flags):
    rc, out, err = run(flags, CASES / "copy.slugsin")
    assert rc == 1 and out == "" and "SLUGS does not permit this combination" in err, err


# --- --interactiveStrategy: XMAKETRANSRANDOM --------------------------------------------------

def _shell_model(game: ExplicitGame, inputs: list[int]) -> str:
    """The expected session of XGETINIT then XMAKETRANSRANDOM for each next input of
    ``inputs``: the explicit positional strategy, the next state picked bit by bit with
    glibc's coins (interesting_run_model.InterestingRunModel.pick), the goal moved past
    every goal the step fulfils, at most one lap; ERROR for an input ENV_TRANS forbids."""
    model = ExtensionModel(game)
    runner = InterestingRunModel(model)
    rand = GlibcRand()
    n = game.n
    init = [s for s in game.states if (model.z >> s) & 1 and game.init_ok(s, "ENV_INIT") and game.init_ok(s, "SYS_INIT")]
    s = min(init, key=lambda v: model._key(v, n))
    bits = lambda v: "".join(str((v >> k) & 1) for k in range(n))
    out = [f"> \n{bits(s)},0\n"]
    j = 0
    for x in inputs:
        if x not in model.allowed[s]:
            out.append("> \nERROR\n")
            continue
        t = runner.pick(runner.sys_successors(j, s, x), rand)
        r = j
        for _ in range(len(game.sys_goals)):
            if not game.holds(game.sys_goals[r], s, t):
                break
            r = (r + 1) % len(game.sys_goals)
        j, s = r, t
        out.append(f"> \n{bits(s)},{j}\n")
    return "".join(out) + "> "


def test_xmaketransrandom_byte_identical_to_the_model(games):
    problems, checked = [], 0
    for path, game in games:
        if not game.realizable():
            continue
        model = ExtensionModel(game)
        if not any((model.z >> s) & 1 and game.init_ok(s, "ENV_INIT") and game.init_ok(s, "SYS_INIT") for s in game.states):
            continue
        rng = random.Random(path.name)
        inputs = [rng.randrange(1 << game.n_in) for _ in range(12)]
        commands = "XGETINIT\n" + "".join(
            "XMAKETRANSRANDOM\n" + "".join(str((x >> k) & 1) for k in range(game.n_in)) + "\n" for x in inputs) + "QUIT\n"
        rc, out, err = run(["--interactiveStrategy"], path, stdin=commands)
        if rc != 0 or out != _shell_model(game, inputs):
            problems.append(f"{path.name}: rc {rc} {err.strip()[-120:]}")
        checked += 1
    assert not problems, "\n".join(problems[:10])
    assert checked >= 10
