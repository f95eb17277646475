"""``slugs --explain`` (slugs/src/core.cpp, driven by synthesis/explain.py) against independent
truth on small random games (tests/slugs/games.py):

- unrealizable: the reported core is decided by the explicit reference solver
  (tests/slugs/reference.py) on every subset of the guarantee lines: the core is
  unrealizable, dropping any one of its lines makes it realizable, and when the spec has a
  single minimal core it is exactly that one;
- realizable: vacuity against a graph search (networkx SCCs: a reachable cycle on which every
  environment goal holds, the system unconstrained), with the reported assumption core
  checked the same way; well-separation against the reference solver on the game in which
  the system, keeping SYS_INIT and SYS_TRANS, must reach the goal FALSE (it wins only by
  making the environment break an assumption); the forcing play is replayed step by step.
"""

from __future__ import annotations

import itertools
import random
import re
from dataclasses import replace
from pathlib import Path

import networkx as nx
import pytest

from synthesis.explain import explain
from synthesis.slugsin_reader import FALSE, evaluate, parse_slugsin

from .games import random_game
from .reference import ExplicitGame

GUARANTEE_SECTIONS = ("SYS_INIT", "SYS_TRANS", "SYS_LIVENESS")
ENV_SECTIONS = ("ENV_INIT", "ENV_TRANS", "ENV_LIVENESS")
MAX_GUARANTEES = 8  # 256 subsets for the brute force


def _restrict(spec, keep: set[tuple[str, int]], sections) -> object:
    """``spec`` with only the lines ``keep`` of ``sections`` (the other sections whole)."""
    changes = {}
    for sec in sections:
        lines = spec.section(sec)
        changes[sec.lower()] = tuple(f for k, f in enumerate(lines) if (sec, k) in keep)
    return replace(spec, **changes)


def _lines(spec, sections) -> list[tuple[str, int]]:
    return [(sec, k) for sec in sections for k in range(len(spec.section(sec)))]


def _core_keys(ex) -> set[tuple[str, int]]:
    """The (section, index) of each core line: the text is ``[SECTION] formula`` and the
    location is the slugsin line; map back through the file."""
    return {(g.lines[0][0], g.lines[0][1]) for g in ex.core}


def _games(seed: int, count: int, want):
    rng = random.Random(seed)
    found = 0
    while found < count:
        text = random_game(rng)
        spec = parse_slugsin(text)
        if len(_lines(spec, GUARANTEE_SECTIONS)) > MAX_GUARANTEES:
            continue
        realizable = ExplicitGame(spec).realizable()
        if realizable == want:
            found += 1
            yield text, spec


def _explain(tmp_path: Path, text: str, name: str):
    path = tmp_path / f"{name}.slugsin"
    path.write_text(text, encoding="utf-8")
    return explain(path, counterplay=False)


@pytest.mark.parametrize("seed", [11, 12])
def test_core_is_minimal_and_unique_when_the_minimal_core_is(tmp_path, seed):
    unique_seen = bounded = floored = 0
    for n, (text, spec) in enumerate(_games(seed, 25, want=False)):
        ex = _explain(tmp_path, text, f"u{seed}_{n}")
        assert ex.verdict == "unrealizable", text
        core = _core_keys(ex)
        assert all(g.kind == "guarantee" for g in ex.core)
        guarantees = _lines(spec, GUARANTEE_SECTIONS)

        def unrealizable(subset) -> bool:
            return not ExplicitGame(_restrict(spec, set(subset), GUARANTEE_SECTIONS)).realizable()

        assert unrealizable(core), text
        for c in core:
            assert not unrealizable(core - {c}), f"dropping {c} keeps it unrealizable:\n{text}"
        minimal = []
        for r in range(len(guarantees) + 1):
            for subset in itertools.combinations(guarantees, r):
                s = set(subset)
                if unrealizable(s) and all(not unrealizable(s - {c}) for c in s):
                    minimal.append(s)
        assert core in minimal
        if len(minimal) == 1:
            unique_seen += 1
            assert core == minimal[0]
        m = re.match(r"(\d+) checks solved \((\d+) from known bounds\), (\d+) by contained sets, "
                     r"(\d+) completed for floors \((\d+) solved from a floor\)", ex.stats)
        assert m, ex.stats
        bounded += int(m.group(2))
        floored += int(m.group(5))
    assert unique_seen >= 5  # the uniqueness check did run
    # the fixpoint reuse of core.cpp (checks started from the Z / Y bounds of earlier checks)
    # took part in the cores checked above
    assert bounded > 0
    # and so did the Y floors: checks whose mu Y started from the winning region of an
    # unrealizable superset run on to its fixpoint (a floor above W would drop core lines)
    assert floored > 0


