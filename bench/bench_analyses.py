"""The assumption analyses of slugs/build/slugs against a real SLUGS and against our own
default synthesis (issue 19: "each option within 2x of our default synthesis, and faster
than SLUGS with the same option").

Run by ``make bench`` (``python -m bench --only analyses``). For every light corpus file
(``../shared/corpus``, expected.tsv time under 5 s; .structuredslugs lowered by our compiler)
and each of ``--analyzeSafetyLivenessInteraction``, ``--computeWeakenedSafetyAssumptions``,
``--analyzeAssumptions``: the CPU seconds (user + system, os.wait4) of our run, of a real
SLUGS's run with the same option (``--slugs``/``SLUGS=``, else left out) and of our default
synthesis on the same file, all measured in this run; prints the totals per option and the
ratios ours/SLUGS and ours/default, and whether the two tools' reports are the same bytes.
A run over ``GK_BENCH_ANALYSES_TIMEOUT`` seconds (default 60) counts as that many seconds and
is flagged. ``GK_BENCH_ANALYSES_BASELINE=/path/to/slugs`` times an earlier build of ours
with each option in the same run as well (column ``before``, for before/after ratios).
Writes ``build/bench/analyses.json``.
"""

from __future__ import annotations

import json
import os
import subprocess
import tempfile
import time
from pathlib import Path

from bench.common import light_corpus
from gaitkeeper.fileio import write_text

REPO = Path(__file__).resolve().parent.parent
OURS = REPO / "slugs" / "build" / "slugs"
FLAGS = ["--analyzeSafetyLivenessInteraction", "--computeWeakenedSafetyAssumptions", "--analyzeAssumptions"]


def _cpu_run(argv: list[str], timeout: float) -> tuple[float, bytes, bool]:
    """(CPU seconds, stdout, timed out) of one run of argv."""
    with tempfile.TemporaryFile() as out:
        proc = subprocess.Popen(argv, stdout=out, stderr=subprocess.DEVNULL)
        start, timed_out = time.monotonic(), False
        while True:
            pid, status, usage = os.wait4(proc.pid, os.WNOHANG)
            if pid:
                break
            if time.monotonic() - start > timeout:
                proc.kill()
                pid, status, usage = os.wait4(proc.pid, 0)
                timed_out = True
                break
            time.sleep(0.005)
        proc.returncode = 0  # reaped by wait4
        out.seek(0)
        cpu = usage.ru_utime + usage.ru_stime
        return (timeout if timed_out else cpu), out.read(), timed_out


def main(args) -> int:
    if not OURS.exists():
        print(f"bench_analyses: {OURS} is missing (run `make build`)")
        return 1
    real = getattr(args, "slugs", None) or os.environ.get("SLUGS")
    if real and not Path(real).exists():
        print(f"bench_analyses: the real SLUGS {real} does not exist; running without it")
        real = None
    timeout = float(os.environ.get("GK_BENCH_ANALYSES_TIMEOUT", "60"))
    baseline = os.environ.get("GK_BENCH_ANALYSES_BASELINE")
    if baseline and not Path(baseline).exists():
        print(f"bench_analyses: the baseline binary {baseline} does not exist; running without it")
        baseline = None
    with tempfile.TemporaryDirectory() as tmp:
        files = light_corpus(Path(tmp))
        if not files:
            print("bench_analyses: ../shared/corpus is not present: skipped")
            return 0
        rows = []
        default = {f: _cpu_run([str(OURS), str(f)], timeout)[0] for f in files}
        for flag in FLAGS:
            for f in files:
                ours, out1, late1 = _cpu_run([str(OURS), flag, str(f)], timeout)
                row = {"flag": flag, "file": f.name, "ours_cpu": round(ours, 3), "ours_timeout": late1,
                       "default_cpu": round(default[f], 3)}
                if baseline:
                    before, out0, late0 = _cpu_run([baseline, flag, str(f)], timeout)
                    row.update(before_cpu=round(before, 3), before_timeout=late0,
                               same_as_before=None if late0 or late1 else out0 == out1)
                if real:
                    theirs, out2, late2 = _cpu_run([real, flag, str(f)], timeout)
                    row.update(slugs_cpu=round(theirs, 3), slugs_timeout=late2,
                               same_bytes=None if late1 or late2 else out1 == out2)
                rows.append(row)
    print(f"bench_analyses: {len(files)} light corpus files, CPU seconds, timeout {timeout:.0f} s per run")
    print(f"{'option':38} {'ours':>9} {'slugs':>9} {'default':>9} {'ours/slugs':>10} {'ours/default':>12} "
          f"{'timeouts o/s':>12} {'same bytes':>10}")
    for flag in FLAGS:
        mine = [r for r in rows if r["flag"] == flag]
        ours = sum(r["ours_cpu"] for r in mine)
        base = sum(r["default_cpu"] for r in mine)
        theirs = sum(r.get("slugs_cpu", 0) for r in mine) if real else None
        same = sum(1 for r in mine if r.get("same_bytes")) if real else None
        compared = sum(1 for r in mine if r.get("same_bytes") is not None) if real else None
        print(f"{flag:38} {ours:9.2f} {theirs if theirs is not None else float('nan'):9.2f} {base:9.2f} "
              f"{(ours / theirs) if theirs else float('nan'):10.2f} {ours / base if base else float('nan'):12.2f} "
              f"{sum(r['ours_timeout'] for r in mine):>5}/{sum(r.get('slugs_timeout', 0) for r in mine):<6} "
              f"{f'{same}/{compared}' if real else '-':>10}")
    if baseline:
        print(f"against the baseline {baseline} (same run):")
        print(f"{'option':38} {'before':>9} {'after':>9} {'after/before':>12} {'before/default':>14} "
              f"{'after/default':>13} {'timeouts b/a':>12} {'same bytes':>10}")
        for flag in FLAGS:
            mine = [r for r in rows if r["flag"] == flag]
            before = sum(r["before_cpu"] for r in mine)
            ours = sum(r["ours_cpu"] for r in mine)
            base = sum(r["default_cpu"] for r in mine)
            same = sum(1 for r in mine if r["same_as_before"])
            compared = sum(1 for r in mine if r["same_as_before"] is not None)
            print(f"{flag:38} {before:9.2f} {ours:9.2f} {ours / before if before else float('nan'):12.2f} "
                  f"{before / base if base else float('nan'):14.2f} {ours / base if base else float('nan'):13.2f} "
                  f"{sum(r['before_timeout'] for r in mine):>5}/{sum(r['ours_timeout'] for r in mine):<6} "
                  f"{f'{same}/{compared}':>10}")
    out = REPO / "build" / "bench" / "analyses.json"
    out.parent.mkdir(parents=True, exist_ok=True)
    write_text(out, json.dumps({"timeout_s": timeout, "rows": rows}, indent=1) + "\n")
    return 0
