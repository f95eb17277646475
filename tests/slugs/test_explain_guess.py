"""``slugs --explain --coreGuess G,...`` (slugs/src/core.cpp, ``CoreSearch::from_guess``): the
core search that starts from a guess of the core (for example the core of a similar spec)
must give a minimal core whatever the guess, decided exactly by the explicit reference solver
(tests/slugs/reference.py) on every subset of the guarantee lines of small random games:

- the right guess (a minimal core) comes back unchanged, ``core_guess: hit``;
- every guarantee as the guess (unrealizable, usually with lines to spare) is shrunk to a
  minimal core (the unique one when there is one);
- a realizable guess (a minimal core without one line) falls back to QuickXplain.
"""

from __future__ import annotations

import itertools
import subprocess
from pathlib import Path

from synthesis.explain import OUR_SLUGS, explain, render
from synthesis.slugsin_reader import parse_slugsin

from .reference import ExplicitGame
from .test_explain import GUARANTEE_SECTIONS, _games, _lines, _restrict

# Without --groups every formula line is its own group, numbered in this section order
# (slugs/src/spec.hpp, enum Section).
SECTION_ORDER = ("ENV_INIT", "SYS_INIT", "ENV_TRANS", "SYS_TRANS", "ENV_LIVENESS", "SYS_LIVENESS")


def _group_ids(spec) -> dict[tuple[str, int], int]:
    ids, n = {}, 0
    for sec in SECTION_ORDER:
        for k in range(len(spec.section(sec))):
            ids[(sec, k)] = n
            n += 1
    return ids


def _run(path: Path, guess: list[int]) -> tuple[set[int], str]:
    proc = subprocess.run([str(OUR_SLUGS), "--explain", "--coreGuess", ",".join(map(str, guess)), str(path)],
                          capture_output=True, text=True, timeout=60, check=False)
    assert proc.returncode == 0, proc.stderr
    out = dict(line.partition(": ")[::2] for line in proc.stdout.splitlines() if ": " in line)
    assert out["verdict"] == "unrealizable"
    return {int(t) for t in out["core"].split()}, out.get("core_guess", "")


def test_a_guessed_core_gives_a_minimal_core_whatever_the_guess(tmp_path):
    outcomes = {"hit": 0, "shrunk": 0, "missed": 0}
    unique_seen = 0
    for n, (text, spec) in enumerate(_games(21, 12, want=False)):
        path = tmp_path / f"g{n}.slugsin"
        path.write_text(text, encoding="utf-8")
        ids = _group_ids(spec)
        guarantees = _lines(spec, GUARANTEE_SECTIONS)

        def unrealizable(subset) -> bool:
            return not ExplicitGame(_restrict(spec, set(subset), GUARANTEE_SECTIONS)).realizable()

        if unrealizable(()):
            continue  # the assumptions alone lose: the core is empty before any guess
        minimal = [set(s) for r in range(1, len(guarantees) + 1) for s in itertools.combinations(guarantees, r)
                   if unrealizable(s) and all(not unrealizable(set(s) - {c}) for c in s)]
        first = sorted(minimal[0], key=ids.get)
        guesses = [first, list(guarantees)]
        if len(first) > 1:
            guesses.append(first[1:])  # realizable: a minimal core without one line
        for guess in guesses:
            core_ids, outcome = _run(path, [ids[g] for g in guess])
            outcomes[outcome] += 1
            core = {g for g in guarantees if ids[g] in core_ids}
            assert core in minimal, f"guess {guess}: {core} is not a minimal core:\n{text}"
            if guess is first:
                assert outcome == "hit" and core == set(first)
            if len(minimal) == 1:
                unique_seen += 1
                assert core == minimal[0]
    # every branch of from_guess ran
    assert outcomes["hit"] > 0 and outcomes["shrunk"] > 0 and outcomes["missed"] > 0, outcomes
    assert unique_seen >= 5


def test_a_guess_that_is_not_a_guarantee_group_is_refused(tmp_path):
    path = tmp_path / "g.slugsin"
    path.write_text("[INPUT]\nx\n[OUTPUT]\ny\n[ENV_INIT]\nx\n[SYS_TRANS]\n! y'\n[SYS_LIVENESS]\ny\n",
                    encoding="utf-8")
    for bad in ("0", "7", "a", "1,,2"):
        proc = subprocess.run([str(OUR_SLUGS), "--explain", "--coreGuess", bad, str(path)],
                              capture_output=True, text=True, timeout=60, check=False)
        assert proc.returncode == 1
        assert proc.stderr.startswith("slugs: error: --coreGuess: '"), proc.stderr
        assert "is not a guarantee group of this spec" in proc.stderr


