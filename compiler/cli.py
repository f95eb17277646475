"""``gaitkeeper compile SPEC -o OUT`` (docs/language.md).

SPEC is ``.ltl`` or ``.structuredslugs``; OUT's extension picks the output: ``.structuredslugs``
(SLUGS's readable format) or ``.slugsin`` (plus the symbol table ``<stem>.symbols.json`` beside
it, contract C3). Exit status: 0 success, 1 errors in the spec (every one on stderr, with its
line and a caret), 2 usage errors.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from compiler.diagnostics import SpecError
from gaitkeeper.errors import UsageError
from gaitkeeper import fileio

OUTPUT_SUFFIXES = (".structuredslugs", ".slugsin")


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # argparse would exit; we return status 2 instead
        raise UsageError(message)


def compile_main(argv: list[str], prog: str = "gaitkeeper compile") -> int:
    """Run the compile command on ``argv``; returns the exit status (0, 1 or 2)."""
    parser = _Parser(prog=prog, description="Check a spec and lower it to .structuredslugs or .slugsin.")
    parser.add_argument("spec", help="the spec: .ltl or .structuredslugs")
    parser.add_argument("-o", "--output", required=True,
                        help="output file: .structuredslugs, or .slugsin (+ <stem>.symbols.json)")
    try:
        args = parser.parse_args(argv)
    except UsageError as exc:
        print(parser.format_usage().rstrip(), file=sys.stderr)
        print(f"{prog}: error: {exc}", file=sys.stderr)
        return 2
    except SystemExit as exc:        # --help
        return int(exc.code or 0)
    out = Path(args.output)
    if out.suffix not in OUTPUT_SUFFIXES:
        print(f"{prog}: error: the output must end in .structuredslugs or .slugsin, not '{out.name}'",
              file=sys.stderr)
        return 2
    if not Path(args.spec).is_file():
        print(f"{prog}: error: no such spec file: {args.spec}", file=sys.stderr)
        return 2
    from compiler.api import compile_spec

    try:
        compiled = compile_spec(args.spec, lower_now=out.suffix == ".slugsin")
        if out.suffix == ".structuredslugs":
            text = compiled.structuredslugs_text()
        else:
            text = compiled.slugsin_text
    except SpecError as exc:
        print(exc.render(), file=sys.stderr)
        count = len(exc.diagnostics)
        print(f"{count} error{'s' if count != 1 else ''} in {args.spec}", file=sys.stderr)
        return 1
    except RecursionError:
        if os.environ.get("GAITKEEPER_DEBUG"):
            raise
        print(f"{args.spec}:1:1: error: the spec nests too deeply to compile", file=sys.stderr)
        return 1
    warnings = list(compiled.warnings)
    if out.suffix == ".structuredslugs":
        try:  # what a real SLUGS would not accept in the text (the backend's check)
            from compiler.structured import slugs_compatibility
        except ImportError:
            slugs_compatibility = None
        if slugs_compatibility is not None:
            warnings += slugs_compatibility(compiled.structured)
    for warning in warnings:
        print(warning.render(compiled.sources.get(warning.path)), file=sys.stderr)
    try:
        fileio.write_text(out, text)
        if out.suffix == ".slugsin":
            from compiler.symbols import symbols_path, write_symbols

            write_symbols(symbols_path(out), compiled.symbols)
    except OSError as exc:
        print(f"{prog}: error: cannot write {out}: {exc.strerror or exc}", file=sys.stderr)
        return 1
    return 0
