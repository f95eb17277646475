"""Two concurrent ``gaitkeeper synth specs/action.ltl`` into one build folder: both exit 0 and agree byte for byte with the committed automaton.

The heavy variant of tests/faults/test_limits.py's concurrency check (make test runs the same
check on a mid-size spec, ``specs/pickup.ltl``): the action game is the largest synthesis the
project commits (about 6 min of CPU each since the four-direction stairs), too heavy for make
test's budget.  Printed: each run's exit code, wall and CPU seconds, whether the automaton
equals ``automata/action.gka``, whether the build folder holds a valid cache entry and no
temporary file.  A count and equality checks only: no timing is asserted.  ``--quick``: skipped
(the point is the full game).
"""

from __future__ import annotations

import subprocess
import sys
import tempfile
import time
from pathlib import Path

from bench.common import REPO, Skipped, load_text
from gaitkeeper import fileio

SPEC = REPO / "specs/action.ltl"
COMMITTED = REPO / "automata/action.gka"
TIMEOUT = 3600.0


def main(args) -> int:
    if getattr(args, "quick", False):
        raise Skipped("--quick: the full action game is the point of this module")
    from synthesis.synth import OUR_SLUGS, read_cache_entry

    if not Path(OUR_SLUGS).is_file():
        raise Skipped(f"the synthesizer {OUR_SLUGS} is not built (run 'make build')")
    print(f"bench_concurrent_synth: two synths of {SPEC.relative_to(REPO)} at once ({load_text()})", flush=True)
    with tempfile.TemporaryDirectory(prefix="gk-bench-concurrent-") as tmp:
        tmp = Path(tmp)
        out = tmp / "action.gka"
        argv = [sys.executable, "-m", "gaitkeeper", "synth", str(SPEC), "-o", str(out),
                "--build-dir", str(tmp / "build"), "--quiet"]
        start = time.perf_counter()
        procs = [subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=REPO)
                 for _ in range(2)]
        failed = 0
        for k, proc in enumerate(procs):
            try:
                _, err = proc.communicate(timeout=TIMEOUT)
            except subprocess.TimeoutExpired:
                proc.kill()
                _, err = proc.communicate()
            wall = time.perf_counter() - start
            last = (err.strip().splitlines() or [""])[-1]
            print(f"  run {k + 1}: exit {proc.returncode}, done after {wall:.0f} s wall{'' if proc.returncode == 0 else ': ' + last}")
            failed += proc.returncode != 0
        same = out.is_file() and out.read_bytes() == COMMITTED.read_bytes()
        entry = read_cache_entry(tmp / "build" / "action.synth.json", quiet=True) is not None
        temps = [p for p in tmp.rglob("*") if fileio.is_temporary(p)]
        print(f"  automaton equals {COMMITTED.relative_to(REPO)}: {same}; cache entry valid: {entry}; "
              f"temporary files left: {len(temps)}")
    return 0 if failed == 0 and same and entry and not temps else 1