def _with_a_copy(text: str, section: str) -> tuple[str, int] | None:
    """``text`` with its first ``section`` formula line written twice (the copy right after
    it), and the index of the copy in that section; None when the section has no line."""
    lines = text.splitlines()
    try:
        start = lines.index(f"[{section}]")
    except ValueError:
        return None
    k = start + 1
    while k < len(lines) and (not lines[k].strip() or lines[k].startswith("#")):
        k += 1
    if k >= len(lines) or lines[k].startswith("["):
        return None
    return "\n".join(lines[:k + 1] + [lines[k]] + lines[k + 1:]) + "\n", 1


def test_groups_with_the_same_lines_are_one_candidate_and_the_core_stays_minimal(tmp_path):
    merged = in_core = 0
    for n, (text, _) in enumerate(_games(31, 14, want=False)):
        section = ("SYS_TRANS", "SYS_LIVENESS")[n % 2]
        copied = _with_a_copy(text, section)
        if copied is None:
            continue
        text2, _ = copied
        spec = parse_slugsin(text2)
        path = tmp_path / f"d{n}.slugsin"
        path.write_text(text2, encoding="utf-8")
        ids = _group_ids(spec)
        first, copy = ids[(section, 0)], ids[(section, 1)]
        guarantees = _lines(spec, GUARANTEE_SECTIONS)

        def unrealizable(subset) -> bool:
            return not ExplicitGame(_restrict(spec, set(subset), GUARANTEE_SECTIONS)).realizable()

        proc = subprocess.run([str(OUR_SLUGS), "--explain", str(path)], capture_output=True, text=True,
                              timeout=60, check=False)
        assert proc.returncode == 0, proc.stderr
        out = dict(line.partition(": ")[::2] for line in proc.stdout.splitlines() if ": " in line)
        assert out["verdict"] == "unrealizable"
        # the copy is merged into its first line (other lines of the game may also be equal)
        classes = [[int(t) for t in line.split()[1:]] for line in proc.stdout.splitlines()
                   if line.startswith("same_lines: ")]
        assert any(c[0] == first and copy in c[1:] for c in classes), proc.stdout
        merged += 1
        core = {g for g in guarantees if ids[g] in {int(t) for t in out["core"].split()}}
        assert (section, 1) not in core  # the copy is no candidate
        if (section, 0) in core:
            in_core += 1
            # gaitkeeper explain names the copy as the alternative of that core clause
            ex = explain(path, counterplay=False)
            alt = [(g.lines, [o.lines for o in others]) for g, others in ex.alternatives]
            assert ([(section, 0)], [[(section, 1)]]) in alt, alt
            assert ex.as_json()["core_alternatives"]
            assert "(the minimal core is not unique)" in render(path, ex)
        assert unrealizable(core), text2
        for c in core:
            assert not unrealizable(core - {c}), f"dropping {c} keeps it unrealizable:\n{text2}"
    assert merged >= 8
    assert in_core > 0  # some cores needed the merged line


def test_gaitkeeper_explain_core_guess_gives_the_same_report_and_refuses_a_wrong_location():
    from .test_explain import REPO, _run

    spec = REPO / "tests" / "explain_specs" / "conflict_import.ltl"
    expected = spec.with_suffix(".expected").read_text(encoding="utf-8").partition("\n")[2]
    core = ["tests/explain_specs/conflict_import.ltl:10", "tests/explain_specs/conflict_import.ltl:11",
            "tests/explain_specs/conflict_import_helper.inc:2"]
    # the core itself (hit), the core and a clause to spare (shrunk), two of it (missed)
    guesses = [core, core + ["tests/explain_specs/conflict_import.ltl:12"], core[1:]]
    for guess, outcome in zip(guesses, ("hit", "shrunk", "missed")):
        ex = explain(spec, counterplay=False, core_guess=guess)
        assert ex.core_guess == outcome
        assert [g.location() for g in ex.core] == [f"{REPO / c}:1" for c in core]
    for guess in map(",".join, guesses):
        proc = _run("--core-guess", guess, "tests/explain_specs/conflict_import.ltl")
        assert proc.stderr == ""
        assert proc.returncode == 3
        assert proc.stdout == expected  # the unique minimal core, whatever the guess
    proc = _run("--core-guess", "tests/explain_specs/conflict_import.ltl:2", "tests/explain_specs/conflict_import.ltl")
    assert proc.returncode == 1 and "Traceback" not in proc.stderr
    assert "--core-guess: no guarantee clause at 'tests/explain_specs/conflict_import.ltl:2'" in proc.stderr
