"""``gaitkeeper synth SPEC``: compile, synthesize, decode, verify, write the automaton.

Steps (``make synth``; formats in docs/automata.md):

1. compile SPEC (``compiler.compile_spec``, contract C3; a ``.slugsin`` is taken as is) and
   write ``build/<stem>.slugsin`` and ``build/<stem>.symbols.json``;
2. run the backend -- our ``slugs/build/slugs`` or a real SLUGS (``--backend slugs
   --slugs PATH``) -- with ``--explicitStrategy --jsonOutput`` (contract C1);
3. realizable: decode the JSON strategy through the symbol table, optionally minimise it
   (bisimulation quotient), verify it with the independent verifier (a failure is an
   error, exit 1), write the canonical automaton to ``automata/<stem>.gka`` (or ``-o``);
4. unrealizable: run the backend again with ``--counterStrategy``, print the environment's
   winning strategy in source terms, exit 3.

Work is skipped when its inputs have not changed: the key is the hash of the compiled
slugsin, the backend binary's hash, the options, and the automata tools' own source.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import subprocess
import sys
import threading
import time
from pathlib import Path

from synthesis.canonical import EXTENSION, canonicalize, minimise, write_text
from synthesis.cli import UsageParser
from synthesis.counterplay import summary as counterplay_summary
from synthesis.explain import synth_checks
from synthesis.loading import LoadedSpec, load_spec
from synthesis.model import AutomatonError
from synthesis.strategy import decode_strategy, parse_counterstrategy, render_counterstrategy
from synthesis.verify import verify
from compiler.symbols import dumps as symbols_dumps
from gaitkeeper.errors import EXIT_UNREALIZABLE, BackendError, GaitkeeperError, require_input
from gaitkeeper import fileio, resources

REPO = Path(__file__).resolve().parent.parent
#: Our synthesizer: slugs/build/slugs of a checkout, or the one the package build compiled
#: (gaitkeeper/resources.py).
OUR_SLUGS = resources.synthesizer()


class SynthError(BackendError):
    """An error of the pipeline (not of the spec): one line for the user."""


class Progress:
    """Elapsed-time progress on stderr for long stages: rewritten in place on a terminal,
    otherwise one line per stage and a reminder every ``every`` seconds. A daemon thread
    ticks while a stage runs, so stages that never yield (verification) show it too."""

    def __init__(self, enabled: bool, every: float = 30.0):
        self.tty = enabled and sys.stderr.isatty()
        self.enabled = enabled
        self.every = every
        self.stage = ""
        self.t0 = time.monotonic()
        self.last = 0.0
        self.lock = threading.Lock()
        self.thread: threading.Thread | None = None

    def _run(self) -> None:
        while True:
            time.sleep(0.5 if self.tty else 1.0)
            self.tick()

    def start(self, stage: str) -> None:
        self.finish()
        with self.lock:
            self.stage, self.t0, self.last = stage, time.monotonic(), 0.0
            if self.enabled and not self.tty:
                print(f"  {stage} ...", file=sys.stderr, flush=True)
        if self.enabled and self.thread is None:
            self.thread = threading.Thread(target=self._run, daemon=True)
            self.thread.start()
        self.tick()

    def tick(self) -> None:
        with self.lock:
            if not self.enabled or not self.stage:
                return
            t = time.monotonic() - self.t0
            if self.tty:
                print(f"\r  {self.stage} ... {t:5.0f} s", end="", file=sys.stderr, flush=True)
            elif t - self.last >= self.every:
                self.last = t
                print(f"  {self.stage} ... still running after {t:.0f} s", file=sys.stderr, flush=True)

    def finish(self) -> None:
        with self.lock:
            if self.tty and self.stage:
                print("\r\033[K", end="", file=sys.stderr, flush=True)
            self.stage = ""


def _sha256_file(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def _tools_hash() -> str:
    """Hash of the code that turns a strategy into the written automaton: every module of
    this package, the slugsin reader and the verifier included (so a change of the canonical
    form, the decoding or the checks re-runs the work)."""
    h = hashlib.sha256()
    for p in sorted(Path(__file__).resolve().parent.glob("*.py")):
        h.update(p.name.encode())
        h.update(p.read_bytes())
    return h.hexdigest()


def _symbols_json(spec: LoadedSpec) -> str:
    """The symbol table (C3 format); inferred from bit names for a raw ``.slugsin``."""
    table = spec.symbols
    if table is None:
        table = {"format": "gaitkeeper-symbols/1", "spec": spec.name, "slugsin_sha256": spec.sha256,
                 "variables": [{"name": v.name, "owner": v.owner, "kind": v.kind, "lo": v.lo, "hi": v.hi,
                                "bits": list(v.bits), "value_names": {str(k): n for k, n in v.value_names.items()}}
                               for v in spec.variables]}
    return symbols_dumps(table)


def run_backend(binary: Path, options: list[str], slugsin: Path, output: Path | None,
                progress: Progress, stage: str) -> tuple[str, str]:
    """Run the synthesizer; return (verdict, strategy text). The verdict is read from the
    ``RESULT:`` line on stderr (C1); the strategy from OUTPUT or, if absent, stdout.
    With ``output`` None the strategy is read from stdout (SLUGS's ``--counterStrategy``
    takes no output file)."""
    if output is not None and output.exists():
        output.unlink()
    cmd = [str(binary), *options, str(slugsin)] + ([str(output)] if output is not None else [])
    progress.start(stage)
    try:
        proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    except OSError as exc:
        progress.finish()
        raise SynthError(f"cannot run {binary}: {exc.strerror or exc}") from None
    out_chunks: list[str] = []
    err_chunks: list[str] = []

    def pump(stream, sink):
        for chunk in iter(lambda: stream.read(65536), ""):
            sink.append(chunk)

    threads = [threading.Thread(target=pump, args=(proc.stdout, out_chunks), daemon=True),
               threading.Thread(target=pump, args=(proc.stderr, err_chunks), daemon=True)]
    for t in threads:
        t.start()
    try:
        while proc.poll() is None:
            time.sleep(0.2)
    except KeyboardInterrupt:
        proc.kill()
        proc.wait()
        progress.finish()
        raise
    for t in threads:
        t.join()
    progress.finish()
    stdout, stderr = "".join(out_chunks), "".join(err_chunks)
    if "Specification is unrealizable" in stderr or "Specification is unrealizable" in stdout:
        verdict = "unrealizable"
    elif "Specification is realizable" in stderr or "Specification is realizable" in stdout:
        verdict = "realizable"
    else:
        lines = [ln for ln in stderr.splitlines() if ln.strip()] or [f"exit status {proc.returncode}, no verdict"]
        raise SynthError(f"{binary.name} failed: " + "; ".join(lines[:3]))
    if proc.returncode != 0:
        raise SynthError(f"{binary.name} printed a verdict but exited with status {proc.returncode}")
    text = output.read_text(encoding="utf-8") if output is not None and output.is_file() else stdout
    return verdict, text


def synth_main(argv: list[str], prog: str = "gaitkeeper synth") -> int:
    """``gaitkeeper synth SPEC [-o AUTOMATON] [--backend gaitkeeper|slugs] [--slugs PATH]
    [--minimise] [--force] [--quiet]``. Exit 0 realizable, 3 unrealizable, 1 error, 2 usage.
    ``gaitkeeper synth --check [SPEC...]`` checks committed automata instead (synthesis/staleness.py)."""
    if "--check" in argv:
        from synthesis.staleness import check_main

        return check_main([a for a in argv if a != "--check"], f"{prog} --check")
    p = UsageParser(prog=prog, description="Compile, synthesize, decode and verify a strategy automaton.")
    p.add_argument("spec", help="the spec (.ltl, .structuredslugs or .slugsin)")
    p.add_argument("-o", "--output", help=f"the automaton to write (default: automata/<stem>{EXTENSION} "
                                          "of the spec's project, see docs/sim.md 'Paths')")
    p.add_argument("--backend", choices=("gaitkeeper", "slugs"), default="gaitkeeper",
                   help="our slugs/build/slugs (default) or a real SLUGS given by --slugs")
    p.add_argument("--slugs", metavar="PATH", help="the real SLUGS binary (with --backend slugs)")
    p.add_argument("--minimise", "--minimize", action="store_true",
                   help="merge behaviourally equivalent states (bisimulation quotient) before writing")
    p.add_argument("--build-dir", help="where intermediates go (default: build/ of the spec's project)")
    p.add_argument("--force", action="store_true", help="redo the work even if nothing changed")
    p.add_argument("--quiet", action="store_true", help="no progress messages")
    p.add_argument("--check", action="store_true", help="check that automata/*.gka (or those of the SPECs given) "
                   "match their specs instead of synthesizing; see 'gaitkeeper synth --check --help'")
    try:
        args = p.parse_args(argv)
    except SystemExit as exc:
        return int(exc.code or 0)
    try:
        require_input(args.spec, "spec file")
        return _synth(args, prog)
    except GaitkeeperError as exc:
        print(exc.render(prog), file=sys.stderr)
        return exc.exit_status
    except BrokenPipeError:
        raise  # the dispatcher ends quietly
    except OSError as exc:
        print(f"{exc.filename or args.spec}: error: {exc.strerror or exc}", file=sys.stderr)
        return 1


def _backend(args) -> tuple[Path, str]:
    if args.backend == "slugs":
        if not args.slugs:
            raise SynthError("--backend slugs needs --slugs PATH (a real SLUGS binary)")
        # A bare name is looked up on PATH; anything else is a path, made absolute so that
        # "./slugs" is not turned into "slugs" (which Popen would look up on PATH).
        found = shutil.which(args.slugs) if os.sep not in args.slugs else None
        binary = Path(found) if found else Path(args.slugs).absolute()
    else:
        if args.slugs:
            raise SynthError("--slugs is only for --backend slugs")
        binary = OUR_SLUGS
    if not binary.is_file() or not os.access(binary, os.X_OK):
        hint = f" ({resources.synthesizer_fix()})" if args.backend == "gaitkeeper" else ""
        raise SynthError(f"the synthesizer {binary} is not an executable file{hint}")
    return binary, f"{args.backend}:{_sha256_file(binary)}"


def _synth(args, prog: str) -> int:
    progress = Progress(not args.quiet)
    spec_path = Path(args.spec)
    stem = spec_path.stem
    build = Path(args.build_dir) if args.build_dir else resources.build_dir_of(spec_path)
    out_path = Path(args.output) if args.output else resources.automaton_of(spec_path, EXTENSION)
    progress.start(f"compiling {spec_path}")
    spec = load_spec(spec_path)
    progress.finish()
    for warning in spec.warnings:  # the compiler's warnings, as `gaitkeeper compile` shows them
        print(warning, file=sys.stderr)
    slugsin_path = build / f"{stem}.slugsin"
    fileio.write_if_changed(slugsin_path, spec.slugsin_text)
    fileio.write_if_changed(build / f"{stem}.symbols.json", _symbols_json(spec))
    binary, backend_id = _backend(args)

    key = hashlib.sha256(json.dumps([spec.sha256, backend_id, bool(args.minimise), _tools_hash()])
                         .encode()).hexdigest()
    stamp_path = build / f"{stem}.synth.json"
    counter_path = build / f"{stem}.counterstrategy.txt"
    summary_path = build / f"{stem}.counterplay.txt"
    if not args.force and stamp_path.is_file():
        try:
            stamp = json.loads(stamp_path.read_text(encoding="utf-8"))
        except ValueError:
            stamp = {}
        if stamp.get("key") == key:
            done = Path(stamp.get("automaton", out_path))
            if stamp.get("verdict") == "realizable" and done.is_file() \
                    and _sha256_file(done) == stamp.get("automaton_sha256"):
                if done != out_path:  # the same automaton, asked for at another place
                    fileio.write_if_changed(out_path, done.read_text(encoding="utf-8"))
                print(f"{spec_path}: realizable (up to date): {out_path}, {stamp['summary']}")
                for line in stamp.get("checks", []):
                    print(f"{spec_path}: {line}")
                return 0
            if stamp.get("verdict") == "unrealizable" and counter_path.is_file() and summary_path.is_file():
                print(f"{spec_path}: unrealizable (up to date); {summary_path.read_text(encoding='utf-8')}", end="")
                return EXIT_UNREALIZABLE

    strategy_path = build / f"{stem}.strategy.json"
    verdict, text = run_backend(binary, ["--explicitStrategy", "--jsonOutput"], slugsin_path, strategy_path,
                                progress, f"synthesizing with {binary}")
    if verdict == "unrealizable":
        counter_raw = build / f"{stem}.counterstrategy.raw"
        _, ctext = run_backend(binary, ["--counterStrategy"], slugsin_path, None, progress,
                               "computing the counterstrategy")
        fileio.write_text(counter_raw, ctext)
        try:
            cstates = parse_counterstrategy(ctext, spec.variables)
            rendered = render_counterstrategy(cstates, spec.variables, limit=None)
            play = counterplay_summary(cstates, spec.slugsin, spec.variables, spec.sys_goal_origins)
            about = (f"the environment wins with a counterstrategy of {len(cstates)} states "
                     f"(in source terms, inputs | outputs, in {counter_path}).\n{play}\n")
        except AutomatonError as exc:
            rendered = f"  (could not decode the counterstrategy: {exc}; raw output in {counter_raw})"
            about = f"the environment wins; {rendered.strip()}\n"
        fileio.write_if_changed(counter_path, rendered + "\n")
        fileio.write_if_changed(summary_path, about)
        fileio.write_text(stamp_path, json.dumps({"key": key, "verdict": verdict}, sort_keys=True, indent=2) + "\n")
        print(f"{spec_path}: unrealizable; {about}", end="")
        return EXIT_UNREALIZABLE

    progress.start("decoding the strategy")
    raw = decode_strategy(text, spec, str(strategy_path))
    aut = canonicalize(raw)
    sizes = f"{len(aut)} states, {aut.n_transitions()} transitions"
    if args.minimise:
        before = sizes
        progress.start("minimising")
        aut = minimise(aut)
        sizes = f"{len(aut)} states, {aut.n_transitions()} transitions (minimised from {before})"
    progress.finish()
    report = verify(spec.slugsin, aut, progress=lambda stage: progress.start(f"verifying: {stage}"),
                    sys_goal_origins=spec.sys_goal_origins)
    progress.finish()
    if not report.ok:
        for v in report.violations:
            print(f"{out_path}: error: {v}", file=sys.stderr)
        raise SynthError(f"the synthesized strategy failed verification ({len(report.violations)} problem(s)); "
                         f"not written. Strategy kept in {strategy_path}")
    out_path.parent.mkdir(parents=True, exist_ok=True)
    fileio.write_if_changed(out_path, write_text(aut))
    summary = f"{sizes}; verified in {report.seconds:.2f} s"
    if not aut.initial:  # realizable only because the environment cannot start (docs/slugs.md)
        summary += "; no initial state: the environment's initial condition is unsatisfiable"
    progress.start("checking vacuity and well-separation")
    checks = synth_checks(spec.slugsin_text)  # synthesis/explain.py: a vacuous spec never passes silently
    progress.finish()
    fileio.write_text(stamp_path, json.dumps({"key": key, "verdict": verdict, "automaton": str(out_path),
                                              "automaton_sha256": _sha256_file(out_path), "summary": summary,
                                              "checks": checks}, sort_keys=True, indent=2) + "\n")
    print(f"{spec_path}: realizable: {out_path}, {summary}")
    for line in checks:
        print(f"{spec_path}: {line}")
    return 0
