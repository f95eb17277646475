"""The assumption analyses of slugs/build/slugs against our own default synthesis, timed
interleaved per file, and against a real SLUGS (issue 19: "each option within 2x of our
default synthesis on the corpus, and faster than SLUGS with the same option").

Run by ``make bench`` (``python -m bench --only analyses``). For every light corpus file
(``../shared/corpus``, expected.tsv time under 5 s; .structuredslugs lowered by our compiler),
k rounds (``GK_BENCH_ANALYSES_REPEAT``, default 5; 1 with ``--quick``), each round running,
back to back on the same file: our default synthesis, then for each option
(``--analyzeSafetyLivenessInteraction``, ``--computeWeakenedSafetyAssumptions``,
``--analyzeAssumptions``; ``GK_BENCH_ANALYSES_FLAGS=weak,...`` keeps the options whose name
contains one of the words, ``GK_BENCH_ANALYSES_FILES=exampleB,...`` the files whose name does)
our run and, with ``GK_BENCH_ANALYSES_BASELINE=/path/to/slugs`` (an earlier build of ours),
the baseline's run, the two in alternating order from round to round.
So the default, the option and the baseline are measured A B C A B C ... on the same file
within seconds of each other, and a change of the machine's load reaches all of them alike.

Every time is the CPU time (user + system, ``os.wait4``) of the child alone, never wall time.
A file's time for a binary is its best (minimum) over the k rounds: on a loaded machine noise
only ever adds time. The ratio of a file is best(option) / best(default); the table also gives
the median over the rounds of the paired ratio option_r / default_r (the same round), as a
check on the minimum. "Within 2x on the corpus" (docs/slugs.md) is read two ways, and both are
printed: the geometric mean of the per-file ratios (every file counts alike, whatever its size)
and per file (how many files are within 2x, and the worst); the ratio of the summed times is
printed too (it follows the few files that take the longest, listed as "dominating").

A real SLUGS (``--slugs``/``SLUGS=``) runs once per file and option, after the rounds (it is
10-100 times slower), for the ratio ours/SLUGS and the byte identity of the reports. Our k
outputs of one file and option must be the same bytes (determinism; a difference is counted
and printed). A run over ``GK_BENCH_ANALYSES_TIMEOUT`` seconds of wall time (default 60) is
stopped, counts as that many seconds and is flagged. Prints the load average before and after.
Writes ``build/bench/analyses.json`` (every round's CPU seconds). ``GK_SLUGS=/path/to/slugs``
times another build of ours in place of slugs/build/slugs.
"""

from __future__ import annotations

import json
import math
import os
import statistics
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

from bench.common import format_table, light_corpus, load_text, run_measured
from gaitkeeper.fileio import write_text

REPO = Path(__file__).resolve().parent.parent
OURS = Path(os.environ.get("GK_SLUGS") or REPO / "slugs" / "build" / "slugs")
"""Our binary: slugs/build/slugs, or another build of ours named by ``GK_SLUGS`` (as in tests/slugs)."""
FLAGS = ["--analyzeSafetyLivenessInteraction", "--computeWeakenedSafetyAssumptions", "--analyzeAssumptions"]
FLOOR = 1e-3
"""CPU seconds below which a time counts as this much in a ratio (a run is never 0 s)."""


@dataclass
class Run:
    """One child's CPU seconds, its standard output, and whether the timeout stopped it."""

    cpu: float
    stdout: bytes
    timed_out: bool


def cpu_run(argv: list[str], timeout: float) -> Run:
    """Run argv through :func:`bench.common.run_measured` (its own process group, so that a
    timeout kills it and what it started) and return its CPU seconds from ``os.wait4`` (the
    child and its waited-for descendants), its stdout as bytes, and whether it ran over
    ``timeout`` seconds of wall time (it then counts as ``timeout`` seconds)."""
    run = run_measured(argv, timeout)
    return Run(timeout if run.timed_out else run.cpu, run.out, run.timed_out)


@dataclass
class Cell:
    """Every round of one binary on one file (and option): CPU seconds, the distinct outputs
    (more than one: not deterministic), and whether any round timed out."""

    cpu: list[float] = field(default_factory=list)
    outputs: set = field(default_factory=set)
    timed_out: bool = False

    def add(self, run: Run) -> None:
        self.cpu.append(run.cpu)
        self.outputs.add(run.stdout)
        self.timed_out |= run.timed_out

    @property
    def best(self) -> float:
        return max(min(self.cpu), FLOOR)

    @property
    def output(self) -> bytes | None:
        """The output, when every round wrote the same bytes and none timed out."""
        return next(iter(self.outputs)) if len(self.outputs) == 1 and not self.timed_out else None