def _vacuous(spec) -> bool:
    """No play from an ENV_INIT state keeps ENV_TRANS forever and meets every environment
    goal infinitely often, whatever the outputs (graph search, no fixpoint)."""
    game = ExplicitGame(spec)
    graph = nx.DiGraph()
    # rho_e reads no primed outputs: (s, t) is an environment move iff rho_e holds on it.
    for s in game.states:
        for t in game.states:
            if game.holds(game.rho_e, s, t):
                graph.add_edge(s, t)
    starts = [s for s in game.states if game.init_ok(s, "ENV_INIT")]
    reach = set()
    for s in starts:
        if s in graph:
            reach |= nx.descendants(graph, s) | {s}
    goals = game.env_goals
    for comp in nx.strongly_connected_components(graph.subgraph(reach)):
        edges = [(s, t) for s in comp for t in graph.successors(s) if t in comp]
        if edges and all(any(game.holds(g, s, t) for s, t in edges) for g in goals):
            return False
    return True


def _forces_violation(spec) -> bool:
    """The system, keeping SYS_INIT and SYS_TRANS, can force a violation of the assumptions
    from some initial state: it wins the game with the single goal FALSE from a state of
    ENV_INIT & SYS_INIT (the reference solver's winning region)."""
    game = ExplicitGame(replace(spec, sys_liveness=(FALSE,)))
    win = game.winning
    return any(game.init_ok(s, "ENV_INIT") and game.init_ok(s, "SYS_INIT") for s in win)


def _replay(spec, ex) -> None:
    """The forcing play obeys the spec and shows a violation of an assumption."""
    play = ex.play
    names = spec.inputs + spec.outputs
    steps = [dict(zip(names, (c == "1" for c in b))) for b in play["bits"]]
    assert steps
    assert all(evaluate(f, steps[0]) for f in spec.env_init + spec.sys_init)

    def step(a, b):
        d = dict(a)
        d.update({k + "'": v for k, v in b.items()})
        return d

    pairs = [step(a, b) for a, b in zip(steps, steps[1:])]
    end = play["end"]
    m = re.match(r"cycle (\d+) goal (\d+)", end)
    if m:
        start, goal = int(m.group(1)), int(m.group(2))
        pairs.append(step(steps[-1], steps[start]))
        loop = pairs[start:]
        goals = spec.env_liveness or ()
        assert goals, "a cycle without environment goals cannot violate one"
        assert not any(evaluate(goals[goal], p) for p in loop)
    else:
        assert end == "deadlock"
        game = ExplicitGame(spec)
        last = game.state_number([steps[-1][n] for n in names])
        assert not game.moves[last]  # no legal next input
    for p in pairs:
        assert all(evaluate(f, p) for f in spec.env_trans + spec.sys_trans)


@pytest.mark.parametrize("seed", [21, 22])
def test_vacuity_and_well_separation_against_explicit_computations(tmp_path, seed):
    seen = {"vacuous": 0, "not_separated": 0, "clean": 0}
    for n, (text, spec) in enumerate(_games(seed, 40, want=True)):
        ex = _explain(tmp_path, text, f"r{seed}_{n}")
        assert ex.verdict == "realizable"
        assert ex.vacuous == _vacuous(spec), text
        assert ex.well_separated == (not _forces_violation(spec)), text
        if ex.vacuous:
            seen["vacuous"] += 1
            core = {(g.lines[0][0], g.lines[0][1]) for g in ex.vacuity_core}
            assert all(g.kind == "assume" for g in ex.vacuity_core)
            assert _vacuous(_restrict(spec, core, ENV_SECTIONS))
            for c in core:
                assert not _vacuous(_restrict(spec, core - {c}, ENV_SECTIONS))
        if not ex.well_separated:
            seen["not_separated"] += 1
            _replay(spec, ex)
        if not ex.vacuous and ex.well_separated:
            seen["clean"] += 1
    assert min(seen.values()) >= 1, seen  # every outcome occurred


