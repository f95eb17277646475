"""``gaitkeeper verify`` and ``gaitkeeper diff``.

Exit statuses follow the table of ``gaitkeeper.errors``: verify 0 = a winning strategy,
1 = not winning or a bad spec or automaton, 2 = usage or a missing input file; diff 0 = the
difference was computed (whether or not there is one: git's diff drivers need that), 1 = a bad
automaton, 2 = usage or a missing input file; ``diff --exit-code`` exits 1 when the automata
differ, as ``git diff --exit-code`` does.
"""

from __future__ import annotations

import argparse
import sys

from gaitkeeper.errors import GaitkeeperError, require_input

from .canonical import canonicalize, read_automaton, read_text_file, with_bits
from .diff import diff
from .loading import load_spec

from .strategy import decode_strategy
from .verify import verify


class UsageParser(argparse.ArgumentParser):
    """argparse for verify, diff and synth: a usage error prints the usage and one
    ``prog: error: message`` line and exits with status 2."""

    def error(self, message):
        self.print_usage(sys.stderr)
        print(f"{self.prog}: error: {message}", file=sys.stderr)
        raise SystemExit(2)


def _report_error(prog: str, exc: Exception) -> None:
    if isinstance(exc, GaitkeeperError):
        print(exc.render(prog), file=sys.stderr)
    elif isinstance(exc, OSError):
        print(f"{exc.filename or prog}: error: {exc.strerror or exc}", file=sys.stderr)
    else:
        print(f"{prog}: error: {exc}", file=sys.stderr)


def verify_main(argv: list[str], prog: str = "gaitkeeper verify") -> int:
    """``gaitkeeper verify SPEC AUTOMATON``: check independently that AUTOMATON (canonical
    format) is a winning strategy for SPEC (.ltl, .structuredslugs or .slugsin)."""
    p = UsageParser(prog=prog, description="Check that an automaton is a winning strategy of a spec "
                                       "(without the synthesizer's code).")
    p.add_argument("spec", help="the spec (.ltl, .structuredslugs, or .slugsin with its .symbols.json)")
    p.add_argument("automaton", help="the automaton in canonical form (.gka), or a SLUGS JSON strategy (.json)")
    p.add_argument("--max-reports", type=int, default=20, metavar="N", help="violations shown per kind (20)")
    p.add_argument("--ignore-hash", action="store_true",
                   help="check even if the automaton was made for a differently compiled spec")
    try:
        args = p.parse_args(argv)
    except SystemExit as exc:
        return int(exc.code or 0)
    try:
        require_input(args.spec, "spec file")
        require_input(args.automaton, "automaton file")
    except GaitkeeperError as exc:
        _report_error(prog, exc)
        return exc.exit_status
    try:
        spec = load_spec(args.spec)
        if args.automaton.endswith(".json"):  # a synthesizer's raw strategy (contract C1)
            aut = canonicalize(decode_strategy(read_text_file(args.automaton), spec, args.automaton))
        else:
            aut = read_automaton(args.automaton)
        if not args.ignore_hash and aut.slugsin_sha256 not in ("-", spec.sha256):
            print(f"{args.automaton}: error: made for another compilation of the spec (slugsin-sha256 "
                  f"{aut.slugsin_sha256[:12]}..., the spec compiles to {spec.sha256[:12]}...); "
                  "re-synthesize or pass --ignore-hash", file=sys.stderr)
            return 1
        aut = with_bits(aut, spec.variables)
    except (GaitkeeperError, OSError) as exc:
        _report_error(prog, exc)
        return 1
    report = verify(spec.slugsin, aut, max_reports=args.max_reports, sys_goal_origins=spec.sys_goal_origins)
    for v in report.violations:
        print(f"{args.automaton}: error: {v}", file=sys.stderr)
    print(f"{args.automaton}: {report.summary()}")
    return 0 if report.ok else 1


def diff_main(argv: list[str], prog: str = "gaitkeeper diff") -> int:
    """``gaitkeeper diff OLD NEW``: what changed in behaviour between two automata."""
    p = UsageParser(prog=prog, description="Behavioural difference between two automata: reachable "
                                       "valuations added or removed, decisions that changed.")
    p.add_argument("old")
    p.add_argument("new")
    p.add_argument("--all", action="store_true", help="list every difference (default: 20 per kind)")
    p.add_argument("--exit-code", action="store_true",
                   help="exit 1 when the automata differ (as git diff --exit-code); default 0")
    try:
        args = p.parse_args(argv)
    except SystemExit as exc:
        return int(exc.code or 0)
    try:
        require_input(args.old, "automaton file")
        require_input(args.new, "automaton file")
        old = read_automaton(args.old)
        new = read_automaton(args.new)
    except (GaitkeeperError, OSError) as exc:
        _report_error(prog, exc)
        return exc.exit_status if isinstance(exc, GaitkeeperError) else 2
    rep = diff(old, new)
    print(rep.render(None if args.all else 20))
    return 1 if args.exit_code and not rep.same else 0
