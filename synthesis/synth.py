"""``gaitkeeper synth SPEC``: compile, synthesize, decode, verify, write the automaton.

Steps (``make synth``; formats in docs/automata.md):

1. compile SPEC (``compiler.compile_spec``, docs/structuredslugs.md; a ``.slugsin`` is taken as is) and
   write ``build/<stem>.slugsin`` and ``build/<stem>.symbols.json``;
2. run the backend -- our ``slugs/build/slugs`` or a real SLUGS (``--backend slugs
   --slugs PATH``) -- with ``--explicitStrategy --jsonOutput`` (docs/slugs.md);
3. realizable: decode the JSON strategy through the symbol table, optionally minimise it
   (bisimulation quotient), verify it with the independent verifier (a failure is an
   error, exit 1), write the canonical automaton to ``automata/<stem>.gka`` (or ``-o``);
4. unrealizable: run the backend again with ``--counterStrategy``, print the environment's
   winning strategy in source terms, exit 3;
5. realizable: one line each for vacuity and well-separation (our ``slugs --explain
   --checksOnly``, synthesis/explain.py ``SynthChecks``), computed in a child process that
   starts with step 3 and runs beside it (it does not need the strategy), stopped when step 3
   fails or the run is interrupted.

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
from gaitkeeper.usage import UsageParser, report_error
from synthesis.counterplay import summary as counterplay_summary
from synthesis.explain import SynthChecks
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


class BackendFailure(SynthError):
    """The backend ended without a verdict: out of memory, timed out, killed, crashed. Shown
    located at the spec, ``spec: error: message`` (one line; :func:`backend_failure`)."""

    def __init__(self, source, message: str):
        self.source, self.message = str(source), message
        super().__init__(f"{self.source}: error: {message}")

    def render(self, prog: str = "gaitkeeper") -> str:
        return str(self)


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
    """The symbol table (``<stem>.symbols.json``); inferred from bit names for a raw ``.slugsin``."""
    table = spec.symbols
    if table is None:
        table = {"format": "gaitkeeper-symbols/1", "spec": spec.name, "slugsin_sha256": spec.sha256,
                 "variables": [{"name": v.name, "owner": v.owner, "kind": v.kind, "lo": v.lo, "hi": v.hi,
                                "bits": list(v.bits), "value_names": {str(k): n for k, n in v.value_names.items()}}
                               for v in spec.variables]}
    return symbols_dumps(table)


#: Signals with which a synthesizer that ran out of memory typically dies: BuDDy divides by a
#: table size of zero after a failed allocation (SIGFPE), the C++ runtime aborts on an uncaught
#: std::bad_alloc (SIGABRT), the kernel's OOM killer sends SIGKILL, a NULL from malloc is
#: dereferenced (SIGSEGV, SIGBUS).
_MEMORY_SIGNALS = {"SIGFPE", "SIGABRT", "SIGKILL", "SIGSEGV", "SIGBUS"}
_MEMORY_HINT = ("give it more memory (raise 'ulimit -v', close other jobs) or bound the BDD node table "
                "with --max-memory MB to fail fast")


def _signal_name(code: int) -> str:
    import signal

    try:
        return signal.Signals(code).name
    except ValueError:
        return f"signal {code}"


def _core_hint() -> str:
    """Where a core dump of a crashed child went, or how to get one."""
    import resource

    soft, _hard = resource.getrlimit(resource.RLIMIT_CORE)
    if soft == 0:
        return "no core dump was written (enable one with 'ulimit -c unlimited')"
    try:
        pattern = Path("/proc/sys/kernel/core_pattern").read_text().strip()
    except OSError:
        pattern = "core"
    where = f"handled by '{pattern[1:]}'" if pattern.startswith("|") else f"named by the pattern '{pattern}'"
    return f"a core dump may have been written ({where})"


def backend_failure(binary: Path, source: Path, returncode: int, stderr: str,
                    timed_out: float | None = None) -> BackendFailure:
    """The one-line error for a backend run that gave no verdict, located at the spec's
    spec ``source`` (``path: error: ...``). Reads the exit status (negative: the signal
    that ended it), the child's stderr and whether we stopped it at ``--timeout``:

    * timeout -> ``synthesis timed out after S s``;
    * ``slugs: error: out of memory: ...`` (our slugs' BuDDy handler) -> that message and a hint;
    * ``std::bad_alloc`` in stderr, or death by SIGFPE/SIGABRT/SIGKILL/SIGSEGV/SIGBUS -> out of
      memory or a crash, with the memory hint and where a core dump went;
    * SIGXFSZ -> the file-size limit (``ulimit -f``) stopped the strategy file;
    * any other signal -> killed by it; any other status -> the first lines of stderr."""
    name = binary.name
    lines = [ln.strip() for ln in stderr.splitlines() if ln.strip()]
    oom = next((ln for ln in lines if "out of memory" in ln.lower()), None)
    if timed_out is not None:
        return BackendFailure(source, f"synthesis timed out after {timed_out:g} s (--timeout); {name} was stopped. "
                          "Raise --timeout, or simplify the spec")
    if oom is not None:
        detail = oom.split("error:", 1)[1].strip() if "error:" in oom else oom
        # our slugs names the limit that hit and its own hint on the lines after the error
        limit = next((ln.split("the limit that hit:", 1)[1].strip() for ln in lines if "the limit that hit:" in ln), None)
        hint = next((ln.split("hint:", 1)[1].strip() for ln in lines if ln.startswith(f"{name}: hint:")), None)
        return BackendFailure(source, f"{name}: {detail}" + (f" (the limit that hit: {limit})" if limit else "")
                              + f"; {hint or _MEMORY_HINT}")
    if returncode < 0:
        sig = _signal_name(-returncode)
        if sig == "SIGXFSZ":
            return BackendFailure(source, f"{name} was stopped by SIGXFSZ: the file-size limit ('ulimit -f') "
                              "was reached while writing the strategy; nothing was kept")
        if sig in ("SIGTERM", "SIGINT", "SIGHUP") and "bad_alloc" not in stderr:
            return BackendFailure(source, f"{name} was killed by {sig}")
        if sig in _MEMORY_SIGNALS or "bad_alloc" in stderr:
            return BackendFailure(source, f"{name} ran out of memory or crashed (killed by {sig}); "
                              f"{_MEMORY_HINT}; {_core_hint()}")
        return BackendFailure(source, f"{name} crashed (killed by {sig}); {_core_hint()}")
    if "bad_alloc" in stderr:
        return BackendFailure(source, f"{name} ran out of memory (std::bad_alloc); {_MEMORY_HINT}")
    shown = "; ".join(lines[:3]) or "no message"
    return BackendFailure(source, f"{name} failed with exit status {returncode} and no verdict: {shown}")


def run_backend(binary: Path, options: list[str], slugsin: Path, output: Path | None,
                progress: Progress, stage: str, *, timeout: float | None = None,
                max_memory_mb: int | None = None, source: Path | None = None) -> tuple[str, str]:
    """Run the synthesizer; return (verdict, strategy text). The verdict is read from the
    ``RESULT:`` line on stderr (docs/slugs.md); the strategy from OUTPUT or, if absent, stdout.
    With ``output`` None the strategy is read from stdout (SLUGS's ``--counterStrategy``
    takes no output file). The child writes OUTPUT under a temporary name that replaces OUTPUT
    only after a verdict (``gaitkeeper.fileio``), so a killed run leaves no half strategy.

    ``timeout``: seconds after which the child is stopped (SIGTERM, then SIGKILL) and the run
    fails; ``max_memory_mb``: the child's address space is limited to it (``RLIMIT_AS``). The
    child dies with us even when we are killed with SIGKILL (``gaitkeeper.interrupt``).
    Every failure is a :class:`SynthError` from :func:`backend_failure`, located at ``source``
    (the user's spec; default the slugsin)."""
    source = source or slugsin
    if output is None:
        return _run_backend(binary, options, slugsin, None, progress, stage, timeout, max_memory_mb, source)
    output.parent.mkdir(parents=True, exist_ok=True)
    fileio.remove_stale_temporaries(output)
    tmp = fileio.temporary_name(output)
    try:
        verdict, text = _run_backend(binary, options, slugsin, tmp, progress, stage, timeout, max_memory_mb,
                                     source)
        if tmp.exists():
            fileio.write_bytes(output, tmp.read_bytes())  # fsync'ed and renamed into place
        elif verdict == "realizable":  # a backend that printed the strategy to stdout
            fileio.write_text(output, text)
    finally:
        tmp.unlink(missing_ok=True)
    return verdict, text


def _run_backend(binary, options, slugsin, output, progress, stage, timeout, max_memory_mb, source):
    from gaitkeeper import interrupt

    cmd = [str(binary), *options, str(slugsin)] + ([str(output)] if output is not None else [])
    progress.start(stage)
    limit = None if max_memory_mb is None else int(max_memory_mb) * (1 << 20)
    try:
        proc = interrupt.spawn(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                               errors="replace", preexec_fn=interrupt.child_preexec(limit))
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
    started = time.monotonic()
    timed_out = None
    try:
        while proc.poll() is None:
            if timeout is not None and time.monotonic() - started > timeout:
                timed_out = timeout
                interrupt.terminate(proc, grace=1.0)
                break
            time.sleep(0.05)
            interrupt.check()
    except BaseException:  # Ctrl-C, SIGTERM: the child goes with us
        interrupt.terminate(proc, grace=0.3)
        progress.finish()
        raise
    for t in threads:
        t.join()
    progress.finish()
    stdout, stderr = "".join(out_chunks), "".join(err_chunks)
    if timed_out is not None:
        raise backend_failure(binary, source, proc.returncode, stderr, timed_out)
    if "Specification is unrealizable" in stderr or "Specification is unrealizable" in stdout:
        verdict = "unrealizable"
    elif "Specification is realizable" in stderr or "Specification is realizable" in stdout:
        verdict = "realizable"
    else:
        raise backend_failure(binary, source, proc.returncode, stderr)
    if proc.returncode != 0:
        raise BackendFailure(source, f"{binary.name} printed a verdict but exited with status {proc.returncode}")
    text = output.read_text(encoding="utf-8") if output is not None and output.is_file() else stdout
    return verdict, text


def synth_main(argv: list[str], prog: str = "gaitkeeper synth") -> int:
    """``gaitkeeper synth SPEC [-o AUTOMATON] [--backend gaitkeeper|slugs] [--slugs PATH]
    [--minimise] [--recovery] [--bias-for-action] [--force] [--quiet] [--timeout S] [--max-memory MB]``. Exit 0
    realizable, 3 unrealizable, 1 error (the backend's failures as one located line), 2 usage, 130 interrupted.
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
    p.add_argument("--recovery", action="store_true",
                   help="also write SLUGS's recovery relation (--simpleRecovery: an answer to inputs that break the "
                        "environment's safety assumptions, whenever it can stay winning) beside the automaton, as "
                        "<automaton>.recovery.dddmp (a --simpleSymbolicStrategy BDD; docs/slugs.md)")
    p.add_argument("--bias-for-action", action="store_true",
                   help="SLUGS's --biasForAction: prefer moves that reach a goal without waiting for the "
                        "environment's liveness (docs/slugs.md)")
    p.add_argument("--build-dir", help="where intermediates go (default: build/ of the spec's project)")
    p.add_argument("--force", action="store_true", help="redo the work even if nothing changed")
    p.add_argument("--quiet", action="store_true", help="no progress messages")
    p.add_argument("--timeout", type=float, metavar="S",
                   help="stop the synthesizer after S seconds (an error, exit 1)")
    p.add_argument("--max-memory", type=int, metavar="MB",
                   help="bound the synthesizer's memory to MB megabytes (default $GAITKEEPER_MAX_MEMORY); "
                        "running out is an error naming the BDD node count, exit 1")
    p.add_argument("--check", action="store_true", help="check that automata/*.gka (or those of the SPECs given) "
                   "match their specs instead of synthesizing; see 'gaitkeeper synth --check --help'")
    args = p.parse(argv)
    if isinstance(args, int):
        return args
    if args.timeout is not None and not args.timeout > 0:
        print(f"{prog}: error: --timeout must be a positive number of seconds", file=sys.stderr)
        return 2
    if args.max_memory is None and os.environ.get("GAITKEEPER_MAX_MEMORY"):
        value = os.environ["GAITKEEPER_MAX_MEMORY"]
        if not value.isdigit():
            print(f"{prog}: error: GAITKEEPER_MAX_MEMORY={value!r}: expected megabytes (a positive integer)",
                  file=sys.stderr)
            return 2
        args.max_memory = int(value)
    if args.max_memory is not None and args.max_memory < 1:
        print(f"{prog}: error: --max-memory must be a positive number of megabytes", file=sys.stderr)
        return 2
    try:
        require_input(args.spec, "spec file")
        return _synth(args, prog)
    except GaitkeeperError as exc:
        return report_error(exc, prog)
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


def _entry_hash(entry: dict) -> str:
    body = {k: v for k, v in entry.items() if k != "entry_sha256"}
    return hashlib.sha256(json.dumps(body, sort_keys=True).encode()).hexdigest()


def write_cache_entry(path: Path, entry: dict) -> None:
    """Write the cache entry ``entry`` (JSON) with its own hash (``entry_sha256``), atomically."""
    entry = dict(entry, entry_sha256=_entry_hash(entry))
    fileio.write_text(path, json.dumps(entry, sort_keys=True, indent=2) + "\n")


def read_cache_entry(path: Path, quiet: bool = False) -> dict | None:
    """The cache entry at ``path``, or None when there is none or it is damaged (not JSON, or
    its ``entry_sha256`` does not match its content): a damaged entry is reported on stderr
    and recomputed, never trusted."""
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        return None
    except (OSError, UnicodeDecodeError) as exc:
        why = getattr(exc, "strerror", None) or str(exc)
    else:
        try:
            entry = json.loads(text)
        except ValueError as exc:
            why = f"not JSON ({exc})"
        else:
            if isinstance(entry, dict) and entry.get("entry_sha256") == _entry_hash(entry):
                return entry
            why = "its hash does not match its content"
    if not quiet:
        print(f"{path}: warning: damaged cache entry ({why}); recomputing", file=sys.stderr)
    return None


class _SpecLock:
    """An exclusive ``fcntl.flock`` on ``build/<stem>.lock`` for the whole run, so two
    ``gaitkeeper synth`` of one spec (``make -j``, two CI jobs on one checkout) take turns: the
    second waits, then finds the first one's result in the cache. Released by the kernel when
    the process ends, however it ends."""

    def __init__(self, path: Path, spec: Path, quiet: bool):
        self.path, self.spec, self.quiet, self.fd = path, spec, quiet, None

    def __enter__(self):
        import fcntl

        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
        try:
            fcntl.flock(self.fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            if not self.quiet:
                print(f"  waiting for another gaitkeeper synth of {self.spec} (lock {self.path}) ...",
                      file=sys.stderr, flush=True)
            fcntl.flock(self.fd, fcntl.LOCK_EX)
        return self

    def __exit__(self, *exc):
        os.close(self.fd)  # closing the descriptor releases the lock
        return False


def recovery_file(automaton: Path) -> Path:
    """Where ``gaitkeeper synth --recovery`` writes the recovery relation of ``automaton``:
    beside it, ``<stem>.recovery.dddmp`` (read by sim/recovery.py)."""
    return automaton.with_name(automaton.stem + ".recovery.dddmp")


def _write_recovery(binary: Path, slugsin: Path, path: Path, progress) -> str:
    """SLUGS's recovery relation of ``slugsin`` as one BDD (``--simpleSymbolicStrategy``; its
    positional strategies answer every next input, the relation ``--simpleRecovery`` extracts
    explicitly) into ``path``; returns its description for the summary line."""
    with fileio.replacing(path) as tmp:
        run_backend(binary, ["--simpleSymbolicStrategy"], slugsin, tmp, progress, "writing the recovery relation")
        if not tmp.is_file():
            raise SynthError(f"{binary.name} wrote no recovery relation")
    nodes = next((ln.split()[1] for ln in path.read_text(encoding="utf-8").splitlines()
                  if ln.startswith(".nnodes")), "?")
    return f"{path} ({nodes} BDD nodes)"


def _synth(args, prog: str) -> int:
    spec_path = Path(args.spec)
    if args.build_dir is None:  # build/ of the spec's project (docs/sim.md "Paths")
        args.build_dir = str(resources.build_dir_of(spec_path))
    with _SpecLock(Path(args.build_dir) / f"{spec_path.stem}.lock", spec_path, args.quiet):
        return _synth_locked(args, prog)


def _max_memory_option(binary: Path, backend: str, mb: int | None) -> tuple[list[str], int | None]:
    """How to bound the backend's memory to ``mb`` MB: our slugs' own ``--max-memory MB`` (it
    bounds the BDD node table and reports the node count when it is reached) when the binary
    has it, else an address-space limit on the child (a real SLUGS then dies of a failed
    allocation, reported as out of memory or a crash). Returns (options, RLIMIT_AS in MB)."""
    if mb is None:
        return [], None
    if backend == "gaitkeeper":
        try:
            helptext = subprocess.run([str(binary), "--help"], capture_output=True, text=True, timeout=10,
                                      errors="replace")
            if "--max-memory" in helptext.stdout + helptext.stderr:
                return ["--max-memory", str(mb)], None
        except (OSError, subprocess.TimeoutExpired):
            pass
    return [], mb


def _synth_locked(args, prog: str) -> int:
    progress = Progress(not args.quiet)
    spec_path = Path(args.spec)
    stem = spec_path.stem
    build = Path(args.build_dir)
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
    memory_options, rlimit_mb = _max_memory_option(binary, args.backend, args.max_memory)
    limits = {"timeout": args.timeout, "max_memory_mb": rlimit_mb, "source": spec_path}

    extra = ["--biasForAction"] if args.bias_for_action else []
    key = hashlib.sha256(json.dumps([spec.sha256, backend_id, bool(args.minimise), _tools_hash()] + extra
                                    + (["--recovery"] if args.recovery else [])).encode()).hexdigest()
    recovery_path = recovery_file(out_path) if args.recovery else None
    stamp_path = build / f"{stem}.synth.json"
    counter_path = build / f"{stem}.counterstrategy.txt"
    summary_path = build / f"{stem}.counterplay.txt"
    stamp = None if args.force else read_cache_entry(stamp_path)
    if stamp is not None and stamp.get("key") == key:
        done = Path(stamp.get("automaton", out_path))
        if stamp.get("verdict") == "realizable" and done.is_file() \
                and _sha256_file(done) == stamp.get("automaton_sha256") \
                and (recovery_path is None or recovery_path.is_file()):
            if done != out_path:  # the same automaton, asked for at another place
                fileio.write_if_changed(out_path, done.read_text(encoding="utf-8"))
            print(f"{spec_path}: realizable (up to date): {out_path}, {stamp['summary']}")
            for line in stamp.get("checks", []):
                print(f"{spec_path}: {line}")
            return 0
        if stamp.get("verdict") == "unrealizable" and counter_path.is_file() and summary_path.is_file() \
                and _sha256_file(counter_path) == stamp.get("counterstrategy_sha256") \
                and _sha256_file(summary_path) == stamp.get("counterplay_sha256"):
            print(f"{spec_path}: unrealizable (up to date); {summary_path.read_text(encoding='utf-8')}", end="")
            return EXIT_UNREALIZABLE

    strategy_path = build / f"{stem}.strategy.json"
    verdict, text = run_backend(binary, ["--explicitStrategy", "--jsonOutput", *extra, *memory_options], slugsin_path,
                                strategy_path, progress, f"synthesizing with {binary}", **limits)
    if verdict == "unrealizable":
        counter_raw = build / f"{stem}.counterstrategy.raw"
        _, ctext = run_backend(binary, ["--counterStrategy", *memory_options], slugsin_path, None, progress,
                               "computing the counterstrategy", **limits)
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
        write_cache_entry(stamp_path, {"key": key, "verdict": verdict,
                                       "counterstrategy_sha256": _sha256_file(counter_path),
                                       "counterplay_sha256": _sha256_file(summary_path)})
        print(f"{spec_path}: unrealizable; {about}", end="")
        return EXIT_UNREALIZABLE

    # the vacuity and well-separation checks (synthesis/explain.py: a vacuous spec never passes
    # silently) run in a child on the other core while the strategy is decoded and verified;
    # a failed verification or an interrupt stops them (SynthChecks leaves no child behind)
    with SynthChecks(spec.slugsin_text, slugsin_path=slugsin_path) as analysis:
        summary = _decode_verify_write(args, spec, text, strategy_path, out_path, recovery_path, binary,
                                       slugsin_path, progress)
        progress.start("checking vacuity and well-separation")
        checks = analysis.lines()
        progress.finish()
    write_cache_entry(stamp_path, {"key": key, "verdict": verdict, "automaton": str(out_path),
                                   "automaton_sha256": _sha256_file(out_path), "summary": summary,
                                   "checks": checks})
    print(f"{spec_path}: realizable: {out_path}, {summary}")
    for line in checks:
        print(f"{spec_path}: {line}")
    return 0


def _decode_verify_write(args, spec: LoadedSpec, text: str, strategy_path: Path, out_path: Path,
                         recovery_path: Path | None, binary: Path, slugsin_path: Path, progress) -> str:
    """Step 3 of the module docstring for the strategy ``text`` of a realizable ``spec``:
    decode it, put it in canonical form (minimised with ``--minimise``), verify it with the
    independent verifier, write the automaton to ``out_path`` (and the recovery relation to
    ``recovery_path`` with ``--recovery``). Returns the summary line's sizes and times; a
    failed verification raises :class:`SynthError` and writes nothing."""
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
    if recovery_path is not None:
        summary += f"; recovery relation {_write_recovery(binary, slugsin_path, recovery_path, progress)}"
    if not aut.initial:  # realizable only because the environment cannot start (docs/slugs.md)
        summary += "; no initial state: the environment's initial condition is unsatisfiable"
    return summary