# ---- specs with a known flaw: exact reports (tests/explain_specs/README.md) ------------------

REPO = Path(__file__).resolve().parents[2]
EXPLAIN_SPECS = sorted(p for p in (REPO / "tests" / "explain_specs").iterdir()
                       if p.suffix in (".ltl", ".structuredslugs"))


def _run(*args: str):
    import subprocess
    import sys

    return subprocess.run([sys.executable, "-m", "gaitkeeper", "explain", *args], cwd=REPO,
                          capture_output=True, text=True)


@pytest.mark.parametrize("spec", EXPLAIN_SPECS, ids=lambda p: p.name)
def test_explain_specs_print_exactly_the_expected_report(spec):
    expected = spec.with_suffix(".expected").read_text(encoding="utf-8")
    status, _, text = expected.partition("\n")
    proc = _run(str(spec.relative_to(REPO)))
    assert proc.stderr == ""
    assert f"exit {proc.returncode}" == status
    assert proc.stdout == text


def test_json_names_the_core_and_strict_turns_warnings_into_exit_4():
    import json

    proc = _run("--json", "tests/explain_specs/conflict_import.ltl")
    assert proc.returncode == 3
    out = json.loads(proc.stdout)
    assert out["verdict"] == "unrealizable"
    assert [(c["file"], c["line"], c["kind"]) for c in out["core"]] == [
        ("tests/explain_specs/conflict_import.ltl", 10, "guarantee"),
        ("tests/explain_specs/conflict_import.ltl", 11, "guarantee"),
        ("tests/explain_specs/conflict_import_helper.inc", 2, "guarantee")]
    proc = _run("--json", "--strict", "tests/explain_specs/vacuous.ltl")
    out = json.loads(proc.stdout)
    assert proc.returncode == 4
    assert (out["verdict"], out["vacuous"], out["well_separated"]) == ("realizable", True, False)
    assert [c["line"] for c in out["vacuity_core"]] == [6, 7, 8]
    assert out["play"]["kind"] == "forcing"
    assert _run("--strict", "tests/explain_specs/separated.ltl").returncode == 0
    assert _run("--strict", "tests/explain_specs/not_separated.ltl").returncode == 4
    assert _run("tests/explain_specs/not_separated.ltl").returncode == 0


def test_bad_input_is_a_located_error_not_a_traceback(tmp_path):
    bad = tmp_path / "bad.ltl"
    bad.write_text("spec bad\nsys x : bool\nguarantee always x' = y\n", encoding="utf-8")
    proc = _run(str(bad))
    assert proc.returncode == 1
    assert f"{bad}:3:" in proc.stderr and "Traceback" not in proc.stderr
    proc = _run(str(tmp_path / "missing.ltl"))
    assert proc.returncode == 2 and "no such spec file" in proc.stderr


def test_an_untracked_belief_among_the_assumptions_gets_the_papers_note():
    from synthesis.explain import Group, untracked_belief_notes

    untracked = Group(0, "assume", "a.ltl", 3, 8, "belief obstacle { robot: robot partition: hall track: false }")
    tracked = Group(1, "assume", "a.ltl", 4, 8, "belief other { robot: robot partition: hall track: true }")
    plain = Group(2, "assume", "a.ltl", 5, 1, "assume always track = false")
    notes = untracked_belief_notes([untracked, tracked, plain])
    assert len(notes) == 1 and notes[0].startswith("a.ltl:3:8: note: this belief is not tracked (track: false)")
