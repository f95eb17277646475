"""``gaitkeeper explore``: the strategy shell in source terms, driven through a pseudo-terminal
so that readline's tab completion is what a user gets (issue 19). The expected answers are
read off the automaton file itself (its states in source terms), not from the shell's code."""

from __future__ import annotations

import os
import pty
import select
import subprocess
import sys
import time
from pathlib import Path

import pytest

from synthesis import read_automaton

SPEC = Path(__file__).resolve().parents[1] / "sim_executor" / "specs" / "tiny_nav.ltl"


@pytest.fixture(scope="module")
def automaton(synthesize):
    return synthesize(SPEC) / "tiny_nav.gka"


class Terminal:
    """A child process on a pseudo-terminal: ``send`` keystrokes, ``expect`` output."""

    def __init__(self, argv: list[str], cwd):
        self.master, slave = pty.openpty()
        env = dict(os.environ, TERM="dumb", COLUMNS="200", LINES="50")
        self.proc = subprocess.Popen(argv, stdin=slave, stdout=slave, stderr=slave, cwd=cwd, env=env,
                                     close_fds=True, start_new_session=True)
        os.close(slave)
        self.seen = ""

    def send(self, keys: str) -> None:
        os.write(self.master, keys.encode())

    def expect(self, text: str, timeout: float = 60.0) -> str:
        end = time.monotonic() + timeout
        while text not in self.seen:
            left = end - time.monotonic()
            if left <= 0:
                raise AssertionError(f"{text!r} not seen; the terminal shows:\n{self.seen[-2000:]}")
            ready, _, _ = select.select([self.master], [], [], left)
            if ready:
                try:
                    chunk = os.read(self.master, 4096).decode(errors="replace")
                except OSError:
                    chunk = ""
                if not chunk and self.proc.poll() is not None:
                    raise AssertionError(f"{text!r} not seen before the shell ended:\n{self.seen[-2000:]}")
                self.seen += chunk
        at = self.seen.index(text) + len(text)
        before, self.seen = self.seen[:at], self.seen[at:]
        return before

    def close(self) -> int:
        try:
            return self.proc.wait(timeout=30)
        finally:
            os.close(self.master)


def test_explore_completes_and_answers_in_source_terms(automaton, repo):
    a = read_automaton(automaton)
    start = a.initial[0]
    succ = a.successors[start]
    names = [v.name for v in a.variables]
    show = lambda s, n: a.variables[names.index(n)].show(a.values[s][names.index(n)])  # noqa: E731
    # a move whose obstacle value is unique among the allowed moves: its answer is fixed
    target = next(t for t in succ if sum(show(u, "obstacle") == show(t, "obstacle") for u in succ) == 1)
    obstacle = show(target, "obstacle")

    term = Terminal([sys.executable, "-m", "gaitkeeper", "explore", str(SPEC), "--automaton", str(automaton)], repo)
    try:
        term.expect(f"start: robot={show(start, 'robot')} obstacle={show(start, 'obstacle')}")
        term.expect("explore> ")
        term.send("sta\t\t")  # two commands start with "sta": readline lists both
        shown = term.expect("explore> sta")
        assert "start" in shown and "state" in shown
        term.send("te\t\n")  # completes to "state"
        term.expect(f"{len(succ)} allowed next inputs")
        term.expect("explore> ")
        term.send("mo\tob\t")  # "move obstacle="
        term.expect("move obstacle=")
        term.send(obstacle[:-1] + "\t\n")  # the value completes from the allowed moves
        term.expect(f"answer: nav={show(target, 'nav')} heading={show(target, 'heading')}")
        term.expect("explore> ")
        term.send("move obstacle=nowhere\n")
        term.expect("error: the environment's assumptions allow no such move here")
        term.send("back\n")
        term.expect(f"now: robot={show(start, 'robot')}")
        term.send("quit\n")
        assert term.close() == 0
    finally:
        if term.proc.poll() is None:
            term.proc.kill()


UNREALIZABLE = """# The environment keeps the door busy forever: the system can never open it.
spec busy_door

env busy : bool
sys door_open : bool
guarantee always busy' -> !door_open'
guarantee always eventually door_open
"""


def test_explore_on_an_unrealizable_spec_points_at_the_counterstrategy(tmp_path):
    """No system strategy exists: explore says so (exit 1) after synth's counterstrategy
    report, names the counterstrategy file, and the slugs command line it gives opens
    SLUGS's counterstrategy shell on the spec (whose XGETINIT answers a position)."""
    spec = tmp_path / "busy_door.ltl"
    spec.write_text(UNREALIZABLE)
    proc = subprocess.run([sys.executable, "-m", "gaitkeeper", "explore", spec.name], input="quit\n", cwd=tmp_path,
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 1
    err = proc.stderr + proc.stdout
    assert "busy_door.ltl: unrealizable: there is no strategy of the system to explore" in err
    assert (tmp_path / "build" / "busy_door.counterstrategy.txt").is_file()
    command = err.split("(in bits): ")[1].split("\n")[0].split()
    assert command[1:] == ["--interactiveStrategy", "build/busy_door.slugsin"]
    slugs = Path(__file__).resolve().parents[2] / command[0]
    shell = subprocess.run([str(slugs), *command[1:]], input="XGETINIT\nQUIT\n", cwd=tmp_path, capture_output=True,
                           text=True, timeout=60)
    assert shell.returncode == 0 and "unrealizable" in shell.stderr
    assert shell.stdout == "> \n00,0\n> "  # E & theta_e & theta_s is everything: the smallest state
