"""Benchmark of ``gaitkeeper explain`` (synthesis/explain.py, slugs/src/core.cpp).

For every bundled spec (specs/*.ltl, tests/explain_specs/) and every corpus spec
(../shared/corpus, skipped when absent): the CPU seconds of plain realizability
(``slugs SPEC``, the baseline, measured in the same run), and of ``slugs --explain``'s phases:
the verdict, the minimal core (unrealizable specs), vacuity and well-separation (realizable
specs), with the ratios to the baseline. Then two end-to-end targets:
``gaitkeeper explain specs/pickup_nobelief.ltl`` (under 30 s) and the checks ``gaitkeeper
synth`` runs on specs/pickup.ltl (``slugs --explain --checksOnly``, under 10 s). Before them, the
specs of bench/explain_unseen (never seen by the tests) against their hand-derived cores and
flags and the explicit solver (bench/explain_unseen/README.md). Then fresh
random games the tests have not seen (seeds from 1000 on) are decided by explain and by the
explicit reference computations of tests/slugs/test_explain.py: cores (exact when the minimal
core is unique, minimal always), vacuity and well-separation must all agree. The table (whose
last rows, the paper's specs, are long) comes last.

``GK_BENCH_EXPLAIN_TIMEOUT`` (default 600 s) bounds each run (wall time);
``GK_BENCH_EXPLAIN_GAMES`` sets the number of random games; ``--quick`` skips the paper's
specs and checks 40 random games instead of 200. ``GK_BENCH_EXPLAIN_ROWS`` (comma-separated
row names, e.g. ``pickup_two_obstacles,paper/Belief_Evasion_fine_abstraction.structuredslugs``)
measures only those rows of the table and skips the other parts, to re-measure long rows one
at a time. Each row is printed as soon as it is measured.
"""

from __future__ import annotations

import itertools
import os
import random
import re
import sys
from pathlib import Path

from bench.common import format_table, load_text, ratio, run_measured, shared_dir

REPO = Path(__file__).resolve().parent.parent
OURS = REPO / "slugs" / "build" / "slugs"
BUILD = REPO / "build" / "bench_explain"
TIMEOUT = float(os.environ.get("GK_BENCH_EXPLAIN_TIMEOUT", "600"))
SLUGSIN_SUFFIXES = (".slugsin", ".txt")
# Rows whose core search starts from a guess (``slugs --explain --coreGuess``, docs/slugs.md,
# "Explain mode"): the clauses, by source file and line, of the one-obstacle core
# (specs/pickup_nobelief.ltl: the stair rule, the collision rule, GT2) and the second
# obstacle's collision rule. The result is minimal whatever the guess; the row's core_guess
# says whether the guess was the core (hit), had clauses to spare (shrunk) or missed.
CORE_GUESSES = {
    "pickup_two_obstacles": (("specs/common/navigation.ltl", 79), ("specs/common/navigation.ltl", 89),
                             ("specs/common/two_obstacles.ltl", 33), ("specs/common/navigation.ltl", 101)),
}
_GROUP_AT: dict[str, dict[tuple[str, int], int]] = {}  # row name -> (file, line) -> group id


def _prepare(path: Path, name: str) -> tuple[Path, Path]:
    """Compile ``path`` and write its slugsin and clause groups into BUILD."""
    from synthesis.explain import _compile, group_clauses

    src = path
    if path.suffix == ".txt":  # SLUGS's examples keep some slugsin as .txt
        src = BUILD / (name + ".slugsin")
        src.write_text(path.read_text(encoding="utf-8"), encoding="utf-8")
    loaded, structured, sources, _ = _compile(src)
    groups = group_clauses(str(path), loaded, structured, sources)
    _GROUP_AT[name] = {(_rel(g.file), g.line): g.gid for g in groups if g.kind == "guarantee"}
    slugsin = BUILD / (name + ".slugsin")
    slugsin.write_text(loaded.slugsin_text, encoding="utf-8")
    gpath = BUILD / (name + ".groups")
    gpath.write_text("".join(f"{sec} {idx} {g.gid}\n" for g in groups for sec, idx in g.lines), encoding="utf-8")
    return slugsin, gpath


def _timing(stdout: str) -> dict[str, float]:
    m = re.search(r"^timing: (.*)$", stdout, re.M)
    if not m:
        return {}
    words = m.group(1).split()
    return {k: float(v) for k, v in zip(words[::2], words[1::2])}


def _field(stdout: str, key: str) -> str | None:
    m = re.search(rf"^{key}: (.*)$", stdout, re.M)
    return m.group(1).strip() if m else None