def measure_file(run: Callable[[list[str]], Run], spec: str, flags: list[str], ours: str,
                 baseline: str | None, rounds: int) -> tuple[Cell, dict[str, Cell], dict[str, Cell]]:
    """Time one file interleaved: ``rounds`` rounds of [default, then per option ours and the
    baseline, their order swapped every other round]. Returns the default's cell and, per
    option, ours' and the baseline's (empty without a baseline)."""
    default, mine, before = Cell(), {f: Cell() for f in flags}, {f: Cell() for f in flags}
    for r in range(rounds):
        default.add(run([ours, spec]))
        for flag in flags:
            order = [(mine, ours), (before, baseline)] if r % 2 == 0 else [(before, baseline), (mine, ours)]
            for cells, binary in order:
                if binary:
                    cells[flag].add(run([binary, flag, spec]))
    return default, mine, {f: c for f, c in before.items() if c.cpu}


def gmean(values: list[float]) -> float:
    """The geometric mean of positive values (nan for none)."""
    return math.exp(sum(math.log(v) for v in values) / len(values)) if values else float("nan")


def paired_ratio(cell: Cell, base: Cell) -> float:
    """The median over the rounds of cell_r / base_r (the same round's runs)."""
    return statistics.median(max(a, FLOOR) / max(b, FLOOR) for a, b in zip(cell.cpu, base.cpu))


def summarize(rows: list[dict]) -> dict:
    """One option's rows (one per file, with ``ours``, ``default``, ``paired``, ``ours_timeout``)
    reduced to: files, summed CPU of ours and of the default and their ratio, the gmean of the
    per-file ratios best/best and of the paired medians, the worst file and its ratio, and how
    many files are within 2x."""
    ratios = [r["ours"] / r["default"] for r in rows]
    worst = max(range(len(rows)), key=lambda i: ratios[i]) if rows else None
    ours, default = sum(r["ours"] for r in rows), sum(r["default"] for r in rows)
    return {"files": len(rows), "ours": ours, "default": default, "sum_ratio": ours / default if default else float("nan"),
            "gmean": gmean(ratios), "gmean_paired": gmean([r["paired"] for r in rows]),
            "worst_file": rows[worst]["file"] if rows else "-", "worst": ratios[worst] if rows else float("nan"),
            "within_2x": sum(1 for x in ratios if x <= 2.0), "timeouts": sum(r["ours_timeout"] for r in rows)}


def _flags() -> list[str]:
    words = [w.strip().lower() for w in os.environ.get("GK_BENCH_ANALYSES_FLAGS", "").split(",") if w.strip()]
    return [f for f in FLAGS if not words or any(w in f.lower() for w in words)]


def main(args) -> int:
    if not OURS.exists():
        print(f"bench_analyses: {OURS} is missing (run `make build`)")
        return 1
    real = getattr(args, "slugs", None) or os.environ.get("SLUGS")
    if real and not Path(real).exists():
        print(f"bench_analyses: the real SLUGS {real} does not exist; running without it")
        real = None
    timeout = float(os.environ.get("GK_BENCH_ANALYSES_TIMEOUT", "60"))
    rounds = 1 if getattr(args, "quick", False) else int(os.environ.get("GK_BENCH_ANALYSES_REPEAT", "5"))
    baseline = os.environ.get("GK_BENCH_ANALYSES_BASELINE")
    if baseline and not Path(baseline).exists():
        print(f"bench_analyses: the baseline binary {baseline} does not exist; running without it")
        baseline = None
    flags = _flags()
    run = lambda argv: cpu_run(argv, timeout)  # noqa: E731
    load_before = load_text()
    rows: list[dict] = []
    with tempfile.TemporaryDirectory() as tmp:
        files = light_corpus(Path(tmp))
        only = [w for w in os.environ.get("GK_BENCH_ANALYSES_FILES", "").split(",") if w]
        files = [f for f in files if not only or any(w in f.name for w in only)]
        if not files:
            print("bench_analyses: ../shared/corpus is not present: skipped")
            return 0
        for f in files:
            default, mine, before = measure_file(run, str(f), flags, str(OURS), baseline, rounds)
            for flag in flags:
                cell = mine[flag]
                row = {"flag": flag, "file": f.name, "ours": cell.best, "default": default.best,
                       "paired": paired_ratio(cell, default), "ours_timeout": cell.timed_out,
                       "ours_rounds": cell.cpu, "default_rounds": default.cpu,
                       "deterministic": len(cell.outputs) == 1}
                if flag in before:
                    b = before[flag]
                    row.update(before=b.best, before_rounds=b.cpu, before_timeout=b.timed_out,
                               before_paired=paired_ratio(cell, b),
                               same_as_before=None if b.output is None or cell.output is None else b.output == cell.output)
                if real:
                    theirs = run([real, flag, str(f)])
                    row.update(slugs=max(theirs.cpu, FLOOR), slugs_timeout=theirs.timed_out,
                               same_bytes=None if theirs.timed_out or cell.output is None else theirs.stdout == cell.output)
                rows.append(row)
    print(f"bench_analyses: {len(files)} light corpus files, {rounds} interleaved rounds, CPU seconds of the child "
          f"(best of the rounds), timeout {timeout:.0f} s per run; {load_before} before, {load_text()} after")
    _report(rows, flags, real is not None, baseline)
    out = REPO / "build" / "bench" / "analyses.json"
    out.parent.mkdir(parents=True, exist_ok=True)
    write_text(out, json.dumps({"timeout_s": timeout, "rounds": rounds, "load_before": load_before,
                                "load_after": load_text(), "rows": rows}, indent=1) + "\n")
    return 0


