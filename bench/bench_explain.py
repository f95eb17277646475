"""Benchmark of ``gaitkeeper explain`` (synthesis/explain.py, slugs/src/core.cpp).

For every bundled spec (specs/*.ltl, tests/explain_specs/) and every corpus spec
(../shared/corpus, skipped when absent): the CPU seconds of plain realizability
(``slugs SPEC``, the baseline, measured in the same run), and of ``slugs --explain``'s phases:
the verdict, the minimal core (unrealizable specs), vacuity and well-separation (realizable
specs), with the ratios to the baseline. Then the two targets of issue 13 end to end:
``gaitkeeper explain specs/pickup_nobelief.ltl`` (under 30 s) and the checks ``gaitkeeper
synth`` runs on specs/pickup.ltl (``slugs --explain --checksOnly``, under 10 s). Last, fresh
random games the tests have not seen (seeds from 1000 on) are decided by explain and by the
explicit reference computations of tests/slugs/test_explain.py: cores (exact when the minimal
core is unique, minimal always), vacuity and well-separation must all agree.

``GK_BENCH_EXPLAIN_TIMEOUT`` (default 600 s) bounds each run (wall time);
``GK_BENCH_EXPLAIN_GAMES`` sets the number of random games; ``--quick`` skips the paper's
specs and checks 40 random games instead of 200. Each row is printed as soon as it is measured.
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


def _prepare(path: Path, name: str) -> tuple[Path, Path]:
    """Compile ``path`` and write its slugsin and clause groups into BUILD."""
    from synthesis.explain import _compile, group_clauses

    src = path
    if path.suffix == ".txt":  # SLUGS's examples keep some slugsin as .txt
        src = BUILD / (name + ".slugsin")
        src.write_text(path.read_text(encoding="utf-8"), encoding="utf-8")
    loaded, structured, sources, _ = _compile(src)
    groups = group_clauses(str(path), loaded, structured, sources)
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
            rows.append((name, "compile error: " + str(exc).splitlines()[0][:50]) + ("-",) * 10)
            continue
        base = run_measured([str(OURS), str(slugsin)], timeout=TIMEOUT)
        ex = run_measured([str(OURS), "--explain", "--groups", str(groups), str(slugsin)], timeout=TIMEOUT)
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
        rows.append((name, verdict, f"{base.cpu:.2f}" + (" (timeout)" if base.timed_out else ""),
                     f"{t['verdict']:.2f}" if "verdict" in t else "-",
                     f"{t['core']:.2f}" if "core" in t else "-",
                     str(len(core.split())) if core is not None else "-",
                     checks.group(1) if checks else "-",
                     f"{t['separation']:.3f}" if "separation" in t else "-",
                     ratio(t["core"], base.cpu) if "core" in t else "-",
                     ratio(t["separation"], base.cpu) if "separation" in t else "-",
                     " ".join(flags) or ("-" if verdict == "unrealizable" else "ok")))
        print("  | " + " | ".join(rows[-1]) + f" |  (explain {ex.cpu:.2f} s CPU, {ex.wall:.1f} s wall)", flush=True)
    print(format_table(("spec", "verdict", "realizability s", "explain verdict s", "core s", "core size",
                        "checks", "well-separation s", "core / realizability", "separation / realizability",
                        "warnings"), rows, "llrrrrrrrrl"))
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


def main(args) -> int:
    if not OURS.exists():
        print("bench_explain: slugs/build/slugs is not built (make build); skipped")
        return 0
    BUILD.mkdir(parents=True, exist_ok=True)
    quick = bool(getattr(args, "quick", False))
    print(f"bench_explain ({load_text()}; CPU seconds of each slugs process; realizability is the baseline "
          "measured in the same run)")
    status = _table(_specs(quick))
    status |= _targets()
    status |= _random_games(int(os.environ.get("GK_BENCH_EXPLAIN_GAMES", "0")) or (40 if quick else 200))
    return status
