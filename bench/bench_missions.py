"""The mission corpus (tests/missions/specs): every mission synthesized afresh (its automaton must
be byte-identical to the committed one) and a 100-episode, 200-step campaign with the motion
layer; times as ratios to the bundled specs/pickup.ltl measured in the same run.  make test
re-synthesizes only the smallest missions (tests/missions/test_missions.py)."""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
SPECS = REPO / "tests" / "missions" / "specs"
AUTOMATA = REPO / "tests" / "missions" / "automata"


def _run(args, cwd) -> tuple[subprocess.CompletedProcess, float]:
    start = time.perf_counter()
    r = subprocess.run([sys.executable, "-m", "gaitkeeper", *args], cwd=cwd, capture_output=True, text=True)
    return r, time.perf_counter() - start


def main() -> int:
    failures = 0
    with tempfile.TemporaryDirectory(prefix="bench-missions-") as tmp:
        tmp = Path(tmp)
        _, base = _run(["synth", str(REPO / "specs" / "pickup.ltl"), "-o", str(tmp / "pickup.gka"),
                        "--build-dir", str(tmp / "b0"), "--quiet", "--force"], REPO)
        print(f"bench_missions: baseline synth specs/pickup.ltl {base:.1f} s")
        for spec in sorted(SPECS.glob("*.ltl")):
            out = tmp / f"{spec.stem}.gka"
            r, t = _run(["synth", str(spec), "-o", str(out), "--build-dir", str(tmp / spec.stem), "--quiet"], REPO)
            same = r.returncode == 0 and out.read_bytes() == (AUTOMATA / out.name).read_bytes()
            failures += not same
            summary = tmp / f"{spec.stem}.json"
            c, tc = _run(["campaign", "--spec", str(spec), "--episodes", "100", "--steps", "200", "--no-progress",
                          "--out", str(summary)], tmp)
            s = json.loads(summary.read_text())["summary"] if summary.is_file() else {}
            print(f"  {spec.stem:8s} synth {t / base:5.2f}x pickup ({'identical' if same else 'DIFFERS'}); "
                  f"campaign {tc:6.1f} s: collisions={s.get('collisions')} static_contacts={s.get('static_contacts')} "
                  f"violations={s.get('violations')} min_goal_visits={s.get('min_goal_visits')}")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