def _report(rows: list[dict], flags: list[str], real: bool, baseline: str | None) -> None:
    """Prints the tables: per option against the default (and SLUGS), the files that dominate
    each option's time, every file's ratio, and the baseline's comparison."""
    table = []
    for flag in flags:
        mine = [r for r in rows if r["flag"] == flag]
        s = summarize(mine)
        compared = [r for r in mine if r.get("same_bytes") is not None]
        slugs_cpu = sum(r.get("slugs", 0) for r in mine)
        table.append((flag, str(s["files"]), f"{s['ours']:.2f}", f"{s['default']:.2f}", f"{s['sum_ratio']:.2f}",
                      f"{s['gmean']:.2f}", f"{s['gmean_paired']:.2f}", f"{s['within_2x']}/{s['files']}",
                      f"{s['worst']:.1f} {s['worst_file'][:28]}",
                      f"{s['ours'] / slugs_cpu:.2f}" if real and slugs_cpu else "-",
                      f"{sum(1 for r in compared if r['same_bytes'])}/{len(compared)}" if real else "-",
                      str(sum(1 for r in mine if not r["deterministic"]))))
    print(format_table(("option", "files", "ours", "default", "sum ratio", "GMEAN", "gmean paired", "within 2x",
                        "worst", "ours/slugs", "same bytes", "nondet"), table))
    for flag in flags:
        mine = sorted((r for r in rows if r["flag"] == flag), key=lambda r: -r["ours"])
        total = sum(r["ours"] for r in mine) or 1.0
        print(f"\n{flag}, per file (most CPU first; share of the option's total):")
        has_before = baseline is not None and all("before" in r for r in mine)
        print(format_table(("file", "ours", "default", "ratio", "paired", "share")
                           + (("before", "after/before", "paired") if has_before else ()) + (("slugs",) if real else ()),
                           [(r["file"][:60], f"{r['ours']:.3f}", f"{r['default']:.3f}", f"{r['ours'] / r['default']:.2f}",
                             f"{r['paired']:.2f}", f"{100 * r['ours'] / total:.0f}%")
                            + ((f"{r['before']:.3f}", f"{r['ours'] / r['before']:.3f}", f"{r['before_paired']:.3f}")
                               if has_before else ())
                            + ((f"{r['slugs']:.2f}{'+' if r['slugs_timeout'] else ''}",) if real else ())
                            for r in mine]))
    if baseline:
        print(f"\nagainst the baseline {baseline} (interleaved in the same rounds):")
        table = []
        for flag in flags:
            mine = [r for r in rows if r["flag"] == flag and "before" in r]
            b = summarize([dict(r, ours=r["before"]) for r in mine])
            a = summarize(mine)
            same = [r for r in mine if r.get("same_as_before") is not None]
            table.append((flag, f"{b['ours']:.2f}", f"{a['ours']:.2f}", f"{a['ours'] / b['ours']:.3f}",
                          f"{gmean([r['ours'] / r['before'] for r in mine]):.3f}",
                          f"{gmean([r['before_paired'] for r in mine]):.3f}",
                          f"{b['gmean']:.2f}", f"{a['gmean']:.2f}",
                          f"{sum(1 for r in same if r['same_as_before'])}/{len(same)}"))
        print(format_table(("option", "before", "after", "after/before sum", "gmean", "gmean paired",
                            "before/default gmean", "after/default gmean", "same bytes"), table))
