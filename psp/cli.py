"""``gaitkeeper policy`` and ``gaitkeeper figures`` (psp's subcommands).

``gaitkeeper policy`` prints the keyframe policy's discrete safety table (what the viability
analysis allows in each situation); ``--emit PATH`` writes it as the spec fragment of
contract C7 (``specs/generated/keyframe_policy.ltl``); ``--check PATH`` exits 1 when PATH
differs from a fresh emit.  ``gaitkeeper figures --out DIR`` writes Fig. 4 and Fig. 5.
Errors are one line on stderr, exit status 1 (2 for usage errors).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from gaitkeeper import fileio


def _parser(prog: str, description: str) -> argparse.ArgumentParser:
    return argparse.ArgumentParser(prog=prog, description=description)


def policy_main(argv: list[str], prog: str) -> int:
    """Entry point of ``gaitkeeper policy [--emit PATH | --check PATH]``."""
    p = _parser(prog, "keyframe policy: safe discrete actions derived from the viability analysis")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--emit", metavar="PATH", help="write the spec fragment (C7) to PATH")
    g.add_argument("--check", metavar="PATH", help="exit 1 if PATH differs from a fresh emit")
    args = p.parse_args(argv)

    from psp.emit import SITUATIONS, analyse, render

    analysis = analyse()
    text = render(analysis)
    if args.emit:
        path = Path(args.emit)
        try:
            fileio.write_text(path, text)
        except OSError as exc:
            print(f"{path}: error: cannot write: {exc.strerror or exc}", file=sys.stderr)
            return 1
        print(f"wrote {path} ({len(text.splitlines())} lines)")
        return 0
    if args.check:
        path = Path(args.check)
        try:
            old = path.read_text(encoding="utf-8")
        except OSError as exc:
            print(f"{path}: error: cannot read: {exc.strerror or exc}", file=sys.stderr)
            return 1
        except UnicodeDecodeError as exc:  # a binary or mis-encoded file is user input, not a crash
            print(f"{path}: error: not UTF-8 text (byte 0x{exc.object[exc.start]:02x} at offset {exc.start})",
                  file=sys.stderr)
            return 1
        if old != text:
            print(f"{path}: error: differs from a fresh `gaitkeeper policy --emit` (regenerate it)",
                  file=sys.stderr)
            return 1
        print(f"{path}: up to date")
        return 0
    print(f"keyframe policy (cruising v_apex {analysis.v_target} m/s), {analysis.passes} analysis passes")
    print("situation (heading mod 4, stance, previous heading change, standing): states, allowed actions")
    for sit in SITUATIONS:
        if not analysis.reachable[sit]:
            continue
        hclass, stance, prev, standing = sit
        acts = analysis.allowed[sit]
        kinds = sorted({(c[0].value, c[1].value, "stop" if c[3] else "step") for c in acts})
        print(f"  {hclass} {stance.value:5s} {prev.value:5s} {'standing' if standing else 'walking ':8s} "
              f"{len(analysis.reachable[sit]):3d} states, {len(acts):2d} actions: "
              + ", ".join(f"{a}/{b}/{c}" for a, b, c in kinds))
    return 0


def figures_main(argv: list[str], prog: str) -> int:
    """Entry point of ``gaitkeeper figures [--out DIR]``."""
    p = _parser(prog, "phase portraits (Fig. 4) and viability surfaces (Fig. 5)")
    p.add_argument("--out", default="build/figures", metavar="DIR", help="output folder (default build/figures)")
    args = p.parse_args(argv)
    from psp.figures import write_all

    try:
        paths = write_all(args.out)
    except OSError as exc:
        print(f"{args.out}: error: cannot write figures: {exc.strerror or exc}", file=sys.stderr)
        return 1
    for path in paths:
        print(f"wrote {path}")
    return 0
