"""``gaitkeeper diff`` as git's external diff driver, and ``gaitkeeper synth --check``, with real
git in a temporary repository: commit a spec and its automaton, move a goal, check, re-synthesize,
and read ``git diff`` and ``git log -p`` (README, "Reviewing automata")."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from review_support import CORRIDOR, GOAL_LINE, moved_goal, synth

from synthesis.gitdriver import parse_external
from synthesis.staleness import check_main

pytestmark = pytest.mark.skipif(shutil.which("git") is None, reason="git is not installed")

DRIVER = f"{sys.executable} -m gaitkeeper diff"


def git(repo: Path, *args: str, env: dict | None = None) -> str:
    proc = subprocess.run(["git", "-c", f"diff.gaitkeeper.command={DRIVER}", "-c", "user.name=t",
                           "-c", "user.email=t@example.org", "-c", "core.pager=cat", *args],
                          cwd=repo, capture_output=True, text=True, timeout=300,
                          env=None if env is None else {**os.environ, **env})
    assert proc.returncode == 0, proc.stderr
    return proc.stdout


@pytest.fixture
def repo(tmp_path, monkeypatch):
    r = tmp_path / "repo"
    (r / "specs").mkdir(parents=True)
    (r / "specs" / "corridor.ltl").write_text(CORRIDOR)
    (r / ".gitattributes").write_text("automata/*.gka diff=gaitkeeper\n")
    monkeypatch.chdir(r)
    synth(Path("specs/corridor.ltl"), Path("automata/corridor.gka"), Path("build"))
    (r / ".gitignore").write_text("build/\n")
    git(r, "init", "-q")
    git(r, "add", "-A")
    git(r, "commit", "-qm", "corridor")
    return r


def test_external_arguments_are_recognised():
    ext = parse_external(["automata/a.gka", "/tmp/x", "abc", "100644", "automata/a.gka", "def", "100644"])
    assert ext is not None and ext.path == "automata/a.gka" and not ext.added
    assert parse_external(["a.gka", "/dev/null", "0" * 40, ".", "b", "1" * 40, "100644"]).added
    renamed = parse_external(["a.gka", "/tmp/o", "1" * 40, "100644", "/tmp/n", "2" * 40, "100644", "b.gka",
                              "similarity index 90%"])
    assert renamed is not None and renamed.new_path == "b.gka"
    assert parse_external(["a.gka", "b.gka"]) is None
    assert parse_external(["p", "o", "h", "mode", "n", "h", "100644"]) is None  # not a mode


def test_check_then_synth_then_git_diff_and_log_show_the_behavioural_diff(repo, capsys):
    assert check_main([]) == 0
    assert "automata/corridor.gka: up to date with specs/corridor.ltl" in capsys.readouterr().out

    (repo / "specs" / "corridor.ltl").write_text(moved_goal())
    assert check_main([]) == 1
    err = capsys.readouterr().err
    assert "automata/corridor.gka: error: stale: made for another compilation of specs/corridor.ltl" in err
    assert "changed since the automaton was committed: specs/corridor.ltl" in err
    assert check_main(["specs/corridor.ltl"]) == 1  # the same, asked by spec
    capsys.readouterr()

    synth(Path("specs/corridor.ltl"), Path("automata/corridor.gka"), Path("build"))
    assert check_main([]) == 0

    out = git(repo, "diff")
    assert "gaitkeeper diff a/automata/corridor.gka b/automata/corridor.gka" in out
    assert "per robot cell (robot)" in out
    assert f"specs/corridor.ltl:{GOAL_LINE} [goal 1]" in out
    assert "now at r1c4; no longer at far" in out
    assert "\n+states" not in out and "-initial" not in out  # not the text diff of the .gka
    assert "-guarantee always eventually robot = far" in out  # the spec's own text diff stays

    git(repo, "commit", "-qam", "move the goal")
    log = git(repo, "log", "-p", "--ext-diff", "-1")
    # the old spec comes from the commit that introduced the old automaton
    assert f"specs/corridor.ltl:{GOAL_LINE} [goal 1]" in log and "no longer at far" in log
    assert "note:" not in log


def test_markdown_and_an_added_automaton(repo):
    (repo / "specs" / "corridor.ltl").write_text(moved_goal())
    synth(Path("specs/corridor.ltl"), Path("automata/corridor.gka"), Path("build"))
    md = git(repo, "diff", "--", "automata/", env={"GAITKEEPER_DIFF_FORMAT": "markdown"})
    assert md.startswith("### automata/corridor.gka\n")
    assert "| cell (`robot`) | decisions changed |" in md and "<details><summary>Details</summary>" in md
    assert f"`specs/corridor.ltl:{GOAL_LINE}` (goal 1)" in md
    shutil.copy(repo / "automata" / "corridor.gka", repo / "automata" / "copy.gka")
    git(repo, "add", "automata/copy.gka")
    out = git(repo, "diff", "--cached")
    assert "automata/copy.gka: automaton added: spec corridor" in out


def test_check_finds_a_hand_edited_automaton(repo, capsys):
    path = repo / "automata" / "corridor.gka"
    lines = path.read_text().splitlines(True)
    body = [i for i, x in enumerate(lines) if ": " in x and "->" in x]
    lines[body[0]], lines[body[1]] = lines[body[1]], lines[body[0]]  # two states out of order
    path.write_text("".join(lines))
    assert check_main([]) == 1
    assert "not in canonical form" in capsys.readouterr().err


def test_resynth_finds_an_automaton_the_tools_would_not_make(repo, capsys):
    import dataclasses

    from synthesis.canonical import canonicalize, read_automaton, write_text

    assert check_main(["--resynth"]) == 0
    assert "(hash, canonical form, re-synthesis)" in capsys.readouterr().out
    path = repo / "automata" / "corridor.gka"
    a = read_automaton(path)
    # same spec hash, canonical, but one state answers differently: only re-synthesis sees it
    s = next(i for i, succ in enumerate(a.successors) if len(succ) == 2)
    b = dataclasses.replace(a, successors=[t if i != s else t[:1] for i, t in enumerate(a.successors)])
    path.write_text(write_text(canonicalize(b)))
    assert check_main([]) == 0
    assert check_main(["--resynth"]) == 1
    assert "synthesizing specs/corridor.ltl now gives different bytes" in capsys.readouterr().err
