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

from .games import write_game_files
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


def _session(binary, spec, commands: str) -> subprocess.CompletedProcess:
    """One --interactiveStrategy session of ``binary`` on ``spec`` fed ``commands``."""
    return subprocess.run([str(binary), "--interactiveStrategy", str(spec)], input=commands, capture_output=True,
                          text=True, timeout=300)


def test_interesting_run_light_corpus(tmp_path):
    real = _real_slugs()
    files = light_corpus(tmp_path)
    assert len(files) >= 25
    assert not _differences(real, files)


def test_interesting_run_random_games(tmp_path):
    real = _real_slugs()
    assert not _differences(real, write_game_files(tmp_path, SEED, GAMES))


def test_abstract_trace_byte_identical(tmp_path):
    """--computeAbstractWinningTrace is deterministic: byte for byte, light corpus and games."""
    real = _real_slugs()
    specs = light_corpus(tmp_path)
    specs += write_game_files(tmp_path, SEED, GAMES)

    def out(binary, spec):
        return subprocess.run([str(binary), "--computeAbstractWinningTrace", str(spec)], capture_output=True,
                              text=True, timeout=300).stdout

    differ = [s.name for s in specs if out(real, s) != out(OURS, s)]
    assert not differ, differ[:10]
    assert sum("trace:" in out(OURS, s) for s in specs[:60]) >= 10  # not only empty outputs


def _unrealizable(session: subprocess.CompletedProcess) -> bool:
    return "RESULT: Specification is unrealizable." in session.stderr


def exact(real: subprocess.CompletedProcess, ours: subprocess.CompletedProcess) -> bool:
    """Byte-identical stdout."""
    return real.stdout == ours.stdout


def exact_or_prefix_on_crash(real: subprocess.CompletedProcess, ours: subprocess.CompletedProcess) -> bool:
    """Byte-identical stdout. Where the real SLUGS dies of a signal (its counterstrategy
    shell indexes the environment's strategies, one per liveness assumption, by a guarantee
    number: past their end it reads outside the vector and may crash), what it wrote before
    dying (perhaps cut short by its unflushed buffer) must begin ours."""
    if real.returncode < 0:
        return ours.stdout.startswith(real.stdout)
    return exact(real, ours)


def _compare_sessions(real, specs, probe: str, commands_for, same=exact):
    """Play one shell session per spec on both binaries and compare them with ``same``.

    ``probe`` is a first session of ours, which must succeed, whose stdout
    ``commands_for(probe_stdout, coins)`` reads to build the compared session's commands
    (``coins`` seeded by the file name). Returns the names that differ, the number compared,
    how many were unrealizable, and our compared sessions' stdouts."""
    differ, compared, unrealizable, ours_out = [], 0, 0, []
    for spec in specs:
        first = _session(OURS, spec, probe)
        assert first.returncode == 0, (spec.name, first.stderr)
        commands = commands_for(first.stdout, random.Random(spec.name))
        runs = [_session(b, spec, commands) for b in (real, OURS)]
        compared += 1
        unrealizable += _unrealizable(first)
        ours_out.append(runs[1].stdout)
        if not same(*runs):
            differ.append(spec.name)
    return differ, compared, unrealizable, ours_out