def _specs(quick: bool) -> list[tuple[Path, str]]:
    jobs = [(p, p.stem) for p in sorted((REPO / "specs").glob("*.ltl"))]
    jobs += [(p, "explain_specs/" + p.stem) for p in sorted((REPO / "tests" / "explain_specs").iterdir())
             if p.suffix in (".ltl", ".structuredslugs")]
    shared = shared_dir()
    if shared is None or not (shared / "corpus").is_dir():
        print("bench_explain: ../shared/corpus is absent; the corpus specs are skipped")
        return jobs
    corpus = shared / "corpus"
    for sub in ("slugs-examples", "paper"):
        if quick and sub == "paper":
            print("bench_explain: --quick: the paper's specs are skipped")
            continue
        for p in sorted((corpus / sub).iterdir()):
            if p.suffix in SLUGSIN_SUFFIXES + (".structuredslugs", ".structureslugs"):
                jobs.append((p, f"{sub}/{p.name}"))
    return jobs


def _table(jobs) -> int:
    rows = []
    status = 0
    for path, name in jobs:
        safe = name.replace("/", "_")
        try:
            slugsin, groups = _prepare(path, safe)
        except Exception as exc:  # noqa: BLE001 - a spec our compiler rejects is reported, not fatal
            rows.append((name, "compile error: " + str(exc).splitlines()[0][:50]) + ("-",) * 11)
            continue
        base = run_measured([str(OURS), str(slugsin)], timeout=TIMEOUT)
        guess = [str(_GROUP_AT[safe][loc]) for loc in CORE_GUESSES.get(name, ()) if loc in _GROUP_AT[safe]]
        ex = run_measured([str(OURS), "--explain", "--groups", str(groups)]
                          + (["--coreGuess", ",".join(guess)] if guess else []) + [str(slugsin)], timeout=TIMEOUT)
        if guess:
            print(f"  {name}: core search from the guess {{{' '.join(guess)}}}: "
                  f"{_field(ex.stdout, 'core_guess') or '-'}", flush=True)
        t = _timing(ex.stdout)
        verdict = _field(ex.stdout, "verdict") or ("timeout" if ex.timed_out else "error")
        base_verdict = "realizable" if "is realizable" in base.stderr else \
            "unrealizable" if "is unrealizable" in base.stderr else "timeout" if base.timed_out else "error"
        if verdict in ("realizable", "unrealizable") and base_verdict in ("realizable", "unrealizable") \
                and verdict != base_verdict:
            print(f"bench_explain: {name}: explain says {verdict}, slugs says {base_verdict}")
            status = 1
        core = _field(ex.stdout, "core")
        flags = []
        if _field(ex.stdout, "vacuous") == "1":
            flags.append("VACUOUS")
        if _field(ex.stdout, "well_separated") == "0":
            flags.append("NOT-SEPARATED")
        checks = re.search(r"stats: (\d+) checks solved", ex.stdout)
        # synth's checks (slugs --explain --checksOnly) are the set-up, vacuity and separation
        synth_checks = t["setup"] + t["vacuity"] + t["separation"] if "separation" in t else None
        rows.append((name, verdict, f"{base.cpu:.2f}" + (" (timeout)" if base.timed_out else ""),
                     f"{t['verdict']:.2f}" if "verdict" in t else "-",
                     ratio(t["verdict"], base.cpu) if "verdict" in t and not base.timed_out else "-",
                     f"{t['core']:.2f}" if "core" in t else "-",
                     str(len(core.split())) if core is not None else "-",
                     checks.group(1) if checks else "-",
                     f"{t['vacuity']:.3f}" if "vacuity" in t else "-",
                     f"{t['separation']:.3f}" if "separation" in t else "-",
                     ratio(t["core"], base.cpu) if "core" in t else "-",
                     ratio(synth_checks, base.cpu) if synth_checks is not None else "-",
                     " ".join(flags) or ("-" if verdict == "unrealizable" else "ok")))
        print("  | " + " | ".join(rows[-1]) + f" |  (explain {ex.cpu:.2f} s CPU, {ex.wall:.1f} s wall)", flush=True)
    print(format_table(("spec", "verdict", "realizability s", "explain verdict s", "verdict / realizability",
                        "core s", "core size", "checks", "vacuity s", "well-separation s", "core / realizability",
                        "synth checks / realizability", "warnings"), rows, "llrrrrrrrrrrl"))
    return status


