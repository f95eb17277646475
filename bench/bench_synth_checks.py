"""``gaitkeeper synth``'s work after the synthesis, with the vacuity and well-separation checks
run after the verification (the baseline, as before session 9) or beside it
(``synthesis.explain.SynthChecks``, what synth does now), alternated in one run.

The spec is compiled and synthesized once; then each round times, on the same strategy,
decode + canonical form + verify followed by ``synth_checks`` (serial), and the same work
inside ``with SynthChecks(...)`` (concurrent). Printed per round: wall seconds of each and the
ratio concurrent / serial; then the best of each and their ratio (noise only adds time), with
the load. Both must give the same two lines. Default spec: specs/pickup_two_obstacles_joint.ltl
(issue 14's 60 s); ``--quick``: specs/pickup.ltl, one round.
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

from bench.common import REPO, Skipped, format_table, load_text, ratio

SPEC = REPO / "specs/pickup_two_obstacles_joint.ltl"
QUICK_SPEC = REPO / "specs/pickup.ltl"
ROUNDS = 2


def _after_synthesis(spec, text: str, concurrent: bool) -> tuple[float, list[str]]:
    """Wall seconds of decode + canonical form + verify + the checks, and the checks' lines."""
    from synthesis.canonical import canonicalize, write_text
    from synthesis.explain import SynthChecks, synth_checks
    from synthesis.strategy import decode_strategy
    from synthesis.verify import verify

    def work() -> None:
        aut = canonicalize(decode_strategy(text, spec, "strategy.json"))
        report = verify(spec.slugsin, aut, sys_goal_origins=spec.sys_goal_origins)
        if not report.ok:
            raise RuntimeError(f"{spec.name}: the strategy failed verification")
        write_text(aut)

    t0 = time.perf_counter()
    if concurrent:
        with SynthChecks(spec.slugsin_text) as checks:
            work()
            lines = checks.lines()
    else:
        work()
        lines = synth_checks(spec.slugsin_text)
    return time.perf_counter() - t0, lines


def main(args) -> int:
    from synthesis.loading import load_spec
    from synthesis.synth import OUR_SLUGS, Progress, run_backend

    if not Path(OUR_SLUGS).is_file():
        raise Skipped(f"the synthesizer {OUR_SLUGS} is not built (run 'make build')")
    quick = getattr(args, "quick", False)
    path, rounds = (QUICK_SPEC, 1) if quick else (SPEC, ROUNDS)
    print(f"bench_synth_checks: {path.relative_to(REPO)}, checks after vs beside the verification "
          f"({load_text()})", flush=True)
    spec = load_spec(path)
    with tempfile.TemporaryDirectory(prefix="gk-bench-checks-") as tmp:
        slugsin = Path(tmp) / "spec.slugsin"
        slugsin.write_text(spec.slugsin_text, encoding="utf-8")
        verdict, text = run_backend(OUR_SLUGS, ["--explicitStrategy", "--jsonOutput"], slugsin,
                                    Path(tmp) / "strategy.json", Progress(False), "synthesizing")
    if verdict != "realizable":
        raise Skipped(f"{path.name} is {verdict}: synth runs the checks only on realizable specs")
    rows, serial, beside = [], [], []
    for k in range(rounds):
        s, s_lines = _after_synthesis(spec, text, concurrent=False)
        c, c_lines = _after_synthesis(spec, text, concurrent=True)
        if s_lines != c_lines:
            print(f"  round {k + 1}: the checks disagree: {s_lines} vs {c_lines}")
            return 1
        serial.append(s)
        beside.append(c)
        rows.append((f"round {k + 1}", f"{s:.1f} s", f"{c:.1f} s", ratio(c, s), load_text()))
    rows.append(("best", f"{min(serial):.1f} s", f"{min(beside):.1f} s", ratio(min(beside), min(serial)), ""))
    print(format_table(("after the synthesis", "checks after (baseline)", "checks beside", "beside / after", "load"),
                       rows, "lrrrl"))
    return 0
