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

from bench.common import format_table, light_corpus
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


def _ratio(value: float, base: float) -> str:
    return f"{value / base:.2f}" if base else "nan"


def _totals(rows: list[dict]) -> dict:
    """Sums over one option's rows: CPU seconds (ours, the default run, SLUGS, the baseline),
    timeouts, and how many outputs were compared and byte-identical (with SLUGS, with the
    baseline); a column no row has sums to 0."""
    return {"ours": sum(r["ours_cpu"] for r in rows), "default": sum(r["default_cpu"] for r in rows),
            "slugs": sum(r.get("slugs_cpu", 0) for r in rows), "before": sum(r.get("before_cpu", 0) for r in rows),
            "ours_timeouts": sum(r["ours_timeout"] for r in rows),
            "slugs_timeouts": sum(r.get("slugs_timeout", 0) for r in rows),
            "before_timeouts": sum(r.get("before_timeout", 0) for r in rows),
            "same_bytes": sum(1 for r in rows if r.get("same_bytes")),
            "compared": sum(1 for r in rows if r.get("same_bytes") is not None),
            "same_as_before": sum(1 for r in rows if r.get("same_as_before")),
            "compared_before": sum(1 for r in rows if r.get("same_as_before") is not None)}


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
    table = []
    for flag in FLAGS:
        t = _totals([r for r in rows if r["flag"] == flag])
        table.append((flag, f"{t['ours']:.2f}", f"{t['slugs']:.2f}" if real else "nan", f"{t['default']:.2f}",
                      _ratio(t["ours"], t["slugs"]) if real else "nan", _ratio(t["ours"], t["default"]),
                      f"{t['ours_timeouts']}/{t['slugs_timeouts']}",
                      f"{t['same_bytes']}/{t['compared']}" if real else "-"))
    print(format_table(("option", "ours", "slugs", "default", "ours/slugs", "ours/default", "timeouts o/s",
                        "same bytes"), table))
    if baseline:
        print(f"against the baseline {baseline} (same run):")
        table = []
        for flag in FLAGS:
            t = _totals([r for r in rows if r["flag"] == flag])
            table.append((flag, f"{t['before']:.2f}", f"{t['ours']:.2f}", _ratio(t["ours"], t["before"]),
                          _ratio(t["before"], t["default"]), _ratio(t["ours"], t["default"]),
                          f"{t['before_timeouts']}/{t['ours_timeouts']}", f"{t['same_as_before']}/{t['compared_before']}"))
        print(format_table(("option", "before", "after", "after/before", "before/default", "after/default",
                            "timeouts b/a", "same bytes"), table))
    out = REPO / "build" / "bench" / "analyses.json"
    out.parent.mkdir(parents=True, exist_ok=True)
    write_text(out, json.dumps({"timeout_s": timeout, "rows": rows}, indent=1) + "\n")
    return 0
