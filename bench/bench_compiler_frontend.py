"""Compile speed of .ltl specs (target, docs/language.md "Speed": specs/pickup.ltl in under 0.5 s).

For every bundled spec (specs/*.ltl, tests/specs/*.ltl): the best-of-3 time to check and
expand it (frontend), to lower the result to slugsin (backend) and, as the baseline measured
in the same run, to only parse its text and its imports (Lark LALR); CPU time beside wall time because the
machine is shared. The ratio says what checking and expansion cost on top of reading.
"""

from __future__ import annotations

import os
from pathlib import Path

from bench.common import best_of

REPO = Path(__file__).resolve().parent.parent


def main(args=None) -> int:
    from compiler.diagnostics import SpecError
    from compiler.frontend.checker import check_file
    from compiler.frontend.parser import parse_text, parser
    from compiler.lowering import lower

    parser()
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} CPUs")
    specs = sorted((REPO / "specs").glob("*.ltl")) + sorted((REPO / "tests" / "specs").glob("*.ltl"))
    for spec in specs:
        name = spec.relative_to(REPO)
        try:
            checker, structured = check_file(spec)
        except SpecError as exc:
            print(f"{name}: does not compile ({len(exc.diagnostics)} errors)")
            continue
        texts = dict(checker.sources)          # the spec and every file it imports
        parse_w, parse_c = best_of(lambda: [parse_text(t, p) for p, t in texts.items()])
        front_w, front_c = best_of(lambda: check_file(spec))
        low_w, low_c = best_of(lambda: lower(structured))
        target = "  (target: total under 0.5 s)" if spec.name == "pickup.ltl" else ""
        print(f"{name}: frontend {front_w:.3f} s wall / {front_c:.3f} s CPU, lowering {low_w:.3f} / {low_c:.3f}, "
              f"total CPU {front_c + low_c:.3f} s; parse-only baseline {parse_c:.4f} s CPU, "
              f"frontend/parse = {front_c / max(parse_c, 1e-9):.0f}x{target}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