def _targets() -> int:
    status = 0
    e2e = run_measured([sys.executable, "-m", "gaitkeeper", "explain", "specs/pickup_nobelief.ltl"], cwd=REPO,
                       timeout=TIMEOUT)
    core_lines = [ln for ln in e2e.stdout.splitlines() if ": core: " in ln]
    print(f"gaitkeeper explain specs/pickup_nobelief.ltl: exit {e2e.returncode}, {e2e.wall:.1f} s wall, "
          f"{e2e.cpu:.1f} s CPU (target: under 30 s), core:")
    for ln in core_lines:
        print("    " + ln)
    if e2e.returncode != 3 or not core_lines:
        status = 1
    slugsin, groups = _prepare(REPO / "specs" / "pickup.ltl", "pickup_checks")
    chk = run_measured([str(OURS), "--explain", "--checksOnly", "--groups", str(groups), str(slugsin)],
                       timeout=TIMEOUT)
    t = _timing(chk.stdout)
    print(f"well-separation of specs/pickup.ltl (slugs --explain --checksOnly, what synth runs): "
          f"{chk.wall:.1f} s wall, {chk.cpu:.2f} s CPU in all (setup {t.get('setup', 0):.2f}, vacuity "
          f"{t.get('vacuity', 0):.2f}, well-separation {t.get('separation', 0):.2f}) (target: under 10 s); "
          f"well_separated={_field(chk.stdout, 'well_separated')}")
    return status


def _random_games(count: int) -> int:
    """Fresh random games against the explicit computations (module docstring)."""
    import tempfile

    sys.path.insert(0, str(REPO))
    from synthesis.explain import explain
    from synthesis.slugsin_reader import parse_slugsin
    from tests.slugs.games import random_game
    from tests.slugs.reference import ExplicitGame
    from tests.slugs.test_explain import (ENV_SECTIONS, GUARANTEE_SECTIONS, MAX_GUARANTEES, _core_keys,
                                          _forces_violation, _lines, _restrict, _vacuous)

    counts = {"unrealizable": 0, "unique cores exact": 0, "several minimal cores": 0, "realizable": 0,
              "vacuous": 0, "not well-separated": 0}
    bad = 0
    rng = random.Random(1000)
    with tempfile.TemporaryDirectory() as tmp:
        n = 0
        while n < count:
            text = random_game(rng)
            spec = parse_slugsin(text)
            guarantees = _lines(spec, GUARANTEE_SECTIONS)
            if len(guarantees) > MAX_GUARANTEES:
                continue
            n += 1
            path = Path(tmp) / f"g{n}.slugsin"
            path.write_text(text, encoding="utf-8")
            ex = explain(path, counterplay=False)
            truth = ExplicitGame(spec).realizable()
            if (ex.verdict == "realizable") != truth:
                bad += 1
                continue
            if not truth:
                counts["unrealizable"] += 1

                def unreal(s) -> bool:
                    return not ExplicitGame(_restrict(spec, set(s), GUARANTEE_SECTIONS)).realizable()

                minimal = [set(c) for r in range(len(guarantees) + 1) for c in itertools.combinations(guarantees, r)
                           if unreal(c) and all(not unreal(set(c) - {x}) for x in c)]
                core = _core_keys(ex)
                if core not in minimal:
                    bad += 1
                elif len(minimal) == 1:
                    counts["unique cores exact"] += 1
                else:
                    counts["several minimal cores"] += 1
            else:
                counts["realizable"] += 1
                vac, forced = _vacuous(spec), _forces_violation(spec)
                counts["vacuous"] += vac
                counts["not well-separated"] += forced
                if ex.vacuous != vac or ex.well_separated == forced:
                    bad += 1
                elif ex.vacuous:
                    vc = {(g.lines[0][0], g.lines[0][1]) for g in ex.vacuity_core}
                    if not _vacuous(_restrict(spec, vc, ENV_SECTIONS)):
                        bad += 1
    print(f"{count} fresh random games (seed 1000, unseen by the tests): "
          + ", ".join(f"{k} {v}" for k, v in counts.items()) + f"; disagreements {bad}")
    return 1 if bad else 0


UNSEEN = REPO / "bench" / "explain_unseen"


def _marked_core(path: Path, seen: set | None = None) -> set[tuple[str, int]]:
    """The (file, line) of the clauses marked ``# core`` in ``path`` and the files it imports
    (bench/explain_unseen/README.md)."""
    seen = set() if seen is None else seen
    if path in seen:
        return set()
    seen.add(path)
    out = set()
    for k, line in enumerate(path.read_text(encoding="utf-8").splitlines(), start=1):
        if re.search(r"#\s*core\s*$", line):
            out.add((_rel(str(path)), k))
        m = re.match(r'\s*import\s+"([^"]+)"', line)
        if m:
            out |= _marked_core(path.parent / m.group(1), seen)
    return out


def _rel(file: str) -> str:
    """A source file named relative to the repository (the compiler may name it absolute)."""
    p = Path(file) if Path(file).is_absolute() else REPO / file
    try:
        return str(p.resolve().relative_to(REPO))
    except ValueError:
        return file


