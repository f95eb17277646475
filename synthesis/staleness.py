"""``gaitkeeper synth --check [SPEC...]``: do the committed automata still come from their specs?

A committed automaton ``automata/<stem>.gka`` *matches* its spec ``specs/<stem>.ltl`` when

1. its header's ``slugsin-sha256`` is the SHA-256 of what the spec compiles to now (the spec,
   its imports, generated fragments, and the compiler all enter that hash);
2. the file is in canonical form: reading and writing it again gives the same bytes (nobody
   edited it by hand, no merge left it half-sorted);
3. with ``--resynth``: synthesizing the spec now gives the same bytes (the synthesizer, the
   decoding, the canonical form and the verifier all enter; synthesis is deterministic, so a
   difference means the tools changed the strategy). Work goes to ``build/check/`` and is
   cached there as ``gaitkeeper synth`` caches it, so a second run is fast.

Without SPEC arguments every ``automata/*.gka`` is checked against ``specs/<stem>.<suffix>``
(``.ltl``, ``.structuredslugs``, ``.slugsin``); with them, each SPEC against
``automata/<stem>.gka`` (``--automata DIR`` changes the folder). A stale automaton is named with
the spec, and in a git work tree with the source files that changed since the automaton was
last committed. Exit 0 when every automaton matches, 1 when one is stale or missing, 2 on usage
errors (gaitkeeper/errors.py).
"""

from __future__ import annotations

import contextlib
import io
import subprocess
import sys
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

from gaitkeeper.errors import EXIT_ERROR, EXIT_OK, GaitkeeperError

from .canonical import EXTENSION, read_automaton, write_text
from .cli import UsageParser

SPEC_SUFFIXES = (".ltl", ".structuredslugs", ".slugsin")


@dataclass
class Finding:
    """The verdict for one (spec, automaton) pair: ``ok``, and the reasons it is stale."""

    spec: str
    automaton: str
    ok: bool = True
    reasons: list[str] = field(default_factory=list)

    def stale(self, reason: str) -> None:
        self.ok = False
        self.reasons.append(reason)


def _changed_sources(automaton: Path, sources: list[str]) -> list[str]:
    """The source files (of ``sources``) that differ from the commit that last wrote
    ``automaton``, in a git work tree; [] outside one or when git cannot say."""
    def git(*args):
        try:
            p = subprocess.run(["git", *args], capture_output=True, text=True, timeout=60)
        except OSError:
            return None
        return p.stdout if p.returncode == 0 else None

    commit = (git("log", "-1", "--format=%H", "--", str(automaton)) or "").strip()
    if not commit:
        return []
    existing = [s for s in sources if Path(s).exists()]
    out = git("diff", "--name-only", commit, "--", *existing) if existing else None
    return [line for line in (out or "").splitlines() if line]


def check_pair(spec: Path, automaton: Path, resynth: bool, build: Path) -> Finding:
    """Check one pair (module docstring); never raises for bad input: a spec that does not
    compile or an automaton that cannot be read is a finding."""
    from .review import load_context

    f = Finding(str(spec), str(automaton))
    if not automaton.is_file():
        f.stale(f"no committed automaton (run 'make synth SPEC={spec}')")
        return f
    try:
        ctx = load_context(spec)
    except GaitkeeperError as exc:
        f.stale(f"the spec does not compile:\n{exc.render('gaitkeeper synth --check')}")
        return f
    try:
        aut = read_automaton(automaton)
        text = automaton.read_text(encoding="utf-8")
    except (GaitkeeperError, OSError) as exc:
        f.stale(f"cannot read the automaton: {exc}")
        return f
    if aut.slugsin_sha256 != ctx.loaded.sha256:
        changed = _changed_sources(automaton, sorted(ctx.sources) or [str(spec)])
        what = (f"changed since the automaton was committed: {', '.join(changed)}" if changed
                else "the spec (or the compiler) changed")
        f.stale(f"made for another compilation of {spec} (slugsin-sha256 {aut.slugsin_sha256[:12]}, the spec "
                f"compiles to {ctx.loaded.sha256[:12]}); {what}")
    if write_text(aut) != text:
        f.stale("not in canonical form (edited by hand, or a merge left it unsorted)")
    if resynth and f.ok:
        from .synth import synth_main

        with tempfile.TemporaryDirectory(prefix="gaitkeeper-check-") as tmp:
            out = Path(tmp) / automaton.name
            sink = io.StringIO()
            with contextlib.redirect_stdout(sink), contextlib.redirect_stderr(sink):
                status = synth_main([str(spec), "-o", str(out), "--build-dir", str(build), "--quiet"],
                                    "gaitkeeper synth")
            if status != 0 or not out.is_file():
                f.stale(f"re-synthesis did not give an automaton (status {status}): "
                        + sink.getvalue().strip().replace("\n", "; ")[:300])
            elif out.read_text(encoding="utf-8") != text:
                from .diff import diff

                rep = diff(aut, read_automaton(out))
                what = "no behavioural difference" if rep.same else (
                    f"{len(rep.changes)} decisions, {len(rep.added)} valuations added, {len(rep.removed)} removed")
                f.stale(f"synthesizing {spec} now gives different bytes ({what}); the tools changed")
    return f


