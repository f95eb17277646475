"""The whole light-corpus identity comparison with a real SLUGS, with no time cap (issue 19).

``python -m tests.slugs.identity_sweep --slugs /path/to/slugs [--jobs 2] [--flags K ...]``
``python -m tests.slugs.identity_sweep --report TABLE ...`` (the tables as one Markdown table)

For every light corpus file (bench.common.light_corpus) and every flag set of
tests/slugs/test_slugs_identity.py (or the ones whose indices ``--flags`` names), runs our
``slugs/build/slugs`` (``GK_SLUGS`` names another build) and the real SLUGS on the same
``.slugsin``, each as long as it needs, and compares their verdicts and their standard output
byte for byte (by SHA-256; both outputs are kept in build/slugs-identity/sweep/ when they
differ). Each pair runs the real SLUGS, then ours, ``--jobs`` pairs at a time: first the flag
sets of issue 19's "Done when", then the others; within each, the files where SLUGS is slowest
(SLOW) first, so that the long runs do not end up alone at the end.

Writes build/slugs-identity/sweep.tsv, one row per pair: file, flags, both verdicts, whether
the outputs are identical, output bytes, and the CPU seconds (user+sys, from ``wait4``) and
wall seconds of each tool. The table is rewritten after every pair, and a rerun keeps the
rows it already has (delete the file to start again), so an interrupted sweep resumes.
Prints the summary (pairs, identical, different) and exits 1 when any pair differs.
"""

from __future__ import annotations

import argparse
import contextlib
import hashlib
import os
import subprocess
import sys
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from bench.common import light_corpus
from gaitkeeper import fileio
from gaitkeeper.interrupt import child_preexec

from .test_slugs_identity import FLAG_SETS, OURS, REPO, verdict_of

WORK = REPO / "build" / "slugs-identity" / "sweep"
TABLE = REPO / "build" / "slugs-identity" / "sweep.tsv"
#: The runs under way (run_timed), so that an interrupt can stop them: they have no time cap.
LIVE: set[subprocess.Popen] = set()
_LIVE_LOCK = threading.Lock()
#: Set on an interrupt: the runs it killed are not recorded (the sweep resumes them).
STOPPING = threading.Event()

COLUMNS = ["file", "flags", "slugs_verdict", "ours_verdict", "identical", "bytes",
           "slugs_cpu", "ours_cpu", "slugs_wall", "ours_wall"]