def _unseen_specs() -> int:
    """#13's "Done when" on specs the tests have not seen (bench/explain_unseen/README.md):
    ``explain --json`` against the expectation written in each spec, and the expectation
    against the explicit computations of tests/ (shared with no code of slugs/src)."""
    import json
    import subprocess

    sys.path.insert(0, str(REPO))
    from synthesis.explain import _compile, group_clauses
    from synthesis.slugsin_reader import parse_slugsin
    from tests.slugs.reference import ExplicitGame
    from tests.slugs.test_explain import ENV_SECTIONS, GUARANTEE_SECTIONS, _forces_violation, _restrict, _vacuous

    bad = 0
    for path in sorted(UNSEEN.glob("*.ltl")):
        rel = str(path.relative_to(REPO))
        run = subprocess.run([sys.executable, "-m", "gaitkeeper", "explain", "--json", rel], cwd=REPO,
                             capture_output=True, text=True, timeout=TIMEOUT)
        got = json.loads(run.stdout)
        loaded, structured, sources, _ = _compile(path)
        groups = [g for g in group_clauses(rel, loaded, structured, sources)]
        spec = parse_slugsin(loaded.slugsin_text)
        every = {(sec, k) for sec in ENV_SECTIONS + GUARANTEE_SECTIONS for k in range(len(spec.section(sec)))}

        def realizable(drop) -> bool:
            """The spec without the lines of the groups ``drop`` (explicit-state solver)."""
            gone = {ln for g in drop for ln in g.lines}
            return ExplicitGame(_restrict(spec, every - gone, ENV_SECTIONS + GUARANTEE_SECTIONS)).realizable()

        m = re.search(r"^# expect: realizable vacuous=(\d) separated=(\d)", path.read_text(encoding="utf-8"), re.M)
        if m:
            want = (True, m.group(1) == "1", m.group(2) == "1")
            truth = (ExplicitGame(spec).realizable(), _vacuous(spec), not _forces_violation(spec))
            answer = (got["verdict"] == "realizable", got["vacuous"], got["well_separated"])
            shown = f"realizable={answer[0]} vacuous={answer[1]} well_separated={answer[2]}"
        else:
            want_core = _marked_core(path)
            core = [g for g in groups if (_rel(g.file), g.line) in want_core]
            others = [g for g in groups if g.kind == "guarantee" and not g.text.startswith("(generated)")
                      and g not in core]
            # unrealizable; the marked core alone is unrealizable and minimal; dropping any core
            # clause from the whole spec makes it realizable (so no other minimal core exists)
            truth_ok = (not realizable([]) and len(core) == len(want_core) and not realizable(others)
                        and all(realizable(others + [c]) for c in core) and all(realizable([c]) for c in core))
            names = {(_rel(c["file"]), c["line"]) for c in got["core"]}
            want, truth = (False, want_core), (False, want_core if truth_ok else "not the unique minimal core")
            answer = (got["verdict"] == "realizable", names)
            shown = "core " + " ".join(sorted(f"{f}:{ln}" for f, ln in names))
        ok = answer == want and truth == want
        bad += not ok
        print(f"  unseen {rel}: explain --json: {shown} (exit {run.returncode}); "
              f"{'as expected and as the explicit computation says' if ok else 'MISMATCH: expected %s, truth %s' % (want, truth)}")
    print(f"specs the tests have not seen (bench/explain_unseen): {bad} disagreements")
    return 1 if bad else 0


def main(args) -> int:
    if not OURS.exists():
        print("bench_explain: slugs/build/slugs is not built (make build); skipped")
        return 0
    BUILD.mkdir(parents=True, exist_ok=True)
    quick = bool(getattr(args, "quick", False))
    print(f"bench_explain ({load_text()}; CPU seconds of each slugs process; realizability is the baseline "
          "measured in the same run)")
    rows = [r for r in os.environ.get("GK_BENCH_EXPLAIN_ROWS", "").split(",") if r]
    if rows:
        jobs = [j for j in _specs(quick) if j[1] in rows]
        missing = sorted(set(rows) - {j[1] for j in jobs})
        if missing:
            print("bench_explain: GK_BENCH_EXPLAIN_ROWS names no such row: " + ", ".join(missing))
            return 1
        print("bench_explain: GK_BENCH_EXPLAIN_ROWS: only the rows " + ", ".join(rows) + "; the other parts skipped")
        return _table(jobs)
    # the short checks first, the table (whose last rows, the paper's specs, are long) after
    status = _unseen_specs()
    status |= _targets()
    status |= _random_games(int(os.environ.get("GK_BENCH_EXPLAIN_GAMES", "0")) or (40 if quick else 200))
    status |= _table(_specs(quick))
    return status