def pairs(specs: list[str], automata_dir: Path) -> tuple[list[tuple[Path, Path]], list[str]]:
    """The (spec, automaton) pairs to check and the orphans (automata with no spec)."""
    if specs:
        return [(Path(s), automata_dir / f"{Path(s).stem}{EXTENSION}") for s in specs], []
    out, orphans = [], []
    for aut in sorted(automata_dir.glob(f"*{EXTENSION}")):
        spec = next((Path("specs") / f"{aut.stem}{s}" for s in SPEC_SUFFIXES
                     if (Path("specs") / f"{aut.stem}{s}").is_file()), None)
        if spec is None:
            orphans.append(str(aut))
        else:
            out.append((spec, aut))
    return out, orphans


def check_main(argv: list[str], prog: str = "gaitkeeper synth --check") -> int:
    """``gaitkeeper synth --check [SPEC...] [--resynth] [--automata DIR]`` (module docstring)."""
    p = UsageParser(prog=prog, description="Check that committed automata match what their specs synthesize.")
    p.add_argument("specs", nargs="*", metavar="SPEC", help="specs to check (default: every automata/*.gka)")
    p.add_argument("--automata", default="automata", metavar="DIR", help="where the automata are (automata/)")
    p.add_argument("--resynth", action="store_true",
                   help="also synthesize again and compare bytes (cached in --build-dir)")
    p.add_argument("--build-dir", default="build/check", help="intermediates of --resynth (build/check/)")
    try:
        args = p.parse_args(argv)
    except SystemExit as exc:
        return int(exc.code or 0)
    missing = [s for s in args.specs if not Path(s).is_file()]
    if missing:
        for s in missing:
            print(f"{s}: error: no such spec file", file=sys.stderr)
        return 2
    todo, orphans = pairs(args.specs, Path(args.automata))
    if not todo and not orphans:
        print(f"{prog}: error: no automata in {args.automata}/ and no SPEC given", file=sys.stderr)
        return 2
    bad = 0
    for aut in orphans:
        bad += 1
        print(f"{aut}: error: stale: no spec specs/{Path(aut).stem}.ltl to make it from", file=sys.stderr)
    for spec, aut in todo:
        f = check_pair(spec, aut, args.resynth, Path(args.build_dir))
        if f.ok:
            how = "hash, canonical form" + (", re-synthesis" if args.resynth else "")
            print(f"{aut}: up to date with {spec} ({how})")
        else:
            bad += 1
            for r in f.reasons:
                print(f"{aut}: error: stale: {r}", file=sys.stderr)
            print(f"{aut}: re-synthesize with: make synth SPEC={spec}", file=sys.stderr)
    if bad:
        print(f"{prog}: {bad} of {len(todo) + len(orphans)} automata stale", file=sys.stderr)
        return EXIT_ERROR
    return EXIT_OK