def test_xmaketransrandom_byte_identical(tmp_path):
    """XGETINIT then 30 XMAKETRANSRANDOM steps on every light corpus file and game: from a
    winning initial state (the system's, or on unrealizable ones the environment's, whose
    counterstrategy then plays), or from the empty position SLUGS prints where there is none:
    the same session bytes (the coins are glibc's unseeded rand() on both sides)."""
    real = _real_slugs()
    specs = light_corpus(tmp_path)
    specs += write_game_files(tmp_path, SEED, GAMES // 2)

    def commands_for(names: str, pick: random.Random) -> str:
        inputs = names.split("> ")[1]
        n_in = inputs.strip("\n").count("\n") + 1 if inputs.strip() else 0
        return "XGETINIT\n" + "".join(
            "XMAKETRANSRANDOM\n" + "".join(pick.choice("01") for _ in range(n_in)) + "\n" for _ in range(30)) + "QUIT\n"

    differ, compared, unrealizable, _ = _compare_sessions(real, specs, "XPRINTINPUTS\nXGETINIT\nQUIT\n", commands_for,
                                                          same=exact_or_prefix_on_crash)
    assert not differ, differ[:10]
    assert compared >= 30
    assert unrealizable >= 5, unrealizable


def test_xcompleteinit_byte_identical(tmp_path):
    """XCOMPLETEINIT with four forced strings (each bit 0, 1 or . at random, seeded by the
    file name) on every light corpus file and some random games, unrealizable ones (the
    environment's completion) included: the same
    session bytes as a real SLUGS's, all four answers (FAILASSUMPTIONS, FAILGUARANTEES,
    FORCEDNONWINNING, a completion) among them."""
    real = _real_slugs()
    specs = light_corpus(tmp_path)
    specs += write_game_files(tmp_path, SEED + 1, GAMES // 4)

    def commands_for(names: str, pick: random.Random) -> str:
        n_bits = sum(len(part.strip("\n").split("\n")) for part in names.split("> ")[1:3] if part.strip())
        forced = ["".join(pick.choice("01..") for _ in range(n_bits)) for _ in range(4)]
        return "".join(f"XCOMPLETEINIT\n{f}\n" for f in forced) + "QUIT\n"

    differ, compared, unrealizable, outs = _compare_sessions(real, specs, "XPRINTINPUTS\nXPRINTOUTPUTS\nQUIT\n",
                                                             commands_for)
    answers = set()
    for line in "\n".join(outs).split("\n"):
        if line.startswith(("FAIL", "FORCED")):
            answers.add(line)
        elif line and line != "> " and set(line) <= set("01aAgGsS."):
            answers.add("completion")
    assert not differ, differ[:10]
    assert compared >= 20
    assert unrealizable >= 5, unrealizable
    assert answers == {"FAILASSUMPTIONS", "FAILGUARANTEES", "FORCEDNONWINNING", "completion"}, answers


def test_xstrategytransition_byte_identical(tmp_path):
    """XSTRATEGYTRANSITION from XGETINIT's position and from two random states, with random
    forced next bits and goal numbers (seeded by the file name), on every light corpus file
    and some random games, unrealizable ones (the environment's counterstrategy) and ones with
    no winning initial state (XGETINIT's empty position) included: the same session bytes as a
    real SLUGS's."""
    real = _real_slugs()
    specs = light_corpus(tmp_path)
    specs += write_game_files(tmp_path, SEED + 2, GAMES // 4)

    def commands_for(info: str, pick: random.Random) -> str:
        parts = info.split("> ")
        init = parts[1].strip().split(",")[0]
        n_env, n_sys = (int(v) for v in parts[2].split())
        states = [init, init] + ["".join(pick.choice("01") for _ in init) for _ in range(2)]
        return "".join(
            f"XSTRATEGYTRANSITION\n{state}\n{''.join(pick.choice('01..') for _ in init)}\n"
            f"{pick.randrange(n_env)} {pick.randrange(n_sys)}\n" for state in states) + "QUIT\n"

    differ, compared, unrealizable, outs = _compare_sessions(real, specs, "XGETINIT\nXGETNOFLIVENESSPROPERTIES\nQUIT\n",
                                                             commands_for)
    answers = set()
    for out in outs:
        lines = out.split("\n")
        answers.update(line if line.startswith(("FAIL", "FORCED")) else "move"
                       for prompt, line in zip(lines, lines[1:]) if prompt == "> ")
    assert not differ, differ[:10]
    assert compared >= 20
    assert unrealizable >= 5, unrealizable
    assert answers == {"FAILASSUMPTIONS", "FAILGUARANTEES", "FORCEDNONWINNING", "move"}, answers