def run_timed(binary: Path, flags: list[str], spec: Path, out: Path) -> dict:
    """Run ``binary flags spec`` with standard output to ``out`` (written atomically) and no
    time limit. Returns its verdict (test_slugs_identity.verdict_of), the SHA-256 and size of
    its output, and its CPU (user+sys of the child, from ``os.wait4``) and wall seconds."""
    start = time.perf_counter()
    with fileio.replacing(out) as tmp, open(tmp, "wb") as fh:
        proc = subprocess.Popen([str(binary), *flags, str(spec)], stdout=fh, stderr=subprocess.PIPE,
                                preexec_fn=child_preexec())
        with _LIVE_LOCK:
            LIVE.add(proc)
        try:
            # stderr is small (the verdict and diagnostics), so it is read to the end before the wait
            err = proc.stderr.read().decode(errors="replace")
            proc.stderr.close()
            _, status, usage = os.wait4(proc.pid, 0)
            proc.returncode = os.waitstatus_to_exitcode(status)
        finally:
            with _LIVE_LOCK:
                LIVE.discard(proc)
    wall = time.perf_counter() - start
    digest = hashlib.sha256()
    with open(out, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            digest.update(block)
    return {"verdict": verdict_of(proc.returncode, err), "sha": digest.hexdigest(), "bytes": out.stat().st_size,
            "cpu": usage.ru_utime + usage.ru_stime, "wall": wall}


# The files on which the real SLUGS ran over 60 s in session 4 (docs/slugs.md), slowest first
# by the number of flag sets that went over: they start first, so that two long runs overlap.
SLOW = ["two_customer_waiter", "fastslow_fastslow_ICRA", "error_resilience_exampleB",
        "error_resilience_exampleA", "fastslow_fastslow_orig", "networks"]
# The three flag sets of issue 19's "Done when" come first.
DONE_WHEN = [["--explicitStrategy", "--simpleRecovery"], ["--biasForAction", "--explicitStrategy"],
             ["--extractExplicitPermissiveStrategy"]]


def _priority(spec: Path, flags: list[str]) -> tuple[int, int]:
    """Sort key of a pair: the Done-when flag sets first, and within each half the slow files
    first (SLOW order), then the others in corpus order."""
    slow = next((k for k, name in enumerate(SLOW) if name in spec.name), len(SLOW))
    return 0 if flags in DONE_WHEN else 1, slow


def _key(spec: Path, flags: list[str]) -> tuple[str, str]:
    return spec.name, " ".join(flags)


def _load(table: Path) -> dict:
    if not table.is_file():
        return {}
    rows = [line.split("\t") for line in table.read_text().splitlines()[1:] if line]
    return {(r[0], r[1]): dict(zip(COLUMNS, r)) for r in rows}


def _save(table: Path, rows: dict) -> None:
    lines = ["\t".join(COLUMNS)] + ["\t".join(str(rows[k][c]) for c in COLUMNS) for k in sorted(rows)]
    fileio.write_text(table, "\n".join(lines) + "\n")


def report(rows: dict, flag_sets: list[list[str]] = FLAG_SETS) -> str:
    """A Markdown table of sweep rows: one line per file, one column per flag set present (in
    FLAG_SETS order); a cell is ``=`` (same verdict and bytes) or ``DIFFERENT``, then our CPU
    seconds and SLUGS's (``= 0.12 / 2.52``); ``-`` where the pair was not run."""
    flags = [" ".join(f) for f in flag_sets if any(r["flags"] == " ".join(f) for r in rows.values())]
    files = sorted({r["file"] for r in rows.values()})
    lines = ["| file | " + " | ".join(f"`{f}`" for f in flags) + " |", "| --- |" + " --- |" * len(flags)]
    for name in files:
        cells = []
        for f in flags:
            r = rows.get((name, f))
            cells.append("-" if r is None else
                         f"{'=' if r['identical'] == 'yes' else 'DIFFERENT'} {r['ours_cpu']} / {r['slugs_cpu']}")
        lines.append(f"| {name.replace('specification_debugging_examples_', 'sde_')} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m tests.slugs.identity_sweep", description=__doc__.splitlines()[0])
    p.add_argument("--slugs", type=Path, help="a real SLUGS binary (required unless --report)")
    p.add_argument("--report", type=Path, nargs="+", metavar="TABLE",
                   help="print the rows of these tables as one Markdown table (file x flag set) and exit")
    p.add_argument("--jobs", type=int, default=2, help="real SLUGS runs at a time (default 2)")
    p.add_argument("--flags", type=int, nargs="*", help="indices into FLAG_SETS (default: all)")
    p.add_argument("--table", type=Path, default=TABLE)
    p.add_argument("--only", nargs="+", metavar="NAME", help="only the files whose names contain one of these")
    p.add_argument("--fast-only", action="store_true",
                   help="leave out the SLOW files (a second sweep beside one busy with them, into another --table)")
    args = p.parse_args(argv)
    flag_sets = [FLAG_SETS[k] for k in args.flags] if args.flags is not None else FLAG_SETS
    if args.report:
        print(report({k: r for t in args.report for k, r in _load(t).items()}, flag_sets))
        return 0
    if args.slugs is None:
        p.error("--slugs is required")
    (WORK / "corpus").mkdir(parents=True, exist_ok=True)
    specs = light_corpus(WORK / "corpus")
    if not specs:
        print("../shared/corpus is not present", file=sys.stderr)
        return 2
    rows = _load(args.table)
    lock = threading.Lock()
    if args.only:
        specs = [s for s in specs if any(name in s.name for name in args.only)]
    if args.fast_only:
        specs = [s for s in specs if not any(name in s.name for name in SLOW)]
    pending = [(s, f) for s in specs for f in flag_sets if _key(s, f) not in rows]
    pending.sort(key=lambda sf: _priority(*sf))

    def compare(pair):
        spec, flags = pair
        stem = spec.name + "".join(x.replace("--", "_") for x in flags)
        real = run_timed(args.slugs, flags, spec, WORK / f"{stem}.slugs.out")
        mine = run_timed(OURS, flags, spec, WORK / f"{stem}.ours.out")
        if STOPPING.is_set():
            return
        same = real["verdict"] == mine["verdict"] and real["sha"] == mine["sha"]
        if same:
            for suffix in (".ours.out", ".slugs.out"):
                (WORK / f"{stem}{suffix}").unlink()
        row = {"file": spec.name, "flags": " ".join(flags), "slugs_verdict": real["verdict"],
               "ours_verdict": mine["verdict"], "identical": "yes" if same else "NO", "bytes": real["bytes"],
               "slugs_cpu": f"{real['cpu']:.2f}", "ours_cpu": f"{mine['cpu']:.2f}",
               "slugs_wall": f"{real['wall']:.2f}", "ours_wall": f"{mine['wall']:.2f}"}
        with lock:
            rows[_key(spec, flags)] = row
            _save(args.table, rows)
            print("\t".join(str(row[c]) for c in COLUMNS), flush=True)

    pool = ThreadPoolExecutor(max_workers=max(1, args.jobs))
    try:
        list(pool.map(compare, pending))
    except KeyboardInterrupt:
        # the pairs under way have no time cap: kill their runs (each worker thread reaps its
        # own child and ends) instead of waiting for them; the finished rows are saved
        STOPPING.set()
        pool.shutdown(wait=False, cancel_futures=True)
        with _LIVE_LOCK:
            for proc in LIVE:
                with contextlib.suppress(ProcessLookupError):
                    proc.kill()
        raise
    pool.shutdown()
    different = [k for k, r in rows.items() if r["identical"] != "yes"]
    print(f"{len(rows)} pairs: {len(rows) - len(different)} identical, {len(different)} different")
    for k in different:
        print("different:", *k)
    return 1 if different else 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except KeyboardInterrupt:
        print("identity_sweep: interrupted; the pairs finished are in the table, a rerun resumes", file=sys.stderr)
        sys.exit(130)
