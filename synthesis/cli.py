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
    """``gaitkeeper diff OLD NEW`` (or git's seven external-diff arguments, see
    :mod:`synthesis.gitdriver`): what changed in behaviour between two automata, grouped in
    spec terms (:mod:`synthesis.review`)."""
    p = UsageParser(prog=prog, description="Behavioural difference between two automata, grouped per robot "
                    "cell (or situation), goal and belief value. Also git's external diff driver: "
                    "gaitkeeper diff PATH OLD-FILE OLD-HEX OLD-MODE NEW-FILE NEW-HEX NEW-MODE.")
    p.add_argument("files", nargs="+", metavar="OLD NEW", help="the two automata (or git's 7 arguments)")
    p.add_argument("--specs", nargs=2, metavar=("OLD_SPEC", "NEW_SPEC"),
                   help="the specs of the two automata: name the spec lines that changed and the goals")
    p.add_argument("--format", choices=("text", "markdown", "json"), default="text",
                   help="text (default), markdown (a pull-request comment) or json")
    p.add_argument("--examples", type=int, default=3, metavar="N", help="examples per cell or situation (3)")
    p.add_argument("--all", action="store_true", help="every example of every group")
    p.add_argument("--png", metavar="OUT", help="also draw old and new decision maps side by side, changed "
                   "cells highlighted (needs --specs, or specs found by the git driver)")
    p.add_argument("--exit-code", action="store_true",
                   help="exit 1 when the automata differ (as git diff --exit-code); default 0")
    try:
        args = p.parse_args(argv)
    except SystemExit as exc:
        return int(exc.code or 0)
    from .gitdriver import parse_external

    ext = parse_external(args.files) if len(args.files) != 2 else None
    if ext is not None and "--format" not in argv:  # git passes no options: GAITKEEPER_DIFF_FORMAT does
        import os

        wanted = os.environ.get("GAITKEEPER_DIFF_FORMAT", "text")
        args.format = wanted if wanted in ("text", "markdown", "json") else "text"
    if ext is None and len(args.files) != 2:
        p.print_usage(sys.stderr)
        print(f"{prog}: error: expected OLD NEW, or git's 7 (or 9) external-diff arguments; "
              f"got {len(args.files)} argument(s)", file=sys.stderr)
        return 2
    if args.examples < 0:
        print(f"{prog}: error: --examples must be at least 0", file=sys.stderr)
        return 2
    if args.png and not args.specs:
        print(f"{prog}: error: --png needs --specs OLD_SPEC NEW_SPEC (the maps to draw on)", file=sys.stderr)
        return 2
    old_path, new_path = (ext.old_file, ext.new_file) if ext else args.files
    try:
        old = None if ext and ext.added else (require_input(old_path, "automaton file"), read_automaton(old_path))[1]
        new = None if ext and ext.removed else (require_input(new_path, "automaton file"), read_automaton(new_path))[1]
        ctx_old = ctx_new = None
        notes: list[str] = []
        if args.specs:
            from .review import load_context

            for path in args.specs:
                require_input(path, "spec file")
            ctx_old, ctx_new = load_context(args.specs[0]), load_context(args.specs[1])
        elif ext is not None:
            from .gitdriver import specs_for

            ctx_old, ctx_new, notes = specs_for(ext, old, new)
    except (GaitkeeperError, OSError) as exc:
        if ext is not None and not isinstance(exc, OSError):
            return _driver_fallback(ext, exc, prog)
        _report_error(prog, exc)
        return exc.exit_status if isinstance(exc, GaitkeeperError) else 2
    if ext is not None and (old is None or new is None):
        aut = new if old is None else old
        verb = "added" if old is None else "removed"
        print(f"{ext.path}: automaton {verb}: spec {aut.spec}, {len(aut)} states, {aut.n_transitions()} "
              f"transitions, slugsin-sha256 {aut.slugsin_sha256[:12]}")
        return 1 if args.exit_code else 0
    from .review import render_markdown, render_text, review, to_json

    rep = diff(old, new)
    title = f"{old_path} -> {new_path}"
    if ext is not None:
        title = ext.path if args.format != "text" else f"gaitkeeper diff a/{ext.path} b/{ext.new_path or ext.path}"
    rv = review(old, new, rep, ctx_old, ctx_new, title=title)
    rv.notes.extend(notes)
    examples = None if args.all else args.examples
    if args.format == "json":
        import json

        print(json.dumps(to_json(rv, examples), indent=2, sort_keys=True))
    elif args.format == "markdown":
        print(render_markdown(rv, examples), end="")
    else:
        print(render_text(rv, examples, None if args.all else 30))
    if args.png:
        from .decisions import diff_figure

        try:
            data = diff_figure(old, new, rv, ctx_old, ctx_new, args.png)
        except GaitkeeperError as exc:
            _report_error(prog, exc)
            return exc.exit_status
        print(f"{prog}: wrote {args.png} ({len(data['changed_cells'])} changed cells highlighted)", file=sys.stderr)
    return 1 if args.exit_code and not rep.same else 0


def _driver_fallback(ext, exc: Exception, prog: str) -> int:
    """As git's driver, an automaton that cannot be read (e.g. one with conflict markers)
    still gets a diff: the error, then the plain text diff (git stops the whole diff on a
    non-zero exit)."""
    import difflib

    _report_error(prog, exc)
    texts = []
    for f in (ext.old_file, ext.new_file):
        try:
            texts.append([] if f == "/dev/null" else open(f, encoding="utf-8", errors="replace").read().splitlines(True))
        except OSError:
            texts.append([])
    sys.stdout.writelines(difflib.unified_diff(texts[0], texts[1], f"a/{ext.path}", f"b/{ext.new_path or ext.path}"))
    return 0
